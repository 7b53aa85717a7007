/* The capture pipeline: sequence, reconstruction, boundary, McLain, visit. */
#include "station/pipeline.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "calib/calib.h"
#include "capture/capture.h"
#include "cv/cv.h"
#include "station/hash.h"
#include "station/log.h"
#include "station/pool.h"
#include "surface/surface.h"

#define DOT_CAP 16384

struct st_pipeline {
	st_config cfg;
	char calib_path[ST_CONFIG_PATH_MAX];
	char calib_sha[65];
	char config_hash[17];
	char replay_dir[ST_CONFIG_PATH_MAX];
	char describe[ST_CONFIG_PATH_MAX + 512];
	calib_station calib;
	cap_projector *proj;
	cap_camera *cam;
	cap_camera_info info;
	rec_session *rec;
	st_pool *pool; /* the cores lent to the reconstruction (NULL: one) */
	surf_mclain *mclain;
	cap_sequence_result seq;
	/* Per-capture buffers, DOT_CAP entries. */
	surf_point *pts;
	uint32_t *boundary;
	surf_tri *tris;
	int stage_delay_ms;
	int sim_fd; /* projector.sim_state_file, -1 */
};

/* What a visit's writers need. */
struct visit_data {
	const st_pipeline *p;
	const rec_result *rr;
	size_t n_boundary, n_tris;
	unsigned char *png_ambient, *png_dots;
	size_t len_ambient, len_dots;
	char *json;
};

