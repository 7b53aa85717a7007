/*
 * Our side of the McLain benchmark, and the input generator for all peers.
 *   bench_mclain gen uniform|lattice|back N FILE   write the input
 *   bench_mclain FILE REPS                         triangulate
 *   bench_mclain constrained REPS                  the back under its
 *                                                  outline (constrained)
 *   bench_mclain polygon A BOUNDARY REPS           a station points file
 *                                                  (x y z a line) under a
 *                                                  boundary file (an index
 *                                                  a line): prints
 *                                                  "triangles seconds" for
 *                                                  the constrained run, then
 *                                                  for the unconstrained
 *   bench_mclain boundary A labels|thesis OUT      write A's boundary (from
 *                                                  A.labels, or the thesis
 *                                                  grid method) to OUT
 * The file format is the robustness sets' (little-endian uint64 n, then n
 * pairs of float64). Prints "triangles best_seconds": the best of REPS
 * triangulations (workspace allocated once, outside the timing).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "surface/surface.h"
#include "bench_inputs.h"

static double now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int gen(const char *kind, size_t n, const char *path)
{
	double *xy = malloc(2 * n * sizeof(*xy) + 16);
	uint64_t n64;
	FILE *f;

	if (!xy)
		return 1;
	n64 = bench_make(kind, n, xy);
	f = fopen(path, "wb");
	if (!f || fwrite(&n64, 8, 1, f) != 1 ||
	    fwrite(xy, sizeof(double), 2 * n64, f) != 2 * n64 || fclose(f)) {
		perror(path);
		return 1;
	}
	free(xy);
	return 0;
}

/* The 2,000-point back (50 rows x 40 columns, row-major) constrained by its
 * outline: the lattice border, as the boundary from labels gives it. */
static int constrained(int reps)
{
	double xy[2 * 2000];
	surf_point p[2000];
	surf_tri t[4000];
	uint32_t poly[200];
	size_t n = bench_make("back", 2000, xy), k = 0, nt = 0;
	surf_mclain_opts o = { 0 };
	surf_mclain *m;
	double best = 1e30;

	for (size_t i = 0; i < n; i++)
		p[i] = (surf_point){ xy[2 * i], xy[2 * i + 1], 0 };
	for (int c = 0; c < 40; c++)
		poly[k++] = (uint32_t)c;
	for (int r = 1; r < 50; r++)
		poly[k++] = (uint32_t)(r * 40 + 39);
	for (int c = 38; c >= 0; c--)
		poly[k++] = (uint32_t)(49 * 40 + c);
	for (int r = 48; r >= 1; r--)
		poly[k++] = (uint32_t)(r * 40);
	o.boundary = poly;
	o.n_boundary = k;
	if (surf_mclain_new(n, &m))
		return 1;
	for (int r = 0; r < reps; r++) {
		double t0 = now();
		int ret = surf_mclain_run(m, p, n, &o, t, 4000, &nt, NULL);
		double dt = now() - t0;

		if (ret) {
			fprintf(stderr, "surf_mclain_run: %s\n", surf_strerror(ret));
			return 1;
		}
		if (dt < best)
			best = dt;
	}
	printf("%zu %.6f\n", nt, best);
	surf_mclain_free(m);
	return 0;
}

/* Reads "x y z" lines (a station points file) or indices (boundary). */
static double *read_xyz(const char *path, size_t *n)
{
	FILE *f = fopen(path, "r");
	double *xy = NULL, x, y, z;
	size_t cap = 0;

	*n = 0;
	if (!f) {
		perror(path);
		return NULL;
	}
	while (fscanf(f, "%lf %lf %lf", &x, &y, &z) == 3) {
		if (*n == cap) {
			double *t;

			cap = cap ? 2 * cap : 4096;
			t = realloc(xy, 2 * cap * sizeof(*xy));
			if (!t) {
				free(xy);
				fclose(f);
				return NULL;
			}
			xy = t;
		}
		xy[2 * *n] = x;
		xy[2 * *n + 1] = y;
		(*n)++;
	}
	fclose(f);
	return xy;
}

static int polygon(const char *pts_path, const char *bnd_path, int reps)
{
	size_t n, k = 0, nt = 0, cap;
	double *xy = read_xyz(pts_path, &n);
	uint32_t *poly = NULL;
	surf_point *p = NULL;
	surf_tri *t = NULL;
	surf_mclain *m = NULL;
	FILE *f = fopen(bnd_path, "r");
	unsigned long idx;
	int ret = 1;

	if (!xy || !f) {
		if (!f)
			perror(bnd_path);
		goto out;
	}
	poly = malloc(n * sizeof(*poly));
	p = malloc(n * sizeof(*p));
	cap = surf_mclain_bound(n);
	t = malloc(cap * sizeof(*t) + 16);
	if (!poly || !p || !t)
		goto out;
	while (k < n && fscanf(f, "%lu", &idx) == 1)
		poly[k++] = (uint32_t)idx;
	for (size_t i = 0; i < n; i++)
		p[i] = (surf_point){ xy[2 * i], xy[2 * i + 1], 0 };
	if (surf_mclain_new(n, &m))
		goto out;
	for (int pass = 0; pass < 2; pass++) {
		surf_mclain_opts o = { 0 };
		double best = 1e30;

		o.boundary = pass ? NULL : poly;
		o.n_boundary = pass ? 0 : k;
		for (int r = 0; r < reps; r++) {
			double t0 = now();
			int e = surf_mclain_run(m, p, n, &o, t, cap, &nt, NULL);
			double dt = now() - t0;

			if (e) {
				fprintf(stderr, "surf_mclain_run: %s\n",
					surf_strerror(e));
				goto out;
			}
			if (dt < best)
				best = dt;
		}
		printf("%s%zu %.6f", pass ? " " : "", nt, best);
	}
	printf("\n");
	ret = 0;
out:
	if (f)
		fclose(f);
	surf_mclain_free(m);
	free(t);
	free(p);
	free(poly);
	free(xy);
	return ret;
}

