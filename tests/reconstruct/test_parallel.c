/*
 * tests/reconstruct: the parallel passes (rec_session_set_runner) give the
 * serial result bit for bit, on a fixture scan, with
 *   - a runner that runs the jobs one after the other in reverse order
 *     (no job may depend on another having run first);
 *   - the station's thread pool with 2, 3 and 8 threads (the seams of the
 *     threshold bands fall at different rows, through dots);
 * and a session can go back to serial. Also the runner's bad arguments,
 * a frame whose above-threshold runs crowd into one band (more than its
 * share of the run capacity: the pass runs again as one band), and an
 * ambient frame brighter than the projector frame's ambient (by 20 levels
 * of an 8-bit scan, 400 of a 16-bit one): the thresholds fall below 0, so
 * the threshold pass takes its exact compare instead of the saturated one
 * (bytes or words), and must find the same dots.
 *
 *   test_rec_parallel CALIB.yml SCAN_DIR
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib/calib.h"
#include "cv/cv.h"
#include "reconstruct/reconstruct.h"
#include "station/pool.h"
#include "tests/check.h"

/* A copy of a run's result (the session's arrays change with each run). */
struct copy {
	int ret;
	size_t n_dots, n_points;
	rec_dot *dots;
	double *points, *miss;
	int32_t *labels;
	rec_summary sum;
};

static int take(struct copy *c, int ret, const rec_result *r)
{
	c->ret = ret;
	c->n_dots = r->n_dots;
	c->n_points = r->n_points;
	c->sum = r->summary;
	c->dots = malloc((r->n_dots + 1) * sizeof(*c->dots));
	c->points = malloc((3 * r->n_points + 1) * sizeof(*c->points));
	c->miss = malloc((r->n_points + 1) * sizeof(*c->miss));
	c->labels = malloc((2 * r->n_points + 1) * sizeof(*c->labels));
	if (!c->dots || !c->points || !c->miss || !c->labels)
		return -1;
	memcpy(c->dots, r->dots, r->n_dots * sizeof(*c->dots));
	memcpy(c->points, r->points, 3 * r->n_points * sizeof(*c->points));
	memcpy(c->miss, r->miss, r->n_points * sizeof(*c->miss));
	memcpy(c->labels, r->labels, 2 * r->n_points * sizeof(*c->labels));
	return 0;
}

static void drop(struct copy *c)
{
	free(c->dots);
	free(c->points);
	free(c->miss);
	free(c->labels);
}

/* Field by field (the structs' padding is not compared). */
static int same(const struct copy *a, const struct copy *b, const char *what)
{
	size_t i;

	CHECK(a->ret == b->ret, "%s: returned %d, serially %d", what, b->ret, a->ret);
	CHECK(a->n_dots == b->n_dots, "%s: %zu dots, serially %zu", what,
	      b->n_dots, a->n_dots);
	CHECK(a->n_points == b->n_points, "%s: %zu points, serially %zu", what,
	      b->n_points, a->n_points);
	for (i = 0; i < a->n_dots; i++) {
		const rec_dot *p = &a->dots[i], *q = &b->dots[i];

		CHECK(p->u == q->u && p->v == q->v && p->area == q->area &&
			      p->peak == q->peak && p->flux == q->flux &&
			      p->sigma == q->sigma && p->row == q->row &&
			      p->col == q->col && p->point == q->point &&
			      p->status == q->status && p->marker == q->marker,
		      "%s: dot %zu differs: (%.6f, %.6f) label (%d, %d) status %d, serially (%.6f, %.6f) (%d, %d) %d",
		      what, i, q->u, q->v, (int)q->row, (int)q->col, (int)q->status,
		      p->u, p->v, (int)p->row, (int)p->col, (int)p->status);
	}
	CHECK(!memcmp(a->points, b->points, 3 * a->n_points * sizeof(*a->points)),
	      "%s: points differ", what);
	CHECK(!memcmp(a->miss, b->miss, a->n_points * sizeof(*a->miss)),
	      "%s: misses differ", what);
	CHECK(!memcmp(a->labels, b->labels, 2 * a->n_points * sizeof(*a->labels)),
	      "%s: labels differ", what);
	CHECK(a->sum.n_blobs == b->sum.n_blobs && a->sum.n_dots == b->sum.n_dots &&
		      a->sum.n_rej_small == b->sum.n_rej_small &&
		      a->sum.n_rej_large == b->sum.n_rej_large &&
		      a->sum.n_rej_shape == b->sum.n_rej_shape &&
		      a->sum.n_rej_faint == b->sum.n_rej_faint &&
		      a->sum.n_rej_touching == b->sum.n_rej_touching &&
		      a->sum.noise == b->sum.noise &&
		      a->sum.dot_sigma == b->sum.dot_sigma &&
		      a->sum.n_labelled == b->sum.n_labelled &&
		      a->sum.miss_rms_mm == b->sum.miss_rms_mm,
	      "%s: summaries differ", what);
	printf("%s: the serial result (%zu dots, %zu points)\n", what, b->n_dots,
	       b->n_points);
	return 0;
}

