/*
 * surface.boundary.*: boundary generation (thesis 3.5.3 and what we add)
 * and the boundary from labels. Usage: test_boundary CASE [FILE]
 * Every result is checked independently of the library: simple and
 * counter-clockwise (surf_boundary_check, plus an area sign here), every
 * point inside or on it (winding number in long double), and for lattices
 * the area against the true region and concavities left outside.
 */
#include "lattice.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures;

#define CHECK(cond, ...)                                                   \
	do {                                                               \
		if (!(cond)) {                                             \
			fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, \
				__LINE__, #cond);                          \
			fprintf(stderr, __VA_ARGS__);                      \
			fputc('\n', stderr);                               \
			failures++;                                        \
		}                                                          \
	} while (0)

/* Simple, CCW, every point (but the deleted) inside or on. */
static void check_valid(const char *what, const surf_point *p, size_t n,
			const uint32_t *del, size_t n_del, const uint32_t *idx,
			size_t h)
{
	unsigned char *skip = calloc(n + 1, 1);
	size_t k, sa, sb, outside = 0, first = 0;
	int rc = surf_boundary_check(p, n, idx, h, &sa, &sb);

	CHECK(rc == 0, "%s: not simple/CCW: %s (segments %zu, %zu of %zu)", what,
	      surf_strerror(rc), sa, sb, h);
	CHECK(poly_area(p, idx, h) > 0, "%s: area not positive", what);
	for (k = 0; k < n_del; k++)
		skip[del[k]] = 1;
	for (k = 0; k < n; k++) {
		if (skip[k])
			continue;
		if (poly_side(p, idx, h, p[k].x, p[k].y) < 0) {
			if (!outside)
				first = k;
			outside++;
		}
	}
	CHECK(outside == 0, "%s: %zu points outside, first %zu (%g, %g)", what,
	      outside, first, p[first].x, p[first].y);
	free(skip);
}

static uint32_t *gen(const lat *l, const surf_boundary_opts *o, size_t *h,
		     surf_boundary_report *rep)
{
	uint32_t *idx = malloc(surf_boundary_bound(l->n) * sizeof(*idx));
	int rc = surf_boundary_generate(l->pts, l->n, NULL, 0, o, idx,
					surf_boundary_bound(l->n), h, rep);

	CHECK(rc == 0, "generate: %s", surf_strerror(rc));
	if (rc) {
		free(idx);
		return NULL;
	}
	return idx;
}

/* The missing dots [r0,r1] x [c0,c1] form a concavity: every position of
 * a missing dot, and every half-way position between two of them, must lie
 * outside the polygon (no segment cuts across it). */
static void check_gap(const char *what, const lat *l, const uint32_t *idx,
		      size_t h, double r0, double c0, double r1, double c1)
{
	size_t bad = 0;
	double r, c, br = 0, bc = 0;

	for (r = r0; r <= r1 + 1e-9; r += 0.5)
		for (c = c0; c <= c1 + 1e-9; c += 0.5) {
			double x, y;

			lat_pos(l, r, c, &x, &y);
			if (poly_side(l->pts, idx, h, x, y) >= 0) {
				if (!bad) {
					br = r;
					bc = c;
				}
				bad++;
			}
		}
	CHECK(bad == 0,
	      "%s: %zu positions of the gap rows %g..%g cols %g..%g are inside, "
	      "first (row %g, col %g)", what, bad, r0, r1, c0, c1, br, bc);
}

static void check_area(const char *what, const lat *l, const uint32_t *idx,
		       size_t h, double tol)
{
	double a = poly_area(l->pts, idx, h), t = lat_area(l);

	CHECK(fabs(a - t) <= tol * t, "%s: area %g, true region %g (%.1f%%)",
	      what, a, t, 100 * (a - t) / t);
}

/* ------------------------------------------------------------- shapes */

static void shape_rect(lat *l, int rows, int cols)
{
	lat_new(l, rows, cols);
	lat_fill(l, 0, 0, rows - 1, cols - 1, 1);
}