static double now_ms(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

/* Test hook: $STATION_TEST_CAMERA_FAULT = "N:ENODEV", "N:ETIMEDOUT" or
 * "N:FRAME" makes the replay camera's grab N (from 0) fail so. */
static cap_replay_fault fault_from_env(void)
{
	const char *v = getenv("STATION_TEST_CAMERA_FAULT");
	cap_replay_fault f = { 0 };
	char *end;

	if (!v || !*v)
		return f;
	f.at_grab = strtoull(v, &end, 10);
	if (!strcmp(end, ":ENODEV"))
		f.error = -ENODEV;
	else if (!strcmp(end, ":ETIMEDOUT"))
		f.error = -ETIMEDOUT;
	else if (!strcmp(end, ":FRAME"))
		f.error = CAP_E_FRAME;
	return f;
}

void st_pipeline_set_stage_delay(st_pipeline *p, int ms)
{
	p->stage_delay_ms = ms;
}

long st_pipeline_fault_from_env(void)
{
	const char *v = getenv("STATION_TEST_FAIL_WRITE");

	return v && *v ? strtol(v, NULL, 10) : -1;
}

const char *st_pipeline_describe(const st_pipeline *p)
{
	return p->describe;
}

const char *st_pipeline_calibration_hash(const st_pipeline *p)
{
	return p->calib_sha;
}

int st_pipeline_open(const st_config *cfg, const char *replay_dir,
		     st_pipeline **out, char *err, size_t err_len)
{
	cap_projector_config pc = { 0 };
	cap_camera_config cc = { 0 };
	char m[512];
	const char *dly;
	st_pipeline *p;
	int rc;

	*out = NULL;
	p = calloc(1, sizeof(*p));
	if (!p) {
		snprintf(err, err_len, "out of memory");
		return -ENOMEM;
	}
	p->cfg = *cfg;
	st_config_hash(cfg, p->config_hash);
	dly = getenv("STATION_TEST_STAGE_DELAY_MS");
	p->stage_delay_ms = dly ? atoi(dly) : 0;

	rc = st_config_path(cfg, cfg->calibration, p->calib_path,
			    sizeof(p->calib_path));
	if (rc < 0) {
		snprintf(err, err_len, "station.calibration: path too long");
		goto err_free;
	}
	rc = calib_station_load(p->calib_path, &p->calib, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "calibration: %s", m);
		goto err_free;
	}
	rc = st_sha256_file(p->calib_path, p->calib_sha);
	if (rc < 0) {
		snprintf(err, err_len, "%s: %s", p->calib_path, strerror(-rc));
		goto err_calib;
	}

	if (replay_dir) {
		snprintf(p->replay_dir, sizeof(p->replay_dir), "%s", replay_dir);
		p->cfg.cam_backend = ST_CAM_REPLAY;
		p->cfg.proj_backend = ST_PROJ_SIMULATED;
	} else if (cfg->cam_backend == ST_CAM_REPLAY) {
		rc = st_config_path(cfg, cfg->replay_dir, p->replay_dir,
				    sizeof(p->replay_dir));
		if (rc < 0) {
			snprintf(err, err_len, "camera.replay_dir: path too long");
			goto err_calib;
		}
	}

	pc.backend = p->cfg.proj_backend == ST_PROJ_GPIO ? CAP_PROJECTOR_GPIOD
							 : CAP_PROJECTOR_SIM;
	pc.chip = p->cfg.proj_chip;
	pc.line = (unsigned)p->cfg.proj_line;
	pc.active_low = p->cfg.proj_active_low;
	pc.max_on_ms = p->cfg.max_on_ms;
	pc.consumer = "station";
	pc.sim_state_fd = -1;
	p->sim_fd = -1;
	if (pc.backend == CAP_PROJECTOR_SIM && p->cfg.sim_state_file[0]) {
		char sp[ST_CONFIG_PATH_MAX];

		rc = st_config_path(cfg, p->cfg.sim_state_file, sp, sizeof(sp));
		p->sim_fd = rc < 0 ? -1 : open(sp, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
		if (p->sim_fd < 0) {
			rc = rc < 0 ? rc : -errno;
			snprintf(err, err_len, "projector.sim_state_file: %s: %s",
				 sp, strerror(-rc));
			goto err_calib;
		}
		pc.sim_state_fd = p->sim_fd;
	}
	rc = cap_projector_open(&pc, &p->proj, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "projector: %s", m);
		goto err_calib;
	}

	switch (p->cfg.cam_backend) {
	case ST_CAM_V4L2:
		cc.backend = CAP_BACKEND_V4L2;
		cc.device = p->cfg.cam_device;
		break;
	case ST_CAM_LIBCAMERA:
		cc.backend = CAP_BACKEND_LIBCAMERA;
		cc.device = p->cfg.cam_device;
		break;
	default:
		cc.backend = CAP_BACKEND_REPLAY;
		cc.device = p->replay_dir;
		cc.projector = p->proj;
		cc.fault = fault_from_env();
		/* A recorded scan needs no real frame rate: as fast as the
		 * exposure allows (1 ms of readout between frames). */
		cc.fps = 1e6 / ((double)p->cfg.exposure_us + 1000.0);
		if (cc.fps > 200)
			cc.fps = 200;
		break;
	}
	cc.width = p->cfg.cam_width;
	cc.height = p->cfg.cam_height;
	cc.exposure_us = p->cfg.exposure_us;
	cc.gain = p->cfg.gain;
	rc = cap_camera_open(&cc, &p->cam, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "camera: %s", m);
		goto err_proj;
	}
	rc = cap_camera_start(p->cam);
	if (rc < 0) {
		snprintf(err, err_len, "camera %s: start: %s", cc.device,
			 cap_camera_error(p->cam));
		goto err_cam;
	}
	cap_camera_get_info(p->cam, &p->info);

	rc = rec_session_new(&p->calib, p->info.width, p->info.height, DOT_CAP,
			     NULL, &p->rec, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "reconstruction with %s: %s",
			 p->calib_path, m);
		goto err_cam;
	}
	/* every core for detection and labelling; one is enough to work */
	rc = st_pool_new(0, &p->pool);
	if (!rc) {
		rec_runner r = st_pool_runner(p->pool);

		rc = rec_session_set_runner(p->rec, &r);
	}
	if (rc)
		st_log(ST_LOG_WARNING, "reconstruction on one thread: %s", strerror(-rc));
	rc = surf_mclain_new(DOT_CAP, &p->mclain);
	if (rc < 0) {
		snprintf(err, err_len, "McLain workspace: %s", surf_strerror(rc));
		goto err_rec;
	}
	p->pts = malloc(DOT_CAP * sizeof(*p->pts));
	p->boundary = malloc(DOT_CAP * sizeof(*p->boundary));
	p->tris = malloc(surf_mclain_bound(DOT_CAP) * sizeof(*p->tris));
	if (!p->pts || !p->boundary || !p->tris) {
		rc = -ENOMEM;
		snprintf(err, err_len, "out of memory");
		goto err_bufs;
	}
	snprintf(p->describe, sizeof(p->describe),
		 "camera %s (%s, %dx%d, %d bit), projector %s, calibration %s",
		 p->info.name, p->info.driver, p->info.width, p->info.height,
		 p->info.bit_depth,
		 p->cfg.proj_backend == ST_PROJ_GPIO ? "gpio" : "simulated",
		 p->calib_path);
	*out = p;
	return 0;

