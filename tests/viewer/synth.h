/* Synthetic backs for the viewer tests: a lattice with known shape. */
#ifndef TESTS_VIEWER_SYNTH_H
#define TESTS_VIEWER_SYNTH_H

#include "surface/surface.h"

#include <stddef.h>

typedef struct synth_back {
	surf_point *pts;
	size_t n_pts;
	surf_tri *tris;
	size_t n_tris;
	uint32_t *bound; /* the lattice's outline, counter-clockwise */
	size_t n_bound;
	int nx, ny;
} synth_back;

typedef struct synth_opts {
	int nx, ny;         /* lattice size (41 x 51 by default) */
	double x0, dx;      /* first column x and spacing (mm) */
	double y0, dy;
	double xc;          /* the back's mid-line (symmetry axis) */
	double hump;        /* height of a Gaussian hump right of the mid-line */
	double hump_x, hump_y, hump_sigma;
	double jitter;      /* +- mm on interior x, y (deterministic) */
	int cut_corner;     /* leave the top-left corner cells out */
} synth_opts;

void synth_defaults(synth_opts *o);
/* Depth of the smooth back (without jitter effects) at (x, y). */
double synth_z(const synth_opts *o, double x, double y);
int synth_make(const synth_opts *o, synth_back *b);
void synth_free(synth_back *b);

#endif
