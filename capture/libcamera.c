/*
 * capture/libcamera.c: the libcamera camera backend, on the C face of
 * libcam.cpp: grey from R8, the Y plane of NV12/YUV420, YUYV luminance,
 * or luma of 24-bit RGB (vimc offers only RGB).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/internal.h"
#include "capture/libcam.h"

struct cap_libcam {
	struct cap_lc *lc;
	cap_lc_info li;
	cvw_image conv;
	int64_t exposure_us;
};

static void copy_err(cap_camera *cam)
{
	snprintf(cam->err, sizeof(cam->err), "%s", cap_lc_error(cam->libcam->lc));
}

static int lcb_start(cap_camera *cam)
{
	int rc = cap_lc_start(cam->libcam->lc);

	if (rc)
		copy_err(cam);
	return rc;
}

static int lcb_stop(cap_camera *cam)
{
	int rc = cap_lc_stop(cam->libcam->lc);

	if (rc)
		copy_err(cam);
	return rc;
}

static void lcb_release(cap_camera *cam)
{
	if (cap_lc_requeue(cam->libcam->lc))
		copy_err(cam);
}

/* Luma of 24-bit RGB; r_first: byte order R, G, B (libcamera BGR888). */
static void rgb_luma(const uint8_t *src, size_t stride, cvw_image *dst,
		     int r_first)
{
	for (int y = 0; y < dst->height; y++) {
		const uint8_t *s = src + y * stride;
		uint8_t *d = (uint8_t *)dst->data + y * dst->stride;
		for (int x = 0; x < dst->width; x++, s += 3) {
			unsigned r = r_first ? s[0] : s[2], g = s[1],
				 b = r_first ? s[2] : s[0];
			/* BT.601 weights in 1/256 */
			d[x] = (uint8_t)((77 * r + 150 * g + 29 * b + 128) >> 8);
		}
	}
}

static int lcb_grab(cap_camera *cam, int timeout_ms, cap_frame *fr)
{
	struct cap_libcam *l = cam->libcam;
	cap_lc_frame f;
	size_t need;
	int rc;

	rc = cap_lc_wait(l->lc, timeout_ms, &f);
	if (rc) {
		copy_err(cam);
		return rc;
	}
	if (f.error) {
		snprintf(cam->err, sizeof(cam->err),
			 "libcamera %s: frame %llu completed with an error",
			 l->li.id, (unsigned long long)f.sequence);
		cap_lc_requeue(l->lc);
		return CAP_E_FRAME;
	}
	fr->image.width = l->li.width;
	fr->image.height = l->li.height;
	fr->image.depth = 8;
	switch (l->li.fourcc) {
	case CAP_LC_R8:
	case CAP_LC_NV12:
	case CAP_LC_YUV420:
		need = (size_t)l->li.stride * (size_t)(l->li.height - 1) +
		       (size_t)l->li.width;
		if (f.length < need)
			goto short_frame;
		fr->image.stride = l->li.stride;
		fr->image.data = (void *)f.data;
		break;
	case CAP_LC_YUYV:
		rc = cap_convert_yuyv(f.data, f.length, l->li.stride, &l->conv);
		if (rc)
			goto short_frame;
		fr->image = l->conv;
		break;
	default:
		need = (size_t)l->li.stride * (size_t)(l->li.height - 1) +
		       3 * (size_t)l->li.width;
		if (f.length < need)
			goto short_frame;
		rgb_luma(f.data, l->li.stride, &l->conv,
			 l->li.fourcc == CAP_LC_BGR888);
		fr->image = l->conv;
		break;
	}
	fr->image.owned = 0;
	fr->bit_depth = 8;
	fr->fourcc = l->li.fourcc;
	fr->sequence = f.sequence;
	fr->timestamp_ns = f.timestamp_ns;
	/* SensorTimestamp: the start of exposure of the first line. */
	fr->exposure_start_ns = f.sensor_timestamp_ns;
	fr->exposure_ns = f.exposure_us > 0 ? f.exposure_us * 1000 :
			  l->exposure_us > 0 ? l->exposure_us * 1000 : -1;
	return 0;

short_frame:
	snprintf(cam->err, sizeof(cam->err),
		 "libcamera %s: frame %llu short: %zu bytes", l->li.id,
		 (unsigned long long)f.sequence, f.length);
	cap_lc_requeue(l->lc);
	memset(&fr->image, 0, sizeof(fr->image));
	return CAP_E_FRAME;
}

static int lcb_set_exposure(cap_camera *cam, int64_t us)
{
	int rc = cap_lc_set_exposure(cam->libcam->lc, us);

	if (rc)
		copy_err(cam);
	if (rc == 0) {
		cam->libcam->exposure_us = us;
		cam->info.exposure_us = us;
	}
	return rc;
}

