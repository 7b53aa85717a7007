/*
 * Station calibration on poses rendered by the tests' own renderer
 * (synth.c): recovered camera and projector against the renderer's truth.
 * `test_station CASE`.
 */
#include "calib/calib.h"
#include "cv/cv.h"
#include "synth.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(cond)                                                        \
	do {                                                               \
		if (!(cond)) {                                             \
			fprintf(stderr, "%s:%d: check failed: %s\n",       \
				__FILE__, __LINE__, #cond);                \
			return 1;                                          \
		}                                                          \
	} while (0)

static void on_progress(void *ctx, const char *line)
{
	(void)ctx;
	fprintf(stderr, "  %s\n", line);
}

struct run {
	struct synth s;
	calib_pose_obs obs[24];
	struct synth_truth_dot *truth[24];
	size_t n_truth[24];
	calib_station st;
	calib_station_report rep;
};

static int run_calib_from(struct run *r, int expect_rc);

static int run_calib(struct run *r, int n_poses, int expect_rc)
{
	synth_init(&r->s, n_poses);
	return run_calib_from(r, expect_rc);
}

/* Calibrates the poses already set up in r->s. */
static int run_calib_from(struct run *r, int expect_rc)
{
	char err[512] = "";
	int i, rc;

	for (i = 0; i < r->s.n_poses; i++) {
		cvw_image b, d;
		char name[16];

		snprintf(name, sizeof(name), "pose%02d", i + 1);
		if (synth_render(&r->s, i, &b, &d, &r->truth[i], &r->n_truth[i]))
			return -ENOMEM;
		rc = calib_pose_measure(&r->s.desc, &b, &d, name, &r->obs[i], err, sizeof(err));
		cvw_image_release(&b);
		cvw_image_release(&d);
		if (rc) {
			fprintf(stderr, "measure: %s\n", err);
			return rc;
		}
		fprintf(stderr, "%s: board %s, %zu blobs, %zu true dots\n", name,
			r->obs[i].found ? "found" : "NOT found", r->obs[i].n_blobs, r->n_truth[i]);
	}
	rc = calib_station_estimate(&r->s.desc, (size_t)r->s.n_poses, r->obs, CALIB_FIX_ASPECT,
				    on_progress, NULL, &r->st, &r->rep, err, sizeof(err));
	if (rc != expect_rc)
		fprintf(stderr, "estimate: %d (%s)\n", rc, err);
	if (r->rep.warnings[0])
		fprintf(stderr, "warnings:\n%s", r->rep.warnings);
	return rc == expect_rc ? 0 : (rc ? rc : -1);
}

static void run_free(struct run *r)
{
	int i;

	for (i = 0; i < r->s.n_poses; i++) {
		calib_pose_obs_free(&r->obs[i]);
		free(r->truth[i]);
	}
	calib_station_free(&r->st);
	calib_station_report_free(&r->rep);
}

static double angle_deg(const double A[9], const double B[9])
{
	double tr = 0, c;
	int i, k;

	for (i = 0; i < 3; i++)
		for (k = 0; k < 3; k++)
			tr += A[3 * i + k] * B[3 * i + k]; /* trace(A B^T) */
	c = fmin(1, fmax(-1, (tr - 1) / 2));
	return acos(c) * 180 / M_PI;
}

static int synthetic(void)
{
	static struct run r;
	const struct synth_cam *c = &r.s.cam;
	double e_pred = 0, e_ray = 0, e_model3 = 0;
	size_t n_pred = 0, n_ray = 0, j;
	int i;

	memset(&r, 0, sizeof(r));
	CHECK(run_calib(&r, 9, 0) == 0);
	printf("camera: RMS %.4f px, fx %.3f (true %.3f) fy %.3f (%.3f) cx %.3f (%.3f) cy %.3f (%.3f)\n",
	       r.st.figures.camera_rms_px, r.st.camera.K[0], c->fx, r.st.camera.K[4], c->fy,
	       r.st.camera.K[2], c->cx, r.st.camera.K[5], c->cy);
	printf("projector: RMS %.5f grid = %.4f px, fx %.4f (true %.4f), R err %.4f deg, t (%.2f %.2f %.2f) true (%.2f %.2f %.2f)\n",
	       r.st.figures.projector_rms, r.st.figures.projector_rms_px, r.st.projector.K[0],
	       r.s.proj.fx, angle_deg(r.st.projector.R, r.s.proj.R), r.st.projector.t[0],
	       r.st.projector.t[1], r.st.projector.t[2], r.s.proj.t[0], r.s.proj.t[1], r.s.proj.t[2]);
	printf("hold-out: model %.4f mm, rays %.4f mm; rays valid %zu\n",
	       r.st.figures.holdout_model_mm, r.st.figures.holdout_rays_mm, r.rep.n_rays_valid);
	/*
	 * Tolerances reflect this renderer, not calib: its chessboard corners
	 * carry ~0.07 px of systematic error even without noise (supersampled
	 * 8-bit edges), which the camera fit absorbs into fx and distortion.
	 * The tight figures are checked on the simulator's fixtures
	 * (calib.fixture.std_truth).
	 */
	CHECK(fabs(r.st.camera.K[0] - c->fx) / c->fx < 0.002);
	CHECK(fabs(r.st.camera.K[2] - c->cx) < 2 && fabs(r.st.camera.K[5] - c->cy) < 2);
	CHECK(r.st.figures.camera_rms_px < 0.1);
	CHECK(r.st.figures.projector_rms_px < 0.2);
	CHECK(fabs(r.st.projector.K[0] - r.s.proj.fx) / r.s.proj.fx < 0.005);
	CHECK(angle_deg(r.st.projector.R, r.s.proj.R) < 0.1);
	for (j = 0; j < 3; j++)
		CHECK(fabs(r.st.projector.t[j] - r.s.proj.t[j]) < 2.0);
	CHECK(r.rep.held_out >= 0);
	CHECK(r.st.figures.holdout_model_mm < 1.0 && r.st.figures.holdout_rays_mm < 1.0);
	/*
	 * Every true plain-area dot of every pose, at its true depth: the
	 * image position predicted by the pinhole model and by the ray table
	 * against the renderer's. Image space, because a small principal-point
	 * error turns the whole estimated camera frame by ~0.1 deg, which moves
	 * 3-D points by millimetres without any error in what is measured.
	 */
	{
		calib_station model;

		CHECK(calib_station_copy(&r.st, &model) == 0);
		free(model.rays);
		model.rays = NULL;
		model.n_rays = 0;
		for (i = 0; i < r.s.n_poses; i++)
			for (j = 0; j < r.n_truth[i]; j++) {
				const struct synth_truth_dot *t = &r.truth[i][j];
				double uv[2];

				if (!t->on_plain)
					continue;
				CHECK(calib_dot_predict(&model, t->row, t->col, t->xc[2], uv, NULL) == 0);
				e_pred += (uv[0] - t->u) * (uv[0] - t->u) + (uv[1] - t->v) * (uv[1] - t->v);
				n_pred++;
				if (!r.st.rays[(size_t)t->row * 50 + (size_t)t->col].valid)
					continue;
				CHECK(calib_dot_predict(&r.st, t->row, t->col, t->xc[2], uv, NULL) == 0);
				e_ray += (uv[0] - t->u) * (uv[0] - t->u) + (uv[1] - t->v) * (uv[1] - t->v);
				n_ray++;
			}
		calib_station_free(&model);
	}
	e_pred = sqrt(e_pred / (double)n_pred);
	e_ray = sqrt(e_ray / (double)n_ray);
	(void)e_model3;
	printf("pinhole model vs true image positions: %.4f px RMS over %zu dots\n", e_pred, n_pred);
	printf("ray table vs true image positions: %.4f px RMS over %zu dots\n", e_ray, n_ray);
	CHECK(e_pred < 0.3);
	CHECK(e_ray < 0.3);
	run_free(&r);
	return 0;
}

/* Four poses: still a result, with the "too few poses" warning. */
static int few_poses(void)
{
	static struct run r;

	memset(&r, 0, sizeof(r));
	CHECK(run_calib(&r, 4, 0) == 0);
	CHECK(strstr(r.rep.warnings, "only 4 usable poses") != NULL);
	run_free(&r);
	return 0;
}

/* Six poses at nearly one depth and tilt: warned as too similar. */
static int similar_poses(void)
{
	static struct run r;
	int i;

	memset(&r, 0, sizeof(r));
	synth_init(&r.s, 12);
	/* move each board along the camera ray through its plain-area centre to 1300 mm */
	for (i = 1; i < 7; i++) {
		struct synth_pose *p = &r.s.pose[i];
		double cb[2] = { 600, 120 }, x[3], k;
		int j;

		for (j = 0; j < 3; j++)
			x[j] = p->R[3 * j] * cb[0] + p->R[3 * j + 1] * cb[1] + p->t[j];
		k = 1300.0 / x[2];
		for (j = 0; j < 3; j++)
			p->t[j] = k * x[j] - (p->R[3 * j] * cb[0] + p->R[3 * j + 1] * cb[1]);
	}
	r.s.n_poses = 7;
	CHECK(run_calib_from(&r, 0) == 0);
	CHECK(strstr(r.rep.warnings, "poses too similar: depths") != NULL);
	run_free(&r);
	return 0;
}

/* A wrong image size and an image without a board. */
static int bad_images(void)
{
	struct synth s;
	cvw_image b, d, small;
	struct synth_truth_dot *t;
	size_t nt;
	calib_pose_obs o;
	char err[512] = "";

	synth_init(&s, 1);
	CHECK(synth_render(&s, 0, &b, &d, &t, &nt) == 0);
	CHECK(cvw_image_new(640, 480, 8, &small) == 0);
	CHECK(calib_pose_measure(&s.desc, &small, &d, "pose01", &o, err, sizeof(err)) == CALIB_E_SIZE);
	fprintf(stderr, "%s\n", err);
	CHECK(strstr(err, "pose01") && strstr(err, "640x480"));
	/* an all-grey board image: not found, not an error */
	memset(small.data, 128, small.stride * 480);
	cvw_image_release(&small);
	CHECK(cvw_image_new(960, 600, 8, &small) == 0);
	memset(small.data, 128, small.stride * 600);
	CHECK(calib_pose_measure(&s.desc, &small, &d, "pose01", &o, err, sizeof(err)) == 0);
	CHECK(!o.found && o.corners == NULL);
	calib_pose_obs_free(&o);
	/* camera-only views (no dots frame): the same corners, no blobs */
	{
		calib_pose_obs full;

		CHECK(calib_pose_measure(&s.desc, &b, &d, "pose01", &full, err, sizeof(err)) == 0);
		CHECK(calib_pose_measure(&s.desc, &b, NULL, "cam01", &o, err, sizeof(err)) == 0);
		CHECK(full.found && o.found && o.camera_only && !full.camera_only);
		CHECK(o.n_blobs == 0 && o.blobs == NULL && full.n_blobs > 0);
		CHECK(o.corners && full.corners &&
		      !memcmp(o.corners, full.corners, 2 * sizeof(double) * (size_t)s.desc.board.cols *
							   (size_t)s.desc.board.rows));
		calib_pose_obs_free(&o);
		calib_pose_obs_free(&full);
		CHECK(calib_pose_measure(&s.desc, &small, NULL, "cam02", &o, err, sizeof(err)) == 0);
		CHECK(!o.found && o.camera_only && o.corners == NULL);
		calib_pose_obs_free(&o);
		cvw_image_release(&small);
		CHECK(cvw_image_new(640, 480, 8, &small) == 0);
		CHECK(calib_pose_measure(&s.desc, &small, NULL, "cam03", &o, err, sizeof(err)) == CALIB_E_SIZE);
		CHECK(strstr(err, "cam03") && strstr(err, "640x480"));
	}
	cvw_image_release(&small);
	cvw_image_release(&b);
	cvw_image_release(&d);
	free(t);
	return 0;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";

	if (!strcmp(c, "synthetic"))
		return synthetic();
	if (!strcmp(c, "few_poses"))
		return few_poses();
	if (!strcmp(c, "similar_poses"))
		return similar_poses();
	if (!strcmp(c, "bad_images"))
		return bad_images();
	fprintf(stderr, "unknown case '%s'\n", c);
	return 2;
}
