/*
 * An independent checker of triangulations for the McLain tests.
 *
 * It shares nothing with surface/mclain.c but the exact predicates (which
 * have their own tests against integer ground truth): it recomputes the
 * distinct points by sorting, the convex hull by Andrew's monotone chain,
 * and checks orientation, edge pairing, the boundary cycle, areas, the
 * triangle count and local Delaunayhood.
 */
#ifndef TESTS_SURFACE_MCLAIN_VALIDATE_H
#define TESTS_SURFACE_MCLAIN_VALIDATE_H

#include <stddef.h>
#include <stdint.h>

#include "surface/surface.h"

typedef struct val_opts {
	/* points that must not appear (deleted / outside), may be NULL */
	const uint8_t *excluded;
	/* constrained: the polygon (CCW, input indices) the triangles must
	 * tile exactly; NULL = unconstrained (the convex hull) */
	const uint32_t *poly;
	size_t n_poly;
	int check_delaunay; /* every interior edge locally Delaunay */
} val_opts;

/*
 * Returns 0 when valid, else -1 with a reason in msg. n_expect_used (or
 * SIZE_MAX to skip) is the number of points that must be covered.
 */
int val_check(const surf_point *pts, size_t n_pts, const surf_tri *tris,
	      size_t n_tris, const val_opts *o, char *msg, size_t msg_len);

/* Distinct (x, y) among the points not excluded, by sorting. */
size_t val_count_distinct(const surf_point *pts, size_t n_pts,
			  const uint8_t *excluded);

/* Points on the convex hull boundary (collinear ones included). */
size_t val_hull_count(const surf_point *pts, size_t n_pts,
		      const uint8_t *excluded);

#endif
