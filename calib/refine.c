/*
 * calib/refine.c: the joint refinement of the whole station (a bundle
 * adjustment): camera intrinsics and distortion, every board pose, the
 * projector's intrinsics, distortion and pose, against the chessboard
 * corners and the labelled dots together. A dot's residual is its
 * measured image centroid minus the camera projection of the point where
 * its projector ray meets its pose's board plane, so corners and dots are
 * both camera-pixel errors. The dots cover the plain area of every board,
 * which pins down the camera's principal point far better than the small
 * chessboard alone. Levenberg-Marquardt with a numeric, block-sparse
 * Jacobian and dense normal equations (about a hundred unknowns).
 */
#include "calib/calib.h"
#include "calib/internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NC 9   /* camera: fx fy cx cy k1 k2 p1 p2 k3 */
#define NP 14  /* projector: fx fy cx cy k1 k2 p1 p2, r(3), t(3) */

struct ba {
	const struct ba_problem *pb;
	size_t n_poses, n;  /* unknowns */
	int cam_free[NC];
	int proj_free[NP];
	double aspect;      /* fy / fx when fixed */
};

static size_t pose_off(size_t i)
{
	return NC + 6 * i;
}

static size_t proj_off(const struct ba *b)
{
	return NC + 6 * b->n_poses;
}

static void cam_unpack(const struct ba *b, const double *P, double K[9], double dist[5])
{
	memset(K, 0, 9 * sizeof(double));
	K[0] = P[0];
	K[4] = b->cam_free[1] ? P[1] : P[0] * b->aspect;
	K[2] = P[2];
	K[5] = P[3];
	K[8] = 1;
	memcpy(dist, P + 4, 5 * sizeof(double));
}

static void proj_unpack(const struct ba *b, const double *P, double K[9],
			double dist[5], double R[9], double t[3])
{
	const double *q = P + proj_off(b);

	memset(K, 0, 9 * sizeof(double));
	K[0] = q[0];
	K[4] = q[1];
	K[2] = q[2];
	K[5] = q[3];
	K[8] = 1;
	dist[0] = q[4];
	dist[1] = q[5];
	dist[2] = q[6];
	dist[3] = q[7];
	dist[4] = 0;
	rodrigues_to_matrix(q + 8, R);
	memcpy(t, q + 11, 3 * sizeof(double));
}

static void corner_resid(const struct ba *b, const double *P, size_t pose,
			 const double xb[2], const double meas[2], double r[2])
{
	double K[9], dist[5], R[9], x[3], uv[2];
	const double *q = P + pose_off(pose);

	cam_unpack(b, P, K, dist);
	rodrigues_to_matrix(q, R);
	x[0] = R[0] * xb[0] + R[1] * xb[1] + q[3];
	x[1] = R[3] * xb[0] + R[4] * xb[1] + q[4];
	x[2] = R[6] * xb[0] + R[7] * xb[1] + q[5];
	if (x[2] <= 1e-6) {
		r[0] = r[1] = 1e3;
		return;
	}
	model_project(K, dist, x, uv);
	r[0] = uv[0] - meas[0];
	r[1] = uv[1] - meas[1];
}

/* xy: the dot's undistorted projector coordinates (depends on projector intrinsics only). */
static void dot_resid(const struct ba *b, const double *P, const struct ba_dot *d,
		      const double xy[2], double r[2])
{
	double K[9], dist[5], Kp[9], dp[5], Rp[9], tp[3], R[9], n[3], c, o[3], dir[3], dpv[3], s, x[3], uv[2];
	const double *q = P + pose_off((size_t)d->pose);
	double den;

	cam_unpack(b, P, K, dist);
	proj_unpack(b, P, Kp, dp, Rp, tp);
	rodrigues_to_matrix(q, R);
	n[0] = R[2];
	n[1] = R[5];
	n[2] = R[8];
	c = n[0] * q[3] + n[1] * q[4] + n[2] * q[5];
	dpv[0] = xy[0];
	dpv[1] = xy[1];
	dpv[2] = 1;
	m3t_mul_v(Rp, dpv, dir);
	m3t_mul_v(Rp, tp, o);
	o[0] = -o[0];
	o[1] = -o[1];
	o[2] = -o[2];
	den = v3_dot(n, dir);
	if (fabs(den) < 1e-12) {
		r[0] = r[1] = 1e3;
		return;
	}
	s = (c - v3_dot(n, o)) / den;
	x[0] = o[0] + s * dir[0];
	x[1] = o[1] + s * dir[1];
	x[2] = o[2] + s * dir[2];
	if (x[2] <= 1e-6) {
		r[0] = r[1] = 1e3;
		return;
	}
	model_project(K, dist, x, uv);
	r[0] = uv[0] - d->u;
	r[1] = uv[1] - d->v;
}

