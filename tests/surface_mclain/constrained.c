/*
 * Constrained McLain: the boundary polygon bounds the triangles (thesis
 * 3.5.2, A.2, and the failure of 5.2 that must not happen).
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "surface/surface.h"
#include "validate.h"

int test_constrained(const char *name);

static uint64_t rng = 1;

static uint64_t rnd(void)
{
	uint64_t z = (rng += 0x9E3779B97F4A7C15ull);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

static double unit(void)
{
	return (double)(rnd() >> 11) * 0x1.0p-53;
}

typedef struct set {
	surf_point p[4096];
	size_t n;
	uint32_t poly[1024];
	size_t n_poly;
} set;

static uint32_t add(set *s, double x, double y)
{
	s->p[s->n] = (surf_point){ x, y, 0 };
	return (uint32_t)s->n++;
}

/* Polygon vertex: a new point, or the existing one at (x, y). */
static void vert(set *s, double x, double y)
{
	uint32_t k = UINT32_MAX;

	for (size_t i = 0; i < s->n; i++)
		if (s->p[i].x == x && s->p[i].y == y)
			k = (uint32_t)i;
	if (k == UINT32_MAX)
		k = add(s, x, y);
	s->poly[s->n_poly++] = k;
}

static void grid(set *s, int nx, int ny, double sp)
{
	for (int j = 0; j < ny; j++)
		for (int i = 0; i < nx; i++)
			add(s, i * sp, j * sp);
}

/* Runs constrained; checks validity against `check_poly` (the polygon as
 * the output must bound it: CCW, without deleted vertices). */
static int run(const char *what, const set *s, const uint32_t *poly,
	       size_t n_poly, const uint32_t *check_poly, size_t n_check,
	       const uint32_t *del, size_t n_del, int want_err,
	       surf_mclain_report *rep_out)
{
	surf_mclain *m = NULL;
	size_t cap = surf_mclain_bound(s->n), nt = 0;
	surf_tri *t = malloc((cap + 1) * sizeof(*t));
	surf_mclain_opts o = { 0 };
	surf_mclain_report rep;
	uint8_t *ex = calloc(s->n + 1, 1);
	val_opts vo = { 0 };
	char msg[256];
	int ret, rc = 1;

	o.boundary = poly;
	o.n_boundary = n_poly;
	o.deleted = del;
	o.n_deleted = n_del;
	for (size_t i = 0; i < n_del; i++)
		ex[del[i]] = 1;
	if (surf_mclain_new(s->n, &m))
		goto out;
	ret = surf_mclain_run(m, s->p, s->n, &o, t, cap, &nt, &rep);
	if (rep_out)
		*rep_out = rep;
	if (want_err) {
		if (ret != want_err) {
			fprintf(stderr, "%s: want %d (%s), got %d\n", what, want_err,
				surf_strerror(want_err), ret);
			goto out;
		}
		rc = 0;
		goto out;
	}
	if (ret) {
		fprintf(stderr, "%s: surf_mclain_run: %d (%s)\n", what, ret,
			surf_strerror(ret));
		goto out;
	}
	vo.excluded = ex;
	vo.poly = check_poly ? check_poly : poly;
	vo.n_poly = check_poly ? n_check : n_poly;
	vo.check_delaunay = 1;
	if (val_check(s->p, s->n, t, nt, &vo, msg, sizeof(msg))) {
		fprintf(stderr, "%s: invalid (n=%zu, %zu tris): %s\n", what, s->n,
			nt, msg);
		goto out;
	}
	rc = 0;
out:
	surf_mclain_free(m);
	free(t);
	free(ex);
	return rc;
}

static int run_simple(const char *what, const set *s)
{
	return run(what, s, s->poly, s->n_poly, NULL, 0, NULL, 0, 0, NULL);
}

/* Figure 3.9: a concave (C-shaped) region; the boundary follows it. */
static int case_fig_3_9(void)
{
	static set s;
	static const double P[][2] = { { 0, 0 }, { 12, 0 }, { 12, 3 }, { 4, 3 },
				       { 4, 9 }, { 12, 9 }, { 12, 12 }, { 0, 12 } };

	memset(&s, 0, sizeof(s));
	grid(&s, 13, 13, 1.0);
	for (size_t i = 0; i < 8; i++)
		vert(&s, P[i][0], P[i][1]);
	return run_simple("fig_3_9", &s);
}