/* The back: torso, waist, arms with gaps beside them, neck. */
static void shape_back(lat *l)
{
	int r;

	lat_new(l, 50, 44);
	for (r = 0; r < 50; r++) {
		/* waist: the torso is narrower around row 20 */
		double w = 3.0 * exp(-(r - 20.0) * (r - 20.0) / 60.0);
		int in = (int)lround(w);

		if (r < 44)
			lat_fill(l, r, 8 + in, r, 35 - in, 1);
		if (r >= 6 && r < 36) { /* arms, gap of 3 columns at least */
			lat_fill(l, r, 0, r, 4, 1);
			lat_fill(l, r, 39, r, 43, 1);
		}
		if (r >= 36 && r < 44) /* shoulders join the arms */
			lat_fill(l, r, 0, r, 43, 1);
		if (r >= 44) /* neck */
			lat_fill(l, r, 17, r, 26, 1);
	}
}

static int run_lattice_case(const char *name)
{
	surf_boundary_report rep;
	surf_boundary_opts o;
	lat l;
	uint32_t *idx;
	size_t h;

	memset(&o, 0, sizeof(o));
	if (!strcmp(name, "rect")) {
		shape_rect(&l, 50, 40);
		l.warp = 0.4;
		l.jitter = 0.08;
		lat_build(&l);
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			check_area(name, &l, idx, h, 0.01);
		}
	} else if (!strcmp(name, "notch") || !strcmp(name, "notch_narrow") ||
		   !strcmp(name, "notch_thesis_only")) {
		/* a notch from the top: 3 columns (or 1: a 2-spacing gap) */
		int w = !strcmp(name, "notch_narrow") ? 1 : 3;

		shape_rect(&l, 40, 30);
		lat_fill(&l, 30, 14, 39, 14 + w - 1, 0);
		l.warp = 0.3;
		l.jitter = 0.05;
		lat_build(&l);
		o.thesis_only = !strcmp(name, "notch_thesis_only");
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			if (!o.thesis_only) {
				check_area(name, &l, idx, h, 0.015);
				check_gap(name, &l, idx, h, 30, 14, 39, 14 + w - 1);
			}
		}
	} else if (!strcmp(name, "waist")) {
		int r;

		shape_rect(&l, 50, 36);
		for (r = 0; r < 50; r++) {
			int in = (int)lround(5.0 * exp(-(r - 25.0) * (r - 25.0) / 80.0));

			lat_fill(&l, r, 0, r, in - 1, 0);
			lat_fill(&l, r, 36 - in, r, 35, 0);
		}
		l.warp = 0.3;
		l.jitter = 0.05;
		lat_build(&l);
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			check_area(name, &l, idx, h, 0.015);
			check_gap(name, &l, idx, h, 22, 0, 28, 2);
			check_gap(name, &l, idx, h, 22, 33, 28, 35);
		}
	} else if (!strcmp(name, "arms") || !strcmp(name, "back")) {
		shape_back(&l);
		if (!strcmp(name, "arms")) /* no waist, no neck */
			lat_fill(&l, 0, 5, 35, 7, 0), lat_fill(&l, 0, 36, 35, 38, 0),
				lat_fill(&l, 0, 8, 43, 35, 1),
				lat_fill(&l, 44, 0, 49, 43, 1);
		l.warp = 0.4;
		l.jitter = 0.06;
		lat_build(&l);
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			check_area(name, &l, idx, h, 0.02);
			check_gap(name, &l, idx, h, 0, 5, 34, 7);
			check_gap(name, &l, idx, h, 0, 36, 34, 38);
			if (!strcmp(name, "back")) {
				check_gap(name, &l, idx, h, 45, 0, 49, 15);
				check_gap(name, &l, idx, h, 45, 28, 49, 43);
			}
		}
	} else {
		lat_free(&l);
		return -1;
	}
	if (idx && getenv("DUMP")) {
		size_t k;

		for (k = 0; k < h; k++)
			printf("(%d,%d)%s", l.labels[2 * idx[k]],
			       l.labels[2 * idx[k] + 1], k + 1 < h ? " " : "\n");
	}
	if (idx)
		printf("%s: %zu points, grid %ux%u, %zu vertices (%zu before the "
		       "angle constraint), %zu repaired, %zu enclosed, %zu traced, "
		       "%zu smoothed, %zu kept, fallback %d, spacing %.3f\n",
		       name, l.n, rep.rows, rep.cols, h, rep.n_preliminary,
		       rep.n_repaired, rep.n_enclosed, rep.n_traced,
		       rep.n_smoothed, rep.n_kept, rep.fallback, rep.spacing);
	free(idx);
	lat_free(&l);
	return 0;
}


