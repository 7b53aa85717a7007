/*
 * capture/v4l2.c: the V4L2 camera backend (single-planar capture, mmap
 * streaming), the pixel conversions, and the /dev/video* listing.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "capture/internal.h"

#define MAX_BUFS 16

struct v4l2_mbuf {
	void *start;
	size_t length;
};

struct cap_v4l2 {
	int fd;
	char path[64];
	uint32_t fourcc;
	uint32_t bytesperline;
	uint32_t sizeimage;
	unsigned n_req;
	unsigned n_bufs;
	struct v4l2_mbuf bufs[MAX_BUFS];
	int held;          /* index of the buffer lent to the caller, -1 */
	cvw_image conv;    /* conversion target (owned), for non-borrowed formats */
	int gone;          /* ENODEV seen */
	int have_exposure, have_gain;
	uint32_t gain_cid;
	int64_t exposure_us; /* manual exposure as set, 0 unknown */
};

/* ---- conversions ---- */

void cap_fourcc_str(uint32_t f, char out[5])
{
	for (int i = 0; i < 4; i++) {
		char c = (char)((f >> (8 * i)) & 0xff);
		out[i] = c >= 32 && c < 127 ? c : '?';
	}
	out[4] = 0;
}

static int check_dst(const cvw_image *dst, int depth, size_t src_len,
		     size_t src_stride, size_t row_bytes)
{
	if (!dst->data || dst->depth != depth || dst->width <= 0 ||
	    dst->height <= 0)
		return -EINVAL;
	if (src_stride < row_bytes)
		return -EINVAL;
	if (src_len < src_stride * (size_t)(dst->height - 1) + row_bytes)
		return CAP_E_FRAME;
	return 0;
}

int cap_convert_grey(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst)
{
	int rc = check_dst(dst, 8, src_len, src_stride, (size_t)dst->width);

	if (rc)
		return rc;
	for (int y = 0; y < dst->height; y++)
		memcpy((uint8_t *)dst->data + y * dst->stride,
		       (const uint8_t *)src + y * src_stride, (size_t)dst->width);
	return 0;
}

static int convert_words(const void *src, size_t src_len, size_t src_stride,
			 cvw_image *dst, uint16_t mask)
{
	int rc = check_dst(dst, 16, src_len, src_stride, 2 * (size_t)dst->width);

	if (rc)
		return rc;
	for (int y = 0; y < dst->height; y++) {
		const uint8_t *s = (const uint8_t *)src + y * src_stride;
		uint16_t *d = (uint16_t *)((uint8_t *)dst->data + y * dst->stride);
		for (int x = 0; x < dst->width; x++)
			d[x] = (uint16_t)((s[2 * x] | (s[2 * x + 1] << 8)) & mask);
	}
	return 0;
}

int cap_convert_y10(const void *src, size_t src_len, size_t src_stride,
		    cvw_image *dst)
{
	return convert_words(src, src_len, src_stride, dst, 0x03ff);
}

int cap_convert_y16(const void *src, size_t src_len, size_t src_stride,
		    cvw_image *dst)
{
	return convert_words(src, src_len, src_stride, dst, 0xffff);
}

int cap_convert_y10p(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst)
{
	size_t row = ((size_t)dst->width * 5 + 3) / 4;
	int rc;

	if (dst->width % 4)
		return -EINVAL;
	rc = check_dst(dst, 16, src_len, src_stride, row);
	if (rc)
		return rc;
	for (int y = 0; y < dst->height; y++) {
		const uint8_t *s = (const uint8_t *)src + y * src_stride;
		uint16_t *d = (uint16_t *)((uint8_t *)dst->data + y * dst->stride);
		for (int x = 0; x < dst->width; x += 4, s += 5)
			for (int k = 0; k < 4; k++)
				d[x + k] = (uint16_t)((s[k] << 2) |
						      ((s[4] >> (2 * k)) & 3));
	}
	return 0;
}

int cap_convert_yuyv(const void *src, size_t src_len, size_t src_stride,
		     cvw_image *dst)
{
	int rc = check_dst(dst, 8, src_len, src_stride, 2 * (size_t)dst->width);

	if (rc)
		return rc;
	for (int y = 0; y < dst->height; y++) {
		const uint8_t *s = (const uint8_t *)src + y * src_stride;
		uint8_t *d = (uint8_t *)dst->data + y * dst->stride;
		for (int x = 0; x < dst->width; x++)
			d[x] = s[2 * x];
	}
	return 0;
}

