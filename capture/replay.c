/*
 * capture/replay.c: a camera that replays a recorded capture directory
 * (ambient.png, dots.png). Frames are exposed back to back at the
 * configured rate from the time of cap_camera_start, in the injected
 * clock; what a frame shows is decided by the projector's recorded state
 * during its exposure: ambient when off throughout, dots when on
 * throughout, and the time-weighted mix when it switched during the
 * exposure (as a real sensor integrates it). The driver's queue is
 * modelled too: completed frames fill free buffers in order, and when
 * none is free they are dropped, so a late grab returns a stale frame
 * first, exactly as V4L2 does.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/internal.h"

#define QMAX 16

struct cap_replay {
	char dir[192];
	cvw_image ambient, dots, out;
	const cap_clock *clock;
	cap_projector *proj;
	int64_t period, exposure, t0;
	uint64_t next_sim;   /* next frame the simulated driver completes */
	uint64_t queue[QMAX];
	unsigned q_head, q_len;
	unsigned n_bufs;
	int held;
	uint64_t n_grabs;
	cap_replay_fault fault;
	int eof_only;
	int gone;
};

static int64_t frame_end(const struct cap_replay *r, uint64_t i)
{
	return r->t0 + (int64_t)i * r->period + r->exposure;
}

static void advance(struct cap_replay *r, int64_t now)
{
	int64_t done;
	unsigned free_slots;

	if (frame_end(r, r->next_sim) > now)
		return;
	/* Frames next_sim .. done-1 have completed since the last look: the
	 * free buffers take the oldest of them, the rest are dropped. */
	done = (now - r->t0 - r->exposure) / r->period + 1;
	free_slots = r->n_bufs - (unsigned)r->held - r->q_len;
	for (uint64_t i = r->next_sim; i < (uint64_t)done && free_slots; i++, free_slots--) {
		r->queue[(r->q_head + r->q_len) % QMAX] = i;
		r->q_len++;
	}
	r->next_sim = (uint64_t)done;
}

static void render(struct cap_replay *r, uint64_t i)
{
	int64_t start = r->t0 + (int64_t)i * r->period;
	double f = r->proj ? cap_projector_on_fraction(r->proj, start,
						       start + r->exposure) : 0;
	const cvw_image *a = &r->ambient, *d = &r->dots;
	cvw_image *o = &r->out;

	for (int y = 0; y < o->height; y++) {
		if (f <= 0 || f >= 1) {
			const cvw_image *s = f >= 1 ? d : a;
			memcpy((uint8_t *)o->data + y * o->stride,
			       (uint8_t *)s->data + y * s->stride,
			       (size_t)o->width * (size_t)(o->depth / 8));
			continue;
		}
		if (o->depth == 8) {
			const uint8_t *pa = (const uint8_t *)a->data + y * a->stride;
			const uint8_t *pd = (const uint8_t *)d->data + y * d->stride;
			uint8_t *po = (uint8_t *)o->data + y * o->stride;
			for (int x = 0; x < o->width; x++)
				po[x] = (uint8_t)(pa[x] + f * (pd[x] - pa[x]) + 0.5);
		} else {
			const uint16_t *pa = (const uint16_t *)((const uint8_t *)a->data + y * a->stride);
			const uint16_t *pd = (const uint16_t *)((const uint8_t *)d->data + y * d->stride);
			uint16_t *po = (uint16_t *)((uint8_t *)o->data + y * o->stride);
			for (int x = 0; x < o->width; x++)
				po[x] = (uint16_t)(pa[x] + f * (pd[x] - pa[x]) + 0.5);
		}
	}
}

static int replay_start(cap_camera *cam)
{
	struct cap_replay *r = cam->replay;

	if (r->gone) {
		snprintf(cam->err, sizeof(cam->err), "replay %.96s: device gone", r->dir);
		return -ENODEV;
	}
	r->t0 = cap_clock_now(r->clock);
	r->next_sim = 0;
	r->q_head = r->q_len = 0;
	r->held = 0;
	return 0;
}

static int replay_stop(cap_camera *cam)
{
	struct cap_replay *r = cam->replay;

	r->q_len = 0;
	r->held = 0;
	return 0;
}

static void replay_release(cap_camera *cam)
{
	cam->replay->held = 0;
}