err_bufs:
	free(p->pts);
	free(p->boundary);
	free(p->tris);
	surf_mclain_free(p->mclain);
err_rec:
	rec_session_free(p->rec);
	st_pool_free(p->pool);
err_cam:
	cap_camera_close(p->cam);
err_proj:
	cap_projector_close(p->proj);
err_calib:
	if (p->sim_fd >= 0)
		close(p->sim_fd);
	calib_station_free(&p->calib);
err_free:
	free(p);
	return rc;
}

void st_pipeline_close(st_pipeline *p)
{
	if (!p)
		return;
	/* The projector first: whatever else fails, the light goes off. */
	cap_projector_close(p->proj);
	if (p->sim_fd >= 0)
		close(p->sim_fd);
	cap_camera_close(p->cam);
	cap_sequence_result_free(&p->seq);
	free(p->pts);
	free(p->boundary);
	free(p->tris);
	surf_mclain_free(p->mclain);
	rec_session_free(p->rec);
	st_pool_free(p->pool);
	calib_station_free(&p->calib);
	free(p);
}

/* ------------------------------------------------------------ writers */

static int w_points(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return surf_points_write(f, d->p->pts, d->rr->n_points);
}

static int w_labels(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return surf_labels_write(f, d->rr->labels, d->rr->n_points);
}

static int w_boundary(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return surf_indices_write(f, d->p->boundary, d->n_boundary);
}

static int w_surface(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return surf_tris_write(f, d->p->tris, d->n_tris);
}

static int w_ply(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return surf_export_ply(f, d->p->pts, d->rr->n_points, d->p->tris,
			       d->n_tris, d->p->cfg.ply_binary);
}

static int w_bytes(FILE *f, const unsigned char *b, size_t n)
{
	return fwrite(b, 1, n, f) == n ? 0 : -EIO;
}

/*
 * One frame's PNG encoding, for a second thread: the two frames of a
 * capture are encoded at once (OpenCV's encoder keeps no shared state).
 */
struct png_job {
	const cvw_image *img;
	unsigned char *buf;
	size_t len;
	int rc;
	char msg[256];
};

static void *png_job_run(void *arg)
{
	struct png_job *j = arg;

	j->rc = cvw_image_encode_png_level(j->img, CVW_PNG_LEVEL_FAST, &j->buf,
					   &j->len, j->msg, sizeof(j->msg));
	return NULL;
}

static int w_ambient(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return w_bytes(f, d->png_ambient, d->len_ambient);
}

static int w_dots_png(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return w_bytes(f, d->png_dots, d->len_dots);
}

/* dots.tsv: u v area peak row col, one detected dot per line. */
static int w_dots_tsv(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;
	size_t i;

	fprintf(f, "# u\tv\tarea\tpeak\trow\tcol\n");
	for (i = 0; i < d->rr->n_dots; i++) {
		const rec_dot *t = &d->rr->dots[i];

		fprintf(f, "%.4f\t%.4f\t%.0f\t%.2f\t%d\t%d\n", t->u, t->v,
			t->area, t->peak, (int)t->row, (int)t->col);
	}
	return ferror(f) ? -EIO : 0;
}

static int w_json(FILE *f, void *ctx)
{
	struct visit_data *d = ctx;

	return fputs(d->json, f) < 0 || fputc('\n', f) == EOF ? -EIO : 0;
}

/* ----------------------------------------------------------- capture */

static int stage_check(st_pipeline *p, st_cancel_fn cancel, void *ctx)
{
	if (p->stage_delay_ms > 0) {
		struct timespec ts = { p->stage_delay_ms / 1000,
				       (long)(p->stage_delay_ms % 1000) * 1000000L };

		nanosleep(&ts, NULL);
	}
	return cancel && cancel(ctx) ? -ECANCELED : 0;
}

