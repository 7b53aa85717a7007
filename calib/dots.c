/*
 * calib/dots.c: one pose's measurements: the chessboard corners, and the
 * projected dots as blobs of `dots - board` (robust noise level,
 * threshold, 8-connected components, intensity-weighted centroids). A
 * minimal detector private to calibration: the board is plain white where
 * the dots are used, so no background normalisation is needed.
 */
#include "calib/calib.h"
#include "calib/internal.h"
#include "cv/cv.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void calib_pose_obs_free(calib_pose_obs *obs)
{
	if (!obs)
		return;
	free(obs->corners);
	free(obs->blobs);
	memset(obs, 0, sizeof(*obs));
}

static double sample_at(const cvw_image *img, int x, int y)
{
	const unsigned char *row = (const unsigned char *)img->data + (size_t)y * img->stride;

	return img->depth == 16 ? ((const uint16_t *)row)[x] : row[x];
}

/*
 * Median of integer-valued floats in -65535..65535 (differences of 8/16-bit
 * samples) by a histogram: exact, linear, no degenerate cases.
 */
static float median_int(const float *v, size_t n, unsigned *hist)
{
	size_t i, acc = 0;
	long k;

	memset(hist, 0, 131072 * sizeof(*hist));
	for (i = 0; i < n; i++) {
		long b = lrintf(v[i]) + 65536;
		hist[b < 0 ? 0 : b > 131071 ? 131071 : b]++;
	}
	for (k = 0; k < 131072; k++) {
		acc += hist[k];
		if (acc * 2 > n)
			break;
	}
	return (float)(k - 65536);
}

/*
 * Blobs of d (w x h floats, background ~0 after subtracting bg): pixels
 * above thr, 8-connected, not touching the border, area >= 3.
 */
static int find_blobs(const float *d, int w, int h, float bg, float thr,
		      calib_blob **out, size_t *n_out)
{
	unsigned char *seen = calloc((size_t)w * (size_t)h, 1);
	int *stack = NULL;
	size_t cap_stack = 4096, n = 0, cap = 256;
	calib_blob *b = malloc(cap * sizeof(*b));
	int x, y;

	stack = malloc(cap_stack * sizeof(int));
	if (!seen || !stack || !b) {
		free(seen);
		free(stack);
		free(b);
		return -ENOMEM;
	}
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			size_t top = 0;
			double sw = 0, su = 0, sv = 0, peak = 0;
			int area = 0, border = 0;

			if (seen[(size_t)y * w + x] || d[(size_t)y * w + x] <= thr)
				continue;
			seen[(size_t)y * w + x] = 1;
			stack[top++] = y * w + x;
			while (top) {
				int p = stack[--top], px = p % w, py = p / w, dx, dy;
				double v = d[p] - bg;

				area++;
				sw += v;
				su += v * px;
				sv += v * py;
				if (v > peak)
					peak = v;
				if (px == 0 || py == 0 || px == w - 1 || py == h - 1)
					border = 1;
				for (dy = -1; dy <= 1; dy++)
					for (dx = -1; dx <= 1; dx++) {
						int qx = px + dx, qy = py + dy;
						size_t q;

						if (qx < 0 || qy < 0 || qx >= w || qy >= h)
							continue;
						q = (size_t)qy * w + qx;
						if (seen[q] || d[q] <= thr)
							continue;
						seen[q] = 1;
						if (top == cap_stack) {
							int *ns = realloc(stack, 2 * cap_stack * sizeof(int));
							if (!ns)
								goto nomem;
							stack = ns;
							cap_stack *= 2;
						}
						stack[top++] = (int)q;
					}
			}
			if (border || area < 3 || sw <= 0)
				continue;
			if (n == cap) {
				calib_blob *nb = realloc(b, 2 * cap * sizeof(*b));
				if (!nb)
					goto nomem;
				b = nb;
				cap *= 2;
			}
			b[n].u = su / sw;
			b[n].v = sv / sw;
			b[n].area = area;
			b[n].sum = sw;
			b[n].peak = peak;
			n++;
		}
	free(seen);
	free(stack);
	*out = b;
	*n_out = n;
	return 0;
nomem:
	free(seen);
	free(stack);
	free(b);
	return -ENOMEM;
}

