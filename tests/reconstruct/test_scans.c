/*
 * tests/reconstruct: the simulator's fixture scans against their ground
 * truth (truth.tsv, read by tests only).
 *
 *   test_reconstruct scan DIR (--calib CALIB.yml | --meta-calib)
 *                    [--rms-max MM] [--min-points FRACTION]
 *
 * --meta-calib builds the station model from the simulator's own
 * parameters in meta.json (development only; the acceptance tests use the
 * calibration estimated from fixtures/calib/std).
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconstruct/reconstruct.h"
#include "tests/reconstruct/truth.h"
#include "tests/slurp.h"

int test_scan_main(int argc, char **argv);

static double num(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* The station model from the simulator's parameters (meta.json). */
static int meta_calib(const char *dir, calib_station *st)
{
	char path[4096];
	size_t len;
	char *text;
	cJSON *root, *cam, *proj, *R, *t, *mk;
	double Rm[9], tv[3];
	int i, j;

	snprintf(path, sizeof(path), "%s/meta.json", dir);
	text = slurp(path, &len);
	if (!text)
		return -errno;
	root = cJSON_Parse(text);
	free(text);
	if (!root)
		return -EINVAL;
	cam = cJSON_GetObjectItemCaseSensitive(root, "camera");
	proj = cJSON_GetObjectItemCaseSensitive(root, "projector");
	if (!cam || !proj) {
		cJSON_Delete(root);
		return -EINVAL;
	}
	calib_station_init(st);
	st->camera.width = (int)num(cam, "width");
	st->camera.height = (int)num(cam, "height");
	memset(st->camera.K, 0, sizeof(st->camera.K));
	st->camera.K[0] = num(cam, "fx");
	st->camera.K[2] = num(cam, "cx");
	st->camera.K[4] = num(cam, "fy");
	st->camera.K[5] = num(cam, "cy");
	st->camera.K[8] = 1;
	st->camera.dist[0] = num(cam, "k1");
	st->camera.dist[1] = num(cam, "k2");
	st->camera.dist[2] = num(cam, "p1");
	st->camera.dist[3] = num(cam, "p2");
	st->camera.dist[4] = num(cam, "k3");
	st->has_projector = 1;
	st->projector.rows = (int)num(proj, "rows");
	st->projector.cols = (int)num(proj, "cols");
	mk = cJSON_GetObjectItemCaseSensitive(proj, "marker");
	st->projector.marker_row = (int)num(mk, "row");
	st->projector.marker_col = (int)num(mk, "col");
	memset(st->projector.K, 0, sizeof(st->projector.K));
	st->projector.K[0] = st->projector.K[4] = 1.0 / num(proj, "pitch");
	st->projector.K[2] = (st->projector.cols - 1) / 2.0;
	st->projector.K[5] = (st->projector.rows - 1) / 2.0;
	st->projector.K[8] = 1;
	st->projector.dist[0] = num(proj, "k1");
	st->projector.dist[1] = num(proj, "k2");
	R = cJSON_GetObjectItemCaseSensitive(proj, "R");
	t = cJSON_GetObjectItemCaseSensitive(proj, "t");
	for (i = 0; i < 9; i++)
		Rm[i] = cJSON_GetArrayItem(R, i)->valuedouble;
	for (i = 0; i < 3; i++)
		tv[i] = cJSON_GetArrayItem(t, i)->valuedouble;
	/* X_cam = R X_proj + t  ->  X_proj = R^T X_cam - R^T t */
	for (i = 0; i < 3; i++) {
		st->projector.t[i] = 0;
		for (j = 0; j < 3; j++) {
			st->projector.R[3 * i + j] = Rm[3 * j + i];
			st->projector.t[i] -= Rm[3 * j + i] * tv[j];
		}
	}
	cJSON_Delete(root);
	return 0;
}