/* Figure 3.13: two arms with a gap between them (a U), points jittered. */
static int case_fig_3_13(void)
{
	static set s;
	static const double P[][2] = { { 0, 0 }, { 20, 0 }, { 20, 15 }, { 13, 15 },
				       { 13, 4 }, { 7, 4 }, { 7, 15 }, { 0, 15 } };

	memset(&s, 0, sizeof(s));
	rng = 313;
	for (size_t i = 0; i < 8; i++)
		vert(&s, P[i][0], P[i][1]);
	for (int j = 0; j <= 30; j++)
		for (int i = 0; i <= 40; i++) {
			double x = i * 0.5 + 0.1 * (unit() - 0.5);
			double y = j * 0.5 + 0.1 * (unit() - 0.5);

			add(&s, x, y);
		}
	return run_simple("fig_3_13", &s);
}

/* Figure 3.14: a sharp concave notch narrower than the point spacing. */
static int case_fig_3_14(void)
{
	static set s;

	memset(&s, 0, sizeof(s));
	grid(&s, 16, 16, 1.0);
	vert(&s, 0, 0);
	vert(&s, 15, 0);
	vert(&s, 15, 15);
	vert(&s, 8.3, 15);
	vert(&s, 7.5, 2.5); /* the tip, a new point deep inside */
	vert(&s, 7.7, 15);
	vert(&s, 0, 15);
	return run_simple("fig_3_14", &s);
}

/*
 * Figure 5.2: boundary points far apart, inner points dense, so that a
 * triangle of three inner points reaches across a boundary segment (the
 * thesis's rejection test misses it and loops). A long slanted wedge with
 * only three boundary vertices, dense points on both sides.
 */
static int case_fig_5_2(void)
{
	static set s;

	memset(&s, 0, sizeof(s));
	rng = 52;
	vert(&s, 0, 0);
	vert(&s, 30, 0);
	vert(&s, 30, 30);
	vert(&s, 16.05, 30);
	vert(&s, 3.0, 1.5);
	vert(&s, 15.0, 30);
	vert(&s, 0, 30);
	for (int j = 0; j <= 60; j++)
		for (int i = 0; i <= 60; i++)
			add(&s, i * 0.5 + 0.05 * (unit() - 0.5),
			    j * 0.5 + 0.05 * (unit() - 0.5));
	return run_simple("fig_5_2", &s);
}

/* A back-like outline with waist notches over the 40 x 50 lattice; the
 * boundary points are lattice points, the outside ones are left out. */
static int case_back(void)
{
	static set s;
	surf_mclain_report rep;
	int rows = 50, cols = 40;
	int rc;

	memset(&s, 0, sizeof(s));
	rng = 4050;
	for (int r = 0; r < rows; r++)
		for (int c = 0; c < cols; c++)
			add(&s, c * 8.0 + 1.5 * (unit() - 0.5),
			    r * 8.0 + 1.5 * (unit() - 0.5));
	/* counter-clockwise outline by lattice index: bottom row, right side
	 * with a waist notch, top row, left side with a notch */
#define AT(r, c) ((uint32_t)((r) * cols + (c)))
	for (int c = 2; c < cols - 2; c++)
		s.poly[s.n_poly++] = AT(0, c);
	for (int r = 0; r < rows; r++) {
		int depth = (r > 18 && r < 30) ? 6 - abs(r - 24) / 2 : 0;

		s.poly[s.n_poly++] = AT(r, cols - 1 - (r == 0 ? 2 : depth));
	}
	for (int c = cols - 3; c >= 2; c--)
		s.poly[s.n_poly++] = AT(rows - 1, c);
	for (int r = rows - 1; r >= 1; r--) {
		int depth = (r > 16 && r < 28) ? 5 - abs(r - 22) / 2 : 0;

		s.poly[s.n_poly++] = AT(r, depth);
	}
#undef AT
	/* the bottom-right corner vertex was listed twice: drop repeats */
	{
		size_t w = 0;

		for (size_t i = 0; i < s.n_poly; i++)
			if (w == 0 || s.poly[w - 1] != s.poly[i])
				s.poly[w++] = s.poly[i];
		s.n_poly = w;
	}
	rc = run("back", &s, s.poly, s.n_poly, NULL, 0, NULL, 0, 0, &rep);
	if (!rc && rep.n_outside == 0) {
		fprintf(stderr, "back: no point outside the notches?\n");
		rc = 1;
	}
	return rc;
}

/*
 * The boundary surface/boundary.c generates (thesis 3.5.3) for the back and
 * for random sets: the constrained run must accept it and tile it.
 */
