/* The calib tests' own renderer (see synth.h). */
#include "synth.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void rot(double ax, double ay, double az, double R[9])
{
	double cx = cos(ax), sx = sin(ax), cy = cos(ay), sy = sin(ay), cz = cos(az), sz = sin(az);
	double Rx[9] = { 1, 0, 0, 0, cx, -sx, 0, sx, cx };
	double Ry[9] = { cy, 0, sy, 0, 1, 0, -sy, 0, cy };
	double Rz[9] = { cz, -sz, 0, sz, cz, 0, 0, 0, 1 };
	double T[9];
	int i, j, k;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			T[3 * i + j] = 0;
			for (k = 0; k < 3; k++)
				T[3 * i + j] += Ry[3 * i + k] * Rx[3 * k + j];
		}
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			R[3 * i + j] = 0;
			for (k = 0; k < 3; k++)
				R[3 * i + j] += Rz[3 * i + k] * T[3 * k + j];
		}
}

static void cam_project(const struct synth_cam *c, const double x[3], double *u, double *v)
{
	double a = x[0] / x[2], b = x[1] / x[2], r2 = a * a + b * b;
	double rad = 1 + r2 * (c->k1 + r2 * (c->k2 + r2 * c->k3));
	double xd = a * rad + 2 * c->p1 * a * b + c->p2 * (r2 + 2 * a * a);
	double yd = b * rad + c->p1 * (r2 + 2 * b * b) + 2 * c->p2 * a * b;

	*u = c->fx * xd + c->cx;
	*v = c->fy * yd + c->cy;
}

static void cam_unproject(const struct synth_cam *c, double u, double v, double *a, double *b)
{
	double xd = (u - c->cx) / c->fx, yd = (v - c->cy) / c->fy, x = xd, y = yd;
	int it;

	for (it = 0; it < 60; it++) {
		double r2 = x * x + y * y, rad = 1 + r2 * (c->k1 + r2 * (c->k2 + r2 * c->k3));
		double dx = 2 * c->p1 * x * y + c->p2 * (r2 + 2 * x * x);
		double dy = c->p1 * (r2 + 2 * y * y) + 2 * c->p2 * x * y;
		x = (xd - dx) / rad;
		y = (yd - dy) / rad;
	}
	*a = x;
	*b = y;
}