/* Writes the simulator-parameter model as a calibration file (CLI tests). */
int test_meta_calib_main(int argc, char **argv);
int test_meta_calib_main(int argc, char **argv)
{
	calib_station st;
	char err[512] = "";
	int ret;

	if (argc != 3) {
		fprintf(stderr, "usage: test_reconstruct meta-calib SCAN_DIR OUT.yml\n");
		return 2;
	}
	ret = meta_calib(argv[1], &st);
	if (!ret)
		ret = calib_station_save(&st, argv[2], err, sizeof(err));
	if (ret)
		fprintf(stderr, "meta-calib: %s %s\n", rec_strerror(ret), err);
	calib_station_free(&st);
	return ret ? 1 : 0;
}

int test_scan_main(int argc, char **argv)
{
	const char *dir = NULL, *calib_path = NULL, *dump = NULL;
	double rms_max = -1, min_points = 0.9;
	rec_opts opts;
	int use_meta = 0, i, ret, fail = 0, k;
	char path[4096], err[512] = "";
	calib_station st;
	cvw_image dots = { 0 }, amb = { 0 };
	truth_dot *truth = NULL;
	size_t n_truth = 0;
	rec_session *s = NULL;
	rec_result res;
	truth_score sc;

	rec_opts_default(&opts);
	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--calib") && i + 1 < argc)
			calib_path = argv[++i];
		else if (!strcmp(argv[i], "--no-ray-table"))
			opts.ray_table = 0;
		else if (!strcmp(argv[i], "--miss-ratio") && i + 1 < argc)
			opts.miss_ratio = atof(argv[++i]);
		else if (!strcmp(argv[i], "--miss-floor") && i + 1 < argc)
			opts.miss_floor_mm = atof(argv[++i]);
		else if (!strcmp(argv[i], "--dump") && i + 1 < argc)
			dump = argv[++i];
		else if (!strcmp(argv[i], "--meta-calib"))
			use_meta = 1;
		else if (!strcmp(argv[i], "--rms-max") && i + 1 < argc)
			rms_max = atof(argv[++i]);
		else if (!strcmp(argv[i], "--min-points") && i + 1 < argc)
			min_points = atof(argv[++i]);
		else if (!dir)
			dir = argv[i];
		else {
			fprintf(stderr, "scan: unexpected '%s'\n", argv[i]);
			return 2;
		}
	}
	if (!dir || (!calib_path && !use_meta)) {
		fprintf(stderr, "usage: test_reconstruct scan DIR (--calib F | --meta-calib) [--rms-max MM]\n");
		return 2;
	}
	if (use_meta)
		ret = meta_calib(dir, &st);
	else
		ret = calib_station_load(calib_path, &st, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "scan: calibration: %s %s\n", rec_strerror(ret), err);
		return 1;
	}
	snprintf(path, sizeof(path), "%s/dots.png", dir);
	if (cvw_image_read(path, &dots, err, sizeof(err))) {
		fprintf(stderr, "scan: %s\n", err);
		return 1;
	}
	snprintf(path, sizeof(path), "%s/ambient.png", dir);
	if (cvw_image_read(path, &amb, err, sizeof(err))) {
		fprintf(stderr, "scan: %s\n", err);
		return 1;
	}
	snprintf(path, sizeof(path), "%s/truth.tsv", dir);
	if (truth_read(path, &truth, &n_truth, err, sizeof(err))) {
		fprintf(stderr, "scan: %s\n", err);
		return 1;
	}
	ret = rec_session_new(&st, dots.width, dots.height,
			      2 * (size_t)st.projector.rows * st.projector.cols + 4096,
			      &opts, &s, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "scan: session: %s\n", err);
		return 1;
	}
	ret = rec_session_run(s, &dots, &amb, &res, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "FAIL: %s: %s: %s\n", dir, rec_strerror(ret), err);
		fail = 1;
	}
	{
		long *match = calloc(res.n_dots + 1, sizeof(long));

		truth_score_result(truth, n_truth, &res, st.projector.marker_row,
				   st.projector.marker_col, match, &sc);
		if (dump) {
			FILE *f = fopen(dump, "w");
			size_t j;

			for (j = 0; f && j < res.n_dots; j++) {
				const rec_dot *d = &res.dots[j];
				const truth_dot *t = match[j] >= 0 ? &truth[match[j]] : NULL;

				fprintf(f, "%zu\t%.3f\t%.3f\t%.1f\t%.3f\t%.1f\t%d\t%d\t%d\t%d\t%d\t%d\t%.1f\t%.4f\n",
					j, d->u, d->v, d->flux, d->sigma, d->peak, d->row,
					d->col, d->status, t ? t->row : -9, t ? t->col : -9,
					t ? t->visible : -9,
					d->point >= 0 ? -res.points[3 * d->point + 2] : 0.0,
					d->point >= 0 ? res.miss[d->point] : -1.0);
			}
			if (f)
				fclose(f);
		}
		free(match);
	}
	printf("%s\n", dir);
	printf("  detection: %zu dots; %zu of %zu visible found (%.2f %%), %zu false, %zu on dots the truth marks hidden (within 0.3 px), centroid RMS %.4f px (max %.3f), marker %s\n",
	       res.n_dots, sc.n_found, sc.n_visible,
	       sc.n_visible ? 100.0 * sc.n_found / sc.n_visible : 0, sc.n_false,
	       sc.n_hidden_exact,
	       sc.centroid_rms, sc.centroid_max, sc.marker_ok ? "found" : "MISSING");
	printf("  labelling: %zu points, %zu mislabels, %zu wall points; %zu of %zu subject dots reconstructed (%.1f %%)\n",
	       sc.n_points, sc.n_mislabel, sc.n_wall_points, sc.n_subject_points,
	       sc.n_subject, sc.n_subject ? 100.0 * sc.n_subject_points / sc.n_subject : 0);
	printf("  3-D: RMS %.4f mm, max %.3f mm over the back (mean error %.3f %.3f %.3f mm); ray miss RMS %.4f mm\n",
	       sc.rms_3d, sc.max_3d, sc.mean_err[0], sc.mean_err[1],
	       sc.mean_err[2], res.summary.miss_rms_mm);
	for (k = 0; k < REC_DOT_N_STATUS; k++)
		printf("    %-45s %zu\n", rec_status_str(k), res.summary.n_status[k]);
	if (sc.n_found < 0.995 * sc.n_visible) {
		fprintf(stderr, "FAIL: detection rate %.2f %% < 99.5 %%\n",
			100.0 * sc.n_found / sc.n_visible);
		fail = 1;
	}
	if (sc.n_false) {
		fprintf(stderr, "FAIL: %zu false dots\n", sc.n_false);
		fail = 1;
	}
	if (sc.centroid_rms > 0.05) {
		fprintf(stderr, "FAIL: centroid RMS %.4f px > 0.05\n", sc.centroid_rms);
		fail = 1;
	}
	if (!sc.marker_ok) {
		fprintf(stderr, "FAIL: reference marker not found\n");
		fail = 1;
	}
	if (sc.n_mislabel) {
		fprintf(stderr, "FAIL: %zu mislabels\n", sc.n_mislabel);
		fail = 1;
	}
	if (sc.n_wall_points) {
		fprintf(stderr, "FAIL: %zu wall dots kept as points\n", sc.n_wall_points);
		fail = 1;
	}
	if (sc.n_subject_points < min_points * sc.n_subject) {
		fprintf(stderr, "FAIL: only %.1f %% of the subject's dots reconstructed (< %.0f %%)\n",
			100.0 * sc.n_subject_points / sc.n_subject, 100 * min_points);
		fail = 1;
	}
	if (rms_max > 0 && sc.rms_3d > rms_max) {
		fprintf(stderr, "FAIL: 3-D RMS %.4f mm > %.3f mm\n", sc.rms_3d, rms_max);
		fail = 1;
	}
	rec_session_free(s);
	cvw_image_release(&dots);
	cvw_image_release(&amb);
	calib_station_free(&st);
	free(truth);
	return fail;
}
