/*
 * viewer tests: `viewer_tests CASE`. Cases run the pure parts (scene,
 * asymmetry, view, editor), the offscreen EGL renderer (snapshot.*) and
 * the GLFW windows under Xvfb (window.*). Exit 0 pass, 1 fail, 77 skip.
 */
#include "viewer/viewer.h"
#include "tests/viewer/synth.h"

#include <GLFW/glfw3.h>
#include <png.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tests/check.h"

#define SKIP 77
#define IMG_CAP ((size_t)2048 * 2048 * 4)

static int failures;


/* Evaluates cond once (it may have side effects). */
#define REQUIRE(cond, ...)                                                    \
	do {                                                                  \
		int req_ok_ = !!(cond);                                       \
		CHECK_COUNT(req_ok_, __VA_ARGS__);                                  \
		if (!req_ok_)                                                 \
			return 1;                                             \
	} while (0)

static void rgb_at(const uint8_t *img, int w, int x, int y, double c[3])
{
	const uint8_t *p = img + ((size_t)y * w + x) * 4;

	c[0] = p[0] / 255.0;
	c[1] = p[1] / 255.0;
	c[2] = p[2] / 255.0;
}

/* The viewer's background is (38, 41, 48). */
static int is_bg(const uint8_t *img, int w, int x, int y)
{
	const uint8_t *p = img + ((size_t)y * w + x) * 4;

	return abs(p[0] - 38) <= 2 && abs(p[1] - 41) <= 2 && abs(p[2] - 48) <= 2;
}

static int is_edge(const uint8_t *img, int w, int x, int y)
{
	const uint8_t *p = img + ((size_t)y * w + x) * 4;

	return p[0] < 32 && p[1] < 32 && p[2] < 36;
}

/* Where the viewer draws a point at zoom 1, no pan (the documented fit). */
static void world_to_px(const vw_scene *s, const vw_view *v, int w, int h,
			double x, double y, double *px, double *py)
{
	double lo[3], hi[3], sc = vw_view_scale(s, v, w, h);
	double aw = w - vw_view_bar_width(v, w);

	vw_scene_bounds(s, lo, hi);
	*px = aw / 2 + (x - 0.5 * (lo[0] + hi[0])) * sc;
	*py = h / 2.0 - (y - 0.5 * (lo[1] + hi[1])) * sc;
}

/* ------------------------------------------------------------ scene */

