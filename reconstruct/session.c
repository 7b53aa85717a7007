/* reconstruct: sessions, options, errors, the two entry points. */
#include "reconstruct/internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *rec_strerror(int err)
{
	switch (err) {
#define REC_ERROR_CASE(name, value, text) \
	case name:                         \
		return text;
		REC_ERRORS(REC_ERROR_CASE)
#undef REC_ERROR_CASE
	default:
		return calib_strerror(err);
	}
}

const char *rec_status_str(int status)
{
	static const char *const text[] = {
#define REC_STATUS_TEXT(name, t) t,
		REC_STATUS(REC_STATUS_TEXT)
#undef REC_STATUS_TEXT
	};

	if (status < 0 || status >= REC_DOT_N_STATUS)
		return "unknown status";
	return text[status];
}

void rec_opts_default(rec_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->tile = 64;
	o->thresh_sigma = 3.5;
	o->peak_sigma = 5.0;
	o->min_noise = 1.0;
	o->min_area = 3;
	o->max_area = 2500;
	o->max_elongation = 3.0;
	o->max_sigma_ratio = 2.5;
	o->marker_ratio = 1.8;
	o->ray_table = -1;
	o->depth_min = 800;
	o->depth_max = 2500;
	o->max_miss_mm = 0.25;
	o->miss_ratio = 6;
	o->miss_floor_mm = 0.03;
	o->edge_flux_ratio = 1.6;
	o->max_step_mm = 25;
	o->search_px = 0;
	o->min_component = 20;
}

double rec_rays_midpoint(const double o1[3], const double d1[3],
			 const double o2[3], const double d2[3], double x[3])
{
	double w[3] = { o1[0] - o2[0], o1[1] - o2[1], o1[2] - o2[2] };
	double b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2];
	double d = d1[0] * w[0] + d1[1] * w[1] + d1[2] * w[2];
	double e = d2[0] * w[0] + d2[1] * w[1] + d2[2] * w[2];
	double den = 1 - b * b, s, t, p[3], q[3];
	int k;

	if (den < 1e-12)
		return -1;
	s = (b * e - d) / den;
	t = (e - b * d) / den;
	for (k = 0; k < 3; k++) {
		p[k] = o1[k] + s * d1[k];
		q[k] = o2[k] + t * d2[k];
		x[k] = 0.5 * (p[k] + q[k]);
	}
	return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
		    (p[2] - q[2]) * (p[2] - q[2]));
}

static int opts_check(const rec_opts *o, char *err, size_t err_len)
{
	if (o->tile < 16 || o->tile > 256 || o->thresh_sigma <= 0 ||
	    o->peak_sigma <= 0 || o->min_area < 1 || o->max_area < o->min_area ||
	    o->max_elongation < 1 || o->max_sigma_ratio < 1 || o->marker_ratio <= 1 ||
	    o->depth_min <= 0 || o->depth_max <= o->depth_min ||
	    o->max_miss_mm <= 0 || o->miss_ratio < 1 || o->miss_floor_mm < 0 || o->edge_flux_ratio <= 1 || o->max_step_mm <= 0 || o->search_px < 0) {
		snprintf(err, err_len, "reconstruction options out of range");
		return -EINVAL;
	}
	return 0;
}

#define ALLOC(p, n)                                          \
	do {                                                 \
		(p) = calloc((size_t)(n) + 1, sizeof(*(p)));  \
		if (!(p))                                    \
			goto err_nomem;                      \
	} while (0)

/* One job's scratch (struct rec_work); 0 or -ENOMEM (freed by work_free). */
static int work_alloc(const rec_session *s, struct rec_work *w)
{
	int i;

	w->samp = malloc((size_t)s->tile * s->tile * sizeof(*w->samp));
	w->thr_int = malloc((size_t)s->w * sizeof(*w->thr_int));
	w->thr_i16 = malloc((size_t)s->w * sizeof(*w->thr_i16));
	w->thr_u8 = malloc((size_t)s->w + 16);
	w->thr_w16 = malloc(((size_t)s->w + 8) * sizeof(*w->thr_w16));
	w->mask = malloc(((size_t)s->w + 63) / 64 * sizeof(*w->mask));
	w->ring = malloc(s->ring_cap * sizeof(*w->ring));
	w->ring_set = malloc(REC_RING_CACHE * sizeof(*w->ring_set));
	w->win = malloc((size_t)REC_WIN_MAX * ((REC_WIN_MAX + 3) & ~3) *
			sizeof(*w->win));
	if (!w->samp || !w->thr_int || !w->thr_i16 || !w->thr_u8 || !w->thr_w16 ||
	    !w->mask || !w->ring || !w->ring_set || !w->win)
		return -ENOMEM;
	for (i = 0; i < REC_RING_CACHE; i++) {
		w->ring_set[i].rr = -1;
		w->ring_set[i].stride = 0;
	}
	return 0;
}

