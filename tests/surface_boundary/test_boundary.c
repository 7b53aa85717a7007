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
#include "tests/check.h"

static int failures;


/* Simple, CCW, every point (but the deleted) inside or on. */
static void check_valid(const char *what, const surf_point *p, size_t n,
			const uint32_t *del, size_t n_del, const uint32_t *idx,
			size_t h)
{
	unsigned char *skip = calloc(n + 1, 1);
	size_t k, sa, sb, outside = 0, first = 0;
	int rc = surf_boundary_check(p, n, idx, h, &sa, &sb);

	CHECK_COUNT(rc == 0, "%s: not simple/CCW: %s (segments %zu, %zu of %zu)", what,
	      surf_strerror(rc), sa, sb, h);
	CHECK_COUNT(poly_area(p, idx, h) > 0, "%s: area not positive", what);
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
	CHECK_COUNT(outside == 0, "%s: %zu points outside, first %zu (%g, %g)", what,
	      outside, first, p[first].x, p[first].y);
	free(skip);
}

static uint32_t *gen(const lat *l, const surf_boundary_opts *o, size_t *h,
		     surf_boundary_report *rep)
{
	uint32_t *idx = malloc(surf_boundary_bound(l->n) * sizeof(*idx));
	int rc = surf_boundary_generate(l->pts, l->n, NULL, 0, o, idx,
					surf_boundary_bound(l->n), h, rep);

	CHECK_COUNT(rc == 0, "generate: %s", surf_strerror(rc));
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
	CHECK_COUNT(bad == 0,
	      "%s: %zu positions of the gap rows %g..%g cols %g..%g are inside, "
	      "first (row %g, col %g)", what, bad, r0, r1, c0, c1, br, bc);
}

