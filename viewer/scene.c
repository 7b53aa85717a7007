/* The displayable mesh: bounds, normals, colour scalars, asymmetry. */
#include "viewer/internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *vw_strerror(int err)
{
	switch (err) {
#define VW_ERROR_CASE(name, value, text) \
	case name:                       \
		return text;
		VW_ERRORS(VW_ERROR_CASE)
#undef VW_ERROR_CASE
	case 0:
		return "success";
	default:
		break;
	}
	if (err < 0 && err > -4096)
		return strerror(-err);
	return "unknown error";
}

static int check_input(const surf_point *pts, size_t n_pts,
		       const surf_tri *tris, size_t n_tris, size_t *bad)
{
	size_t i;
	int k;

	if (!n_pts || !n_tris || !pts || !tris)
		return VW_E_EMPTY;
	for (i = 0; i < n_tris; i++)
		for (k = 0; k < 3; k++)
			if (tris[i].v[k] >= n_pts) {
				if (bad)
					*bad = i;
				return VW_E_INDEX;
			}
	for (i = 0; i < n_pts; i++)
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y) ||
		    !isfinite(pts[i].z)) {
			if (bad)
				*bad = i;
			return VW_E_NONFINITE;
		}
	return 0;
}

/* A uniform grid of triangles by their x-y bounding boxes. */
struct tri_grid {
	double x0, y0, cw, ch;
	int nx, ny;
	uint32_t *start; /* nx*ny + 1 */
	uint32_t *items;
};

static void cell_of(const struct tri_grid *g, double x, double y, int *cx,
		    int *cy)
{
	int ix = (int)floor((x - g->x0) / g->cw);
	int iy = (int)floor((y - g->y0) / g->ch);

	*cx = ix < 0 ? 0 : ix >= g->nx ? g->nx - 1 : ix;
	*cy = iy < 0 ? 0 : iy >= g->ny ? g->ny - 1 : iy;
}

static void tri_box(const surf_point *p, const surf_tri *t, double b[4])
{
	int k;

	b[0] = b[2] = p[t->v[0]].x;
	b[1] = b[3] = p[t->v[0]].y;
	for (k = 1; k < 3; k++) {
		const surf_point *q = &p[t->v[k]];

		b[0] = fmin(b[0], q->x);
		b[2] = fmax(b[2], q->x);
		b[1] = fmin(b[1], q->y);
		b[3] = fmax(b[3], q->y);
	}
}

static int grid_build(const surf_point *p, const surf_tri *tris, size_t nt,
		      const double lo[2], const double hi[2],
		      struct tri_grid *g)
{
	size_t i, total = 0;
	double w = fmax(hi[0] - lo[0], 1e-9), h = fmax(hi[1] - lo[1], 1e-9);
	double cells = fmax(1.0, (double)nt / 2.0);
	int cx0, cy0, cx1, cy1, x, y;
	uint32_t *fill;

	g->nx = (int)fmax(1.0, fmin(1024.0, ceil(sqrt(cells * w / h))));
	g->ny = (int)fmax(1.0, fmin(1024.0, ceil(cells / g->nx)));
	g->x0 = lo[0];
	g->y0 = lo[1];
	g->cw = w / g->nx;
	g->ch = h / g->ny;
	g->start = calloc((size_t)g->nx * g->ny + 1, sizeof(*g->start));
	if (!g->start)
		return -ENOMEM;
	for (i = 0; i < nt; i++) {
		double b[4];

		tri_box(p, &tris[i], b);
		cell_of(g, b[0], b[1], &cx0, &cy0);
		cell_of(g, b[2], b[3], &cx1, &cy1);
		for (y = cy0; y <= cy1; y++)
			for (x = cx0; x <= cx1; x++)
				g->start[(size_t)y * g->nx + x + 1]++;
	}
	for (i = 1; i <= (size_t)g->nx * g->ny; i++) {
		g->start[i] += g->start[i - 1];
	}
	total = g->start[(size_t)g->nx * g->ny];
	g->items = malloc((total ? total : 1) * sizeof(*g->items));
	fill = calloc((size_t)g->nx * g->ny, sizeof(*fill));
	if (!g->items || !fill) {
		free(fill);
		free(g->items);
		free(g->start);
		return -ENOMEM;
	}
	for (i = 0; i < nt; i++) {
		double b[4];

		tri_box(p, &tris[i], b);
		cell_of(g, b[0], b[1], &cx0, &cy0);
		cell_of(g, b[2], b[3], &cx1, &cy1);
		for (y = cy0; y <= cy1; y++)
			for (x = cx0; x <= cx1; x++) {
				size_t c = (size_t)y * g->nx + x;

				g->items[g->start[c] + fill[c]++] = (uint32_t)i;
			}
	}
	free(fill);
	return 0;
}