static void dot_xy(const struct ba *b, const double *P, const struct ba_dot *d, double xy[2])
{
	double Kp[9], dp[5], Rp[9], tp[3];

	proj_unpack(b, P, Kp, dp, Rp, tp);
	model_unproject(Kp, dp, d->col, d->row, xy);
}

static double total_cost(const struct ba *b, const double *P, size_t *n_res)
{
	const struct ba_problem *pb = b->pb;
	const calib_board *bd;
	size_t per, i, k;
	double cost = 0, r[2], xb[2];

	*n_res = 0;
	for (i = 0; i < pb->n_poses; i++) {
		if (!pb->corners[i])
			continue;
		bd = pb->boards[i];
		per = (size_t)bd->cols * (size_t)bd->rows;
		for (k = 0; k < per; k++) {
			xb[0] = (double)(k % (size_t)bd->cols) * bd->square_mm;
			xb[1] = (double)(k / (size_t)bd->cols) * bd->square_mm;
			corner_resid(b, P, i, xb, pb->corners[i] + 2 * k, r);
			cost += r[0] * r[0] + r[1] * r[1];
			(*n_res)++;
		}
	}
	for (i = 0; i < pb->n_dots; i++) {
		double xy[2];

		dot_xy(b, P, &pb->dots[i], xy);
		dot_resid(b, P, &pb->dots[i], xy, r);
		cost += r[0] * r[0] + r[1] * r[1];
		(*n_res)++;
	}
	return cost;
}

static double step_of(double p)
{
	return 1e-7 * fmax(fabs(p), 1.0);
}

/* Adds one observation's 2 x m Jacobian block to JtJ and Jtr. */
static void accumulate(size_t N, double *JtJ, double *Jtr, const size_t *idx,
		       const double (*J)[2], size_t m, const double r[2])
{
	size_t a, c;

	for (a = 0; a < m; a++) {
		Jtr[idx[a]] += J[a][0] * r[0] + J[a][1] * r[1];
		for (c = 0; c < m; c++)
			JtJ[idx[a] * N + idx[c]] += J[a][0] * J[c][0] + J[a][1] * J[c][1];
	}
}

static int cholesky_solve(size_t N, double *A, double *b)
{
	size_t i, j, k;

	for (j = 0; j < N; j++) {
		double s = A[j * N + j];
		for (k = 0; k < j; k++)
			s -= A[j * N + k] * A[j * N + k];
		if (!(s > 0))
			return -EDOM;
		A[j * N + j] = sqrt(s);
		for (i = j + 1; i < N; i++) {
			double t = A[i * N + j];
			for (k = 0; k < j; k++)
				t -= A[i * N + k] * A[j * N + k];
			A[i * N + j] = t / A[j * N + j];
		}
	}
	for (i = 0; i < N; i++) {
		double t = b[i];
		for (k = 0; k < i; k++)
			t -= A[i * N + k] * b[k];
		b[i] = t / A[i * N + i];
	}
	for (i = N; i-- > 0;) {
		double t = b[i];
		for (k = i + 1; k < N; k++)
			t -= A[k * N + i] * b[k];
		b[i] = t / A[i * N + i];
	}
	return 0;
}

