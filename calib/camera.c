/*
 * calib/camera.c: camera intrinsics from chessboard views (OpenCV's
 * calibration sample conventions: corners refined with an 11x11 window,
 * fx/fy starting at the aspect ratio 1, the 5-coefficient model).
 */
#include "calib/calib.h"
#include "calib/internal.h"
#include "cv/cv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int calib_board_find(const struct cvw_image *img, const calib_board *board,
		     double *corners, char *err, size_t err_len)
{
	int rc;

	if (!board || board->cols < 2 || board->rows < 2 || !(board->square_mm > 0)) {
		calib_set_err(err, err_len, "invalid board description");
		return -EINVAL;
	}
	rc = cvw_chessboard_find(img, board->cols, board->rows, 11, corners, err,
				 err_len);
	if (rc == CVW_E_NOTFOUND)
		return CALIB_E_BOARD;
	return rc;
}

void calib_camera_result_free(calib_camera_result *res)
{
	if (!res)
		return;
	free(res->view_rms_px);
	free(res->rvecs);
	free(res->tvecs);
	free(res->outlier);
	memset(res, 0, sizeof(*res));
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

double calib_median(const double *v, size_t n)
{
	double *s, m;

	if (!n)
		return 0;
	s = malloc(n * sizeof(double));
	if (!s)
		return v[0];
	memcpy(s, v, n * sizeof(double));
	qsort(s, n, sizeof(double), cmp_double);
	m = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
	free(s);
	return m;
}

void calib_board_points(const calib_board *board, double *obj)
{
	int i, j, k = 0;

	for (i = 0; i < board->rows; i++)
		for (j = 0; j < board->cols; j++, k++) {
			obj[3 * k] = j * board->square_mm;
			obj[3 * k + 1] = i * board->square_mm;
			obj[3 * k + 2] = 0;
		}
}

int calib_camera_estimate(const calib_board *board, size_t n_views,
			  const double *corners, int width, int height,
			  int flags, calib_camera_result *out, char *err,
			  size_t err_len)
{
	const calib_board **boards;
	size_t v;
	int rc;

	memset(out, 0, sizeof(*out));
	boards = malloc((n_views ? n_views : 1) * sizeof(*boards));
	if (!boards) {
		calib_set_err(err, err_len, "out of memory");
		return -ENOMEM;
	}
	for (v = 0; v < n_views; v++)
		boards[v] = board;
	rc = calib_camera_estimate_boards(boards, n_views, corners, width, height, flags,
					  out, err, err_len);
	free(boards);
	return rc;
}

int calib_camera_estimate_boards(const calib_board *const *boards,
				 size_t n_views, const double *corners,
				 int width, int height, int flags,
				 calib_camera_result *out, char *err,
				 size_t err_len)
{
	size_t total = 0, at = 0, v;
	size_t *counts = NULL;
	double *obj = NULL, med;
	int cf = 0, rc;

	memset(out, 0, sizeof(*out));
	if (n_views < 3) {
		calib_set_err(err, err_len, "%zu board views: at least 3 needed", n_views);
		return CALIB_E_DATA;
	}
	for (v = 0; v < n_views; v++)
		total += (size_t)boards[v]->cols * (size_t)boards[v]->rows;
	counts = malloc(n_views * sizeof(*counts));
	obj = malloc(total * 3 * sizeof(double));
	out->view_rms_px = calloc(n_views, sizeof(double));
	out->rvecs = calloc(3 * n_views, sizeof(double));
	out->tvecs = calloc(3 * n_views, sizeof(double));
	out->outlier = calloc(n_views, sizeof(int));
	if (!counts || !obj || !out->view_rms_px || !out->rvecs || !out->tvecs ||
	    !out->outlier) {
		rc = -ENOMEM;
		calib_set_err(err, err_len, "out of memory");
		goto err;
	}
	for (v = 0; v < n_views; v++) {
		counts[v] = (size_t)boards[v]->cols * (size_t)boards[v]->rows;
		calib_board_points(boards[v], obj + at * 3);
		at += counts[v];
	}
	memset(out->camera.K, 0, sizeof(out->camera.K));
	out->camera.K[0] = 1; /* aspect ratio 1, as OpenCV's sample */
	out->camera.K[4] = 1;
	out->camera.K[8] = 1;
	out->camera.K[2] = (width - 1) / 2.0;
	out->camera.K[5] = (height - 1) / 2.0;
	if (flags & CALIB_FIX_ASPECT)
		cf |= CVW_CALIB_FIX_ASPECT;
	if (flags & CALIB_ZERO_TANGENT)
		cf |= CVW_CALIB_ZERO_TANGENT;
	if (flags & CALIB_FIX_K3)
		cf |= CVW_CALIB_FIX_K3;
	if (flags & CALIB_FIX_PRINCIPAL)
		cf |= CVW_CALIB_FIX_PRINCIPAL;
	rc = cvw_calibrate(n_views, counts, obj, corners, width, height, cf,
			   out->camera.K, out->camera.dist, out->rvecs, out->tvecs,
			   &out->rms_px, out->view_rms_px, err, err_len);
	if (rc)
		goto err;
	out->camera.width = width;
	out->camera.height = height;
	out->n_views = n_views;
	out->flags = flags;
	med = calib_median(out->view_rms_px, n_views);
	for (v = 0; v < n_views; v++)
		if (out->view_rms_px[v] > 3 * med) {
			out->outlier[v] = 1;
			out->n_outliers++;
		}
	free(counts);
	free(obj);
	return 0;
err:
	free(counts);
	free(obj);
	calib_camera_result_free(out);
	return rc;
}

#define W(call)                                                                \
	do {                                                                   \
		rc = (call);                                                   \
		if (rc)                                                        \
			goto err_write;                                        \
	} while (0)

int calib_camera_result_format(const calib_camera_result *res,
			       const calib_board *board,
			       const char *const *view_names, char **text,
			       size_t *len, char *err, size_t err_len)
{
	cvw_fs *fs = NULL;
	double *ext = NULL, *outl = NULL;
	int cvflags = 0, rc;
	size_t v;

	*text = NULL;
	*len = 0;
	/* OpenCV's numeric flags, as its sample writes them. */
	if (res->flags & CALIB_FIX_ASPECT)
		cvflags |= 2;
	if (res->flags & CALIB_FIX_PRINCIPAL)
		cvflags |= 4;
	if (res->flags & CALIB_ZERO_TANGENT)
		cvflags |= 8;
	if (res->flags & CALIB_FIX_K3)
		cvflags |= 128;
	ext = malloc(res->n_views * 6 * sizeof(double));
	outl = malloc(res->n_views * sizeof(double));
	if (!ext || !outl) {
		free(ext);
		free(outl);
		calib_set_err(err, err_len, "out of memory");
		return -ENOMEM;
	}
	for (v = 0; v < res->n_views; v++) {
		memcpy(ext + 6 * v, res->rvecs + 3 * v, 3 * sizeof(double));
		memcpy(ext + 6 * v + 3, res->tvecs + 3 * v, 3 * sizeof(double));
		outl[v] = res->outlier[v];
	}
	rc = cvw_fs_open_write(&fs, err, err_len);
	if (rc)
		goto out;
	W(cvw_fs_write_comment(fs, "camera calibration (station calibrate camera; "
				   "OpenCV calibration sample layout, units mm)"));
	if (view_names)
		for (v = 0; v < res->n_views; v++) {
			char line[512];
			snprintf(line, sizeof(line), "view %zu: %s rms %.4f px%s", v,
				 view_names[v], res->view_rms_px[v],
				 res->outlier[v] ? " OUTLIER" : "");
			W(cvw_fs_write_comment(fs, line));
		}
	W(cvw_fs_write_int(fs, "nframes", (int)res->n_views));
	W(cvw_fs_write_int(fs, "image_width", res->camera.width));
	W(cvw_fs_write_int(fs, "image_height", res->camera.height));
	W(cvw_fs_write_int(fs, "board_width", board->cols));
	W(cvw_fs_write_int(fs, "board_height", board->rows));
	W(cvw_fs_write_real(fs, "square_size", board->square_mm));
	if (res->flags & CALIB_FIX_ASPECT)
		W(cvw_fs_write_real(fs, "aspectRatio", res->camera.K[0] / res->camera.K[4]));
	W(cvw_fs_write_int(fs, "flags", cvflags));
	W(cvw_fs_write_mat(fs, "camera_matrix", 3, 3, res->camera.K));
	W(cvw_fs_write_mat(fs, "distortion_coefficients", 5, 1, res->camera.dist));
	W(cvw_fs_write_real(fs, "avg_reprojection_error", res->rms_px));
	W(cvw_fs_write_mat(fs, "per_view_reprojection_errors", (int)res->n_views, 1,
			   res->view_rms_px));
	W(cvw_fs_write_mat(fs, "extrinsic_parameters", (int)res->n_views, 6, ext));
	W(cvw_fs_write_mat(fs, "outlier_views", (int)res->n_views, 1, outl));
	W(cvw_fs_finish(fs, text, len));
	goto out;
err_write:
	calib_set_err(err, err_len, "formatting the camera calibration: %s",
		      cvw_fs_error(fs));
out:
	cvw_fs_close(fs);
	free(ext);
	free(outl);
	return rc;
}