/* Writes the boundary of points file A (labels: from A.labels) to out. */
static int boundary(const char *pts_path, const char *how, const char *out)
{
	size_t n, nb = 0;
	double *xy = read_xyz(pts_path, &n);
	surf_point *p = NULL;
	uint32_t *b = NULL;
	int32_t *lab = NULL;
	FILE *f = NULL;
	int ret = 1, e;

	if (!xy)
		return 1;
	p = malloc(n * sizeof(*p));
	b = malloc(surf_boundary_bound(n) * sizeof(*b) + 16);
	lab = malloc(2 * n * sizeof(*lab));
	if (!p || !b || !lab)
		goto out;
	for (size_t i = 0; i < n; i++)
		p[i] = (surf_point){ xy[2 * i], xy[2 * i + 1], 0 };
	if (!strcmp(how, "labels")) {
		char path[4096];
		FILE *lf;

		snprintf(path, sizeof(path), "%s.labels", pts_path);
		lf = fopen(path, "r");
		if (!lf) {
			perror(path);
			goto out;
		}
		for (size_t i = 0; i < n; i++)
			if (fscanf(lf, "%d %d", &lab[2 * i], &lab[2 * i + 1]) != 2) {
				fprintf(stderr, "%s: short\n", path);
				fclose(lf);
				goto out;
			}
		fclose(lf);
		e = surf_boundary_from_labels(p, lab, n, b, surf_boundary_bound(n),
					      &nb);
	} else {
		e = surf_boundary_generate(p, n, NULL, 0, NULL, b,
					   surf_boundary_bound(n), &nb, NULL);
	}
	if (e) {
		fprintf(stderr, "boundary: %s\n", surf_strerror(e));
		goto out;
	}
	f = fopen(out, "w");
	if (!f) {
		perror(out);
		goto out;
	}
	for (size_t i = 0; i < nb; i++)
		fprintf(f, "%u\n", (unsigned)b[i]);
	ret = fclose(f) ? 1 : 0;
out:
	free(lab);
	free(b);
	free(p);
	free(xy);
	return ret;
}

int main(int argc, char **argv)
{
	uint64_t n;
	size_t nt = 0;
	int reps;
	double *xy, best = 1e30;
	surf_point *p;
	surf_tri *t;
	surf_mclain *m;
	FILE *f;

	if (argc == 5 && !strcmp(argv[1], "gen"))
		return gen(argv[2], strtoul(argv[3], NULL, 10), argv[4]);
	if (argc == 3 && !strcmp(argv[1], "constrained"))
		return constrained(atoi(argv[2]));
	if (argc == 5 && !strcmp(argv[1], "boundary"))
		return boundary(argv[2], argv[3], argv[4]);
	if (argc == 5 && !strcmp(argv[1], "polygon"))
		return polygon(argv[2], argv[3], atoi(argv[4]));
	if (argc != 3) {
		fprintf(stderr,
			"usage: %s gen KIND N FILE | %s FILE REPS | %s constrained REPS"
			" | %s polygon A BOUNDARY REPS"
			" | %s boundary A labels|thesis OUT\n",
			argv[0], argv[0], argv[0], argv[0], argv[0]);
		return 2;
	}
	reps = atoi(argv[2]);
	f = fopen(argv[1], "rb");
	if (!f || fread(&n, 8, 1, f) != 1) {
		perror(argv[1]);
		return 1;
	}
	xy = malloc(2 * n * sizeof(*xy) + 16);
	p = malloc(n * sizeof(*p) + 16);
	t = malloc(surf_mclain_bound(n) * sizeof(*t) + 16);
	if (!xy || !p || !t || fread(xy, sizeof(double), 2 * n, f) != 2 * n) {
		fprintf(stderr, "%s: short file\n", argv[1]);
		return 1;
	}
	fclose(f);
	for (size_t i = 0; i < n; i++)
		p[i] = (surf_point){ xy[2 * i], xy[2 * i + 1], 0 };
	if (surf_mclain_new(n, &m)) {
		fprintf(stderr, "out of memory\n");
		return 1;
	}
	for (int r = 0; r < reps; r++) {
		double t0 = now();
		int ret = surf_mclain_run(m, p, n, NULL, t, surf_mclain_bound(n),
					  &nt, NULL);
		double dt = now() - t0;

		if (ret) {
			fprintf(stderr, "surf_mclain_run: %s\n", surf_strerror(ret));
			return 1;
		}
		if (dt < best)
			best = dt;
	}
	printf("%zu %.6f\n", nt, best);
	surf_mclain_free(m);
	free(t);
	free(p);
	free(xy);
	return 0;
}
