/*
 * Triangle quality (thesis 4.1): the mean ratio of the smallest to the
 * largest angle of each triangle, in the x-y projection plane and on the
 * 3-D surface; 1 for equilateral triangles, 0.5 for a square split in two.
 */
#include "surface/surface.h"

#include <math.h>
#include <string.h>

/* Angle at p between p->q and p->r, from atan2(|cross|, dot) (accurate
 * for small and obtuse angles alike). */
static double angle3(const double p[3], const double q[3], const double r[3])
{
	double u[3], v[3], c[3], d;
	int k;

	for (k = 0; k < 3; k++) {
		u[k] = q[k] - p[k];
		v[k] = r[k] - p[k];
	}
	c[0] = u[1] * v[2] - u[2] * v[1];
	c[1] = u[2] * v[0] - u[0] * v[2];
	c[2] = u[0] * v[1] - u[1] * v[0];
	d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
	return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), d);
}

/* Smallest/largest angle ratio and area of the triangle a b c. */
static void tri_measure(const double a[3], const double b[3],
			const double c[3], double *ratio, double *area)
{
	double t[3], lo, hi, u[3], v[3], x[3];
	int k;

	t[0] = angle3(a, b, c);
	t[1] = angle3(b, c, a);
	t[2] = angle3(c, a, b);
	lo = fmin(t[0], fmin(t[1], t[2]));
	hi = fmax(t[0], fmax(t[1], t[2]));
	*ratio = hi > 0 ? lo / hi : 0;
	for (k = 0; k < 3; k++) {
		u[k] = b[k] - a[k];
		v[k] = c[k] - a[k];
	}
	x[0] = u[1] * v[2] - u[2] * v[1];
	x[1] = u[2] * v[0] - u[0] * v[2];
	x[2] = u[0] * v[1] - u[1] * v[0];
	*area = 0.5 * sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
}

int surf_quality_compute(const surf_point *pts, size_t n_pts,
			 const surf_tri *tris, size_t n_tris,
			 surf_quality *out)
{
	double sum2 = 0, sum3 = 0, area2 = 0, area3 = 0;
	size_t i;

	memset(out, 0, sizeof(*out));
	if (n_tris == 0)
		return SURF_E_EMPTY;
	for (i = 0; i < n_tris; i++) {
		double p2[3][3], p3[3][3], r, a;
		int k;

		for (k = 0; k < 3; k++) {
			const surf_point *p;

			if (tris[i].v[k] >= n_pts)
				return SURF_E_INDEX;
			p = &pts[tris[i].v[k]];
			if (!isfinite(p->x) || !isfinite(p->y) ||
			    !isfinite(p->z))
				return SURF_E_NONFINITE;
			p2[k][0] = p3[k][0] = p->x;
			p2[k][1] = p3[k][1] = p->y;
			p2[k][2] = 0;
			p3[k][2] = p->z;
		}
		tri_measure(p2[0], p2[1], p2[2], &r, &a);
		sum2 += r;
		area2 += a;
		tri_measure(p3[0], p3[1], p3[2], &r, &a);
		sum3 += r;
		area3 += a;
	}
	out->n_tris = n_tris;
	out->angle_ratio_2d = sum2 / (double)n_tris;
	out->angle_ratio_3d = sum3 / (double)n_tris;
	out->area_2d = area2;
	out->area_3d = area3;
	return 0;
}