int cap_convert_mjpeg(const void *src, size_t src_len, cvw_image *dst,
		      char *err, size_t err_len)
{
	cvw_image img = { 0 };
	int rc;

	rc = cvw_image_decode(src, src_len, &img, err, err_len);
	if (rc)
		return rc == CVW_E_DECODE ? CAP_E_FRAME : rc;
	if (img.width != dst->width || img.height != dst->height ||
	    img.depth != 8 || dst->depth != 8) {
		cap_errf(err, err_len, "MJPEG frame is %dx%d/%d, expected %dx%d/8",
			 img.width, img.height, img.depth, dst->width,
			 dst->height);
		cvw_image_release(&img);
		return CAP_E_FRAME;
	}
	for (int y = 0; y < dst->height; y++)
		memcpy((uint8_t *)dst->data + y * dst->stride,
		       (uint8_t *)img.data + y * img.stride, (size_t)dst->width);
	cvw_image_release(&img);
	return 0;
}

/* ---- ioctl helpers ---- */

static int xioctl(int fd, unsigned long req, void *arg)
{
	int r;

	do
		r = ioctl(fd, req, arg);
	while (r < 0 && errno == EINTR);
	return r < 0 ? -errno : 0;
}

#define IOCTL_FAIL(cam, name, rc)                                              \
	snprintf((cam)->err, sizeof((cam)->err), "%s: %s: %s", (cam)->v4l2->path, \
		 name, strerror(-(rc)))

static int fmt_depth(uint32_t f, int *bits)
{
	switch (f) {
	case V4L2_PIX_FMT_GREY:
	case V4L2_PIX_FMT_YUYV:
	case V4L2_PIX_FMT_MJPEG:
	case V4L2_PIX_FMT_JPEG:
		*bits = 8;
		return 8;
	case V4L2_PIX_FMT_Y10:
	case V4L2_PIX_FMT_Y10P:
		*bits = 10;
		return 16;
	case V4L2_PIX_FMT_Y12:
		*bits = 12;
		return 16;
	case V4L2_PIX_FMT_Y16:
		*bits = 16;
		return 16;
	default:
		return 0;
	}
}

static uint32_t want_fourcc(enum cap_pixfmt f)
{
	switch (f) {
	case CAP_FMT_GREY: return V4L2_PIX_FMT_GREY;
	case CAP_FMT_Y10: return V4L2_PIX_FMT_Y10;
	case CAP_FMT_Y16: return V4L2_PIX_FMT_Y16;
	case CAP_FMT_YUYV: return V4L2_PIX_FMT_YUYV;
	case CAP_FMT_MJPEG: return V4L2_PIX_FMT_MJPEG;
	default: return 0;
	}
}

static int has_ctrl(int fd, uint32_t id)
{
	struct v4l2_queryctrl q = { .id = id };

	return xioctl(fd, VIDIOC_QUERYCTRL, &q) == 0 &&
	       !(q.flags & V4L2_CTRL_FLAG_DISABLED);
}

static int set_ctrl(cap_camera *cam, uint32_t id, int32_t value,
		    const char *name)
{
	struct v4l2_control c = { .id = id, .value = value };
	int rc = xioctl(cam->v4l2->fd, VIDIOC_S_CTRL, &c);

	if (rc)
		snprintf(cam->err, sizeof(cam->err), "%s: VIDIOC_S_CTRL %s=%d: %s",
			 cam->v4l2->path, name, value, strerror(-rc));
	return rc;
}

static int v4l2_set_exposure(cap_camera *cam, int64_t us)
{
	struct cap_v4l2 *v = cam->v4l2;
	int rc;

	if (!v->have_exposure) {
		snprintf(cam->err, sizeof(cam->err),
			 "%s: no V4L2_CID_EXPOSURE_ABSOLUTE control", v->path);
		return -ENOTSUP;
	}
	if (has_ctrl(v->fd, V4L2_CID_EXPOSURE_AUTO)) {
		rc = set_ctrl(cam, V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL,
			      "V4L2_CID_EXPOSURE_AUTO");
		if (rc)
			return rc;
	}
	/* EXPOSURE_ABSOLUTE is in units of 100 us. */
	rc = set_ctrl(cam, V4L2_CID_EXPOSURE_ABSOLUTE,
		      (int32_t)((us + 50) / 100 > 0 ? (us + 50) / 100 : 1),
		      "V4L2_CID_EXPOSURE_ABSOLUTE");
	if (rc)
		return rc;
	v->exposure_us = ((us + 50) / 100 > 0 ? (us + 50) / 100 : 1) * 100;
	cam->info.exposure_us = v->exposure_us;
	return 0;
}

