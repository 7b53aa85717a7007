/* tests/reconstruct: a synthetic station with exact ground truth. */
#include "tests/reconstruct/scene.h"

#include <math.h>
#include <string.h>

#define WALL 1900.0

/* Surface depth (camera frame z) at camera-frame (x, y). */
static double height(double x, double y)
{
	double ex = x / 210, ey = (y - 20) / 270, r2 = ex * ex + ey * ey;

	if (r2 >= 1)
		return WALL;
	return 1390 - 110 * sqrt(1 - r2) + 12 * sin(x / 40) * (1 - r2);
}

/* First crossing of the ray o + s d with the height field, s in mm. */
static int trace(const double o[3], const double d[3], double s_max,
		 double x[3])
{
	double s = 0, prev = 0, step = 0.5;
	int k;

	for (s = step; s <= s_max; s += step) {
		double p[3] = { o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2] };

		if (p[2] >= height(p[0], p[1])) {
			double a = prev, b = s;

			for (k = 0; k < 60; k++) {
				double m = 0.5 * (a + b);
				double q[3] = { o[0] + m * d[0], o[1] + m * d[1],
						o[2] + m * d[2] };

				if (q[2] >= height(q[0], q[1]))
					b = m;
				else
					a = m;
			}
			for (k = 0; k < 3; k++)
				x[k] = o[k] + b * d[k];
			return 0;
		}
		prev = s;
	}
	return -1;
}

int scene_station(calib_station *st)
{
	calib_projector *p;
	const double yaw = atan2(300.0, 1500.0), roll = 6.0 * M_PI / 180;
	double Ry[9], Rz[9], c[3] = { 300, 0, 0 };
	int i, j, k;

	calib_station_init(st);
	st->camera.width = 1280;
	st->camera.height = 800;
	memset(st->camera.K, 0, sizeof(st->camera.K));
	st->camera.K[0] = 1450;
	st->camera.K[2] = 641.3;
	st->camera.K[4] = 1452;
	st->camera.K[5] = 398.7;
	st->camera.K[8] = 1;
	st->camera.dist[0] = -0.08;
	st->camera.dist[1] = 0.05;
	st->has_projector = 1;
	p = &st->projector;
	p->rows = 44;
	p->cols = 40;
	p->marker_row = 22;
	p->marker_col = 20;
	memset(p->K, 0, sizeof(p->K));
	p->K[0] = p->K[4] = 1.0 / 0.0085;
	p->K[2] = (p->cols - 1) / 2.0;
	p->K[5] = (p->rows - 1) / 2.0;
	p->K[8] = 1;
	p->dist[0] = 0.02;
	/* X_p = R (X_c - c): R = Rz(roll) Ry(yaw) */
	memset(Ry, 0, sizeof(Ry));
	Ry[0] = cos(yaw);
	Ry[2] = sin(yaw);
	Ry[4] = 1;
	Ry[6] = -sin(yaw);
	Ry[8] = cos(yaw);
	memset(Rz, 0, sizeof(Rz));
	Rz[0] = cos(roll);
	Rz[1] = -sin(roll);
	Rz[3] = sin(roll);
	Rz[4] = cos(roll);
	Rz[8] = 1;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			p->R[3 * i + j] = 0;
			for (k = 0; k < 3; k++)
				p->R[3 * i + j] += Rz[3 * i + k] * Ry[3 * k + j];
		}
	for (i = 0; i < 3; i++) {
		p->t[i] = 0;
		for (k = 0; k < 3; k++)
			p->t[i] -= p->R[3 * i + k] * c[k];
	}
	return 0;
}

int scene_trace(const calib_station *st, scene_dot *truth, synth_dot *dots,
		size_t *n_dots)
{
	const calib_projector *p = &st->projector;
	int r, c;

	*n_dots = 0;
	for (r = 0; r < p->rows; r++)
		for (c = 0; c < p->cols; c++) {
			scene_dot *t = &truth[r * p->cols + c];
			double os[3], ds[3], o[3], d[3], x[3], xs[3], dir[3];
			double back[3], n2 = 0, dist;
			int k;

			memset(t, 0, sizeof(*t));
			t->row = r;
			t->col = c;
			calib_projector_ray_model(st, r, c, os, ds);
			/* to the camera frame */
			calib_station_to_camera(st, os, o);
			{
				double e[3] = { os[0] + ds[0], os[1] + ds[1], os[2] + ds[2] }, ec[3];

				calib_station_to_camera(st, e, ec);
				for (k = 0; k < 3; k++)
					d[k] = ec[k] - o[k];
			}
			if (trace(o, d, 3000, x))
				continue;
			/* seen by the camera? the camera ray must not hit earlier */
			for (k = 0; k < 3; k++) {
				dir[k] = x[k];
				n2 += x[k] * x[k];
			}
			dist = sqrt(n2);
			for (k = 0; k < 3; k++)
				dir[k] /= dist;
			{
				double zero[3] = { 0, 0, 0 };

				if (trace(zero, dir, dist + 5, back))
					continue;
				if (fabs(back[2] - x[2]) > 0.5)
					continue;
			}
			calib_camera_to_station(st, x, xs);
			{
				double uv[2];

				if (calib_station_project(st, xs, uv))
					continue;
				t->u = uv[0];
				t->v = uv[1];
			}
			if (t->u < 8 || t->v < 8 || t->u > st->camera.width - 9 ||
			    t->v > st->camera.height - 9)
				continue;
			memcpy(t->xs, xs, sizeof(xs));
			t->visible = x[2] > WALL - 1 ? 2 : 1;
			{
				synth_dot *sd = &dots[(*n_dots)++];
				double f = 1300.0 / x[2];

				sd->u = t->u;
				sd->v = t->v;
				sd->flux = 2500 * f * f * (t->visible == 2 ? 0.6 : 1.0);
				sd->sigma = 1.35;
				if (r == p->marker_row && c == p->marker_col) {
					sd->flux *= 3;
					sd->sigma *= 1.6;
				}
			}
		}
	return 0;
}
