/*
 * capture/common.c: error strings, the clock, the camera dispatcher.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "capture/internal.h"

const char *cap_strerror(int err)
{
	switch (err) {
#define CAP_ERROR_CASE(name, value, text) \
	case name:                        \
		return text;
		CAP_ERRORS(CAP_ERROR_CASE)
#undef CAP_ERROR_CASE
	default:
		break;
	}
	if (err <= -6000 && err > -7000)
		return cvw_strerror(err);
	if (err == 0)
		return "success";
	if (err < 0 && err > -4096)
		return strerror(-err);
	return "unknown error";
}

void cap_errf(char *err, size_t err_len, const char *fmt, ...)
{
	va_list ap;

	if (!err || !err_len)
		return;
	va_start(ap, fmt);
	vsnprintf(err, err_len, fmt, ap);
	va_end(ap);
}

static int64_t mono_now(void *ctx)
{
	struct timespec ts;

	(void)ctx;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int mono_sleep_until(void *ctx, int64_t t_ns)
{
	struct timespec ts;
	int rc;

	(void)ctx;
	if (t_ns <= 0)
		return 0;
	ts.tv_sec = t_ns / 1000000000;
	ts.tv_nsec = t_ns % 1000000000;
	rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
	return rc ? -rc : 0;
}

static const cap_clock mono_clock = { mono_now, mono_sleep_until, NULL };

const cap_clock *cap_clock_monotonic(void)
{
	return &mono_clock;
}

int cap_clock_is_real(const cap_clock *c)
{
	return !c || c == &mono_clock ||
	       (c->now_ns == mono_now && c->sleep_until_ns == mono_sleep_until);
}

int64_t cap_clock_now(const cap_clock *c)
{
	if (!c)
		c = &mono_clock;
	return c->now_ns(c->ctx);
}

int cap_clock_sleep_until(const cap_clock *c, int64_t t_ns)
{
	if (!c)
		c = &mono_clock;
	return c->sleep_until_ns(c->ctx, t_ns);
}

/* ---- camera dispatcher ---- */

int cap_camera_open(const cap_camera_config *cfg, cap_camera **out,
		    char *err, size_t err_len)
{
	cap_camera *cam;
	int rc;

	*out = NULL;
	if (!cfg) {
		cap_errf(err, err_len, "camera: no configuration");
		return -EINVAL;
	}
	if (cfg->n_buffers && (cfg->n_buffers < 2 || cfg->n_buffers > 16)) {
		cap_errf(err, err_len, "camera %s: n_buffers %u not in 2..16",
			 cfg->device ? cfg->device : "(none)", cfg->n_buffers);
		return -EINVAL;
	}
	cam = calloc(1, sizeof(*cam));
	if (!cam) {
		cap_errf(err, err_len, "camera: out of memory");
		return -ENOMEM;
	}
	switch (cfg->backend) {
	case CAP_BACKEND_V4L2:
		rc = cap_v4l2_open(cam, cfg, err, err_len);
		break;
	case CAP_BACKEND_LIBCAMERA:
		rc = cap_libcamera_open(cam, cfg, err, err_len);
		break;
	case CAP_BACKEND_REPLAY:
		rc = cap_replay_open(cam, cfg, err, err_len);
		break;
	default:
		cap_errf(err, err_len, "camera: unknown backend %d",
			 (int)cfg->backend);
		rc = -EINVAL;
		break;
	}
	if (rc < 0) {
		free(cam);
		return rc;
	}
	*out = cam;
	return 0;
}

void cap_camera_close(cap_camera *cam)
{
	if (!cam)
		return;
	if (cam->streaming)
		cam->ops->stop(cam);
	cam->ops->close(cam);
	free(cam);
}

int cap_camera_start(cap_camera *cam)
{
	int rc;

	if (cam->streaming)
		return 0;
	rc = cam->ops->start(cam);
	if (rc == 0)
		cam->streaming = 1;
	return rc;
}

int cap_camera_stop(cap_camera *cam)
{
	int rc;

	if (!cam->streaming)
		return 0;
	rc = cam->ops->stop(cam);
	cam->streaming = 0;
	return rc;
}

int cap_camera_grab(cap_camera *cam, int timeout_ms, cap_frame *frame)
{
	memset(frame, 0, sizeof(*frame));
	if (!cam->streaming) {
		snprintf(cam->err, sizeof(cam->err), "%s: grab while not streaming",
			 cam->info.name);
		return CAP_E_STATE;
	}
	return cam->ops->grab(cam, timeout_ms, frame);
}

void cap_camera_release(cap_camera *cam)
{
	if (cam && cam->streaming)
		cam->ops->release(cam);
}

int cap_camera_set_exposure(cap_camera *cam, int64_t exposure_us)
{
	if (exposure_us <= 0)
		return -EINVAL;
	return cam->ops->set_exposure(cam, exposure_us);
}

int cap_camera_set_gain(cap_camera *cam, double gain)
{
	if (!(gain > 0))
		return -EINVAL;
	return cam->ops->set_gain(cam, gain);
}

int cap_camera_fd(const cap_camera *cam)
{
	return cam->ops->fd(cam);
}

int cap_camera_get_info(const cap_camera *cam, cap_camera_info *info)
{
	*info = cam->info;
	return 0;
}

const char *cap_camera_error(const cap_camera *cam)
{
	return cam ? cam->err : "no camera";
}

int cap_devices_list(cap_device_fn fn, void *ctx)
{
	int rc;

	rc = cap_v4l2_list(fn, ctx);
	if (rc)
		return rc;
	rc = cap_libcamera_list(fn, ctx);
	if (rc)
		return rc;
	return cap_gpio_list(fn, ctx);
}
