/*
 * reconstruct: labelling, triangulation, segmentation.
 *
 * 1. Candidates (the epipolar constraint over the working depth range):
 *    the camera ray of each dot, sampled from depth_min to depth_max, is
 *    projected into the projector's grid; every grid node within a
 *    fraction of a dot of that curve is tried with its own (ray-table)
 *    projector ray, and kept if the rays miss by at most max_miss_mm at a
 *    depth inside the range. A dot with one candidate is unambiguous.
 * 2. Growth from the reference marker over the grid (breadth first): for
 *    each labelled dot, each grid neighbour is predicted in the image at
 *    the depth extrapolated from the lattice, and the dots found there
 *    must carry that label as a candidate at a depth within max_step_mm
 *    of the prediction. One fit: labelled; two: ambiguous, left. A dot
 *    with several candidates over the whole range needs two labelled
 *    grid neighbours that agree with it (a wall dot that happens to lie
 *    on a boundary dot's epipolar line has only one).
 * 3. Checks: a labelled dot that equally fits another free label in the
 *    lattice is dropped (ambiguous); dots linked to fewer than two
 *    lattice neighbours are dropped; the subject is the lattice component
 *    of the marker (links between grid neighbours with a depth step of at
 *    most max_step_mm); the rest is detached (the wall, stray blobs).
 */
