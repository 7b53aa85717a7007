/*
 * Tests of the station simulator against its own ground truth, and of the
 * truth/meta readers on good and malformed input.
 *
 *   test_sim CASE [SOURCE_DIR]
 */
#include "fixtures/sim/internal.h"

#include "cv/cv.h"

#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>
#include "tests/slurp.h"
#include "tests/check.h"


static const char *src_dir = ".";

/* ---- models ---- */

static int t_projector_roundtrip(void)
{
	struct sim_projector p;
	struct proj_model m;
	double worst = 0;
	int r, c;

	sim_projector_std(&p);
	proj_model_init(&p, &m);
	for (r = 0; r < p.rows; r++)
		for (c = 0; c < p.cols; c++) {
			double d[3], X[3], pc, pr;
			int i;

			proj_dot_dir(&m, r, c, d);
			for (i = 0; i < 3; i++)
				X[i] = m.t[i] + 1234.5 * d[i];
			CHECK(proj_project(&m, X, &pc, &pr) == 0, "dot %d,%d", r, c);
			worst = fmax(worst, fmax(fabs(pc - c), fabs(pr - r)));
		}
	CHECK(worst < 1e-9, "worst projector round trip %g", worst);
	/* the grid is rolled: row 0 is not parallel to the camera's x axis */
	{
		double a[3], b[3];

		proj_dot_dir(&m, 0, 0, a);
		proj_dot_dir(&m, 0, p.cols - 1, b);
		CHECK(fabs(atan2(b[1] / b[2] - a[1] / a[2], b[0] / b[2] - a[0] / a[2])) >
			      2 * M_PI / 180,
		      "grid rows run along the baseline");
	}
	return 0;
}

static int t_camera_roundtrip(void)
{
	struct sim_camera c;
	double worst = 0, u, v;

	sim_camera_std(&c);
	for (v = 0; v < c.height; v += 37.3)
		for (u = 0; u < c.width; u += 41.7) {
			double xn, yn, X[3], uu, vv;

			cam_unproject(&c, u, v, &xn, &yn);
			X[0] = xn * 1500;
			X[1] = yn * 1500;
			X[2] = 1500;
			CHECK(cam_project(&c, X, &uu, &vv) == 0, "project");
			worst = fmax(worst, hypot(uu - u, vv - v));
		}
	CHECK(worst < 1e-6, "worst camera round trip %g px", worst);
	return 0;
}

static int t_rng(void)
{
	struct sim_rng a, b;
	double m = 0, s2 = 0;
	int i, n = 200000;

	sim_rng_seed(&a, 42, 1);
	sim_rng_seed(&b, 42, 1);
	for (i = 0; i < 1000; i++)
		CHECK(sim_rng_next(&a) == sim_rng_next(&b), "streams differ");
	sim_rng_seed(&b, 42, 2);
	CHECK(sim_rng_next(&a) != sim_rng_next(&b), "streams equal");
	for (i = 0; i < n; i++) {
		double g = sim_rng_gauss(&a);

		m += g;
		s2 += g * g;
	}
	m /= n;
	s2 = s2 / n - m * m;
	CHECK(fabs(m) < 0.01 && fabs(s2 - 1) < 0.02, "gauss mean %g var %g", m, s2);
	for (m = 0, i = 0; i < n; i++)
		m += sim_rng_poisson(&a, 3.5);
	CHECK(fabs(m / n - 3.5) < 0.02, "poisson mean %g", m / n);
	return 0;
}

/* ---- renderer geometry against its own truth ---- */

