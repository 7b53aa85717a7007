/*
 * Benchmark inputs shared by our driver and the peer drivers: the same
 * points bit for bit (a fixed generator, no libc rand).
 *   uniform: n points uniform in [0, 1000]^2
 *   lattice: a jittered square lattice (like the projected dot grid),
 *            sqrt(n) x sqrt(n), spacing 1, jitter +-0.15
 *   back:    the 40 x 50 projected back (2,000 points)
 */
#ifndef TESTS_BENCH_INPUTS_H
#define TESTS_BENCH_INPUTS_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t bench_rng = 1;

static inline double bench_unit(void)
{
	uint64_t z = (bench_rng += 0x9E3779B97F4A7C15ull);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	z ^= z >> 31;
	return (double)(z >> 11) * 0x1.0p-53;
}

/* Fills xy (2 n doubles); returns n actually generated (lattice rounds). */
static inline size_t bench_make(const char *kind, size_t n, double *xy)
{
	size_t k = 0;

	bench_rng = 12345;
	if (!strcmp(kind, "uniform")) {
		for (k = 0; k < n; k++) {
			xy[2 * k] = 1000.0 * bench_unit();
			xy[2 * k + 1] = 1000.0 * bench_unit();
		}
	} else if (!strcmp(kind, "lattice")) {
		size_t side = (size_t)ceil(sqrt((double)n));

		for (size_t j = 0; j < side && k < n; j++)
			for (size_t i = 0; i < side && k < n; i++, k++) {
				xy[2 * k] = i + 0.3 * (bench_unit() - 0.5);
				xy[2 * k + 1] = j + 0.3 * (bench_unit() - 0.5);
			}
	} else { /* back */
		int rows = 50, cols = 40;

		for (int r = 0; r < rows; r++)
			for (int c = 0; c < cols; c++, k++) {
				double u = (c - cols / 2.0) * 8.0;
				double v = (r - rows / 2.0) * 8.0;
				double z = 600.0 + 0.002 * u * u + 30.0 * cos(v / 90.0);
				double f = 600.0 / z;

				xy[2 * k] = u * f * (1.0 + 0.01 * sin(v / 40.0)) +
					    0.3 * (bench_unit() - 0.5);
				xy[2 * k + 1] = v * f + 0.3 * (bench_unit() - 0.5);
			}
	}
	return k;
}

#endif
