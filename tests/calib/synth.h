/*
 * A small independent renderer of calibration poses for the calib tests:
 * a chessboard with a plain area, seen by a distorted pinhole camera, with
 * a distorted pinhole dot projector. Its own projection code (not calib's)
 * so that the tests compare calib against an independent truth.
 */
#ifndef TESTS_CALIB_SYNTH_H
#define TESTS_CALIB_SYNTH_H

#include "calib/calib.h"
#include "cv/cv.h"

struct synth_cam {
	int w, h;
	double fx, fy, cx, cy, k1, k2, p1, p2, k3;
};

struct synth_proj {
	int rows, cols, mrow, mcol;
	double fx, cx, cy, k1;   /* grid units: dot (r, c) at (c, r) */
	double R[9], t[3];       /* X_p = R X_c + t */
};

struct synth_pose {
	double R[9], t[3];       /* board -> camera */
};

struct synth_truth_dot {
	int row, col, on_plain;
	double u, v, xc[3];
};

struct synth {
	struct synth_cam cam;
	struct synth_proj proj;
	calib_capture_desc desc;
	int n_poses;
	struct synth_pose pose[24];
	double noise;            /* DN RMS */
	unsigned long long seed;
};

/* The standard synthetic station (960x600 camera, 40x50 dots, n poses). */
void synth_init(struct synth *s, int n_poses);
/*
 * Renders pose i: 8-bit board and dots images (owned, release with
 * cvw_image_release) and the truth of each dot that hits the board
 * (malloc'd, *n_truth entries).
 */
int synth_render(const struct synth *s, int i, cvw_image *board, cvw_image *dots,
		 struct synth_truth_dot **truth, size_t *n_truth);

#endif
