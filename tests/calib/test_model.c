/* Tests of calib/'s model and calibration file. `test_model CASE [DATA]`. */
#include "calib/calib.h"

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

/* A station like the standard one: 1920x1200, projector 300 mm to the side. */
static int make_station(calib_station *st, int with_rays)
{
	calib_projector *p = &st->projector;
	double a = 0.05; /* projector yawed toward the camera axis */
	size_t i;

	calib_station_init(st);
	st->camera.width = 1920;
	st->camera.height = 1200;
	st->camera.K[0] = 2400;
	st->camera.K[2] = 961.5;
	st->camera.K[4] = 2400;
	st->camera.K[5] = 598.25;
	st->camera.dist[0] = -0.12;
	st->camera.dist[1] = 0.08;
	st->camera.dist[2] = 0.0007;
	st->camera.dist[3] = -0.0004;
	st->camera.dist[4] = -0.01;
	st->has_projector = 1;
	p->rows = 50;
	p->cols = 40;
	p->marker_row = 25;
	p->marker_col = 20;
	strcpy(p->marker_kind, "large");
	p->K[0] = 60;
	p->K[2] = 19.5;
	p->K[4] = 60;
	p->K[5] = 24.5;
	p->dist[0] = 0.01;
	p->R[0] = cos(a);
	p->R[2] = -sin(a);
	p->R[6] = sin(a);
	p->R[8] = cos(a);
	p->t[0] = -300;
	if (with_rays) {
		st->n_rays = (size_t)p->rows * (size_t)p->cols;
		st->rays = calloc(st->n_rays, sizeof(*st->rays));
		if (!st->rays)
			return -ENOMEM;
		for (i = 0; i < st->n_rays; i += 3) { /* every third valid */
			calib_ray *r = &st->rays[i];
			double o[3], d[3];
			int row = (int)(i / (size_t)p->cols), col = (int)(i % (size_t)p->cols);

			calib_projector_ray_model(st, row, col, o, d);
			/* stored in the camera frame */
			r->origin[0] = o[0]; r->origin[1] = -o[1]; r->origin[2] = -o[2];
			r->dir[0] = d[0]; r->dir[1] = -d[1]; r->dir[2] = -d[2];
			r->n_poses = 5;
			r->rms_mm = 0.01;
			r->valid = 1;
		}
	}
	return 0;
}

static int undistort_inverse(void)
{
	calib_station st;
	double uv[2 * 25], ud[2 * 25], back[2 * 25];
	int i, j, k = 0;

	make_station(&st, 0);
	for (i = 0; i < 5; i++)
		for (j = 0; j < 5; j++, k++) {
			uv[2 * k] = i * 1919.0 / 4;
			uv[2 * k + 1] = j * 1199.0 / 4;
		}
	calib_camera_undistort(&st.camera, uv, 25, ud);
	calib_camera_distort(&st.camera, ud, 25, back);
	for (k = 0; k < 25; k++) {
		CHECK(fabs(back[2 * k] - uv[2 * k]) < 1e-6);
		CHECK(fabs(back[2 * k + 1] - uv[2 * k + 1]) < 1e-6);
	}
	/* the centre is (nearly) unmoved, corners move inward for barrel */
	CHECK(ud[0] < 0 && ud[1] < 0);
	calib_station_free(&st);
	return 0;
}

static int ray_project(void)
{
	calib_station st;
	double o[3], d[3], x[3], uv[2], und[2], in[2] = { 1500.25, 200.75 };

	make_station(&st, 0);
	calib_camera_undistort(&st.camera, in, 1, und);
	calib_camera_ray(&st, und[0], und[1], o, d);
	CHECK(fabs(d[0]) + fabs(d[1]) + fabs(d[2]) > 0);
	CHECK(o[0] == 0 && o[1] == 0 && o[2] == 0);
	CHECK(d[2] < 0);       /* station z toward the camera: rays go -z */
	CHECK(d[1] > 0);       /* v above the centre is +y in the station */
	x[0] = o[0] + 1300 * d[0];
	x[1] = o[1] + 1300 * d[1];
	x[2] = o[2] + 1300 * d[2];
	CHECK(calib_station_project(&st, x, uv) == 0);
	CHECK(fabs(uv[0] - in[0]) < 1e-6 && fabs(uv[1] - in[1]) < 1e-6);
	x[2] = 100; /* behind the camera */
	CHECK(calib_station_project(&st, x, uv) == CALIB_E_RANGE);
	calib_station_free(&st);
	return 0;
}