static void work_free(struct rec_work *w)
{
	free(w->samp);
	free(w->thr_int);
	free(w->thr_i16);
	free(w->thr_u8);
	free(w->thr_w16);
	free(w->mask);
	free(w->ring);
	free(w->ring_set);
	free(w->win);
	memset(w, 0, sizeof(*w));
}

int rec_session_set_runner(rec_session *s, const rec_runner *r)
{
	/*
	 * Four jobs a thread: a thread that starts late or is preempted
	 * holds up a pass by a quarter of its share at most
	 */
	unsigned n = r ? r->n_workers : 1, k;
	struct rec_run *runs;
	int32_t *aux;

	if (r && (!r->run || n < 1 || n > 8))
		return -EINVAL;
	n = n == 1 ? 1 : 4 * n < REC_MAX_JOBS ? 4 * n : REC_MAX_JOBS;
	for (k = 1; k < n; k++)
		if (!s->work[k].win && work_alloc(s, &s->work[k])) {
			work_free(&s->work[k]);
			return -ENOMEM;
		}
	/*
	 * Bands of 2 run_cap / n runs: a band that holds more than that
	 * makes the pass run again on one band of run_cap (segment_bands)
	 */
	runs = realloc(s->runs, s->run_cap * (n == 1 ? 1 : 2) * sizeof(*runs));
	if (!runs)
		return -ENOMEM;
	s->runs = runs;
	aux = realloc(s->run_aux, s->run_cap * (n == 1 ? 1 : 2) * sizeof(*aux));
	if (!aux)
		return -ENOMEM;
	s->run_aux = aux;
	for (k = n; k < REC_MAX_JOBS; k++)
		work_free(&s->work[k]);
	s->n_work = n;
	s->band_cap = n == 1 ? s->run_cap : 2 * s->run_cap / n;
	if (r)
		s->runner = *r;
	else
		memset(&s->runner, 0, sizeof(s->runner));
	return 0;
}

/*
 * Runs job(s, k) for every k < n: through the caller's runner, or here,
 * one after the other.
 */
void rec_parallel(rec_session *s, rec_job_fn job, unsigned n)
{
	unsigned k;

	if (n > 1 && s->runner.run) {
		s->runner.run(s->runner.ctx, job, s, n);
		return;
	}
	for (k = 0; k < n; k++)
		job(s, k);
}

int rec_session_new(const calib_station *st, int width, int height,
		    size_t dot_cap, const rec_opts *opts, rec_session **out,
		    char *err, size_t err_len)
{
	rec_session *s;
	int ret;

	*out = NULL;
	if (width < 16 || height < 16 || width > 32768 || height > 32768 ||
	    dot_cap < 1 || dot_cap > 10000000) {
		snprintf(err, err_len, "session: bad size %dx%d or dot capacity %zu",
			 width, height, dot_cap);
		return -EINVAL;
	}
	if (st) {
		ret = calib_camera_check_size(&st->camera, width, height, err,
					      err_len);
		if (ret)
			return ret;
		if (!st->has_projector || st->projector.rows < 1 ||
		    st->projector.cols < 1) {
			snprintf(err, err_len, "the calibration has no projector model (camera-only file?)");
			return REC_E_CALIB;
		}
	}
	s = calloc(1, sizeof(*s));
	if (!s)
		goto err_nomem_early;
	s->st = st;
	s->w = width;
	s->h = height;
	s->dot_cap = dot_cap;
	if (opts)
		s->o = *opts;
	else
		rec_opts_default(&s->o);
	ret = opts_check(&s->o, err, err_len);
	if (ret) {
		free(s);
		return ret;
	}
	s->tile = s->o.tile;
	s->ntx = (width + s->tile - 1) / s->tile;
	s->nty = (height + s->tile - 1) / s->tile;
	ALLOC(s->tile_bg, (size_t)s->ntx * s->nty);
	ALLOC(s->tile_sig, (size_t)s->ntx * s->nty);
	ALLOC(s->samp, (size_t)s->ntx * s->nty);
	ALLOC(s->thr_rows, (size_t)s->nty * width);
	ALLOC(s->bg_rows, (size_t)s->nty * width);
	ALLOC(s->xl_ta, (size_t)width);
	ALLOC(s->xl_tb, (size_t)width);
	ALLOC(s->xl_f, (size_t)width);
	ALLOC(s->zero_row, (size_t)width);
	s->run_cap = (size_t)width * height / 32;
	if (s->run_cap < 16 * dot_cap)
		s->run_cap = 16 * dot_cap;
	ALLOC(s->runs, s->run_cap);
	ALLOC(s->run_aux, s->run_cap);
	s->comp_cap = s->run_cap;
	ALLOC(s->comps, s->comp_cap);
	s->ring_cap = 4096;
	s->n_work = 1;
	s->band_cap = s->run_cap;
	if (work_alloc(s, &s->work[0]))
		goto err_nomem;
	rec_xlerp(s);
	ALLOC(s->tmp, dot_cap);
	ALLOC(s->dot_bg, dot_cap);
	ALLOC(s->comp_mark, dot_cap);
	ALLOC(s->dot_group, dot_cap);
	ALLOC(s->dot_amp, dot_cap);
	ALLOC(s->dots, dot_cap);
	s->gcell = 16;
	s->gw = (width + s->gcell - 1) / s->gcell;
	s->gh = (height + s->gcell - 1) / s->gcell;
	ALLOC(s->ghead, (size_t)s->gw * s->gh);
	ALLOC(s->gnext, dot_cap);
	ALLOC(s->points, 3 * dot_cap);
	ALLOC(s->labels, 2 * dot_cap);
	ALLOC(s->miss, dot_cap);
	ALLOC(s->point_dot, dot_cap);
	if (st) {
		ret = rec_label_alloc(s);
		if (ret == -ENOMEM)
			goto err_nomem;
		if (ret) {
			snprintf(err, err_len, "calibration: projector rays unusable (%s)",
				 rec_strerror(ret));
			rec_session_free(s);
			return ret;
		}
	}
	*out = s;
	return 0;

err_nomem:
	rec_session_free(s);
err_nomem_early:
	snprintf(err, err_len, "session: out of memory");
	return -ENOMEM;
}