static void build_normal(const struct ba *b, double *P, double *JtJ, double *Jtr)
{
	const struct ba_problem *pb = b->pb;
	const calib_board *bd;
	size_t N = b->n, per, i, k, a;
	size_t idx[NC + 6 + NP];
	double J[NC + 6 + NP][2], r0[2], r[2], xb[2];

	memset(JtJ, 0, N * N * sizeof(double));
	memset(Jtr, 0, N * sizeof(double));
	for (i = 0; i < pb->n_poses; i++) {
		if (!pb->corners[i])
			continue;
		bd = pb->boards[i];
		per = (size_t)bd->cols * (size_t)bd->rows;
		for (k = 0; k < per; k++) {
			size_t m = 0;

			xb[0] = (double)(k % (size_t)bd->cols) * bd->square_mm;
			xb[1] = (double)(k / (size_t)bd->cols) * bd->square_mm;
			corner_resid(b, P, i, xb, pb->corners[i] + 2 * k, r0);
			for (a = 0; a < NC; a++)
				if (b->cam_free[a])
					idx[m++] = a;
			for (a = 0; a < 6; a++)
				idx[m++] = pose_off(i) + a;
			for (a = 0; a < m; a++) {
				double h = step_of(P[idx[a]]), keep = P[idx[a]];
				P[idx[a]] = keep + h;
				corner_resid(b, P, i, xb, pb->corners[i] + 2 * k, r);
				P[idx[a]] = keep;
				J[a][0] = (r[0] - r0[0]) / h;
				J[a][1] = (r[1] - r0[1]) / h;
			}
			accumulate(N, JtJ, Jtr, idx, (const double (*)[2])J, m, r0);
		}
	}
	for (i = 0; i < pb->n_dots; i++) {
		const struct ba_dot *d = &pb->dots[i];
		double xy[2], xy2[2];
		size_t m = 0, po = proj_off(b);

		dot_xy(b, P, d, xy);
		dot_resid(b, P, d, xy, r0);
		for (a = 0; a < NC; a++)
			if (b->cam_free[a])
				idx[m++] = a;
		for (a = 0; a < 6; a++)
			idx[m++] = pose_off((size_t)d->pose) + a;
		for (a = 0; a < NP; a++)
			if (b->proj_free[a])
				idx[m++] = po + a;
		for (a = 0; a < m; a++) {
			double h = step_of(P[idx[a]]), keep = P[idx[a]];
			int intr = idx[a] >= po && idx[a] < po + 8;

			P[idx[a]] = keep + h;
			if (intr) {
				dot_xy(b, P, d, xy2);
				dot_resid(b, P, d, xy2, r);
			} else {
				dot_resid(b, P, d, xy, r);
			}
			P[idx[a]] = keep;
			J[a][0] = (r[0] - r0[0]) / h;
			J[a][1] = (r[1] - r0[1]) / h;
		}
		accumulate(N, JtJ, Jtr, idx, (const double (*)[2])J, m, r0);
	}
}

/*
 * Standard errors of fx, fy, cx, cy at P: diagonal of sigma^2 (J^T J)^-1,
 * sigma^2 = cost / (residuals - free unknowns). JtJ, A, v are scratch
 * (N x N, N x N, N). Unknown entries (singular system) are set to -1.
 */
static void camera_sd(const struct ba *b, double *P, double cost, size_t n_res,
		      double *JtJ, double *A, double *v, double sd[4])
{
	size_t N = b->n, i, n_free = 0;
	double sigma2;
	int k;

	for (k = 0; k < 4; k++)
		sd[k] = -1;
	build_normal(b, P, JtJ, v);
	for (i = 0; i < N; i++) {
		if (JtJ[i * N + i] == 0)
			JtJ[i * N + i] = 1;
		else
			n_free++;
	}
	if (2 * n_res <= n_free)
		return;
	sigma2 = cost / (double)(2 * n_res - n_free);
	for (k = 0; k < 4; k++) {
		if (!b->cam_free[k])
			continue;
		memcpy(A, JtJ, N * N * sizeof(double));
		memset(v, 0, N * sizeof(double));
		v[k] = 1;
		if (cholesky_solve(N, A, v))
			return;
		sd[k] = v[k] > 0 ? sqrt(v[k] * sigma2) : -1;
	}
}