static int dot_predict(void)
{
	calib_station st;
	double uv[2], xs[3], o[3], d[3], c[3], ep[2 * 8];
	int n, k;

	CHECK(make_station(&st, 1) == 0);
	/* projector centre at X_c = -R^T t = (300 cos a, 0, -300 sin a)... */
	CHECK(calib_projector_ray(&st, 10, 7, o, d) == 0);
	CHECK(fabs(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - 1) < 1e-12);
	CHECK(calib_dot_predict(&st, 10, 7, 1400, uv, xs) == 0);
	CHECK(fabs(xs[2] + 1400) < 1e-9);
	/* xs lies on the projector ray */
	c[0] = xs[0] - o[0]; c[1] = xs[1] - o[1]; c[2] = xs[2] - o[2];
	{
		double t = c[0] * d[0] + c[1] * d[1] + c[2] * d[2];
		CHECK(fabs(c[0] - t * d[0]) < 1e-9 && fabs(c[1] - t * d[1]) < 1e-9);
	}
	/* and projects to uv */
	{
		double uv2[2];
		CHECK(calib_station_project(&st, xs, uv2) == 0);
		CHECK(fabs(uv2[0] - uv[0]) < 1e-9 && fabs(uv2[1] - uv[1]) < 1e-9);
	}
	/* table ray (row*cols+col multiple of 3) equals the model ray */
	{
		double o2[3], d2[3];
		CHECK(calib_projector_ray(&st, 0, 3, o, d) == 0);
		CHECK(calib_projector_ray_model(&st, 0, 3, o2, d2) == 0);
		for (k = 0; k < 3; k++)
			CHECK(fabs(o[k] - o2[k]) < 1e-9 && fabs(d[k] - d2[k]) < 1e-12);
	}
	CHECK(calib_projector_ray(&st, 50, 0, o, d) == CALIB_E_DOT);
	CHECK(calib_projector_ray(&st, 0, -1, o, d) == CALIB_E_DOT);
	/* epipolar curve: monotone in u (baseline along x), depth range respected */
	n = calib_dot_epipolar(&st, 25, 20, 800, 2000, 8, ep);
	CHECK(n == 8);
	for (k = 1; k < n; k++)
		CHECK(ep[2 * k] < ep[2 * k - 2]);
	CHECK(calib_dot_epipolar(&st, 25, 20, 2000, 800, 8, ep) == -EINVAL);
	calib_station_free(&st);
	return 0;
}

static int file_roundtrip(void)
{
	calib_station st, back;
	char *text = NULL;
	size_t len, i;
	char err[512];

	CHECK(make_station(&st, 1) == 0);
	st.figures.n_poses = 12;
	st.figures.camera_rms_px = 0.05;
	CHECK(calib_station_format(&st, &text, &len, err, sizeof(err)) == 0);
	CHECK(strstr(text, "camera_matrix: !!opencv-matrix") != NULL);
	CHECK(calib_station_parse(text, len, "mem", &back, err, sizeof(err)) == 0);
	CHECK(back.camera.width == 1920 && back.camera.height == 1200);
	for (i = 0; i < 9; i++) {
		CHECK(back.camera.K[i] == st.camera.K[i]);
		CHECK(back.projector.K[i] == st.projector.K[i]);
		CHECK(back.projector.R[i] == st.projector.R[i]);
		CHECK(back.station_R[i] == st.station_R[i]);
	}
	for (i = 0; i < 5; i++)
		CHECK(back.camera.dist[i] == st.camera.dist[i]);
	CHECK(back.projector.rows == 50 && back.projector.marker_col == 20);
	CHECK(!strcmp(back.projector.marker_kind, "large"));
	CHECK(back.n_rays == st.n_rays);
	for (i = 0; i < st.n_rays; i++) {
		CHECK(back.rays[i].valid == st.rays[i].valid);
		if (st.rays[i].valid)
			CHECK(!memcmp(back.rays[i].dir, st.rays[i].dir, sizeof(st.rays[i].dir)));
	}
	CHECK(back.figures.n_poses == 12 && back.figures.camera_rms_px == 0.05);
	free(text);
	calib_station_free(&st);
	calib_station_free(&back);
	return 0;
}

