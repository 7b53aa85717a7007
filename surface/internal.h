/*
 * surface/internal.h: helpers shared inside the surface module only.
 * No other module includes this header.
 */
#ifndef SURFACE_INTERNAL_H
#define SURFACE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "surface/surface.h"

#define SURF_NONE UINT32_MAX

/*
 * Exact sign of |a - p|^2 - |b - p|^2 (-1, 0, 1): is a closer to p than b?
 * (predicates.c)
 */
int surf_cmp_dist(const double p[2], const double a[2], const double b[2]);

/*
 * Duplicate detection over the points i with skip[i] == 0 (skip may be
 * NULL). dup_of[i] = the lowest index coinciding with i, or SURF_NONE when
 * i is the first of its group (or skipped). `table` is caller scratch of
 * tmask + 1 entries (a power of two >= 2 n). Returns the number of
 * duplicates. Coordinates must be finite. (dups.c)
 */
size_t surf_dedup(const surf_point *pts, size_t n, const uint8_t *skip,
		  uint32_t *table, size_t tmask, uint32_t *dup_of);

/*
 * The orientation filter of surf_orient2d, inlined for the search loops;
 * falls back to the exact adaptive routine when it cannot decide.
 */
#define SURF_CCW_ERRBOUND_A ((3.0 + 16.0 * 0x1p-53) * 0x1p-53)

static inline double surf_orient2d_fast(const double *a, const double *b,
					const double *c)
{
	double dl = (a[0] - c[0]) * (b[1] - c[1]);
	double dr = (a[1] - c[1]) * (b[0] - c[0]);
	double det = dl - dr;
	double bound = SURF_CCW_ERRBOUND_A *
		       ((dl < 0 ? -dl : dl) + (dr < 0 ? -dr : dr));

	if (det >= bound || -det >= bound)
		return det;
	return surf_orient2d(a, b, c);
}

/* The smallest power of two >= n (n >= 1). */
static inline size_t surf_pow2(size_t n)
{
	size_t p = 1;

	while (p < n)
		p <<= 1;
	return p;
}

#endif /* SURFACE_INTERNAL_H */