static int t_scene_bad_input(void)
{
	surf_point p[3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
	surf_tri t[2] = { { { 0, 1, 2 } }, { { 0, 2, 7 } } };
	vw_scene *s = NULL;
	size_t bad = 99;
	int rc;

	rc = vw_scene_new(p, 3, t, 2, &bad, &s);
	CHECK_COUNT(rc == VW_E_INDEX && bad == 1 && !s, "rc %d bad %zu", rc, bad);
	CHECK_COUNT(strstr(vw_strerror(rc), "does not exist") != NULL, "%s",
	      vw_strerror(rc));
	rc = vw_scene_new(p, 3, t, 0, NULL, &s);
	CHECK_COUNT(rc == VW_E_EMPTY, "empty: rc %d", rc);
	rc = vw_scene_new(NULL, 0, NULL, 0, NULL, &s);
	CHECK_COUNT(rc == VW_E_EMPTY, "nothing: rc %d", rc);
	p[2].z = NAN;
	rc = vw_scene_new(p, 3, t, 1, &bad, &s);
	CHECK_COUNT(rc == VW_E_NONFINITE && bad == 2, "nan: rc %d", rc);
	vw_scene_free(NULL);
	return failures != 0;
}

static int t_scene_bounds_area(void)
{
	synth_opts o;
	synth_back b;
	vw_scene *s;
	double lo[3], hi[3], area;
	int rc;

	synth_defaults(&o);
	REQUIRE(synth_make(&o, &b) == 0, "synth");
	rc = vw_scene_new(b.pts, b.n_pts, b.tris, b.n_tris, NULL, &s);
	REQUIRE(rc == 0, "scene: %s", vw_strerror(rc));
	vw_scene_bounds(s, lo, hi);
	CHECK_COUNT(lo[0] == -160 && hi[0] == 160 && lo[1] == -200 && hi[1] == 200,
	      "bounds %g %g %g %g", lo[0], hi[0], lo[1], hi[1]);
	area = vw_scene_area_xy(s);
	CHECK_COUNT(fabs(area - 320.0 * 400.0) < 1e-6, "area %g", area);
	vw_scene_free(s);
	synth_free(&b);
	return failures != 0;
}

static int t_scene_asym_symmetric(void)
{
	synth_opts o;
	synth_back b;
	double *a, xm;
	size_t i, n_nan = 0;
	int rc;

	synth_defaults(&o);
	o.xc = 25;
	o.x0 = 25 - 160;
	o.jitter = 2.0;
	REQUIRE(synth_make(&o, &b) == 0, "synth");
	a = malloc(b.n_pts * sizeof(*a));
	rc = vw_asymmetry_compute(b.pts, b.n_pts, b.tris, b.n_tris, a, &xm);
	REQUIRE(rc == 0, "asym: %s", vw_strerror(rc));
	CHECK_COUNT(fabs(xm - 25) < 0.5, "mid-line x %g, expected 25", xm);
	for (i = 0; i < b.n_pts; i++) {
		if (isnan(a[i])) {
			n_nan++;
			continue;
		}
		CHECK_COUNT(fabs(a[i]) < 0.3, "point %zu: asym %g on a symmetric back", i,
		      a[i]);
	}
	/* Only points near the lattice's left and right edges may lack a
	 * mirror (the mid-line estimate is off by a fraction of a mm). */
	CHECK_COUNT(n_nan <= (size_t)2 * b.ny, "%zu points without a mirror", n_nan);
	free(a);
	synth_free(&b);
	return failures != 0;
}

static int t_scene_asym_hump(void)
{
	synth_opts o;
	synth_back b;
	vw_scene *s;
	const double *a;
	double xm, lo, hi, worst = 0;
	size_t i;
	int rc;

	synth_defaults(&o);
	o.hump = 12.0;
	o.jitter = 2.5;
	REQUIRE(synth_make(&o, &b) == 0, "synth");
	rc = vw_scene_new(b.pts, b.n_pts, b.tris, b.n_tris, NULL, &s);
	REQUIRE(rc == 0, "scene: %s", vw_strerror(rc));
	a = vw_scene_asymmetry(s, &xm);
	CHECK_COUNT(fabs(xm) < 0.5, "mid-line %g", xm);
	/* Ground truth: z(x) - z(mirror of x), analytically. */
	for (i = 0; i < b.n_pts; i++) {
		const surf_point *p = &b.pts[i];
		double want = synth_z(&o, p->x, p->y) -
			      synth_z(&o, 2 * xm - p->x, p->y);

		if (isnan(a[i]))
			continue;
		if (fabs(a[i] - want) > worst)
			worst = fabs(a[i] - want);
	}
	CHECK_COUNT(worst < 0.35, "worst asymmetry error %g mm", worst);
	/* The hump's own point is about +12, its mirror about -12. */
	for (i = 0; i < b.n_pts; i++) {
		if (fabs(b.pts[i].x - 60) < 3 && fabs(b.pts[i].y - 40) < 3 &&
		    !isnan(a[i]))
			CHECK_COUNT(a[i] > 10, "hump point %zu asym %g", i, a[i]);
		if (fabs(b.pts[i].x + 60) < 3 && fabs(b.pts[i].y - 40) < 3 &&
		    !isnan(a[i]))
			CHECK_COUNT(a[i] < -10, "mirror point %zu asym %g", i, a[i]);
	}
	vw_scene_range(s, VW_COLOR_ASYMMETRY, &lo, &hi);
	CHECK_COUNT(lo == -hi && hi >= 10 && hi <= 20, "asym range %g..%g", lo, hi);
	vw_scene_range(s, VW_COLOR_DEPTH, &lo, &hi);
	CHECK_COUNT(lo < hi && lo > -1450 && hi < -1300, "depth range %g..%g", lo, hi);
	vw_scene_free(s);
	synth_free(&b);
	return failures != 0;
}

/* ------------------------------------------------------------- view */

static double mat_dist(const double a[9], const double b[9])
{
	double d = 0;
	int k;

	for (k = 0; k < 9; k++)
		d = fmax(d, fabs(a[k] - b[k]));
	return d;
}

static void axis_mat(int axis, double deg, double m[9])
{
	double c = cos(deg * M_PI / 180), s = sin(deg * M_PI / 180);

	memset(m, 0, 9 * sizeof(*m));
	m[0] = m[4] = m[8] = 1;
	if (axis == 0)
		m[4] = c, m[5] = -s, m[7] = s, m[8] = c;
	else if (axis == 1)
		m[0] = c, m[2] = s, m[6] = -s, m[8] = c;
	else
		m[0] = c, m[1] = -s, m[3] = s, m[4] = c;
}

static int t_view_steps(void)
{
	vw_view v;
	double id[9], m[9];
	int i;

	vw_view_init(&v);
	axis_mat(0, 0, id);
	CHECK_COUNT(vw_steps_deg[v.step] == 5, "default step %g", vw_steps_deg[v.step]);
	for (i = 0; i < 72; i++)
		vw_view_rotate_step(&v, 1, 1);
	CHECK_COUNT(mat_dist(v.rot, id) < 1e-9, "72 x 5 deg is not a full turn");
	vw_view_step_change(&v, 1);
	CHECK_COUNT(vw_steps_deg[v.step] == 10, "step after + %g", vw_steps_deg[v.step]);
	for (i = 0; i < 20; i++)
		vw_view_step_change(&v, 1);
	CHECK_COUNT(vw_steps_deg[v.step] == 90, "clamped at %g", vw_steps_deg[v.step]);
	for (i = 0; i < 20; i++)
		vw_view_step_change(&v, -1);
	CHECK_COUNT(vw_steps_deg[v.step] == 1, "clamped at %g", vw_steps_deg[v.step]);
	vw_view_set_euler(&v, 0, 90, 0);
	axis_mat(1, 90, m);
	CHECK_COUNT(mat_dist(v.rot, m) < 1e-12, "euler y 90");
	vw_view_reset(&v);
	CHECK_COUNT(mat_dist(v.rot, id) < 1e-12 && v.zoom == 1, "reset");
	return failures != 0;
}

/* ----------------------------------------------------------- editor */

/* A 6 x 5 lattice, 1 mm apart; its outline has 18 vertices. */
static const uint32_t outline[18] = { 0,  1,  2,  3,  4,  5,  11, 17, 23,
				      29, 28, 27, 26, 25, 24, 18, 12, 6 };

static void lattice(surf_point p[30])
{
	int i, j;

	for (j = 0; j < 5; j++)
		for (i = 0; i < 6; i++)
			p[j * 6 + i] = (surf_point){ i, j, -1000 + 0.1 * i };
}

static int same(const uint32_t *a, size_t na, const uint32_t *b, size_t nb)
{
	return na == nb && !memcmp(a, b, na * sizeof(*a));
}

static int t_editor_script(void)
{
	static const uint32_t want[17] = { 5,  11, 17, 23, 29, 28, 27, 26, 25,
					   24, 18, 12, 6,  0,  1,  2,  9 };
	surf_point p[30];
	vw_editor *ed;
	const uint32_t *bd;
	uint32_t del[4];
	size_t n, i;
	int rc;

	lattice(p);
	rc = vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed);
	REQUIRE(rc == 0, "new: %s", vw_strerror(rc));
	/* Delete the lines from 2 to 5 (through 3 and 4). */
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	CHECK_COUNT(vw_editor_pick(ed, 2) == 0, "%s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pending(ed) == 2, "pending %u", vw_editor_pending(ed));
	CHECK_COUNT(vw_editor_pick(ed, 5) == 0, "%s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_gap_open(ed), "no gap after Delete-Line");
	CHECK_COUNT(vw_editor_mode(ed) == VW_ED_INSERT_LINE, "mode %d",
	      vw_editor_mode(ed));
	bd = vw_editor_boundary(ed, &n);
	CHECK_COUNT(n == 16 && bd[0] == 5 && bd[15] == 2, "chain %zu: %u..%u", n, bd[0],
	      bd[n - 1]);
	/* Insert two lines: 2-9 and 9-5, which closes the gap. */
	CHECK_COUNT(vw_editor_pick(ed, 9) == 0, "%s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pick(ed, 5) == 0, "%s", vw_editor_message(ed));
	CHECK_COUNT(!vw_editor_gap_open(ed), "gap still open");
	bd = vw_editor_boundary(ed, &n);
	CHECK_COUNT(same(bd, n, want, 17), "boundary after the edit (%zu vertices)", n);
	for (i = 0; i < n; i++)
		CHECK_COUNT(vw_editor_segment_inserted(ed, i) == (i >= 15),
		      "segment %zu inserted flag %d", i,
		      vw_editor_segment_inserted(ed, i));
	/* Delete an interior point. */
	vw_editor_set_mode(ed, VW_ED_DELETE_POINT);
	CHECK_COUNT(vw_editor_pick(ed, 14) == 0, "%s", vw_editor_message(ed));
	/* Exit: the check passes and gives the expected outputs. */
	rc = vw_editor_check(ed);
	CHECK_COUNT(rc == 0, "check: %s", vw_editor_message(ed));
	n = vw_editor_deleted(ed, del, 4);
	CHECK_COUNT(n == 1 && del[0] == 14, "deleted %zu", n);
	vw_editor_free(ed);
	return failures != 0;
}

static int t_editor_refusals(void)
{
	surf_point p[30];
	vw_editor *ed;
	size_t n;
	int rc;

	lattice(p);
	REQUIRE(vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed) == 0, "new");
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	rc = vw_editor_pick(ed, 9);
	CHECK_COUNT(rc == VW_E_REFUSED && strstr(vw_editor_message(ed), "not on the boundary"),
	      "interior pick: %d %s", rc, vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pick(ed, 2) == 0, "first end");
	rc = vw_editor_pick(ed, 2);
	CHECK_COUNT(rc == VW_E_REFUSED && strstr(vw_editor_message(ed), "different"),
	      "same end twice: %s", vw_editor_message(ed));
	vw_editor_set_mode(ed, VW_ED_INSERT_LINE);
	rc = vw_editor_pick(ed, 9);
	CHECK_COUNT(rc == VW_E_REFUSED && strstr(vw_editor_message(ed), "no gap"),
	      "insert without a gap: %s", vw_editor_message(ed));
	vw_editor_set_mode(ed, VW_ED_INSERT_POINT);
	rc = vw_editor_pick(ed, 9);
	CHECK_COUNT(rc == VW_E_REFUSED && strstr(vw_editor_message(ed), "not deleted"),
	      "insert a live point: %s", vw_editor_message(ed));
	vw_editor_set_mode(ed, VW_ED_ZOOM);
	CHECK_COUNT(vw_editor_pick(ed, 9) == VW_E_REFUSED, "pick in zoom mode");
	vw_editor_set_mode(ed, VW_ED_DELETE_POINT);
	CHECK_COUNT(vw_editor_pick(ed, 30) == VW_E_INDEX, "index 30 of 30");
	CHECK_COUNT(vw_editor_pick(ed, 14) == 0, "delete 14");
	CHECK_COUNT(vw_editor_pick(ed, 14) == VW_E_REFUSED, "delete 14 twice");

	/* Open a gap, then: tail again, a boundary point, a crossing. */
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	CHECK_COUNT(vw_editor_pick(ed, 2) == 0 && vw_editor_pick(ed, 5) == 0, "gap");
	CHECK_COUNT(vw_editor_check(ed) == VW_E_NOT_SIMPLE &&
		      strstr(vw_editor_message(ed), "open"),
	      "save with a gap: %s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pick(ed, 2) == VW_E_REFUSED, "tail as next point");
	CHECK_COUNT(vw_editor_pick(ed, 11) == VW_E_REFUSED &&
		      strstr(vw_editor_message(ed), "on the boundary"),
	      "boundary point: %s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pick(ed, 14) == VW_E_REFUSED &&
		      strstr(vw_editor_message(ed), "deleted"),
	      "deleted point: %s", vw_editor_message(ed));
	CHECK_COUNT(vw_editor_pick(ed, 9) == 0, "2-9");
	CHECK_COUNT(vw_editor_pick(ed, 8) == 0, "9-8");
	/* 8-3 would cross 2-9. */
	rc = vw_editor_pick(ed, 3);
	CHECK_COUNT(rc == VW_E_REFUSED && strstr(vw_editor_message(ed), "cross"),
	      "crossing: %s", vw_editor_message(ed));
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	CHECK_COUNT(vw_editor_pick(ed, 0) == VW_E_REFUSED, "Delete-Line with a gap open");
	vw_editor_boundary(ed, &n);
	CHECK_COUNT(n == 18, "chain of %zu", n);
	vw_editor_free(ed);
	return failures != 0;
}

static int t_editor_undo(void)
{
	surf_point p[30];
	vw_editor *ed;
	const uint32_t *bd;
	size_t n;

	lattice(p);
	REQUIRE(vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed) == 0, "new");
	CHECK_COUNT(vw_editor_undo(ed) == VW_E_NOTHING, "undo of nothing");
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	vw_editor_pick(ed, 2);
	vw_editor_pick(ed, 5);
	vw_editor_pick(ed, 9);
	vw_editor_pick(ed, 5);
	vw_editor_set_mode(ed, VW_ED_DELETE_POINT);
	vw_editor_pick(ed, 14);
	/* A boundary vertex: taken out, its neighbours joined. */
	CHECK_COUNT(vw_editor_pick(ed, 27) == 0, "%s", vw_editor_message(ed));
	bd = vw_editor_boundary(ed, &n);
	CHECK_COUNT(n == 16 && vw_editor_point_deleted(ed, 27), "after deleting 27");
	CHECK_COUNT(vw_editor_check(ed) == 0, "%s", vw_editor_message(ed));

	CHECK_COUNT(vw_editor_undo(ed) == 0, "undo 27");
	CHECK_COUNT(!vw_editor_point_deleted(ed, 27), "27 back");
	CHECK_COUNT(vw_editor_undo(ed) == 0 && !vw_editor_point_deleted(ed, 14),
	      "undo 14");
	CHECK_COUNT(vw_editor_undo(ed) == 0 && vw_editor_gap_open(ed), "gap reopened");
	CHECK_COUNT(vw_editor_undo(ed) == 0, "undo 2-9");
	bd = vw_editor_boundary(ed, &n);
	CHECK_COUNT(n == 16 && bd[n - 1] == 2, "chain ends at 2 again");
	CHECK_COUNT(vw_editor_undo(ed) == 0, "undo the Delete-Line");
	bd = vw_editor_boundary(ed, &n);
	CHECK_COUNT(same(bd, n, outline, 18), "original boundary restored");
	CHECK_COUNT(!vw_editor_gap_open(ed), "closed");
	CHECK_COUNT(vw_editor_undo(ed) == VW_E_NOTHING, "nothing left");
	/* A half-made Delete-Line pick is dropped by undo, not counted. */
	vw_editor_set_mode(ed, VW_ED_DELETE_LINE);
	vw_editor_pick(ed, 4);
	CHECK_COUNT(vw_editor_undo(ed) == 0 && vw_editor_pending(ed) == UINT32_MAX,
	      "pending dropped");
	vw_editor_free(ed);
	return failures != 0;
}

static int t_editor_click_zoom(void)
{
	surf_point p[30];
	vw_editor *ed;
	double x, y, x29, y29, x29b, y29b, cx, cy;
	int w = 800, h = 700;

	lattice(p);
	REQUIRE(vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed) == 0, "new");
	vw_editor_set_mode(ed, VW_ED_DELETE_POINT);
	vw_editor_project(ed, 14, w, h, &x, &y);
	CHECK_COUNT(vw_editor_click(ed, x + 3, y - 2, w, h) == 0, "%s",
	      vw_editor_message(ed));
	CHECK_COUNT(vw_editor_point_deleted(ed, 14), "clicked point not deleted");
	CHECK_COUNT(vw_editor_click(ed, 2, 2, w, h) == VW_E_REFUSED, "empty corner");
	vw_editor_set_mode(ed, VW_ED_INSERT_POINT);
	vw_editor_project(ed, 15, w, h, &x, &y);
	/* 15 is live; the nearest deleted point is 14, one lattice step
	 * away, more than 15 px at this size: refused. */
	CHECK_COUNT(vw_editor_click(ed, x, y, w, h) == VW_E_REFUSED, "%s",
	      vw_editor_message(ed));
	vw_editor_project(ed, 14, w, h, &x, &y);
	CHECK_COUNT(vw_editor_click(ed, x, y, w, h) == 0 &&
		      !vw_editor_point_deleted(ed, 14),
	      "re-insert by click");

	/* Zoom: the first click centres, the next doubles. */
	vw_editor_set_mode(ed, VW_ED_ZOOM);
	vw_editor_project(ed, 0, w, h, &x, &y);
	CHECK_COUNT(vw_editor_click(ed, x, y, w, h) == 0, "zoom centre");
	vw_editor_project(ed, 0, w, h, &cx, &cy);
	CHECK_COUNT(fabs(cx - w / 2.0) < 1e-6 &&
		      fabs(cy - (30 + (h - 30 - 52) / 2.0)) < 1e-6,
	      "centre at %g %g", cx, cy);
	vw_editor_project(ed, 29, w, h, &x29, &y29);
	CHECK_COUNT(vw_editor_click(ed, 5, 5, w, h) == 0, "zoom x2");
	vw_editor_project(ed, 29, w, h, &x29b, &y29b);
	CHECK_COUNT(fabs((x29b - cx) - 2 * (x29 - cx)) < 1e-6 &&
		      fabs((y29b - cy) - 2 * (y29 - cy)) < 1e-6,
	      "doubled");
	vw_editor_reset_view(ed);
	vw_editor_set_mode(ed, VW_ED_ROTATE);
	CHECK_COUNT(vw_editor_click(ed, x, y, w, h) == VW_E_REFUSED, "click in rotation");
	/* 90 degrees about y: x goes into depth, so 5 projects onto 0's
	 * column (their z differs by 0.5 mm only). */
	vw_editor_step_change(ed, 1);
	vw_editor_step_change(ed, 1);
	vw_editor_step_change(ed, 1);
	vw_editor_step_change(ed, 1);
	vw_editor_step_change(ed, 1);
	vw_editor_rotate(ed, 1, 1);
	vw_editor_project(ed, 0, w, h, &x, &y);
	vw_editor_project(ed, 5, w, h, &cx, &cy);
	/* 0.5 mm of depth apart at about 142 px/mm; 5 mm apart before. */
	CHECK_COUNT(fabs(x - cx) < 80 && fabs(y - cy) < 1e-6, "rotated: %g vs %g", x, cx);
	vw_editor_reset_view(ed);
	vw_editor_project(ed, 0, w, h, &x, &y);
	vw_editor_project(ed, 5, w, h, &cx, &cy);
	CHECK_COUNT(fabs(x - cx) > 400, "unrotated: %g vs %g", x, cx);
	vw_editor_free(ed);
	return failures != 0;
}

static int t_editor_bad_input(void)
{
	surf_point p[30];
	uint32_t b[18], bad = 0;
	vw_editor *ed = NULL;
	int rc;

	lattice(p);
	memcpy(b, outline, sizeof(b));
	b[7] = 99;
	rc = vw_editor_new(p, 30, b, 18, NULL, 0, &bad, &ed);
	CHECK_COUNT(rc == VW_E_INDEX && bad == 99 && !ed, "missing point: %d", rc);
	b[7] = 0;
	rc = vw_editor_new(p, 30, b, 18, NULL, 0, &bad, &ed);
	CHECK_COUNT(rc == VW_E_INDEX && bad == 0, "vertex twice: %d", rc);
	rc = vw_editor_new(p, 30, outline, 18, &outline[3], 1, &bad, &ed);
	CHECK_COUNT(rc == VW_E_INDEX && bad == 3, "deleted on the boundary: %d", rc);
	rc = vw_editor_new(p, 0, outline, 18, NULL, 0, &bad, &ed);
	CHECK_COUNT(rc == VW_E_EMPTY, "no points: %d", rc);
	rc = vw_editor_new(p, 30, outline, 2, NULL, 0, &bad, &ed);
	CHECK_COUNT(rc == VW_E_EMPTY, "2-vertex boundary: %d", rc);
	vw_editor_free(NULL);
	return failures != 0;
}

static int t_editor_clockwise(void)
{
	surf_point p[30];
	uint32_t b[18];
	vw_editor *ed;
	int i;

	lattice(p);
	for (i = 0; i < 18; i++)
		b[i] = outline[17 - i];
	REQUIRE(vw_editor_new(p, 30, b, 18, NULL, 0, NULL, &ed) == 0, "new");
	CHECK_COUNT(vw_editor_check(ed) == VW_E_NOT_SIMPLE &&
		      strstr(vw_editor_message(ed), "clockwise"),
	      "%s", vw_editor_message(ed));
	vw_editor_free(ed);
	return failures != 0;
}

/* --------------------------------------------------------- snapshot */

static int open_offscreen(int w, int h, vw_offscreen **o)
{
	char err[256];
	int rc = vw_offscreen_open(w, h, o, err, sizeof(err));

	if (rc == VW_E_NO_GL) {
		fprintf(stderr, "SKIP: %s\n", err);
		return SKIP;
	}
	if (rc) {
		fprintf(stderr, "offscreen: %s: %s\n", vw_strerror(rc), err);
		return 1;
	}
	return 0;
}

struct fixture {
	synth_back b;
	synth_opts o;
	vw_scene *s;
};

static int fixture_make(struct fixture *f, double hump, int cut)
{
	int rc;

	synth_defaults(&f->o);
	f->o.hump = hump;
	f->o.cut_corner = cut;
	if (synth_make(&f->o, &f->b))
		return -1;
	rc = vw_scene_new(f->b.pts, f->b.n_pts, f->b.tris, f->b.n_tris, NULL,
			  &f->s);
	if (rc)
		fprintf(stderr, "scene: %s\n", vw_strerror(rc));
	return rc;
}

static void fixture_free(struct fixture *f)
{
	vw_scene_free(f->s);
	synth_free(&f->b);
}

static int t_snapshot_coverage(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 560, h = 640, x, y, rc, bx0 = w, bx1 = -1, by0 = h, by1 = -1;
	double x0, y0, x1, y1, expect, share;
	size_t covered = 0;
	uint8_t *img;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	vw_view_init(&v);
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	world_to_px(f.s, &v, w, h, -160, 200, &x0, &y0);
	world_to_px(f.s, &v, w, h, 160, -200, &x1, &y1);
	for (y = 0; y < h; y++)
		for (x = 0; x < w - vw_view_bar_width(&v, w); x++) {
			if (is_bg(img, w, x, y))
				continue;
			/* The status line sits below the model. */
			if (y >= h - 20)
				continue;
			covered++;
			if (x < bx0)
				bx0 = x;
			if (x > bx1)
				bx1 = x;
			if (y < by0)
				by0 = y;
			if (y > by1)
				by1 = y;
		}
	expect = (x1 - x0) * (y1 - y0);
	share = (double)covered / ((double)w * h);
	fprintf(stderr, "covered %zu px (%.1f %% of the image), expected %.0f\n",
		covered, 100 * share, expect);
	CHECK_COUNT(fabs(covered - expect) < 0.02 * expect, "covered %zu vs %.0f",
	      covered, expect);
	CHECK_COUNT(fabs(bx0 - x0) <= 1.5 && fabs(bx1 + 1 - x1) <= 1.5 &&
		      fabs(by0 - y0) <= 1.5 && fabs(by1 + 1 - y1) <= 1.5,
	      "box %d..%d x %d..%d vs %.1f..%.1f x %.1f..%.1f", bx0, bx1, by0,
	      by1, x0, x1, y0, y1);
	free(img);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

/* Mean brightness of the model's pixels left and right of its centre. */
static void halves(const uint8_t *img, int w, int h, int aw, double *left,
		   double *right)
{
	double sl = 0, sr = 0;
	size_t nl = 0, nr = 0;
	int x, y;

	for (y = 0; y < h - 20; y++)
		for (x = 0; x < aw; x++) {
			double c[3];

			if (is_bg(img, w, x, y))
				continue;
			rgb_at(img, w, x, y, c);
			if (x < aw / 2)
				sl += c[0] + c[1] + c[2], nl++;
			else
				sr += c[0] + c[1] + c[2], nr++;
		}
	*left = nl ? sl / nl : 0;
	*right = nr ? sr / nr : 0;
}

static int t_snapshot_light(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 480, h = 560, rc, aw;
	double l1, r1, l2, r2;
	uint8_t *img;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	vw_view_init(&v);
	aw = w - vw_view_bar_width(&v, w);
	img = malloc((size_t)w * h * 4);
	v.light[0] = -1.5, v.light[1] = 0, v.light[2] = 1.0;
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	halves(img, w, h, aw, &l1, &r1);
	v.light[0] = 1.5;
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	halves(img, w, h, aw, &l2, &r2);
	fprintf(stderr, "light left: %.3f | %.3f   light right: %.3f | %.3f\n",
		l1, r1, l2, r2);
	/* The dome's left half faces left: lit from the left it is the
	 * brighter half, lit from the right the darker. */
	CHECK_COUNT(l1 > r1 + 0.05, "lit from the left: %.3f vs %.3f", l1, r1);
	CHECK_COUNT(r2 > l2 + 0.05, "lit from the right: %.3f vs %.3f", l2, r2);
	CHECK_COUNT(fabs(l1 - r2) < 0.02, "mirror lighting should mirror: %.3f %.3f",
	      l1, r2);
	/* No diffuse term: flat ambient, the halves equal. */
	v.diffuse = 0;
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	halves(img, w, h, aw, &l2, &r2);
	CHECK_COUNT(l2 < l1 && fabs(l2 - r2) < 0.02, "ambient only: %.3f %.3f", l2, r2);
	free(img);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

static size_t count_edges(const uint8_t *img, int w, int h, int aw)
{
	size_t n = 0;
	int x, y;

	for (y = 0; y < h - 20; y++)
		for (x = 0; x < aw; x++)
			n += is_edge(img, w, x, y);
	return n;
}

static int t_snapshot_edges(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 480, h = 560, rc, aw;
	size_t off, on, again;
	uint8_t *img;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	vw_view_init(&v);
	aw = w - vw_view_bar_width(&v, w);
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	off = count_edges(img, w, h, aw);
	v.edges = 1;
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	on = count_edges(img, w, h, aw);
	v.edges = 0;
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	again = count_edges(img, w, h, aw);
	fprintf(stderr, "edge pixels: off %zu, on %zu, off again %zu\n", off, on,
		again);
	/* 40 x 50 cells of ~9 px: each cell's 3 edges give ~25 px. */
	CHECK_COUNT(off < 50 && again == off, "edges off: %zu, %zu", off, again);
	CHECK_COUNT(on > 20000, "edges on: %zu", on);
	free(img);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

static int t_snapshot_back_side(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 480, h = 560, rc, aw, x, y;
	uint8_t *front, *back;
	size_t agree = 0, same_unmirrored = 0, total = 0;
	double c[3];

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 0, 1) == 0, "fixture");
	vw_view_init(&v);
	aw = w - vw_view_bar_width(&v, w);
	front = malloc((size_t)w * h * 4);
	back = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, front) == 0, "draw");
	rgb_at(front, w, aw / 2, h / 2, c);
	/* The centre is the nearest part of the dome: red in depth. */
	CHECK_COUNT(c[0] > 1.8 * c[1] && c[0] > 2 * c[2], "front centre %.2f %.2f %.2f",
	      c[0], c[1], c[2]);
	vw_view_rotate(&v, 1, 180);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, back) == 0, "draw");
	rgb_at(back, w, aw / 2, h / 2, c);
	/* From behind: the back-face colour (beige), not the depth map. */
	CHECK_COUNT(c[1] > 0.8 * c[0] && c[2] > 0.7 * c[0], "back centre %.2f %.2f %.2f",
	      c[0], c[1], c[2]);
	/* The silhouette is mirrored about the drawing area's centre: the
	 * cut corner moves from top-left to top-right. */
	for (y = 0; y < h - 20; y++)
		for (x = 0; x < aw; x++) {
			int xm = aw - 1 - x;
			int a = !is_bg(front, w, x, y), b = !is_bg(back, w, xm, y);
			int bu = !is_bg(back, w, x, y);

			if (!a && !b && !bu)
				continue;
			total++;
			agree += a == b;
			same_unmirrored += a == bu;
		}
	fprintf(stderr, "mirrored agreement %.4f, unmirrored %.4f\n",
		(double)agree / total, (double)same_unmirrored / total);
	CHECK_COUNT(agree > 0.99 * total, "mirrored silhouette %zu of %zu", agree, total);
	CHECK_COUNT(same_unmirrored < 0.97 * total, "unmirrored should differ");
	free(front);
	free(back);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