static int v4l2_set_gain(cap_camera *cam, double gain)
{
	struct cap_v4l2 *v = cam->v4l2;
	int rc;

	if (!v->have_gain) {
		snprintf(cam->err, sizeof(cam->err),
			 "%s: no V4L2_CID_GAIN or V4L2_CID_ANALOGUE_GAIN control",
			 v->path);
		return -ENOTSUP;
	}
	if (has_ctrl(v->fd, V4L2_CID_AUTOGAIN))
		set_ctrl(cam, V4L2_CID_AUTOGAIN, 0, "V4L2_CID_AUTOGAIN");
	/* V4L2 gain units are the driver's: the value is passed as is. */
	rc = set_ctrl(cam, v->gain_cid, (int32_t)(gain + 0.5),
		      v->gain_cid == V4L2_CID_GAIN ? "V4L2_CID_GAIN" :
						     "V4L2_CID_ANALOGUE_GAIN");
	if (rc)
		return rc;
	cam->info.gain = (int32_t)(gain + 0.5);
	return 0;
}

/* ---- streaming ---- */

static void unmap_all(struct cap_v4l2 *v)
{
	for (unsigned i = 0; i < v->n_bufs; i++)
		if (v->bufs[i].start && v->bufs[i].start != MAP_FAILED)
			munmap(v->bufs[i].start, v->bufs[i].length);
	memset(v->bufs, 0, sizeof(v->bufs));
	v->n_bufs = 0;
}

static int v4l2_start(cap_camera *cam)
{
	struct cap_v4l2 *v = cam->v4l2;
	struct v4l2_requestbuffers rb = {
		.count = v->n_req,
		.type = V4L2_BUF_TYPE_VIDEO_CAPTURE,
		.memory = V4L2_MEMORY_MMAP,
	};
	enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	int rc;

	rc = xioctl(v->fd, VIDIOC_REQBUFS, &rb);
	if (rc) {
		IOCTL_FAIL(cam, "VIDIOC_REQBUFS", rc);
		return rc;
	}
	if (rb.count < 2) {
		snprintf(cam->err, sizeof(cam->err),
			 "%s: VIDIOC_REQBUFS: only %u buffers", v->path, rb.count);
		rc = -ENOMEM;
		goto err_free;
	}
	v->n_bufs = rb.count > MAX_BUFS ? MAX_BUFS : rb.count;
	for (unsigned i = 0; i < v->n_bufs; i++) {
		struct v4l2_buffer b = { .index = i, .type = rb.type,
					 .memory = V4L2_MEMORY_MMAP };
		rc = xioctl(v->fd, VIDIOC_QUERYBUF, &b);
		if (rc) {
			IOCTL_FAIL(cam, "VIDIOC_QUERYBUF", rc);
			goto err_unmap;
		}
		v->bufs[i].length = b.length;
		v->bufs[i].start = mmap(NULL, b.length, PROT_READ | PROT_WRITE,
					MAP_SHARED, v->fd, b.m.offset);
		if (v->bufs[i].start == MAP_FAILED) {
			rc = -errno;
			snprintf(cam->err, sizeof(cam->err), "%s: mmap buffer %u: %s",
				 v->path, i, strerror(errno));
			goto err_unmap;
		}
	}
	for (unsigned i = 0; i < v->n_bufs; i++) {
		struct v4l2_buffer b = { .index = i, .type = rb.type,
					 .memory = V4L2_MEMORY_MMAP };
		rc = xioctl(v->fd, VIDIOC_QBUF, &b);
		if (rc) {
			IOCTL_FAIL(cam, "VIDIOC_QBUF", rc);
			goto err_unmap;
		}
	}
	rc = xioctl(v->fd, VIDIOC_STREAMON, &type);
	if (rc) {
		IOCTL_FAIL(cam, "VIDIOC_STREAMON", rc);
		goto err_unmap;
	}
	v->held = -1;
	return 0;

err_unmap:
	unmap_all(v);
err_free:
	rb.count = 0;
	xioctl(v->fd, VIDIOC_REQBUFS, &rb);
	return rc;
}

