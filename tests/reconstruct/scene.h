/*
 * tests/reconstruct: a synthetic station (camera, projector with a rotated
 * dot grid, an ellipsoidal "back" in front of a wall) with exact ground
 * truth, independent of the simulator, for the labelling and 3-D tests.
 */
#ifndef TESTS_RECONSTRUCT_SCENE_H
#define TESTS_RECONSTRUCT_SCENE_H

#include "calib/calib.h"
#include "tests/reconstruct/synth.h"

typedef struct scene_dot {
	int row, col, visible; /* 1 back, 2 wall, 0 hidden */
	double u, v, xs[3];    /* distorted pixel, station-frame point */
} scene_dot;

/* Fills st (free with calib_station_free) with the synthetic station. */
int scene_station(calib_station *st);
/*
 * Traces every dot; writes rows*cols entries into truth (caller-sized)
 * and the visible ones as synth dots (returns their count in *n_dots).
 */
int scene_trace(const calib_station *st, scene_dot *truth, synth_dot *dots,
		size_t *n_dots);

#endif