static int t_snapshot_asymmetry(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 480, h = 560, rc;
	double px, py, c[3], d[3], e[3];
	uint8_t *img;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 12, 0) == 0, "fixture");
	vw_view_init(&v);
	v.color = VW_COLOR_ASYMMETRY;
	v.diffuse = 0;
	v.ambient = 1;
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	world_to_px(f.s, &v, w, h, 60, 40, &px, &py);
	rgb_at(img, w, (int)px, (int)py, c);
	world_to_px(f.s, &v, w, h, -60, 40, &px, &py);
	rgb_at(img, w, (int)px, (int)py, d);
	world_to_px(f.s, &v, w, h, 100, -150, &px, &py);
	rgb_at(img, w, (int)px, (int)py, e);
	fprintf(stderr, "hump %.2f %.2f %.2f  mirror %.2f %.2f %.2f  flat %.2f "
			"%.2f %.2f\n",
		c[0], c[1], c[2], d[0], d[1], d[2], e[0], e[1], e[2]);
	CHECK_COUNT(c[0] > c[2] + 0.3, "hump is red");
	CHECK_COUNT(d[2] > d[0] + 0.3, "mirror is blue");
	CHECK_COUNT(e[0] > 0.85 && e[1] > 0.85 && e[2] > 0.85, "symmetric part white");
	free(img);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