static int v4l2_stop(cap_camera *cam)
{
	struct cap_v4l2 *v = cam->v4l2;
	enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	struct v4l2_requestbuffers rb = {
		.count = 0,
		.type = V4L2_BUF_TYPE_VIDEO_CAPTURE,
		.memory = V4L2_MEMORY_MMAP,
	};
	int rc = 0;

	if (!v->gone) {
		rc = xioctl(v->fd, VIDIOC_STREAMOFF, &type);
		if (rc)
			IOCTL_FAIL(cam, "VIDIOC_STREAMOFF", rc);
	}
	v->held = -1;
	unmap_all(v);
	if (!v->gone)
		xioctl(v->fd, VIDIOC_REQBUFS, &rb);
	return rc == -ENODEV ? 0 : rc;
}

static int requeue(cap_camera *cam)
{
	struct cap_v4l2 *v = cam->v4l2;
	struct v4l2_buffer b = { .type = V4L2_BUF_TYPE_VIDEO_CAPTURE,
				 .memory = V4L2_MEMORY_MMAP };
	int rc;

	if (v->held < 0)
		return 0;
	b.index = (unsigned)v->held;
	v->held = -1;
	rc = xioctl(v->fd, VIDIOC_QBUF, &b);
	if (rc) {
		IOCTL_FAIL(cam, "VIDIOC_QBUF", rc);
		if (rc == -ENODEV)
			v->gone = 1;
	}
	return rc;
}

static void v4l2_release(cap_camera *cam)
{
	if (!cam->v4l2->gone)
		requeue(cam);
}