static void check_area(const char *what, const lat *l, const uint32_t *idx,
		       size_t h, double tol)
{
	double a = poly_area(l->pts, idx, h), t = lat_area(l);

	CHECK_COUNT(fabs(a - t) <= tol * t, "%s: area %g, true region %g (%.1f%%)",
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
			CHECK_COUNT(rep.n_enclosed >= (size_t)(bulge > 1 ? 2 : 1),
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
				CHECK_COUNT(rc == 0, "%s: %s", what, surf_strerror(rc));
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
		CHECK_COUNT(rc == 0, "deleted: %s", surf_strerror(rc));
		if (rc == 0) {
			size_t k;

			check_valid(name, l.pts, l.n, del, 2, b, h);
			for (k = 0; k < h; k++)
				CHECK_COUNT(b[k] != del[0] && b[k] != del[1],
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

		CHECK_COUNT(surf_boundary_generate(p, 2, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_TOO_FEW, "two points");
		CHECK_COUNT(surf_boundary_generate(p, 4, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_COLLINEAR, "collinear");
		CHECK_COUNT(surf_boundary_generate(q, 3, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_NONFINITE, "NaN");
		q[2].x = -1e200;
		CHECK_COUNT(surf_boundary_generate(q, 3, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      -ERANGE, "huge");
		CHECK_COUNT(surf_boundary_generate(d, 4, NULL, 0, NULL, idx, 64, &h, NULL) ==
		      SURF_E_TOO_FEW, "three coincident and one more: two distinct");
		del[0] = 9;
		CHECK_COUNT(surf_boundary_generate(sq, 4, del, 1, NULL, idx, 64, &h, NULL) ==
		      SURF_E_INDEX, "deleted index out of range");
		CHECK_COUNT(surf_boundary_generate(sq, 4, NULL, 0, NULL, idx, 2, &h, NULL) ==
		      SURF_E_CAPACITY, "capacity");
		CHECK_COUNT(surf_boundary_check(sq, 4, bow, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 0 && b == 2, "bow tie: segments %zu, %zu", a, b);
		CHECK_COUNT(surf_boundary_check(sq, 4, cw, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 4, "clockwise");
		CHECK_COUNT(surf_boundary_check(sq, 4, rep3, 4, &a, &b) == SURF_E_BOUNDARY &&
		      a == 1 && b == 3, "repeated vertex: %zu, %zu", a, b);
		CHECK_COUNT(surf_boundary_check(sq, 3, bow, 4, &a, &b) == SURF_E_INDEX,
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
		CHECK_COUNT(rc == SURF_E_DUPLICATE, "dup: %s", surf_strerror(rc));
	} else {
		CHECK_COUNT(rc == 0, "%s: %s", name, surf_strerror(rc));
	}
	if (rc == 0 && strcmp(name, "labels_two_parts")) {
		double a = poly_area(l.pts, idx, h);

		check_valid(name, l.pts, l.n, NULL, 0, idx, h);
		CHECK_COUNT(fabs(a - truth) <= 1e-9 * truth, "%s: area %.12g, truth %.12g",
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

		CHECK_COUNT(surf_boundary_check(l.pts, l.n, idx, h, NULL, NULL) == 0,
		      "two parts: not simple");
		for (k = 0; k < l.n; k++) {
			int side = poly_side(l.pts, idx, h, l.pts[k].x, l.pts[k].y);

			if (l.labels[2 * k + 1] < 15)
				in_big += side >= 0;
			else
				in_small += side >= 0;
		}
		CHECK_COUNT(in_big == 300 && in_small == 0, "two parts: %zu, %zu inside",
		      in_big, in_small);
	}
	(void)r;
	free(idx);
	lat_free(&l);
	return 0;
}

/* ------------------------------------------ depth jumps in the lattice */

/*
 * A 40 x 30 lattice, 10 mm spacing, on a curved back (z = -1300 +
 * 0.002 x^2: the back's own slope stretches the spacing gradually, by up to
 * 1.4 times at the sides). Columns 24..29 are an "arm" whose depth is
 * JUMP_MM in front of the torso (columns 0..23) beside it, with adjacent
 * labels. In `labels_jump_arm` the arm joins the torso at the "shoulder":
 * from row 28 its offset falls by 10 mm a row to 0 at row 34 and above;
 * in `labels_jump_fragment` it is JUMP_MM on every row (a fragment joined
 * to nothing).
 */
#define JUMP_MM 60.0
#define JUMP_ROWS 40
#define JUMP_COLS 30
#define JUMP_ARM 24 /* first arm column */

static double jump_offset(int r, int shoulder)
{
	if (!shoulder || r <= 28)
		return JUMP_MM;
	return r >= 34 ? 0 : JUMP_MM - 10.0 * (r - 28);
}

/* Do points a and b lie on either side of the seam where it is a jump
 * (offset >= 40 mm at both rows)? */
static int jump_across(const lat *l, uint32_t a, uint32_t b, int shoulder)
{
	int ca = l->labels[2 * a + 1], cb = l->labels[2 * b + 1];
	int ra = l->labels[2 * a], rb = l->labels[2 * b];

	if ((ca < JUMP_ARM) == (cb < JUMP_ARM))
		return 0;
	return jump_offset(ra, shoulder) >= 40 && jump_offset(rb, shoulder) >= 40;
}

/* Boundary segments and triangles of the constrained McLain across the
 * jump, for the boundary from labels with the given jump factor. */
static void jump_run(const char *name, lat *l, int shoulder, double factor,
		     size_t *seg_across, size_t *tri_across,
		     surf_labels_report *rep, uint32_t *idx, size_t *h)
{
	surf_labels_opts o = { factor };
	surf_mclain_opts mo = { 0 };
	surf_mclain *m = NULL;
	surf_tri *t;
	size_t nt = 0, k;
	int rc;

	*seg_across = *tri_across = 0;
	rc = surf_boundary_from_labels_ex(l->pts, l->labels, l->n, &o, idx, l->n,
					  h, rep);
	CHECK_COUNT(rc == 0, "%s: %s", name, surf_strerror(rc));
	if (rc)
		return;
	for (k = 0; k < *h; k++)
		*seg_across += jump_across(l, idx[k], idx[(k + 1) % *h], shoulder);
	t = malloc(surf_mclain_bound(l->n) * sizeof(*t));
	CHECK_COUNT(t && surf_mclain_new(l->n, &m) == 0, "%s: mclain_new", name);
	mo.boundary = idx;
	mo.n_boundary = *h;
	rc = surf_mclain_run(m, l->pts, l->n, &mo, t, surf_mclain_bound(l->n), &nt,
			     NULL);
	CHECK_COUNT(rc == 0, "%s: mclain: %s", name, surf_strerror(rc));
	for (k = 0; rc == 0 && k < nt; k++) {
		const uint32_t *v = t[k].v;

		*tri_across += jump_across(l, v[0], v[1], shoulder) ||
			       jump_across(l, v[1], v[2], shoulder) ||
			       jump_across(l, v[2], v[0], shoulder);
	}
	surf_mclain_free(m);
	free(t);
}

static int run_jump_case(const char *name)
{
	int shoulder, r;
	lat l;
	uint32_t *idx;
	size_t h = 0, k, seg, tri, seg0, tri0, n_arm = 0;
	surf_labels_report rep, rep0;

	if (!strcmp(name, "labels_jump_arm"))
		shoulder = 1;
	else if (!strcmp(name, "labels_jump_fragment"))
		shoulder = 0;
	else
		return -1;
	lat_new(&l, JUMP_ROWS, JUMP_COLS);
	lat_fill(&l, 0, 0, JUMP_ROWS - 1, JUMP_COLS - 1, 1);
	l.sx = l.sy = 10;
	l.warp = 0.4;
	l.jitter = 0.05;
	lat_build(&l);
	for (k = 0; k < l.n; k++) {
		surf_point *p = &l.pts[k];

		p->z = -1300 + 0.002 * (p->x - 120) * (p->x - 120);
		if (l.labels[2 * k + 1] >= JUMP_ARM) {
			p->z += jump_offset(l.labels[2 * k], shoulder);
			n_arm++;
		}
	}
	idx = malloc(l.n * sizeof(*idx));
	{
		surf_labels_opts bad = { 0.5 };

		CHECK_COUNT(surf_boundary_from_labels_ex(l.pts, l.labels, l.n, &bad, idx,
						   l.n, &h, NULL) == -EINVAL,
		      "%s: jump factor 0.5 accepted", name);
	}
	/* label adjacency only (the old contour): the jump is bridged */
	jump_run(name, &l, shoulder, -1, &seg0, &tri0, &rep0, idx, &h);
	CHECK_COUNT(rep0.n_cut == 0 && rep0.n_left_out == 0 && tri0 > 0,
	      "%s: without the 3-D test: %zu cut, %zu left out, %zu segments, "
	      "%zu triangles across", name, rep0.n_cut, rep0.n_left_out, seg0, tri0);
	jump_run(name, &l, shoulder, 0, &seg, &tri, &rep, idx, &h);
	CHECK_COUNT(seg == 0 && tri == 0, "%s: %zu segments, %zu triangles across the jump",
	      name, seg, tri);
	CHECK_COUNT(fabs(rep.spacing - 10) < 1.5, "%s: spacing %g", name, rep.spacing);
	/* only seam pairs are cut (the back's slope is not a jump): the
	 * fragment's 40 horizontal and 2 x 39 diagonal ones; the arm's on
	 * rows 0..29 at least and 0..31 at most (offset 30 mm, the first
	 * above 2.5 x spacing) */
	CHECK_COUNT(shoulder ? rep.n_cut >= 30 + 2 * 29 && rep.n_cut <= 32 + 2 * 32 :
			 rep.n_cut == 40 + 2 * 39,
	      "%s: %zu pairs cut", name, rep.n_cut);
	if (h) {
		size_t in_torso = 0, in_arm = 0, out_arm = 0;

		CHECK_COUNT(surf_boundary_check(l.pts, l.n, idx, h, NULL, NULL) == 0,
		      "%s: not a simple CCW polygon", name);
		for (k = 0; k < l.n; k++) {
			int side = poly_side(l.pts, idx, h, l.pts[k].x, l.pts[k].y);

			if (l.labels[2 * k + 1] < JUMP_ARM)
				in_torso += side >= 0;
			else if (side >= 0)
				in_arm++;
			else
				out_arm++;
		}
		CHECK_COUNT(in_torso == l.n - n_arm, "%s: %zu of %zu torso points inside",
		      name, in_torso, l.n - n_arm);
		if (shoulder) {
			/* the arm is kept; the polygon goes into the gap up
			 * to where the seam becomes continuous */
			CHECK_COUNT(in_arm == n_arm && rep.n_left_out == 0 &&
			      rep.n_pieces_dropped == 0,
			      "%s: %zu of %zu arm points inside, %zu left out", name,
			      in_arm, n_arm, rep.n_left_out);
			for (r = 0; r <= 30; r++) {
				double x0, y0, x1, y1;

				lat_pos(&l, r, JUMP_ARM - 1, &x0, &y0);
				lat_pos(&l, r, JUMP_ARM, &x1, &y1);
				CHECK_COUNT(poly_side(l.pts, idx, h, (x0 + x1) / 2,
						(y0 + y1) / 2) < 0,
				      "%s: row %d: the gap is inside", name, r);
			}
		} else {
			CHECK_COUNT(out_arm == n_arm && rep.n_left_out == n_arm &&
			      rep.n_pieces_dropped == 1,
			      "%s: %zu of %zu arm points outside, report %zu "
			      "left out, %zu pieces dropped", name, out_arm, n_arm,
			      rep.n_left_out, rep.n_pieces_dropped);
		}
		printf("%s: %zu points, %zu pairs cut, %zu left out, %zu vertices; "
		       "without the 3-D test %zu segments and %zu triangles "
		       "across the jump, now %zu and %zu\n",
		       name, l.n, rep.n_cut, rep.n_left_out, h, seg0, tri0, seg, tri);
	}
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
	CHECK_COUNT(f != NULL, "%s: cannot open", path);
	if (!f)
		return 0;
	rc = surf_points_read(f, path, &p, &n, err, sizeof(err));
	fclose(f);
	CHECK_COUNT(rc == 0, "%s", err);
	snprintf(lp, sizeof(lp), "%s.labels", path);
	f = fopen(lp, "r");
	CHECK_COUNT(f != NULL, "%s: cannot open", lp);
	if (!f || rc)
		return 0;
	rc = surf_labels_read(f, lp, n, &lab, err, sizeof(err));
	fclose(f);
	CHECK_COUNT(rc == 0, "%s", err);
	a = malloc(n * sizeof(*a));
	b = malloc(n * sizeof(*b));
	CHECK_COUNT(surf_boundary_from_labels(p, lab, n, a, n, &ha) == 0, "labels");
	CHECK_COUNT(surf_boundary_generate(p, n, NULL, 0, NULL, b, n, &hb, &rep) == 0,
	      "thesis");
	if (ha && hb) {
		double aa = poly_area(p, a, ha), ab = poly_area(p, b, hb);

		check_valid("fixture labels", p, n, NULL, 0, a, ha);
		check_valid("fixture thesis", p, n, NULL, 0, b, hb);
		CHECK_COUNT(fabs(ab - aa) <= 0.02 * aa,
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
	    run_labels_case(argv[1]) < 0 && run_jump_case(argv[1]) < 0 &&
	    run_fixture_case(argv[1], argc > 2 ? argv[2] : NULL) < 0) {
		fprintf(stderr, "unknown case %s\n", argv[1]);
		return 2;
	}
	return failures ? 1 : 0;
}