static int t_snapshot_png(void)
{
	struct fixture f;
	vw_offscreen *o;
	vw_view v;
	int w = 300, h = 340, rc, x, y;
	uint8_t *img, *back;
	char *buf = NULL;
	size_t len = 0, diff = 0;
	FILE *mf;
	png_image pi;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	REQUIRE(fixture_make(&f, 8, 0) == 0, "fixture");
	vw_view_init(&v);
	v.edges = 1;
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_scene(o, f.s, &v, img) == 0, "draw");
	mf = open_memstream(&buf, &len);
	REQUIRE(vw_png_write(mf, img, w, h) == 0, "png");
	fclose(mf);
	memset(&pi, 0, sizeof(pi));
	pi.version = PNG_IMAGE_VERSION;
	REQUIRE(png_image_begin_read_from_memory(&pi, buf, len), "decode: %s",
		pi.message);
	CHECK_COUNT(pi.width == (unsigned)w && pi.height == (unsigned)h, "size");
	pi.format = PNG_FORMAT_RGBA;
	back = malloc(PNG_IMAGE_SIZE(pi));
	REQUIRE(png_image_finish_read(&pi, NULL, back, 0, NULL), "read");
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			size_t i = ((size_t)y * w + x) * 4;

			diff += memcmp(&img[i], &back[i], 3) != 0;
		}
	CHECK_COUNT(diff == 0, "%zu pixels differ after the round trip", diff);
	CHECK_COUNT(vw_png_write(NULL, img, w, h) == -EINVAL, "NULL file");
	free(back);
	free(buf);
	free(img);
	fixture_free(&f);
	vw_offscreen_close(o);
	return failures != 0;
}

