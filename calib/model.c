/*
 * calib/model.c: the station model: camera and projector projection,
 * rays, the station frame.
 */
#include "calib/calib.h"
#include "calib/internal.h"
#include "cv/cv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void calib_set_err(char *err, size_t err_len, const char *fmt, ...)
{
	va_list ap;

	if (!err || !err_len)
		return;
	va_start(ap, fmt);
	vsnprintf(err, err_len, fmt, ap);
	va_end(ap);
}

const char *calib_strerror(int err)
{
	switch (err) {
#define CALIB_ERROR_CASE(name, value, text) \
	case name:                          \
		return text;
		CALIB_ERRORS(CALIB_ERROR_CASE)
#undef CALIB_ERROR_CASE
	default:
		return cvw_strerror(err);
	}
}

/* ---- small linear algebra ---- */

void m3_mul_v(const double m[9], const double v[3], double out[3])
{
	double r[3];
	int i;

	for (i = 0; i < 3; i++)
		r[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
	memcpy(out, r, sizeof(r));
}

void m3t_mul_v(const double m[9], const double v[3], double out[3])
{
	double r[3];
	int i;

	for (i = 0; i < 3; i++)
		r[i] = m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2];
	memcpy(out, r, sizeof(r));
}

void m3_mul(const double a[9], const double b[9], double out[9])
{
	double r[9];
	int i, j;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
				       a[3 * i + 2] * b[6 + j];
	memcpy(out, r, sizeof(r));
}

void m3_transpose(const double m[9], double out[9])
{
	double r[9];
	int i, j;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			r[3 * j + i] = m[3 * i + j];
	memcpy(out, r, sizeof(r));
}

double v3_dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double v3_norm(const double a[3])
{
	return sqrt(v3_dot(a, a));
}

void v3_cross(const double a[3], const double b[3], double out[3])
{
	double r[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
			a[0] * b[1] - a[1] * b[0] };

	memcpy(out, r, sizeof(r));
}

void v3_normalize(double a[3])
{
	double n = v3_norm(a);

	if (n > 0) {
		a[0] /= n;
		a[1] /= n;
		a[2] /= n;
	}
}

