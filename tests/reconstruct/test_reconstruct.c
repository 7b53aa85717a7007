/*
 * tests/reconstruct: detection on synthetic frames with known centres,
 * triangulation, bad input; and (test_scans.c) the simulator's fixtures
 * against their ground truth.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconstruct/internal.h"
#include "reconstruct/reconstruct.h"
#include "tests/check.h"
#include "tests/reconstruct/scene.h"
#include "tests/reconstruct/synth.h"

int test_scan_main(int argc, char **argv);
int test_meta_calib_main(int argc, char **argv);

/* Matches detections to the truth (nearest within 2 px). */
static int score(const synth_dot *truth, size_t n_truth, const rec_result *res,
		 size_t *found, size_t *falsed, double *rms, int *marker_ok,
		 size_t marker_idx)
{
	char *used = calloc(res->n_dots + 1, 1);
	double se = 0;
	size_t i, j;

	*found = 0;
	*marker_ok = 0;
	for (i = 0; i < n_truth; i++) {
		double best = 4.0;
		size_t bj = (size_t)-1;

		for (j = 0; j < res->n_dots; j++) {
			double du = res->dots[j].u - truth[i].u;
			double dv = res->dots[j].v - truth[i].v;

			if (du * du + dv * dv < best) {
				best = du * du + dv * dv;
				bj = j;
			}
		}
		if (bj != (size_t)-1) {
			(*found)++;
			used[bj] = 1;
			se += best;
			if (i == marker_idx && res->dots[bj].marker)
				*marker_ok = 1;
		}
	}
	*falsed = 0;
	for (j = 0; j < res->n_dots; j++)
		*falsed += !used[j];
	*rms = *found ? sqrt(se / *found) : 1e9;
	free(used);
	return 0;
}

static int synthetic(int depth, int with_ambient, double noise, double flux)
{
	synth_opts o = { 1024, 768, depth, noise, 30, 0.02, 0.03, 7 };
	synth_dot *truth = calloc(4000, sizeof(*truth));
	cvw_image amb, frame;
	rec_session *s = NULL;
	rec_result res;
	char err[256] = "";
	size_t n, found, falsed, n_markers = 0, i;
	double rms, crb;
	int ret, marker_ok;

	if (depth == 16) {
		o.ramp0 *= 16;
		o.ramp_x *= 16;
		o.ramp_y *= 16;
	}
	n = synth_lattice(44, 60, 20, 20, 16.3, flux, 1.3, 20, 30, 3, truth, 4000);
	CHECK(!synth_render(&o, truth, n, &amb, &frame), "render");
	ret = rec_session_new(NULL, 1024, 768, 8192, NULL, &s, err, sizeof(err));
	CHECK(ret == 0, "session: %s", err);
	ret = rec_detect(s, &frame, with_ambient ? &amb : NULL, &res, err, sizeof(err));
	CHECK(ret == 0, "detect: %s (%s)", rec_strerror(ret), err);
	score(truth, n, &res, &found, &falsed, &rms, &marker_ok, 20 * 60 + 30);
	/*
	 * The Cramer-Rao bound of a Gaussian dot's centre on a noisy
	 * background: var = 8 pi sigma^4 noise^2 / flux^2 per axis (the noise
	 * of the difference: both frames' read noise and quantisation).
	 */
	{
		double nd2 = 2 * (noise * noise + 1.0 / 12), v = 0;

		for (i = 0; i < n; i++)
			v += 2 * 8 * M_PI * pow(truth[i].sigma, 4) *
			     (with_ambient ? nd2 : nd2 / 2) /
			     (truth[i].flux * truth[i].flux);
		crb = sqrt(v / n);
	}
	for (i = 0; i < res.n_dots; i++)
		n_markers += res.dots[i].marker;
	printf("%d-bit%s noise %.1f: %zu/%zu found, %zu false, centroid RMS %.4f px (Cramer-Rao bound %.4f px), marker %s, noise est %.2f, sigma %.2f px\n",
	       depth, with_ambient ? "" : " (no ambient)", noise, found, n, falsed,
	       rms, crb, marker_ok ? "found" : "MISSING", res.summary.noise,
	       res.summary.dot_sigma);
	CHECK(found >= n * 0.995, "found %zu of %zu", found, n);
	CHECK(falsed == 0, "%zu false dots", falsed);
	CHECK(rms <= 0.05, "centroid RMS %.4f px", rms);
	CHECK(rms <= 1.25 * crb, "centroid RMS %.4f px, bound %.4f px", rms, crb);
	CHECK(marker_ok && n_markers == 1, "marker: ok %d, %zu flagged", marker_ok,
	      n_markers);
	/* the session is reusable: a second run gives the same answer */
	{
		size_t n1 = res.n_dots;
		double u0 = res.dots[0].u;

		ret = rec_detect(s, &frame, with_ambient ? &amb : NULL, &res, err,
				 sizeof(err));
		CHECK(ret == 0 && res.n_dots == n1 && res.dots[0].u == u0,
		      "second run differs");
	}
	rec_session_free(s);
	cvw_image_release(&amb);
	cvw_image_release(&frame);
	free(truth);
	return 0;
}