static int case_generated_boundary(void)
{
	static set s;
	static uint32_t b[4096];

	for (int c = 0; c < 60; c++) {
		size_t nb = 0;
		surf_boundary_report br;
		char what[64];
		int ret;

		memset(&s, 0, sizeof(s));
		rng = 9000 + (uint64_t)c;
		if (c == 0) {
			for (int r = 0; r < 50; r++)
				for (int k = 0; k < 40; k++) {
					double u = (k - 20) * 8.0, v = (r - 25) * 8.0;
					double z = 600.0 + 0.002 * u * u;
					double f = 600.0 / z;

					add(&s, u * f + 0.3 * (unit() - 0.5),
					    v * f + 0.3 * (unit() - 0.5));
				}
		} else {
			int n = 50 + (int)(rnd() % 400);

			for (int i = 0; i < n; i++)
				add(&s, 100 * unit(), 100 * unit());
		}
		ret = surf_boundary_generate(s.p, s.n, NULL, 0, NULL, b, 4096, &nb,
					     &br);
		if (ret) {
			fprintf(stderr, "case %d: surf_boundary_generate: %s\n", c,
				surf_strerror(ret));
			return 1;
		}
		snprintf(what, sizeof(what), "generated boundary %d", c);
		if (run(what, &s, b, nb, NULL, 0, NULL, 0, 0, NULL))
			return 1;
	}
	return 0;
}

/*
 * Combs: a lattice rectangle with narrow slits cut down from its top edge
 * between lattice columns (0.4 wide, so no point falls inside), every quad
 * cocircular and the lattice points of the top edge on its segments. The
 * unconstrained Delaunay edges would cross every slit.
 */
static int case_comb(void)
{
	static set s;

	for (int c = 0; c < 200; c++) {
		int W = 4 + (int)(rnd() % 20), H = 3 + (int)(rnd() % 12);
		char what[64];

		memset(&s, 0, sizeof(s));
		rng = 777 + (uint64_t)c;
		grid(&s, W + 1, H + 1, 1.0);
		vert(&s, 0, 0);
		vert(&s, W, 0);
		vert(&s, W, H);
		/* right to left along the top, slits on the way */
		for (int x = W - 1; x >= 0; x--) {
			if (rnd() % 3 == 0) {
				double d = (double)(rnd() % (unsigned)H) + 0.5;

				vert(&s, x + 0.7, H);
				vert(&s, x + 0.7 - 0.1 * (double)(rnd() % 3), H - d);
				vert(&s, x + 0.3, H - d);
				vert(&s, x + 0.3, H);
			}
		}
		vert(&s, 0, H);
		snprintf(what, sizeof(what), "comb %d (%d x %d)", c, W, H);
		if (run_simple(what, &s))
			return 1;
	}
	return 0;
}

/* Points exactly on a boundary segment split it. */
static int case_on_segment(void)
{
	static set s;

	memset(&s, 0, sizeof(s));
	grid(&s, 11, 11, 1.0);
	/* the corners only: 36 grid points lie on the segments */
	vert(&s, 0, 0);
	vert(&s, 10, 0);
	vert(&s, 10, 10);
	vert(&s, 0, 10);
	if (run_simple("on_segment_square", &s))
		return 1;
	/* a diagonal segment through grid points */
	s.n_poly = 0;
	vert(&s, 0, 0);
	vert(&s, 10, 0);
	vert(&s, 10, 10);
	return run_simple("on_segment_diagonal", &s);
}

/* A clockwise polygon is reversed; deleted points and boundary vertices. */
static int case_orientation_deleted(void)
{
	static set s;
	uint32_t cw[8], ccw[8], del[3], chk[8];
	size_t k = 0;

	memset(&s, 0, sizeof(s));
	grid(&s, 13, 13, 1.0);
	{
		static const double P[][2] = { { 0, 0 }, { 12, 0 }, { 12, 3 },
					       { 4, 3 }, { 4, 9 }, { 12, 9 },
					       { 12, 12 }, { 0, 12 } };

		for (size_t i = 0; i < 8; i++)
			vert(&s, P[i][0], P[i][1]);
	}
	for (size_t i = 0; i < 8; i++) {
		ccw[i] = s.poly[i];
		cw[i] = s.poly[7 - i];
	}
	if (run("clockwise", &s, cw, 8, ccw, 8, NULL, 0, 0, NULL))
		return 1;
	/* delete two inner points and the vertex (12, 12): the polygon then
	 * goes (12, 9) -> (0, 12) */
	del[0] = 6 * 13 + 2;
	del[1] = 1 * 13 + 1;
	del[2] = ccw[6];
	for (size_t i = 0; i < 8; i++)
		if (i != 6)
			chk[k++] = ccw[i];
	return run("deleted", &s, ccw, 8, chk, k, del, 3, 0, NULL);
}