static size_t count_color(const uint8_t *img, int w, int h, int r, int g,
			  int b)
{
	size_t n = 0;
	int i;

	for (i = 0; i < w * h; i++)
		n += abs(img[4 * i] - r) < 8 && abs(img[4 * i + 1] - g) < 8 &&
		     abs(img[4 * i + 2] - b) < 8;
	return n;
}

static int t_snapshot_editor(void)
{
	surf_point p[30];
	vw_editor *ed;
	vw_offscreen *o;
	int w = 640, h = 560, rc;
	size_t ins0, ins1, del0, del1;
	uint8_t *img;

	if ((rc = open_offscreen(w, h, &o)))
		return rc;
	lattice(p);
	REQUIRE(vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed) == 0, "new");
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_editor(o, ed, img) == 0, "draw");
	ins0 = count_color(img, w, h, 64, 217, 242);
	del0 = count_color(img, w, h, 242, 51, 51);
	vw_editor_pick(ed, 2);
	vw_editor_pick(ed, 5);
	vw_editor_pick(ed, 9);
	vw_editor_pick(ed, 5);
	vw_editor_set_mode(ed, VW_ED_DELETE_POINT);
	vw_editor_pick(ed, 14);
	REQUIRE(vw_offscreen_draw_editor(o, ed, img) == 0, "draw");
	ins1 = count_color(img, w, h, 64, 217, 242);
	del1 = count_color(img, w, h, 242, 51, 51);
	fprintf(stderr, "inserted-line px %zu -> %zu, deleted px %zu -> %zu\n",
		ins0, ins1, del0, del1);
	CHECK_COUNT(ins0 == 0 && ins1 > 200, "inserted lines drawn in their colour");
	CHECK_COUNT(del0 == 0 && del1 >= 30, "deleted point drawn in its colour");
	free(img);
	vw_editor_free(ed);
	vw_offscreen_close(o);
	return failures != 0;
}