int calib_bundle_adjust(const struct ba_problem *pb, calib_camera *cam,
			double *rvecs, double *tvecs, double projK[9],
			double projDist[5], double projR[9], double projT[3],
			double *rms_px)
{
	struct ba b;
	double *P = NULL, *JtJ = NULL, *Jtr = NULL, *A = NULL, *delta = NULL, *Pn = NULL;
	double cost, lambda = 1e-3;
	size_t N, i, n_res;
	int it, rc = 0;

	memset(&b, 0, sizeof(b));
	b.pb = pb;
	b.n_poses = pb->n_poses;
	N = proj_off(&b) + NP;
	b.n = N;
	for (i = 0; i < NC; i++)
		b.cam_free[i] = 1;
	if (pb->cam_flags & CALIB_FIX_ASPECT) {
		b.cam_free[1] = 0;
		b.aspect = cam->K[4] / cam->K[0];
	}
	if (pb->cam_flags & CALIB_FIX_PRINCIPAL)
		b.cam_free[2] = b.cam_free[3] = 0;
	if (pb->cam_flags & CALIB_ZERO_TANGENT)
		b.cam_free[6] = b.cam_free[7] = 0;
	if (pb->cam_flags & CALIB_FIX_K3)
		b.cam_free[8] = 0;
	for (i = 0; i < NP; i++)
		b.proj_free[i] = 1;
	P = calloc(N, sizeof(double));
	Pn = calloc(N, sizeof(double));
	JtJ = calloc(N * N, sizeof(double));
	A = calloc(N * N, sizeof(double));
	Jtr = calloc(N, sizeof(double));
	delta = calloc(N, sizeof(double));
	if (!P || !Pn || !JtJ || !A || !Jtr || !delta) {
		rc = -ENOMEM;
		goto out;
	}
	P[0] = cam->K[0];
	P[1] = cam->K[4];
	P[2] = cam->K[2];
	P[3] = cam->K[5];
	memcpy(P + 4, cam->dist, 5 * sizeof(double));
	for (i = 0; i < pb->n_poses; i++) {
		memcpy(P + pose_off(i), rvecs + 3 * i, 3 * sizeof(double));
		memcpy(P + pose_off(i) + 3, tvecs + 3 * i, 3 * sizeof(double));
	}
	{
		double *q = P + proj_off(&b);
		q[0] = projK[0];
		q[1] = projK[4];
		q[2] = projK[2];
		q[3] = projK[5];
		q[4] = projDist[0];
		q[5] = projDist[1];
		q[6] = projDist[2];
		q[7] = projDist[3];
		matrix_to_rodrigues(projR, q + 8);
		memcpy(q + 11, projT, 3 * sizeof(double));
	}
	/* poses without any observation would make the system singular */
	for (i = 0; i < pb->n_poses; i++) {
		size_t k, seen = pb->corners[i] != NULL;
		for (k = 0; k < pb->n_dots && !seen; k++)
			seen = (size_t)pb->dots[k].pose == i;
		if (!seen) {
			size_t a;
			for (a = 0; a < 6; a++)
				JtJ[(pose_off(i) + a) * N + pose_off(i) + a] = 0;
		}
	}
	cost = total_cost(&b, P, &n_res);
	for (it = 0; it < 40; it++) {
		double newcost = 0;
		int accepted = 0;

		build_normal(&b, P, JtJ, Jtr);
		for (i = 0; i < N; i++)
			if (JtJ[i * N + i] == 0)
				JtJ[i * N + i] = 1; /* fixed or unobserved unknowns stay put */
		while (lambda < 1e12) {
			size_t r, c;
			for (r = 0; r < N; r++)
				for (c = 0; c < N; c++)
					A[r * N + c] = JtJ[r * N + c] + (r == c ? lambda * JtJ[r * N + r] : 0);
			for (r = 0; r < N; r++)
				delta[r] = -Jtr[r];
			if (cholesky_solve(N, A, delta) == 0) {
				for (r = 0; r < N; r++)
					Pn[r] = P[r] + delta[r];
				newcost = total_cost(&b, Pn, &n_res);
				if (newcost < cost) {
					accepted = 1;
					break;
				}
			}
			lambda *= 10;
		}
		if (!accepted)
			break;
		memcpy(P, Pn, N * sizeof(double));
		lambda = fmax(lambda / 10, 1e-9);
		if (cost - newcost < 1e-10 * cost) {
			cost = newcost;
			break;
		}
		cost = newcost;
	}
	if (pb->cam_sd)
		camera_sd(&b, P, cost, n_res, JtJ, A, Jtr, pb->cam_sd);
	cam_unpack(&b, P, cam->K, cam->dist);
	for (i = 0; i < pb->n_poses; i++) {
		memcpy(rvecs + 3 * i, P + pose_off(i), 3 * sizeof(double));
		memcpy(tvecs + 3 * i, P + pose_off(i) + 3, 3 * sizeof(double));
	}
	proj_unpack(&b, P, projK, projDist, projR, projT);
	*rms_px = n_res ? sqrt(cost / (double)n_res) : 0;
out:
	free(P);
	free(Pn);
	free(JtJ);
	free(A);
	free(Jtr);
	free(delta);
	return rc;
}