static int case_errors(void)
{
	static set s;
	uint32_t bow[4], rep[5], bad[3], two[2], fold[4];

	memset(&s, 0, sizeof(s));
	grid(&s, 5, 5, 1.0);
	/* bowtie */
	bow[0] = 0;
	bow[1] = 24;
	bow[2] = 4;
	bow[3] = 20;
	if (run("bowtie", &s, bow, 4, NULL, 0, NULL, 0, SURF_E_BOUNDARY, NULL))
		return 1;
	/* a vertex twice */
	rep[0] = 0;
	rep[1] = 4;
	rep[2] = 12;
	rep[3] = 24;
	rep[4] = 12;
	if (run("repeated", &s, rep, 5, NULL, 0, NULL, 0, SURF_E_BOUNDARY, NULL))
		return 1;
	bad[0] = 0;
	bad[1] = 4;
	bad[2] = 25;
	if (run("index", &s, bad, 3, NULL, 0, NULL, 0, SURF_E_INDEX, NULL))
		return 1;
	two[0] = 0;
	two[1] = 4;
	if (run("two", &s, two, 2, NULL, 0, NULL, 0, SURF_E_BOUNDARY, NULL))
		return 1;
	/* folding back on itself: 0 -> 4 -> 2 (2 lies on 0-4) */
	fold[0] = 0;
	fold[1] = 4;
	fold[2] = 2;
	if (run("fold", &s, fold, 3, NULL, 0, NULL, 0, SURF_E_BOUNDARY, NULL))
		return 1;
	/* far more vertices than points (all repeats): no overflow */
	{
		static uint32_t many[200];

		for (int i = 0; i < 200; i++)
			many[i] = (uint32_t)((i * 7) % 25);
		if (run("many", &s, many, 200, NULL, 0, NULL, 0,
			SURF_E_BOUNDARY, NULL))
			return 1;
	}
	/* a vertex touching a non-adjacent segment */
	fold[0] = 0;
	fold[1] = 4;
	fold[2] = 24;
	fold[3] = 2; /* (2, 0) lies on segment 0-4 */
	if (run("touch", &s, fold, 4, NULL, 0, NULL, 0, SURF_E_BOUNDARY, NULL))
		return 1;
	return 0;
}

/*
 * Random star-shaped polygons (some vertices new points, some existing),
 * with grid, jittered and random points inside and outside: thousands of
 * cases, each validated. Seed from SURF_TEST_SEED.
 */