static int64_t now_mono(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int v4l2_grab(cap_camera *cam, int timeout_ms, cap_frame *fr)
{
	struct cap_v4l2 *v = cam->v4l2;
	struct v4l2_buffer b;
	int64_t deadline = timeout_ms < 0 ? -1 : now_mono() + (int64_t)timeout_ms * 1000000;
	int rc;

	if (v->gone) {
		snprintf(cam->err, sizeof(cam->err), "%s: device gone (ENODEV)",
			 v->path);
		return -ENODEV;
	}
	rc = requeue(cam);
	if (rc)
		return rc;
	for (;;) {
		struct pollfd pfd = { .fd = v->fd, .events = POLLIN };
		int wait_ms = -1;
		if (deadline >= 0) {
			int64_t left = deadline - now_mono();
			if (left < 0)
				left = 0;
			wait_ms = (int)((left + 999999) / 1000000);
		}
		int n = poll(&pfd, 1, wait_ms);
		if (n < 0) {
			if (errno == EINTR)
				continue;
			rc = -errno;
			snprintf(cam->err, sizeof(cam->err), "%s: poll: %s",
				 v->path, strerror(errno));
			return rc;
		}
		if (n == 0) {
			snprintf(cam->err, sizeof(cam->err),
				 "%s: no frame within %d ms (poll timeout)", v->path,
				 timeout_ms);
			return -ETIMEDOUT;
		}
		if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
			/* Either the device is gone or streaming broke. */
			memset(&b, 0, sizeof(b));
			b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
			b.memory = V4L2_MEMORY_MMAP;
			rc = xioctl(v->fd, VIDIOC_DQBUF, &b);
			if (rc == 0)
				goto got;
			if (rc == -EAGAIN)
				continue;
			if (rc == -ENODEV || (pfd.revents & POLLHUP)) {
				v->gone = 1;
				snprintf(cam->err, sizeof(cam->err),
					 "%s: VIDIOC_DQBUF: device gone (%s)",
					 v->path, strerror(-rc));
				return -ENODEV;
			}
			IOCTL_FAIL(cam, "VIDIOC_DQBUF", rc);
			return rc;
		}
		memset(&b, 0, sizeof(b));
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		rc = xioctl(v->fd, VIDIOC_DQBUF, &b);
		if (rc == -EAGAIN)
			continue;
		if (rc == -ENODEV) {
			v->gone = 1;
			snprintf(cam->err, sizeof(cam->err),
				 "%s: VIDIOC_DQBUF: device gone (ENODEV)", v->path);
			return -ENODEV;
		}
		if (rc) {
			IOCTL_FAIL(cam, "VIDIOC_DQBUF", rc);
			return rc;
		}
		break;
	}
got:
	if (b.index >= v->n_bufs) {
		snprintf(cam->err, sizeof(cam->err),
			 "%s: VIDIOC_DQBUF returned buffer %u of %u", v->path,
			 b.index, v->n_bufs);
		return -EIO;
	}
	v->held = (int)b.index;

	const uint8_t *src = v->bufs[b.index].start;
	size_t used = b.bytesused ? b.bytesused : v->bufs[b.index].length;
	if (b.flags & V4L2_BUF_FLAG_ERROR) {
		snprintf(cam->err, sizeof(cam->err),
			 "%s: frame %u flagged V4L2_BUF_FLAG_ERROR", v->path,
			 b.sequence);
		requeue(cam);
		return CAP_E_FRAME;
	}
	fr->image.width = cam->info.width;
	fr->image.height = cam->info.height;
	fr->image.owned = 0;
	switch (v->fourcc) {
	case V4L2_PIX_FMT_GREY:
		/* Borrowed straight from the mmap buffer. */
		if (used < (size_t)v->bytesperline * (cam->info.height - 1) +
				   (size_t)cam->info.width) {
			rc = CAP_E_FRAME;
			break;
		}
		fr->image.depth = 8;
		fr->image.stride = v->bytesperline;
		fr->image.data = (void *)src;
		rc = 0;
		break;
	case V4L2_PIX_FMT_Y16:
		if (used < (size_t)v->bytesperline * (cam->info.height - 1) +
				   2 * (size_t)cam->info.width) {
			rc = CAP_E_FRAME;
			break;
		}
		fr->image.depth = 16;
		fr->image.stride = v->bytesperline;
		fr->image.data = (void *)src;
		rc = 0;
		break;
	case V4L2_PIX_FMT_Y10:
	case V4L2_PIX_FMT_Y12:
		rc = convert_words(src, used, v->bytesperline, &v->conv,
				   v->fourcc == V4L2_PIX_FMT_Y10 ? 0x3ff : 0xfff);
		fr->image = v->conv;
		break;
	case V4L2_PIX_FMT_Y10P:
		rc = cap_convert_y10p(src, used, v->bytesperline, &v->conv);
		fr->image = v->conv;
		break;
	case V4L2_PIX_FMT_YUYV:
		rc = cap_convert_yuyv(src, used, v->bytesperline, &v->conv);
		fr->image = v->conv;
		break;
	default: /* MJPEG / JPEG */
		rc = cap_convert_mjpeg(src, used, &v->conv, cam->err,
				       sizeof(cam->err));
		fr->image = v->conv;
		break;
	}
	fr->image.owned = 0;
	if (rc) {
		if (rc == CAP_E_FRAME && v->fourcc != V4L2_PIX_FMT_MJPEG &&
		    v->fourcc != V4L2_PIX_FMT_JPEG)
			snprintf(cam->err, sizeof(cam->err),
				 "%s: frame %u short: %zu bytes, %u expected",
				 v->path, b.sequence, used, v->sizeimage);
		else if (rc == CAP_E_FRAME)
			snprintf(cam->err + strlen(cam->err),
				 sizeof(cam->err) - strlen(cam->err),
				 " (%s frame %u)", v->path, b.sequence);
		requeue(cam);
		memset(&fr->image, 0, sizeof(fr->image));
		return rc;
	}
	fr->bit_depth = cam->info.bit_depth;
	fr->fourcc = v->fourcc;
	fr->sequence = b.sequence;
	fr->timestamp_ns = (int64_t)b.timestamp.tv_sec * 1000000000 +
			   (int64_t)b.timestamp.tv_usec * 1000;
	fr->exposure_ns = v->exposure_us > 0 ? v->exposure_us * 1000 : -1;
	fr->exposure_start_ns = -1;
	if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) ==
	    V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
		if ((b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) ==
		    V4L2_BUF_FLAG_TSTAMP_SRC_SOE)
			fr->exposure_start_ns = fr->timestamp_ns;
		/* End of frame: the first line's exposure began a readout
		 * time plus the exposure earlier, and the readout time is
		 * unknown: leave the start unknown (the sequence estimates it
		 * conservatively). */
	} else {
		/* Not CLOCK_MONOTONIC (e.g. a copied timestamp from an output
		 * device): stamp it at dequeue time, and know no exposure. */
		fr->timestamp_ns = now_mono();
	}
	return 0;
}

static int v4l2_fd(const cap_camera *cam)
{
	return cam->v4l2->fd;
}

static void v4l2_close(cap_camera *cam)
{
	struct cap_v4l2 *v = cam->v4l2;

	if (!v)
		return;
	cvw_image_release(&v->conv);
	if (v->fd >= 0)
		close(v->fd);
	free(v);
	cam->v4l2 = NULL;
}

static const struct cap_camera_ops v4l2_ops = {
	.start = v4l2_start,
	.stop = v4l2_stop,
	.grab = v4l2_grab,
	.release = v4l2_release,
	.set_exposure = v4l2_set_exposure,
	.set_gain = v4l2_set_gain,
	.fd = v4l2_fd,
	.close = v4l2_close,
};