static int render_scan(const char *preset, struct sim_render **r)
{
	struct sim_scan_config cfg;
	char err[256];

	if (sim_scan_config_init(&cfg, preset, "adolescent") < 0)
		return -1;
	cfg.seed = 11;
	if (sim_scan_render(&cfg, r, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s\n", err);
		return -1;
	}
	return 0;
}

static int render_calib(int pose, struct sim_render **r)
{
	struct sim_calib_config cfg;
	struct sim_pose poses[99];
	char err[256];

	sim_calib_config_init(&cfg);
	cfg.n_poses = 12;
	if (sim_calib_poses(&cfg, poses, err, sizeof(err)) < 0 ||
	    sim_calib_render(&cfg, &poses[pose], r, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s\n", err);
		return -1;
	}
	return 0;
}

/* Light of dot d (its Gaussian footprint) at (u, v). */
static double dot_light(const struct sim_dot *d, double u, double v)
{
	const double *c = d->cov;
	double det = c[0] * c[2] - c[1] * c[1], dx = u - d->u, dy = v - d->v;

	if (!(det > 0))
		return 0;
	return d->peak_e *
	       exp(-0.5 * (c[2] * dx * dx - 2 * c[1] * dx * dy + c[0] * dy * dy) / det);
}

/* Other dots' light inside the (2 rad + 1)^2 window around dot k (bound). */
static double window_spill(const struct sim_render *r, size_t k, int rad)
{
	const struct sim_dot *a = &r->dot[k];
	double sum = 0;
	size_t i;

	for (i = 0; i < r->n_dots; i++) {
		const struct sim_dot *b = &r->dot[i];
		double px, py;

		if (i == k || b->peak_e <= 0 || fabs(b->u - a->u) > 200 ||
		    fabs(b->v - a->v) > 200)
			continue;
		/* the window point nearest to b */
		px = clampd(b->u, lround(a->u) - rad - 0.5, lround(a->u) + rad + 0.5);
		py = clampd(b->v, lround(a->v) - rad - 0.5, lround(a->v) + rad + 0.5);
		sum += dot_light(b, px, py) * (2 * rad + 1) * (2 * rad + 1);
	}
	return sum;
}

/* Distance to the nearest other drawn dot (peak_e > 0), image px. */
static double nearest_drawn(const struct sim_render *r, size_t k)
{
	double best = 1e9;
	size_t i;

	for (i = 0; i < r->n_dots; i++) {
		if (i == k || r->dot[i].peak_e <= 0)
			continue;
		best = fmin(best, hypot(r->dot[i].u - r->dot[k].u,
					r->dot[i].v - r->dot[k].v));
	}
	return best;
}

static int centroids(const struct sim_render *r, double limit)
{
	double worst = 0, sum2 = 0;
	size_t i, n = 0, skipped = 0;

	for (i = 0; i < r->n_dots; i++) {
		const struct sim_dot *d = &r->dot[i];
		double tr = 0.5 * (d->cov[0] + d->cov[2]);
		double det = d->cov[0] * d->cov[2] - d->cov[1] * d->cov[1];
		double smaj = sqrt(tr + sqrt(fmax(0.0, tr * tr - det)));
		int rad = (int)ceil(4.5 * smaj), x, y;
		int cx = (int)lround(d->u), cy = (int)lround(d->v);
		double s = 0, su = 0, sv = 0, e;

		if (d->visible == SIM_HIDDEN)
			continue;
		if (cx - rad < 0 || cy - rad < 0 || cx + rad >= r->width ||
		    cy + rad >= r->height ||
		    window_spill(r, i, rad) > 1e-4 * d->peak_e) {
			skipped++;
			continue;
		}
		for (y = cy - rad; y <= cy + rad; y++)
			for (x = cx - rad; x <= cx + rad; x++) {
				double w = r->dots[(size_t)y * r->width + x];

				s += w;
				su += w * x;
				sv += w * y;
			}
		CHECK(s > 0, "dot %d,%d drawn with no light", d->row, d->col);
		e = hypot(su / s - d->u, sv / s - d->v);
		worst = fmax(worst, e);
		sum2 += e * e;
		n++;
		if (e > limit || (getenv("SIM_TEST_VERBOSE") && e > 0.002))
			fprintf(stderr, "dot %d,%d vis %d: centroid %.4f,%.4f vs truth %.4f,%.4f (%.4f px) peak %.0f sum %.0f cov %.2f %.2f %.2f\n",
		      d->row, d->col, d->visible, su / s, sv / s, d->u, d->v, e, d->peak_e, s,
		      d->cov[0], d->cov[1], d->cov[2]);
	}
	CHECK(n > 1000 && skipped < n, "measured %zu, skipped %zu", n, skipped);
	printf("%zu dots: centroid error RMS %.5f px, max %.5f px (%zu crowded/edge skipped)\n",
	       n, sqrt(sum2 / n), worst, skipped);
	return 0;
}

static int t_centroid_scan(void)
{
	struct sim_render *r;
	int rc;

	CHECK(render_scan("moderate", &r) == 0, "render");
	rc = centroids(r, 0.02);
	sim_render_free(r);
	return rc;
}

static int t_centroid_calib(void)
{
	struct sim_render *r;
	int rc;

	CHECK(render_calib(0, &r) == 0, "render");
	rc = centroids(r, 0.02);
	sim_render_free(r);
	return rc;
}

/*
 * Hidden dots leave no light at their true position; visible ones do.
 * Seen on the back = count of local maxima of the noise-free dot image
 * that sit on a truth dot marked visible.
 */
static int t_occluded_absent(void)
{
	struct sim_render *r;
	size_t i, n_occ = 0, n_vis = 0;
	double minpeak = 1e30;

	CHECK(render_scan("severe", &r) == 0, "render");
	for (i = 0; i < r->n_dots; i++)
		if (r->dot[i].visible != SIM_HIDDEN)
			minpeak = fmin(minpeak, r->dot[i].peak_e);
	for (i = 0; i < r->n_dots; i++) {
		const struct sim_dot *d = &r->dot[i];
		int x = (int)lround(d->u), y = (int)lround(d->v);
		double val;

		if (x < 0 || y < 0 || x >= r->width || y >= r->height)
			continue;
		val = r->dots[(size_t)y * r->width + x];
		if (d->visible == SIM_HIDDEN && d->peak_e == 0) {
			if (nearest_drawn(r, i) < 6)
				continue;
			n_occ++;
			CHECK(val < 0.02 * minpeak,
			      "hidden dot %d,%d has light %g at its position", d->row,
			      d->col, val);
		} else if (d->visible != SIM_HIDDEN) {
			n_vis++;
			CHECK(val > 0.3 * d->peak_e, "visible dot %d,%d dark", d->row,
			      d->col);
		}
	}
	printf("%zu hidden dots in view checked dark, %zu visible lit\n", n_occ, n_vis);
	CHECK(n_occ > 50, "too few occluded dots in view (%zu): no occlusion?", n_occ);
	sim_render_free(r);
	return 0;
}

static int t_count_matches(void)
{
	struct sim_render *r;
	const int rad = 2;
	size_t n_subject_truth = 0, n_subject_seen = 0, n_extra = 0, i;
	double thr = 1e30;
	int x, y;
	unsigned char *used;

	CHECK(render_scan("normal", &r) == 0, "render");
	used = calloc(r->n_dots, 1);
	for (i = 0; i < r->n_dots; i++)
		if (r->dot[i].visible != SIM_HIDDEN)
			thr = fmin(thr, r->dot[i].peak_e);
	thr *= 0.5;
	for (y = rad; y < r->height - rad; y++)
		for (x = rad; x < r->width - rad; x++) {
			float c = r->dots[(size_t)y * r->width + x];
			int dx, dy, ismax = c > thr;
			size_t best = 0;
			double bd = 1e9;

			for (dy = -rad; dy <= rad && ismax; dy++)
				for (dx = -rad; dx <= rad; dx++)
					if ((dx || dy) &&
					    r->dots[(size_t)(y + dy) * r->width + x + dx] >
						    c)
						ismax = 0;
			if (!ismax)
				continue;
			for (i = 0; i < r->n_dots; i++) {
				double d = hypot(r->dot[i].u - x, r->dot[i].v - y);

				if (r->dot[i].peak_e > 0 && d < bd) {
					bd = d;
					best = i;
				}
			}
			if (bd > 1.0) {
				/* a merged pair's blob peaks between them */
				if (!(bd < 6 && r->dot[best].visible == SIM_HIDDEN &&
				      nearest_drawn(r, best) < 20)) {
					n_extra++;
					fprintf(stderr, "max at %d,%d = %.0f: nearest dot %d,%d vis %d at %.2f px, peak %.0f\n",
						x, y, c, r->dot[best].row, r->dot[best].col,
						r->dot[best].visible, bd, r->dot[best].peak_e);
				}
				continue;
			}
			if (r->dot[best].visible == SIM_SUBJECT && !used[best]) {
				used[best] = 1;
				n_subject_seen++;
			} else if (r->dot[best].visible == SIM_HIDDEN &&
				   r->dot[best].peak_e >= 2 * thr &&
				   nearest_drawn(r, best) > 20) {
				n_extra++; /* bright, yet called hidden */
				fprintf(stderr, "bright hidden dot %d,%d at %.1f,%.1f peak %.0f ambient %.0f cov %.3f %.3f %.3f\n",
					r->dot[best].row, r->dot[best].col, r->dot[best].u,
					r->dot[best].v, r->dot[best].peak_e,
					r->ambient[(size_t)y * r->width + x], r->dot[best].cov[0], r->dot[best].cov[1], r->dot[best].cov[2]);
			}
		}
	for (i = 0; i < r->n_dots; i++) {
		n_subject_truth += r->dot[i].visible == SIM_SUBJECT;
		if (r->dot[i].visible == SIM_SUBJECT && !used[i])
		{
			size_t j;

			fprintf(stderr, "not found: dot %d,%d at %.2f,%.2f peak %.0f cov %.2f %.2f %.2f nearest %.2f\n",
				r->dot[i].row, r->dot[i].col, r->dot[i].u, r->dot[i].v,
				r->dot[i].peak_e, r->dot[i].cov[0], r->dot[i].cov[1], r->dot[i].cov[2], nearest_drawn(r, i));
			for (j = 0; j < r->n_dots; j++)
				if (j != i && r->dot[j].peak_e > 0 && hypot(r->dot[j].u - r->dot[i].u, r->dot[j].v - r->dot[i].v) < 6)
					fprintf(stderr, "   near: %d,%d vis %d at %.2f,%.2f peak %.0f cov %.2f %.2f %.2f\n",
						r->dot[j].row, r->dot[j].col, r->dot[j].visible, r->dot[j].u, r->dot[j].v,
						r->dot[j].peak_e, r->dot[j].cov[0], r->dot[j].cov[1], r->dot[j].cov[2]);
		}
	}
	free(used);
	printf("subject dots: truth %zu (meta %zu), found in the image %zu, unexplained maxima %zu\n",
	       n_subject_truth, r->n_subject, n_subject_seen, n_extra);
	CHECK(n_subject_truth == r->n_subject, "counts disagree");
	CHECK(n_subject_seen == n_subject_truth, "image and truth disagree");
	CHECK(n_extra == 0, "maxima not explained by the truth");
	CHECK(n_subject_truth > 1500, "too few dots on the back");
	sim_render_free(r);
	return 0;
}

/* ---- readers ---- */

static int t_truth_fixture(void)
{
	char path[4096], err[512];
	struct sim_truth *t = NULL;
	struct sim_meta m;
	size_t i, sub = 0, wall = 0;
	long k;

	snprintf(path, sizeof(path), "%s/fixtures/scans/adolescent-normal/meta.json",
		 src_dir);
	CHECK(sim_meta_read(path, &m, err, sizeof(err)) == 0, "%s", err);
	snprintf(path, sizeof(path), "%s/fixtures/scans/adolescent-normal/truth.tsv",
		 src_dir);
	CHECK(sim_truth_read(path, &t, err, sizeof(err)) == 0, "%s", err);
	CHECK(t->n_dots == (size_t)m.rows * m.cols, "%zu dots", t->n_dots);
	for (i = 0; i < t->n_dots; i++) {
		sub += t->dot[i].visible == SIM_SUBJECT;
		wall += t->dot[i].visible == SIM_WALL;
	}
	CHECK(sub == m.n_subject && wall == m.n_wall, "truth %zu/%zu meta %zu/%zu",
	      sub, wall, m.n_subject, m.n_wall);
	k = sim_truth_find(t, m.marker_row, m.marker_col);
	CHECK(k >= 0 && t->dot[k].visible == SIM_SUBJECT, "marker not on the back");
	CHECK(m.width == 1920 && m.height == 1200 && m.bit_depth == 8, "image");
	/* station frame: the back is in front of the camera at negative z */
	CHECK(t->dot[k].z < -1000 && t->dot[k].z > -1600, "marker z %g", t->dot[k].z);
	sim_truth_free(t);
	return 0;
}

static const char H[] = "row\tcol\tvisible\tu\tv\tx\ty\tz\n";
static const char L1[] = "0\t0\t1\t10.5\t20.25\t1\t2\t-1300\n";

static int expect_truth_error(const char *text, const char *want)
{
	struct sim_truth *t = NULL;
	char err[512] = "";
	int rc = sim_truth_parse("t.tsv", text, strlen(text), &t, err, sizeof(err));

	CHECK(rc < 0 && t == NULL, "accepted: %s", text);
	CHECK(strstr(err, want) != NULL, "message '%s' lacks '%s'", err, want);
	return 0;
}

static int t_truth_malformed(void)
{
	char buf[1024];
	struct sim_truth *t = NULL;
	char err[256];

	snprintf(buf, sizeof(buf), "%s%s", H, L1);
	CHECK(sim_truth_parse("t.tsv", buf, strlen(buf), &t, err, sizeof(err)) == 0,
	      "%s", err);
	CHECK(t->n_dots == 1 && t->dot[0].v == 20.25 && t->dot[0].z == -1300, "values");
	sim_truth_free(t);
	if (expect_truth_error("", "t.tsv: empty file"))
		return 1;
	if (expect_truth_error("row col visible u v x y z\n", "t.tsv:1: header"))
		return 1;
	if (expect_truth_error(H, "t.tsv:1: header only"))
		return 1;
	snprintf(buf, sizeof(buf), "%s%s0\t1\t1\t1\t2\t3\t4\n", H, L1);
	if (expect_truth_error(buf, "t.tsv:3: 7 columns, expected 8"))
		return 1;
	snprintf(buf, sizeof(buf), "%s0\t1\t1\tnan\t2\t3\t4\t5\n", H);
	if (expect_truth_error(buf, "t.tsv:2: u: 'nan' is not a finite number"))
		return 1;
	snprintf(buf, sizeof(buf), "%s0\t1\t1\t1\t2\t3\t4\tinf\n", H);
	if (expect_truth_error(buf, "t.tsv:2: z: 'inf'"))
		return 1;
	snprintf(buf, sizeof(buf), "%s0\t1\t7\t1\t2\t3\t4\t5\n", H);
	if (expect_truth_error(buf, "t.tsv:2: visible: '7' is not 0, 1, 2 or 3"))
		return 1;
	snprintf(buf, sizeof(buf), "%s-1\t1\t1\t1\t2\t3\t4\t5\n", H);
	if (expect_truth_error(buf, "t.tsv:2: row: '-1'"))
		return 1;
	snprintf(buf, sizeof(buf), "%s0\t1x\t1\t1\t2\t3\t4\t5\n", H);
	if (expect_truth_error(buf, "t.tsv:2: col: '1x'"))
		return 1;
	snprintf(buf, sizeof(buf), "%s%s\n%s", H, L1, L1);
	if (expect_truth_error(buf, "t.tsv:3: empty line"))
		return 1;
	snprintf(buf, sizeof(buf), "%s%s1\t0\t1\t1\t2\t3\t4\t5\n%s", H, L1, L1);
	if (expect_truth_error(buf, "t.tsv:4: duplicate label (row 0, col 0), first on line 2"))
		return 1;
	snprintf(buf, sizeof(buf), "%s0\t0\t1\t1\t2\t3\t4\t\n", H);
	if (expect_truth_error(buf, "t.tsv:2: z: ''"))
		return 1;
	{
		struct sim_truth *t2 = NULL;
		int rc = sim_truth_read("/nonexistent/truth.tsv", &t2, err, sizeof(err));

		CHECK(rc < 0 && strstr(err, "/nonexistent/truth.tsv: cannot open"),
		      "%s", err);
	}
	return 0;
}

static char last_err[512];

static int expect_meta_error(const char *text, const char *want)
{
	struct sim_meta m;
	char *err = last_err;
	int rc = sim_meta_parse("m.json", text, strlen(text), &m, err, sizeof(last_err));

	CHECK(rc < 0, "accepted: %s", text);
	CHECK(strstr(err, want) != NULL, "message '%s' lacks '%s'", err, want);
	return 0;
}

static int t_meta_malformed(void)
{
	char path[4096], err[512], *good, *bad;
	size_t n = 0;
	struct sim_meta m;

	snprintf(path, sizeof(path), "%s/fixtures/scans/adolescent-normal/meta.json",
		 src_dir);
	good = slurp(path, &n);
	CHECK(good, "%s: cannot read", path);
	bad = calloc(1, n + 64);
	CHECK(sim_meta_parse("m.json", good, n, &m, err, sizeof(err)) == 0,
	      "%s", err);
	if (expect_meta_error("", "m.json: empty file"))
		return 1;
	if (expect_meta_error("{\n\"format\": \"station-sim-scan/1\",\n\"name\": }\n",
			      "m.json:3: JSON syntax error"))
		return 1;
	if (expect_meta_error("[1, 2]", "m.json:1: not a JSON object"))
		return 1;
	if (expect_meta_error("{\"format\": \"other/2\"}", "m.json:1: format: not"))
		return 1;
	if (expect_meta_error("{\"format\": \"station-sim-scan/1\"}",
			      "m.json: name: missing"))
		return 1;
	/* edits of the real file: a bad width, a missing marker, a bad depth */
	{
		const char *edits[][3] = {
			{ "\"width\":\t1920", "\"width\":\t-5", "image.width: -5 is not an integer" },
			{ "\"bit_depth\":\t8", "\"bit_depth\":\t9", "image.bit_depth: must be 8, 10, 12 or 16" },
			{ "\"height\":\t1200", "\"height\":\t\"1200\"", "image.height: must be a number" },
			{ "\"marker\":", "\"mraker\":", "projector.marker.row: missing" },
			{ "\"pitch\":\t0.0072", "\"pitch\":\t0", "projector.pitch: must be in (0, 1)" },
		};
		size_t i;

		for (i = 0; i < sizeof(edits) / sizeof(edits[0]); i++) {
			char *p = strstr(good, edits[i][0]);

			CHECK(p, "fixture lacks %s", edits[i][0]);
			snprintf(bad, n + 64, "%.*s%s%s", (int)(p - good), good,
				 edits[i][1], p + strlen(edits[i][0]));
			if (expect_meta_error(bad, edits[i][2]))
				return 1;
			/* the message carries the line of the key */
			CHECK(strncmp(last_err, "m.json:", 7) == 0 &&
				      last_err[7] >= '1' && last_err[7] <= '9',
			      "no line in '%s'", last_err);
		}
	}
	free(good);
	free(bad);
	return 0;
}


/*
 * The committed calibration frames as a calibration program sees them:
 * OpenCV finds the chessboard in every pose (the pose board, 9x6 x 25 mm;
 * in the camera views capture.json's camera_board), in the order of the
 * board frame of capture.json (first corner = board origin), within a small
 * error of the true corner projections in truth.json. A camera_board with
 * odd x odd corners looks the same turned by 180 degrees: there the reverse
 * order is accepted too (the same corners, a valid board pose).
 */
static double jnum(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static int t_chessboard_order(void)
{
	char path[4096], err[256], *text;
	struct sim_camera cam;
	cJSON *root, *cj, *poses;
	int k, np, cam_cols, cam_rows;
	double worst = 0, cam_sq;

	snprintf(path, sizeof(path), "%s/fixtures/calib/std/capture.json", src_dir);
	text = slurp(path, NULL);
	CHECK(text, "%s: cannot read", path);
	root = cJSON_Parse(text);
	free(text);
	CHECK(root, "capture.json does not parse");
	cj = cJSON_GetObjectItemCaseSensitive(root, "camera_board");
	CHECK(cJSON_IsObject(cj), "capture.json: no camera_board");
	cam_cols = (int)jnum(cj, "inner_cols");
	cam_rows = (int)jnum(cj, "inner_rows");
	cam_sq = jnum(cj, "square_mm");
	cJSON_Delete(root);
	CHECK(cam_cols >= 9 && cam_rows >= 6 && cam_cols * cam_rows <= 400 && cam_sq > 0,
	      "camera_board %dx%d x %g mm", cam_cols, cam_rows, cam_sq);
	snprintf(path, sizeof(path), "%s/fixtures/calib/std/truth.json", src_dir);
	text = slurp(path, NULL);
	CHECK(text, "%s: cannot read", path);
	root = cJSON_Parse(text);
	free(text);
	CHECK(root, "truth.json does not parse");
	cj = cJSON_GetObjectItemCaseSensitive(root, "camera");
	sim_camera_std(&cam);
	cam.fx = jnum(cj, "fx");
	cam.fy = jnum(cj, "fy");
	cam.cx = jnum(cj, "cx");
	cam.cy = jnum(cj, "cy");
	cam.k1 = jnum(cj, "k1");
	cam.k2 = jnum(cj, "k2");
	cam.p1 = jnum(cj, "p1");
	cam.p2 = jnum(cj, "p2");
	cam.k3 = jnum(cj, "k3");
	poses = cJSON_GetObjectItemCaseSensitive(root, "poses");
	np = cJSON_GetArraySize(poses);
	CHECK(np >= 10, "%d poses", np);
	{
		const cJSON *cp = cJSON_GetObjectItemCaseSensitive(root, "camera_poses");

		CHECK(cJSON_GetArraySize(cp) >= 6, "%d camera views", cJSON_GetArraySize(cp));
		np += cJSON_GetArraySize(cp);
	}
	for (k = 0; k < np; k++) {
		int nd = cJSON_GetArraySize(poses), is_cam = k >= nd;
		const cJSON *p = is_cam ? cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(
							  root, "camera_poses"),
						  k - nd) :
				       cJSON_GetArrayItem(poses, k);
		const cJSON *R = cJSON_GetObjectItemCaseSensitive(p, "R");
		const cJSON *t = cJSON_GetObjectItemCaseSensitive(p, "t");
		double c[800], s2 = 0, Rm[9], tv[3];
		int nc = is_cam ? cam_cols : 9, nr = is_cam ? cam_rows : 6;
		double sq = is_cam ? cam_sq : 25.0;
		cvw_image img;
		int i, j, rc;

		for (i = 0; i < 9; i++)
			Rm[i] = cJSON_GetArrayItem(R, i)->valuedouble;
		for (i = 0; i < 3; i++)
			tv[i] = cJSON_GetArrayItem(t, i)->valuedouble;
		snprintf(path, sizeof(path), "%s/fixtures/calib/std/%s%02d_board.png",
			 src_dir, is_cam ? "cam" : "pose", is_cam ? k - nd + 1 : k + 1);
		CHECK(cvw_image_read(path, &img, err, sizeof(err)) == 0, "%s", err);
		rc = cvw_chessboard_find(&img, nc, nr, 0, c, err, sizeof(err));
		cvw_image_release(&img);
		CHECK(rc == 0, "%s: %dx%d chessboard not found: %s", path, nc, nr, err);
		if (is_cam && (nc & 1) && (nr & 1)) {
			/* which end of the list is the board origin? */
			double X[3] = { 0, 0, 0 }, u, v;
			int q, last = nc * nr - 1;

			m3_mul_v(Rm, X, X);
			for (q = 0; q < 3; q++)
				X[q] += tv[q];
			cam_project(&cam, X, &u, &v);
			if (hypot(c[2 * last] - u, c[2 * last + 1] - v) <
			    hypot(c[0] - u, c[1] - v)) {
				for (q = 0; q < nc * nr / 2; q++) {
					double a = c[2 * q], b = c[2 * q + 1];

					c[2 * q] = c[2 * (last - q)];
					c[2 * q + 1] = c[2 * (last - q) + 1];
					c[2 * (last - q)] = a;
					c[2 * (last - q) + 1] = b;
				}
				printf("%s: corners in reverse order (180 degree symmetric board)\n", path);
			}
		}
		for (j = 0; j < nr; j++)
			for (i = 0; i < nc; i++) {
				double X[3] = { i * sq, j * sq, 0 }, u, v, e;
				int q;

				m3_mul_v(Rm, X, X);
				for (q = 0; q < 3; q++)
					X[q] += tv[q];
				cam_project(&cam, X, &u, &v);
				e = hypot(c[2 * (j * nc + i)] - u, c[2 * (j * nc + i) + 1] - v);
				CHECK(e < 0.5, "%s: corner %d,%d off by %.3f px", path, i, j, e);
				s2 += e * e;
				worst = fmax(worst, e);
			}
		printf("%s: corners RMS %.4f px vs truth\n", path, sqrt(s2 / (nc * nr)));
	}
	printf("worst corner %.4f px\n", worst);
	cJSON_Delete(root);
	return 0;
}

/* Every committed scan: PNG size/depth as meta.json says, samples in range. */
static int t_fixture_images(void)
{
	static const char *const scans[] = {
		"adolescent-normal", "adolescent-mild", "adolescent-moderate",
		"adolescent-severe", "child-mild", "adolescent-dim",
		"adolescent-occluded", "adolescent-shifted",
	};
	size_t s;

	for (s = 0; s < sizeof(scans) / sizeof(scans[0]); s++) {
		char path[4096], err[256];
		struct sim_meta m;
		int f;

		snprintf(path, sizeof(path), "%s/fixtures/scans/%s/meta.json", src_dir,
			 scans[s]);
		CHECK(sim_meta_read(path, &m, err, sizeof(err)) == 0, "%s", err);
		CHECK(strcmp(m.calib_set, "std") == 0, "%s: calib_set %s", scans[s],
		      m.calib_set);
		for (f = 0; f < 2; f++) {
			cvw_image img;
			unsigned maxv = 0;
			double mean = 0;
			int x, y;

			snprintf(path, sizeof(path), "%s/fixtures/scans/%s/%s", src_dir,
				 scans[s], f ? "dots.png" : "ambient.png");
			CHECK(cvw_image_read(path, &img, err, sizeof(err)) == 0, "%s", err);
			CHECK(img.width == m.width && img.height == m.height &&
				      img.depth == (m.bit_depth > 8 ? 16 : 8),
			      "%s: %dx%d depth %d vs meta %dx%d bits %d", path, img.width,
			      img.height, img.depth, m.width, m.height, m.bit_depth);
			for (y = 0; y < img.height; y++)
				for (x = 0; x < img.width; x++) {
					const unsigned char *row =
						(const unsigned char *)img.data + (size_t)y * img.stride;
					unsigned v = img.depth == 8 ? row[x] :
								      ((const uint16_t *)row)[x];

					maxv = v > maxv ? v : maxv;
					mean += v;
				}
			mean /= (double)img.width * img.height;
			cvw_image_release(&img);
			CHECK(maxv < (1u << m.bit_depth), "%s: sample %u above %d bits", path,
			      maxv, m.bit_depth);
			/* a mostly dark frame, yet not black */
			CHECK(mean > 0.02 * ((1 << m.bit_depth) - 1) &&
				      mean < 0.5 * ((1 << m.bit_depth) - 1),
			      "%s: mean %g", path, mean);
			printf("%s: %dx%d, %d-bit data, max %u, mean %.1f\n", path, m.width,
			       m.height, m.bit_depth, maxv, mean);
		}
	}
	return 0;
}

static const struct {
	const char *name;
	int (*fn)(void);
} cases[] = {
	{ "projector_roundtrip", t_projector_roundtrip },
	{ "camera_roundtrip", t_camera_roundtrip },
	{ "rng", t_rng },
	{ "centroid_scan", t_centroid_scan },
	{ "centroid_calib", t_centroid_calib },
	{ "occluded_absent", t_occluded_absent },
	{ "count_matches", t_count_matches },
	{ "truth_fixture", t_truth_fixture },
	{ "truth_malformed", t_truth_malformed },
	{ "meta_malformed", t_meta_malformed },
	{ "chessboard_order", t_chessboard_order },
	{ "fixture_images", t_fixture_images },
};

int main(int argc, char **argv)
{
	size_t i;

	if (argc < 2) {
		fprintf(stderr, "usage: test_sim CASE [SOURCE_DIR]\n");
		return 2;
	}
	if (argc > 2)
		src_dir = argv[2];
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++)
		if (strcmp(argv[1], cases[i].name) == 0)
			return cases[i].fn();
	fprintf(stderr, "test_sim: unknown case %s\n", argv[1]);
	return 2;
}
