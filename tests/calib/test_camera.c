/*
 * Camera calibration against OpenCV's own result on its real images
 * (shared/data/opencv-calib-left, left_intrinsics.yml made by OpenCV's
 * calibration sample with the aspect ratio fixed). `test_calib_camera CASE ARGS`.
 */
#include "calib/calib.h"
#include "cv/cv.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(cond)                                                        \
	do {                                                               \
		if (!(cond)) {                                             \
			fprintf(stderr, "%s:%d: check failed: %s\n",       \
				__FILE__, __LINE__, #cond);                \
			return 1;                                          \
		}                                                          \
	} while (0)

static int cmp_str(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Compares a camera calibration with the reference: fx fy cx cy within 0.5 %, RMS within 0.02 px. */
static int compare(const calib_camera *c, double rms, const calib_station *ref)
{
	int i;
	static const int idx[4] = { 0, 4, 2, 5 };
	static const char *name[4] = { "fx", "fy", "cx", "cy" };

	printf("%-4s %12s %12s %8s\n", "", "ours", "OpenCV", "diff %");
	for (i = 0; i < 4; i++) {
		double a = c->K[idx[i]], b = ref->camera.K[idx[i]];
		printf("%-4s %12.4f %12.4f %8.4f\n", name[i], a, b, 100 * (a - b) / b);
	}
	printf("RMS  %12.5f %12.5f %8.5f px\n", rms, ref->figures.camera_rms_px,
	       rms - ref->figures.camera_rms_px);
	for (i = 0; i < 4; i++)
		CHECK(fabs(c->K[idx[i]] - ref->camera.K[idx[i]]) <= 0.005 * ref->camera.K[idx[i]]);
	CHECK(fabs(rms - ref->figures.camera_rms_px) <= 0.02);
	CHECK(c->width == ref->camera.width && c->height == ref->camera.height);
	return 0;
}

static int opencv_left(const char *dir)
{
	char path[4096], err[512], *names[64];
	calib_board board = { 9, 6, 25 };
	calib_camera_result res;
	calib_station ref;
	double *corners;
	size_t n = 0, i, n_ok = 0;
	int w = 0, h = 0;
	DIR *d = opendir(dir);
	struct dirent *e;

	if (!d) {
		fprintf(stderr, "SKIP: %s: %s\n", dir, strerror(errno));
		return 77;
	}
	while ((e = readdir(d)) && n < 64)
		if (!strncmp(e->d_name, "left", 4) && strstr(e->d_name, ".jpg"))
			names[n++] = strdup(e->d_name);
	closedir(d);
	qsort(names, n, sizeof(names[0]), cmp_str);
	CHECK(n == 13);
	corners = malloc(n * 54 * 2 * sizeof(double));
	CHECK(corners);
	for (i = 0; i < n; i++) {
		cvw_image img;

		snprintf(path, sizeof(path), "%s/%s", dir, names[i]);
		CHECK(cvw_image_read(path, &img, err, sizeof(err)) == 0);
		w = img.width;
		h = img.height;
		CHECK(calib_board_find(&img, &board, corners + n_ok * 108, err, sizeof(err)) == 0);
		n_ok++;
		cvw_image_release(&img);
	}
	CHECK(calib_camera_estimate(&board, n_ok, corners, w, h, CALIB_FIX_ASPECT, &res, err,
				    sizeof(err)) == 0);
	snprintf(path, sizeof(path), "%s/left_intrinsics.yml", dir);
	CHECK(calib_station_load(path, &ref, err, sizeof(err)) == 0);
	if (compare(&res.camera, res.rms_px, &ref))
		return 1;
	/* OpenCV's per-view errors flag left02 (1.18 px against ~0.2): so do we. */
	for (i = 0; i < n_ok; i++)
		printf("%s %.4f%s\n", names[i], res.view_rms_px[i], res.outlier[i] ? " outlier" : "");
	CHECK(res.outlier[1] && res.n_outliers == 1);
	/* The file we write reads back (OpenCV's layout). */
	{
		char *text;
		size_t len;
		calib_station back;

		CHECK(calib_camera_result_format(&res, &board, (const char *const *)names, &text, &len,
						 err, sizeof(err)) == 0);
		CHECK(strstr(text, "flags: 2") && strstr(text, "aspectRatio: 1."));
		CHECK(calib_station_parse(text, len, "out", &back, err, sizeof(err)) == 0);
		CHECK(back.camera.K[0] == res.camera.K[0] && !back.has_projector);
		free(text);
		calib_station_free(&back);
	}
	calib_camera_result_free(&res);
	calib_station_free(&ref);
	free(corners);
	for (i = 0; i < n; i++)
		free(names[i]);
	return 0;
}

/* A file written by `station calibrate camera` against the reference. */
static int compare_files(const char *ours, const char *refpath)
{
	calib_station a, b;
	char err[512];

	if (calib_station_load(refpath, &b, err, sizeof(err)) == -ENOENT) {
		fprintf(stderr, "SKIP: %s\n", err);
		return 77;
	}
	CHECK(calib_station_load(ours, &a, err, sizeof(err)) == 0);
	CHECK(calib_station_load(refpath, &b, err, sizeof(err)) == 0);
	if (compare(&a.camera, a.figures.camera_rms_px, &b))
		return 1;
	calib_station_free(&a);
	calib_station_free(&b);
	return 0;
}

static int errors(void)
{
	calib_board board = { 9, 6, 25 };
	calib_camera_result res;
	cvw_image img;
	double corners[108 * 2];
	char err[256] = "";

	CHECK(cvw_image_new(640, 480, 8, &img) == 0);
	memset(img.data, 90, img.stride * 480);
	CHECK(calib_board_find(&img, &board, corners, err, sizeof(err)) == CALIB_E_BOARD);
	CHECK(strstr(err, "9x6") != NULL);
	cvw_image_release(&img);
	memset(corners, 0, sizeof(corners));
	CHECK(calib_camera_estimate(&board, 2, corners, 640, 480, 0, &res, err, sizeof(err)) ==
	      CALIB_E_DATA);
	CHECK(strstr(err, "at least 3") != NULL);
	board.cols = 1;
	CHECK(calib_board_find(&img, &board, corners, err, sizeof(err)) == -EINVAL);
	return 0;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";

	if (!strcmp(c, "opencv_left") && argc == 3)
		return opencv_left(argv[2]);
	if (!strcmp(c, "compare") && argc == 4)
		return compare_files(argv[2], argv[3]);
	if (!strcmp(c, "errors"))
		return errors();
	fprintf(stderr, "usage: test_calib_camera opencv_left DIR | compare OURS.yml REF.yml | errors\n");
	return 2;
}