/* ---------------------------------------------- thesis figure cases */

static void report_line(const char *name, size_t n, size_t h,
			const surf_boundary_report *r)
{
	printf("%s: %zu points, grid %ux%u, %zu vertices, %zu repaired, %zu "
	       "enclosed, %zu traced, %zu smoothed, fallback %d\n", name, n,
	       r->rows, r->cols, h, r->n_repaired, r->n_enclosed, r->n_traced,
	       r->n_smoothed, r->fallback);
}

static int run_figure_case(const char *name)
{
	surf_boundary_report rep;
	surf_boundary_opts o;
	lat l;
	uint32_t *idx = NULL;
	size_t h = 0;
	int r;

	memset(&o, 0, sizeof(o));
	if (!strcmp(name, "fig3_17_coarse") || !strcmp(name, "fig3_17_fine")) {
		/* too small (or too large) a resolution: the walk crosses
		 * itself; the result must still be simple and enclose all */
		shape_back(&l);
		l.warp = 0.3;
		l.jitter = 0.05;
		lat_build(&l);
		o.rows = !strcmp(name, "fig3_17_coarse") ? 3 : 120;
		o.cols = !strcmp(name, "fig3_17_coarse") ? 4 : 110;
		idx = gen(&l, &o, &h, &rep);
		if (idx)
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
	} else if (!strcmp(name, "fig3_19") || !strcmp(name, "fig3_20")) {
		/* a bulging right side: with a coarse grid the block extremes
		 * leave points between them outside; step 5 must enclose them
		 * (one per segment for 3.19, several, recursively, for 3.20) */
		int bulge = !strcmp(name, "fig3_19") ? 1 : 3;

		shape_rect(&l, 16, 12);
		for (r = 4; r < 12; r++)
			lat_fill(&l, r, 12, r, 11 + (r >= 6 && r < 10 ? bulge : 1), 1);
		lat_free(&l);
		shape_rect(&l, 16, 16);
		lat_fill(&l, 0, 12, 15, 15, 0);
		for (r = 3; r < 13; r++) {
			int w = (int)lround(bulge * sin((r - 3) * M_PI / 9.0));

			lat_fill(&l, r, 12, r, 11 + w, 1);
		}
		lat_build(&l);
		o.rows = 3;
		o.cols = 3;
		o.thesis_only = 1;
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			CHECK(rep.n_enclosed >= (size_t)(bulge > 1 ? 2 : 1),
			      "%s: %zu points enclosed by step 5", name,
			      rep.n_enclosed);
		}
	} else if (!strcmp(name, "fig3_22")) {
		/* no point in the top-right corner block */
		shape_rect(&l, 30, 30);
		for (r = 20; r < 30; r++)
			lat_fill(&l, r, 30 - (r - 20) * 1 - 1, r, 29, 0);
		lat_fill(&l, 24, 18, 29, 29, 0);
		lat_build(&l);
		o.rows = 6;
		o.cols = 6;
		o.thesis_only = 1;
		idx = gen(&l, &o, &h, &rep);
		if (idx)
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
		free(idx);
		o.thesis_only = 0;
		idx = gen(&l, &o, &h, &rep);
		if (idx) {
			check_valid(name, l.pts, l.n, NULL, 0, idx, h);
			check_area(name, &l, idx, h, 0.02);
		}
	} else {
		return -1;
	}
	if (idx)
		report_line(name, l.n, h, &rep);
	free(idx);
	lat_free(&l);
	return 0;
}

/* ------------------------------------------------------ random cases */

static unsigned rs;

static int rnd_int(int lo, int hi)
{
	rs = rs * 1103515245u + 12345u;
	return lo + (int)((rs >> 8) % (unsigned)(hi - lo + 1));
}

