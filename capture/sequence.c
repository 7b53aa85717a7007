/*
 * capture/sequence.c: one acquisition (ambient frame, projector on,
 * settle, dot frame, projector off), decided by buffer timestamps
 * against the projector's switch times.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/internal.h"

struct accum {
	uint32_t *sum;
	unsigned n;
};

static int prepare(cvw_image *img, const cvw_image *like)
{
	if (img->data && img->owned && img->width == like->width &&
	    img->height == like->height && img->depth == like->depth)
		return 0;
	cvw_image_release(img);
	return cvw_image_new(like->width, like->height, like->depth, img);
}

static void copy_image(cvw_image *dst, const cvw_image *src)
{
	size_t row = (size_t)src->width * (size_t)(src->depth / 8);

	for (int y = 0; y < src->height; y++)
		memcpy((uint8_t *)dst->data + y * dst->stride,
		       (const uint8_t *)src->data + y * src->stride, row);
}

static void accumulate(struct accum *a, const cvw_image *src)
{
	uint32_t *s = a->sum;

	for (int y = 0; y < src->height; y++) {
		const uint8_t *row = (const uint8_t *)src->data + y * src->stride;
		if (src->depth == 8)
			for (int x = 0; x < src->width; x++)
				*s++ += row[x];
		else
			for (int x = 0; x < src->width; x++)
				*s++ += ((const uint16_t *)row)[x];
	}
	a->n++;
}

static void finish(const struct accum *a, cvw_image *dst)
{
	const uint32_t *s = a->sum;

	for (int y = 0; y < dst->height; y++) {
		uint8_t *row = (uint8_t *)dst->data + y * dst->stride;
		for (int x = 0; x < dst->width; x++, s++) {
			uint32_t v = (*s + a->n / 2) / a->n;
			if (dst->depth == 8)
				row[x] = (uint8_t)v;
			else
				((uint16_t *)row)[x] = (uint16_t)v;
		}
	}
}

/*
 * Exposure interval of a frame. When the device does not tell the start
 * (an end-of-frame timestamp), it is estimated conservatively early: a
 * rolling-shutter sensor's first line began one readout (at most a
 * frame period) plus the exposure before the end of the frame.
 */
static void exposure_of(const cap_camera *cam, const cap_frame *f,
			int64_t *start, int64_t *end, int *estimated)
{
	*end = f->timestamp_ns;
	if (f->exposure_start_ns >= 0) {
		*start = f->exposure_start_ns;
		if (f->exposure_ns > 0 && *start + f->exposure_ns > *end)
			*end = *start + f->exposure_ns;
		return;
	}
	int64_t period = cam->info.frame_period_ns > 0 ?
				 cam->info.frame_period_ns : 100000000;
	*start = f->timestamp_ns - period -
		 (f->exposure_ns > 0 ? f->exposure_ns : 0);
	*estimated = 1;
}

#define FAIL(res, ...) snprintf((res)->error, sizeof((res)->error), __VA_ARGS__)

/*
 * Grabs until n frames with exposure start >= t_min are summed into acc
 * (copied into img when n == 1). Frames ending after `deadline` (>= 0)
 * or a projector forced off end it with CAP_E_MAXON.
 */
static int collect(cap_camera *cam, cap_projector *proj,
		   const cap_sequence_config *cfg, const char *what,
		   int64_t t_min, int64_t deadline, unsigned n,
		   struct accum *acc, cvw_image *img, cap_sequence_result *res,
		   int64_t *first_start, int64_t *first_ts, uint64_t *first_seq)
{
	unsigned timeout = cfg->timeout_ms > 0 ? (unsigned)cfg->timeout_ms : 1000;
	unsigned max_frames = cfg->max_frames ? cfg->max_frames : 64;
	unsigned got = 0, grabbed = 0;
	cap_frame f;
	int rc;

	while (got < n) {
		int64_t start, end;
		if (grabbed++ >= max_frames) {
			FAIL(res, "%s frame: none of %u frames exposed inside the allowed window",
			     what, max_frames);
			return CAP_E_NOFRAME;
		}
		rc = cap_camera_grab(cam, (int)timeout, &f);
		if (proj && deadline >= 0) {
			int prc = cap_projector_check(proj);
			if (prc) {
				FAIL(res, "%s frame: %s", what, cap_projector_error(proj));
				return prc;
			}
		}
		if (rc) {
			FAIL(res, "%s frame: %s", what, cap_camera_error(cam));
			return rc;
		}
		exposure_of(cam, &f, &start, &end, &res->timing.exposure_estimated);
		if (start < t_min) {
			res->timing.frames_discarded++;
			continue;
		}
		if (deadline >= 0 && end > deadline) {
			FAIL(res, "%s frame %llu: exposure ends %.1f ms after the projector's max-on deadline",
			     what, (unsigned long long)f.sequence,
			     (end - deadline) / 1e6);
			return CAP_E_MAXON;
		}
		if (got == 0) {
			*first_start = start;
			*first_ts = f.timestamp_ns;
			*first_seq = f.sequence;
			res->timing.exposure_ns = f.exposure_ns;
			res->bit_depth = f.bit_depth;
			rc = prepare(img, &f.image);
			if (rc) {
				FAIL(res, "%s frame: image %dx%d: %s", what,
				     f.image.width, f.image.height, cvw_strerror(rc));
				return rc;
			}
			if (n > 1) {
				size_t np = (size_t)f.image.width * (size_t)f.image.height;
				acc->sum = calloc(np, sizeof(*acc->sum));
				if (!acc->sum) {
					FAIL(res, "%s frame: out of memory", what);
					return -ENOMEM;
				}
				acc->n = 0;
			}
		} else if (f.image.width != img->width || f.image.height != img->height ||
			   f.image.depth != img->depth) {
			FAIL(res, "%s frame %llu: size changed to %dx%d", what,
			     (unsigned long long)f.sequence, f.image.width,
			     f.image.height);
			return CAP_E_FRAME;
		}
		if (n > 1)
			accumulate(acc, &f.image);
		else
			copy_image(img, &f.image);
		got++;
	}
	cap_camera_release(cam);
	if (n > 1)
		finish(acc, img);
	return 0;
}

