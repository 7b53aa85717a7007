/*
 * tests/hw/cvw_shim.c: the image part of cv/cv.h without OpenCV, for the
 * program that runs inside the test VM (OpenCV and its dependencies
 * would add some 180 MB to the initramfs). Only what the V4L2, libcamera
 * and sequence paths use is real: new/release/strerror. Decoding and
 * encoding report CVW_E_FORMAT, so a guest test that reached them (MJPEG,
 * replay) fails loudly instead of passing.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cv/cv.h"

const char *cvw_strerror(int err)
{
	switch (err) {
#define CVW_ERROR_CASE(name, value, text) \
	case name:                        \
		return text;
		CVW_ERRORS(CVW_ERROR_CASE)
#undef CVW_ERROR_CASE
	default:
		return err < 0 ? strerror(-err) : "unknown error";
	}
}

int cvw_image_new(int width, int height, int depth, cvw_image *out)
{
	memset(out, 0, sizeof(*out));
	if (width <= 0 || height <= 0 || (depth != 8 && depth != 16))
		return -EINVAL;
	out->data = calloc((size_t)width * (size_t)height, (size_t)depth / 8);
	if (!out->data)
		return -ENOMEM;
	out->width = width;
	out->height = height;
	out->depth = depth;
	out->stride = (size_t)width * (size_t)depth / 8;
	out->owned = 1;
	return 0;
}

void cvw_image_release(cvw_image *img)
{
	if (!img)
		return;
	if (img->owned)
		free(img->data);
	memset(img, 0, sizeof(*img));
}

static int unavailable(char *err, size_t err_len, const char *what)
{
	if (err && err_len)
		snprintf(err, err_len, "%s: not available in the VM test build", what);
	return CVW_E_FORMAT;
}

int cvw_image_read(const char *path, cvw_image *out, char *err, size_t err_len)
{
	memset(out, 0, sizeof(*out));
	return unavailable(err, err_len, path);
}

int cvw_image_decode(const void *buf, size_t len, cvw_image *out, char *err,
		     size_t err_len)
{
	(void)buf;
	(void)len;
	memset(out, 0, sizeof(*out));
	return unavailable(err, err_len, "image decoding");
}

int cvw_image_encode_png(const cvw_image *img, unsigned char **buf,
			 size_t *len, char *err, size_t err_len)
{
	(void)img;
	*buf = NULL;
	*len = 0;
	return unavailable(err, err_len, "PNG encoding");
}