/* A 16-bit 12-bit-deep frame: a left-to-right ramp, marks on a grid. */
static int t_snapshot_preview(void)
{
	enum { IW = 320, IH = 200 };
	static const uint8_t want[VW_MARK_N_STATES][3] = {
		{ 51, 230, 77 }, { 250, 217, 51 }, { 242, 51, 51 },
		{ 115, 140, 204 }, { 242, 77, 242 },
	};
	vw_offscreen *o;
	uint16_t *pix = malloc(IW * IH * sizeof(*pix));
	uint8_t *img;
	vw_mark marks[VW_MARK_N_STATES];
	vw_preview_frame f;
	int w = 640, h = 400 + 26, rc, x, y, k;
	double c[3];

	if ((rc = open_offscreen(w, h, &o))) {
		free(pix);
		return rc;
	}
	for (y = 0; y < IH; y++)
		for (x = 0; x < IW; x++)
			pix[y * IW + x] = (uint16_t)(x * 4095 / (IW - 1));
	for (k = 0; k < VW_MARK_N_STATES; k++)
		marks[k] = (vw_mark){ 40.0f + 50 * k, 100.0f, k };
	memset(&f, 0, sizeof(f));
	f.image = (vw_image){ IW, IH, 16, 12, IW * sizeof(*pix), pix };
	f.marks = marks;
	f.n_marks = VW_MARK_N_STATES;
	f.status = "5 DOTS - TEST";
	img = malloc((size_t)w * h * 4);
	REQUIRE(vw_offscreen_draw_preview(o, &f, img) == 0, "draw");
	/* The image fills 640 x 400 at scale 2: the ramp's ends are black
	 * and white (12-bit full scale), the middle mid-grey. */
	rgb_at(img, w, 1, 20, c);
	CHECK_COUNT(c[0] < 0.03, "left end %.3f", c[0]);
	rgb_at(img, w, 638, 20, c);
	CHECK_COUNT(c[0] > 0.97, "right end %.3f", c[0]);
	rgb_at(img, w, 320, 20, c);
	CHECK_COUNT(fabs(c[0] - 0.5) < 0.03 && c[0] == c[2], "middle %.3f", c[0]);
	for (k = 0; k < VW_MARK_N_STATES; k++) {
		const uint8_t *p = img + ((size_t)(2 * 100 + 1) * w +
					  (size_t)(2 * (40 + 50 * k) + 1)) * 4;

		CHECK_COUNT(abs(p[0] - want[k][0]) < 4 && abs(p[1] - want[k][1]) < 4 &&
			      abs(p[2] - want[k][2]) < 4,
		      "mark %d: %d %d %d", k, p[0], p[1], p[2]);
	}
	/* The status bar at the bottom has text in it. */
	CHECK_COUNT(count_color(img, w, h, 235, 235, 235) > 50, "no status text");
	/* Bad images are refused, not drawn. */
	f.image.stride = 10;
	CHECK_COUNT(vw_offscreen_draw_preview(o, &f, img) == -EINVAL, "short stride");
	free(img);
	free(pix);
	vw_offscreen_close(o);
	return failures != 0;
}

/* ----------------------------------------------------------- window */

static int open_window(const vw_scene *s, vw_window **win)
{
	char err[256];
	int rc = vw_window_open(s, NULL, 0, 0, "viewer test", win, err,
				sizeof(err));

	if (rc == VW_E_NO_DISPLAY || rc == VW_E_NO_GL) {
		fprintf(stderr, "SKIP: %s\n", err);
		return SKIP;
	}
	if (rc) {
		fprintf(stderr, "window: %s: %s\n", vw_strerror(rc), err);
		return 1;
	}
	return 0;
}