#include "reconstruct/internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/*
 * Samples of a camera ray over the depth range, evenly spaced in inverse
 * depth (so evenly along its image in the grid). The image of a 3-D line
 * is a straight line but for the projector's distortion: on the fixtures'
 * calibration the curve leaves the chord of the whole range by 0.014 grid
 * units at most, so two chords stay within a few thousandths of it, far
 * inside GRID_TOL (and the rays' miss decides the candidates anyway).
 */
#define N_SAMPLES 3
#define GRID_TOL 0.2      /* grid units from the projected camera ray */
_Static_assert(GRID_TOL < 0.25, "seg_nodes takes one node per step along the major axis");

static const int nb4[4][2] = { { 0, 1 }, { 1, 0 }, { 0, -1 }, { -1, 0 } };

/* The dot labelled with grid neighbour k (nb4) of label (r, c); -1 if none. */
static inline int32_t nb_dot(const rec_session *s, int r, int c, int k)
{
	const int rr = r + nb4[k][0], cc = c + nb4[k][1];

	if (rr < 0 || rr >= s->rows || cc < 0 || cc >= s->cols)
		return -1;
	return s->label_dot[(size_t)rr * s->cols + cc];
}

/* A station-frame ray (o, d) into the camera frame, into q[0..5]. */
static void ray_to_camera(const calib_station *st, const double o[3],
			  const double d[3], double q[6])
{
	double o1[3] = { o[0] + d[0], o[1] + d[1], o[2] + d[2] };
	int k;

	calib_station_to_camera(st, o, q);
	calib_station_to_camera(st, o1, q + 3);
	for (k = 0; k < 3; k++)
		q[3 + k] -= q[k];
}

int rec_label_alloc(rec_session *s)
{
	const calib_station *st = s->st;
	size_t i, cap = s->dot_cap;
	int ret;

	s->rows = st->projector.rows;
	s->cols = st->projector.cols;
	s->n_labels = (size_t)s->rows * s->cols;
	s->pray = calloc(s->n_labels * 6, sizeof(*s->pray));
	s->pray_ok = calloc(s->n_labels, 1);
	s->pray_c = calloc(s->n_labels * 6, sizeof(*s->pray_c));
	s->pray_c_ok = calloc(s->n_labels, 1);
	s->label_dot = calloc(s->n_labels, sizeof(*s->label_dot));
	s->label_depth = calloc(s->n_labels, sizeof(*s->label_depth));
	s->cray = calloc(cap * 6, sizeof(*s->cray));
	s->cray_ok = calloc(cap, 1);
	s->comp_of = calloc(cap, sizeof(*s->comp_of));
	s->dot_depth = calloc(cap, sizeof(*s->dot_depth));
	s->dot_miss = calloc(cap, sizeof(*s->dot_miss));
	s->dot_xyz = calloc(cap * 3, sizeof(*s->dot_xyz));
	s->queue = calloc(cap, sizeof(*s->queue));
	s->cand = calloc(cap * REC_MAX_CAND, sizeof(*s->cand));
	s->hyp_label = calloc(cap, sizeof(*s->hyp_label));
	s->hyp_ok = calloc(cap, sizeof(*s->hyp_ok));
	s->flux_dirty = calloc(cap, sizeof(*s->flux_dirty));
	s->n_cand = calloc(cap, 1);
	s->miss_region = calloc((size_t)((s->rows + 7) / 8 + 1) * ((s->cols + 7) / 8 + 1),
				sizeof(*s->miss_region));
	if (!s->pray || !s->pray_ok || !s->pray_c || !s->pray_c_ok ||
	    !s->label_dot || !s->label_depth ||
	    !s->cray || !s->cray_ok || !s->comp_of || !s->dot_depth || !s->dot_miss ||
	    !s->dot_xyz || !s->queue || !s->cand || !s->hyp_label || !s->hyp_ok || !s->flux_dirty || !s->n_cand || !s->miss_region)
		return -ENOMEM;
	/*
	 * The ray table where it is valid, if the calibration found it better
	 * than the projector model on its held-out pose (auto), or as told.
	 */
	s->use_rays = s->o.ray_table > 0 ||
		      (s->o.ray_table < 0 && st->rays &&
		       st->figures.holdout_rays_mm > 0 &&
		       (!(st->figures.holdout_model_mm > 0) ||
			st->figures.holdout_rays_mm < st->figures.holdout_model_mm));
	for (i = 0; i < s->n_labels; i++) {
		int r = (int)(i / s->cols), c = (int)(i % s->cols);
		double o[3], d[3];

		/* triangulation's rays, camera frame (depth is z there) */
		if (s->use_rays)
			ret = calib_projector_ray(st, r, c, o, d);
		else
			ret = calib_projector_ray_model(st, r, c, o, d);
		s->pray_ok[i] = ret == 0;
		if (!ret)
			ray_to_camera(st, o, d, s->pray + 6 * i);
		/*
		 * Predictions (calib_dot_predict's ray: the table where valid,
		 * else the model), kept in the camera frame where depth is z
		 */
		s->pray_c_ok[i] = calib_projector_ray(st, r, c, o, d) == 0;
		if (s->pray_c_ok[i])
			ray_to_camera(st, o, d, s->pray_c + 6 * i);
	}
	if (s->st->projector.marker_row < 0 ||
	    s->st->projector.marker_row >= s->rows ||
	    s->st->projector.marker_col < 0 ||
	    s->st->projector.marker_col >= s->cols)
		return CALIB_E_DOT;
	return 0;
}

void rec_label_free(rec_session *s)
{
	free(s->pray);
	free(s->pray_ok);
	free(s->pray_c);
	free(s->pray_c_ok);
	free(s->label_dot);
	free(s->label_depth);
	free(s->cray);
	free(s->cray_ok);
	free(s->comp_of);
	free(s->dot_depth);
	free(s->dot_miss);
	free(s->dot_xyz);
	free(s->queue);
	free(s->cand);
	free(s->hyp_label);
	free(s->hyp_ok);
	free(s->flux_dirty);
	free(s->n_cand);
	free(s->miss_region);
}

/* A camera-frame point to projector grid coordinates (col, row). */
static int proj_grid(const calib_projector *p, const double xc[3], double *col,
		     double *row)
{
	const double *R = p->R, *t = p->t, *k = p->dist, *K = p->K;
	double X = R[0] * xc[0] + R[1] * xc[1] + R[2] * xc[2] + t[0];
	double Y = R[3] * xc[0] + R[4] * xc[1] + R[5] * xc[2] + t[1];
	double Z = R[6] * xc[0] + R[7] * xc[1] + R[8] * xc[2] + t[2];
	double x, y, r2, rad, xd, yd;

	if (Z <= 1e-9)
		return -1;
	x = X / Z;
	y = Y / Z;
	r2 = x * x + y * y;
	rad = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
	xd = x * rad + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
	yd = y * rad + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
	*col = K[0] * xd + K[1] * yd + K[2];
	*row = K[4] * yd + K[5];
	return 0;
}

/*
 * Where label l appears in the image at camera depth z (calib_dot_predict
 * on the session's camera-frame rays). 0, or -1 out of reach.
 */
static int predict(const rec_session *s, size_t l, double z, double uv[2])
{
	const double *o = s->pray_c + 6 * l, *d = o + 3;
	double t, x[3];

	if (!s->pray_c_ok[l] || fabs(d[2]) < 1e-12 || !(z > 0))
		return -1;
	t = (z - o[2]) / d[2];
	if (t < 0)
		return -1;
	x[0] = o[0] + t * d[0];
	x[1] = o[1] + t * d[1];
	x[2] = z;
	return calib_camera_project(&s->st->camera, x, uv);
}

/*
 * The camera ray of dot i (camera frame: from the origin through the
 * undistorted pixel, unit direction), computed when first needed.
 */
static const double *cam_ray(rec_session *s, size_t i)
{
	if (!s->cray_ok[i]) {
		const double *K = s->st->camera.K;
		double uv[2] = { s->dots[i].u, s->dots[i].v }, *q = s->cray + 6 * i;
		double y, x, n;

		calib_camera_undistort(&s->st->camera, uv, 1, uv);
		y = (uv[1] - K[5]) / K[4];
		x = (uv[0] - K[2] - K[1] * y) / K[0];
		n = sqrt(x * x + y * y + 1);
		q[0] = q[1] = q[2] = 0;
		q[3] = x / n;
		q[4] = y / n;
		q[5] = 1 / n;
		s->cray_ok[i] = 1;
	}
	return s->cray + 6 * i;
}

/* Triangulates dot i with label l: miss (mm, < 0 if parallel), depth, xyz. */
static double tri(rec_session *s, size_t i, size_t l, double *depth,
		  double xs[3])
{
	const double *c = cam_ray(s, i);
	double x[3], miss;

	miss = rec_rays_midpoint(c, c + 3, s->pray + 6 * l, s->pray + 6 * l + 3, x);
	if (miss < 0)
		return -1;
	*depth = x[2];
	if (xs)
		calib_camera_to_station(s->st, x, xs);
	return miss;
}

static void cand_add(rec_session *s, size_t i, int32_t label, float depth,
		     float miss)
{
	struct rec_cand *c = s->cand + i * REC_MAX_CAND;
	int n = s->n_cand[i], k;

	for (k = 0; k < n; k++)
		if (c[k].label == label)
			return;
	if (n == REC_MAX_CAND) {
		/* keep the closest fits */
		int worst = 0;

		for (k = 1; k < n; k++)
			if (c[k].miss > c[worst].miss)
				worst = k;
		if (c[worst].miss <= miss)
			return;
		k = worst;
	} else {
		k = n;
		s->n_cand[i] = (uint8_t)(n + 1);
	}
	c[k].label = label;
	c[k].depth = depth;
	c[k].miss = miss;
}

#define CAND_LAZY 0xff /* n_cand: candidates not computed yet */

/* Camera rays and candidates are computed when first needed. */
static void camera_rays(rec_session *s)
{
	size_t i;

	for (i = 0; i < s->n_dots; i++) {
		s->cray_ok[i] = 0;
		s->n_cand[i] = CAND_LAZY;
		s->hyp_label[i] = -1;
		s->flux_dirty[i] = 1;
	}
}

#define SEEN_MAX 4 /* labels tried last, for the nodes two segments share */

/*
 * Do the rays of dot i and label l meet within max_miss_mm at a depth
 * inside the working range? 1 and *c (label, depth, miss), or 0. The one
 * test behind a dot's candidate list and behind the single-label
 * question (cand_get).
 */
static int cand_test(rec_session *s, size_t i, size_t l, struct rec_cand *c)
{
	double depth = 0, miss;

	if (!s->pray_ok[l])
		return 0;
	cam_ray(s, i);
	{
		/*
		 * The distance of the two lines first, |w . (d1 x d2)| / |d1 x
		 * d2|: most nodes near the epipolar curve miss by far more
		 */
		const double *o1 = s->cray + 6 * i, *d1 = o1 + 3;
		const double *o2 = s->pray + 6 * l, *d2 = o2 + 3;
		double n0 = d1[1] * d2[2] - d1[2] * d2[1];
		double n1 = d1[2] * d2[0] - d1[0] * d2[2];
		double n2 = d1[0] * d2[1] - d1[1] * d2[0];
		double wn = (o1[0] - o2[0]) * n0 + (o1[1] - o2[1]) * n1 +
			    (o1[2] - o2[2]) * n2;
		double nn = n0 * n0 + n1 * n1 + n2 * n2;

		/* 1.5: margin for the rounding of either formula */
		if (wn * wn > 1.5 * s->o.max_miss_mm * s->o.max_miss_mm * nn)
			return 0;
	}
	miss = tri(s, i, l, &depth, NULL);
	if (miss < 0 || miss > s->o.max_miss_mm || depth < s->o.depth_min ||
	    depth > s->o.depth_max)
		return 0;
	c->label = (int32_t)l;
	c->depth = (float)depth;
	c->miss = (float)miss;
	return 1;
}

/* Label l as a candidate of dot i if its rays meet within the working range. */
static void node_try(rec_session *s, size_t i, size_t l, int32_t *seen,
		     int *n_seen)
{
	struct rec_cand c;
	int k;

	for (k = 0; k < *n_seen && k < SEEN_MAX; k++)
		if (seen[k] == (int32_t)l)
			return;
	seen[*n_seen % SEEN_MAX] = (int32_t)l;
	(*n_seen)++;
	if (cand_test(s, i, l, &c))
		cand_add(s, i, c.label, c.depth, c.miss);
}

/*
 * The grid nodes within GRID_TOL of the segment (pc, pr) - (gc, gr), tried
 * as candidates of dot i. Scanned along the segment's major axis a: at an
 * integer a, the nodes near the segment lie within GRID_TOL (1 + |slope|)
 * of the segment's minor coordinate there (a clamped to the segment),
 * which leaves one or two nodes to measure exactly.
 */
static void seg_nodes(rec_session *s, size_t i, double pc, double pr,
		      double gc, double gr, int32_t *seen, int *n_seen)
{
	const double ex = gc - pc, ey = gr - pr, L2 = ex * ex + ey * ey;
	const double inv_L2 = L2 > 0 ? 1 / L2 : 0;
	const int horiz = fabs(ex) >= fabs(ey);
	/* major axis a, minor axis b */
	const double a0 = horiz ? pc : pr, a1 = horiz ? gc : gr;
	const double b0 = horiz ? pr : pc;
	const double m = a1 != a0 ? (horiz ? ey / ex : ex / ey) : 0;
	const double wb = GRID_TOL * (1 + fabs(m));
	const int na = horiz ? s->cols : s->rows, nb = horiz ? s->rows : s->cols;
	const double lo = a0 < a1 ? a0 : a1, hi = a0 < a1 ? a1 : a0;
	int ia0 = rec_iceil(lo - GRID_TOL), ia1 = rec_ifloor(hi + GRID_TOL), ia;

	if (ia0 < 0)
		ia0 = 0;
	if (ia1 > na - 1)
		ia1 = na - 1;
	for (ia = ia0; ia <= ia1; ia++) {
		const double ac = ia < lo ? lo : ia > hi ? hi : ia;
		const double bc = b0 + (ac - a0) * m;
		/*
		 * |m| <= 1 puts wb <= 2 GRID_TOL < 1/2: the nearest integer
		 * is the only one that can lie within wb of bc
		 */
		const int ib = rec_iround(bc);
		int q, r;
		double t, dx, dy;

		if (fabs(ib - bc) > wb || ib < 0 || ib > nb - 1)
			continue;
		q = horiz ? ia : ib;
		r = horiz ? ib : ia;
		t = ((q - pc) * ex + (r - pr) * ey) * inv_L2;
		t = t < 0 ? 0 : t > 1 ? 1 : t;
		dx = pc + t * ex - q;
		dy = pr + t * ey - r;
		if (dx * dx + dy * dy > GRID_TOL * GRID_TOL)
			continue;
		node_try(s, i, (size_t)r * s->cols + q, seen, n_seen);
	}
}

/* Step 1 for dot i: its candidate labels over the working range. */
static void dot_cands(rec_session *s, size_t i)
{
	const calib_station *st = s->st;
	const calib_projector *p = &st->projector;
	const double *c0, *dc;
	double pc = 0, pr = 0;
	int32_t seen[SEEN_MAX];
	int k, have = 0, n_seen = 0;

	if (s->n_cand[i] != CAND_LAZY)
		return;
	s->n_cand[i] = 0;
	c0 = cam_ray(s, i);
	dc = c0 + 3;
	if (dc[2] <= 1e-9)
		return;
	for (k = 0; k < N_SAMPLES; k++) {
		double z = 1.0 / (1.0 / s->o.depth_min +
				  (1.0 / s->o.depth_max - 1.0 / s->o.depth_min) *
					  k / (N_SAMPLES - 1));
		double sc = (z - c0[2]) / dc[2], xc[3], gc, gr;

		xc[0] = c0[0] + sc * dc[0];
		xc[1] = c0[1] + sc * dc[1];
		xc[2] = z;
		if (proj_grid(p, xc, &gc, &gr)) {
			have = 0;
			continue;
		}
		if (!have) {
			pc = gc;
			pr = gr;
			have = 1;
			if (k < N_SAMPLES - 1)
				continue;
		}
		seg_nodes(s, i, pc, pr, gc, gr, seen, &n_seen);
		pc = gc;
		pr = gr;
	}
}

/*
 * Is `label` a candidate of dot i? 1 and *out, or 0. From the dot's list
 * when it has one; otherwise by the list's own test on that label alone
 * (the list is made only for the dots whose alternatives are weighed:
 * best_hypothesis). The two agree: the list holds every label that passes
 * the test (the scan's corridor, GRID_TOL, is several times wider than
 * the widest fit) up to REC_MAX_CAND of them.
 */
static int cand_get(rec_session *s, size_t i, int32_t label,
		    struct rec_cand *out)
{
	const struct rec_cand *c = s->cand + i * REC_MAX_CAND;
	int k;

	if (s->n_cand[i] == CAND_LAZY)
		return cand_test(s, i, (size_t)label, out);
	for (k = 0; k < s->n_cand[i]; k++)
		if (c[k].label == label) {
			*out = c[k];
			return 1;
		}
	return 0;
}

/* Is label l labelled at a depth within step of z? */
static inline int support_at(const rec_session *s, size_t l, double z,
			     double step)
{
	return s->label_dot[l] >= 0 && fabs(s->label_depth[l] - z) <= step;
}

/* Labelled grid neighbours of label (r, c) whose depth is within step of z. */
static int support(const rec_session *s, int r, int c, double z)
{
	const size_t l = (size_t)r * s->cols + c, cols = (size_t)s->cols;
	const double step = s->o.max_step_mm;

	/* the order of nb4: (r, c + 1), (r + 1, c), (r, c - 1), (r - 1, c) */
	return (c + 1 < s->cols && support_at(s, l + 1, z, step)) +
	       (r + 1 < s->rows && support_at(s, l + cols, z, step)) +
	       (c > 0 && support_at(s, l - 1, z, step)) +
	       (r > 0 && support_at(s, l - cols, z, step));
}

/* Is a dot (not `skip`) within rad of (u, v) carrying `label` at a depth within step of z? */
static int fits_at(rec_session *s, double u, double v, double rad,
		   int32_t label, double z, int32_t skip)
{
	const struct rec_cells b = rec_cells_near(s, u, v, rad);
	int gx, gy;

	for (gy = b.y0; gy <= b.y1; gy++)
		for (gx = b.x0; gx <= b.x1; gx++) {
			int32_t j;

			for (j = s->ghead[gy * s->gw + gx]; j >= 0; j = s->gnext[j]) {
				struct rec_cand cd;
				double du = s->dots[j].u - u, dv = s->dots[j].v - v;

				if (j == skip || du * du + dv * dv > rad * rad)
					continue;
				if (!cand_get(s, (size_t)j, label, &cd))
					continue;
				if (fabs(cd.depth - z) <= s->o.max_step_mm)
					return 1;
			}
		}
	return 0;
}

/*
 * Lattice support of the hypothesis "dot j is label l at depth z": how
 * many of l's four grid neighbours appear where the lattice puts them
 * (predicted at depth z), as a dot carrying that label near that depth.
 * Needs no labels, so it judges a dot's alternatives fairly.
 */
static int lattice_count(rec_session *s, int32_t j, int32_t l, double z,
			 int need)
{
	int r = l / s->cols, c = l % s->cols, k, n = 0;
	double uv0[2];

	if (predict(s, (size_t)r * s->cols + c, z, uv0))
		return 0;
	/* need < 0: the whole count; else only until it is >= need or cannot be */
	for (k = 0; k < 4 && (need < 0 || (n < need && n + 4 - k >= need)); k++) {
		int rr = r + nb4[k][0], cc = c + nb4[k][1];
		double uv[2], rad;

		if (rr < 0 || rr >= s->rows || cc < 0 || cc >= s->cols)
			continue;
		if (predict(s, (size_t)rr * s->cols + cc, z, uv))
			continue;
		rad = s->o.search_px > 0 ? s->o.search_px :
					   0.45 * sqrt((uv[0] - uv0[0]) * (uv[0] - uv0[0]) +
							       (uv[1] - uv0[1]) * (uv[1] - uv0[1]));
		if (rad < 2)
			rad = 2;
		n += fits_at(s, uv[0], uv[1], rad, rr * s->cols + cc, z, j);
	}
	return n;
}

static int lattice_support(rec_session *s, int32_t j, int32_t l, double z)
{
	return lattice_count(s, j, l, z, -1);
}

/* Does the hypothesis have a lattice support of at least `need`? */
static int lattice_reaches(rec_session *s, int32_t j, int32_t l, double z,
			   int need)
{
	return need <= 0 || lattice_count(s, j, l, z, need) >= need;
}

/*
 * Does dot j as label l beat every other candidate of j on lattice
 * support? 1 yes, 0 no (ambiguous).
 */
static int hypothesis_weigh(rec_session *s, int32_t j, int32_t l)
{
	const struct rec_cand *c = s->cand + (size_t)j * REC_MAX_CAND;
	struct rec_cand me;
	int k, mine;

	dot_cands(s, (size_t)j);
	if (!cand_get(s, (size_t)j, l, &me))
		return 0;
	if (s->n_cand[j] <= 1)
		return 1;
	mine = lattice_support(s, j, l, me.depth);
	if (mine >= 3)
		return 1;
	for (k = 0; k < s->n_cand[j]; k++) {
		if (c[k].label == l)
			continue;
		if (lattice_reaches(s, j, c[k].label, c[k].depth, mine))
			return 0;
	}
	return 1;
}

/*
 * best_hypothesis, kept per dot for its last label: the verdict needs no
 * labels (lattice_support), so asking again (the growth's later passes,
 * the final check) gives the same answer.
 */
static int best_hypothesis(rec_session *s, int32_t j, int32_t l)
{
	if (s->hyp_label[j] != l) {
		s->hyp_ok[j] = (uint8_t)hypothesis_weigh(s, j, l);
		s->hyp_label[j] = l;
	}
	return s->hyp_ok[j];
}

static void assign(rec_session *s, size_t i, size_t l, double depth)
{
	double x[3];

	s->dot_miss[i] = (float)tri(s, i, l, &depth, x);
	s->dot_depth[i] = (float)depth;
	memcpy(s->dot_xyz + 3 * i, x, sizeof(x));
	s->label_dot[l] = (int32_t)i;
	s->label_depth[l] = (float)depth;
	s->dots[i].row = (int32_t)(l / s->cols);
	s->dots[i].col = (int32_t)(l % s->cols);
	s->dots[i].status = REC_DOT_POINT;
}

static void unassign(rec_session *s, size_t i, int status)
{
	const int r = s->dots[i].row, c = s->dots[i].col;
	int k;

	if (r >= 0) {
		s->label_dot[(size_t)r * s->cols + c] = -1;
		/* the grid neighbours' brightness check has a new input */
		for (k = 0; k < 4; k++) {
			const int32_t j = nb_dot(s, r, c, k);

			if (j >= 0)
				s->flux_dirty[j] = 1;
		}
	}
	s->dots[i].row = s->dots[i].col = -1;
	s->dots[i].status = status;
}

/*
 * Probes grid neighbour (r, c) of labelled dot i. Returns the dot labelled
 * (>= 0) or -1.
 */
static int32_t probe(rec_session *s, size_t i, int r, int c, int dr, int dc)
{
	const int rn = r + dr, cn = c + dc;
	size_t ln, lp;
	double zd = s->dot_depth[i], zp, uv[2], rad, step;
	int32_t best = -1, found = 0;
	double best_dz = 1e30;
	struct rec_cand best_cd = { 0, 0, 0 };
	struct rec_cells b;
	int gx, gy;

	if (rn < 0 || rn >= s->rows || cn < 0 || cn >= s->cols)
		return -1;
	ln = (size_t)rn * s->cols + cn;
	if (s->label_dot[ln] >= 0 || !s->pray_ok[ln])
		return -1;
	zp = zd;
	if (r - dr >= 0 && r - dr < s->rows && c - dc >= 0 && c - dc < s->cols) {
		lp = (size_t)(r - dr) * s->cols + (c - dc);
		if (s->label_dot[lp] >= 0) {
			double dz = zd - s->label_depth[lp];

			if (dz > s->o.max_step_mm)
				dz = s->o.max_step_mm;
			if (dz < -s->o.max_step_mm)
				dz = -s->o.max_step_mm;
			zp = zd + dz;
		}
	}
	if (predict(s, ln, zp, uv))
		return -1;
	step = sqrt((uv[0] - s->dots[i].u) * (uv[0] - s->dots[i].u) +
		    (uv[1] - s->dots[i].v) * (uv[1] - s->dots[i].v));
	rad = s->o.search_px > 0 ? s->o.search_px : 0.45 * step;
	if (rad < 2)
		rad = 2;
	b = rec_cells_near(s, uv[0], uv[1], rad);
	for (gy = b.y0; gy <= b.y1; gy++)
		for (gx = b.x0; gx <= b.x1; gx++) {
			int32_t j;

			for (j = s->ghead[gy * s->gw + gx]; j >= 0; j = s->gnext[j]) {
				const rec_dot *d = &s->dots[j];
				struct rec_cand cd;
				double dz;

				if ((d->u - uv[0]) * (d->u - uv[0]) +
					    (d->v - uv[1]) * (d->v - uv[1]) > rad * rad ||
				    d->row >= 0)
					continue;
				if (s->dots[j].status == REC_DOT_DETACHED)
					s->dots[j].status = REC_DOT_UNLABELLED;
				if (!cand_get(s, (size_t)j, (int32_t)ln, &cd)) {
					double depth = 0, miss = tri(s, (size_t)j, ln, &depth, NULL);

					if (miss > s->o.max_miss_mm &&
					    fabs(depth - zp) <= s->o.max_step_mm &&
					    s->dots[j].status == REC_DOT_UNLABELLED)
						s->dots[j].status = REC_DOT_MISS;
					continue;
				}
				dz = fabs(cd.depth - zp);
				if (dz > s->o.max_step_mm)
					continue;
				found++;
				if (dz < best_dz) {
					best_dz = dz;
					best = j;
					best_cd = cd;
				}
			}
		}
	if (found > 1) {
		if (best >= 0)
			s->dots[best].status = REC_DOT_AMBIGUOUS;
		return -1;
	}
	if (best < 0)
		return -1;
	/* two labelled neighbours agree already: no need to weigh aliases */
	if (support(s, rn, cn, best_cd.depth) < 2 &&
	    !best_hypothesis(s, best, (int32_t)ln)) {
		s->dots[best].status = REC_DOT_AMBIGUOUS;
		return -1;
	}
	assign(s, (size_t)best, ln, best_cd.depth);
	return best;
}

/*
 * Mislabels by aliasing: where the lattice meets another surface (the
 * wall beside the body), a patch of that surface can continue the grid
 * with every label shifted by a grid vector close to the epipolar
 * direction, at a depth that happens to continue the subject's. Such a
 * patch fits the rays only approximately: its misses ramp across it,
 * well above the noise of correctly labelled dots. So: a dot whose miss
 * is far above the frame's typical miss is rejected, and so is one whose
 * lattice neighbourhood (5 x 5 labels) has a median miss well above it.
 */
#define MISS_BLOCK 8 /* labels per side of a block of the regional miss level */

/* Job k of the regional miss levels: its share of the blocks' medians. */
static void miss_region_job(void *arg, unsigned job)
{
	rec_session *s = arg;
	const int nbr = (s->rows + MISS_BLOCK - 1) / MISS_BLOCK;
	const int nbc = (s->cols + MISS_BLOCK - 1) / MISS_BLOCK;
	const double g = s->sum.miss_median_mm;
	float *tmp = s->work[job].ring; /* 9 x 64 values of ring_cap (4096) */
	size_t b0, b1;
	int b;

	rec_share(s, job, (size_t)nbr * nbc, &b0, &b1);
	for (b = (int)b0; b < (int)b1; b++) {
		const int br = b / nbc, bc = b % nbc;
		int r, c;
		size_t k = 0, n_le = 0;

		for (r = (br - 1) * MISS_BLOCK; r < (br + 2) * MISS_BLOCK; r++)
			for (c = (bc - 1) * MISS_BLOCK; c < (bc + 2) * MISS_BLOCK; c++) {
				int32_t j;

				if (r < 0 || r >= s->rows || c < 0 || c >= s->cols)
					continue;
				j = s->label_dot[(size_t)r * s->cols + c];
				if (j >= 0) {
					tmp[k] = s->dot_miss[j];
					n_le += tmp[k++] <= g;
				}
			}
		/*
		 * the median (the (k/2)-th smallest) is at most g when more
		 * than k/2 values are: then the level is g, with no selection
		 */
		if (k < 16 || n_le > k / 2)
			s->miss_region[b] = g;
		else
			s->miss_region[b] = fmax(g, rec_select(tmp, k, k / 2));
	}
}

/*
 * Job k of the miss checks: its share of the dots, each judged against
 * its region (comp_of -3) and its 5 x 5 lattice neighbourhood (-4). Reads
 * the lattice only; the verdicts are applied after all jobs.
 */
static void miss_dots_job(void *arg, unsigned job)
{
	rec_session *s = arg;
	const int nbc = (s->cols + MISS_BLOCK - 1) / MISS_BLOCK;
	const size_t m = s->marker_dot;
	size_t i0, i1, i;

	rec_share(s, job, s->n_dots, &i0, &i1);
	for (i = i0; i < i1; i++) {
		int r = s->dots[i].row, c = s->dots[i].col, rr, cc;
		double ref, thr1, thr2;
		size_t k = 0, n_le = 0;

		s->comp_of[i] = 0;
		if (r < 0 || i == m)
			continue;
		ref = s->miss_region[(r / MISS_BLOCK) * nbc + c / MISS_BLOCK];
		thr1 = fmax(s->o.miss_floor_mm, s->o.miss_ratio * ref);
		if (s->dot_miss[i] > thr1) {
			s->comp_of[i] = -3;
			continue;
		}
		thr2 = fmax(0.5 * s->o.miss_floor_mm, 0.5 * s->o.miss_ratio * ref);
		{
			/* the 5 x 5 labels around, clipped to the grid */
			const int r0 = r >= 2 ? r - 2 : 0, r1 = r + 2 < s->rows ? r + 2 : s->rows - 1;
			const int c0 = c >= 2 ? c - 2 : 0, c1 = c + 2 < s->cols ? c + 2 : s->cols - 1;

			for (rr = r0; rr <= r1; rr++) {
				const int32_t *row = s->label_dot + (size_t)rr * s->cols;

				for (cc = c0; cc <= c1; cc++) {
					const int32_t j = row[cc];

					if (j >= 0) {
						k++;
						n_le += s->dot_miss[j] <= thr2;
					}
				}
			}
		}
		/*
		 * the median (the (k/2)-th smallest) above thr2: at most k/2
		 * of the values at or below it
		 */
		if (k >= 3 && n_le <= k / 2)
			s->comp_of[i] = -4;
	}
}

static void miss_checks(rec_session *s)
{
	size_t i, n = 0;

	for (i = 0; i < s->n_dots; i++)
		if (s->dots[i].row >= 0)
			s->tmp[n++] = s->dot_miss[i];
	if (n < 8)
		return;
	s->sum.miss_median_mm = rec_select(s->tmp, n, n / 2);
	/*
	 * The regional miss level: the median over 3 x 3 blocks of 8 x 8
	 * labels around each block. A calibration's error varies slowly over
	 * the grid; an alias patch is a local excess over its region.
	 */
	rec_parallel(s, miss_region_job, s->n_work);
	rec_parallel(s, miss_dots_job, s->n_work);
	for (i = 0; i < s->n_dots; i++)
		if (s->comp_of[i] < 0)
			unassign(s, i, REC_DOT_MISS);
}

/*
 * A wall dot aliased onto the subject's edge keeps the wall's brightness,
 * while the subject's own edge dots dim as the surface turns away: an
 * edge dot (fewer than four labelled grid neighbours) much brighter than
 * every labelled neighbour is dropped, until none is left. A dot is
 * judged again only when a grid neighbour lost its label since it was
 * last judged (flux_dirty, set by unassign): otherwise the verdict stands.
 */
static void flux_checks(rec_session *s, size_t m)
{
	int changed = 1, pass;
	size_t i;

	for (pass = 0; pass < 8 && changed; pass++) {
		changed = 0;
		for (i = 0; i < s->n_dots; i++) {
			int r = s->dots[i].row, c = s->dots[i].col, k, nb = 0;
			double fmax_nb = 0;

			if (r < 0 || i == m || !s->flux_dirty[i])
				continue;
			s->flux_dirty[i] = 0;
			for (k = 0; k < 4; k++) {
				const int32_t j = nb_dot(s, r, c, k);

				if (j < 0 || s->dots[j].marker)
					continue;
				nb++;
				if (s->dots[j].flux > fmax_nb)
					fmax_nb = s->dots[j].flux;
			}
			if (nb < 4 && nb > 0 &&
			    s->dots[i].flux > s->o.edge_flux_ratio * fmax_nb) {
				unassign(s, i, REC_DOT_AMBIGUOUS);
				changed = 1;
			}
		}
	}
}

/*
 * Job k of the single-link check: its share of the dots, each labelled
 * one (not the marker) with fewer than two consistent labelled grid
 * neighbours marked (comp_of -2). Reads the lattice only.
 */
static void links_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	size_t i0, i1, i;

	rec_share(s, k, s->n_dots, &i0, &i1);
	for (i = i0; i < i1; i++) {
		if (s->dots[i].row < 0 || i == s->marker_dot)
			continue;
		s->comp_of[i] = support(s, s->dots[i].row, s->dots[i].col,
					s->dot_depth[i]) < 2 ? -2 : 0;
	}
}