/* Cut one key out of a valid file: a clear error naming it, no crash. */
static int file_missing_key(void)
{
	static const char *keys[] = { "camera_matrix", "image_width",
				      "distortion_coefficients", "ray_table" };
	calib_station st, back;
	char *text = NULL, err[512];
	size_t len, k;

	CHECK(make_station(&st, 1) == 0);
	CHECK(calib_station_format(&st, &text, &len, err, sizeof(err)) == 0);
	for (k = 0; k < sizeof(keys) / sizeof(keys[0]); k++) {
		char *copy = strdup(text), *p, *q;
		char pat[64];

		CHECK(copy);
		snprintf(pat, sizeof(pat), "\n%s:", keys[k]);
		p = strstr(copy, pat);
		CHECK(p);
		memcpy(p + 1, "renamed_", 8); /* same length trick not needed: overwrite */
		q = p + 1;
		(void)q;
		err[0] = 0;
		/* ray_table renamed: still a valid file (no table) */
		if (!strcmp(keys[k], "ray_table")) {
			CHECK(calib_station_parse(copy, strlen(copy), "calib.yml", &back, err,
						  sizeof(err)) == 0);
			CHECK(back.rays == NULL);
			calib_station_free(&back);
		} else {
			CHECK(calib_station_parse(copy, strlen(copy), "calib.yml", &back, err,
						  sizeof(err)) == CALIB_E_KEY);
			fprintf(stderr, "%s\n", err);
			CHECK(strstr(err, "calib.yml") && strstr(err, keys[k]));
		}
		free(copy);
	}
	free(text);
	calib_station_free(&st);
	return 0;
}

static int file_garbage(void)
{
	calib_station back;
	char err[512] = "";
	const char *bad[] = {
		"",
		"%YAML:1.0\n---\nimage_width: [1, 2\n",
		"\x01\x02\x03 not yaml at all {{{",
		"%YAML:1.0\n---\nimage_width: 10\nimage_height: 10\ncamera_matrix: 5\n",
		"%YAML:1.0\n---\nimage_width: 10\nimage_height: 10\n"
		"camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
		"   data: [ .nan, 0., 5., 0., 1., 5., 0., 0., 1. ]\n"
		"distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
		"   data: [ 0., 0., 0., 0., 0. ]\n",
	};
	size_t i;

	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		err[0] = 0;
		CHECK(calib_station_parse(bad[i], strlen(bad[i]), "bad.yml", &back, err,
					  sizeof(err)) < 0);
		fprintf(stderr, "case %zu: %s\n", i, err);
		CHECK(strstr(err, "bad.yml") != NULL);
		CHECK(back.rays == NULL);
	}
	CHECK(calib_station_load("no/such/calib.yml", &back, err, sizeof(err)) == -ENOENT);
	return 0;
}

/* OpenCV's own output file reads as a camera-only calibration. */
static int file_opencv(const char *dir)
{
	calib_station st;
	char path[4096], err[512];

	if (!dir)
		return 2;
	snprintf(path, sizeof(path), "%s/left_intrinsics.yml", dir);
	if (calib_station_load(path, &st, err, sizeof(err)) == -ENOENT) {
		fprintf(stderr, "SKIP: %s\n", err);
		return 77;
	}
	CHECK(calib_station_load(path, &st, err, sizeof(err)) == 0);
	CHECK(st.camera.width == 640 && st.camera.height == 480);
	CHECK(fabs(st.camera.K[0] - 535.9157) < 1e-3 && st.camera.K[0] == st.camera.K[4]);
	CHECK(fabs(st.camera.dist[0] + 0.26637) < 1e-4);
	CHECK(!st.has_projector);
	calib_station_free(&st);
	return 0;
}