static int lcb_set_gain(cap_camera *cam, double gain)
{
	int rc = cap_lc_set_gain(cam->libcam->lc, gain);

	if (rc)
		copy_err(cam);
	if (rc == 0)
		cam->info.gain = gain;
	return rc;
}

static int lcb_fd(const cap_camera *cam)
{
	return cap_lc_fd(cam->libcam->lc);
}

static void lcb_close(cap_camera *cam)
{
	struct cap_libcam *l = cam->libcam;

	if (!l)
		return;
	cap_lc_close(l->lc);
	cvw_image_release(&l->conv);
	free(l);
	cam->libcam = NULL;
}

static const struct cap_camera_ops lcb_ops = {
	.start = lcb_start,
	.stop = lcb_stop,
	.grab = lcb_grab,
	.release = lcb_release,
	.set_exposure = lcb_set_exposure,
	.set_gain = lcb_set_gain,
	.fd = lcb_fd,
	.close = lcb_close,
};

int cap_libcamera_open(cap_camera *cam, const cap_camera_config *cfg,
		       char *err, size_t err_len)
{
	struct cap_libcam *l;
	cap_lc_config lc = {
		.id = cfg->device,
		.width = cfg->width,
		.height = cfg->height,
		.n_buffers = cfg->n_buffers,
		.exposure_us = cfg->exposure_us,
		.gain = cfg->gain,
		.fps = cfg->fps,
	};
	int rc;

	switch (cfg->format) {
	case CAP_FMT_AUTO:
		break;
	case CAP_FMT_GREY:
		lc.fourcc = CAP_LC_R8;
		break;
	case CAP_FMT_YUYV:
		lc.fourcc = CAP_LC_YUYV;
		break;
	default:
		cap_errf(err, err_len,
			 "libcamera %s: format not available through libcamera (use auto, grey or yuyv)",
			 cfg->device ? cfg->device : "");
		return CAP_E_FORMAT;
	}
	l = calloc(1, sizeof(*l));
	if (!l) {
		cap_errf(err, err_len, "libcamera: out of memory");
		return -ENOMEM;
	}
	rc = cap_lc_open(&lc, &l->lc, err, err_len);
	if (rc)
		goto err_free;
	cap_lc_get_info(l->lc, &l->li);
	if (l->li.fourcc != CAP_LC_R8 && l->li.fourcc != CAP_LC_NV12 &&
	    l->li.fourcc != CAP_LC_YUV420) {
		rc = cvw_image_new(l->li.width, l->li.height, 8, &l->conv);
		if (rc) {
			cap_errf(err, err_len, "libcamera %s: %s", l->li.id,
				 cvw_strerror(rc));
			goto err_close;
		}
	}
	l->exposure_us = l->li.have_exposure && cfg->exposure_us > 0 ? cfg->exposure_us : 0;
	cam->libcam = l;
	cam->ops = &lcb_ops;
	snprintf(cam->info.name, sizeof(cam->info.name), "%s", l->li.model);
	snprintf(cam->info.driver, sizeof(cam->info.driver), "libcamera");
	snprintf(cam->info.bus, sizeof(cam->info.bus), "%.63s", l->li.id);
	cam->info.width = l->li.width;
	cam->info.height = l->li.height;
	cam->info.fourcc = l->li.fourcc;
	cam->info.bit_depth = 8;
	cam->info.frame_period_ns = l->li.frame_period_ns;
	cam->info.exposure_us = l->exposure_us;
	cam->info.gain = l->li.have_gain && cfg->gain > 0 ? cfg->gain : 0;
	snprintf(cam->err, sizeof(cam->err), "no error");
	return 0;

err_close:
	cap_lc_close(l->lc);
err_free:
	free(l);
	return rc;
}

struct list_ctx {
	cap_device_fn fn;
	void *ctx;
};

static int list_one(const char *id, const char *model, const char *formats,
		    void *ctx)
{
	struct list_ctx *c = ctx;
	cap_device d = { .kind = CAP_DEVICE_LIBCAMERA, .usable = 1 };

	snprintf(d.path, sizeof(d.path), "%s", id);
	snprintf(d.driver, sizeof(d.driver), "libcamera");
	snprintf(d.name, sizeof(d.name), "%s", model);
	snprintf(d.formats, sizeof(d.formats), "%s", formats);
	return c->fn(&d, c->ctx);
}

int cap_libcamera_list(cap_device_fn fn, void *ctx)
{
	struct list_ctx c = { fn, ctx };

	return cap_lc_list(list_one, &c);
}