static int offers(int fd, uint32_t fourcc)
{
	struct v4l2_fmtdesc d = { .type = V4L2_BUF_TYPE_VIDEO_CAPTURE };

	for (d.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &d) == 0; d.index++)
		if (d.pixelformat == fourcc)
			return 1;
	return 0;
}

int cap_v4l2_open(cap_camera *cam, const cap_camera_config *cfg, char *err,
		  size_t err_len)
{
	static const uint32_t pref[] = {
		V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_Y10,
		V4L2_PIX_FMT_Y12, V4L2_PIX_FMT_Y10P, V4L2_PIX_FMT_YUYV,
		V4L2_PIX_FMT_MJPEG,
	};
	struct cap_v4l2 *v;
	struct v4l2_capability cap = { 0 };
	struct v4l2_format f = { .type = V4L2_BUF_TYPE_VIDEO_CAPTURE };
	struct v4l2_streamparm parm = { .type = V4L2_BUF_TYPE_VIDEO_CAPTURE };
	uint32_t caps, fourcc = 0;
	char fc[5];
	int rc, bits = 0, depth;

	if (!cfg->device || !*cfg->device) {
		cap_errf(err, err_len, "v4l2: no device path given");
		return -EINVAL;
	}
	v = calloc(1, sizeof(*v));
	if (!v) {
		cap_errf(err, err_len, "%s: out of memory", cfg->device);
		return -ENOMEM;
	}
	v->held = -1;
	v->n_req = cfg->n_buffers ? cfg->n_buffers : 4;
	snprintf(v->path, sizeof(v->path), "%s", cfg->device);
	v->fd = open(cfg->device, O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (v->fd < 0) {
		rc = -errno;
		cap_errf(err, err_len, "%s: open: %s", cfg->device, strerror(errno));
		goto err_free;
	}
	rc = xioctl(v->fd, VIDIOC_QUERYCAP, &cap);
	if (rc) {
		cap_errf(err, err_len, "%s: VIDIOC_QUERYCAP: %s%s", cfg->device,
			 strerror(-rc), rc == -ENOTTY ? " (not a V4L2 device)" : "");
		goto err_close;
	}
	caps = cap.capabilities & V4L2_CAP_DEVICE_CAPS ? cap.device_caps :
							 cap.capabilities;
	if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
		cap_errf(err, err_len,
			 "%s: VIDIOC_QUERYCAP: %s (%s) lacks %s%s%s", cfg->device,
			 (const char *)cap.card, (const char *)cap.driver,
			 caps & V4L2_CAP_VIDEO_CAPTURE ? "" : "V4L2_CAP_VIDEO_CAPTURE",
			 !(caps & V4L2_CAP_VIDEO_CAPTURE) && !(caps & V4L2_CAP_STREAMING) ? " and " : "",
			 caps & V4L2_CAP_STREAMING ? "" : "V4L2_CAP_STREAMING");
		rc = CAP_E_NOTCAPTURE;
		goto err_close;
	}
	if (cfg->format != CAP_FMT_AUTO) {
		fourcc = want_fourcc(cfg->format);
		if (!offers(v->fd, fourcc)) {
			cap_fourcc_str(fourcc, fc);
			cap_errf(err, err_len,
				 "%s: VIDIOC_ENUM_FMT: format %s not offered",
				 cfg->device, fc);
			rc = CAP_E_FORMAT;
			goto err_close;
		}
	} else {
		for (size_t i = 0; i < sizeof(pref) / sizeof(pref[0]); i++)
			if (offers(v->fd, pref[i])) {
				fourcc = pref[i];
				break;
			}
		if (!fourcc) {
			cap_errf(err, err_len,
				 "%s: VIDIOC_ENUM_FMT: none of GREY, Y16, Y10, Y12, Y10P, YUYV, MJPEG offered",
				 cfg->device);
			rc = CAP_E_FORMAT;
			goto err_close;
		}
	}
	rc = xioctl(v->fd, VIDIOC_G_FMT, &f);
	if (rc) {
		cap_errf(err, err_len, "%s: VIDIOC_G_FMT: %s", cfg->device,
			 strerror(-rc));
		goto err_close;
	}
	if (cfg->width > 0 && cfg->height > 0) {
		f.fmt.pix.width = (uint32_t)cfg->width;
		f.fmt.pix.height = (uint32_t)cfg->height;
	}
	f.fmt.pix.pixelformat = fourcc;
	f.fmt.pix.field = V4L2_FIELD_NONE;
	f.fmt.pix.bytesperline = 0;
	rc = xioctl(v->fd, VIDIOC_S_FMT, &f);
	if (rc == -EBUSY) {
		/* Another process streams: accept its format if it is ours. */
		rc = xioctl(v->fd, VIDIOC_G_FMT, &f);
	}
	if (rc) {
		cap_errf(err, err_len, "%s: VIDIOC_S_FMT: %s", cfg->device,
			 strerror(-rc));
		goto err_close;
	}
	cap_fourcc_str(fourcc, fc);
	if (f.fmt.pix.pixelformat != fourcc ||
	    (f.fmt.pix.field != V4L2_FIELD_NONE && f.fmt.pix.field != V4L2_FIELD_ANY)) {
		char got[5];
		cap_fourcc_str(f.fmt.pix.pixelformat, got);
		cap_errf(err, err_len,
			 "%s: VIDIOC_S_FMT: asked %s progressive, driver set %s field %u",
			 cfg->device, fc, got, f.fmt.pix.field);
		rc = CAP_E_FORMAT;
		goto err_close;
	}
	if (cfg->width > 0 && cfg->height > 0 &&
	    (f.fmt.pix.width != (uint32_t)cfg->width ||
	     f.fmt.pix.height != (uint32_t)cfg->height)) {
		cap_errf(err, err_len,
			 "%s: VIDIOC_S_FMT: asked %dx%d %s, driver set %ux%u",
			 cfg->device, cfg->width, cfg->height, fc,
			 f.fmt.pix.width, f.fmt.pix.height);
		rc = CAP_E_FORMAT;
		goto err_close;
	}
	depth = fmt_depth(fourcc, &bits);
	v->fourcc = fourcc;
	v->sizeimage = f.fmt.pix.sizeimage;
	v->bytesperline = f.fmt.pix.bytesperline;
	if (!v->bytesperline) /* compressed formats, some drivers */
		v->bytesperline = f.fmt.pix.width * (depth / 8) *
				  (fourcc == V4L2_PIX_FMT_YUYV ? 2 : 1);
	if (fourcc == V4L2_PIX_FMT_YUYV && v->bytesperline < 2 * f.fmt.pix.width)
		v->bytesperline = 2 * f.fmt.pix.width;
	cam->info.width = (int)f.fmt.pix.width;
	cam->info.height = (int)f.fmt.pix.height;
	cam->info.fourcc = fourcc;
	cam->info.bit_depth = bits;
	snprintf(cam->info.name, sizeof(cam->info.name), "%s", (const char *)cap.card);
	snprintf(cam->info.driver, sizeof(cam->info.driver), "%s", (const char *)cap.driver);
	snprintf(cam->info.bus, sizeof(cam->info.bus), "%s", (const char *)cap.bus_info);

	if (fourcc != V4L2_PIX_FMT_GREY && fourcc != V4L2_PIX_FMT_Y16) {
		rc = cvw_image_new(cam->info.width, cam->info.height, depth, &v->conv);
		if (rc) {
			cap_errf(err, err_len, "%s: conversion buffer %dx%d: %s",
				 cfg->device, cam->info.width, cam->info.height,
				 cvw_strerror(rc));
			goto err_close;
		}
	}

	if (cfg->fps > 0) {
		if (xioctl(v->fd, VIDIOC_G_PARM, &parm) == 0 &&
		    (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
			parm.parm.capture.timeperframe.numerator = 1000;
			parm.parm.capture.timeperframe.denominator =
				(uint32_t)(cfg->fps * 1000 + 0.5);
			rc = xioctl(v->fd, VIDIOC_S_PARM, &parm);
			if (rc && rc != -EBUSY) {
				cap_errf(err, err_len, "%s: VIDIOC_S_PARM %.3f fps: %s",
					 cfg->device, cfg->fps, strerror(-rc));
				goto err_conv;
			}
		}
	}
	memset(&parm, 0, sizeof(parm));
	parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (xioctl(v->fd, VIDIOC_G_PARM, &parm) == 0 &&
	    parm.parm.capture.timeperframe.denominator)
		cam->info.frame_period_ns =
			(int64_t)parm.parm.capture.timeperframe.numerator *
			1000000000 / parm.parm.capture.timeperframe.denominator;

	v->have_exposure = has_ctrl(v->fd, V4L2_CID_EXPOSURE_ABSOLUTE);
	if (has_ctrl(v->fd, V4L2_CID_GAIN)) {
		v->have_gain = 1;
		v->gain_cid = V4L2_CID_GAIN;
	} else if (has_ctrl(v->fd, V4L2_CID_ANALOGUE_GAIN)) {
		v->have_gain = 1;
		v->gain_cid = V4L2_CID_ANALOGUE_GAIN;
	}
	cam->v4l2 = v;
	cam->ops = &v4l2_ops;
	snprintf(cam->err, sizeof(cam->err), "no error");
	if (cfg->exposure_us > 0 && v->have_exposure) {
		rc = v4l2_set_exposure(cam, cfg->exposure_us);
		if (rc) {
			cap_errf(err, err_len, "%s", cam->err);
			goto err_conv;
		}
	}
	if (cfg->gain > 0 && v->have_gain) {
		rc = v4l2_set_gain(cam, cfg->gain);
		if (rc) {
			cap_errf(err, err_len, "%s", cam->err);
			goto err_conv;
		}
	}
	return 0;

err_conv:
	cam->v4l2 = NULL;
	cvw_image_release(&v->conv);
err_close:
	close(v->fd);
err_free:
	free(v);
	return rc;
}

/* ---- listing ---- */

static int video_filter(const struct dirent *d)
{
	return strncmp(d->d_name, "video", 5) == 0;
}

static int video_cmp(const struct dirent **a, const struct dirent **b)
{
	return atoi((*a)->d_name + 5) - atoi((*b)->d_name + 5);
}

static void append(char *buf, size_t len, const char *s)
{
	size_t n = strlen(buf);

	if (n + 1 < len)
		snprintf(buf + n, len - n, "%s", s);
}

static void list_formats(int fd, char *buf, size_t len)
{
	struct v4l2_fmtdesc d = { .type = V4L2_BUF_TYPE_VIDEO_CAPTURE };
	char item[64], fc[5];

	buf[0] = 0;
	for (d.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &d) == 0; d.index++) {
		struct v4l2_frmsizeenum s = { .pixel_format = d.pixelformat };
		uint32_t w = 0, h = 0;
		cap_fourcc_str(d.pixelformat, fc);
		if (xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) == 0) {
			if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
				/* the largest discrete size */
				for (; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) == 0; s.index++)
					if (s.discrete.width * s.discrete.height > w * h) {
						w = s.discrete.width;
						h = s.discrete.height;
					}
			} else {
				w = s.stepwise.max_width;
				h = s.stepwise.max_height;
			}
		}
		if (w)
			snprintf(item, sizeof(item), "%s%s %ux%u", d.index ? ", " : "",
				 fc, w, h);
		else
			snprintf(item, sizeof(item), "%s%s", d.index ? ", " : "", fc);
		append(buf, len, item);
	}
}

