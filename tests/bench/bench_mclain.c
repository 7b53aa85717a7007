/*
 * Our side of the McLain benchmark: bench_mclain KIND N REPS
 * prints "triangles best_seconds" (triangulation alone, workspace reused).
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "surface/surface.h"
#include "bench_inputs.h"

static double now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv)
{
	size_t n, nt = 0;
	int reps;
	double *xy, best = 1e30;
	surf_point *p;
	surf_tri *t;
	surf_mclain *m;

	if (argc != 4) {
		fprintf(stderr, "usage: %s uniform|lattice|back N REPS\n", argv[0]);
		return 2;
	}
	n = strtoul(argv[2], NULL, 10);
	reps = atoi(argv[3]);
	xy = malloc(2 * n * sizeof(*xy) + 16);
	n = bench_make(argv[1], n, xy);
	p = malloc(n * sizeof(*p));
	t = malloc(surf_mclain_bound(n) * sizeof(*t));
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