static int run_random_case(const char *name)
{
	int t, n_cases = !strcmp(name, "random_lattices") ? 150 : 300;

	if (strcmp(name, "random_lattices") && strcmp(name, "random_uniform"))
		return -1;
	rs = 12345;
	for (t = 0; t < n_cases && failures == 0; t++) {
		surf_boundary_report rep;
		surf_boundary_opts o;
		uint32_t *idx;
		size_t h;
		char what[64];
		lat l;

		memset(&o, 0, sizeof(o));
		snprintf(what, sizeof(what), "%s #%d", name, t);
		if (!strcmp(name, "random_lattices")) {
			int k, rows = rnd_int(3, 40), cols = rnd_int(3, 40);

			lat_new(&l, rows, cols);
			for (k = 0; k < rnd_int(1, 6); k++) {
				int r0 = rnd_int(0, rows - 1), c0 = rnd_int(0, cols - 1);

				lat_fill(&l, r0, c0, r0 + rnd_int(1, rows), c0 + rnd_int(1, cols), 1);
			}
			for (k = 0; k < rnd_int(0, 5); k++) {
				int r0 = rnd_int(0, rows - 1), c0 = rnd_int(0, cols - 1);

				lat_fill(&l, r0, c0, r0 + rnd_int(0, 6), c0 + rnd_int(0, 6), 0);
			}
			l.warp = rnd_int(0, 10) / 10.0;
			l.jitter = rnd_int(0, 20) / 100.0;
			l.seed = (unsigned)t;
			lat_build(&l);
		} else {
			size_t k, n = (size_t)rnd_int(3, 400);

			lat_new(&l, 1, 1);
			l.pts = malloc(n * sizeof(*l.pts));
			l.labels = malloc(2 * n * sizeof(*l.labels));
			/* some sets huge, some tiny, some nearly flat */
			double scale = t % 7 == 3 ? 1e140 : t % 7 == 5 ? 1e-140 : 1;

			for (k = 0; k < n; k++) {
				l.pts[k].x = scale * rnd_int(0, 1000000) / 1000.0;
				l.pts[k].y = scale * rnd_int(0, 1000000) / 1000.0 *
					     (t % 3 ? 1 : 0.01);
				l.pts[k].z = 0;
			}
			l.n = n;
		}
		if (rnd_int(0, 2) == 0) {
			o.rows = (unsigned)rnd_int(2, 60);
			o.cols = (unsigned)rnd_int(2, 60);
		}
		o.thesis_only = rnd_int(0, 3) == 0;
		idx = malloc((l.n + 1) * sizeof(*idx));
		{
			int rc = surf_boundary_generate(l.pts, l.n, NULL, 0, &o, idx,
							l.n, &h, &rep);

			if (rc == SURF_E_TOO_FEW || rc == SURF_E_COLLINEAR) {
				/* fine for degenerate random masks */
			} else {
				CHECK(rc == 0, "%s: %s", what, surf_strerror(rc));
				if (rc == 0)
					check_valid(what, l.pts, l.n, NULL, 0, idx, h);
			}
		}
		free(idx);
		lat_free(&l);
	}
	printf("%s: %d cases\n", name, t);
	return 0;
}

/* ---------------------------------------------- deletions and errors */

