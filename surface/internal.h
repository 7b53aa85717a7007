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

/* The smallest power of two >= n (n >= 1). */
static inline size_t surf_pow2(size_t n)
{
	size_t p = 1;

	while (p < n)
		p <<= 1;
	return p;
}

#endif /* SURFACE_INTERNAL_H */