int cap_sequence_run(cap_camera *cam, cap_projector *proj,
		     const cap_sequence_config *cfg, cap_sequence_result *res)
{
	static const cap_sequence_config defaults = { 0 };
	const cap_clock *clock;
	cap_sequence_timing *t = &res->timing;
	struct accum acc = { 0 };
	unsigned n;
	int64_t t_off, t_min, deadline;
	int rc;

	if (!cfg)
		cfg = &defaults;
	clock = cfg->clock ? cfg->clock : cap_clock_monotonic();
	n = cfg->n_average > 1 ? cfg->n_average : 1;
	memset(t, 0, sizeof(*t));
	res->error[0] = 0;
	t->settle_ns = (int64_t)cfg->settle_ms * 1000000;
	t->n_average = n;
	t->exposure_ns = -1;
	t->projector_on_ns = t->projector_off_ns = -1;
	t->start_ns = cap_clock_now(clock);

	if (cfg->settle_ms < 0 || cfg->off_settle_ms < 0) {
		FAIL(res, "sequence: negative settle time");
		rc = -EINVAL;
		goto out_off;
	}
	/* 1. Projector off; the ambient exposure starts after it settled
	 * dark and after this sequence began (no stale frame). */
	rc = cap_projector_set(proj, 0);
	if (rc) {
		FAIL(res, "projector off: %s", cap_projector_error(proj));
		goto out_off;
	}
	t_off = cap_projector_last_switch_ns(proj);
	t_min = t->start_ns;
	if (t_off >= 0 && t_off + (int64_t)cfg->off_settle_ms * 1000000 > t_min)
		t_min = t_off + (int64_t)cfg->off_settle_ms * 1000000;
	rc = collect(cam, NULL, cfg, "ambient", t_min, -1, n, &acc, &res->ambient,
		     res, &t->ambient_exposure_start_ns, &t->ambient_timestamp_ns,
		     &t->ambient_sequence);
	free(acc.sum);
	acc.sum = NULL;
	if (rc)
		goto out_off;

	/* 2. Projector on; the dot exposure starts after on + settle and
	 * ends before the max-on deadline. */
	rc = cap_projector_set(proj, 1);
	if (rc) {
		FAIL(res, "projector on: %s", cap_projector_error(proj));
		goto out_off;
	}
	t->projector_on_ns = cap_projector_last_switch_ns(proj);
	deadline = cap_projector_deadline_ns(proj);
	rc = collect(cam, proj, cfg, "dots", t->projector_on_ns + t->settle_ns,
		     deadline, n, &acc, &res->dots, res,
		     &t->dots_exposure_start_ns, &t->dots_timestamp_ns,
		     &t->dots_sequence);
	free(acc.sum);
	acc.sum = NULL;
	if (rc)
		goto out_off;
	/* The projector must have stayed on since the switch. */
	if (!cap_projector_get(proj) ||
	    cap_projector_last_switch_ns(proj) != t->projector_on_ns) {
		FAIL(res, "dots frame: projector did not stay on (%s)",
		     cap_projector_error(proj));
		rc = CAP_E_MAXON;
		goto out_off;
	}

out_off:
	/* 3. Off, whatever happened. */
	if (cap_projector_set(proj, 0) && !rc) {
		FAIL(res, "projector off: %s", cap_projector_error(proj));
		rc = -EIO;
	}
	if (t->projector_on_ns >= 0)
		t->projector_off_ns = cap_projector_last_switch_ns(proj);
	if (cam)
		cap_camera_release(cam);
	t->end_ns = cap_clock_now(clock);
	return rc;
}

void cap_sequence_result_free(cap_sequence_result *res)
{
	if (!res)
		return;
	cvw_image_release(&res->ambient);
	cvw_image_release(&res->dots);
}