static int run_misc_case(const char *name)
{
	lat l;
	uint32_t idx[64], del[8];
	size_t h;
	int rc;

	if (!strcmp(name, "deleted")) {
		surf_boundary_report rep;
		uint32_t *b;

		shape_rect(&l, 20, 20);
		l.warp = 0.2;
		lat_build(&l);
		/* the technician deleted a corner dot and a side dot */
		del[0] = (uint32_t)l.at[0];
		del[1] = (uint32_t)l.at[10 * 20 + 19];
		b = malloc(l.n * sizeof(*b));
		rc = surf_boundary_generate(l.pts, l.n, del, 2, NULL, b, l.n, &h, &rep);
		CHECK(rc == 0, "deleted: %s", surf_strerror(rc));
		if (rc == 0) {
			size_t k;

			check_valid(name, l.pts, l.n, del, 2, b, h);
			for (k = 0; k < h; k++)
				CHECK(b[k] != del[0] && b[k] != del[1],
				      "deleted point %u is a vertex", b[k]);
		}
		free(b);
		lat_free(&l);
		return 0;
	}
	if (!strcmp(name, "errors")) {
		surf_point p[4] = { { 0, 0, 0 }, { 1, 1, 0 }, { 2, 2, 0 }, { 3, 3, 0 } };
		surf_point q[3] = { { 0, 0, 0 }, { 1, 0, 0 }, { NAN, 1, 0 } };
		surf_point d[4] = { { 0, 0, 0 }, { 0, 0, 0 }, { 1, 0, 0 }, { 0, 0, 0 } };
		surf_point sq[4] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 } };
		uint32_t bow[4] = { 0, 2, 1, 3 }, cw[4] = { 0, 3, 2, 1 };
		uint32_t rep3[4] = { 0, 1, 2, 1 };
		size_t a, b;

		CHECK(surf_boundary_generate(p, 2, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_TOO_FEW, "two points");
		CHECK(surf_boundary_generate(p, 4, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_COLLINEAR, "collinear");
		CHECK(surf_boundary_generate(q, 3, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_NONFINITE, "NaN");
		q[2].x = -1e200;
		CHECK(surf_boundary_generate(q, 3, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      -ERANGE, "huge");
		CHECK(surf_boundary_generate(d, 4, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_TOO_FEW, "three coincident and one more: two distinct");
		del[0] = 9;
		CHECK(surf_boundary_generate(sq, 4, del, 1, NULL, idx, 64, &h, NULL) ==
		      SURF_E_INDEX, "deleted index out of range");
		CHECK(surf_boundary_generate(sq, 4, NULL, 0, NULL, idx, 2, &h, NULL) ==
		      SURF_E_CAPACITY, "capacity");
		CHECK(surf_boundary_check(sq, 4, bow, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 0 && b == 2, "bow tie: segments %zu, %zu", a, b);
		CHECK(surf_boundary_check(sq, 4, cw, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 4, "clockwise");
		CHECK(surf_boundary_check(sq, 4, rep3, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 1 && b == 3, "repeated vertex: %zu, %zu", a, b);
		CHECK(surf_boundary_check(sq, 3, bow, 4, &a, &b) == SURF_E_INDEX,
		      "index out of range");
		return 0;
	}
	return -1;
}

/* ------------------------------------------------------ from labels */

static int run_labels_case(const char *name)
{
	lat l;
	uint32_t *idx;
	size_t h;
	double truth;
	int rc, r;

	if (!strcmp(name, "labels_rect")) {
		shape_rect(&l, 50, 40);
	} else if (!strcmp(name, "labels_concave")) {
		shape_back(&l);
	} else if (!strcmp(name, "labels_holes")) {
		shape_back(&l);
	} else if (!strcmp(name, "labels_dup")) {
		shape_rect(&l, 5, 5);
	} else if (!strcmp(name, "labels_two_parts")) {
		lat_new(&l, 20, 30);
		lat_fill(&l, 0, 0, 19, 14, 1);
		lat_fill(&l, 5, 18, 12, 25, 1);
	} else {
		return -1;
	}
	l.warp = 0.4;
	/* no jitter with holes: the dots that stay keep their positions */
	l.jitter = strcmp(name, "labels_holes") ? 0.05 : 0;
	lat_build(&l);
	truth = lat_area(&l);
	if (!strcmp(name, "labels_holes")) {
		/* missing dots inside do not change the outer contour */
		int holes[][2] = { { 20, 20 }, { 21, 22 }, { 30, 15 }, { 5, 12 }, { 40, 25 } };
		size_t k;

		for (k = 0; k < sizeof(holes) / sizeof(holes[0]); k++)
			l.mask[holes[k][0] * l.cols + holes[k][1]] = 0;
		lat_build(&l);
	}
	if (!strcmp(name, "labels_dup")) {
		l.labels[2 * 7] = l.labels[2 * 3];
		l.labels[2 * 7 + 1] = l.labels[2 * 3 + 1];
	}
	idx = malloc(l.n * sizeof(*idx));
	rc = surf_boundary_from_labels(l.pts, l.labels, l.n, idx, l.n, &h);
	if (!strcmp(name, "labels_dup")) {
		CHECK(rc == SURF_E_DUPLICATE, "dup: %s", surf_strerror(rc));
	} else {
		CHECK(rc == 0, "%s: %s", name, surf_strerror(rc));
	}
	if (rc == 0 && strcmp(name, "labels_two_parts")) {
		double a = poly_area(l.pts, idx, h);

		check_valid(name, l.pts, l.n, NULL, 0, idx, h);
		CHECK(fabs(a - truth) <= 1e-9 * truth, "%s: area %.12g, truth %.12g",
		      name, a, truth);
		if (!strcmp(name, "labels_concave")) {
			check_gap(name, &l, idx, h, 0, 5, 34, 7);
			check_gap(name, &l, idx, h, 45, 0, 49, 15);
		}
		printf("%s: %zu points, %zu vertices, area %.6f = truth %.6f\n", name,
		       l.n, h, a, truth);
	} else if (rc == 0) {
		/* the larger part: its points inside, the other's outside */
		size_t k, in_big = 0, in_small = 0;

		CHECK(surf_boundary_check(l.pts, l.n, idx, h, NULL, NULL) == 0,
		      "two parts: not simple");
		for (k = 0; k < l.n; k++) {
			int side = poly_side(l.pts, idx, h, l.pts[k].x, l.pts[k].y);

			if (l.labels[2 * k + 1] < 15)
				in_big += side >= 0;
			else
				in_small += side >= 0;
		}
		CHECK(in_big == 300 && in_small == 0, "two parts: %zu, %zu inside",
		      in_big, in_small);
	}
	(void)r;
	free(idx);
	lat_free(&l);
	return 0;
}

/* ------------------------------------------------- the committed back */

static int run_fixture_case(const char *name, const char *path)
{
	char lp[4096], err[512];
	surf_point *p = NULL;
	int32_t *lab = NULL;
	uint32_t *a, *b;
	size_t n = 0, ha = 0, hb = 0;
	surf_boundary_report rep;
	FILE *f;
	int rc;

	if (strcmp(name, "fixture_back"))
		return -1;
	if (!path) {
		fprintf(stderr, "fixture_back needs the path of A\n");
		return -1;
	}
	f = fopen(path, "r");
	CHECK(f != NULL, "%s: cannot open", path);
	if (!f)
		return 0;
	rc = surf_points_read(f, path, &p, &n, err, sizeof(err));
	fclose(f);
	CHECK(rc == 0, "%s", err);
	snprintf(lp, sizeof(lp), "%s.labels", path);
	f = fopen(lp, "r");
	CHECK(f != NULL, "%s: cannot open", lp);
	if (!f || rc)
		return 0;
	rc = surf_labels_read(f, lp, n, &lab, err, sizeof(err));
	fclose(f);
	CHECK(rc == 0, "%s", err);
	a = malloc(n * sizeof(*a));
	b = malloc(n * sizeof(*b));
	CHECK(surf_boundary_from_labels(p, lab, n, a, n, &ha) == 0, "labels");
	CHECK(surf_boundary_generate(p, n, NULL, 0, NULL, b, n, &hb, &rep) == 0,
	      "thesis");
	if (ha && hb) {
		double aa = poly_area(p, a, ha), ab = poly_area(p, b, hb);

		check_valid("fixture labels", p, n, NULL, 0, a, ha);
		check_valid("fixture thesis", p, n, NULL, 0, b, hb);
		CHECK(fabs(ab - aa) <= 0.02 * aa,
		      "thesis boundary area %g vs the labels' %g", ab, aa);
		printf("fixture_back: %zu points; labels: %zu vertices, %.0f mm^2; "
		       "thesis: %zu vertices, %.0f mm^2 (%+.2f%%), grid %ux%u\n", n,
		       ha, aa, hb, ab, 100 * (ab - aa) / aa, rep.rows, rep.cols);
	}
	free(a);
	free(b);
	free(p);
	free(lab);
	return 0;
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: %s CASE [FILE]\n", argv[0]);
		return 2;
	}
	if (run_lattice_case(argv[1]) < 0 && run_figure_case(argv[1]) < 0 &&
	    run_random_case(argv[1]) < 0 && run_misc_case(argv[1]) < 0 &&
	    run_labels_case(argv[1]) < 0 &&
	    run_fixture_case(argv[1], argc > 2 ? argv[2] : NULL) < 0) {
		fprintf(stderr, "unknown case %s\n", argv[1]);
		return 2;
	}
	return failures ? 1 : 0;
}