void synth_init(struct synth *s, int n_poses)
{
	static const double pose_p[][5] = {
		/* depth, tilt x, tilt y, roll (deg), plain-centre shift */
		{ 1300, 0, 0, 0, 0 },     { 1600, 20, 0, 3, 0 },   { 1450, -15, 25, -4, 0 },
		{ 1750, 5, -30, 2, 0 },   { 1250, 25, 15, 0, 0 },  { 1550, -25, -10, 6, 0 },
		{ 1850, 10, 20, -3, 0 },  { 1400, -5, -25, 1, 0 }, { 1650, 30, -5, -6, 0 },
		{ 1350, -20, 30, 4, 0 },  { 1700, 0, 10, 0, 0 },   { 1500, 15, -20, -2, 0 },
	};
	double yaw = -11 * M_PI / 180, roll = 3 * M_PI / 180;
	double Rp[9], pos[3] = { 300, 20, 0 };
	int i, k;

	memset(s, 0, sizeof(*s));
	s->cam = (struct synth_cam){ 960, 600, 900, 900, 481.3, 297.6, -0.11, 0.09, 0.0006, -0.0004, -0.02 };
	s->proj.rows = 40;
	s->proj.cols = 50;
	s->proj.mrow = 20;
	s->proj.mcol = 25;
	s->proj.fx = 1 / 0.012;
	s->proj.cx = 24.5;
	s->proj.cy = 19.5;
	s->proj.k1 = 0.03;
	/* projector at pos (camera frame), yawed toward the camera axis, rolled */
	rot(0, yaw, roll, Rp); /* projector -> camera rotation */
	for (i = 0; i < 3; i++)
		for (k = 0; k < 3; k++)
			s->proj.R[3 * i + k] = Rp[3 * k + i]; /* camera -> projector = Rp^T */
	for (i = 0; i < 3; i++)
		s->proj.t[i] = -(s->proj.R[3 * i] * pos[0] + s->proj.R[3 * i + 1] * pos[1] +
				 s->proj.R[3 * i + 2] * pos[2]);
	s->desc.width = 960;
	s->desc.height = 600;
	s->desc.bit_depth = 8;
	s->desc.board.cols = 9;
	s->desc.board.rows = 6;
	s->desc.board.square_mm = 40;
	s->desc.board_size_mm[0] = 880;
	s->desc.board_size_mm[1] = 400;
	/* board extent x -80..800, y -80..320; chessboard squares x -40..360, y -40..240 */
	s->desc.plain_area_mm[0] = 400;
	s->desc.plain_area_mm[1] = -80;
	s->desc.plain_area_mm[2] = 800;
	s->desc.plain_area_mm[3] = 320;
	s->desc.proj_rows = 40;
	s->desc.proj_cols = 50;
	s->desc.marker_row = 20;
	s->desc.marker_col = 25;
	strcpy(s->desc.marker_kind, "large");
	s->noise = getenv("SYNTH_NOISE") ? atof(getenv("SYNTH_NOISE")) : 1.0;
	s->seed = 12345;
	if (n_poses > 12)
		n_poses = 12;
	s->n_poses = n_poses;
	/* each pose: rotation, then placed so the marker ray hits the plain area centre */
	for (i = 0; i < n_poses; i++) {
		const double *p = pose_p[i];
		double R[9], pc[3], d[3], Rt[9], x[3], cb[3] = { 600 + 130 * ((i % 3) - 1), 120 + 130 * ((i % 2) ? 1 : -1), 0 }, rc[3];
		double mx, my, a, b, pn;
		int j;

		rot(p[1] * M_PI / 180, p[2] * M_PI / 180, p[3] * M_PI / 180, R);
		memcpy(s->pose[i].R, R, sizeof(R));
		/* marker ray in the camera frame */
		mx = (s->proj.mcol - s->proj.cx) / s->proj.fx;
		my = (s->proj.mrow - s->proj.cy) / s->proj.fx;
		/* undistort the projector's marker point (radial k1) by fixed point */
		a = mx;
		b = my;
		for (j = 0; j < 50; j++) {
			double r2 = a * a + b * b;
			a = mx / (1 + s->proj.k1 * r2);
			b = my / (1 + s->proj.k1 * r2);
		}
		for (j = 0; j < 9; j++)
			Rt[j] = s->proj.R[3 * (j % 3) + j / 3];
		d[0] = Rt[0] * a + Rt[1] * b + Rt[2];
		d[1] = Rt[3] * a + Rt[4] * b + Rt[5];
		d[2] = Rt[6] * a + Rt[7] * b + Rt[8];
		for (j = 0; j < 3; j++)
			pc[j] = -(Rt[3 * j] * s->proj.t[0] + Rt[3 * j + 1] * s->proj.t[1] + Rt[3 * j + 2] * s->proj.t[2]);
		pn = (p[0] - pc[2]) / d[2];
		for (j = 0; j < 3; j++)
			x[j] = pc[j] + pn * d[j];
		/* t = x - R cb */
		for (j = 0; j < 3; j++)
			rc[j] = R[3 * j] * cb[0] + R[3 * j + 1] * cb[1];
		for (j = 0; j < 3; j++)
			s->pose[i].t[j] = x[j] - rc[j];
	}
}

