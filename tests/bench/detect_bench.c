/*
 * Detection benchmark driver (not a test): our detector against OpenCV's
 * SimpleBlobDetector on the same frame in the same run, time and centroid
 * accuracy against the simulator's truth; and frames-to-points time of the
 * whole reconstruction. Prints a table. Run through tests/bench/detect.sh.
 *
 *   detect_bench --dots D.png --ambient A.png [--truth truth.tsv]
 *                [--calib calib.yml] [--reps N] [--threads N]
 *
 * With a calibration, the whole scan runs on one thread (CPU and wall
 * time) and, in alternate blocks of 5 runs, on a pool of --threads
 * (default one per core; wall time, and the CPU time of all threads).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "calib/calib.h"
#include "cv/cv.h"
#include "reconstruct/reconstruct.h"
#include "station/pool.h"
#include "tests/reconstruct/truth.h"

/*
 * CPU time of the process (all threads), ms: the machine is shared, so
 * wall time measures the neighbours as much as the code.
 */
static double now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/* Wall time, ms: what the technician waits (the parallel runs' figure). */
static double wall_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double median(double *t, int n)
{
	qsort(t, (size_t)n, sizeof(*t), cmp_double);
	return t[n / 2];
}

/* Accuracy of a list of centres against the visible truth. */
static void accuracy(const truth_dot *t, size_t n_t, const double *uv, size_t n,
		     size_t *found, size_t *falsed, double *rms)
{
	char *taken = calloc(n_t + 1, 1);
	double se = 0;
	size_t i, j, nv = 0;

	*found = *falsed = 0;
	for (j = 0; j < n_t; j++)
		nv += t[j].visible != 0;
	for (i = 0; i < n; i++) {
		double best = 2.25;
		long bj = -1;

		for (j = 0; j < n_t; j++) {
			double du = t[j].u - uv[2 * i], dv = t[j].v - uv[2 * i + 1];

			if (t[j].visible && du * du + dv * dv < best) {
				best = du * du + dv * dv;
				bj = (long)j;
			}
		}
		if (bj < 0) {
			/* a real dot the truth calls hidden (merged), found where it is? */
			for (j = 0; j < n_t; j++) {
				double du = t[j].u - uv[2 * i], dv = t[j].v - uv[2 * i + 1];

				if (!t[j].visible && du * du + dv * dv < 0.09)
					break;
			}
			if (j == n_t)
				(*falsed)++;
			continue;
		}
		if (taken[bj]) {
			(*falsed)++;
			continue;
		}
		taken[bj] = 1;
		(*found)++;
		se += best;
	}
	*rms = *found ? sqrt(se / *found) : 0;
	(void)nv;
	free(taken);
}