int st_pipeline_capture(st_pipeline *p, st_store *store,
			const st_capture_req *req, st_cancel_fn cancel,
			void *cancel_ctx, st_capture_result *res, char *err,
			size_t err_len)
{
	cap_sequence_config sc = { 0 };
	struct visit_data d = { .p = p };
	rec_result rr;
	surf_mclain_opts mo = { 0 };
	surf_quality q = { 0 };
	char m[512], created[32], name[8][64], why[160];
	const char *fnames[9];
	st_visit_file files[9];
	st_visit_info vi = { 0 };
	st_visit_meta meta = { 0 };
	double t0, t;
	size_t i, n_files = 0;
	time_t now;
	struct tm tm;
	int rc;

	memset(res, 0, sizeof(*res));
	t0 = now_ms();
	rc = st_patient_check(req->patient, why, sizeof(why));
	if (rc < 0) {
		snprintf(err, err_len, "%s", why);
		return rc;
	}
	now = time(NULL);

	/* 1. The acquisition sequence; the projector is off afterwards. */
	sc.settle_ms = p->cfg.settle_ms;
	sc.off_settle_ms = p->cfg.settle_ms;
	sc.n_average = (unsigned)p->cfg.average;
	sc.timeout_ms = p->cfg.frame_timeout_ms;
	rc = cap_sequence_run(p->cam, p->proj, &sc, &p->seq);
	cap_projector_set(p->proj, 0); /* belt and braces */
	t = now_ms();
	res->t.sequence_ms = t - t0;
	if (rc < 0) {
		snprintf(err, err_len, "acquisition: %s", p->seq.error);
		return rc;
	}
	rc = stage_check(p, cancel, cancel_ctx);
	if (rc < 0)
		goto cancelled;

	/* 2. Dots to labelled 3-D points. */
	rc = rec_session_run(p->rec, &p->seq.dots, &p->seq.ambient, &rr, m,
			     sizeof(m));
	res->t.reconstruct_ms = now_ms() - t;
	t = now_ms();
	if (rc < 0) {
		snprintf(err, err_len, "reconstruction: %s", m);
		return rc;
	}
	res->n_dots = rr.n_dots;
	res->n_points = rr.n_points;
	res->miss_rms_mm = rr.summary.miss_rms_mm;
	if (rr.n_points < (size_t)p->cfg.min_points || rr.n_points > DOT_CAP) {
		snprintf(err, err_len,
			 "reconstruction: %zu points (of %zu dots); at least %d needed",
			 rr.n_points, rr.n_dots, p->cfg.min_points);
		return -ENODATA;
	}
	for (i = 0; i < rr.n_points; i++) {
		p->pts[i].x = rr.points[3 * i];
		p->pts[i].y = rr.points[3 * i + 1];
		p->pts[i].z = rr.points[3 * i + 2];
	}
	rc = stage_check(p, cancel, cancel_ctx);
	if (rc < 0)
		goto cancelled;

	/* 3. The boundary: from the projector labels when there are labels. */
	rc = -1;
	res->boundary_method = "grid";
	if (p->cfg.boundary_mode != ST_BOUNDARY_GRID) {
		rc = surf_boundary_from_labels(p->pts, rr.labels, rr.n_points,
					       p->boundary, DOT_CAP,
					       &d.n_boundary);
		if (rc == 0)
			res->boundary_method = "labels";
		else if (p->cfg.boundary_mode == ST_BOUNDARY_LABELS) {
			snprintf(err, err_len, "boundary from labels: %s",
				 surf_strerror(rc));
			return rc;
		}
	}
	if (rc != 0) {
		rc = surf_boundary_generate(p->pts, rr.n_points, NULL, 0, NULL,
					    p->boundary, DOT_CAP, &d.n_boundary,
					    NULL);
		if (rc < 0) {
			snprintf(err, err_len, "boundary: %s", surf_strerror(rc));
			return rc;
		}
	}
	res->n_boundary = d.n_boundary;
	res->t.boundary_ms = now_ms() - t;
	t = now_ms();

	/* 4. McLain's triangulation under the boundary. */
	mo.boundary = p->boundary;
	mo.n_boundary = d.n_boundary;
	rc = surf_mclain_run(p->mclain, p->pts, rr.n_points, &mo, p->tris,
			     surf_mclain_bound(DOT_CAP), &d.n_tris, NULL);
	res->t.mclain_ms = now_ms() - t;
	t = now_ms();
	if (rc < 0) {
		snprintf(err, err_len, "triangulation: %s", surf_strerror(rc));
		return rc;
	}
	res->n_triangles = d.n_tris;
	if (surf_quality_compute(p->pts, rr.n_points, p->tris, d.n_tris, &q) == 0)
		res->angle_ratio_3d = q.angle_ratio_3d;
	rc = stage_check(p, cancel, cancel_ctx);
	if (rc < 0)
		goto cancelled;

	/* 5. The frames as grabbed (both at once), and visit.json. */
	d.rr = &rr;
	{
		struct png_job ja = { .img = &p->seq.ambient };
		struct png_job jd = { .img = &p->seq.dots };
		pthread_t th;
		const int threaded = pthread_create(&th, NULL, png_job_run, &ja) == 0;

		if (!threaded)
			png_job_run(&ja);
		png_job_run(&jd);
		if (threaded)
			pthread_join(th, NULL);
		d.png_ambient = ja.buf;
		d.len_ambient = ja.len;
		d.png_dots = jd.buf;
		d.len_dots = jd.len;
		rc = jd.rc < 0 ? jd.rc : ja.rc;
		snprintf(m, sizeof(m), "%s", jd.rc < 0 ? jd.msg : ja.msg);
	}
	if (rc < 0) {
		snprintf(err, err_len, "PNG: %s", m);
		goto out;
	}
	res->t.encode_ms = now_ms() - t;
	t = now_ms();

	snprintf(name[0], 64, "%s", p->cfg.capture_name);
	snprintf(name[1], 64, "%s.labels", p->cfg.capture_name);
	snprintf(name[2], 64, "%s.boundary", p->cfg.capture_name);
	snprintf(name[3], 64, "%s.surface", p->cfg.capture_name);
	snprintf(name[4], 64, "%s.ply", p->cfg.capture_name);
	files[n_files++] = (st_visit_file){ name[0], w_points, &d };
	files[n_files++] = (st_visit_file){ name[1], w_labels, &d };
	files[n_files++] = (st_visit_file){ name[2], w_boundary, &d };
	files[n_files++] = (st_visit_file){ name[3], w_surface, &d };
	files[n_files++] = (st_visit_file){ name[4], w_ply, &d };
	files[n_files++] = (st_visit_file){ "ambient.png", w_ambient, &d };
	files[n_files++] = (st_visit_file){ "dots.png", w_dots_png, &d };
	files[n_files++] = (st_visit_file){ "dots.tsv", w_dots_tsv, &d };
	files[n_files++] = (st_visit_file){ "visit.json", w_json, &d };
	for (i = 0; i < n_files; i++)
		fnames[i] = files[i].name;

	gmtime_r(&now, &tm);
	strftime(created, sizeof(created), "%Y-%m-%dT%H:%M:%SZ", &tm);
	vi.cfg = &p->cfg;
	vi.req = req;
	vi.created_utc = created;
	vi.calibration_path = p->calib_path;
	vi.calibration_sha256 = p->calib_sha;
	vi.config_hash = p->config_hash;
	vi.camera_name = p->info.name;
	vi.camera_driver = p->info.driver;
	vi.width = p->seq.dots.width;
	vi.height = p->seq.dots.height;
	vi.bit_depth = p->seq.bit_depth;
	vi.seq = &p->seq;
	vi.summary = &rr.summary;
	vi.res = res;
	vi.angle_ratio_2d = q.angle_ratio_2d;
	vi.area_3d = q.area_3d;
	vi.files = fnames;
	vi.n_files = n_files;
	d.json = st_visit_json(&vi);
	if (!d.json) {
		rc = -ENOMEM;
		snprintf(err, err_len, "visit.json: out of memory");
		goto out;
	}
	rc = stage_check(p, cancel, cancel_ctx);
	if (rc < 0)
		goto cancelled;

	/* 6. The visit, whole or not at all. */
	meta.note = req->note;
	meta.n_points = rr.n_points;
	meta.n_triangles = d.n_tris;
	meta.quality = q.angle_ratio_3d;
	rc = st_store_visit_write(store, req->patient, now, files, n_files,
				  &meta, res->visit, sizeof(res->visit), m,
				  sizeof(m));
	if (rc < 0)
		snprintf(err, err_len, "visit: %s", m);
	res->t.write_ms = now_ms() - t;
	res->t.total_ms = now_ms() - t0;
	goto out;

cancelled:
	snprintf(err, err_len, "capture cancelled (stopping)");
out:
	free(d.png_ambient);
	free(d.png_dots);
	free(d.json);
	return rc;
}