static double rnd_gauss(unsigned long long *st)
{
	double u1, u2;

	*st = *st * 6364136223846793005ULL + 1442695040888963407ULL;
	u1 = ((*st >> 11) + 0.5) / 9007199254740992.0;
	*st = *st * 6364136223846793005ULL + 1442695040888963407ULL;
	u2 = ((*st >> 11) + 0.5) / 9007199254740992.0;
	return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* Board albedo at board point (x, y): chessboard squares, white elsewhere, wall outside. */
static double albedo(double x, double y)
{
	if (x < -80 || x > 800 || y < -80 || y > 320)
		return 0.25;
	if (x >= -40 && y >= -40 && x < 360 && y < 240) {
		int i = (int)floor((x + 40) / 40), j = (int)floor((y + 40) / 40);
		return ((i + j) & 1) ? 0.85 : 0.08;
	}
	return 0.85;
}

/* Board point seen by normalised camera ray (a, b, 1); 0 if none. */
static int board_point(const struct synth_pose *p, double a, double b, double *bx, double *by)
{
	double n[3] = { p->R[2], p->R[5], p->R[8] };
	double c = n[0] * p->t[0] + n[1] * p->t[1] + n[2] * p->t[2];
	double den = n[0] * a + n[1] * b + n[2], s, x[3], r[3];

	if (fabs(den) < 1e-9)
		return 0;
	s = c / den;
	if (s <= 0)
		return 0;
	x[0] = s * a - p->t[0];
	x[1] = s * b - p->t[1];
	x[2] = s - p->t[2];
	r[0] = p->R[0] * x[0] + p->R[3] * x[1] + p->R[6] * x[2];
	r[1] = p->R[1] * x[0] + p->R[4] * x[1] + p->R[7] * x[2];
	(void)r;
	*bx = r[0];
	*by = r[1];
	return 1;
}

int synth_render(const struct synth *s, int i, cvw_image *board, cvw_image *dots,
		 struct synth_truth_dot **truth, size_t *n_truth)
{
	const struct synth_cam *c = &s->cam;
	const struct synth_pose *p = &s->pose[i];
	int W = c->w, H = c->h, x, y, r, k;
	double *map = NULL, *lum = NULL;
	unsigned long long st = s->seed + 7919ULL * (unsigned long long)i;
	struct synth_truth_dot *t = NULL;
	size_t nt = 0;
	int rc;

	rc = cvw_image_new(W, H, 8, board);
	if (!rc)
		rc = cvw_image_new(W, H, 8, dots);
	map = malloc((size_t)(W + 1) * (size_t)(H + 1) * 2 * sizeof(double));
	lum = malloc((size_t)W * (size_t)H * sizeof(double));
	t = malloc((size_t)s->proj.rows * (size_t)s->proj.cols * sizeof(*t));
	if (rc || !map || !lum || !t) {
		free(map);
		free(lum);
		free(t);
		cvw_image_release(board);
		cvw_image_release(dots);
		return rc ? rc : -ENOMEM;
	}
	/* normalised coordinates at the pixel corners (u - 0.5, v - 0.5) */
	for (y = 0; y <= H; y++)
		for (x = 0; x <= W; x++)
			cam_unproject(c, x - 0.5, y - 0.5, &map[2 * ((size_t)y * (W + 1) + x)],
				      &map[2 * ((size_t)y * (W + 1) + x) + 1]);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			const double *m00 = &map[2 * ((size_t)y * (W + 1) + x)], *m10 = m00 + 2;
			const double *m01 = m00 + 2 * (W + 1), *m11 = m01 + 2;
			double alb[4], bx, by, sum = 0;
			int q, n = 4;

			for (q = 0; q < 4; q++) {
				const double *m = q == 0 ? m00 : q == 1 ? m10 : q == 2 ? m01 : m11;
				alb[q] = board_point(p, m[0], m[1], &bx, &by) ? albedo(bx, by) : 0.25;
			}
			if (alb[0] == alb[1] && alb[0] == alb[2] && alb[0] == alb[3]) {
				sum = alb[0];
				n = 1;
			} else { /* 6x6 supersampling, bilinear map inside the pixel */
				int a, b;
				n = 36;
				for (b = 0; b < 6; b++)
					for (a = 0; a < 6; a++) {
						double fu = (a + 0.5) / 6, fv = (b + 0.5) / 6, mm[2];
						int j;
						for (j = 0; j < 2; j++)
							mm[j] = (1 - fu) * (1 - fv) * m00[j] + fu * (1 - fv) * m10[j] +
								(1 - fu) * fv * m01[j] + fu * fv * m11[j];
						sum += board_point(p, mm[0], mm[1], &bx, &by) ? albedo(bx, by) : 0.25;
					}
			}
			lum[(size_t)y * W + x] = 10 + 120 * sum / n;
		}
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			double v = lum[(size_t)y * W + x] + s->noise * rnd_gauss(&st);
			((unsigned char *)board->data)[(size_t)y * board->stride + x] =
				(unsigned char)fmin(255, fmax(0, floor(v + 0.5)));
		}
	/* dots: each projector ray onto the board plane, a Gaussian spot */
	{
		double n[3] = { p->R[2], p->R[5], p->R[8] }, cpl = n[0] * p->t[0] + n[1] * p->t[1] + n[2] * p->t[2];
		double Rt[9], pc[3];
		int j;

		for (j = 0; j < 9; j++)
			Rt[j] = s->proj.R[3 * (j % 3) + j / 3];
		for (j = 0; j < 3; j++)
			pc[j] = -(Rt[3 * j] * s->proj.t[0] + Rt[3 * j + 1] * s->proj.t[1] + Rt[3 * j + 2] * s->proj.t[2]);
		for (r = 0; r < s->proj.rows; r++)
			for (k = 0; k < s->proj.cols; k++) {
				double mx = (k - s->proj.cx) / s->proj.fx, my = (r - s->proj.cy) / s->proj.fx;
				double a = mx, b = my, d[3], sp, X[3], bx, by, u, v, amp, sig, rr[3];
				int it, x0, x1, y0, y1, marker = r == s->proj.mrow && k == s->proj.mcol;

				for (it = 0; it < 50; it++) {
					double r2 = a * a + b * b;
					a = mx / (1 + s->proj.k1 * r2);
					b = my / (1 + s->proj.k1 * r2);
				}
				d[0] = Rt[0] * a + Rt[1] * b + Rt[2];
				d[1] = Rt[3] * a + Rt[4] * b + Rt[5];
				d[2] = Rt[6] * a + Rt[7] * b + Rt[8];
				sp = (cpl - (n[0] * pc[0] + n[1] * pc[1] + n[2] * pc[2])) /
				     (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
				if (sp <= 0)
					continue;
				for (j = 0; j < 3; j++)
					X[j] = pc[j] + sp * d[j];
				for (j = 0; j < 3; j++)
					rr[j] = X[j] - p->t[j];
				bx = p->R[0] * rr[0] + p->R[3] * rr[1] + p->R[6] * rr[2];
				by = p->R[1] * rr[0] + p->R[4] * rr[1] + p->R[7] * rr[2];
				if (bx < -80 || bx > 800 || by < -80 || by > 320)
					continue;
				cam_project(c, X, &u, &v);
				if (u < 5 || v < 5 || u > W - 6 || v > H - 6)
					continue;
				t[nt].row = r;
				t[nt].col = k;
				t[nt].on_plain = bx > 400;
				t[nt].u = u;
				t[nt].v = v;
				memcpy(t[nt].xc, X, sizeof(X));
				nt++;
				amp = 80 * albedo(bx, by) / 0.85 * (marker ? 1.5 : 1.0);
				sig = marker ? 1.9 : 1.3;
				x0 = (int)floor(u - 4 * sig);
				x1 = (int)ceil(u + 4 * sig);
				y0 = (int)floor(v - 4 * sig);
				y1 = (int)ceil(v + 4 * sig);
				for (y = y0; y <= y1; y++)
					for (x = x0; x <= x1; x++) {
						if (x < 0 || y < 0 || x >= W || y >= H)
							continue;
						lum[(size_t)y * W + x] += amp * exp(-((x - u) * (x - u) + (y - v) * (y - v)) /
										  (2 * sig * sig));
					}
			}
	}
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			double v = lum[(size_t)y * W + x] + s->noise * rnd_gauss(&st);
			((unsigned char *)dots->data)[(size_t)y * dots->stride + x] =
				(unsigned char)fmin(255, fmax(0, floor(v + 0.5)));
		}
	free(map);
	free(lum);
	*truth = t;
	*n_truth = nt;
	return 0;
}