static int empty_frame(void)
{
	synth_opts o = { 640, 480, 8, 2.0, 40, 0, 0, 9 };
	cvw_image amb, frame;
	rec_session *s = NULL;
	rec_result res;
	char err[256] = "";
	int ret;

	CHECK(!synth_render(&o, NULL, 0, &amb, &frame), "render");
	CHECK(!rec_session_new(NULL, 640, 480, 1000, NULL, &s, err, sizeof(err)),
	      "session: %s", err);
	ret = rec_detect(s, &frame, &amb, &res, err, sizeof(err));
	CHECK(ret == 0, "detect: %s", err);
	printf("noise-only frame: %zu dots, %zu blobs above threshold\n",
	       res.n_dots, res.summary.n_blobs);
	CHECK(res.n_dots == 0, "%zu false dots on a frame without dots", res.n_dots);
	CHECK(!res.summary.marker_found, "marker on an empty frame");
	ret = rec_session_run(s, &frame, &amb, &res, err, sizeof(err));
	CHECK(ret == REC_E_CALIB, "run without calibration: %d", ret);
	rec_session_free(s);
	cvw_image_release(&amb);
	cvw_image_release(&frame);
	return 0;
}

static int bad_input(void)
{
	cvw_image a, b, c;
	rec_session *s = NULL;
	rec_result res;
	char err[256] = "";
	int ret;

	CHECK(!cvw_image_new(640, 480, 8, &a), "new");
	CHECK(!cvw_image_new(320, 240, 8, &b), "new");
	CHECK(!cvw_image_new(640, 480, 16, &c), "new");
	CHECK(!rec_session_new(NULL, 640, 480, 1000, NULL, &s, err, sizeof(err)),
	      "session");
	ret = rec_detect(s, &b, NULL, &res, err, sizeof(err));
	printf("wrong size: %s: %s\n", rec_strerror(ret), err);
	CHECK(ret == REC_E_SIZE && strstr(err, "320x240"), "size: %d %s", ret, err);
	ret = rec_detect(s, &a, &c, &res, err, sizeof(err));
	printf("mixed depth: %s: %s\n", rec_strerror(ret), err);
	CHECK(ret == REC_E_DEPTH, "depth: %d", ret);
	ret = rec_detect(s, &a, &b, &res, err, sizeof(err));
	CHECK(ret == REC_E_SIZE, "ambient size: %d", ret);
	a.depth = 12;
	ret = rec_detect(s, &a, NULL, &res, err, sizeof(err));
	CHECK(ret == REC_E_DEPTH, "12-bit container: %d", ret);
	a.depth = 8;
	rec_session_free(s);
	rec_session_free(NULL);
	ret = rec_session_new(NULL, 0, 480, 1000, NULL, &s, err, sizeof(err));
	CHECK(ret == -EINVAL && !s, "zero width accepted");
	{
		rec_opts o;

		rec_opts_default(&o);
		o.depth_max = o.depth_min - 1;
		ret = rec_session_new(NULL, 640, 480, 10, &o, &s, err, sizeof(err));
		CHECK(ret == -EINVAL && !s, "bad options accepted");
	}
	/* a frame full of structure overflows the run capacity cleanly */
	{
		int x, y;

		for (y = 0; y < 480; y++)
			for (x = 0; x < 640; x++)
				((unsigned char *)a.data)[y * a.stride + x] =
					(unsigned char)(((x ^ y) & 1) ? 200 : 0);
		CHECK(!rec_session_new(NULL, 640, 480, 10, NULL, &s, err, sizeof(err)),
		      "session");
		ret = rec_detect(s, &a, NULL, &res, err, sizeof(err));
		printf("checkerboard: %s: %s (%zu dots)\n", ret ? rec_strerror(ret) : "ok",
		       err, res.n_dots);
		CHECK(ret == 0 || ret == REC_E_CAPACITY, "checkerboard: %d", ret);
		rec_session_free(s);
	}
	cvw_image_release(&a);
	cvw_image_release(&b);
	cvw_image_release(&c);
	return 0;
}