static int t_window_open(void)
{
	struct fixture f;
	vw_window *win;
	uint8_t *img;
	int rc, w, h, x, y;
	size_t covered = 0;
	double lo[3], hi[3];

	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	if ((rc = open_window(f.s, &win))) {
		fixture_free(&f);
		return rc;
	}
	REQUIRE(vw_window_draw(win) == 0, "draw");
	img = malloc(IMG_CAP);
	CHECK_COUNT(vw_window_read(win, img, 16, &w, &h) == -ENOSPC, "small buffer");
	REQUIRE(vw_window_read(win, img, IMG_CAP, &w, &h) == 0, "read");
	vw_scene_bounds(f.s, lo, hi);
	/* Sized to the data: the drawing area has the x-y box's aspect. */
	CHECK_COUNT(fabs((double)(w - vw_view_bar_width(vw_window_view(win), w)) / h -
		   (hi[0] - lo[0]) / (hi[1] - lo[1])) < 0.01,
	      "window %dx%d", w, h);
	for (y = 0; y < h - 20; y++)
		for (x = 0; x < w; x++)
			covered += !is_bg(img, w, x, y);
	fprintf(stderr, "window %dx%d, %.1f %% covered\n", w, h,
		100.0 * covered / ((double)w * h));
	CHECK_COUNT(covered > 0.55 * w * h, "covered %zu", covered);
	CHECK_COUNT(!vw_window_should_close(win), "closing by itself");
	vw_glfw_key(vw_window_glfw(win), GLFW_KEY_E, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_window_should_close(win), "E does not exit");
	free(img);
	vw_window_close(win);
	fixture_free(&f);
	return failures != 0;
}

static int t_window_keys(void)
{
	struct fixture f;
	vw_window *win;
	GLFWwindow *gw;
	vw_view *v;
	double m[9], id[9];
	uint8_t *img, *img2;
	int rc, w, h, aw;
	size_t e0, e1;

	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	if ((rc = open_window(f.s, &win))) {
		fixture_free(&f);
		return rc;
	}
	gw = vw_window_glfw(win);
	v = vw_window_view(win);
	axis_mat(0, 0, id);
	vw_glfw_key(gw, GLFW_KEY_RIGHT, 0, GLFW_PRESS, 0);
	axis_mat(1, 5, m);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-12, "RIGHT: +5 about y");
	vw_glfw_key(gw, GLFW_KEY_RIGHT, 0, GLFW_RELEASE, 0);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-12, "release does nothing");
	vw_glfw_key(gw, GLFW_KEY_LEFT, 0, GLFW_REPEAT, 0);
	CHECK_COUNT(mat_dist(v->rot, id) < 1e-12, "LEFT (repeat): back");
	vw_glfw_char(gw, '+');
	CHECK_COUNT(vw_steps_deg[v->step] == 10, "+ -> 10");
	vw_glfw_key(gw, GLFW_KEY_DOWN, 0, GLFW_PRESS, 0);
	axis_mat(0, 10, m);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-12, "DOWN: +10 about x");
	vw_glfw_key(gw, GLFW_KEY_R, 0, GLFW_PRESS, 0);
	CHECK_COUNT(mat_dist(v->rot, id) < 1e-12, "R resets");
	vw_glfw_key(gw, GLFW_KEY_LEFT, 0, GLFW_PRESS, GLFW_MOD_SHIFT);
	axis_mat(2, 10, m);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-12, "Shift+LEFT: +10 about z");
	vw_glfw_key(gw, GLFW_KEY_RIGHT, 0, GLFW_PRESS, GLFW_MOD_ALT);
	CHECK_COUNT(mat_dist(v->rot, id) < 1e-12, "Alt+RIGHT: back");
	vw_glfw_char(gw, '-');
	vw_glfw_char(gw, '-');
	CHECK_COUNT(vw_steps_deg[v->step] == 2, "- - -> 2");
	vw_glfw_key(gw, GLFW_KEY_F1, 0, GLFW_PRESS, 0);
	CHECK_COUNT(v->help, "F1 shows help");
	vw_glfw_key(gw, GLFW_KEY_H, 0, GLFW_PRESS, 0);
	CHECK_COUNT(!v->help, "H hides it");
	vw_glfw_key(gw, GLFW_KEY_C, 0, GLFW_PRESS, 0);
	CHECK_COUNT(v->color == VW_COLOR_ASYMMETRY, "C: asymmetry");
	vw_glfw_key(gw, GLFW_KEY_C, 0, GLFW_PRESS, 0);

	/* '.' toggles edges: on screen too. */
	img = malloc(IMG_CAP);
	img2 = malloc(IMG_CAP);
	REQUIRE(vw_window_draw(win) == 0, "draw");
	REQUIRE(vw_window_read(win, img, IMG_CAP, &w, &h) == 0, "read");
	aw = w - vw_view_bar_width(v, w);
	e0 = count_edges(img, w, h, aw);
	vw_glfw_key(gw, GLFW_KEY_PERIOD, 0, GLFW_PRESS, 0);
	CHECK_COUNT(v->edges, ". turns edges on");
	REQUIRE(vw_window_draw(win) == 0, "draw");
	REQUIRE(vw_window_read(win, img2, IMG_CAP, &w, &h) == 0, "read");
	e1 = count_edges(img2, w, h, aw);
	fprintf(stderr, "edge pixels %zu -> %zu\n", e0, e1);
	CHECK_COUNT(e0 < 50 && e1 > 20000, "edges on screen %zu -> %zu", e0, e1);
	/* A rotation changes the picture. */
	vw_glfw_key(gw, GLFW_KEY_PERIOD, 0, GLFW_PRESS, 0);
	vw_glfw_key(gw, GLFW_KEY_RIGHT, 0, GLFW_PRESS, 0);
	REQUIRE(vw_window_draw(win) == 0, "draw");
	REQUIRE(vw_window_read(win, img2, IMG_CAP, &w, &h) == 0, "read");
	CHECK_COUNT(memcmp(img, img2, (size_t)w * h * 4) != 0, "rotation not shown");
	vw_glfw_key(gw, GLFW_KEY_ESCAPE, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_window_should_close(win), "Esc exits");
	free(img);
	free(img2);
	vw_window_close(win);
	fixture_free(&f);
	return failures != 0;
}

static int t_window_mouse(void)
{
	struct fixture f;
	vw_window *win;
	GLFWwindow *gw;
	vw_view *v;
	double m[9];
	int rc;

	REQUIRE(fixture_make(&f, 0, 0) == 0, "fixture");
	if ((rc = open_window(f.s, &win))) {
		fixture_free(&f);
		return rc;
	}
	gw = vw_window_glfw(win);
	v = vw_window_view(win);
	/* Left drag 60 px right: orbit 30 degrees about y. */
	vw_glfw_cursor_pos(gw, 100, 100);
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
	vw_glfw_cursor_pos(gw, 130, 100);
	vw_glfw_cursor_pos(gw, 160, 100);
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 0);
	vw_glfw_cursor_pos(gw, 300, 300);
	axis_mat(1, 30, m);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-9, "orbit about y");
	/* Right drag: pan, y up. */
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_RIGHT, GLFW_PRESS, 0);
	vw_glfw_cursor_pos(gw, 320, 290);
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_RIGHT, GLFW_RELEASE, 0);
	CHECK_COUNT(v->pan[0] == 20 && v->pan[1] == 10, "pan %g %g", v->pan[0],
	      v->pan[1]);
	CHECK_COUNT(mat_dist(v->rot, m) < 1e-9, "pan does not rotate");
	vw_glfw_scroll(gw, 0, 2);
	CHECK_COUNT(fabs(v->zoom - 1.21) < 1e-12, "zoom %g", v->zoom);
	vw_glfw_key(gw, GLFW_KEY_R, 0, GLFW_PRESS, 0);
	CHECK_COUNT(v->zoom == 1 && v->pan[0] == 0, "R resets zoom and pan");
	REQUIRE(vw_window_draw(win) == 0, "draw");
	vw_window_close(win);
	fixture_free(&f);
	return failures != 0;
}