static int replay_grab(cap_camera *cam, int timeout_ms, cap_frame *fr)
{
	struct cap_replay *r = cam->replay;
	int64_t now = cap_clock_now(r->clock);
	int64_t deadline = timeout_ms < 0 ? INT64_MAX : now + (int64_t)timeout_ms * 1000000;
	int fault = 0;
	uint64_t i;

	r->held = 0;
	if (r->fault.error && r->n_grabs == r->fault.at_grab)
		fault = r->fault.error;
	r->n_grabs++;
	if (fault == -ENODEV)
		r->gone = 1;
	if (r->gone) {
		snprintf(cam->err, sizeof(cam->err),
			 "replay %.96s: device gone (ENODEV, injected)", r->dir);
		return -ENODEV;
	}
	if (fault == -ETIMEDOUT) {
		if (deadline != INT64_MAX)
			cap_clock_sleep_until(r->clock, deadline);
		snprintf(cam->err, sizeof(cam->err),
			 "replay %.96s: no frame within %d ms (timeout, injected)",
			 r->dir, timeout_ms);
		return -ETIMEDOUT;
	}
	for (;;) {
		advance(r, cap_clock_now(r->clock));
		if (r->q_len)
			break;
		int64_t t = frame_end(r, r->next_sim);
		if (t > deadline) {
			cap_clock_sleep_until(r->clock, deadline);
			snprintf(cam->err, sizeof(cam->err),
				 "replay %.96s: no frame within %d ms", r->dir,
				 timeout_ms);
			return -ETIMEDOUT;
		}
		cap_clock_sleep_until(r->clock, t);
	}
	i = r->queue[r->q_head];
	r->q_head = (r->q_head + 1) % QMAX;
	r->q_len--;
	if (fault) {
		snprintf(cam->err, sizeof(cam->err),
			 "replay %.96s: frame %llu failed (%s, injected)", r->dir,
			 (unsigned long long)i, cap_strerror(fault));
		return fault;
	}
	render(r, i);
	r->held = 1;
	fr->image = r->out;
	fr->image.owned = 0;
	fr->bit_depth = cam->info.bit_depth;
	fr->fourcc = cam->info.fourcc;
	fr->sequence = i;
	fr->exposure_start_ns = r->eof_only ? -1 : r->t0 + (int64_t)i * r->period;
	fr->exposure_ns = r->exposure;
	fr->timestamp_ns = frame_end(r, i);
	return 0;
}

static int replay_set_exposure(cap_camera *cam, int64_t us)
{
	struct cap_replay *r = cam->replay;

	if (us * 1000 > r->period) {
		snprintf(cam->err, sizeof(cam->err),
			 "replay %.96s: exposure %lld us longer than the frame period %lld us",
			 r->dir, (long long)us, (long long)(r->period / 1000));
		return -EINVAL;
	}
	if (cam->streaming) {
		snprintf(cam->err, sizeof(cam->err),
			 "replay %.96s: exposure can only change while stopped", r->dir);
		return -EBUSY;
	}
	r->exposure = us * 1000;
	cam->info.exposure_us = us;
	return 0;
}

static int replay_set_gain(cap_camera *cam, double gain)
{
	(void)gain;
	snprintf(cam->err, sizeof(cam->err), "replay %.96s: no gain control",
		 cam->replay->dir);
	return -ENOTSUP;
}

static int replay_fd(const cap_camera *cam)
{
	(void)cam;
	return -1;
}

static void replay_close(cap_camera *cam)
{
	struct cap_replay *r = cam->replay;

	if (!r)
		return;
	cvw_image_release(&r->ambient);
	cvw_image_release(&r->dots);
	cvw_image_release(&r->out);
	free(r);
	cam->replay = NULL;
}

static const struct cap_camera_ops replay_ops = {
	.start = replay_start,
	.stop = replay_stop,
	.grab = replay_grab,
	.release = replay_release,
	.set_exposure = replay_set_exposure,
	.set_gain = replay_set_gain,
	.fd = replay_fd,
	.close = replay_close,
};

