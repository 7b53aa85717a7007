/*
 * bench_surface_boundary [A]: time of the boundary methods (not a test).
 * Prints a table: input, points, method, vertices, best-of-N milliseconds,
 * for the committed back (if A is given) and synthetic backs of 2k, 20k,
 * 200k dots (the lattice of the tests, scaled).
 */
#include "lattice.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static void bench(const char *name, const surf_point *p, const int32_t *lab,
		  size_t n)
{
	uint32_t *idx = malloc(n * sizeof(*idx));
	int reps = n > 50000 ? 3 : n > 5000 ? 10 : 50, m;

	for (m = 0; m < 4; m++) {
		double best = INFINITY;
		size_t h = 0;
		int k, rc = 0;
		surf_labels_report rep = { 0 };

		if (m >= 2 && !lab)
			break;
		for (k = 0; k < reps; k++) {
			surf_boundary_opts o = { .thesis_only = m == 1 };
			double t0 = now_ms();

			if (m < 2)
				rc = surf_boundary_generate(p, n, NULL, 0, &o, idx, n, &h, NULL);
			else {
				surf_labels_opts lo = { m == 2 ? 0 : -1 };

				rc = surf_boundary_from_labels_ex(p, lab, n, &lo, idx, n,
								  &h, &rep);
			}
			best = fmin(best, now_ms() - t0);
		}
		printf("%-22s %8zu  %-24s %6zu  %9.3f%s", name, n,
		       m == 0 ? "thesis + tracing" : m == 1 ? "thesis only" :
		       m == 2 ? "labels' contour" : "labels, no 3-D test",
		       h, best, rc ? "  (failed)" : "");
		if (m == 2)
			printf("  (%zu pairs cut, %zu points left out)", rep.n_cut,
			       rep.n_left_out);
		printf("\n");
	}
	free(idx);
}

int main(int argc, char **argv)
{
	static const int scales[] = { 1, 3, 10 };
	size_t si;

	printf("%-22s %8s  %-24s %6s  %9s\n", "input", "points", "method", "verts",
	       "best ms");
	if (argc > 1) {
		char lp[4096], err[256];
		surf_point *p = NULL;
		int32_t *lab = NULL;
		size_t n = 0;
		FILE *f = fopen(argv[1], "r");

		if (!f || surf_points_read(f, argv[1], &p, &n, err, sizeof(err))) {
			fprintf(stderr, "%s: cannot read\n", argv[1]);
			return 1;
		}
		fclose(f);
		snprintf(lp, sizeof(lp), "%s.labels", argv[1]);
		f = fopen(lp, "r");
		if (f && surf_labels_read(f, lp, n, &lab, err, sizeof(err)) != 0)
			lab = NULL;
		if (f)
			fclose(f);
		bench("committed back", p, lab, n);
		free(p);
		free(lab);
	}
	for (si = 0; si < sizeof(scales) / sizeof(scales[0]); si++) {
		int scale = scales[si];
		lat l;
		int r, rows = 50 * scale, cols = 44 * scale;
		char name[64];

		lat_new(&l, rows, cols);
		for (r = 0; r < rows; r++) {
			int in = (int)lround(3.0 * scale * exp(-pow((r - 20.0 * scale) / (8.0 * scale), 2)));

			if (r < 44 * scale)
				lat_fill(&l, r, 8 * scale + in, r, 36 * scale - 1 - in, 1);
			if (r >= 6 * scale && r < 36 * scale) {
				lat_fill(&l, r, 0, r, 5 * scale - 1, 1);
				lat_fill(&l, r, 39 * scale, r, cols - 1, 1);
			}
			if (r >= 36 * scale && r < 44 * scale)
				lat_fill(&l, r, 0, r, cols - 1, 1);
			if (r >= 44 * scale)
				lat_fill(&l, r, 17 * scale, r, 27 * scale - 1, 1);
		}
		l.warp = 0.4 * scale;
		l.jitter = 0.05;
		lat_build(&l);
		snprintf(name, sizeof(name), "synthetic back x%d", scale * scale);
		bench(name, l.pts, l.labels, l.n);
		lat_free(&l);
	}
	return 0;
}