static int midpoint(void)
{
	/* two rays through (10, 20, -1000), offset by 0.5 mm apart */
	double o1[3] = { 0, 0, 0 }, p[3] = { 10, 20, -1000 }, d1[3], d2[3];
	double o2[3] = { 300, 0, 0 }, x[3], n1 = 0, n2 = 0, miss;
	int k;

	for (k = 0; k < 3; k++) {
		d1[k] = p[k] - o1[k];
		n1 += d1[k] * d1[k];
	}
	/* the second ray passes 0.5 mm above p along z-perpendicular y */
	for (k = 0; k < 3; k++)
		d2[k] = p[k] + (k == 1 ? 0.5 : 0) - o2[k];
	for (k = 0; k < 3; k++)
		n2 += d2[k] * d2[k];
	for (k = 0; k < 3; k++) {
		d1[k] /= sqrt(n1);
		d2[k] /= sqrt(n2);
	}
	miss = rec_rays_midpoint(o1, d1, o2, d2, x);
	printf("miss %.4f mm, midpoint %.3f %.3f %.3f\n", miss, x[0], x[1], x[2]);
	CHECK(fabs(miss - 0.5) < 0.01, "miss %.4f", miss);
	CHECK(fabs(x[0] - 10) < 0.05 && fabs(x[1] - 20.25) < 0.05 &&
	      fabs(x[2] + 1000) < 0.1, "midpoint");
	CHECK(rec_rays_midpoint(o1, d1, o1, d1, x) < 0, "parallel rays");
	CHECK(!strcmp(rec_status_str(REC_DOT_POINT), "point on the subject") &&
	      strcmp(rec_strerror(REC_E_NOMARKER), "") != 0, "strings");
	return 0;
}

/*
 * Touching dots: pairs 3.5 px apart among isolated dots. By default each
 * pair is rejected (neither centre is sure); with split_touching both
 * dots of a pair are found, fitted jointly.
 */
static int touching(void)
{
	synth_opts o = { 640, 480, 8, 1.5, 20, 0, 0, 5 };
	synth_dot dots[64];
	cvw_image amb, frame;
	rec_session *s = NULL;
	rec_opts opts;
	rec_result res;
	char err[256] = "";
	size_t n = 0, i, j, found, n_pairs = 0;
	double se = 0;
	int k;

	for (k = 0; k < 24; k++) {
		double u = 40 + (k % 6) * 95 + 0.37 * k, v = 50 + (k / 6) * 100 + 0.21 * k;

		dots[n++] = (synth_dot){ u, v, 1500, 1.1 };
		if (k % 2) {
			dots[n++] = (synth_dot){ u + 3.5, v + 0.8, 1200, 1.1 };
			n_pairs++;
		}
	}
	CHECK(!synth_render(&o, dots, n, &amb, &frame), "render");
	rec_opts_default(&opts);
	CHECK(!rec_session_new(NULL, 640, 480, 1000, &opts, &s, err, sizeof(err)), "session");
	CHECK(!rec_detect(s, &frame, &amb, &res, err, sizeof(err)), "detect: %s", err);
	printf("default: %zu dots, %zu touching blobs rejected\n", res.n_dots,
	       res.summary.n_rej_touching);
	CHECK(res.summary.n_rej_touching == n_pairs && res.n_dots == n - 2 * n_pairs,
	      "pairs not rejected: %zu dots, %zu touching", res.n_dots,
	      res.summary.n_rej_touching);
	rec_session_free(s);
	opts.split_touching = 1;
	CHECK(!rec_session_new(NULL, 640, 480, 1000, &opts, &s, err, sizeof(err)), "session");
	CHECK(!rec_detect(s, &frame, &amb, &res, err, sizeof(err)), "detect: %s", err);
	for (i = 0, found = 0; i < n; i++) {
		double best = 0.25;

		for (j = 0; j < res.n_dots; j++) {
			double du = res.dots[j].u - dots[i].u, dv = res.dots[j].v - dots[i].v;

			if (du * du + dv * dv < best)
				best = du * du + dv * dv;
		}
		if (best < 0.25) {
			found++;
			se += best;
		}
	}
	printf("split: %zu of %zu dots found within 0.5 px, RMS %.4f px\n", found, n,
	       found ? sqrt(se / found) : 0);
	CHECK(found == n && res.n_dots == n, "split: %zu found, %zu dots", found, res.n_dots);
	CHECK(sqrt(se / found) < 0.1, "split RMS %.4f", sqrt(se / found));
	rec_session_free(s);
	cvw_image_release(&amb);
	cvw_image_release(&frame);
	return 0;
}