int cap_replay_open(cap_camera *cam, const cap_camera_config *cfg, char *err,
		    size_t err_len)
{
	struct cap_replay *r;
	char path[512], why[256];
	double fps = cfg->fps > 0 ? cfg->fps : 30;
	int rc;

	if (!cfg->device || !*cfg->device) {
		cap_errf(err, err_len, "replay: no directory given");
		return -EINVAL;
	}
	if (fps > 1000) {
		cap_errf(err, err_len, "replay %.96s: fps %.1f not in (0, 1000]",
			 cfg->device, fps);
		return -EINVAL;
	}
	r = calloc(1, sizeof(*r));
	if (!r) {
		cap_errf(err, err_len, "replay %.96s: out of memory", cfg->device);
		return -ENOMEM;
	}
	snprintf(r->dir, sizeof(r->dir), "%s", cfg->device);
	r->clock = cfg->clock ? cfg->clock : cap_clock_monotonic();
	r->proj = cfg->projector;
	r->fault = cfg->fault;
	r->eof_only = cfg->replay_eof_only;
	r->n_bufs = cfg->n_buffers ? cfg->n_buffers : 4;
	r->period = (int64_t)(1e9 / fps + 0.5);
	r->exposure = cfg->exposure_us > 0 ? cfg->exposure_us * 1000 : r->period / 2;
	if (r->exposure > r->period) {
		cap_errf(err, err_len,
			 "replay %.96s: exposure %lld us longer than the frame period %lld us",
			 cfg->device, (long long)cfg->exposure_us,
			 (long long)(r->period / 1000));
		rc = -EINVAL;
		goto err_free;
	}
	snprintf(path, sizeof(path), "%s/ambient.png", cfg->device);
	rc = cvw_image_read(path, &r->ambient, why, sizeof(why));
	if (rc) {
		cap_errf(err, err_len, "replay %.96s: %s", cfg->device, why);
		goto err_free;
	}
	snprintf(path, sizeof(path), "%s/dots.png", cfg->device);
	rc = cvw_image_read(path, &r->dots, why, sizeof(why));
	if (rc) {
		cap_errf(err, err_len, "replay %.96s: %s", cfg->device, why);
		goto err_images;
	}
	if (r->ambient.width != r->dots.width ||
	    r->ambient.height != r->dots.height ||
	    r->ambient.depth != r->dots.depth) {
		cap_errf(err, err_len,
			 "replay %.96s: ambient.png is %dx%d/%d bit, dots.png %dx%d/%d bit",
			 cfg->device, r->ambient.width, r->ambient.height,
			 r->ambient.depth, r->dots.width, r->dots.height,
			 r->dots.depth);
		rc = CAP_E_REPLAY;
		goto err_images;
	}
	if (cfg->width > 0 && cfg->height > 0 &&
	    (cfg->width != r->ambient.width || cfg->height != r->ambient.height)) {
		cap_errf(err, err_len, "replay %.96s: frames are %dx%d, %dx%d asked",
			 cfg->device, r->ambient.width, r->ambient.height,
			 cfg->width, cfg->height);
		rc = CAP_E_FORMAT;
		goto err_images;
	}
	rc = cvw_image_new(r->ambient.width, r->ambient.height, r->ambient.depth,
			   &r->out);
	if (rc) {
		cap_errf(err, err_len, "replay %.96s: %s", cfg->device, cvw_strerror(rc));
		goto err_images;
	}
	cam->replay = r;
	cam->ops = &replay_ops;
	snprintf(cam->info.name, sizeof(cam->info.name), "%s", cfg->device);
	snprintf(cam->info.driver, sizeof(cam->info.driver), "replay");
	snprintf(cam->info.bus, sizeof(cam->info.bus), "replay");
	cam->info.width = r->ambient.width;
	cam->info.height = r->ambient.height;
	cam->info.bit_depth = r->ambient.depth;
	/* V4L2 fourcc codes of the equivalent formats. */
	cam->info.fourcc = r->ambient.depth == 8 ? 0x59455247u /* GREY */ :
						   0x20363159u /* Y16 */;
	cam->info.frame_period_ns = r->period;
	cam->info.exposure_us = r->exposure / 1000;
	snprintf(cam->err, sizeof(cam->err), "no error");
	return 0;

err_images:
	cvw_image_release(&r->ambient);
	cvw_image_release(&r->dots);
err_free:
	free(r);
	return rc;
}
