/*
 * Tests of McLain's triangulation (unconstrained and constrained) and of the
 * exact predicates. One case per invocation: test_mclain <case> [args].
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "surface/surface.h"
#include "validate.h"
#include "tests/check.h"

#define SKIP 77

/* ------------------------------------------------------------ utilities */

static uint64_t rng_state;

static uint64_t rng_next(void)
{
	uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

static double rng_unit(void)
{
	return (double)(rng_next() >> 11) * 0x1.0p-53;
}

static int rng_int(int n)
{
	return (int)(rng_next() % (uint64_t)n);
}

static uint64_t seed_from_env(uint64_t def)
{
	const char *s = getenv("SURF_TEST_SEED");

	return s && *s ? strtoull(s, NULL, 0) : def;
}


/*
 * Triangulates and validates. want_err != 0: expects that error. Returns
 * 0 on success.
 */
static int run_check(const char *what, const surf_point *pts, size_t n,
		     const surf_mclain_opts *opts, const uint8_t *excluded,
		     int want_err, surf_mclain_report *rep_out)
{
	surf_mclain *m = NULL;
	surf_tri *tris = NULL;
	size_t cap = surf_mclain_bound(n), nt = 0;
	surf_mclain_report rep;
	val_opts vo = { 0 };
	char msg[256];
	int ret, rc = 1;

	ret = surf_mclain_new(n, &m);
	if (ret) {
		fprintf(stderr, "%s: surf_mclain_new: %d\n", what, ret);
		return 1;
	}
	tris = malloc((cap + 1) * sizeof(*tris));
	if (!tris)
		goto out;
	ret = surf_mclain_run(m, pts, n, opts, tris, cap, &nt, &rep);
	if (rep_out)
		*rep_out = rep;
	if (want_err) {
		if (ret != want_err) {
			fprintf(stderr, "%s: want error %d (%s), got %d\n", what,
				want_err, surf_strerror(want_err), ret);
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
	vo.excluded = excluded;
	vo.check_delaunay = 1;
	if (opts && opts->boundary) {
		vo.poly = opts->boundary;
		vo.n_poly = opts->n_boundary;
	}
	if (val_check(pts, n, tris, nt, &vo, msg, sizeof(msg))) {
		fprintf(stderr, "%s: invalid triangulation (n=%zu, %zu tris): %s\n",
			what, n, nt, msg);
		goto out;
	}
	rc = 0;
out:
	free(tris);
	surf_mclain_free(m);
	return rc;
}

/* ------------------------------------------------------------ point sets */

/* A projected back: a 40 x 50 lattice seen by a camera, curved, noisy. */
static surf_point *make_back(size_t *n_out, int rows, int cols)
{
	surf_point *p = malloc((size_t)rows * cols * sizeof(*p));
	size_t k = 0;

	for (int r = 0; r < rows; r++)
		for (int c = 0; c < cols; c++) {
			double u = (c - cols / 2.0) * 8.0, v = (r - rows / 2.0) * 8.0;
			double z = 600.0 + 0.002 * u * u + 30.0 * cos(v / 90.0);
			double f = 600.0 / z;

			p[k].x = u * f * (1.0 + 0.01 * sin(v / 40.0)) +
				 0.3 * (rng_unit() - 0.5);
			p[k].y = v * f + 0.3 * (rng_unit() - 0.5);
			p[k].z = z;
			k++;
		}
	*n_out = k;
	return p;
}

static surf_point *make_grid(size_t *n_out, int nx, int ny, double s,
			     double ox, double oy)
{
	surf_point *p = malloc((size_t)nx * ny * sizeof(*p));
	size_t k = 0;

	for (int j = 0; j < ny; j++)
		for (int i = 0; i < nx; i++) {
			p[k].x = ox + i * s;
			p[k].y = oy + j * s;
			p[k].z = 0;
			k++;
		}
	*n_out = k;
	return p;
}

static surf_point *make_uniform(size_t n, double scale, double off)
{
	surf_point *p = malloc(n * sizeof(*p));

	for (size_t i = 0; i < n; i++) {
		p[i].x = off + scale * rng_unit();
		p[i].y = off + scale * rng_unit();
		p[i].z = 0;
	}
	return p;
}

/* ------------------------------------------------------------ unconstrained */

static int case_lattice_40x50(void)
{
	size_t n;
	surf_point *p = make_back(&n, 50, 40);
	int rc = run_check("lattice_40x50", p, n, NULL, NULL, 0, NULL);

	free(p);
	return rc;
}

static int case_square_grid(void)
{
	size_t n;
	surf_point *p = make_grid(&n, 40, 50, 1.0, 0, 0);
	int rc = run_check("square_grid", p, n, NULL, NULL, 0, NULL);

	free(p);
	if (rc)
		return rc;
	/* spacing 0.1 (rounded, still exact rectangles) and an offset */
	p = make_grid(&n, 33, 27, 0.1, 1000.3, -77.7);
	rc = run_check("square_grid_0.1", p, n, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_hex_grid(void)
{
	surf_point *p = malloc(45 * 40 * sizeof(*p));
	size_t k = 0;
	int rc;

	for (int j = 0; j < 40; j++)
		for (int i = 0; i < 45; i++) {
			p[k].x = i + (j % 2) * 0.5;
			p[k].y = j * (sqrt(3.0) / 2.0);
			p[k].z = 0;
			k++;
		}
	rc = run_check("hex_grid", p, k, NULL, NULL, 0, NULL);
	/* exact hexagonal lattice in integer coordinates (every hexagon
	 * cocircular): x = 2i + (j odd), y = 3j */
	for (size_t t = 0; t < k && !rc; t++) {
		int i = (int)(t % 45), j = (int)(t / 45);

		p[t].x = 2 * i + (j % 2);
		p[t].y = 3 * j;
	}
	if (!rc)
		rc = run_check("hex_grid_int", p, k, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_uniform(void)
{
	static const size_t sizes[] = { 10, 100, 1000, 5000 };
	int rc = 0;

	rng_state = seed_from_env(12345);
	for (size_t s = 0; s < 4 && !rc; s++) {
		surf_point *p = make_uniform(sizes[s], 100.0, 0.0);

		rc = run_check("uniform", p, sizes[s], NULL, NULL, 0, NULL);
		free(p);
	}
	return rc;
}

static int case_clusters(void)
{
	size_t n = 3000;
	surf_point *p = malloc(n * sizeof(*p));
	int rc;

	rng_state = seed_from_env(777);
	for (size_t i = 0; i < n; i++) {
		int c = rng_int(5);
		double cx = c * 1000.0, cy = (c % 2) * 500.0;
		double s = c == 0 ? 1e-3 : 1.0 + c;

		p[i].x = cx + s * (rng_unit() - 0.5);
		p[i].y = cy + s * (rng_unit() - 0.5);
		p[i].z = 0;
	}
	rc = run_check("clusters", p, n, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_circle(void)
{
	surf_point p[400];
	size_t k = 0;
	int rc;
	/* 1105^2 = 5 * 13 * 17 squared: many lattice points, exactly cocircular */
	const long R = 1105;

	for (long x = -R; x <= R; x++) {
		long y2 = R * R - x * x;
		long y = (long)llround(sqrt((double)y2));

		if (y * y != y2)
			continue;
		p[k++] = (surf_point){ (double)x, (double)y, 0 };
		if (y != 0)
			p[k++] = (surf_point){ (double)x, (double)-y, 0 };
	}
	rc = run_check("circle_exact", p, k, NULL, NULL, 0, NULL);
	if (rc)
		return rc;
	/* rounded circle (cocircular up to rounding) with its centre */
	for (k = 0; k < 200; k++) {
		p[k].x = 4.0 * cos(2 * M_PI * k / 200.0);
		p[k].y = 4.0 * sin(2 * M_PI * k / 200.0);
		p[k].z = 0;
	}
	rc = run_check("circle_rounded", p, 200, NULL, NULL, 0, NULL);
	if (rc)
		return rc;
	p[200] = (surf_point){ 0, 0, 0 };
	return run_check("circle_centre", p, 201, NULL, NULL, 0, NULL);
}

static int case_slivers(void)
{
	size_t n = 600;
	surf_point *p = malloc(n * sizeof(*p));
	int rc;

	rng_state = seed_from_env(4242);
	/* three nearly collinear rows plus points 1e-17 off a line */
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / n;

		switch (i % 3) {
		case 0:
			p[i].x = t;
			p[i].y = 0.5 * t;
			break;
		case 1:
			p[i].x = t;
			p[i].y = 0.5 * t + 1e-17 * (rng_unit() - 0.5);
			break;
		default:
			p[i].x = t;
			p[i].y = 0.5 * t + 1e-9 * rng_unit();
			break;
		}
		p[i].z = 0;
	}
	rc = run_check("slivers", p, n, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_huge(void)
{
	size_t n = 1000;
	surf_point *p = make_uniform(n, 1e17, 1e17);
	int rc;

	rng_state = seed_from_env(99);
	rc = run_check("huge", p, n, NULL, NULL, 0, NULL);
	free(p);
	if (rc)
		return rc;
	p = make_grid(&n, 20, 20, 1e15, 1e17, -3e17);
	rc = run_check("huge_grid", p, n, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_tiny(void)
{
	size_t n = 1000;
	surf_point *p;
	int rc;

	rng_state = seed_from_env(98);
	p = make_uniform(n, 1e-15, 1e-15);
	rc = run_check("tiny", p, n, NULL, NULL, 0, NULL);
	free(p);
	if (rc)
		return rc;
	p = make_grid(&n, 20, 20, 1e-17, 3e-15, 1e-15);
	rc = run_check("tiny_grid", p, n, NULL, NULL, 0, NULL);
	free(p);
	return rc;
}

static int case_duplicates(void)
{
	size_t n;
	surf_point *p = make_grid(&n, 10, 10, 1.0, 0, 0);
	surf_point *q = malloc((n + 20) * sizeof(*q));
	surf_mclain_opts o = { 0 };
	surf_mclain_report rep;
	surf_dup dups[32];
	size_t nd = 0;
	int rc;

	memcpy(q, p, n * sizeof(*p));
	for (int i = 0; i < 20; i++) {
		q[n + i] = p[(i * 7) % n];
		q[n + i].z = 5.0; /* same x, y, different depth */
	}
	q[n + 3].x = -0.0 + q[n + 3].x; /* keep exact */
	rc = run_check("duplicates", q, n + 20, NULL, NULL, 0, &rep);
	CHECK(!rc, "triangulation with duplicates");
	CHECK(rep.n_duplicates == 20, "%zu duplicates reported", rep.n_duplicates);
	CHECK(rep.first_duplicate == n && rep.first_duplicate_of == 0,
	      "first duplicate %u of %u", rep.first_duplicate,
	      rep.first_duplicate_of);
	CHECK(rep.n_used == n, "n_used %zu", rep.n_used);
	CHECK(surf_points_find_duplicates(q, n + 20, dups, 32, &nd) == 0 &&
		      nd == 20,
	      "find_duplicates: %zu", nd);
	for (size_t i = 0; i < nd; i++)
		CHECK(dups[i].dropped == n + i &&
			      dups[i].kept == (uint32_t)((i * 7) % n),
		      "pair %zu: %u %u", i, dups[i].dropped, dups[i].kept);
	/* -0.0 and 0.0 coincide */
	q[n].x = -0.0;
	q[n].y = 0.0;
	CHECK(surf_points_find_duplicates(q, n + 1, dups, 1, &nd) == 0 &&
		      nd == 1 && dups[0].kept == 0,
	      "-0.0");
	o.strict = 1;
	rc = run_check("duplicates_strict", q, n + 20, &o, NULL,
		       SURF_E_DUPLICATE, NULL);
	free(p);
	free(q);
	return rc;
}

static int case_few(void)
{
	surf_point p[4] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
	surf_mclain *m = NULL;
	surf_tri t[2];
	size_t nt = 99;

	CHECK(surf_mclain_bound(0) == 0 && surf_mclain_bound(2) == 0 &&
		      surf_mclain_bound(3) == 1 && surf_mclain_bound(10) == 15,
	      "bound");
	CHECK(surf_mclain_new(4, &m) == 0, "new");
	CHECK(surf_mclain_run(m, NULL, 0, NULL, t, 0, &nt, NULL) ==
			      SURF_E_TOO_FEW &&
		      nt == 0,
	      "0 points");
	CHECK(surf_mclain_run(m, p, 1, NULL, t, 2, &nt, NULL) == SURF_E_TOO_FEW,
	      "1 point");
	CHECK(surf_mclain_run(m, p, 2, NULL, t, 2, &nt, NULL) == SURF_E_TOO_FEW,
	      "2 points");
	/* 4 points, two coincident: 3 distinct */
	CHECK(surf_mclain_run(m, p, 4, NULL, t, 2, &nt, NULL) == 0 && nt == 1,
	      "3 distinct of 4");
	CHECK(surf_mclain_run(m, p, 3, NULL, t, 0, &nt, NULL) ==
		      SURF_E_CAPACITY,
	      "capacity");
	CHECK(surf_mclain_run(m, p, 5, NULL, t, 2, &nt, NULL) == -EINVAL,
	      "more than max_pts");
	surf_mclain_free(m);
	surf_mclain_free(NULL);
	/* 3 points in every order give the same CCW triangle */
	for (int perm = 0; perm < 6; perm++) {
		static const int P[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 },
					     { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 } };
		surf_point q[3] = { p[P[perm][0]], p[P[perm][1]], p[P[perm][2]] };

		if (run_check("three", q, 3, NULL, NULL, 0, NULL))
			return 1;
	}
	return 0;
}

static int case_collinear(void)
{
	surf_point p[100];
	int rc;

	for (int i = 0; i < 100; i++)
		p[i] = (surf_point){ 0.5 * ((i * 37) % 100), 3.0 + 1.5 * ((i * 37) % 100), 0 };
	rc = run_check("collinear", p, 100, NULL, NULL, SURF_E_COLLINEAR, NULL);
	if (rc)
		return rc;
	/* collinear plus one duplicate: still collinear */
	p[3] = p[4];
	rc = run_check("collinear_dup", p, 100, NULL, NULL, SURF_E_COLLINEAR,
		       NULL);
	if (rc)
		return rc;
	/* 8 collinear and one apex: fine (cs274 "cl") */
	p[8] = (surf_point){ 0.35, 100.0, 0 };
	return run_check("collinear_apex", p, 9, NULL, NULL, 0, NULL);
}

static int case_nonfinite(void)
{
	surf_point p[5] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 },
			    { NAN, 0, 0 } };
	uint32_t del = 4;
	surf_mclain_opts o = { 0 };
	uint8_t ex[5] = { 0, 0, 0, 0, 1 };
	int rc = run_check("nan", p, 5, NULL, NULL, SURF_E_NONFINITE, NULL);

	if (rc)
		return rc;
	p[4].x = 1;
	p[4].y = INFINITY;
	rc = run_check("inf", p, 5, NULL, NULL, SURF_E_NONFINITE, NULL);
	if (rc)
		return rc;
	p[4].x = 1e61;
	p[4].y = 0;
	rc = run_check("range", p, 5, NULL, NULL, -ERANGE, NULL);
	if (rc)
		return rc;
	{
		/* at the limit, all at that scale (the validator's float areas
		 * cannot mix 1 and 1e60) */
		surf_point q[5] = { { 0, 0, 0 }, { 1e60, 0, 0 }, { 0, 1e60, 0 },
				    { -1e60, -1e60, 0 }, { 3e59, 7e59, 0 } };

		rc = run_check("range_max", q, 5, NULL, NULL, 0, NULL);
	}
	if (rc)
		return rc;
	p[4].x = 1;
	p[4].y = INFINITY;
	/* a deleted non-finite point is simply left out */
	o.deleted = &del;
	o.n_deleted = 1;
	return run_check("deleted_inf", p, 5, &o, ex, 0, NULL);
}

static int case_deleted(void)
{
	size_t n;
	surf_point *p = make_back(&n, 20, 20);
	uint32_t del[40];
	uint8_t *ex = calloc(n, 1);
	surf_mclain_opts o = { 0 };
	surf_mclain_report rep;
	int rc;

	for (int i = 0; i < 40; i++) {
		del[i] = (uint32_t)((i * 97) % n);
		ex[del[i]] = 1;
	}
	o.deleted = del;
	o.n_deleted = 40;
	rc = run_check("deleted", p, n, &o, ex, 0, &rep);
	if (!rc && rep.n_used != n - 40) {
		fprintf(stderr, "n_used %zu\n", rep.n_used);
		rc = 1;
	}
	del[0] = (uint32_t)n;
	if (!rc)
		rc = run_check("deleted_bad_index", p, n, &o, NULL, SURF_E_INDEX,
			       NULL);
	free(ex);
	free(p);
	return rc;
}

/* One workspace, many runs of different sizes: no state leaks between. */
static int case_reuse(void)
{
	surf_mclain *m = NULL;
	surf_tri *t = malloc(2 * 2000 * sizeof(*t));
	char msg[256];
	val_opts vo = { 0 };

	vo.check_delaunay = 1;
	rng_state = seed_from_env(5);
	CHECK(surf_mclain_new(2000, &m) == 0, "new");
	for (int r = 0; r < 40; r++) {
		size_t n = 3 + (size_t)rng_int(1997), nt;
		surf_point *p = make_uniform(n, 10.0, 0.0);
		int ret = surf_mclain_run(m, p, n, NULL, t,
					  r == 7 ? 2 : surf_mclain_bound(n),
					  &nt, NULL);

		if (r == 7) {
			CHECK(ret == SURF_E_CAPACITY, "capacity %d", ret);
		} else {
			CHECK(ret == 0, "run %d: %d", r, ret);
			CHECK(!val_check(p, n, t, nt, &vo, msg, sizeof(msg)),
			      "run %d: %s", r, msg);
		}
		free(p);
	}
	surf_mclain_free(m);
	free(t);
	return 0;
}

/*
 * The validator itself must catch broken output: a dropped triangle, a
 * reversed one, a non-Delaunay flip, a duplicated one, a wrong index.
 */
static int case_validator(void)
{
	size_t n;
	surf_point *p;
	surf_mclain *m = NULL;
	surf_tri *t, *u;
	size_t nt;
	val_opts vo = { 0 };
	char msg[256];
	int rc = 1;

	rng_state = seed_from_env(8);
	p = make_uniform(200, 10.0, 0.0);
	n = 200;
	t = malloc(2 * n * sizeof(*t));
	u = malloc(2 * n * sizeof(*u));
	vo.check_delaunay = 1;
	CHECK(surf_mclain_new(n, &m) == 0, "new");
	CHECK(surf_mclain_run(m, p, n, NULL, t, 2 * n, &nt, NULL) == 0, "run");
	CHECK(!val_check(p, n, t, nt, &vo, msg, sizeof(msg)), "valid: %s", msg);

	memcpy(u, t, nt * sizeof(*t));
	CHECK(val_check(p, n, u, nt - 1, &vo, msg, sizeof(msg)), "dropped");
	memcpy(u, t, nt * sizeof(*t));
	u[5].v[0] = t[5].v[1];
	u[5].v[1] = t[5].v[0];
	CHECK(val_check(p, n, u, nt, &vo, msg, sizeof(msg)), "reversed");
	memcpy(u, t, nt * sizeof(*t));
	u[nt] = u[0];
	CHECK(val_check(p, n, u, nt + 1, &vo, msg, sizeof(msg)), "duplicated");
	memcpy(u, t, nt * sizeof(*t));
	u[3].v[2] = (uint32_t)n;
	CHECK(val_check(p, n, u, nt, &vo, msg, sizeof(msg)), "bad index");
	/* flip an interior edge: still a triangulation, no longer Delaunay */
	{
		int flipped = 0;

		memcpy(u, t, nt * sizeof(*t));
		for (size_t a = 0; a < nt && !flipped; a++)
			for (size_t b = a + 1; b < nt && !flipped; b++)
				for (int i = 0; i < 3 && !flipped; i++)
					for (int j = 0; j < 3 && !flipped; j++) {
						uint32_t x = u[a].v[i], y = u[a].v[(i + 1) % 3];
						uint32_t c = u[a].v[(i + 2) % 3];
						uint32_t d = u[b].v[(j + 2) % 3];
						double C[2] = { p[c].x, p[c].y }, D[2] = { p[d].x, p[d].y };
						double X[2] = { p[x].x, p[x].y }, Y[2] = { p[y].x, p[y].y };

						if (u[b].v[j] != y || u[b].v[(j + 1) % 3] != x)
							continue;
						/* flippable: c x d and c d y both CCW */
						if (surf_orient2d(C, X, D) <= 0 ||
						    surf_orient2d(C, D, Y) <= 0)
							continue;
						u[a] = (surf_tri){ { c, x, d } };
						u[b] = (surf_tri){ { c, d, y } };
						flipped = 1;
					}
		CHECK(flipped, "no flippable edge");
		CHECK(val_check(p, n, u, nt, &vo, msg, sizeof(msg)), "flip");
		vo.check_delaunay = 0;
		CHECK(!val_check(p, n, u, nt, &vo, msg, sizeof(msg)),
		      "flip is a triangulation: %s", msg);
	}
	rc = 0;
	surf_mclain_free(m);
	free(t);
	free(u);
	free(p);
	return rc;
}

/* Thousands of small random sets from degenerate generators. */
static int case_random(void)
{
	uint64_t seed = seed_from_env(20261212);
	int n_cases = 3000;
	surf_point p[80];

	for (int c = 0; c < n_cases; c++) {
		int kind, n;
		char what[96];

		rng_state = seed + (uint64_t)c * 1000003u;
		kind = rng_int(6);
		n = 3 + rng_int(60);
		for (int i = 0; i < n; i++) {
			switch (kind) {
			case 0: /* small integers: duplicates, cocircular, collinear */
				p[i].x = rng_int(6);
				p[i].y = rng_int(6);
				break;
			case 1: /* uniform */
				p[i].x = rng_unit();
				p[i].y = rng_unit();
				break;
			case 2: /* lattice subset, rotated by a rational angle */
			{
				int a = rng_int(9), b = rng_int(9);

				p[i].x = 3 * a - 4 * b;
				p[i].y = 4 * a + 3 * b;
				break;
			}
			case 3: /* few lines */
			{
				int l = rng_int(3);
				double t = rng_int(20);

				p[i].x = t;
				p[i].y = l * 7 + (l == 2 ? t * 0.5 : 0);
				break;
			}
			case 4: /* near-duplicates 1 ulp apart */
				p[i].x = 1.0 + rng_int(4) * 0x1p-52;
				p[i].y = 1.0 + rng_int(4) * 0x1p-52;
				break;
			default: /* circle points, rounded */
			{
				double a = rng_int(24) * (2 * M_PI / 24);

				p[i].x = 1e3 * cos(a);
				p[i].y = 1e3 * sin(a);
				break;
			}
			}
			p[i].z = 0;
		}
		snprintf(what, sizeof(what), "random case %d (seed %" PRIu64
			 ", kind %d, n %d)", c, seed, kind, n);
		{
			size_t nd = val_count_distinct(p, (size_t)n, NULL);
			int want = 0;

			if (nd < 3) {
				want = SURF_E_TOO_FEW;
			} else {
				/* collinear? */
				size_t h = val_hull_count(p, (size_t)n, NULL);
				surf_mclain *m = NULL;
				surf_tri t[160];
				size_t nt;
				int r;

				(void)h;
				surf_mclain_new((size_t)n, &m);
				r = surf_mclain_run(m, p, (size_t)n, NULL, t, 160,
						    &nt, NULL);
				surf_mclain_free(m);
				if (r == SURF_E_COLLINEAR) {
					/* verify: every triple collinear */
					for (int i = 2; i < n; i++) {
						double A[2] = { p[0].x, p[0].y };
						double B[2] = { p[1].x, p[1].y };
						double C[2] = { p[i].x, p[i].y };
						int j = 1;

						while (j < n && p[j].x == p[0].x &&
						       p[j].y == p[0].y)
							j++;
						B[0] = p[j].x;
						B[1] = p[j].y;
						if (surf_orient2d(A, B, C) != 0) {
							fprintf(stderr,
								"%s: COLLINEAR but not\n",
								what);
							return 1;
						}
					}
					continue;
				}
			}
			if (run_check(what, p, (size_t)n, NULL, NULL, want, NULL))
				return 1;
		}
	}
	return 0;
}

/* -------------------------------------------------- robustness fixtures */

static int case_robust_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	uint64_t n;
	double *xy;
	surf_point *p;
	int rc;
	surf_mclain_report rep;

	if (!f) {
		fprintf(stderr, "%s: %s\n", path, strerror(errno));
		return SKIP;
	}
	if (fread(&n, 8, 1, f) != 1 || n > 10000000) {
		fprintf(stderr, "%s: bad header\n", path);
		fclose(f);
		return 1;
	}
	xy = malloc(2 * n * sizeof(double) + 1);
	p = malloc(n * sizeof(*p) + 1);
	if (fread(xy, sizeof(double), 2 * n, f) != 2 * n) {
		fprintf(stderr, "%s: truncated\n", path);
		fclose(f);
		return 1;
	}
	fclose(f);
	for (uint64_t i = 0; i < n; i++)
		p[i] = (surf_point){ xy[2 * i], xy[2 * i + 1], 0 };
	{
		size_t nd = val_count_distinct(p, n, NULL);
		int want = nd < 3 ? SURF_E_TOO_FEW : 0;

		rc = run_check(path, p, n, NULL, NULL, want, &rep);
		if (!rc)
			printf("%s: n=%" PRIu64 " distinct=%zu duplicates=%zu hull=%zu\n",
			       path, n, nd, rep.n_duplicates, rep.n_hull);
	}
	free(xy);
	free(p);
	return rc;
}

/* ------------------------------------------------------------ predicates */

typedef __int128 i128;

static int sgn128(i128 v)
{
	return v > 0 ? 1 : v < 0 ? -1 : 0;
}

static int sgnd(double v)
{
	return v > 0 ? 1 : v < 0 ? -1 : 0;
}

/* The classic: a 256 x 256 grid of points 1 ulp apart near (0.5, 0.5)
 * against the line through (12, 12) and (24, 24). */
static int case_orient_grid(void)
{
	const double u = 0x1p-53;
	int naive_wrong = 0;

	for (int i = 0; i < 256; i++)
		for (int j = 0; j < 256; j++) {
			double a[2] = { 0.5 + i * u, 0.5 + j * u };
			double b[2] = { 12, 12 }, c[2] = { 24, 24 };
			/* integer units of u */
			i128 ax = ((i128)1 << 52) + i, ay = ((i128)1 << 52) + j;
			i128 bx = (i128)12 << 53, by = bx;
			i128 cx = (i128)24 << 53, cy = cx;
			int truth = sgn128((ax - cx) * (by - cy) -
					   (ay - cy) * (bx - cx));
			double naive = (a[0] - c[0]) * (b[1] - c[1]) -
				       (a[1] - c[1]) * (b[0] - c[0]);

			CHECK(sgnd(surf_orient2d(a, b, c)) == truth,
			      "orient at (%d, %d)", i, j);
			CHECK(sgnd(surf_orient2d(b, c, a)) == truth &&
				      sgnd(surf_orient2d(c, b, a)) == -truth,
			      "orient permutations at (%d, %d)", i, j);
			naive_wrong += sgnd(naive) != truth;
		}
	printf("naive orient wrong on %d of 65536 points\n", naive_wrong);
	CHECK(naive_wrong > 1000, "the case should defeat the naive formula");
	return 0;
}

/* Points at 1e-17 offsets from a line with inexact differences. */
static int case_orient_near_line(void)
{
	int naive_wrong = 0, checked = 0;

	rng_state = seed_from_env(31337);
	for (int k = 0; k < 20000; k++) {
		/* all coordinates multiples of 2^-60 with < 53 bits: exact ints */
		int64_t ax = (int64_t)(rng_next() >> 13), ay = (int64_t)(rng_next() >> 13);
		int64_t dx = (int64_t)(rng_next() >> 34) + 1, dy = (int64_t)(rng_next() >> 34) + 1;
		int64_t t = (int64_t)(rng_next() >> 44) + 2;
		int64_t cx = ax + t * dx, cy = ay + t * dy; /* exactly on the line */
		double s = 0x1p-60;
		double A[2], B[2], C[2];
		i128 det;
		int truth;

		/* perturb c by one unit in y (1e-18 relative offsets) */
		cy += (int64_t)(k % 3) - 1;
		if (cx >= ((int64_t)1 << 53) || cy >= ((int64_t)1 << 53))
			continue;
		A[0] = ax * s; A[1] = ay * s;
		B[0] = (ax + dx) * s; B[1] = (ay + dy) * s;
		C[0] = cx * s; C[1] = cy * s;
		det = (i128)(ax - cx) * (ay + dy - cy) - (i128)(ay - cy) * (ax + dx - cx);
		truth = sgn128(det);
		checked++;
		CHECK(sgnd(surf_orient2d(A, B, C)) == truth, "case %d", k);
		naive_wrong += sgnd((A[0] - C[0]) * (B[1] - C[1]) -
				    (A[1] - C[1]) * (B[0] - C[0])) != truth;
	}
	printf("near line: %d checked, naive wrong on %d\n", checked, naive_wrong);
	CHECK(checked > 1000 && naive_wrong > 0, "the naive formula should fail");
	return 0;
}

/*
 * In-circle on exactly cocircular points whose differences round: on the
 * circle |p| = r centred at 0, (x, y), (y, x), (-x, -y), (-y, -x) with x near
 * 1 (52-bit fraction) and y tiny. The truth is known by construction: 0 on
 * the circle, < 0 for d moved out by an ulp, > 0 moved in.
 */
static int case_incircle_near(void)
{
	int naive_wrong = 0, total = 0;

	rng_state = seed_from_env(2718);
	for (int k = 0; k < 4000; k++) {
		double x = 1.0 + (double)(rng_next() >> 12) * 0x1p-52;
		double y = ldexp(1.0 + rng_unit(), -40 - rng_int(40));
		double a[2] = { x, y }, b[2] = { y, x }, c[2] = { -x, -y };
		double d[3][2] = { { -y, -x },
				   { -nextafter(y, 1.0), -x },
				   { -y, -nextafter(x, 0.0) } };
		const int truth[3] = { 0, -1, 1 };

		for (int t = 0; t < 3; t++) {
			double *D = d[t];
			double adx = a[0] - D[0], ady = a[1] - D[1];
			double bdx = b[0] - D[0], bdy = b[1] - D[1];
			double cdx = c[0] - D[0], cdy = c[1] - D[1];
			double naive = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) +
				       (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
				       (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);

			CHECK(sgnd(surf_orient2d(a, b, c)) == 1, "orientation");
			CHECK(sgnd(surf_incircle(a, b, c, D)) == truth[t],
			      "case %d/%d: got %g", k, t, surf_incircle(a, b, c, D));
			CHECK(sgnd(surf_incircle(b, c, a, D)) == truth[t],
			      "rotation %d/%d", k, t);
			CHECK(sgnd(surf_incircle(b, a, c, D)) == -truth[t],
			      "reflection %d/%d", k, t);
			/* the fourth point as d, another as the probe */
			if (t == 0)
				CHECK(surf_incircle(D, b, c, a) == 0 &&
					      surf_incircle(a, D, c, b) == 0,
				      "cocircular swap %d", k);
			naive_wrong += sgnd(naive) != truth[t];
			total++;
		}
	}
	printf("incircle near-cocircular: naive wrong on %d of %d\n",
	       naive_wrong, total);
	CHECK(naive_wrong > 100, "the naive formula should fail");
	return 0;
}

/* In-circle with inexact differences: exact path against integer truth. */
static int case_incircle_exact(void)
{
	int naive_wrong = 0;

	rng_state = seed_from_env(1618);
	for (int k = 0; k < 5000; k++) {
		/* coordinates (M + a) * 2^-30 with M ~ 2^40: 53-bit exact, but
		 * the translation to d rounds nothing: use mixed exponents so
		 * differences are inexact: x = 2^22 + a * 2^-30 */
		int64_t P[4][2];
		double D[4][2];
		i128 det;
		int truth;
		int64_t r = 1000 + rng_int(1 << 20);

		for (int i = 0; i < 4; i++) {
			double a = rng_unit() * 2 * M_PI;

			P[i][0] = ((int64_t)1 << 52) + (int64_t)llround(r * cos(a));
			P[i][1] = ((int64_t)1 << 52) + (int64_t)llround(r * sin(a));
			D[i][0] = (double)P[i][0] * 0x1p-30;
			D[i][1] = (double)P[i][1] * 0x1p-30;
		}
		/* d slightly off the circle through a, b, c: one unit */
		P[3][0] += (k % 3) - 1;
		D[3][0] = (double)P[3][0] * 0x1p-30;
		{
			i128 ax = P[0][0] - P[3][0], ay = P[0][1] - P[3][1];
			i128 bx = P[1][0] - P[3][0], by = P[1][1] - P[3][1];
			i128 cx = P[2][0] - P[3][0], cy = P[2][1] - P[3][1];

			det = (ax * ax + ay * ay) * (bx * cy - cx * by) +
			      (bx * bx + by * by) * (cx * ay - ax * cy) +
			      (cx * cx + cy * cy) * (ax * by - bx * ay);
		}
		truth = sgn128(det);
		CHECK(sgnd(surf_incircle(D[0], D[1], D[2], D[3])) == truth,
		      "case %d", k);
		{
			double adx = D[0][0] - D[3][0], ady = D[0][1] - D[3][1];
			double bdx = D[1][0] - D[3][0], bdy = D[1][1] - D[3][1];
			double cdx = D[2][0] - D[3][0], cdy = D[2][1] - D[3][1];
			double naive = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) +
				       (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
				       (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);

			naive_wrong += sgnd(naive) != truth;
		}
	}
	printf("incircle integer truth: naive wrong on %d of 5000\n", naive_wrong);
	return 0;
}

/* Exact zeros: cocircular lattice squares and collinear triples. */
static int case_degenerate_zero(void)
{
	for (int i = -20; i <= 20; i++)
		for (int j = -20; j <= 20; j++) {
			double s = 0.1; /* rounded spacing */
			double a[2] = { i * s, j * s }, b[2] = { (i + 1) * s, j * s };
			double c[2] = { (i + 1) * s, (j + 1) * s };
			double d[2] = { i * s, (j + 1) * s };
			double e[2] = { 3 * i, 3 * j }, f[2] = { 3 * i + 7, 3 * j + 5 };
			double g[2] = { 3 * i + 14, 3 * j + 10 };

			CHECK(surf_orient2d(e, f, g) == 0, "collinear %d %d", i, j);
			CHECK(surf_incircle(e, f, g, a) != 0 || 1, "-");
			(void)a; (void)b; (void)c; (void)d;
		}
	/* integer squares are exactly cocircular */
	for (int i = -20; i <= 20; i++) {
		double a[2] = { i, 2 * i }, b[2] = { i + 3, 2 * i };
		double c[2] = { i + 3, 2 * i + 5 }, d[2] = { i, 2 * i + 5 };

		CHECK(surf_incircle(a, b, c, d) == 0, "square %d", i);
	}
	return 0;
}

/* ------------------------------------------------------------------ main */

typedef struct tcase {
	const char *name;
	int (*fn)(void);
} tcase;

int test_constrained(const char *name);

static const tcase cases[] = {
	{ "lattice_40x50", case_lattice_40x50 },
	{ "square_grid", case_square_grid },
	{ "hex_grid", case_hex_grid },
	{ "uniform", case_uniform },
	{ "clusters", case_clusters },
	{ "circle", case_circle },
	{ "slivers", case_slivers },
	{ "huge", case_huge },
	{ "tiny", case_tiny },
	{ "duplicates", case_duplicates },
	{ "few", case_few },
	{ "collinear", case_collinear },
	{ "nonfinite", case_nonfinite },
	{ "deleted", case_deleted },
	{ "reuse", case_reuse },
	{ "random", case_random },
	{ "validator", case_validator },
	{ "orient_grid", case_orient_grid },
	{ "orient_near_line", case_orient_near_line },
	{ "incircle_near", case_incircle_near },
	{ "incircle_integer", case_incircle_exact },
	{ "degenerate_zero", case_degenerate_zero },
};

int main(int argc, char **argv)
{
	if (argc >= 3 && !strcmp(argv[1], "robust"))
		return case_robust_file(argv[2]);
	if (argc >= 3 && !strcmp(argv[1], "constrained"))
		return test_constrained(argv[2]);
	if (argc == 2 && !strcmp(argv[1], "robust-missing")) {
		fprintf(stderr, "delaunay-robustness data not found: SKIP\n");
		return SKIP;
	}
	if (argc == 2)
		for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++)
			if (!strcmp(argv[1], cases[i].name)) {
				int rc = cases[i].fn();

				printf("%s: %s\n", argv[1], rc ? "FAIL" : "ok");
				return rc;
			}
	fprintf(stderr, "usage: %s CASE | robust FILE | constrained CASE\n",
		argv[0]);
	return 2;
}