/* Labelling and 3-D on the synthetic station (its own exact truth). */
static int scene(int depth)
{
	calib_station st;
	scene_dot *truth;
	synth_dot *dots;
	synth_opts o = { 1280, 800, depth, depth == 8 ? 1.5 : 10, 20, 0.01, 0.01, 11 };
	cvw_image amb, frame;
	rec_session *s = NULL;
	rec_result res;
	char err[256] = "";
	size_t n_dots, i, n_lab = 0, n_back = 0, mislabel = 0, wall = 0, n3 = 0;
	double se = 0;
	int ret, k;

	CHECK(!scene_station(&st), "station");
	truth = calloc((size_t)st.projector.rows * st.projector.cols, sizeof(*truth));
	dots = calloc((size_t)st.projector.rows * st.projector.cols, sizeof(*dots));
	CHECK(truth && dots, "oom");
	scene_trace(&st, truth, dots, &n_dots);
	if (depth == 16)
		for (i = 0; i < n_dots; i++)
			dots[i].flux *= 16;
	CHECK(!synth_render(&o, dots, n_dots, &amb, &frame), "render");
	CHECK(!rec_session_new(&st, 1280, 800, 4000, NULL, &s, err, sizeof(err)),
	      "session: %s", err);
	ret = rec_session_run(s, &frame, &amb, &res, err, sizeof(err));
	if (ret) {
		const scene_dot *mt = &truth[st.projector.marker_row * st.projector.cols +
					     st.projector.marker_col];

		for (i = 0; i < res.n_dots; i++)
			if (hypot(res.dots[i].u - mt->u, res.dots[i].v - mt->v) < 12)
				fprintf(stderr, "near the marker (%.1f, %.1f): dot (%.2f, %.2f) flux %.0f sigma %.2f area %.0f\n",
					mt->u, mt->v, res.dots[i].u, res.dots[i].v,
					res.dots[i].flux, res.dots[i].sigma, res.dots[i].area);
	}
	CHECK(ret == 0, "run: %s: %s", rec_strerror(ret), err);
	for (i = 0; i < (size_t)st.projector.rows * st.projector.cols; i++)
		n_back += truth[i].visible == 1;
	for (i = 0; i < res.n_points; i++) {
		const rec_dot *d = &res.dots[res.point_dot[i]];
		const scene_dot *t = NULL;
		double best = 9;
		size_t j;

		for (j = 0; j < (size_t)st.projector.rows * st.projector.cols; j++) {
			double du = truth[j].u - d->u, dv = truth[j].v - d->v;

			if (truth[j].visible && du * du + dv * dv < best) {
				best = du * du + dv * dv;
				t = &truth[j];
			}
		}
		CHECK(t, "point %zu matches no true dot", i);
		if (t->row != res.labels[2 * i] || t->col != res.labels[2 * i + 1]) {
			mislabel++;
			fprintf(stderr, "mislabel: dot at (%.1f, %.1f) labelled (%d, %d), truth (%d, %d)\n",
				d->u, d->v, res.labels[2 * i], res.labels[2 * i + 1],
				t->row, t->col);
			continue;
		}
		n_lab++;
		if (t->visible == 2) {
			wall++;
			continue;
		}
		{
			double e2 = 0;

			for (k = 0; k < 3; k++)
				e2 += (res.points[3 * i + k] - t->xs[k]) *
				      (res.points[3 * i + k] - t->xs[k]);
			if (e2 > 1.0)
				fprintf(stderr, "large 3-D error %.2f mm: dot at (%.2f, %.2f) (%d, %d), centroid error %.3f px, area %.0f, sigma %.2f\n",
					sqrt(e2), d->u, d->v, t->row, t->col,
					hypot(d->u - t->u, d->v - t->v), d->area, d->sigma);
			se += e2;
		}
		n3++;
	}
	printf("scene %d-bit: %zu dots (%zu on the back), %zu points, %zu mislabels, %zu wall points, 3-D RMS %.3f mm, miss RMS %.3f mm\n",
	       depth, res.n_dots, n_back, res.n_points, mislabel, wall,
	       n3 ? sqrt(se / n3) : -1, res.summary.miss_rms_mm);
	for (k = 0; k < REC_DOT_N_STATUS; k++)
		printf("  %-45s %zu\n", rec_status_str(k), res.summary.n_status[k]);
	CHECK(mislabel == 0, "%zu mislabels", mislabel);
	CHECK(wall == 0, "%zu wall dots kept", wall);
	CHECK(n3 >= 0.9 * n_back, "only %zu of %zu back dots reconstructed", n3, n_back);
	CHECK(sqrt(se / n3) <= 0.25, "3-D RMS %.3f mm", sqrt(se / n3));
	rec_session_free(s);
	cvw_image_release(&amb);
	cvw_image_release(&frame);
	calib_station_free(&st);
	free(truth);
	free(dots);
	return 0;
}