void rodrigues_to_matrix(const double r[3], double R[9])
{
	double th = v3_norm(r), k[3], c, s, v;

	if (th < 1e-15) {
		double I[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
		memcpy(R, I, sizeof(I));
		return;
	}
	k[0] = r[0] / th;
	k[1] = r[1] / th;
	k[2] = r[2] / th;
	c = cos(th);
	s = sin(th);
	v = 1 - c;
	R[0] = c + k[0] * k[0] * v;
	R[1] = k[0] * k[1] * v - k[2] * s;
	R[2] = k[0] * k[2] * v + k[1] * s;
	R[3] = k[1] * k[0] * v + k[2] * s;
	R[4] = c + k[1] * k[1] * v;
	R[5] = k[1] * k[2] * v - k[0] * s;
	R[6] = k[2] * k[0] * v - k[1] * s;
	R[7] = k[2] * k[1] * v + k[0] * s;
	R[8] = c + k[2] * k[2] * v;
}

void matrix_to_rodrigues(const double R[9], double r[3])
{
	double c = (R[0] + R[4] + R[8] - 1) / 2, th, s;
	double w[3] = { R[7] - R[5], R[2] - R[6], R[3] - R[1] };

	if (c > 1)
		c = 1;
	if (c < -1)
		c = -1;
	th = acos(c);
	s = sin(th);
	if (th < 1e-12) {
		r[0] = w[0] / 2;
		r[1] = w[1] / 2;
		r[2] = w[2] / 2;
		return;
	}
	if (s > 1e-6) {
		r[0] = w[0] * th / (2 * s);
		r[1] = w[1] * th / (2 * s);
		r[2] = w[2] * th / (2 * s);
		return;
	}
	/* th near pi: axis from the diagonal. */
	{
		double k[3];
		int i;

		for (i = 0; i < 3; i++) {
			double d = (R[4 * i] + 1) / 2;
			k[i] = d > 0 ? sqrt(d) : 0;
		}
		if (R[1] + R[3] < 0 && k[0] > 0 && k[1] > 0)
			k[1] = -k[1];
		if (R[2] + R[6] < 0 && k[0] > 0 && k[2] > 0)
			k[2] = -k[2];
		if (k[0] == 0 && R[5] + R[7] < 0)
			k[2] = -k[2];
		r[0] = k[0] * th;
		r[1] = k[1] * th;
		r[2] = k[2] * th;
	}
}

void sym3_eigen(const double A[9], double w[3], double V[9])
{
	double a[9], v[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
	int it, p, q, k, i, j;

	memcpy(a, A, sizeof(a));
	for (it = 0; it < 50; it++) {
		double off = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
		if (off < 1e-30)
			break;
		for (p = 0; p < 2; p++)
			for (q = p + 1; q < 3; q++) {
				double apq = a[3 * p + q], theta, t, c, s;
				if (fabs(apq) < 1e-300)
					continue;
				theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
				t = (theta >= 0 ? 1 : -1) /
				    (fabs(theta) + sqrt(theta * theta + 1));
				c = 1 / sqrt(t * t + 1);
				s = t * c;
				for (k = 0; k < 3; k++) { /* columns p, q */
					double akp = a[3 * k + p], akq = a[3 * k + q];
					a[3 * k + p] = c * akp - s * akq;
					a[3 * k + q] = s * akp + c * akq;
				}
				for (k = 0; k < 3; k++) { /* rows p, q */
					double apk = a[3 * p + k], aqk = a[3 * q + k];
					a[3 * p + k] = c * apk - s * aqk;
					a[3 * q + k] = s * apk + c * aqk;
				}
				for (k = 0; k < 3; k++) {
					double vkp = v[3 * k + p], vkq = v[3 * k + q];
					v[3 * k + p] = c * vkp - s * vkq;
					v[3 * k + q] = s * vkp + c * vkq;
				}
			}
	}
	for (i = 0; i < 3; i++)
		w[i] = a[4 * i];
	/* sort ascending */
	for (i = 0; i < 2; i++)
		for (j = i + 1; j < 3; j++)
			if (w[j] < w[i]) {
				double t = w[i];
				w[i] = w[j];
				w[j] = t;
				for (k = 0; k < 3; k++) {
					t = v[3 * k + i];
					v[3 * k + i] = v[3 * k + j];
					v[3 * k + j] = t;
				}
			}
	memcpy(V, v, sizeof(v));
}

/* ---- projection ---- */

static void distort_norm(const double dist[5], double x, double y, double out[2])
{
	double r2 = x * x + y * y;
	double radial = 1 + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));

	out[0] = x * radial + 2 * dist[2] * x * y + dist[3] * (r2 + 2 * x * x);
	out[1] = y * radial + dist[2] * (r2 + 2 * y * y) + 2 * dist[3] * x * y;
}

/*
 * Newton's method with the analytic Jacobian of distort_norm, from the
 * distorted point: converges in three or four steps where the model is
 * invertible. 0 and the point, or -1 if it does not converge (strong
 * distortion far out: undistort_norm takes the slower, surer way).
 */
static int undistort_newton(const double dist[5], double xd, double yd,
			    double out[2])
{
	const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3];
	const double k3 = dist[4];
	double x = xd, y = yd;
	int it;

	for (it = 0; it < 12; it++) {
		/* the residual by the model itself, the Jacobian analytically */
		double r2 = x * x + y * y, f[2], ex, ey, j00, j01, j11, det;
		double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
		double D = k1 + r2 * (2 * k2 + 3 * k3 * r2); /* d radial / d r2 */

		distort_norm(dist, x, y, f);
		ex = f[0] - xd;
		ey = f[1] - yd;
		if (fabs(ex) <= 1e-15 && fabs(ey) <= 1e-15) {
			out[0] = x;
			out[1] = y;
			return 0;
		}
		j00 = radial + 2 * D * x * x + 2 * p1 * y + 6 * p2 * x;
		j01 = 2 * D * x * y + 2 * p1 * x + 2 * p2 * y; /* = d fy / dx */
		j11 = radial + 2 * D * y * y + 6 * p1 * y + 2 * p2 * x;
		det = j00 * j11 - j01 * j01;
		if (!(fabs(det) > 1e-12) || radial <= 0)
			return -1;
		x -= (j11 * ex - j01 * ey) / det;
		y -= (-j01 * ex + j00 * ey) / det;
	}
	return -1;
}