int main(int argc, char **argv)
{
	const char *dots_path = NULL, *amb_path = NULL, *truth_path = NULL;
	const char *calib_path = NULL;
	int reps = 15, i, ret;
	unsigned threads = 0;
	char err[512] = "";
	cvw_image dots = { 0 }, amb = { 0 }, diff = { 0 };
	truth_dot *truth = NULL;
	size_t n_truth = 0, n_vis = 0, k;
	rec_session *s = NULL;
	rec_result res;
	double *t_ours, *t_blob, *t_diff, *t_full = NULL, *uv;
	double *w_full, *t_par, *w_par;
	rec_session *sp = NULL;
	st_pool *pool = NULL;
	cvw_blob *blobs;
	cvw_blob_params bp;
	size_t n_blobs = 0, cap = 200000;
	calib_station st;
	int have_calib = 0;

	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--dots") && i + 1 < argc)
			dots_path = argv[++i];
		else if (!strcmp(argv[i], "--ambient") && i + 1 < argc)
			amb_path = argv[++i];
		else if (!strcmp(argv[i], "--truth") && i + 1 < argc)
			truth_path = argv[++i];
		else if (!strcmp(argv[i], "--calib") && i + 1 < argc)
			calib_path = argv[++i];
		else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
			threads = (unsigned)atoi(argv[++i]);
		else if (!strcmp(argv[i], "--reps") && i + 1 < argc)
			reps = atoi(argv[++i]);
		else {
			fprintf(stderr, "usage: detect_bench --dots D.png --ambient A.png [--truth T.tsv] [--calib C.yml] [--reps N]\n");
			return 2;
		}
	}
	if (!dots_path || !amb_path || reps < 1) {
		fprintf(stderr, "detect_bench: --dots and --ambient are required\n");
		return 2;
	}
	if (cvw_image_read(dots_path, &dots, err, sizeof(err)) ||
	    cvw_image_read(amb_path, &amb, err, sizeof(err))) {
		fprintf(stderr, "detect_bench: %s\n", err);
		return 3;
	}
	if (truth_path && truth_read(truth_path, &truth, &n_truth, err, sizeof(err))) {
		fprintf(stderr, "detect_bench: %s\n", err);
		return 3;
	}
	for (k = 0; k < n_truth; k++)
		n_vis += truth[k].visible != 0;
	t_ours = calloc((size_t)reps, sizeof(double));
	t_blob = calloc((size_t)reps, sizeof(double));
	t_diff = calloc((size_t)reps, sizeof(double));
	t_full = calloc((size_t)reps, sizeof(double));
	w_full = calloc((size_t)reps, sizeof(double));
	t_par = calloc((size_t)reps, sizeof(double));
	w_par = calloc((size_t)reps, sizeof(double));
	blobs = calloc(cap, sizeof(*blobs));
	uv = calloc(2 * cap, sizeof(double));
	if (!t_ours || !t_blob || !t_diff || !t_full || !w_full || !t_par ||
	    !w_par || !blobs || !uv)
		return 1;

	/* ours: detection only */
	ret = rec_session_new(NULL, dots.width, dots.height, 20000, NULL, &s, err,
			      sizeof(err));
	if (ret) {
		fprintf(stderr, "detect_bench: %s\n", err);
		return 1;
	}
	for (i = 0; i < reps; i++) {
		double t0 = now_ms();

		ret = rec_detect(s, &dots, &amb, &res, err, sizeof(err));
		t_ours[i] = now_ms() - t0;
		if (ret) {
			fprintf(stderr, "detect_bench: %s\n", err);
			return 1;
		}
	}

	/* the peer: SimpleBlobDetector on the 8-bit difference */
	if (cvw_image_new(dots.width, dots.height, 8, &diff))
		return 1;
	for (i = 0; i < reps; i++) {
		double t0 = now_ms(), t1;
		int x, y, shift = 0;

		if (dots.depth == 16) {
			/* scale the sensor range into 8 bits */
			int maxv = 0;

			for (y = 0; y < dots.height; y += 8)
				for (x = 0; x < dots.width; x += 8) {
					int v = ((uint16_t *)((uint8_t *)dots.data + y * dots.stride))[x];

					if (v > maxv)
						maxv = v;
				}
			while ((maxv >> shift) > 255)
				shift++;
		}
		for (y = 0; y < dots.height; y++) {
			uint8_t *o = (uint8_t *)diff.data + y * diff.stride;

			for (x = 0; x < dots.width; x++) {
				int v;

				if (dots.depth == 8)
					v = (int)((uint8_t *)dots.data)[y * dots.stride + x] -
					    (int)((uint8_t *)amb.data)[y * amb.stride + x];
				else
					v = ((int)((uint16_t *)((uint8_t *)dots.data + y * dots.stride))[x] -
					     (int)((uint16_t *)((uint8_t *)amb.data + y * amb.stride))[x]) >> shift;
				o[x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
			}
		}
		t1 = now_ms();
		t_diff[i] = t1 - t0;
		cvw_blob_params_default(&bp);
		bp.min_threshold = 10;
		bp.max_threshold = 200;
		bp.threshold_step = 10;
		bp.min_area = 3;
		bp.max_area = 2500;
		bp.min_dist_between_blobs = 3;
		bp.filter_by_convexity = 0;
		bp.filter_by_inertia = 0;
		ret = cvw_blobs_simple(&diff, &bp, blobs, cap, &n_blobs, err, sizeof(err));
		t_blob[i] = now_ms() - t1;
		if (ret) {
			fprintf(stderr, "detect_bench: %s\n", err);
			return 1;
		}
	}

	printf("# detection on %s (%dx%d, %d-bit), median of %d runs\n", dots_path,
	       dots.width, dots.height, dots.depth, reps);
	printf("%-34s %10s %8s %8s %8s %8s %12s\n", "detector", "CPU ms", "best",
	       "dots", "found %", "false", "RMS px");
	{
		size_t found = 0, falsed = 0;
		double rms = 0;
		double mo = median(t_ours, reps), mb = median(t_blob, reps), md;

		ret = rec_detect(s, &dots, &amb, &res, err, sizeof(err));
		for (k = 0; k < res.n_dots; k++) {
			uv[2 * k] = res.dots[k].u;
			uv[2 * k + 1] = res.dots[k].v;
		}
		if (truth)
			accuracy(truth, n_truth, uv, res.n_dots, &found, &falsed, &rms);
		printf("%-34s %10.2f %8.2f %8zu %8.2f %8zu %12.4f\n",
		       "ours (diff inside)", mo, t_ours[0], res.n_dots,
		       n_vis ? 100.0 * found / n_vis : 0, falsed, rms);
		for (k = 0; k < n_blobs && k < cap; k++) {
			uv[2 * k] = blobs[k].u;
			uv[2 * k + 1] = blobs[k].v;
		}
		if (truth)
			accuracy(truth, n_truth, uv, n_blobs < cap ? n_blobs : cap,
				 &found, &falsed, &rms);
		printf("%-34s %10.2f %8.2f %8zu %8.2f %8zu %12.4f\n",
		       "OpenCV SimpleBlobDetector", mb, t_blob[0], n_blobs,
		       n_vis ? 100.0 * found / n_vis : 0, falsed, rms);
		md = median(t_diff, reps); /* sorts: t_diff[0] is the best after it */
		printf("%-34s %10.2f %8.2f\n", "  (+ its 8-bit difference image)",
		       md, t_diff[0]);
		printf("speed-up (peer / ours)             %10.1fx\n", mb / mo);
	}
	rec_session_free(s);
	s = NULL;

	if (calib_path) {
		if (calib_station_load(calib_path, &st, err, sizeof(err))) {
			fprintf(stderr, "detect_bench: %s\n", err);
			return 3;
		}
		have_calib = 1;
		ret = rec_session_new(&st, dots.width, dots.height,
				      2 * (size_t)st.projector.rows * st.projector.cols + 4096,
				      NULL, &s, err, sizeof(err));
		if (!ret)
			ret = rec_session_new(&st, dots.width, dots.height,
					      2 * (size_t)st.projector.rows * st.projector.cols + 4096,
					      NULL, &sp, err, sizeof(err));
		if (ret) {
			fprintf(stderr, "detect_bench: %s\n", err);
			return 1;
		}
		if (st_pool_new(threads, &pool)) {
			fprintf(stderr, "detect_bench: no thread pool\n");
			return 1;
		}
		{
			rec_runner r = st_pool_runner(pool);

			if (rec_session_set_runner(sp, &r)) {
				fprintf(stderr, "detect_bench: set_runner failed\n");
				return 1;
			}
		}
		/*
		 * One thread and the pool in alternate blocks of 5 runs: both
		 * see the same neighbours on a shared machine, and each block
		 * runs on its own session's warm buffers, as a station's
		 * captures do.
		 */
		for (i = 0; i < reps; i += 5) {
			int j, n = reps - i < 5 ? reps - i : 5;

			for (j = i; j < i + n && !ret; j++) {
				double t0 = now_ms(), w0 = wall_ms();

				ret = rec_session_run(s, &dots, &amb, &res, err, sizeof(err));
				t_full[j] = now_ms() - t0;
				w_full[j] = wall_ms() - w0;
			}
			for (j = i; j < i + n && !ret; j++) {
				double t0 = now_ms(), w0 = wall_ms();

				ret = rec_session_run(sp, &dots, &amb, &res, err, sizeof(err));
				t_par[j] = now_ms() - t0;
				w_par[j] = wall_ms() - w0;
			}
			if (ret) {
				fprintf(stderr, "detect_bench: %s\n", err);
				return 1;
			}
		}
		printf("\n# frames to points (detect, label, triangulate, segment), ms, median and best of %d runs\n",
		       reps);
		printf("%-34s %10s %8s %10s %8s\n", "", "wall ms", "best", "CPU ms", "best");
		{
			char what[64];
			double mw = median(w_full, reps), mf = median(t_full, reps);

			printf("%-34s %10.2f %8.2f %10.2f %8.2f  (%zu dots -> %zu points)\n",
			       "ours, whole scan, 1 thread", mw, w_full[0], mf, t_full[0],
			       res.n_dots, res.n_points);
			mw = median(w_par, reps);
			mf = median(t_par, reps);
			snprintf(what, sizeof(what), "ours, whole scan, %u threads",
				 st_pool_size(pool));
			printf("%-34s %10.2f %8.2f %10.2f %8.2f  (CPU time of all threads)\n",
			       what, mw, w_par[0], mf, t_par[0]);
		}
		if (truth) {
			truth_score sc;

			truth_score_result(truth, n_truth, &res, st.projector.marker_row,
					   st.projector.marker_col, NULL, &sc);
			printf("%-34s %10zu mislabels, 3-D RMS %.3f mm over %zu subject points\n",
			       "", sc.n_mislabel, sc.rms_3d, sc.n_subject_points);
		}
		rec_session_free(s);
		rec_session_free(sp);
		st_pool_free(pool);
		calib_station_free(&st);
	}
	(void)have_calib;
	cvw_image_release(&dots);
	cvw_image_release(&amb);
	cvw_image_release(&diff);
	free(truth);
	free(t_ours);
	free(t_blob);
	free(t_diff);
	free(t_full);
	free(w_full);
	free(t_par);
	free(w_par);
	free(blobs);
	free(uv);
	return 0;
}