const calib_board *calib_obs_board(const calib_capture_desc *desc,
				   const calib_pose_obs *obs)
{
	if (obs->camera_only && desc->camera_board.cols > 0)
		return &desc->camera_board;
	return &desc->board;
}

int calib_pose_measure(const calib_capture_desc *desc,
		       const struct cvw_image *board,
		       const struct cvw_image *dots, const char *name,
		       calib_pose_obs *out, char *err, size_t err_len)
{
	const calib_board *cb = dots || desc->camera_board.cols <= 0 ? &desc->board
								     : &desc->camera_board;
	size_t per = (size_t)cb->cols * (size_t)cb->rows;
	size_t npix, ns = 0, i;
	float *d = NULL, *s = NULL, med, mad, thr;
	unsigned *hist = NULL;
	int w, h, x, y, rc;
	double peak = 0;

	memset(out, 0, sizeof(*out));
	snprintf(out->name, sizeof(out->name), "%s", name ? name : "pose");
	if (!board || !board->data || (dots && !dots->data))
		return -EINVAL;
	if (!dots) {
		/* a camera-only view: the chessboard's corners, no blobs */
		out->camera_only = 1;
		if (board->width != desc->width || board->height != desc->height) {
			calib_set_err(err, err_len, "%s: board image %dx%d, the capture says %dx%d",
				      out->name, board->width, board->height, desc->width,
				      desc->height);
			return CALIB_E_SIZE;
		}
		out->corners = malloc(per * 2 * sizeof(double));
		if (!out->corners) {
			calib_set_err(err, err_len, "%s: out of memory", out->name);
			return -ENOMEM;
		}
		rc = calib_board_find(board, cb, out->corners, err, err_len);
		if (rc == 0) {
			out->found = 1;
			return 0;
		}
		free(out->corners);
		out->corners = NULL;
		return rc == CALIB_E_BOARD ? 0 : rc;
	}
	if (board->width != desc->width || board->height != desc->height ||
	    dots->width != desc->width || dots->height != desc->height) {
		calib_set_err(err, err_len,
			      "%s: board image %dx%d, dots image %dx%d, the capture says %dx%d",
			      out->name, board->width, board->height, dots->width,
			      dots->height, desc->width, desc->height);
		return CALIB_E_SIZE;
	}
	if (board->depth != dots->depth) {
		calib_set_err(err, err_len, "%s: board and dots images differ in depth", out->name);
		return CALIB_E_SIZE;
	}
	w = board->width;
	h = board->height;
	npix = (size_t)w * (size_t)h;
	out->corners = malloc(per * 2 * sizeof(double));
	d = malloc(npix * sizeof(float));
	s = calloc(npix / 16 + 16, sizeof(float));
	hist = malloc(131072 * sizeof(*hist));
	if (!out->corners || !d || !s || !hist) {
		rc = -ENOMEM;
		calib_set_err(err, err_len, "%s: out of memory", out->name);
		goto err;
	}
	rc = calib_board_find(board, &desc->board, out->corners, err, err_len);
	if (rc == 0)
		out->found = 1;
	else if (rc != CALIB_E_BOARD)
		goto err;
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			float v = (float)(sample_at(dots, x, y) - sample_at(board, x, y));
			d[(size_t)y * w + x] = v;
			if (v > peak)
				peak = v;
			if ((x & 3) == 0 && (y & 3) == 0)
				s[ns++] = v;
		}
	/* Robust noise of the difference: median and MAD of a subsample. */
	med = median_int(s, ns, hist);
	for (i = 0; i < ns; i++)
		s[i] = fabsf(s[i] - med);
	mad = median_int(s, ns, hist) * 1.4826f;
	if (mad < 0.5f)
		mad = 0.5f; /* quantised, noise-free images */
	thr = med + fmaxf(8 * mad, 0.05f * (float)(peak - med));
	rc = find_blobs(d, w, h, med, thr, &out->blobs, &out->n_blobs);
	if (rc) {
		calib_set_err(err, err_len, "%s: out of memory", out->name);
		goto err;
	}
	free(d);
	free(s);
	free(hist);
	if (!out->found) {
		free(out->corners);
		out->corners = NULL;
	}
	return 0;
err:
	free(d);
	free(s);
	free(hist);
	calib_pose_obs_free(out);
	return rc;
}