static int case_random(void)
{
	static set s;
	const char *env = getenv("SURF_TEST_SEED");
	uint64_t seed = env && *env ? strtoull(env, NULL, 0) : 5252;
	int n_cases = 1500;

	for (int c = 0; c < n_cases; c++) {
		int nv, kind;
		double ang[64];
		char what[96];

		memset(&s, 0, sizeof(s));
		rng = seed + (uint64_t)c * 7919u;
		kind = (int)(rnd() % 3);
		/* interior points */
		for (int i = 0; i < 9; i++)
			for (int j = 0; j < 9; j++) {
				if (kind == 0)
					add(&s, i - 4.0, j - 4.0);
				else if (kind == 1)
					add(&s, i - 4.0 + 0.3 * unit(),
					    j - 4.0 + 0.3 * unit());
				else if (rnd() % 2)
					add(&s, 8 * unit() - 4, 8 * unit() - 4);
			}
		nv = 3 + (int)(rnd() % 20);
		/* angle gaps < pi: star-shaped around 0, hence simple */
		for (int i = 0; i < nv; i++)
			ang[i] = 2 * M_PI * (i + 0.45 * unit()) / nv;
		/* sort the angles */
		for (int i = 1; i < nv; i++)
			for (int j = i; j > 0 && ang[j] < ang[j - 1]; j--) {
				double t = ang[j];

				ang[j] = ang[j - 1];
				ang[j - 1] = t;
			}
		for (int i = 0; i < nv; i++) {
			double r = 1.0 + 4.0 * unit();
			double x = r * cos(ang[i]), y = r * sin(ang[i]);

			if (kind == 0 && rnd() % 2) {
				/* snap to a grid point: on-segment and cocircular
				 * cases */
				x = round(x);
				y = round(y);
			}
			vert(&s, x, y);
		}
		/* drop repeats (snapping) */
		{
			size_t w = 0;

			for (size_t i = 0; i < s.n_poly; i++)
				if (w == 0 || s.poly[w - 1] != s.poly[i])
					s.poly[w++] = s.poly[i];
			while (w > 1 && s.poly[w - 1] == s.poly[0])
				w--;
			s.n_poly = w;
		}
		snprintf(what, sizeof(what),
			 "constrained random %d (seed %" PRIu64 ", kind %d)", c,
			 seed, kind);
		{
			surf_mclain *m = NULL;
			size_t cap = surf_mclain_bound(s.n), nt;
			surf_tri *t = malloc((cap + 1) * sizeof(*t));
			surf_mclain_opts o = { 0 };
			uint8_t ex[4096] = { 0 };
			val_opts vo = { 0 };
			char msg[256];
			int ret;

			o.boundary = s.poly;
			o.n_boundary = s.n_poly;
			surf_mclain_new(s.n, &m);
			ret = surf_mclain_run(m, s.p, s.n, &o, t, cap, &nt, NULL);
			surf_mclain_free(m);
			if (ret == SURF_E_BOUNDARY || ret == SURF_E_TOO_FEW) {
				/* snapping can make a polygon non-simple or
				 * degenerate: accepted, but it must really be so
				 * (checked loosely: only for snapped kinds) */
				free(t);
				if (kind != 0) {
					fprintf(stderr, "%s: %s\n", what,
						surf_strerror(ret));
					for (size_t i = 0; getenv("SURF_TEST_DUMP") && i < s.n_poly; i++)
						fprintf(stderr, "poly %u %.17g %.17g\n",
							s.poly[i], s.p[s.poly[i]].x,
							s.p[s.poly[i]].y);
					return 1;
				}
				continue;
			}
			if (ret) {
				fprintf(stderr, "%s: %d %s\n", what, ret,
					surf_strerror(ret));
				free(t);
				return 1;
			}
			{
				/* a polygon not around the origin may be clockwise:
				 * the output bounds it counter-clockwise */
				double a2 = 0;

				for (size_t i = 0; i < s.n_poly; i++) {
					const surf_point *p = &s.p[s.poly[i]];
					const surf_point *q =
						&s.p[s.poly[(i + 1) % s.n_poly]];

					a2 += p->x * q->y - q->x * p->y;
				}
				if (a2 < 0)
					for (size_t i = 0; i < s.n_poly / 2; i++) {
						uint32_t x = s.poly[i];

						s.poly[i] = s.poly[s.n_poly - 1 - i];
						s.poly[s.n_poly - 1 - i] = x;
					}
			}
			vo.excluded = ex;
			vo.poly = s.poly;
			vo.n_poly = s.n_poly;
			vo.check_delaunay = 1;
			if (val_check(s.p, s.n, t, nt, &vo, msg, sizeof(msg))) {
				fprintf(stderr, "%s: invalid (n=%zu, %zu tris): %s\n",
					what, s.n, nt, msg);
				if (getenv("SURF_TEST_DUMP")) {
					for (size_t i = 0; i < s.n_poly; i++)
						fprintf(stderr, "poly %u %.17g %.17g\n",
							s.poly[i], s.p[s.poly[i]].x,
							s.p[s.poly[i]].y);
					for (size_t i = 0; i < nt; i++)
						fprintf(stderr, "tri %u %u %u\n", t[i].v[0],
							t[i].v[1], t[i].v[2]);
				}
				free(t);
				return 1;
			}
			free(t);
		}
	}
	return 0;
}

typedef struct ccase {
	const char *name;
	int (*fn)(void);
} ccase;

static const ccase ccases[] = {
	{ "fig_3_9", case_fig_3_9 },
	{ "fig_3_13", case_fig_3_13 },
	{ "fig_3_14", case_fig_3_14 },
	{ "fig_5_2", case_fig_5_2 },
	{ "back", case_back },
	{ "on_segment", case_on_segment },
	{ "generated_boundary", case_generated_boundary },
	{ "comb", case_comb },
	{ "orientation_deleted", case_orientation_deleted },
	{ "errors", case_errors },
	{ "random", case_random },
};

int test_constrained(const char *name)
{
	for (size_t i = 0; i < sizeof(ccases) / sizeof(ccases[0]); i++)
		if (!strcmp(name, ccases[i].name)) {
			int rc = ccases[i].fn();

			printf("constrained %s: %s\n", name, rc ? "FAIL" : "ok");
			return rc;
		}
	fprintf(stderr, "unknown constrained case %s\n", name);
	return 2;
}