/*
 * Has label (r, c) a grid neighbour that probe would try: on the grid,
 * unlabelled, with a projector ray?
 */
static int has_open_side(const rec_session *s, int r, int c)
{
	int k;

	for (k = 0; k < 4; k++) {
		const int rr = r + nb4[k][0], cc = c + nb4[k][1];
		size_t l;

		if (rr < 0 || rr >= s->rows || cc < 0 || cc >= s->cols)
			continue;
		l = (size_t)rr * s->cols + cc;
		if (s->label_dot[l] < 0 && s->pray_ok[l])
			return 1;
	}
	return 0;
}

/* Breadth-first growth over the grid from the dots already in the queue. */
static void grow(rec_session *s, size_t head, size_t tail)
{
	while (head < tail) {
		size_t i = s->queue[head++];
		int r = s->dots[i].row, c = s->dots[i].col, k;

		if (r < 0)
			continue;
		for (k = 0; k < 4; k++) {
			int32_t j = probe(s, i, r, c, nb4[k][0], nb4[k][1]);

			if (j >= 0 && tail < s->dot_cap)
				s->queue[tail++] = (uint32_t)j;
		}
	}
}

int rec_label_run(rec_session *s, char *err, size_t err_len)
{
	const calib_projector *p = &s->st->projector;
	size_t i, l, m = (size_t)-1, lm, tail, n_lab;
	double depth = 0, miss;
	int pass;

	for (l = 0; l < s->n_labels; l++)
		s->label_dot[l] = -1;
	for (i = 0; i < s->n_dots; i++) {
		s->dots[i].row = s->dots[i].col = -1;
		s->dots[i].point = -1;
		s->dots[i].status = REC_DOT_DETACHED;
		if (s->dots[i].marker)
			m = i;
	}
	camera_rays(s);

	/* the seed: the marker */
	lm = (size_t)p->marker_row * s->cols + p->marker_col;
	miss = tri(s, m, lm, &depth, NULL);
	if (miss < 0 || miss > s->o.max_miss_mm || depth < s->o.depth_min ||
	    depth > s->o.depth_max) {
		snprintf(err, err_len,
			 "the marker at (%.1f, %.1f) does not fit projector dot (%d, %d): rays miss by %.2f mm at depth %.0f mm (working range %.0f..%.0f mm)",
			 s->dots[m].u, s->dots[m].v, p->marker_row, p->marker_col,
			 miss, depth, s->o.depth_min, s->o.depth_max);
		s->dots[m].status = REC_DOT_MISS;
		return REC_E_MARKER_RANGE;
	}
	assign(s, m, lm, depth);
	s->marker_dot = m; /* for the jobs */
	s->queue[0] = (uint32_t)m;
	grow(s, 0, 1);
	/* more passes: dots that lacked support may have it now */
	for (pass = 0; pass < 8; pass++) {
		size_t before = 0, after = 0;

		tail = 0;
		for (i = 0; i < s->n_dots; i++)
			if (s->dots[i].row >= 0) {
				before++;
				/* a probe toward a taken label returns at once, and
				 * growth only adds labels: only open sides matter */
				if (has_open_side(s, s->dots[i].row, s->dots[i].col))
					s->queue[tail++] = (uint32_t)i;
			}
		grow(s, 0, tail);
		for (i = 0; i < s->n_dots; i++)
			after += s->dots[i].row >= 0;
		if (after == before)
			break;
	}

	/* every labelled dot again, now that the lattice is complete */
	for (i = 0; i < s->n_dots; i++) {
		if (s->dots[i].row < 0 || i == m)
			continue;
		/* four consistent labelled neighbours: confirmed */
		if (support(s, s->dots[i].row, s->dots[i].col, s->dot_depth[i]) == 4)
			continue;
		if (!best_hypothesis(s, (int32_t)i,
				     s->dots[i].row * s->cols + s->dots[i].col))
			unassign(s, i, REC_DOT_AMBIGUOUS);
	}
	miss_checks(s);
	/*
	 * Aliased edge dots and dots hanging on a single lattice link, until
	 * none is left (removing one can expose the next).
	 */
	for (pass = 0; pass < 16; pass++) {
		size_t n_drop = 0;

		flux_checks(s, m);
		rec_parallel(s, links_job, s->n_work);
		for (i = 0; i < s->n_dots; i++)
			if (s->dots[i].row >= 0 && i != m && s->comp_of[i] == -2) {
				unassign(s, i, REC_DOT_UNLABELLED);
				n_drop++;
			}
		if (!n_drop)
			break;
	}

	/* segmentation: the lattice component of the marker */
	for (i = 0; i < s->n_dots; i++)
		s->comp_of[i] = -1;
	s->queue[0] = (uint32_t)m;
	s->comp_of[m] = 0;
	tail = 1;
	for (i = 0; i < tail; i++) {
		size_t d = s->queue[i];
		int k;

		for (k = 0; k < 4; k++) {
			const int32_t j = nb_dot(s, s->dots[d].row, s->dots[d].col, k);

			if (j < 0 || s->comp_of[j] >= 0 ||
			    fabs(s->dot_depth[j] - s->dot_depth[d]) > s->o.max_step_mm)
				continue;
			s->comp_of[j] = 0;
			s->queue[tail++] = (uint32_t)j;
		}
	}
	if (tail < s->o.min_component) {
		snprintf(err, err_len,
			 "only %zu dots connect to the marker (at least %zu needed): the marker is not on the subject or the calibration does not fit",
			 tail, s->o.min_component);
	}

	/* outputs */
	s->n_points = 0;
	n_lab = 0;
	memset(s->sum.n_status, 0, sizeof(s->sum.n_status));
	s->sum.miss_rms_mm = s->sum.miss_max_mm = 0;
	s->sum.depth_lo_mm = 1e30;
	s->sum.depth_hi_mm = -1e30;
	for (i = 0; i < s->n_dots; i++) {
		rec_dot *d = &s->dots[i];

		if (d->row >= 0 && s->comp_of[i] < 0)
			unassign(s, i, REC_DOT_DETACHED);
		if (d->row >= 0) {
			size_t n = s->n_points++;

			n_lab++;
			memcpy(s->points + 3 * n, s->dot_xyz + 3 * i, 3 * sizeof(double));
			s->labels[2 * n] = d->row;
			s->labels[2 * n + 1] = d->col;
			s->miss[n] = s->dot_miss[i];
			s->point_dot[n] = (uint32_t)i;
			d->point = (int32_t)n;
			s->sum.miss_rms_mm += s->miss[n] * s->miss[n];
			if (s->miss[n] > s->sum.miss_max_mm)
				s->sum.miss_max_mm = s->miss[n];
			if (s->dot_depth[i] < s->sum.depth_lo_mm)
				s->sum.depth_lo_mm = s->dot_depth[i];
			if (s->dot_depth[i] > s->sum.depth_hi_mm)
				s->sum.depth_hi_mm = s->dot_depth[i];
		}
		s->sum.n_status[d->status]++;
	}
	if (s->n_points)
		s->sum.miss_rms_mm = sqrt(s->sum.miss_rms_mm / s->n_points);
	else
		s->sum.depth_lo_mm = s->sum.depth_hi_mm = 0;
	s->sum.n_labelled = n_lab;
	s->sum.used_ray_table = s->use_rays;
	s->sum.n_points = s->n_points;
	if (tail < s->o.min_component) {
		/* no subject: no points (the dots keep their labels for display) */
		for (i = 0; i < s->n_dots; i++)
			s->dots[i].point = -1;
		s->n_points = 0;
		s->sum.n_points = 0;
		return CALIB_E_LABEL;
	}
	return 0;
}
