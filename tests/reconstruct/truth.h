/* tests/reconstruct: the simulator's ground truth (truth.tsv), tests only. */
#ifndef TESTS_RECONSTRUCT_TRUTH_H
#define TESTS_RECONSTRUCT_TRUTH_H

#include <stddef.h>

#include "reconstruct/reconstruct.h"

typedef struct truth_dot {
	int row, col, visible; /* visible: 1 subject, 2 wall, 0 hidden */
	double u, v, x, y, z;
} truth_dot;

/* Reads `row col visible u v x y z` (header line first). malloc'd array. */
int truth_read(const char *path, truth_dot **out, size_t *n, char *err,
	       size_t err_len);

/* Scores of detections against the truth. */
typedef struct truth_score {
	size_t n_visible;     /* truth dots with visible != 0 */
	size_t n_found;       /* of them, matched by a detection within 1.5 px */
	size_t n_false;       /* detections matching no visible truth dot (see n_hidden_exact) */
	size_t n_hidden_exact; /* detections within 0.3 px of a dot the truth marks
				* hidden (a real dot; not counted as false) */
	double centroid_rms;  /* px, over the matched */
	double centroid_max;
	size_t n_points, n_mislabel, n_wall_points;
	size_t n_subject;     /* truth dots with visible == 1 */
	size_t n_subject_points; /* points correctly labelled on the subject */
	double rms_3d, max_3d; /* mm, over the subject points */
	double mean_err[3];   /* mm, mean of (reconstructed - true) */
	int marker_ok;        /* the flagged marker is the marker's dot */
} truth_score;

/*
 * Matches every detection to the nearest visible truth dot; match[i] (n_dots
 * entries, may be NULL) receives the truth index or -1. marker_row/col may
 * be -1 if unknown.
 */
void truth_score_result(const truth_dot *t, size_t n_t, const rec_result *res,
			int marker_row, int marker_col, long *match,
			truth_score *sc);

#endif
