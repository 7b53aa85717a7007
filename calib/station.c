/*
 * calib/station.c: the whole station from measured poses. Camera from
 * the boards; per pose the board plane, the dots' 3-D points (camera ray
 * meets the board plane) and their labels (grid-neighbour walking on the
 * board plane from the reference marker); the projector as an inverse
 * camera; the per-dot ray table; a hold-out evaluation.
 */
#include "calib/calib.h"
#include "calib/internal.h"
#include "cv/cv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Projector "pixels" are grid units; the solver works on them scaled up. */
#define PSCALE 10.0

/* One labelled dot of one pose. */
struct ldot {
	int row, col;
	double u, v;       /* measured centroid, distorted px */
	double xc[3];      /* 3-D point, camera frame, mm */
	double xb[2];      /* board coordinates, mm */
	int outlier;       /* rejected by the projector fit */
};

struct pose_work {
	int used;
	int board;              /* the chessboard was found */
	double rv[3];           /* board -> camera (Rodrigues), R, t */
	double R[9], t[3];
	struct ldot *dot;
	size_t n_dot;
};

static void progress(calib_progress_fn fn, void *ctx, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void progress(calib_progress_fn fn, void *ctx, const char *fmt, ...)
{
	char line[512];
	va_list ap;

	if (!fn)
		return;
	va_start(ap, fmt);
	vsnprintf(line, sizeof(line), fmt, ap);
	va_end(ap);
	fn(ctx, line);
}

static void warn(calib_station_report *rep, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
static void warn(calib_station_report *rep, const char *fmt, ...)
{
	size_t used = strlen(rep->warnings);
	va_list ap;

	rep->n_warnings++;
	if (used + 2 >= sizeof(rep->warnings))
		return;
	va_start(ap, fmt);
	vsnprintf(rep->warnings + used, sizeof(rep->warnings) - used - 1, fmt, ap);
	va_end(ap);
	used = strlen(rep->warnings);
	if (used + 1 < sizeof(rep->warnings)) {
		rep->warnings[used] = '\n';
		rep->warnings[used + 1] = 0;
	}
}

void calib_station_report_free(calib_station_report *rep)
{
	if (!rep)
		return;
	free(rep->pose);
	memset(rep, 0, sizeof(*rep));
}

/* ---- labelling ---------------------------------------------------------- */

/* A bucket grid over 2-D points for nearest-neighbour queries. */
struct bucket {
	double x0, y0, cell;
	int nx, ny;
	int *head, *next;
};

static int bucket_build(struct bucket *b, const double *xy, size_t n, double cell)
{
	double x0 = xy[0], y0 = xy[1], x1 = xy[0], y1 = xy[1];
	size_t i;

	for (i = 1; i < n; i++) {
		x0 = fmin(x0, xy[2 * i]);
		x1 = fmax(x1, xy[2 * i]);
		y0 = fmin(y0, xy[2 * i + 1]);
		y1 = fmax(y1, xy[2 * i + 1]);
	}
	b->x0 = x0;
	b->y0 = y0;
	b->cell = cell;
	b->nx = (int)((x1 - x0) / cell) + 1;
	b->ny = (int)((y1 - y0) / cell) + 1;
	if ((double)b->nx * b->ny > 4e7)
		return -EINVAL;
	b->head = malloc((size_t)b->nx * (size_t)b->ny * sizeof(int));
	b->next = malloc(n * sizeof(int));
	if (!b->head || !b->next) {
		free(b->head);
		free(b->next);
		return -ENOMEM;
	}
	for (i = 0; i < (size_t)b->nx * (size_t)b->ny; i++)
		b->head[i] = -1;
	for (i = 0; i < n; i++) {
		int cx = (int)((xy[2 * i] - x0) / cell), cy = (int)((xy[2 * i + 1] - y0) / cell);
		size_t c = (size_t)cy * (size_t)b->nx + (size_t)cx;

		b->next[i] = b->head[c];
		b->head[c] = (int)i;
	}
	return 0;
}

static void bucket_free(struct bucket *b)
{
	free(b->head);
	free(b->next);
}

/* Nearest point to (x, y) within r, excluding `skip`; -1 if none. */
static int bucket_nearest(const struct bucket *b, const double *xy, double x,
			  double y, double r, int skip, double *dist)
{
	int cx = (int)floor((x - b->x0) / b->cell), cy = (int)floor((y - b->y0) / b->cell);
	int k = (int)ceil(r / b->cell), best = -1, i, j;
	double bd = r * r;

	for (j = cy - k; j <= cy + k; j++)
		for (i = cx - k; i <= cx + k; i++) {
			int p;

			if (i < 0 || j < 0 || i >= b->nx || j >= b->ny)
				continue;
			for (p = b->head[(size_t)j * (size_t)b->nx + (size_t)i]; p >= 0; p = b->next[p]) {
				double dx = xy[2 * p] - x, dy = xy[2 * p + 1] - y, d2 = dx * dx + dy * dy;

				if (p != skip && d2 <= bd) {
					bd = d2;
					best = p;
				}
			}
		}
	if (dist)
		*dist = sqrt(bd);
	return best;
}

struct walk {
	int row, col;
	double vc[2], vr[2]; /* local grid steps: +col, +row (board mm) */
};

/*
 * Labels the blobs of one pose. xy: board coordinates of n blobs; uv:
 * their image positions (to orient the grid: +col ~ +u, +row ~ +v).
 * marker: index of the marker blob. lab[i] receives (row, col) or -1.
 * Returns the number labelled or a negative error.
 */
static long label_pose(const double *xy, const double *uv, size_t n, int marker,
		       const calib_capture_desc *desc, int *lab_row, int *lab_col,
		       double *spacing_out)
{
	struct bucket b;
	struct walk *w = NULL;
	int *queue = NULL, *grid = NULL, nb[4] = { -1, -1, -1, -1 };
	double *nn = NULL, s, best_d;
	size_t i, qh = 0, qt = 0, ng = (size_t)desc->proj_rows * (size_t)desc->proj_cols;
	long count = 0;
	int rc, k;

	for (i = 0; i < n; i++)
		lab_row[i] = lab_col[i] = -1;
	if (n < 5)
		return 0;
	nn = malloc(n * sizeof(double));
	w = calloc(n, sizeof(*w));
	queue = malloc(n * sizeof(int));
	grid = malloc(ng * sizeof(int));
	if (!nn || !w || !queue || !grid) {
		rc = -ENOMEM;
		goto out;
	}
	for (i = 0; i < ng; i++)
		grid[i] = -1;
	/* Dot spacing: median nearest-neighbour distance (bucket of a rough size first). */
	{
		double x0 = xy[0], x1 = xy[0], y0 = xy[1], y1 = xy[1];
		for (i = 1; i < n; i++) {
			x0 = fmin(x0, xy[2 * i]);
			x1 = fmax(x1, xy[2 * i]);
			y0 = fmin(y0, xy[2 * i + 1]);
			y1 = fmax(y1, xy[2 * i + 1]);
		}
		s = sqrt((x1 - x0) * (y1 - y0) / (double)n) + 1e-9;
	}
	rc = bucket_build(&b, xy, n, s);
	if (rc)
		goto out;
	for (i = 0; i < n; i++) {
		int j = bucket_nearest(&b, xy, xy[2 * i], xy[2 * i + 1], 3 * s, (int)i, &best_d);
		nn[i] = j >= 0 ? best_d : 3 * s;
	}
	s = calib_median(nn, n);
	*spacing_out = s;
	/* The marker's four neighbours: the nearest in each image quadrant direction. */
	{
		double bu[4] = { -1e300, -1e300, -1e300, -1e300 };
		int cand;
		for (cand = 0; cand < (int)n; cand++) {
			double dx = xy[2 * cand] - xy[2 * marker], dy = xy[2 * cand + 1] - xy[2 * marker + 1];
			double du = uv[2 * cand] - uv[2 * marker], dv = uv[2 * cand + 1] - uv[2 * marker + 1];
			double d = sqrt(dx * dx + dy * dy), score[4];
			int q;

			if (cand == marker || d > 1.5 * s || d < 0.5 * s)
				continue;
			/* +col: most +u; -col: most -u; +row: most +v; -row: most -v */
			score[0] = du / (fabs(du) + fabs(dv));
			score[1] = -score[0];
			score[2] = dv / (fabs(du) + fabs(dv));
			score[3] = -score[2];
			for (q = 0; q < 4; q++)
				if (score[q] > 0.7 && score[q] > bu[q]) {
					bu[q] = score[q];
					nb[q] = cand;
				}
		}
	}
	{
		struct walk *m = &w[marker];
		m->row = desc->marker_row;
		m->col = desc->marker_col;
		if (nb[0] >= 0) {
			m->vc[0] = xy[2 * nb[0]] - xy[2 * marker];
			m->vc[1] = xy[2 * nb[0] + 1] - xy[2 * marker + 1];
		} else if (nb[1] >= 0) {
			m->vc[0] = xy[2 * marker] - xy[2 * nb[1]];
			m->vc[1] = xy[2 * marker + 1] - xy[2 * nb[1] + 1];
		} else {
			rc = CALIB_E_LABEL;
			goto out_b;
		}
		if (nb[2] >= 0) {
			m->vr[0] = xy[2 * nb[2]] - xy[2 * marker];
			m->vr[1] = xy[2 * nb[2] + 1] - xy[2 * marker + 1];
		} else if (nb[3] >= 0) {
			m->vr[0] = xy[2 * marker] - xy[2 * nb[3]];
			m->vr[1] = xy[2 * marker + 1] - xy[2 * nb[3] + 1];
		} else {
			rc = CALIB_E_LABEL;
			goto out_b;
		}
		lab_row[marker] = m->row;
		lab_col[marker] = m->col;
		grid[(size_t)m->row * desc->proj_cols + m->col] = marker;
		queue[qt++] = marker;
		count = 1;
	}
	while (qh < qt) {
		int cur = queue[qh++];
		struct walk *c = &w[cur];

		for (k = 0; k < 4; k++) {
			int dr = k == 2 ? 1 : k == 3 ? -1 : 0, dc = k == 0 ? 1 : k == 1 ? -1 : 0;
			int r = c->row + dr, cc = c->col + dc, opp_r = c->row - dr, opp_c = c->col - dc;
			double step[2], px, py, dd;
			int j;

			if (r < 0 || cc < 0 || r >= desc->proj_rows || cc >= desc->proj_cols)
				continue;
			if (grid[(size_t)r * desc->proj_cols + cc] >= 0)
				continue;
			/* Step: linear extrapolation if the opposite neighbour is known. */
			if (opp_r >= 0 && opp_c >= 0 && opp_r < desc->proj_rows &&
			    opp_c < desc->proj_cols && grid[(size_t)opp_r * desc->proj_cols + opp_c] >= 0) {
				int o = grid[(size_t)opp_r * desc->proj_cols + opp_c];
				step[0] = xy[2 * cur] - xy[2 * o];
				step[1] = xy[2 * cur + 1] - xy[2 * o + 1];
			} else if (dc) {
				step[0] = dc * c->vc[0];
				step[1] = dc * c->vc[1];
			} else {
				step[0] = dr * c->vr[0];
				step[1] = dr * c->vr[1];
			}
			px = xy[2 * cur] + step[0];
			py = xy[2 * cur + 1] + step[1];
			j = bucket_nearest(&b, xy, px, py, 0.3 * s, cur, &dd);
			if (j < 0 || lab_row[j] >= 0)
				continue;
			lab_row[j] = r;
			lab_col[j] = cc;
			grid[(size_t)r * desc->proj_cols + cc] = j;
			w[j].row = r;
			w[j].col = cc;
			memcpy(w[j].vc, c->vc, sizeof(c->vc));
			memcpy(w[j].vr, c->vr, sizeof(c->vr));
			if (dc) {
				w[j].vc[0] = dc * (xy[2 * j] - xy[2 * cur]);
				w[j].vc[1] = dc * (xy[2 * j + 1] - xy[2 * cur + 1]);
			} else {
				w[j].vr[0] = dr * (xy[2 * j] - xy[2 * cur]);
				w[j].vr[1] = dr * (xy[2 * j + 1] - xy[2 * cur + 1]);
			}
			queue[qt++] = j;
			count++;
		}
	}
	rc = 0;
out_b:
	bucket_free(&b);
out:
	free(nn);
	free(w);
	free(queue);
	free(grid);
	return rc ? rc : count;
}

/* ---- projector fit ------------------------------------------------------- */

struct proj_fit {
	double K[9], dist[5], R[9], t[3];
	double rms; /* grid units */
};

/* Projects a camera-frame point into the projector (grid units). */
static void proj_project(const struct proj_fit *f, const double xc[3], double g[2])
{
	double xp[3];

	m3_mul_v(f->R, xc, xp);
	xp[0] += f->t[0];
	xp[1] += f->t[1];
	xp[2] += f->t[2];
	model_project(f->K, f->dist, xp, g);
}

/*
 * Fits the projector to the labelled dots of the poses with use[i] set:
 * intrinsics from the board-plane views, then all points in the camera
 * frame as one non-planar view (pose relative to the camera), twice with
 * outliers (> 4 x RMS and > 0.05 grid units) dropped in between.
 */
static int fit_projector(struct pose_work *pw, size_t n_poses, const int *use,
			 const calib_capture_desc *desc, struct proj_fit *f,
			 char *err, size_t err_len)
{
	size_t nv = 0, np = 0, i, j, k;
	size_t *cnt = NULL;
	double *obj = NULL, *img = NULL, rms;
	int width = (int)(desc->proj_cols * PSCALE), height = (int)(desc->proj_rows * PSCALE);
	int rc, pass;
	double Ks[9], dist[5] = { 0 };

	for (i = 0; i < n_poses; i++)
		if (use[i]) {
			for (j = 0; j < pw[i].n_dot; j++)
				pw[i].dot[j].outlier = 0;
			if (pw[i].n_dot >= 20) {
				nv++;
				np += pw[i].n_dot;
			}
		}
	if (nv < 3) {
		calib_set_err(err, err_len, "projector: %zu poses with labelled dots, at least 3 needed", nv);
		return CALIB_E_DATA;
	}
	cnt = malloc(nv * sizeof(*cnt));
	obj = malloc(np * 3 * sizeof(double));
	img = malloc(np * 2 * sizeof(double));
	if (!cnt || !obj || !img) {
		rc = -ENOMEM;
		goto out;
	}
	/* 1: intrinsics from the planar views (board coordinates). */
	k = 0;
	nv = 0;
	for (i = 0; i < n_poses; i++) {
		if (!use[i] || pw[i].n_dot < 20)
			continue;
		cnt[nv++] = pw[i].n_dot;
		for (j = 0; j < pw[i].n_dot; j++, k++) {
			obj[3 * k] = pw[i].dot[j].xb[0];
			obj[3 * k + 1] = pw[i].dot[j].xb[1];
			obj[3 * k + 2] = 0;
			img[2 * k] = pw[i].dot[j].col * PSCALE;
			img[2 * k + 1] = pw[i].dot[j].row * PSCALE;
		}
	}
	memset(Ks, 0, sizeof(Ks));
	Ks[0] = Ks[4] = 1;
	Ks[2] = (width - 1) / 2.0;
	Ks[5] = (height - 1) / 2.0;
	Ks[8] = 1;
	rc = cvw_calibrate(nv, cnt, obj, img, width, height, CVW_CALIB_FIX_K3, Ks, dist,
			   NULL, NULL, &rms, NULL, err, err_len);
	if (rc)
		goto out;
	/* 2: one non-planar view in the camera frame: the pose relative to the camera. */
	for (pass = 0; pass < 2; pass++) {
		double rv[3], tv[3];
		size_t m = 0;

		for (i = 0; i < n_poses; i++) {
			if (!use[i])
				continue;
			for (j = 0; j < pw[i].n_dot; j++) {
				struct ldot *d = &pw[i].dot[j];
				if (d->outlier)
					continue;
				memcpy(obj + 3 * m, d->xc, 3 * sizeof(double));
				img[2 * m] = d->col * PSCALE;
				img[2 * m + 1] = d->row * PSCALE;
				m++;
			}
		}
		rc = cvw_calibrate(1, &m, obj, img, width, height,
				   CVW_CALIB_FIX_K3 | CVW_CALIB_USE_GUESS, Ks, dist, rv, tv,
				   &rms, NULL, err, err_len);
		if (rc)
			goto out;
		memcpy(f->K, Ks, sizeof(Ks));
		f->K[0] /= PSCALE;
		f->K[1] /= PSCALE;
		f->K[2] /= PSCALE;
		f->K[4] /= PSCALE;
		f->K[5] /= PSCALE;
		memcpy(f->dist, dist, sizeof(dist));
		rodrigues_to_matrix(rv, f->R);
		memcpy(f->t, tv, sizeof(tv));
		f->rms = rms / PSCALE;
		if (pass == 1)
			break;
		{
			double lim = fmax(4 * f->rms, 0.05);
			size_t n_out = 0;

			for (i = 0; i < n_poses; i++) {
				if (!use[i])
					continue;
				for (j = 0; j < pw[i].n_dot; j++) {
					struct ldot *d = &pw[i].dot[j];
					double g[2];

					proj_project(f, d->xc, g);
					if (hypot(g[0] - d->col, g[1] - d->row) > lim) {
						d->outlier = 1;
						n_out++;
					}
				}
			}
			if (!n_out)
				break;
		}
	}
	rc = 0;
out:
	free(cnt);
	free(obj);
	free(img);
	return rc;
}

/* Per-dot lines through the measured points of the poses with use[i]. */
static int fit_rays(struct pose_work *pw, size_t n_poses, const int *use,
		    const calib_capture_desc *desc, const struct proj_fit *f,
		    calib_ray *rays, size_t *n_valid)
{
	size_t ng = (size_t)desc->proj_rows * (size_t)desc->proj_cols, i, j;
	double *acc = calloc(ng * 10, sizeof(double)); /* n, sx sy sz, sxx sxy sxz syy syz szz */
	double *zr = malloc(ng * 2 * sizeof(double));
	double Rt[9], pc[3];

	if (!acc || !zr) {
		free(acc);
		free(zr);
		return -ENOMEM;
	}
	for (i = 0; i < ng; i++) {
		zr[2 * i] = 1e300;
		zr[2 * i + 1] = -1e300;
	}
	for (i = 0; i < n_poses; i++) {
		if (!use[i])
			continue;
		for (j = 0; j < pw[i].n_dot; j++) {
			const struct ldot *d = &pw[i].dot[j];
			size_t g = (size_t)d->row * (size_t)desc->proj_cols + (size_t)d->col;
			double *a = acc + 10 * g;
			const double *x = d->xc;

			if (d->outlier)
				continue;
			a[0] += 1;
			a[1] += x[0];
			a[2] += x[1];
			a[3] += x[2];
			a[4] += x[0] * x[0];
			a[5] += x[0] * x[1];
			a[6] += x[0] * x[2];
			a[7] += x[1] * x[1];
			a[8] += x[1] * x[2];
			a[9] += x[2] * x[2];
			zr[2 * g] = fmin(zr[2 * g], x[2]);
			zr[2 * g + 1] = fmax(zr[2 * g + 1], x[2]);
		}
	}
	/* projector centre in the camera frame: -R^T t */
	m3_transpose(f->R, Rt);
	m3_mul_v(Rt, f->t, pc);
	pc[0] = -pc[0];
	pc[1] = -pc[1];
	pc[2] = -pc[2];
	*n_valid = 0;
	for (i = 0; i < ng; i++) {
		double *a = acc + 10 * i, n = a[0], m[3], C[9], w[3], V[9], d[3], s;
		calib_ray *r = &rays[i];

		memset(r, 0, sizeof(*r));
		r->n_poses = (int)n;
		if (n < 2 || zr[2 * i + 1] - zr[2 * i] < 20) {
			r->n_poses = n >= 2 ? 1 : (int)n; /* not at different depths */
			continue;
		}
		m[0] = a[1] / n;
		m[1] = a[2] / n;
		m[2] = a[3] / n;
		C[0] = a[4] / n - m[0] * m[0];
		C[1] = C[3] = a[5] / n - m[0] * m[1];
		C[2] = C[6] = a[6] / n - m[0] * m[2];
		C[4] = a[7] / n - m[1] * m[1];
		C[5] = C[7] = a[8] / n - m[1] * m[2];
		C[8] = a[9] / n - m[2] * m[2];
		sym3_eigen(C, w, V);
		d[0] = V[2];
		d[1] = V[5];
		d[2] = V[8];
		{
			double md[3] = { m[0] - pc[0], m[1] - pc[1], m[2] - pc[2] };
			if (v3_dot(d, md) < 0) {
				d[0] = -d[0];
				d[1] = -d[1];
				d[2] = -d[2];
			}
		}
		v3_normalize(d);
		/* origin: the point of the line nearest the projector centre */
		s = (pc[0] - m[0]) * d[0] + (pc[1] - m[1]) * d[1] + (pc[2] - m[2]) * d[2];
		r->origin[0] = m[0] + s * d[0];
		r->origin[1] = m[1] + s * d[1];
		r->origin[2] = m[2] + s * d[2];
		memcpy(r->dir, d, sizeof(d));
		r->rms_mm = sqrt(fmax(w[0] + w[1], 0));
		r->valid = 1;
		(*n_valid)++;
	}
	free(acc);
	free(zr);
	return 0;
}

/* Midpoint of two rays; 0 or CALIB_E_RANGE if (nearly) parallel. */
static int midpoint(const double o1[3], const double d1[3], const double o2[3],
		    const double d2[3], double x[3])
{
	double w[3] = { o1[0] - o2[0], o1[1] - o2[1], o1[2] - o2[2] };
	double a = v3_dot(d1, d1), b = v3_dot(d1, d2), c = v3_dot(d2, d2);
	double d = v3_dot(d1, w), e = v3_dot(d2, w), den = a * c - b * b, s, t;
	int i;

	if (den < 1e-12)
		return CALIB_E_RANGE;
	s = (b * e - c * d) / den;
	t = (a * e - b * d) / den;
	for (i = 0; i < 3; i++)
		x[i] = 0.5 * (o1[i] + s * d1[i] + o2[i] + t * d2[i]);
	return 0;
}

/* Fills st's projector and rays from a fit (camera frame storage). */
static void station_fill(calib_station *st, const calib_capture_desc *desc,
			 const struct proj_fit *f)
{
	calib_projector *p = &st->projector;

	st->has_projector = 1;
	p->rows = desc->proj_rows;
	p->cols = desc->proj_cols;
	p->marker_row = desc->marker_row;
	p->marker_col = desc->marker_col;
	snprintf(p->marker_kind, sizeof(p->marker_kind), "%s", desc->marker_kind);
	memcpy(p->K, f->K, sizeof(f->K));
	memcpy(p->dist, f->dist, sizeof(f->dist));
	memcpy(p->R, f->R, sizeof(f->R));
	memcpy(p->t, f->t, sizeof(f->t));
}

/* 3-D errors of pose h's dots against the model (and the rays, if any). */
static void holdout_errors(const calib_station *st, const struct pose_work *h,
			   double *model_rms, double *rays_rms, size_t *n_model,
			   size_t *n_rays)
{
	double sm = 0, sr = 0;
	size_t j;

	*n_model = *n_rays = 0;
	for (j = 0; j < h->n_dot; j++) {
		const struct ldot *d = &h->dot[j];
		double uv[2] = { d->u, d->v }, und[2], oc[3], dc[3], op[3], dp[3], x[3], xs[3];
		const calib_ray *r;

		calib_camera_undistort(&st->camera, uv, 1, und);
		calib_camera_ray(st, und[0], und[1], oc, dc);
		calib_camera_to_station(st, d->xc, xs);
		if (calib_projector_ray_model(st, d->row, d->col, op, dp) == 0 &&
		    midpoint(oc, dc, op, dp, x) == 0) {
			sm += (x[0] - xs[0]) * (x[0] - xs[0]) + (x[1] - xs[1]) * (x[1] - xs[1]) +
			      (x[2] - xs[2]) * (x[2] - xs[2]);
			(*n_model)++;
		}
		r = st->rays ? &st->rays[(size_t)d->row * (size_t)st->projector.cols + (size_t)d->col] : NULL;
		if (r && r->valid && calib_projector_ray(st, d->row, d->col, op, dp) == 0 &&
		    midpoint(oc, dc, op, dp, x) == 0) {
			sr += (x[0] - xs[0]) * (x[0] - xs[0]) + (x[1] - xs[1]) * (x[1] - xs[1]) +
			      (x[2] - xs[2]) * (x[2] - xs[2]);
			(*n_rays)++;
		}
	}
	*model_rms = *n_model ? sqrt(sm / (double)*n_model) : 0;
	*rays_rms = *n_rays ? sqrt(sr / (double)*n_rays) : 0;
}

/* Builds the rays of a station from the poses with use[] set. */
static int build_rays(calib_station *st, struct pose_work *pw, size_t n_poses,
		      const int *use, const calib_capture_desc *desc,
		      const struct proj_fit *f, size_t *n_valid)
{
	size_t ng = (size_t)desc->proj_rows * (size_t)desc->proj_cols;

	free(st->rays);
	st->rays = calloc(ng, sizeof(*st->rays));
	st->n_rays = 0;
	if (!st->rays)
		return -ENOMEM;
	st->n_rays = ng;
	return fit_rays(pw, n_poses, use, desc, f, st->rays, n_valid);
}

/* The 3-D points of the labelled dots: camera ray meets each pose's board plane. */
static void points_update(struct pose_work *pw, size_t n_poses, const calib_camera *cam)
{
	size_t i, j;

	for (i = 0; i < n_poses; i++) {
		double nrm[3] = { pw[i].R[2], pw[i].R[5], pw[i].R[8] }, c;
		double zero[3] = { 0, 0, 0 };

		if (!pw[i].board)
			continue;
		c = v3_dot(nrm, pw[i].t);
		for (j = 0; j < pw[i].n_dot; j++) {
			struct ldot *d = &pw[i].dot[j];
			double xy[2], dir[3], rel[3], b[3];

			model_unproject(cam->K, cam->dist, d->u, d->v, xy);
			dir[0] = xy[0];
			dir[1] = xy[1];
			dir[2] = 1;
			if (calib_ray_plane(zero, dir, nrm, c, d->xc))
				continue;
			rel[0] = d->xc[0] - pw[i].t[0];
			rel[1] = d->xc[1] - pw[i].t[1];
			rel[2] = d->xc[2] - pw[i].t[2];
			m3t_mul_v(pw[i].R, rel, b);
			d->xb[0] = b[0];
			d->xb[1] = b[1];
		}
	}
}

/* Corner reprojection RMS of pose i (or of all found poses if i < 0). */
static double corners_rms(const calib_pose_obs *obs, const struct pose_work *pw,
			  size_t n_poses, long only, const calib_capture_desc *desc,
			  const calib_camera *cam)
{
	size_t per, i, k, n = 0;
	double s = 0;

	for (i = 0; i < n_poses; i++) {
		const calib_board *board = calib_obs_board(desc, &obs[i]);

		if (!pw[i].board || (only >= 0 && (size_t)only != i))
			continue;
		per = (size_t)board->cols * (size_t)board->rows;
		for (k = 0; k < per; k++) {
			double xb[3] = { (double)(k % (size_t)board->cols) * board->square_mm,
					 (double)(k / (size_t)board->cols) * board->square_mm, 0 };
			double x[3], uv[2];

			m3_mul_v(pw[i].R, xb, x);
			x[0] += pw[i].t[0];
			x[1] += pw[i].t[1];
			x[2] += pw[i].t[2];
			model_project(cam->K, cam->dist, x, uv);
			s += (uv[0] - obs[i].corners[2 * k]) * (uv[0] - obs[i].corners[2 * k]) +
			     (uv[1] - obs[i].corners[2 * k + 1]) * (uv[1] - obs[i].corners[2 * k + 1]);
			n++;
		}
	}
	return n ? sqrt(s / (double)n) : 0;
}

/* Projector RMS (grid units) over the non-outlier dots of the poses with use[i]. */
static double projector_rms(const struct pose_work *pw, size_t n_poses, const int *use,
			    long only, const struct proj_fit *f)
{
	double s = 0;
	size_t i, j, k = 0;

	for (i = 0; i < n_poses; i++) {
		if (!use[i] || (only >= 0 && (size_t)only != i))
			continue;
		for (j = 0; j < pw[i].n_dot; j++) {
			double g[2];

			if (pw[i].dot[j].outlier)
				continue;
			proj_project(f, pw[i].dot[j].xc, g);
			s += (g[0] - pw[i].dot[j].col) * (g[0] - pw[i].dot[j].col) +
			     (g[1] - pw[i].dot[j].row) * (g[1] - pw[i].dot[j].row);
			k++;
		}
	}
	return k ? sqrt(s / (double)k) : 0;
}

/*
 * The projector from the dots of the poses with use[i] (initial fit), then
 * the joint refinement of camera, board poses and projector against all
 * corners and those dots; the poses' planes and the dots' 3-D points are
 * updated to the refined model. *cam is in/out.
 */
static int solve(const calib_capture_desc *desc, const calib_pose_obs *obs,
		 struct pose_work *pw, size_t n_poses, const int *use, int cam_flags,
		 calib_camera *cam, struct proj_fit *f, double *ba_rms, double *cam_sd,
		 char *err, size_t err_len)
{
	struct ba_problem pb;
	struct ba_dot *dots = NULL;
	const double **corners = NULL;
	const calib_board **boards = NULL;
	double *rv = NULL, *tv = NULL;
	size_t i, j, n = 0, total = 0;
	int rc;

	points_update(pw, n_poses, cam);
	rc = fit_projector(pw, n_poses, use, desc, f, err, err_len);
	if (rc)
		return rc;
	for (i = 0; i < n_poses; i++)
		if (use[i])
			total += pw[i].n_dot;
	dots = malloc((total + 1) * sizeof(*dots));
	corners = calloc(n_poses, sizeof(*corners));
	boards = calloc(n_poses ? n_poses : 1, sizeof(*boards));
	rv = calloc(3 * n_poses, sizeof(double));
	tv = calloc(3 * n_poses, sizeof(double));
	if (!dots || !corners || !boards || !rv || !tv) {
		rc = -ENOMEM;
		calib_set_err(err, err_len, "out of memory");
		goto out;
	}
	for (i = 0; i < n_poses; i++) {
		boards[i] = calib_obs_board(desc, &obs[i]);
		if (!pw[i].board)
			continue;
		corners[i] = obs[i].corners;
		memcpy(rv + 3 * i, pw[i].rv, 3 * sizeof(double));
		memcpy(tv + 3 * i, pw[i].t, 3 * sizeof(double));
		if (!use[i])
			continue;
		for (j = 0; j < pw[i].n_dot; j++) {
			if (pw[i].dot[j].outlier)
				continue;
			dots[n].pose = (int)i;
			dots[n].row = pw[i].dot[j].row;
			dots[n].col = pw[i].dot[j].col;
			dots[n].u = pw[i].dot[j].u;
			dots[n].v = pw[i].dot[j].v;
			n++;
		}
	}
	pb.boards = boards;
	pb.cam_flags = cam_flags;
	pb.n_poses = n_poses;
	pb.corners = corners;
	pb.dots = dots;
	pb.n_dots = n;
	pb.cam_sd = cam_sd;
	rc = calib_bundle_adjust(&pb, cam, rv, tv, f->K, f->dist, f->R, f->t, ba_rms);
	if (rc) {
		calib_set_err(err, err_len, "joint refinement: %s", calib_strerror(rc));
		goto out;
	}
	for (i = 0; i < n_poses; i++) {
		if (!pw[i].board)
			continue;
		memcpy(pw[i].rv, rv + 3 * i, 3 * sizeof(double));
		rodrigues_to_matrix(pw[i].rv, pw[i].R);
		memcpy(pw[i].t, tv + 3 * i, 3 * sizeof(double));
	}
	points_update(pw, n_poses, cam);
	f->rms = projector_rms(pw, n_poses, use, -1, f);
out:
	free(dots);
	free(corners);
	free(boards);
	free(rv);
	free(tv);
	return rc;
}

int calib_station_estimate(const calib_capture_desc *desc, size_t n_poses,
			   const calib_pose_obs *obs, int camera_flags,
			   calib_progress_fn prog, void *ctx,
			   calib_station *out, calib_station_report *rep,
			   char *err, size_t err_len)
{
	size_t n_found = 0, i, j, n_used = 0, n_corner = 0;
	double *corners = NULL, *pitch = NULL;
	const calib_board **boards = NULL;
	size_t *map = NULL;
	struct pose_work *pw = NULL;
	int *use = NULL, rc, hold = -1;
	calib_camera_result cam;
	struct proj_fit fit;
	calib_station st;

	memset(&cam, 0, sizeof(cam));
	memset(rep, 0, sizeof(*rep));
	memset(out, 0, sizeof(*out));
	calib_station_init(&st);
	rep->held_out = -1;
	if (desc->proj_rows < 2 || desc->proj_cols < 2 || desc->marker_row < 0 ||
	    desc->marker_col < 0 || desc->marker_row >= desc->proj_rows ||
	    desc->marker_col >= desc->proj_cols) {
		calib_set_err(err, err_len, "capture: invalid projector grid or marker");
		return -EINVAL;
	}
	rep->pose = calloc(n_poses ? n_poses : 1, sizeof(*rep->pose));
	pw = calloc(n_poses ? n_poses : 1, sizeof(*pw));
	use = calloc(n_poses ? n_poses : 1, sizeof(int));
	map = calloc(n_poses ? n_poses : 1, sizeof(size_t));
	pitch = calloc(n_poses ? n_poses : 1, sizeof(double));
	for (i = 0; i < n_poses; i++) {
		const calib_board *bd = calib_obs_board(desc, &obs[i]);

		n_corner += (size_t)bd->cols * (size_t)bd->rows;
	}
	corners = malloc((n_corner ? n_corner : 1) * 2 * sizeof(double));
	boards = calloc(n_poses ? n_poses : 1, sizeof(*boards));
	if (!rep->pose || !pw || !use || !map || !corners || !pitch || !boards) {
		rc = -ENOMEM;
		calib_set_err(err, err_len, "out of memory");
		goto err;
	}
	rep->n_poses = n_poses;

	/* 1: camera */
	n_corner = 0;
	for (i = 0; i < n_poses; i++) {
		rep->pose[i].n_blobs = obs[i].n_blobs;
		rep->pose[i].camera_only = obs[i].camera_only;
		if (!obs[i].found) {
			warn(rep, "%s: no chessboard found; %s not used", obs[i].name,
			     obs[i].camera_only ? "camera view" : "pose");
			continue;
		}
		boards[n_found] = calib_obs_board(desc, &obs[i]);
		memcpy(corners + 2 * n_corner, obs[i].corners,
		       2 * (size_t)boards[n_found]->cols * (size_t)boards[n_found]->rows *
			       sizeof(double));
		n_corner += (size_t)boards[n_found]->cols * (size_t)boards[n_found]->rows;
		map[n_found++] = i;
	}
	progress(prog, ctx, "camera: %zu of %zu boards found, calibrating", n_found, n_poses);
	rc = calib_camera_estimate_boards(boards, n_found, corners, desc->width, desc->height,
					  camera_flags, &cam, err, err_len);
	if (rc)
		goto err;
	st.camera = cam.camera;
	st.figures.camera_rms_px = cam.rms_px;
	progress(prog, ctx, "camera: RMS %.4f px, fx %.2f fy %.2f cx %.2f cy %.2f", cam.rms_px,
		 cam.camera.K[0], cam.camera.K[4], cam.camera.K[2], cam.camera.K[5]);
	for (j = 0; j < n_found; j++) {
		i = map[j];
		rep->pose[i].board_rms_px = cam.view_rms_px[j];
		if (cam.outlier[j])
			warn(rep, "%s: board reprojection RMS %.3f px is > 3x the median view", obs[i].name,
			     cam.view_rms_px[j]);
		memcpy(pw[i].rv, cam.rvecs + 3 * j, 3 * sizeof(double));
		rodrigues_to_matrix(cam.rvecs + 3 * j, pw[i].R);
		memcpy(pw[i].t, cam.tvecs + 3 * j, 3 * sizeof(double));
		pw[i].board = 1;
		if (obs[i].camera_only) {
			/* corners only: the camera and the joint refinement, no dots */
			const calib_board *bd = calib_obs_board(desc, &obs[i]);
			double cb[3] = { 0.5 * (bd->cols - 1) * bd->square_mm,
					 0.5 * (bd->rows - 1) * bd->square_mm, 0 }, ctr[3];

			m3_mul_v(pw[i].R, cb, ctr);
			rep->pose[i].depth_mm = ctr[2] + pw[i].t[2];
			rep->pose[i].tilt_deg = acos(fmin(1, fabs(pw[i].R[8]))) * 180 / M_PI;
			rep->pose[i].used = 1;
			rep->n_camera_views++;
			continue;
		}
		pw[i].used = 1;
	}
	if (rep->n_camera_views)
		progress(prog, ctx, "camera: %zu of the boards are camera-only views (corners, no dots)",
			 rep->n_camera_views);

	/* 2: per pose, dots in 3-D on the board plane, labelled */
	rep->depth_min_mm = 1e300;
	rep->depth_max_mm = 0;
	for (i = 0; i < n_poses; i++) {
		struct pose_work *p = &pw[i];
		const calib_pose_obs *o = &obs[i];
		double nrm[3], c, *xy = NULL, *uv = NULL, *xc = NULL, spacing = 0, mk = -1;
		double pa[4], margin, ctr[3], cb[3];
		int *lr = NULL, *lc = NULL, marker = -1;
		size_t m = 0, k;
		long nl;

		if (!p->used)
			continue;
		nrm[0] = p->R[2];
		nrm[1] = p->R[5];
		nrm[2] = p->R[8];
		c = v3_dot(nrm, p->t);
		cb[0] = 0.5 * (desc->plain_area_mm[0] + desc->plain_area_mm[2]);
		cb[1] = 0.5 * (desc->plain_area_mm[1] + desc->plain_area_mm[3]);
		cb[2] = 0;
		m3_mul_v(p->R, cb, ctr);
		rep->pose[i].depth_mm = ctr[2] + p->t[2];
		rep->pose[i].tilt_deg = acos(fmin(1, fabs(nrm[2]))) * 180 / M_PI;
		xy = malloc((o->n_blobs + 1) * 2 * sizeof(double));
		uv = malloc((o->n_blobs + 1) * 2 * sizeof(double));
		xc = malloc((o->n_blobs + 1) * 3 * sizeof(double));
		lr = malloc((o->n_blobs + 1) * sizeof(int));
		lc = malloc((o->n_blobs + 1) * sizeof(int));
		if (!xy || !uv || !xc || !lr || !lc) {
			free(xy);
			free(uv);
			free(xc);
			free(lr);
			free(lc);
			rc = -ENOMEM;
			calib_set_err(err, err_len, "out of memory");
			goto err;
		}
		margin = 0.25 * desc->board.square_mm;
		pa[0] = desc->plain_area_mm[0] + margin;
		pa[1] = desc->plain_area_mm[1] + margin;
		pa[2] = desc->plain_area_mm[2] - margin;
		pa[3] = desc->plain_area_mm[3] - margin;
		for (k = 0; k < o->n_blobs; k++) {
			double in[2] = { o->blobs[k].u, o->blobs[k].v }, xyn[2], d[3], zero[3] = { 0, 0, 0 };
			double x[3], rel[3], b[3];

			model_unproject(st.camera.K, st.camera.dist, in[0], in[1], xyn);
			d[0] = xyn[0];
			d[1] = xyn[1];
			d[2] = 1;
			if (calib_ray_plane(zero, d, nrm, c, x))
				continue;
			rel[0] = x[0] - p->t[0];
			rel[1] = x[1] - p->t[1];
			rel[2] = x[2] - p->t[2];
			m3t_mul_v(p->R, rel, b);
			if (b[0] < pa[0] || b[0] > pa[2] || b[1] < pa[1] || b[1] > pa[3])
				continue;
			xy[2 * m] = b[0];
			xy[2 * m + 1] = b[1];
			uv[2 * m] = in[0];
			uv[2 * m + 1] = in[1];
			memcpy(xc + 3 * m, x, sizeof(x));
			if (o->blobs[k].sum > mk) {
				mk = o->blobs[k].sum;
				marker = (int)m;
			}
			m++;
		}
		rep->pose[i].n_on_plain = m;
		nl = marker >= 0 ? label_pose(xy, uv, m, marker, desc, lr, lc, &spacing) : CALIB_E_LABEL;
		if (nl < 0 && nl != CALIB_E_LABEL) {
			free(xy);
			free(uv);
			free(xc);
			free(lr);
			free(lc);
			rc = (int)nl;
			calib_set_err(err, err_len, "%s: labelling: %s", o->name, calib_strerror(rc));
			goto err;
		}
		if (nl < 20) {
			warn(rep, "%s: %zu dots on the plain area, %ld labelled from the marker; pose not used for the projector",
			     o->name, m, nl < 0 ? 0L : nl);
			p->used = 0;
		} else {
			p->dot = malloc((size_t)nl * sizeof(*p->dot));
			if (!p->dot) {
				free(xy);
				free(uv);
				free(xc);
				free(lr);
				free(lc);
				rc = -ENOMEM;
				calib_set_err(err, err_len, "out of memory");
				goto err;
			}
			for (k = 0; k < m; k++) {
				struct ldot *d;
				if (lr[k] < 0)
					continue;
				d = &p->dot[p->n_dot++];
				d->row = lr[k];
				d->col = lc[k];
				d->u = uv[2 * k];
				d->v = uv[2 * k + 1];
				memcpy(d->xc, xc + 3 * k, sizeof(d->xc));
				d->xb[0] = xy[2 * k];
				d->xb[1] = xy[2 * k + 1];
				d->outlier = 0;
			}
			/* dot pitch in the image: board spacing -> pixels at this depth */
			pitch[n_used] = spacing * st.camera.K[0] / rep->pose[i].depth_mm;
			n_used++;
			use[i] = 1;
			rep->pose[i].used = 1;
			rep->pose[i].n_labelled = p->n_dot;
			rep->depth_min_mm = fmin(rep->depth_min_mm, rep->pose[i].depth_mm);
			rep->depth_max_mm = fmax(rep->depth_max_mm, rep->pose[i].depth_mm);
			rep->tilt_max_deg = fmax(rep->tilt_max_deg, rep->pose[i].tilt_deg);
		}
		progress(prog, ctx, "%s: depth %.0f mm, tilt %.1f deg, %zu blobs, %zu on the plain area, %zu labelled",
			 o->name, rep->pose[i].depth_mm, rep->pose[i].tilt_deg, o->n_blobs, m, p->n_dot);
		free(xy);
		free(uv);
		free(xc);
		free(lr);
		free(lc);
	}
	if (n_used < 3) {
		rc = CALIB_E_DATA;
		calib_set_err(err, err_len, "%zu poses with labelled dots: at least 3 needed", n_used);
		goto err;
	}
	rep->dot_pitch_px = calib_median(pitch, n_used);
	if (n_used < 6)
		warn(rep, "only %zu usable poses: use at least 6 (10 to 20 recommended)", n_used);
	{
		double mean = 0.5 * (rep->depth_min_mm + rep->depth_max_mm);
		if (rep->depth_max_mm - rep->depth_min_mm < 0.15 * mean)
			warn(rep, "poses too similar: depths %.0f..%.0f mm; spread them over the working range (>= 15 %% of the distance)",
			     rep->depth_min_mm, rep->depth_max_mm);
	}
	if (rep->tilt_max_deg < 10)
		warn(rep, "poses too similar: board tilt at most %.1f deg; tilt it by 15-40 deg in some poses",
		     rep->tilt_max_deg);

	/* 3: hold-out evaluation (only with enough poses to spare one) */
	if (n_used >= 4) {
		double best = 1e300, med_depth, ba_rms;
		double *dep = malloc(n_used * sizeof(double));
		struct pose_work *save = malloc(n_poses * sizeof(*save));
		size_t q = 0;

		if (!dep || !save) {
			free(dep);
			free(save);
			rc = -ENOMEM;
			goto err;
		}
		memcpy(save, pw, n_poses * sizeof(*save)); /* poses (dot arrays shared) */
		for (i = 0; i < n_poses; i++)
			if (use[i])
				dep[q++] = rep->pose[i].depth_mm;
		med_depth = calib_median(dep, q);
		free(dep);
		for (i = 0; i < n_poses; i++)
			if (use[i] && fabs(rep->pose[i].depth_mm - med_depth) < best) {
				best = fabs(rep->pose[i].depth_mm - med_depth);
				hold = (int)i;
			}
		use[hold] = 0;
		progress(prog, ctx, "hold-out: fitting without the dots of %s", obs[hold].name);
		rc = solve(desc, obs, pw, n_poses, use, camera_flags, &st.camera, &fit, &ba_rms,
			   NULL, err, err_len);
		if (rc) {
			free(save);
			goto err;
		}
		station_fill(&st, desc, &fit);
		{
			size_t nv, nm, nr;
			rc = build_rays(&st, pw, n_poses, use, desc, &fit, &nv);
			if (rc) {
				free(save);
				goto err;
			}
			holdout_errors(&st, &pw[hold], &st.figures.holdout_model_mm,
				       &st.figures.holdout_rays_mm, &nm, &nr);
			progress(prog, ctx, "hold-out %s: 3-D RMS %.3f mm (model, %zu dots), %.3f mm (ray table, %zu dots)",
				 obs[hold].name, st.figures.holdout_model_mm, nm,
				 st.figures.holdout_rays_mm, nr);
		}
		/* restart the final fit from the camera-only solution */
		for (i = 0; i < n_poses; i++) {
			memcpy(pw[i].rv, save[i].rv, sizeof(save[i].rv));
			memcpy(pw[i].R, save[i].R, sizeof(save[i].R));
			memcpy(pw[i].t, save[i].t, sizeof(save[i].t));
		}
		free(save);
		st.camera = cam.camera;
		use[hold] = 1;
		rep->held_out = hold;
		rep->pose[hold].held_out = 1;
	} else {
		warn(rep, "fewer than 4 usable poses: no hold-out evaluation");
	}

	/* 4: the final model from all poses */
	progress(prog, ctx, "joint refinement of camera, %zu board poses and projector", n_found);
	{
		double ba_rms;

		rc = solve(desc, obs, pw, n_poses, use, camera_flags, &st.camera, &fit, &ba_rms,
			   rep->camera_sd_px, err, err_len);
		if (rc)
			goto err;
		progress(prog, ctx, "joint refinement: RMS %.4f px over corners and dots", ba_rms);
		progress(prog, ctx, "camera standard errors: fx %.2f fy %.2f cx %.2f cy %.2f px",
			 rep->camera_sd_px[0], rep->camera_sd_px[1], rep->camera_sd_px[2],
			 rep->camera_sd_px[3]);
	}
	/*
	 * The principal point's uncertainty turns the whole station frame by
	 * sd / fx, which no residual and no hold-out pose can see: warn when it
	 * moves a point at the middle depth of the poses by more than 0.1 mm
	 * (1 sigma).
	 */
	{
		double sd = fmax(rep->camera_sd_px[2], rep->camera_sd_px[3]);
		double z = 0.5 * (rep->depth_min_mm + rep->depth_max_mm);
		double mm = sd / st.camera.K[0] * z;

		if (sd > 0 && mm > 0.1)
			warn(rep, "principal point uncertain: cx +-%.2f px, cy +-%.2f px (1 sigma), the station frame +-%.2f mrad, +-%.2f mm at %.0f mm; add chessboard views over the whole image (capture.json camera_poses), more poses or a larger board",
			     rep->camera_sd_px[2], rep->camera_sd_px[3], 1e3 * sd / st.camera.K[0], mm, z);
	}
	station_fill(&st, desc, &fit);
	rc = build_rays(&st, pw, n_poses, use, desc, &fit, &rep->n_rays_valid);
	if (rc)
		goto err;
	st.figures.camera_rms_px = corners_rms(obs, pw, n_poses, -1, desc, &st.camera);
	for (i = 0; i < n_poses; i++)
		if (pw[i].board)
			rep->pose[i].board_rms_px =
				corners_rms(obs, pw, n_poses, (long)i, desc, &st.camera);
	st.figures.n_poses = (int)n_used;
	st.figures.camera_cx_sd_px = fmax(rep->camera_sd_px[2], 0);
	st.figures.camera_cy_sd_px = fmax(rep->camera_sd_px[3], 0);
	st.figures.projector_rms = fit.rms;
	st.figures.projector_rms_px = fit.rms * rep->dot_pitch_px;
	for (i = 0; i < n_poses; i++) {
		if (use[i]) {
			rep->pose[i].proj_rms = projector_rms(pw, n_poses, use, (long)i, &fit);
			for (j = 0; j < pw[i].n_dot; j++)
				rep->pose[i].n_rejected += pw[i].dot[j].outlier != 0;
		}
		if (pw[i].board) {
			rep->pose[i].board_found = 1;
			memcpy(rep->pose[i].board_R, pw[i].R, sizeof(pw[i].R));
			memcpy(rep->pose[i].board_t, pw[i].t, sizeof(pw[i].t));
		}
	}
	progress(prog, ctx, "camera: RMS %.4f px, fx %.2f fy %.2f cx %.2f cy %.2f (refined)",
		 st.figures.camera_rms_px, st.camera.K[0], st.camera.K[4], st.camera.K[2],
		 st.camera.K[5]);
	progress(prog, ctx, "projector: RMS %.4f grid units (%.3f camera px at %.1f px per dot), %zu rays in the table",
		 fit.rms, st.figures.projector_rms_px, rep->dot_pitch_px, rep->n_rays_valid);

	for (i = 0; i < n_poses; i++)
		free(pw[i].dot);
	free(pw);
	free(use);
	free(map);
	free(pitch);
	free(corners);
	free(boards);
	calib_camera_result_free(&cam);
	*out = st;
	return 0;
err:
	if (pw)
		for (i = 0; i < n_poses; i++)
			free(pw[i].dot);
	free(pw);
	free(use);
	free(map);
	free(pitch);
	free(corners);
	free(boards);
	calib_camera_result_free(&cam);
	calib_station_free(&st);
	calib_station_report_free(rep);
	return rc;
}