/*
 * Normalised distorted coordinates -> normalised ideal ones: Newton, or
 * where it fails the fixed point iteration polished by Newton steps.
 */
static void undistort_norm(const double dist[5], double xd, double yd, double out[2])
{
	double x = xd, y = yd, d[2];
	int it;

	if (!undistort_newton(dist, xd, yd, out))
		return;

	for (it = 0; it < 200; it++) {
		double r2 = x * x + y * y;
		double radial = 1 + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));
		double dx = 2 * dist[2] * x * y + dist[3] * (r2 + 2 * x * x);
		double dy = dist[2] * (r2 + 2 * y * y) + 2 * dist[3] * x * y;
		double nx, ny;

		if (radial <= 0)
			break;
		nx = (xd - dx) / radial;
		ny = (yd - dy) / radial;
		if (fabs(nx - x) < 1e-15 && fabs(ny - y) < 1e-15) {
			x = nx;
			y = ny;
			break;
		}
		x = nx;
		y = ny;
	}
	/* Two Newton steps with a numeric Jacobian to polish. */
	for (it = 0; it < 2; it++) {
		double h = 1e-7, fx[2], fxx[2], fxy[2], J[4], det, ex, ey;

		distort_norm(dist, x, y, fx);
		ex = fx[0] - xd;
		ey = fx[1] - yd;
		distort_norm(dist, x + h, y, fxx);
		distort_norm(dist, x, y + h, fxy);
		J[0] = (fxx[0] - fx[0]) / h;
		J[1] = (fxy[0] - fx[0]) / h;
		J[2] = (fxx[1] - fx[1]) / h;
		J[3] = (fxy[1] - fx[1]) / h;
		det = J[0] * J[3] - J[1] * J[2];
		if (fabs(det) < 1e-12)
			break;
		x -= (J[3] * ex - J[1] * ey) / det;
		y -= (-J[2] * ex + J[0] * ey) / det;
	}
	distort_norm(dist, x, y, d);
	(void)d;
	out[0] = x;
	out[1] = y;
}

void model_project(const double K[9], const double dist[5], const double x[3],
		   double uv[2])
{
	double d[2];

	distort_norm(dist, x[0] / x[2], x[1] / x[2], d);
	uv[0] = K[0] * d[0] + K[1] * d[1] + K[2];
	uv[1] = K[4] * d[1] + K[5];
}

void model_unproject(const double K[9], const double dist[5], double u,
		     double v, double xy[2])
{
	double yd = (v - K[5]) / K[4];
	double xd = (u - K[2] - K[1] * yd) / K[0];

	undistort_norm(dist, xd, yd, xy);
}

void calib_camera_undistort(const calib_camera *cam, const double *uv_in,
			    size_t n, double *uv_out)
{
	const double *K = cam->K;
	size_t i;

	for (i = 0; i < n; i++) {
		double xy[2];

		model_unproject(K, cam->dist, uv_in[2 * i], uv_in[2 * i + 1], xy);
		uv_out[2 * i] = K[0] * xy[0] + K[1] * xy[1] + K[2];
		uv_out[2 * i + 1] = K[4] * xy[1] + K[5];
	}
}