/* Linear interpolation of z at (x, y), or NAN outside every triangle. */
static double grid_z_at(const struct tri_grid *g, const surf_point *p,
			const surf_tri *tris, double x, double y)
{
	int cx, cy;
	size_t c, k;

	if (x < g->x0 - 1e-9 || y < g->y0 - 1e-9 ||
	    x > g->x0 + g->cw * g->nx + 1e-9 ||
	    y > g->y0 + g->ch * g->ny + 1e-9)
		return NAN;
	cell_of(g, x, y, &cx, &cy);
	c = (size_t)cy * g->nx + cx;
	for (k = g->start[c]; k < g->start[c + 1]; k++) {
		const surf_tri *t = &tris[g->items[k]];
		const surf_point *a = &p[t->v[0]], *b = &p[t->v[1]],
				 *d = &p[t->v[2]];
		double det = (b->x - a->x) * (d->y - a->y) -
			     (d->x - a->x) * (b->y - a->y);
		double l1, l2, l0, eps = 1e-9;

		if (fabs(det) < 1e-300)
			continue;
		l1 = ((x - a->x) * (d->y - a->y) - (d->x - a->x) * (y - a->y)) /
		     det;
		l2 = ((b->x - a->x) * (y - a->y) - (x - a->x) * (b->y - a->y)) /
		     det;
		l0 = 1.0 - l1 - l2;
		if (l0 >= -eps && l1 >= -eps && l2 >= -eps)
			return l0 * a->z + l1 * b->z + l2 * d->z;
	}
	return NAN;
}

int vw_asymmetry_compute(const surf_point *pts, size_t n_pts,
			 const surf_tri *tris, size_t n_tris, double *out,
			 double *midline_x)
{
	struct tri_grid g;
	double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
	double sa = 0, sx = 0, xm;
	uint8_t *used;
	size_t i;
	int k, rc;

	rc = check_input(pts, n_pts, tris, n_tris, NULL);
	if (rc)
		return rc;
	used = calloc(n_pts, 1);
	if (!used)
		return -ENOMEM;
	for (i = 0; i < n_tris; i++) {
		const surf_point *a = &pts[tris[i].v[0]], *b = &pts[tris[i].v[1]],
				 *c = &pts[tris[i].v[2]];
		double area = 0.5 * fabs((b->x - a->x) * (c->y - a->y) -
					 (c->x - a->x) * (b->y - a->y));

		sa += area;
		sx += area * (a->x + b->x + c->x) / 3.0;
		for (k = 0; k < 3; k++) {
			const surf_point *q = &pts[tris[i].v[k]];

			used[tris[i].v[k]] = 1;
			lo[0] = fmin(lo[0], q->x);
			lo[1] = fmin(lo[1], q->y);
			hi[0] = fmax(hi[0], q->x);
			hi[1] = fmax(hi[1], q->y);
		}
	}
	if (sa <= 0) {
		free(used);
		return VW_E_EMPTY;
	}
	xm = sx / sa;
	rc = grid_build(pts, tris, n_tris, lo, hi, &g);
	if (rc) {
		free(used);
		return rc;
	}
	for (i = 0; i < n_pts; i++) {
		double zm;

		if (!used[i]) {
			out[i] = NAN;
			continue;
		}
		zm = grid_z_at(&g, pts, tris, 2.0 * xm - pts[i].x, pts[i].y);
		out[i] = isnan(zm) ? NAN : pts[i].z - zm;
	}
	if (midline_x)
		*midline_x = xm;
	free(g.items);
	free(g.start);
	free(used);
	return 0;
}

