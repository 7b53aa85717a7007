/*
 * capture/internal.h: shared by the files of capture/ and its tests only.
 */
#ifndef CAPTURE_INTERNAL_H
#define CAPTURE_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include "capture/capture.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CAP_ERR_LEN 256

/* snprintf into a buffer that may be NULL / zero-sized. */
void cap_errf(char *err, size_t err_len, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

int64_t cap_clock_now(const cap_clock *c);
int cap_clock_sleep_until(const cap_clock *c, int64_t t_ns);
int cap_clock_is_real(const cap_clock *c);

/* V4L2 fourcc helpers and pixel conversions (v4l2.c), exposed for tests.
 * They write into dst (a cvw_image of the right size and depth). */
void cap_fourcc_str(uint32_t fourcc, char out[5]);
/* Y10: 16-bit little-endian words, 10 significant bits in the low bits. */
int cap_convert_y10(const void *src, size_t src_len, size_t src_stride,
		    cvw_image *dst);
/* Y10P (MIPI packed, 4 pixels in 5 bytes). */
int cap_convert_y10p(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst);
/* Y16: 16-bit little-endian words. */
int cap_convert_y16(const void *src, size_t src_len, size_t src_stride,
		    cvw_image *dst);
/* GREY: 8-bit. */
int cap_convert_grey(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst);
/* YUYV: the Y bytes (0, 2, 4, ...). */
int cap_convert_yuyv(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst);
/* MJPEG: decodes into *dst (grey); dst must be the expected size. */
int cap_convert_mjpeg(const void *src, size_t src_len, cvw_image *dst,
		      char *err, size_t err_len);

/* Camera backends: each fills cam->ops and its own state. */
struct cap_v4l2;
struct cap_replay;
struct cap_libcam;

struct cap_camera_ops {
	int (*start)(cap_camera *cam);
	int (*stop)(cap_camera *cam);
	int (*grab)(cap_camera *cam, int timeout_ms, cap_frame *frame);
	void (*release)(cap_camera *cam);
	int (*set_exposure)(cap_camera *cam, int64_t exposure_us);
	int (*set_gain)(cap_camera *cam, double gain);
	int (*fd)(const cap_camera *cam);
	void (*close)(cap_camera *cam);
};

struct cap_camera {
	const struct cap_camera_ops *ops;
	cap_camera_info info;
	int streaming;
	struct cap_v4l2 *v4l2;
	struct cap_replay *replay;
	struct cap_libcam *libcam;
	char err[CAP_ERR_LEN];
};

int cap_v4l2_open(cap_camera *cam, const cap_camera_config *cfg, char *err,
		  size_t err_len);
int cap_replay_open(cap_camera *cam, const cap_camera_config *cfg, char *err,
		    size_t err_len);
int cap_libcamera_open(cap_camera *cam, const cap_camera_config *cfg,
		       char *err, size_t err_len);

/* Device listing per backend (devices.c, v4l2.c, libcamera.c). */
int cap_v4l2_list(cap_device_fn fn, void *ctx);
int cap_libcamera_list(cap_device_fn fn, void *ctx);
int cap_gpio_list(cap_device_fn fn, void *ctx);

#ifdef __cplusplus
}
#endif

#endif /* CAPTURE_INTERNAL_H */
