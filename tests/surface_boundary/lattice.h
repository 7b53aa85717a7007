/* Synthetic dot lattices for the boundary tests: a mask of (row, col)
 * cells, a smooth distortion, exact ground truth for the region. */
#ifndef TESTS_SURFACE_BOUNDARY_LATTICE_H
#define TESTS_SURFACE_BOUNDARY_LATTICE_H

#include "surface/surface.h"

#include <stddef.h>
#include <stdint.h>

typedef struct lat {
	int rows, cols;
	unsigned char *mask; /* rows*cols, 1 = a dot */
	double sx, sy;       /* spacing */
	double warp;         /* distortion amplitude in spacings */
	double jitter;       /* random jitter in spacings */
	unsigned seed;
	/* generated */
	surf_point *pts;
	int32_t *labels;
	int *at; /* rows*cols: point index or -1 */
	size_t n;
} lat;

int lat_new(lat *l, int rows, int cols);
void lat_free(lat *l);
void lat_fill(lat *l, int r0, int c0, int r1, int c1, int v); /* inclusive */
int lat_build(lat *l);
/* Position of lattice node (r, c) (also of missing dots). */
void lat_pos(const lat *l, double r, double c, double *x, double *y);
/* Area of the union of cells with >= 3 corners present (ground truth). */
double lat_area(const lat *l);
double poly_area(const surf_point *p, const uint32_t *idx, size_t n);
/* 1 if q lies strictly inside, 0 on, -1 outside (independent test code,
 * long double winding). */
int poly_side(const surf_point *p, const uint32_t *idx, size_t n,
	      double qx, double qy);
/* Does any segment of the polygon meet the open box? */
int poly_meets_box(const surf_point *p, const uint32_t *idx, size_t n,
		   double x0, double y0, double x1, double y1);

#endif
