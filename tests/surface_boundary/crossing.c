/*
 * tests/surface_boundary: the self-intersection check (find_crossing in
 * surface/boundary.c, compiled into this program to reach it) against
 * the plain ordered scan over every pair of segments: on random polygons
 * (star-shaped ones, simple; random orders of random points, and points on
 * a small integer grid with repeated vertices, mostly crossing) both must
 * say the same, and where something crosses name the same first pair.
 *
 *   test_surface_crossing [N]      N polygons (default 20000)
 */
#include "surface/boundary.c"

#include <stdio.h>

/* The ordered scan alone: the first pair (i, then j) that repeats a vertex or crosses. */
static int ordered_scan(const surf_point *p, const uint32_t *seq, size_t h,
			size_t *ci, size_t *cj, int *rep)
{
	size_t i, j;

	*rep = 0;
	for (i = 0; i < h; i++) {
		double A[4];

		seg_box(p, seq[i], seq[(i + 1) % h], A);
		for (j = i + 1; j < h; j++) {
			double B[4];

			if (seq[j] == seq[i]) {
				*rep = 1;
				*ci = i;
				*cj = j;
				return 1;
			}
			seg_box(p, seq[j], seq[(j + 1) % h], B);
			if (!boxes_apart(A, B) && pair_meets(p, seq, h, i, j)) {
				*ci = i;
				*cj = j;
				return 1;
			}
		}
	}
	return 0;
}

static unsigned long long rng_state = 88172645463325252ULL;

static double rnd(void)
{
	rng_state ^= rng_state << 13;
	rng_state ^= rng_state >> 7;
	rng_state ^= rng_state << 17;
	return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

int main(int argc, char **argv)
{
	const long n_poly = argc > 1 ? atol(argv[1]) : 20000;
	surf_point p[64];
	uint32_t seq[64];
	long t, n_simple = 0, n_cross = 0;

	for (t = 0; t < n_poly; t++) {
		const size_t h = 4 + (size_t)(rnd() * 60);
		const int mode = (int)(t % 4);
		size_t i, a1 = 0, b1 = 0, a2 = 0, b2 = 0;
		int r1 = 0, r2 = 0, f1, f2;

		for (i = 0; i < h; i++) {
			const double a = 2 * M_PI * (double)i / (double)h;

			if (mode == 0) { /* star-shaped: simple */
				const double r = 1 + 0.5 * rnd();

				p[i].x = r * cos(a);
				p[i].y = r * sin(a);
			} else if (mode == 1) { /* a 6 x 6 grid: collinear, touching */
				p[i].x = (int)(rnd() * 6);
				p[i].y = (int)(rnd() * 6);
			} else if (mode == 2) { /* nearly a circle, a few vertices flipped */
				const double r = 1 + 0.05 * rnd();

				p[i].x = (rnd() < 0.05 ? -1 : 1) * r * cos(a);
				p[i].y = r * sin(a);
			} else {
				p[i].x = rnd();
				p[i].y = rnd();
			}
			p[i].z = 0;
			seq[i] = (uint32_t)i;
		}
		if (mode == 1 && rnd() < 0.3)
			seq[(size_t)(rnd() * (double)h)] = seq[(size_t)(rnd() * (double)h)];
		f1 = find_crossing(p, seq, h, &a1, &b1, &r1);
		f2 = ordered_scan(p, seq, h, &a2, &b2, &r2);
		if (f1 != f2 || (f1 && (a1 != a2 || b1 != b2 || r1 != r2))) {
			fprintf(stderr,
				"polygon %ld (kind %d, %zu vertices): find_crossing %d (%zu, %zu, repeat %d), ordered scan %d (%zu, %zu, repeat %d)\n",
				t, mode, h, f1, a1, b1, r1, f2, a2, b2, r2);
			return 1;
		}
		if (f1)
			n_cross++;
		else
			n_simple++;
	}
	printf("%ld polygons: %ld simple, %ld crossing; the same answers and first pairs\n",
	       n_poly, n_simple, n_cross);
	/* both kinds must have been met, or the comparison proved little */
	return n_simple > n_poly / 10 && n_cross > n_poly / 10 ? 0 : 1;
}