/* A round number >= x (1, 2, 5 times a power of ten). */
static double nice_ceil(double x)
{
	double p, f;

	if (!(x > 0))
		return 1.0;
	p = pow(10.0, floor(log10(x)));
	f = x / p;
	return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * p;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static void compute_normals(vw_scene *s)
{
	size_t i;
	int k;

	for (i = 0; i < s->n_tris; i++) {
		const surf_point *a = &s->pts[s->tris[i].v[0]],
				 *b = &s->pts[s->tris[i].v[1]],
				 *c = &s->pts[s->tris[i].v[2]];
		double u[3] = { b->x - a->x, b->y - a->y, b->z - a->z };
		double w[3] = { c->x - a->x, c->y - a->y, c->z - a->z };
		/* |u x w| = twice the area: area-weighted. */
		double n[3] = { u[1] * w[2] - u[2] * w[1],
				u[2] * w[0] - u[0] * w[2],
				u[0] * w[1] - u[1] * w[0] };

		for (k = 0; k < 3; k++) {
			float *d = &s->normals[3 * s->tris[i].v[k]];

			d[0] += (float)n[0];
			d[1] += (float)n[1];
			d[2] += (float)n[2];
		}
	}
	for (i = 0; i < s->n_pts; i++) {
		float *d = &s->normals[3 * i];
		double l = sqrt((double)d[0] * d[0] + (double)d[1] * d[1] +
				(double)d[2] * d[2]);

		if (l > 0) {
			d[0] = (float)(d[0] / l);
			d[1] = (float)(d[1] / l);
			d[2] = (float)(d[2] / l);
		}
	}
}

int vw_scene_new(const surf_point *pts, size_t n_pts, const surf_tri *tris,
		 size_t n_tris, size_t *bad, vw_scene **out)
{
	vw_scene *s;
	double *tmp = NULL;
	size_t i, n_a = 0;
	int k, rc;

	rc = check_input(pts, n_pts, tris, n_tris, bad);
	if (rc)
		return rc;
	s = calloc(1, sizeof(*s));
	if (!s)
		return -ENOMEM;
	s->n_pts = n_pts;
	s->n_tris = n_tris;
	s->pts = malloc(n_pts * sizeof(*s->pts));
	s->tris = malloc(n_tris * sizeof(*s->tris));
	s->normals = calloc(3 * n_pts, sizeof(*s->normals));
	s->asym = malloc(n_pts * sizeof(*s->asym));
	tmp = malloc(n_pts * sizeof(*tmp));
	if (!s->pts || !s->tris || !s->normals || !s->asym || !tmp) {
		rc = -ENOMEM;
		goto err_free;
	}
	memcpy(s->pts, pts, n_pts * sizeof(*pts));
	memcpy(s->tris, tris, n_tris * sizeof(*tris));
	for (k = 0; k < 3; k++) {
		s->lo[k] = INFINITY;
		s->hi[k] = -INFINITY;
	}
	for (i = 0; i < n_tris; i++) {
		const surf_point *a = &pts[tris[i].v[0]], *b = &pts[tris[i].v[1]],
				 *c = &pts[tris[i].v[2]];

		s->area_xy += 0.5 * fabs((b->x - a->x) * (c->y - a->y) -
					 (c->x - a->x) * (b->y - a->y));
		for (k = 0; k < 3; k++) {
			const surf_point *q = &pts[tris[i].v[k]];

			s->lo[0] = fmin(s->lo[0], q->x);
			s->lo[1] = fmin(s->lo[1], q->y);
			s->lo[2] = fmin(s->lo[2], q->z);
			s->hi[0] = fmax(s->hi[0], q->x);
			s->hi[1] = fmax(s->hi[1], q->y);
			s->hi[2] = fmax(s->hi[2], q->z);
		}
	}
	for (k = 0; k < 3; k++)
		s->centre[k] = 0.5 * (s->lo[k] + s->hi[k]);
	s->radius = 0.5 * sqrt((s->hi[0] - s->lo[0]) * (s->hi[0] - s->lo[0]) +
			       (s->hi[1] - s->lo[1]) * (s->hi[1] - s->lo[1]) +
			       (s->hi[2] - s->lo[2]) * (s->hi[2] - s->lo[2]));
	if (!(s->radius > 0)) {
		rc = VW_E_EMPTY;
		goto err_free;
	}
	compute_normals(s);
	rc = vw_asymmetry_compute(pts, n_pts, tris, n_tris, s->asym,
				  &s->midline_x);
	if (rc)
		goto err_free;

	s->range[VW_COLOR_DEPTH][0] = s->lo[2];
	s->range[VW_COLOR_DEPTH][1] = s->hi[2];
	/* Asymmetry: symmetric about 0, the 98th percentile of |a| rounded
	 * up, so one stray point does not wash the map out. */
	for (i = 0; i < n_pts; i++)
		if (!isnan(s->asym[i]))
			tmp[n_a++] = fabs(s->asym[i]);
	if (n_a) {
		double m;

		qsort(tmp, n_a, sizeof(*tmp), cmp_double);
		m = tmp[(size_t)floor(0.98 * (double)(n_a - 1))];
		m = nice_ceil(fmax(m, 0.5));
		s->range[VW_COLOR_ASYMMETRY][0] = -m;
		s->range[VW_COLOR_ASYMMETRY][1] = m;
	} else {
		s->range[VW_COLOR_ASYMMETRY][0] = -1;
		s->range[VW_COLOR_ASYMMETRY][1] = 1;
	}
	free(tmp);
	*out = s;
	return 0;

err_free:
	free(tmp);
	vw_scene_free(s);
	return rc;
}

void vw_scene_free(vw_scene *s)
{
	if (!s)
		return;
	free(s->pts);
	free(s->tris);
	free(s->normals);
	free(s->asym);
	free(s);
}

void vw_scene_bounds(const vw_scene *s, double lo[3], double hi[3])
{
	memcpy(lo, s->lo, sizeof(s->lo));
	memcpy(hi, s->hi, sizeof(s->hi));
}

double vw_scene_area_xy(const vw_scene *s)
{
	return s->area_xy;
}

const double *vw_scene_asymmetry(const vw_scene *s, double *midline_x)
{
	if (midline_x)
		*midline_x = s->midline_x;
	return s->asym;
}

void vw_scene_range(const vw_scene *s, enum vw_color_mode mode, double *lo,
		    double *hi)
{
	if ((unsigned)mode >= VW_COLOR_N_MODES)
		mode = VW_COLOR_DEPTH;
	*lo = s->range[mode][0];
	*hi = s->range[mode][1];
}

/* Our own anchor colours, interpolated linearly in sRGB. */
static const float depth_anchors[][3] = {
	{ 0.10f, 0.12f, 0.45f }, { 0.10f, 0.45f, 0.80f },
	{ 0.15f, 0.70f, 0.65f }, { 0.55f, 0.80f, 0.30f },
	{ 0.95f, 0.80f, 0.20f }, { 0.85f, 0.30f, 0.15f },
};
static const float asym_anchors[][3] = {
	{ 0.15f, 0.25f, 0.75f }, { 0.55f, 0.70f, 0.95f },
	{ 0.95f, 0.95f, 0.95f }, { 0.95f, 0.65f, 0.50f },
	{ 0.75f, 0.15f, 0.15f },
};

void vw_colormap(enum vw_color_mode mode, double t, float rgb[3])
{
	const float(*a)[3] = mode == VW_COLOR_ASYMMETRY ? asym_anchors
						       : depth_anchors;
	int n = mode == VW_COLOR_ASYMMETRY ? 5 : 6, i, k;
	double f;

	if (!(t >= 0))
		t = 0;
	if (t > 1)
		t = 1;
	f = t * (n - 1);
	i = (int)floor(f);
	if (i >= n - 1)
		i = n - 2;
	f -= i;
	for (k = 0; k < 3; k++)
		rgb[k] = (float)((1 - f) * a[i][k] + f * a[i + 1][k]);
}
