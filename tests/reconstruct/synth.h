/* tests/reconstruct: synthetic dot frames with known centres. */
#ifndef TESTS_RECONSTRUCT_SYNTH_H
#define TESTS_RECONSTRUCT_SYNTH_H

#include <stddef.h>

#include "cv/cv.h"

typedef struct synth_dot {
	double u, v, flux, sigma;
} synth_dot;

typedef struct synth_opts {
	int width, height, depth; /* depth 8 or 16 */
	double noise;             /* read noise sigma, sensor units */
	double ramp0, ramp_x, ramp_y; /* ambient: ramp0 + ramp_x * x + ramp_y * y */
	unsigned seed;
} synth_opts;

/*
 * Renders the ambient frame and the dot frame (ambient + dots), each with
 * its own noise; pixel values integrate each Gaussian dot over the pixel.
 * Images are allocated with cvw_image_new.
 */
int synth_render(const synth_opts *o, const synth_dot *dots, size_t n,
		 cvw_image *ambient, cvw_image *frame);

/*
 * A jittered lattice of n_rows x n_cols dots with pitch px, starting at
 * (x0, y0); dot (mr, mc) is the marker (flux x3, sigma x1.6). Returns the
 * number written (<= cap).
 */
size_t synth_lattice(int n_rows, int n_cols, double x0, double y0,
		     double pitch, double flux, double sigma, int mr, int mc,
		     unsigned seed, synth_dot *out, size_t cap);

#endif