static int save_load(const char *dir)
{
	calib_station st, back;
	char path[4096], err[512];

	if (!dir)
		return 2;
	CHECK(make_station(&st, 1) == 0);
	snprintf(path, sizeof(path), "%s/test_model_save.yml", dir);
	CHECK(calib_station_save(&st, path, err, sizeof(err)) == 0);
	CHECK(calib_station_load(path, &back, err, sizeof(err)) == 0);
	CHECK(back.n_rays == st.n_rays && back.projector.t[0] == -300);
	CHECK(calib_station_save(&st, "no/such/dir/calib.yml", err, sizeof(err)) == -ENOENT);
	calib_station_free(&st);
	calib_station_free(&back);
	return 0;
}

/* A reference pose: board points land at (x, -y, 0) in the station frame. */
static int reference_pose(void)
{
	calib_station st, back;
	double r[3] = { 0.3, -0.2, 0.1 }, t[3] = { -120, 40, 1400 }, R[9], xc[3], xs[3];
	double a = 0.3, ca = cos(a), sa = sin(a);
	char *text, err[256];
	size_t len;
	int k;

	(void)r;
	make_station(&st, 0);
	/* a rotation about x then y */
	{
		double Rx[9] = { 1, 0, 0, 0, ca, -sa, 0, sa, ca };
		double Ry[9] = { ca, 0, sa, 0, 1, 0, -sa, 0, ca };
		int i, j;
		for (i = 0; i < 3; i++)
			for (j = 0; j < 3; j++) {
				R[3 * i + j] = 0;
				for (k = 0; k < 3; k++)
					R[3 * i + j] += Ry[3 * i + k] * Rx[3 * k + j];
			}
	}
	calib_station_set_reference(&st, R, t);
	CHECK(st.has_reference_pose);
	{
		double xb[3] = { 100, 50, 0 };
		for (k = 0; k < 3; k++)
			xc[k] = R[3 * k] * xb[0] + R[3 * k + 1] * xb[1] + R[3 * k + 2] * xb[2] + t[k];
	}
	calib_camera_to_station(&st, xc, xs);
	CHECK(fabs(xs[0] - 100) < 1e-9 && fabs(xs[1] + 50) < 1e-9 && fabs(xs[2]) < 1e-9);
	calib_station_to_camera(&st, xs, xs);
	for (k = 0; k < 3; k++)
		CHECK(fabs(xs[k] - xc[k]) < 1e-9);
	CHECK(calib_station_format(&st, &text, &len, err, sizeof(err)) == 0);
	CHECK(calib_station_parse(text, len, "mem", &back, err, sizeof(err)) == 0);
	CHECK(back.has_reference_pose == 1 && fabs(back.station_t[2] - st.station_t[2]) < 1e-9);
	free(text);
	calib_station_free(&back);
	calib_station_free(&st);
	return 0;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";
	const char *arg = argc > 2 ? argv[2] : NULL;

	if (!strcmp(c, "undistort_inverse"))
		return undistort_inverse();
	if (!strcmp(c, "ray_project"))
		return ray_project();
	if (!strcmp(c, "dot_predict"))
		return dot_predict();
	if (!strcmp(c, "file_roundtrip"))
		return file_roundtrip();
	if (!strcmp(c, "file_missing_key"))
		return file_missing_key();
	if (!strcmp(c, "file_garbage"))
		return file_garbage();
	if (!strcmp(c, "reference_pose"))
		return reference_pose();
	if (!strcmp(c, "file_opencv"))
		return file_opencv(arg);
	if (!strcmp(c, "save_load"))
		return save_load(arg);
	fprintf(stderr, "unknown case '%s'\n", c);
	return 2;
}
