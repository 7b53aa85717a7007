#include "lattice.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double rnd(unsigned *s)
{
	*s = *s * 1103515245u + 12345u;
	return ((*s >> 8) & 0xffffff) / (double)0x1000000;
}

int lat_new(lat *l, int rows, int cols)
{
	memset(l, 0, sizeof(*l));
	l->rows = rows;
	l->cols = cols;
	l->sx = l->sy = 1;
	l->mask = calloc((size_t)rows * cols, 1);
	l->at = malloc((size_t)rows * cols * sizeof(int));
	return l->mask && l->at ? 0 : -1;
}

void lat_free(lat *l)
{
	free(l->mask);
	free(l->at);
	free(l->pts);
	free(l->labels);
}

void lat_fill(lat *l, int r0, int c0, int r1, int c1, int v)
{
	int r, c;

	for (r = r0; r <= r1; r++)
		for (c = c0; c <= c1; c++)
			if (r >= 0 && r < l->rows && c >= 0 && c < l->cols)
				l->mask[r * l->cols + c] = (unsigned char)v;
}

void lat_pos(const lat *l, double r, double c, double *x, double *y)
{
	double u = c / (l->cols > 1 ? l->cols - 1 : 1);
	double v = r / (l->rows > 1 ? l->rows - 1 : 1);
	double w = l->warp;

	/* smooth, monotone distortion like a projected curved back */
	*x = l->sx * (c + w * 0.8 * sin(2.0 * u * M_PI) * 0.5 + w * 0.3 * v * v);
	*y = l->sy * (r + w * 0.5 * sin(1.5 * v * M_PI) * 0.5 + w * 0.2 * u);
}

int lat_build(lat *l)
{
	unsigned s = l->seed * 2654435761u + 17;
	size_t k, n = 0;
	int r, c;

	for (k = 0; k < (size_t)l->rows * l->cols; k++)
		n += l->mask[k] != 0;
	free(l->pts);
	free(l->labels);
	l->pts = malloc((n ? n : 1) * sizeof(*l->pts));
	l->labels = malloc(2 * (n ? n : 1) * sizeof(*l->labels));
	if (!l->pts || !l->labels)
		return -1;
	n = 0;
	for (r = 0; r < l->rows; r++)
		for (c = 0; c < l->cols; c++) {
			double x, y;

			l->at[r * l->cols + c] = -1;
			if (!l->mask[r * l->cols + c])
				continue;
			lat_pos(l, r, c, &x, &y);
			x += l->jitter * l->sx * (rnd(&s) - 0.5) * 2;
			y += l->jitter * l->sy * (rnd(&s) - 0.5) * 2;
			l->pts[n].x = x;
			l->pts[n].y = y;
			l->pts[n].z = -1300 + 0.01 * x * x;
			l->labels[2 * n] = r;
			l->labels[2 * n + 1] = c;
			l->at[r * l->cols + c] = (int)n;
			n++;
		}
	l->n = n;
	return 0;
}

static double tri(const surf_point *a, const surf_point *b, const surf_point *c)
{
	return 0.5 * ((b->x - a->x) * (c->y - a->y) - (b->y - a->y) * (c->x - a->x));
}

double lat_area(const lat *l)
{
	double a = 0;
	int r, c;

	for (r = 0; r + 1 < l->rows; r++)
		for (c = 0; c + 1 < l->cols; c++) {
			int k[4] = { l->at[r * l->cols + c], l->at[r * l->cols + c + 1],
				     l->at[(r + 1) * l->cols + c + 1],
				     l->at[(r + 1) * l->cols + c] };
			int have[4], n = 0, i;

			for (i = 0; i < 4; i++)
				if (k[i] >= 0)
					have[n++] = k[i];
			if (n == 3)
				a += fabs(tri(&l->pts[have[0]], &l->pts[have[1]],
					      &l->pts[have[2]]));
			else if (n == 4)
				a += fabs(tri(&l->pts[have[0]], &l->pts[have[1]],
					      &l->pts[have[2]])) +
				     fabs(tri(&l->pts[have[0]], &l->pts[have[2]],
					      &l->pts[have[3]]));
		}
	return a;
}

double poly_area(const surf_point *p, const uint32_t *idx, size_t n)
{
	long double a = 0;
	size_t k;

	for (k = 0; k < n; k++) {
		const surf_point *u = &p[idx[k]], *v = &p[idx[(k + 1) % n]];

		a += (long double)u->x * v->y - (long double)v->x * u->y;
	}
	return (double)(a / 2);
}

int poly_side(const surf_point *p, const uint32_t *idx, size_t n, double qx,
	      double qy)
{
	long double wind = 0;
	size_t k;

	for (k = 0; k < n; k++) {
		const surf_point *u = &p[idx[k]], *v = &p[idx[(k + 1) % n]];
		long double ax = u->x - (long double)qx, ay = u->y - (long double)qy;
		long double bx = v->x - (long double)qx, by = v->y - (long double)qy;
		long double cr = ax * by - ay * bx, dt = ax * bx + ay * by;

		if (fabsl(cr) <= 1e-12L * (fabsl(ax) + fabsl(ay) + fabsl(bx) + fabsl(by)) &&
		    dt <= 0)
			return 0;
		wind += atan2l(cr, dt);
	}
	return fabsl(wind) > 3.0L ? 1 : -1;
}

static int seg_box(double ax, double ay, double bx, double by, double x0,
		   double y0, double x1, double y1)
{
	/* Liang-Barsky on the open box */
	double t0 = 0, t1 = 1, dx = bx - ax, dy = by - ay;
	double pp[4] = { -dx, dx, -dy, dy };
	double qq[4] = { ax - x0, x1 - ax, ay - y0, y1 - ay };
	int i;

	for (i = 0; i < 4; i++) {
		if (pp[i] == 0) {
			if (qq[i] <= 0)
				return 0;
			continue;
		}
		{
			double t = qq[i] / pp[i];

			if (pp[i] < 0) {
				if (t > t0)
					t0 = t;
			} else if (t < t1) {
				t1 = t;
			}
		}
	}
	return t0 < t1;
}

int poly_meets_box(const surf_point *p, const uint32_t *idx, size_t n,
		   double x0, double y0, double x1, double y1)
{
	size_t k;

	for (k = 0; k < n; k++) {
		const surf_point *u = &p[idx[k]], *v = &p[idx[(k + 1) % n]];

		if (seg_box(u->x, u->y, v->x, v->y, x0, y0, x1, y1))
			return 1;
	}
	return 0;
}
