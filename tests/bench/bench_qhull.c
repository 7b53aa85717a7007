/*
 * Qhull peer: qdelaunay through libqhull_r ("qhull d Qbb Qt", triangulated
 * output), counting the lower-hull facets.
 *   bench_qhull FILE REPS  ->  "triangles best_seconds"
 */
#include <libqhull_r/qhull_ra.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv)
{
	uint64_t n = 0;
	double *xy, best = 1e30;
	size_t tris = 0;
	int reps;
	FILE *f;

	if (argc != 3) {
		fprintf(stderr, "usage: %s FILE REPS\n", argv[0]);
		return 2;
	}
	f = fopen(argv[1], "rb");
	if (!f || fread(&n, 8, 1, f) != 1)
		return 1;
	xy = malloc(2 * n * sizeof(*xy));
	if (!xy || fread(xy, sizeof(double), 2 * n, f) != 2 * n)
		return 1;
	fclose(f);
	reps = atoi(argv[2]);
	for (int r = 0; r < reps; r++) {
		qhT qh_qh;
		qhT *qh = &qh_qh;
		facetT *facet;
		int curlong, totlong;
		double t0 = now(), dt;
		char opts[] = "qhull d Qbb Qt";
		int ec;

		qh_zero(qh, stderr);
		ec = qh_new_qhull(qh, 2, (int)n, xy, False, opts, NULL, stderr);
		tris = 0;
		if (!ec) {
			FORALLfacets {
				if (!facet->upperdelaunay)
					tris++;
			}
		}
		dt = now() - t0;
		qh_freeqhull(qh, !qh_ALL);
		qh_memfreeshort(qh, &curlong, &totlong);
		if (ec)
			return 1;
		if (dt < best)
			best = dt;
	}
	printf("%zu %.6f\n", tris, best);
	free(xy);
	return 0;
}