void calib_camera_distort(const calib_camera *cam, const double *uv_in,
			  size_t n, double *uv_out)
{
	const double *K = cam->K;
	size_t i;

	for (i = 0; i < n; i++) {
		double yn = (uv_in[2 * i + 1] - K[5]) / K[4];
		double xn = (uv_in[2 * i] - K[2] - K[1] * yn) / K[0];
		double x[3] = { xn, yn, 1 };

		model_project(K, cam->dist, x, uv_out + 2 * i);
	}
}

/* ---- station frame ---- */

void calib_station_to_camera(const calib_station *st, const double xs[3],
			     double xc[3])
{
	double d[3] = { xs[0] - st->station_t[0], xs[1] - st->station_t[1],
			xs[2] - st->station_t[2] };

	m3t_mul_v(st->station_R, d, xc);
}

void calib_camera_to_station(const calib_station *st, const double xc[3],
			     double xs[3])
{
	double r[3];

	m3_mul_v(st->station_R, xc, r);
	xs[0] = r[0] + st->station_t[0];
	xs[1] = r[1] + st->station_t[1];
	xs[2] = r[2] + st->station_t[2];
}

void calib_station_init(calib_station *st)
{
	static const double I[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
	static const double S[9] = { 1, 0, 0, 0, -1, 0, 0, 0, -1 };

	memset(st, 0, sizeof(*st));
	memcpy(st->camera.K, I, sizeof(I));
	memcpy(st->projector.K, I, sizeof(I));
	memcpy(st->projector.R, I, sizeof(I));
	memcpy(st->station_R, S, sizeof(S));
}

void calib_station_free(calib_station *st)
{
	if (!st)
		return;
	free(st->rays);
	memset(st, 0, sizeof(*st));
}

void calib_station_set_reference(calib_station *st, const double R[9],
				 const double t[3])
{
	double Rt[9], tr[3];
	int i;

	/* X_s = S R^T (X_c - t), S = diag(1, -1, -1) */
	m3_transpose(R, Rt);
	for (i = 0; i < 9; i++)
		st->station_R[i] = (i < 3 ? 1 : -1) * Rt[i];
	m3_mul_v(st->station_R, t, tr);
	st->station_t[0] = -tr[0];
	st->station_t[1] = -tr[1];
	st->station_t[2] = -tr[2];
	st->has_reference_pose = 1;
}

int calib_station_copy(const calib_station *st, calib_station *out)
{
	*out = *st;
	out->rays = NULL;
	if (st->rays && st->n_rays) {
		out->rays = malloc(st->n_rays * sizeof(*st->rays));
		if (!out->rays) {
			memset(out, 0, sizeof(*out));
			return -ENOMEM;
		}
		memcpy(out->rays, st->rays, st->n_rays * sizeof(*st->rays));
	}
	return 0;
}

int calib_camera_check_size(const calib_camera *cam, int width, int height,
			    char *err, size_t err_len)
{
	if (cam->width != width || cam->height != height) {
		calib_set_err(err, err_len,
			      "image is %dx%d but the calibration is for %dx%d",
			      width, height, cam->width, cam->height);
		return CALIB_E_SIZE;
	}
	return 0;
}

/* ---- rays ---- */

void calib_camera_ray(const calib_station *st, double u, double v,
		      double origin[3], double dir[3])
{
	const double *K = st->camera.K;
	double y = (v - K[5]) / K[4];
	double d[3] = { (u - K[2] - K[1] * y) / K[0], y, 1 };
	double zero[3] = { 0, 0, 0 };

	v3_normalize(d);
	calib_camera_to_station(st, zero, origin);
	m3_mul_v(st->station_R, d, dir);
}

int calib_camera_project(const calib_camera *cam, const double xc[3],
			 double uv[2])
{
	if (!(xc[2] > 1e-9))
		return CALIB_E_RANGE;
	model_project(cam->K, cam->dist, xc, uv);
	return 0;
}

int calib_station_project(const calib_station *st, const double xs[3],
			  double uv[2])
{
	double xc[3];

	calib_station_to_camera(st, xs, xc);
	return calib_camera_project(&st->camera, xc, uv);
}

/* Pinhole projector ray in the camera frame. */
static void projector_ray_cam(const calib_projector *p, double row, double col,
			      double o[3], double d[3])
{
	double xy[2], dp[3];

	model_unproject(p->K, p->dist, col, row, xy);
	dp[0] = xy[0];
	dp[1] = xy[1];
	dp[2] = 1;
	m3t_mul_v(p->R, dp, d);
	v3_normalize(d);
	m3t_mul_v(p->R, p->t, o);
	o[0] = -o[0];
	o[1] = -o[1];
	o[2] = -o[2];
}

int calib_projector_ray_model(const calib_station *st, double row, double col,
			      double origin[3], double dir[3])
{
	double o[3], d[3];

	if (!st->has_projector)
		return -EINVAL;
	projector_ray_cam(&st->projector, row, col, o, d);
	calib_camera_to_station(st, o, origin);
	m3_mul_v(st->station_R, d, dir);
	return 0;
}

/* The ray of a dot in the camera frame (table if valid, else model). */
static int dot_ray_cam(const calib_station *st, int row, int col, double o[3],
		       double d[3])
{
	const calib_projector *p = &st->projector;

	if (!st->has_projector)
		return -EINVAL;
	if (row < 0 || col < 0 || row >= p->rows || col >= p->cols)
		return CALIB_E_DOT;
	if (st->rays && st->n_rays == (size_t)p->rows * (size_t)p->cols) {
		const calib_ray *r = &st->rays[(size_t)row * (size_t)p->cols + (size_t)col];
		if (r->valid) {
			memcpy(o, r->origin, sizeof(r->origin));
			memcpy(d, r->dir, sizeof(r->dir));
			return 0;
		}
	}
	projector_ray_cam(p, row, col, o, d);
	return 0;
}

int calib_projector_ray(const calib_station *st, int row, int col,
			double origin[3], double dir[3])
{
	double o[3], d[3];
	int rc = dot_ray_cam(st, row, col, o, d);

	if (rc)
		return rc;
	calib_camera_to_station(st, o, origin);
	m3_mul_v(st->station_R, d, dir);
	return 0;
}

int calib_dot_predict(const calib_station *st, int row, int col,
		      double depth_mm, double uv[2], double xs[3])
{
	double o[3], d[3], s, x[3];
	int rc = dot_ray_cam(st, row, col, o, d);

	if (rc)
		return rc;
	if (fabs(d[2]) < 1e-12 || !(depth_mm > 0))
		return CALIB_E_RANGE;
	s = (depth_mm - o[2]) / d[2];
	if (s < 0)
		return CALIB_E_RANGE;
	x[0] = o[0] + s * d[0];
	x[1] = o[1] + s * d[1];
	x[2] = depth_mm;
	model_project(st->camera.K, st->camera.dist, x, uv);
	if (xs)
		calib_camera_to_station(st, x, xs);
	return 0;
}

int calib_dot_epipolar(const calib_station *st, int row, int col,
		       double depth_min, double depth_max, size_t n,
		       double *uv)
{
	size_t i;
	int k = 0, rc;

	if (n < 2 || !uv || !(depth_min > 0) || !(depth_max > depth_min))
		return -EINVAL;
	for (i = 0; i < n; i++) {
		double z = depth_min + (depth_max - depth_min) * (double)i / (double)(n - 1);

		rc = calib_dot_predict(st, row, col, z, uv + 2 * k, NULL);
		if (rc == CALIB_E_RANGE)
			continue;
		if (rc)
			return rc;
		k++;
	}
	return k;
}

int calib_ray_plane(const double o[3], const double d[3], const double n[3],
		    double c, double x[3])
{
	double den = v3_dot(n, d), s;

	if (fabs(den) < 1e-12)
		return CALIB_E_RANGE;
	s = (c - v3_dot(n, o)) / den;
	if (s < 0)
		return CALIB_E_RANGE;
	x[0] = o[0] + s * d[0];
	x[1] = o[1] + s * d[1];
	x[2] = o[2] + s * d[2];
	return 0;
}