static void reverse_run(void *ctx, rec_job_fn job, void *arg, unsigned n)
{
	(void)ctx;
	while (n--)
		job(arg, n);
}

/*
 * 1920 x 1200 with 36,000 isolated bright pixels in its top 150 rows: a
 * session with room for 1,000 dots has 72,000 runs in all, a band of 8 a
 * quarter of that. Detection must count the same blobs as serially.
 */
/*
 * The scan with its ambient frame made brighter by an offset: the same dots
 * (a constant offset of the difference cancels in the background), to
 * within the rounding of the interpolated background.
 */
static int brighter_ambient(rec_session *s, const cvw_image *dots,
			    const cvw_image *amb, const struct copy *ref)
{
	cvw_image a2 = { 0 };
	rec_result r;
	char err[512] = "";
	size_t i, n_sat = 0, n_far = 0;
	double worst = 0;
	int x, y, ret;

	/* 20 levels of an 8-bit frame, 400 of a 16-bit one: far more than the noise */
	const unsigned off = amb->depth == 8 ? 20 : 400, top = amb->depth == 8 ? 255 : 65535;

	CHECK(!cvw_image_new(amb->width, amb->height, amb->depth, &a2), "out of memory");
	for (y = 0; y < amb->height; y++) {
		const uint8_t *src = (const uint8_t *)amb->data + (size_t)y * amb->stride;
		uint8_t *dst = (uint8_t *)a2.data + (size_t)y * a2.stride;

		for (x = 0; x < amb->width; x++) {
			unsigned v = amb->depth == 8 ? src[x] : ((const uint16_t *)src)[x];

			n_sat += v > top - off;
			v = v > top - off ? top : v + off;
			if (amb->depth == 8)
				dst[x] = (uint8_t)v;
			else
				((uint16_t *)dst)[x] = (uint16_t)v;
		}
	}
	CHECK(n_sat == 0, "%zu ambient pixels above %u: the offset would clip", n_sat, top - off);
	ret = rec_detect(s, dots, &a2, &r, err, sizeof(err));
	CHECK(!ret, "brighter ambient: %s", err);
	CHECK(r.n_dots == ref->n_dots, "brighter ambient: %zu dots, %zu with the real one",
	      r.n_dots, ref->n_dots);
	for (i = 0; i < r.n_dots; i++) {
		double du = r.dots[i].u - ref->dots[i].u, dv = r.dots[i].v - ref->dots[i].v;
		double e = du * du + dv * dv;

		worst = e > worst ? e : worst;
		n_far += e > 1e-4;
	}
	CHECK(n_far == 0, "brighter ambient: %zu dots moved by more than 0.01 px (worst %.4f px)",
	      n_far, sqrt(worst));
	printf("brighter ambient: %zu dots, the same within %.2g px\n", r.n_dots, sqrt(worst));
	cvw_image_release(&a2);
	return 0;
}

static int crowded_band(void)
{
	cvw_image img = { 0 };
	rec_session *a = NULL, *b = NULL;
	rec_runner rr = { reverse_run, NULL, 2 };
	rec_result ra, rb;
	char err[512] = "";
	int x, y, ret_a, ret_b;

	CHECK(!cvw_image_new(1920, 1200, 8, &img), "image");
	for (y = 0; y < 150; y += 2)
		for (x = 0; x < 1920; x += 4)
			((unsigned char *)img.data)[(size_t)y * img.stride + x] = 200;
	CHECK(!rec_session_new(NULL, 1920, 1200, 1000, NULL, &a, err, sizeof(err)),
	      "%s", err);
	CHECK(!rec_session_new(NULL, 1920, 1200, 1000, NULL, &b, err, sizeof(err)),
	      "%s", err);
	CHECK(!rec_session_set_runner(b, &rr), "set_runner");
	ret_a = rec_detect(a, &img, NULL, &ra, err, sizeof(err));
	ret_b = rec_detect(b, &img, NULL, &rb, err, sizeof(err));
	CHECK(ret_a == 0 && ret_b == 0, "detection: %d serially, %d in bands: %s",
	      ret_a, ret_b, err);
	CHECK(ra.summary.n_blobs == 36000 && rb.summary.n_blobs == 36000 &&
		      ra.summary.n_rej_small == rb.summary.n_rej_small &&
		      ra.n_dots == rb.n_dots,
	      "blobs %zu serially, %zu in bands (36000 expected); dots %zu, %zu",
	      ra.summary.n_blobs, rb.summary.n_blobs, ra.n_dots, rb.n_dots);
	printf("crowded band: %zu blobs in bands as serially\n", rb.summary.n_blobs);
	rec_session_free(a);
	rec_session_free(b);
	cvw_image_release(&img);
	return 0;
}