int cap_v4l2_list(cap_device_fn fn, void *ctx)
{
	struct dirent **names;
	int n, rc = 0;

	n = scandir("/dev", &names, video_filter, video_cmp);
	if (n < 0)
		return 0;
	for (int i = 0; i < n; i++) {
		cap_device dev = { .kind = CAP_DEVICE_V4L2 };
		struct v4l2_capability cap = { 0 };
		int fd;

		snprintf(dev.path, sizeof(dev.path), "/dev/%.58s", names[i]->d_name);
		fd = open(dev.path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
		if (fd < 0) {
			snprintf(dev.formats, sizeof(dev.formats), "cannot open: %s",
				 strerror(errno));
		} else if (xioctl(fd, VIDIOC_QUERYCAP, &cap)) {
			snprintf(dev.formats, sizeof(dev.formats),
				 "VIDIOC_QUERYCAP: %s", strerror(errno));
		} else {
			uint32_t caps = cap.capabilities & V4L2_CAP_DEVICE_CAPS ?
						cap.device_caps : cap.capabilities;
			snprintf(dev.driver, sizeof(dev.driver), "%s", (const char *)cap.driver);
			snprintf(dev.name, sizeof(dev.name), "%s", (const char *)cap.card);
			snprintf(dev.bus, sizeof(dev.bus), "%s", (const char *)cap.bus_info);
			dev.usable = (caps & V4L2_CAP_VIDEO_CAPTURE) &&
				     (caps & V4L2_CAP_STREAMING);
			if (caps & V4L2_CAP_VIDEO_CAPTURE)
				list_formats(fd, dev.formats, sizeof(dev.formats));
			else
				snprintf(dev.formats, sizeof(dev.formats),
					 "not a single-planar capture node (caps 0x%08x)",
					 caps);
		}
		if (fd >= 0)
			close(fd);
		if (!rc)
			rc = fn(&dev, ctx);
	}
	for (int i = 0; i < n; i++)
		free(names[i]);
	free(names);
	return rc;
}