static int t_window_editor(void)
{
	surf_point p[30];
	vw_editor *ed;
	vw_editor_window *ew;
	GLFWwindow *gw;
	char err[256];
	int rc, w, h, i;
	double x, y;
	const uint32_t picks[] = { 2, 5, 9, 5 };
	uint8_t *img;

	lattice(p);
	REQUIRE(vw_editor_new(p, 30, outline, 18, NULL, 0, NULL, &ed) == 0, "new");
	rc = vw_editor_window_open(ed, 700, 600, "editor test", &ew, err,
				   sizeof(err));
	if (rc == VW_E_NO_DISPLAY || rc == VW_E_NO_GL) {
		fprintf(stderr, "SKIP: %s\n", err);
		vw_editor_free(ed);
		return SKIP;
	}
	REQUIRE(rc == 0, "%s", err);
	gw = vw_editor_window_glfw(ew);
	REQUIRE(vw_editor_window_draw(ew) == 0, "draw");
	img = malloc(IMG_CAP);
	REQUIRE(vw_editor_window_read(ew, img, IMG_CAP, &w, &h) == 0, "read");
	vw_glfw_key(gw, GLFW_KEY_3, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_editor_mode(ed) == VW_ED_DELETE_LINE, "3: Delete-Line");
	for (i = 0; i < 4; i++) {
		vw_editor_project(ed, picks[i], w, h, &x, &y);
		vw_glfw_cursor_pos(gw, x + 1, y + 1);
		vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
		vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 0);
		CHECK_COUNT(!strstr(vw_editor_message(ed), "cross") &&
			      !strstr(vw_editor_message(ed), "no point"),
		      "pick %u: %s", picks[i], vw_editor_message(ed));
	}
	CHECK_COUNT(!vw_editor_gap_open(ed), "gap closed by clicks");
	vw_glfw_key(gw, GLFW_KEY_1, 0, GLFW_PRESS, 0);
	vw_editor_project(ed, 14, w, h, &x, &y);
	vw_glfw_cursor_pos(gw, x, y);
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
	CHECK_COUNT(vw_editor_point_deleted(ed, 14), "click deletes 14");
	vw_glfw_key(gw, GLFW_KEY_Z, 0, GLFW_PRESS, GLFW_MOD_CONTROL);
	CHECK_COUNT(!vw_editor_point_deleted(ed, 14), "Ctrl+Z undoes");
	vw_glfw_key(gw, GLFW_KEY_U, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_editor_gap_open(ed), "U undoes the closing line");
	vw_glfw_key(gw, GLFW_KEY_E, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_editor_window_state(ew) == 0 &&
		      strstr(vw_editor_message(ed), "cannot save"),
	      "E with an open gap: %s", vw_editor_message(ed));
	vw_glfw_key(gw, GLFW_KEY_4, 0, GLFW_PRESS, 0);
	vw_editor_project(ed, 5, w, h, &x, &y);
	vw_glfw_cursor_pos(gw, x, y);
	vw_glfw_mouse_button(gw, GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
	REQUIRE(vw_editor_window_draw(ew) == 0, "draw");
	vw_glfw_key(gw, GLFW_KEY_E, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_editor_window_state(ew) == 1, "E saves: %s",
	      vw_editor_message(ed));
	free(img);
	vw_editor_window_close(ew);
	vw_editor_free(ed);
	return failures != 0;
}


static int t_window_preview(void)
{
	uint8_t pix[64 * 48];
	vw_preview_window *pw;
	vw_preview_frame f;
	vw_mark m = { 10, 10, VW_MARK_POINT };
	char err[256];
	int rc, i;

	for (i = 0; i < 64 * 48; i++)
		pix[i] = (uint8_t)(i % 64 * 4);
	rc = vw_preview_window_open(0, 0, "preview test", &pw, err, sizeof(err));
	if (rc == VW_E_NO_DISPLAY || rc == VW_E_NO_GL) {
		fprintf(stderr, "SKIP: %s\n", err);
		return SKIP;
	}
	REQUIRE(rc == 0, "%s", err);
	memset(&f, 0, sizeof(f));
	f.image = (vw_image){ 64, 48, 8, 8, 64, pix };
	f.marks = &m;
	f.n_marks = 1;
	f.status = "1 DOT";
	for (i = 0; i < 3; i++)
		CHECK_COUNT(vw_preview_window_show(pw, &f) == 0, "frame %d", i);
	vw_glfw_key(vw_preview_window_glfw(pw), GLFW_KEY_Q, 0, GLFW_PRESS, 0);
	CHECK_COUNT(vw_preview_window_show(pw, &f) == 1, "Q closes");
	vw_preview_window_close(pw);
	return failures != 0;
}

/* ------------------------------------------------------------- main */

static const struct {
	const char *name;
	int (*fn)(void);
} cases[] = {
	{ "scene.bad_input", t_scene_bad_input },
	{ "scene.bounds_area", t_scene_bounds_area },
	{ "scene.asym_symmetric", t_scene_asym_symmetric },
	{ "scene.asym_hump", t_scene_asym_hump },
	{ "view.steps", t_view_steps },
	{ "editor.script", t_editor_script },
	{ "editor.refusals", t_editor_refusals },
	{ "editor.undo", t_editor_undo },
	{ "editor.click_zoom", t_editor_click_zoom },
	{ "editor.bad_input", t_editor_bad_input },
	{ "editor.clockwise", t_editor_clockwise },
	{ "snapshot.coverage", t_snapshot_coverage },
	{ "snapshot.light", t_snapshot_light },
	{ "snapshot.edges", t_snapshot_edges },
	{ "snapshot.back_side", t_snapshot_back_side },
	{ "snapshot.asymmetry", t_snapshot_asymmetry },
	{ "snapshot.png", t_snapshot_png },
	{ "snapshot.editor", t_snapshot_editor },
	{ "snapshot.preview", t_snapshot_preview },
	{ "window.open", t_window_open },
	{ "window.keys", t_window_keys },
	{ "window.mouse", t_window_mouse },
	{ "window.editor", t_window_editor },
	{ "window.preview", t_window_preview },
};

int main(int argc, char **argv)
{
	size_t i;

	if (argc != 2) {
		fprintf(stderr, "usage: viewer_tests CASE\n");
		return 2;
	}
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++)
		if (!strcmp(argv[1], cases[i].name)) {
			int rc = cases[i].fn();

			if (rc == SKIP)
				return SKIP;
			return rc || failures ? 1 : 0;
		}
	fprintf(stderr, "viewer_tests: no case '%s'\n", argv[1]);
	return 2;
}