int main(int argc, char **argv)
{
	static const unsigned pools[] = { 2, 3, 8 };
	char err[512] = "", path[4096];
	calib_station st;
	cvw_image dots = { 0 }, amb = { 0 };
	rec_session *s = NULL;
	rec_result r;
	struct copy serial, other;
	rec_runner rr;
	size_t k;
	int ret;

	if (argc != 3) {
		fprintf(stderr, "usage: test_rec_parallel CALIB.yml SCAN_DIR\n");
		return 2;
	}
	if (crowded_band())
		return 1;
	CHECK(!calib_station_load(argv[1], &st, err, sizeof(err)), "%s", err);
	snprintf(path, sizeof(path), "%s/dots.png", argv[2]);
	CHECK(!cvw_image_read(path, &dots, err, sizeof(err)), "%s", err);
	snprintf(path, sizeof(path), "%s/ambient.png", argv[2]);
	CHECK(!cvw_image_read(path, &amb, err, sizeof(err)), "%s", err);
	CHECK(!rec_session_new(&st, dots.width, dots.height, 20000, NULL, &s, err,
			       sizeof(err)),
	      "%s", err);

	/* bad runners are refused and leave the session serial */
	memset(&rr, 0, sizeof(rr));
	rr.n_workers = 2;
	CHECK(rec_session_set_runner(s, &rr) == -EINVAL, "no run function accepted");
	rr.run = reverse_run;
	rr.n_workers = 0;
	CHECK(rec_session_set_runner(s, &rr) == -EINVAL, "0 workers accepted");
	rr.n_workers = 9;
	CHECK(rec_session_set_runner(s, &rr) == -EINVAL, "9 workers accepted");

	ret = rec_session_run(s, &dots, &amb, &r, err, sizeof(err));
	CHECK(!ret && r.n_points > 1000, "serial run: %d %s, %zu points", ret, err,
	      r.n_points);
	CHECK(!take(&serial, ret, &r), "out of memory");
	if (brighter_ambient(s, &dots, &amb, &serial))
		return 1;

	for (rr.n_workers = 2; rr.n_workers <= 8; rr.n_workers += 6) {
		char what[64];

		CHECK(!rec_session_set_runner(s, &rr), "set_runner");
		ret = rec_session_run(s, &dots, &amb, &r, err, sizeof(err));
		snprintf(what, sizeof(what), "%u workers, jobs in reverse order", rr.n_workers);
		CHECK(!take(&other, ret, &r), "out of memory");
		if (same(&serial, &other, what))
			return 1;
		drop(&other);
	}
	for (k = 0; k < sizeof(pools) / sizeof(pools[0]); k++) {
		st_pool *p;
		char what[64];
		int rep;

		CHECK(!st_pool_new(pools[k], &p), "pool of %u", pools[k]);
		CHECK(st_pool_size(p) == pools[k], "pool size %u", st_pool_size(p));
		rr = st_pool_runner(p);
		CHECK(!rec_session_set_runner(s, &rr), "set_runner");
		for (rep = 0; rep < 3; rep++) {
			ret = rec_session_run(s, &dots, &amb, &r, err, sizeof(err));
			snprintf(what, sizeof(what), "pool of %u threads, run %d",
				 pools[k], rep + 1);
			CHECK(!take(&other, ret, &r), "out of memory");
			if (same(&serial, &other, what))
				return 1;
			drop(&other);
		}
		/* detection alone too */
		CHECK(!rec_detect(s, &dots, &amb, &r, err, sizeof(err)), "%s", err);
		CHECK(r.n_dots == serial.n_dots, "detection: %zu dots, %zu in the run",
		      r.n_dots, serial.n_dots);
		st_pool_free(p);
	}
	/* back to serial */
	CHECK(!rec_session_set_runner(s, NULL), "set_runner(NULL)");
	ret = rec_session_run(s, &dots, &amb, &r, err, sizeof(err));
	CHECK(!take(&other, ret, &r), "out of memory");
	if (same(&serial, &other, "serial again"))
		return 1;
	drop(&other);
	drop(&serial);
	rec_session_free(s);
	calib_station_free(&st);
	cvw_image_release(&dots);
	cvw_image_release(&amb);
	return 0;
}