static int cmp_float(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;

	return (x > y) - (x < y);
}

/*
 * rec_select (the medians of detection and labelling) against sorting:
 * every k of arrays of 1..300 values, continuous or with many ties (the
 * branch-free small and large paths both), and NaN must not hang it.
 */
static int select_vs_sort(void)
{
	float a[300], b[300], c[300];
	unsigned seed = 12345;
	size_t n, k, cases = 0;
	int kind;

	for (kind = 0; kind < 3; kind++)
		for (n = 1; n <= 300; n += (n < 80 ? 1 : 7)) {
			for (k = 0; k < n; k++) {
				seed = seed * 1103515245u + 12345u;
				a[k] = kind == 0 ? (float)(seed >> 8) / 16777216.0f :
				       kind == 1 ? (float)((seed >> 16) % 7) :
						   (float)(k % 3 == 0 ? 5 : (int)((seed >> 16) % 100) - 50);
			}
			memcpy(b, a, n * sizeof(*a));
			qsort(b, n, sizeof(*b), cmp_float);
			for (k = 0; k < n; k++) {
				float got;

				memcpy(c, a, n * sizeof(*a));
				got = rec_select(c, n, k);
				CHECK(got == b[k], "kind %d n %zu k %zu: %g, sorted %g", kind,
				      n, k, got, b[k]);
				cases++;
			}
		}
	for (n = 0; n < 200; n++)
		a[n] = n % 17 == 0 ? NAN : (float)(n % 13);
	(void)rec_select(a, 200, 100);
	(void)rec_select(a, 40, 20);
	printf("%zu selections equal to the sorted order\n", cases);
	return 0;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";

	if (!strcmp(c, "synthetic_8bit"))
		return synthetic(8, 1, 2.0, 1000);
	if (!strcmp(c, "synthetic_16bit"))
		return synthetic(16, 1, 12.0, 640 * 16);
	if (!strcmp(c, "no_ambient"))
		return synthetic(8, 0, 1.5, 640);
	if (!strcmp(c, "touching"))
		return touching();
	if (!strcmp(c, "empty_frame"))
		return empty_frame();
	if (!strcmp(c, "bad_input"))
		return bad_input();
	if (!strcmp(c, "midpoint"))
		return midpoint();
	if (!strcmp(c, "select"))
		return select_vs_sort();
	if (!strcmp(c, "scene_8bit"))
		return scene(8);
	if (!strcmp(c, "scene_16bit"))
		return scene(16);
	if (!strcmp(c, "meta-calib"))
		return test_meta_calib_main(argc - 1, argv + 1);
	if (!strcmp(c, "scan"))
		return test_scan_main(argc - 1, argv + 1);
	fprintf(stderr, "usage: test_reconstruct CASE [ARGS]\n");
	return 2;
}
