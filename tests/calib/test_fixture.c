/*
 * The station calibration of a fixture set (made by `station calibrate
 * station` in an earlier test) against the simulator's truth (truth.json,
 * truth_poseNN.tsv): only this test reads the truth, never calib.
 * `test_calib_fixture CALIB.yml FIXTURE_DIR`.
 */
#include "calib/calib.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tests/slurp.h"

#define CHECK(cond)                                                        \
	do {                                                               \
		if (!(cond)) {                                             \
			fprintf(stderr, "%s:%d: check failed: %s\n",       \
				__FILE__, __LINE__, #cond);                \
			fails++;                                           \
		}                                                          \
	} while (0)

static double num(const cJSON *o, const char *k)
{
	const cJSON *j = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(j) ? j->valuedouble : NAN;
}

static void arr(const cJSON *o, const char *k, double *v, int n)
{
	const cJSON *j = cJSON_GetObjectItemCaseSensitive(o, k);
	int i;

	for (i = 0; i < n; i++) {
		const cJSON *e = cJSON_GetArrayItem(j, i);
		v[i] = cJSON_IsNumber(e) ? e->valuedouble : NAN;
	}
}

int main(int argc, char **argv)
{
	calib_station st;
	char err[1024], path[4096], *json;
	cJSON *truth, *cam, *proj;
	double fx, fy, cx, cy, Rt[9], pos[3], c[3], Rm[9], tr = 0, ang;
	double e_img = 0, e_3d = 0, e_3d_rays = 0;
	size_t n_img = 0, n_3d = 0, n_3d_rays = 0;
	int fails = 0, i, k, pose;

	if (argc != 3) {
		fprintf(stderr, "usage: test_calib_fixture CALIB.yml FIXTURE_DIR\n");
		return 2;
	}
	snprintf(path, sizeof(path), "%s/truth.json", argv[2]);
	json = slurp(path, NULL);
	if (!json) {
		fprintf(stderr, "SKIP: %s: %s\n", path, strerror(errno));
		return 77;
	}
	if (calib_station_load(argv[1], &st, err, sizeof(err))) {
		fprintf(stderr, "%s\n", err);
		return 1;
	}
	truth = cJSON_Parse(json);
	free(json);
	cam = cJSON_GetObjectItemCaseSensitive(truth, "camera");
	proj = cJSON_GetObjectItemCaseSensitive(truth, "projector");
	if (!cam || !proj || !st.has_projector) {
		fprintf(stderr, "truth.json or the calibration lacks camera/projector\n");
		return 1;
	}
	fx = num(cam, "fx");
	fy = num(cam, "fy");
	cx = num(cam, "cx");
	cy = num(cam, "cy");
	printf("camera RMS %.4f px, projector RMS %.5f grid = %.4f px, hold-out %.3f mm (model) %.3f mm (rays)\n",
	       st.figures.camera_rms_px, st.figures.projector_rms, st.figures.projector_rms_px,
	       st.figures.holdout_model_mm, st.figures.holdout_rays_mm);
	printf("camera fx %.3f (true %.3f, %.3f %%) fy %.3f (%.3f, %.3f %%) cx %.3f (%.3f) cy %.3f (%.3f)\n",
	       st.camera.K[0], fx, 100 * (st.camera.K[0] - fx) / fx, st.camera.K[4], fy,
	       100 * (st.camera.K[4] - fy) / fy, st.camera.K[2], cx, st.camera.K[5], cy);
	CHECK(st.figures.camera_rms_px < 0.1);
	CHECK(st.figures.projector_rms_px < 0.2);
	/*
	 * The capture's 8 chessboard-only camera views show their own large
	 * board (capture.json camera_board: 17x11 corners of 40 mm, 40 % of
	 * the image width) besides the 12 dot poses. Measured: fx -0.002 %,
	 * fy -0.001 %, cx -0.10 px, cy -0.17 px (standard errors 0.17 and
	 * 0.13 px); the limits are about 3 standard errors. With 8 views of
	 * the small pose board (9x6 x 25 mm) instead: fx +0.028 %, cx +1.0 px
	 * (standard error 0.73 px), limits 0.06 % and 2 px; with no camera
	 * views, cx was off by 2.2 px.
	 */
	CHECK(fabs(st.camera.K[0] - fx) / fx < 0.0003 && fabs(st.camera.K[4] - fy) / fy < 0.0003);
	CHECK(fabs(st.camera.K[2] - cx) < 0.5 && fabs(st.camera.K[5] - cy) < 0.5);
	/*
	 * The reported standard errors (0.17, 0.13 px measured; 0.73, 0.29 px
	 * with the small board's camera views) must be honest: the true error
	 * within 3 of them, and not absurdly large.
	 */
	printf("camera cx, cy standard errors %.3f %.3f px (errors %.2f, %.2f sigma)\n",
	       st.figures.camera_cx_sd_px, st.figures.camera_cy_sd_px,
	       (st.camera.K[2] - cx) / st.figures.camera_cx_sd_px,
	       (st.camera.K[5] - cy) / st.figures.camera_cy_sd_px);
	CHECK(st.figures.camera_cx_sd_px > 0 && st.figures.camera_cx_sd_px < 0.35);
	CHECK(st.figures.camera_cy_sd_px > 0 && st.figures.camera_cy_sd_px < 0.35);
	CHECK(fabs(st.camera.K[2] - cx) < 3 * st.figures.camera_cx_sd_px);
	CHECK(fabs(st.camera.K[5] - cy) < 3 * st.figures.camera_cy_sd_px);
	/* projector: truth R, t are projector -> camera; ours camera -> projector */
	arr(proj, "R", Rt, 9);
	arr(proj, "pos_mm", pos, 3);
	for (k = 0; k < 3; k++)
		c[k] = -(st.projector.R[k] * st.projector.t[0] + st.projector.R[3 + k] * st.projector.t[1] +
			 st.projector.R[6 + k] * st.projector.t[2]);
	for (i = 0; i < 3; i++)
		for (k = 0; k < 3; k++)
			Rm[3 * i + k] = st.projector.R[3 * k + i]; /* ours, projector -> camera */
	for (i = 0; i < 9; i++)
		tr += Rm[i] * Rt[i];
	ang = acos(fmin(1, (tr - 1) / 2)) * 180 / M_PI;
	{
		double tfx = 1 / num(proj, "pitch");
		printf("projector fx %.4f (true %.4f) cx %.3f cy %.3f (true %.1f %.1f) centre (%.2f %.2f %.2f) true (%.1f %.1f %.1f) rotation error %.4f deg\n",
		       st.projector.K[0], tfx, st.projector.K[2], st.projector.K[5],
		       (st.projector.cols - 1) / 2.0, (st.projector.rows - 1) / 2.0, c[0], c[1], c[2],
		       pos[0], pos[1], pos[2], ang);
		/*
		 * measured with the large board's camera views: -0.003 %, 0.016
		 * and 0.015 grid units (small board's: +0.026 %, 0.055, 0.001)
		 */
		CHECK(fabs(st.projector.K[0] - tfx) / tfx < 0.0005);
		CHECK(fabs(st.projector.K[2] - (st.projector.cols - 1) / 2.0) < 0.06);
		CHECK(fabs(st.projector.K[5] - (st.projector.rows - 1) / 2.0) < 0.06);
	}
	/*
	 * measured: centre (0.02, 0.00, 0.00) mm off, rotation 0.004 deg;
	 * hold-out 0.094 / 0.101 mm (small board's views: centre 0.18 mm off,
	 * 0.007 deg, hold-out 0.08 / 0.09 mm)
	 */
	for (k = 0; k < 3; k++)
		CHECK(fabs(c[k] - pos[k]) < 0.2);
	CHECK(ang < 0.015);
	CHECK(st.figures.holdout_model_mm < 0.2 && st.figures.holdout_rays_mm < 0.2);
	/* Every dot the simulator put on the board (visible 1: plain area, 3: elsewhere on it). */
	for (pose = 1; pose < 100; pose++) {
		FILE *f;
		char line[512];

		snprintf(path, sizeof(path), "%s/truth_pose%02d.tsv", argv[2], pose);
		f = fopen(path, "r");
		if (!f)
			break;
		if (!fgets(line, sizeof(line), f)) {
			fclose(f);
			break;
		}
		while (fgets(line, sizeof(line), f)) {
			int row, col, vis;
			double u, v, xs[3], xc[3], uv[2], und[2], tuv[2], oc[3], dc[3], op[3], dp[3];

			if (sscanf(line, "%d %d %d %lf %lf %lf %lf %lf", &row, &col, &vis, &u, &v, &xs[0],
				   &xs[1], &xs[2]) != 8 || (vis != 1 && vis != 3))
				continue;
			calib_station_to_camera(&st, xs, xc);
			{
				/* the pinhole model alone, at the true depth */
				calib_ray *keep = st.rays;
				st.rays = NULL;
				if (calib_dot_predict(&st, row, col, xc[2], uv, NULL) == 0) {
					double e2 = (uv[0] - u) * (uv[0] - u) + (uv[1] - v) * (uv[1] - v);
					e_img += e2;
					n_img++;
				}
				/* the 3-D point from the true image position (camera ray meets projector ray) */
				tuv[0] = u;
				tuv[1] = v;
				calib_camera_undistort(&st.camera, tuv, 1, und);
				calib_camera_ray(&st, und[0], und[1], oc, dc);
				if (calib_projector_ray(&st, row, col, op, dp) == 0) {
					double w[3] = { oc[0] - op[0], oc[1] - op[1], oc[2] - op[2] };
					double a = 1, b = dc[0] * dp[0] + dc[1] * dp[1] + dc[2] * dp[2], cc = 1;
					double d = dc[0] * w[0] + dc[1] * w[1] + dc[2] * w[2];
					double e = dp[0] * w[0] + dp[1] * w[1] + dp[2] * w[2];
					double den = a * cc - b * b, s = (b * e - cc * d) / den, t = (a * e - b * d) / den, x[3];
					for (k = 0; k < 3; k++)
						x[k] = 0.5 * (oc[k] + s * dc[k] + op[k] + t * dp[k]);
					e_3d += (x[0] - xs[0]) * (x[0] - xs[0]) + (x[1] - xs[1]) * (x[1] - xs[1]) +
						(x[2] - xs[2]) * (x[2] - xs[2]);
					n_3d++;
				}
				st.rays = keep;
				if (st.rays[(size_t)row * (size_t)st.projector.cols + (size_t)col].valid &&
				    calib_projector_ray(&st, row, col, op, dp) == 0) {
					double w[3] = { oc[0] - op[0], oc[1] - op[1], oc[2] - op[2] };
					double b = dc[0] * dp[0] + dc[1] * dp[1] + dc[2] * dp[2];
					double d = dc[0] * w[0] + dc[1] * w[1] + dc[2] * w[2];
					double e = dp[0] * w[0] + dp[1] * w[1] + dp[2] * w[2];
					double den = 1 - b * b, s = (b * e - d) / den, t = (e - b * d) / den, x[3];
					for (k = 0; k < 3; k++)
						x[k] = 0.5 * (oc[k] + s * dc[k] + op[k] + t * dp[k]);
					e_3d_rays += (x[0] - xs[0]) * (x[0] - xs[0]) + (x[1] - xs[1]) * (x[1] - xs[1]) +
						     (x[2] - xs[2]) * (x[2] - xs[2]);
					n_3d_rays++;
				}
			}
		}
		fclose(f);
	}
	if (n_img) {
		e_img = sqrt(e_img / (double)n_img);
		e_3d = sqrt(e_3d / (double)n_3d);
		e_3d_rays = n_3d_rays ? sqrt(e_3d_rays / (double)n_3d_rays) : 0;
		printf("board dots of all poses vs truth: image prediction %.4f px RMS (%zu dots); 3-D from true centroids %.3f mm RMS (model, %zu), %.3f mm RMS (ray table, %zu)\n",
		       e_img, n_img, e_3d, n_3d, e_3d_rays, n_3d_rays);
		/*
		 * At the true depth, i.e. in the true frame: the same frame turn moves
		 * the point along the dot's epipolar line by about f b / z^2 per mm of
		 * depth (0.33 px/mm here), hence up to ~0.2 px; the centroids
		 * themselves are 0.03 px from the truth on the plain area.
		 */
		/* 0.0051 px measured (0.088 px with the small board's camera views, 0.11 px without) */
		CHECK(e_img < 0.03);
		/*
		 * In the true frame: a principal-point error d turns the estimated
		 * camera frame by about d / fx (1.0 px -> 0.54 mrad -> 0.7 mm at
		 * 1.3 m). Measured 0.138 mm with the large camera board (0.73 mm
		 * with the small board's camera views, limit 1.2 mm; 1.6 mm
		 * without them): the SPEC's 0.25 mm is the limit.
		 */
		CHECK(e_3d < 0.25);
	} else {
		fprintf(stderr, "no truth_poseNN.tsv board dots in %s\n", argv[2]);
		fails++;
	}
	cJSON_Delete(truth);
	calib_station_free(&st);
	return fails ? 1 : 0;
}