void rec_session_free(rec_session *s)
{
	unsigned k;

	if (!s)
		return;
	rec_label_free(s);
	free(s->tile_bg);
	free(s->tile_sig);
	for (k = 0; k < REC_MAX_JOBS; k++)
		work_free(&s->work[k]);
	free(s->samp);
	free(s->thr_rows);
	free(s->bg_rows);
	free(s->xl_ta);
	free(s->xl_tb);
	free(s->xl_f);
	free(s->zero_row);
	free(s->runs);
	free(s->run_aux);
	free(s->comps);
	free(s->tmp);
	free(s->dot_bg);
	free(s->comp_mark);
	free(s->dot_group);
	free(s->dot_amp);
	free(s->dots);
	free(s->ghead);
	free(s->gnext);
	free(s->points);
	free(s->labels);
	free(s->miss);
	free(s->point_dot);
	free(s);
}

static void fill_result(const rec_session *s, rec_result *res)
{
	res->n_points = s->n_points;
	res->points = s->points;
	res->labels = s->labels;
	res->miss = s->miss;
	res->point_dot = s->point_dot;
	res->n_dots = s->n_dots;
	res->dots = s->dots;
	res->summary = s->sum;
}

int rec_detect(rec_session *s, const cvw_image *dots, const cvw_image *ambient,
	       rec_result *res, char *err, size_t err_len)
{
	int ret = rec_detect_run(s, dots, ambient, err, err_len);

	fill_result(s, res);
	return ret;
}

int rec_session_run(rec_session *s, const cvw_image *dots,
		    const cvw_image *ambient, rec_result *res, char *err,
		    size_t err_len)
{
	int ret;

	if (!s->st) {
		snprintf(err, err_len, "session has no calibration: detection only");
		fill_result(s, res);
		return REC_E_CALIB;
	}
	ret = rec_detect_run(s, dots, ambient, err, err_len);
	if (!ret && !s->n_dots) {
		snprintf(err, err_len, "no dots found (%zu blobs above threshold, %zu too small, %zu too large, %zu elongated, %zu faint, %zu touching)",
			 s->sum.n_blobs, s->sum.n_rej_small, s->sum.n_rej_large,
			 s->sum.n_rej_shape, s->sum.n_rej_faint, s->sum.n_rej_touching);
		ret = REC_E_NODOTS;
	}
	if (!ret && !s->sum.marker_found) {
		snprintf(err, err_len, "%zu dots found but none stands out as the reference marker",
			 s->n_dots);
		ret = REC_E_NOMARKER;
	}
	if (!ret)
		ret = rec_label_run(s, err, err_len);
	fill_result(s, res);
	return ret;
}
