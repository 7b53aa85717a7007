/*
 * capture/libcam.h: the C face of the libcamera 0.0.3 backend (the C++
 * is in libcam.cpp; no exception crosses this header). Private to
 * capture/. One process-wide libcamera::CameraManager is shared by all
 * handles and listings (libcamera allows only one at a time); it is
 * started with the first user and stopped with the last.
 */
#ifndef CAPTURE_LIBCAM_H
#define CAPTURE_LIBCAM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

struct cap_lc;

/* Pixel formats we take (DRM fourcc as libcamera uses). */
#define CAP_LC_R8 0x20203852u     /* 'R8  ' grey */
#define CAP_LC_YUYV 0x56595559u   /* 'YUYV' */
#define CAP_LC_NV12 0x3231564eu   /* 'NV12' */
#define CAP_LC_YUV420 0x32315559u /* 'YU12' */
#define CAP_LC_RGB888 0x34324752u /* 'RG24': bytes B, G, R */
#define CAP_LC_BGR888 0x34324742u /* 'BG24': bytes R, G, B */

typedef struct cap_lc_config {
	const char *id;      /* camera id; NULL or "" = the first camera */
	int width, height;   /* 0 = the configuration's default */
	uint32_t fourcc;     /* 0 = the first of R8, YUYV, NV12, YUV420, BGR888, RGB888 */
	unsigned n_buffers;  /* 0 = the configuration's bufferCount */
	int64_t exposure_us; /* > 0: AeEnable off, ExposureTime */
	double gain;         /* > 0: AeEnable off, AnalogueGain */
	double fps;          /* > 0: FrameDurationLimits */
} cap_lc_config;

typedef struct cap_lc_info {
	char id[128], model[128], pipeline[64];
	int width, height;
	unsigned stride;
	uint32_t fourcc;
	int64_t frame_period_ns; /* 0 unknown */
	int have_exposure, have_gain, have_ae; /* the camera offers the control */
} cap_lc_info;

/* A completed request's buffer: borrowed until cap_lc_requeue / stop / close. */
typedef struct cap_lc_frame {
	const uint8_t *data; /* first plane, mmapped */
	size_t length;       /* bytes used of the first plane */
	const uint8_t *plane2; size_t length2; /* unused: luminance only */
	uint64_t sequence;
	int64_t timestamp_ns;       /* buffer timestamp */
	int64_t sensor_timestamp_ns; /* controls::SensorTimestamp, -1 if absent */
	int64_t exposure_us;        /* controls::ExposureTime metadata, -1 if absent */
	int error;                  /* frame status not success */
} cap_lc_frame;

int cap_lc_open(const cap_lc_config *cfg, struct cap_lc **out, char *err,
		size_t err_len);
void cap_lc_close(struct cap_lc *lc);
void cap_lc_get_info(const struct cap_lc *lc, cap_lc_info *info);
int cap_lc_start(struct cap_lc *lc);
int cap_lc_stop(struct cap_lc *lc);
/* An eventfd, readable while completed requests are waiting. */
int cap_lc_fd(const struct cap_lc *lc);
/* Waits up to timeout_ms (< 0 forever) for a completed request. 0,
 * -ETIMEDOUT, -ENODEV (camera disconnected), or -EIO. */
int cap_lc_wait(struct cap_lc *lc, int timeout_ms, cap_lc_frame *frame);
/* Requeues the request of the last frame (no-op if none is held). */
int cap_lc_requeue(struct cap_lc *lc);
/* Controls applied from the next queued request on; -ENOTSUP if the
 * camera does not offer them (controls a camera lacks are never sent). */
int cap_lc_set_exposure(struct cap_lc *lc, int64_t exposure_us);
int cap_lc_set_gain(struct cap_lc *lc, double gain);
const char *cap_lc_error(const struct cap_lc *lc);

/* Lists cameras: fn(id, model, formats, ctx); nonzero return stops. */
typedef int (*cap_lc_list_fn)(const char *id, const char *model,
			      const char *formats, void *ctx);
int cap_lc_list(cap_lc_list_fn fn, void *ctx);

#ifdef __cplusplus
}
#endif

#endif /* CAPTURE_LIBCAM_H */
