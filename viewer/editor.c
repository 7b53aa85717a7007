/*
 * The boundary editor's state machine (thesis 3.5.4): picks in, boundary,
 * deleted points and messages out. No GL, no display: the window only
 * translates clicks and keys into these calls.
 *
 * The boundary is a list of point indices. Delete-Line between A and B
 * takes out the segments from A to B in the boundary's direction and
 * leaves an open gap; the list is then kept as the chain B ... A, so the
 * gap runs from the last vertex back to the first. Insert-Line appends the
 * picked points after A, and picking B closes the gap (thesis: the inserted
 * lines start at the first end of the deletion and end at the second).
 */
#include "viewer/internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static const char *const mode_names[VW_ED_N_MODES] = {
	"DELETE-POINT", "INSERT-POINT", "DELETE-LINE",
	"INSERT-LINE",  "ZOOM",         "ROTATION",
};

static const char *const mode_help[VW_ED_N_MODES] = {
	"DELETE-POINT: CLICK A POINT TO TAKE IT OUT OF THE DATA",
	"INSERT-POINT: CLICK A DELETED (RED) POINT TO PUT IT BACK",
	"DELETE-LINE: CLICK TWO BOUNDARY POINTS; THE LINES FROM THE FIRST TO "
	"THE SECOND (BOUNDARY DIRECTION) GO",
	"INSERT-LINE: CLICK POINTS ONE AFTER ANOTHER FROM THE GAP'S START; "
	"CLICK ITS END TO CLOSE",
	"ZOOM: FIRST CLICK SETS THE CENTRE, EACH LATER CLICK DOUBLES; R RESETS",
	"ROTATION: X Y Z ROTATE (SHIFT REVERSES), + - STEP, R RESETS",
};

static void say(vw_editor *ed, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(ed->msg, sizeof(ed->msg), fmt, ap);
	va_end(ap);
}

static int refuse(vw_editor *ed, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(ed->msg, sizeof(ed->msg), fmt, ap);
	va_end(ap);
	return VW_E_REFUSED;
}

static int state_alloc(struct vw_ed_state *s, size_t n)
{
	s->bound = malloc(n * sizeof(*s->bound));
	s->inserted = calloc(n, 1);
	s->deleted = calloc(n, 1);
	if (!s->bound || !s->inserted || !s->deleted)
		return -ENOMEM;
	return 0;
}

static void state_free(struct vw_ed_state *s)
{
	free(s->bound);
	free(s->inserted);
	free(s->deleted);
	memset(s, 0, sizeof(*s));
}

static void state_copy(struct vw_ed_state *d, const struct vw_ed_state *s,
		       size_t n)
{
	memcpy(d->bound, s->bound, s->n_bound * sizeof(*s->bound));
	memcpy(d->inserted, s->inserted, s->n_bound);
	memcpy(d->deleted, s->deleted, n);
	d->n_bound = s->n_bound;
	d->gap = s->gap;
}

int vw_editor_new(const surf_point *pts, size_t n_pts, const uint32_t *bound,
		  size_t n_bound, const uint32_t *deleted, size_t n_deleted,
		  uint32_t *bad, vw_editor **out)
{
	vw_editor *ed;
	double lo[3] = { INFINITY, INFINITY, INFINITY };
	double hi[3] = { -INFINITY, -INFINITY, -INFINITY };
	uint8_t *seen;
	size_t i;
	int k, rc;

	if (!pts || !n_pts || !bound || n_bound < 3)
		return VW_E_EMPTY;
	if (n_pts > UINT32_MAX - 1)
		return -EINVAL;
	for (i = 0; i < n_pts; i++)
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y) ||
		    !isfinite(pts[i].z)) {
			if (bad)
				*bad = (uint32_t)i;
			return VW_E_NONFINITE;
		}
	ed = calloc(1, sizeof(*ed));
	seen = calloc(n_pts, 1);
	if (!ed || !seen) {
		rc = -ENOMEM;
		goto err_free;
	}
	ed->pts = pts;
	ed->n_pts = n_pts;
	rc = state_alloc(&ed->st, n_pts);
	if (rc)
		goto err_free;
	for (i = 0; i < n_deleted; i++) {
		if (deleted[i] >= n_pts) {
			if (bad)
				*bad = deleted[i];
			rc = VW_E_INDEX;
			goto err_free;
		}
		ed->st.deleted[deleted[i]] = 1;
	}
	for (i = 0; i < n_bound; i++) {
		uint32_t v = bound[i];

		if (v >= n_pts || seen[v] || ed->st.deleted[v]) {
			if (bad)
				*bad = v;
			rc = VW_E_INDEX;
			goto err_free;
		}
		seen[v] = 1;
		ed->st.bound[i] = v;
	}
	ed->st.n_bound = n_bound;
	for (i = 0; i < n_pts; i++)
		for (k = 0; k < 3; k++) {
			double c = k == 0 ? pts[i].x : k == 1 ? pts[i].y : pts[i].z;

			lo[k] = fmin(lo[k], c);
			hi[k] = fmax(hi[k], c);
		}
	for (k = 0; k < 3; k++)
		ed->centre[k] = 0.5 * (lo[k] + hi[k]);
	for (k = 0; k < 2; k++) {
		ed->half[k] = 0.5 * (hi[k] - lo[k]);
		if (!(ed->half[k] > 0))
			ed->half[k] = 1.0;
	}
	ed->mode = VW_ED_DELETE_LINE;
	ed->pending = UINT32_MAX;
	ed->step = 2;
	vw_mat3_identity(ed->rot);
	ed->zoom = 1.0;
	say(ed, "%zu points, %zu boundary vertices, %zu deleted", n_pts,
	    n_bound, n_deleted);
	free(seen);
	*out = ed;
	return 0;

err_free:
	free(seen);
	vw_editor_free(ed);
	return rc;
}

void vw_editor_free(vw_editor *ed)
{
	size_t i;

	if (!ed)
		return;
	state_free(&ed->st);
	for (i = 0; i < VW_ED_UNDO_MAX; i++)
		state_free(&ed->undo[i]);
	free(ed);
}

/* Saves the state before a change. Fails only for lack of memory. */
static int undo_push(vw_editor *ed)
{
	struct vw_ed_state *s = &ed->undo[ed->undo_head];

	if (!s->bound) {
		int rc = state_alloc(s, ed->n_pts);

		if (rc) {
			state_free(s);
			say(ed, "out of memory: change not made");
			return rc;
		}
	}
	state_copy(s, &ed->st, ed->n_pts);
	ed->undo_head = (ed->undo_head + 1) % VW_ED_UNDO_MAX;
	if (ed->n_undo < VW_ED_UNDO_MAX)
		ed->n_undo++;
	return 0;
}

int vw_editor_undo(vw_editor *ed)
{
	if (ed->pending != UINT32_MAX) {
		say(ed, "first pick %u dropped", ed->pending);
		ed->pending = UINT32_MAX;
		return 0;
	}
	if (!ed->n_undo) {
		say(ed, "nothing to undo");
		return VW_E_NOTHING;
	}
	ed->undo_head = (ed->undo_head + VW_ED_UNDO_MAX - 1) % VW_ED_UNDO_MAX;
	ed->n_undo--;
	state_copy(&ed->st, &ed->undo[ed->undo_head], ed->n_pts);
	say(ed, "undone (%zu more step%s to undo)", ed->n_undo,
	    ed->n_undo == 1 ? "" : "s");
	return 0;
}

void vw_editor_set_mode(vw_editor *ed, enum vw_ed_mode mode)
{
	if ((unsigned)mode >= VW_ED_N_MODES)
		return;
	ed->mode = mode;
	ed->pending = UINT32_MAX;
	say(ed, "%s", mode_names[mode]);
}

enum vw_ed_mode vw_editor_mode(const vw_editor *ed)
{
	return ed->mode;
}

const char *vw_editor_mode_name(enum vw_ed_mode mode)
{
	return (unsigned)mode < VW_ED_N_MODES ? mode_names[mode] : "?";
}

const char *vw_editor_help(const vw_editor *ed)
{
	return mode_help[ed->mode];
}

const char *vw_editor_message(const vw_editor *ed)
{
	return ed->msg;
}

static size_t bound_pos(const vw_editor *ed, uint32_t idx)
{
	size_t i;

	for (i = 0; i < ed->st.n_bound; i++)
		if (ed->st.bound[i] == idx)
			return i;
	return SIZE_MAX;
}

/* Proper crossing or touching of segments pq and rs (shared ends
 * excluded by the caller). */
static int segments_meet(const surf_point *p, const surf_point *q,
			 const surf_point *r, const surf_point *s)
{
	double a[2] = { p->x, p->y }, b[2] = { q->x, q->y };
	double c[2] = { r->x, r->y }, d[2] = { s->x, s->y };
	double o1 = surf_orient2d(a, b, c), o2 = surf_orient2d(a, b, d);
	double o3 = surf_orient2d(c, d, a), o4 = surf_orient2d(c, d, b);

	if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) &&
	    ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
		return 1;
	/* Collinear overlap or an end on the other segment. */
	if (o1 == 0 && fmin(a[0], b[0]) <= c[0] && c[0] <= fmax(a[0], b[0]) &&
	    fmin(a[1], b[1]) <= c[1] && c[1] <= fmax(a[1], b[1]))
		return 1;
	if (o2 == 0 && fmin(a[0], b[0]) <= d[0] && d[0] <= fmax(a[0], b[0]) &&
	    fmin(a[1], b[1]) <= d[1] && d[1] <= fmax(a[1], b[1]))
		return 1;
	if (o3 == 0 && fmin(c[0], d[0]) <= a[0] && a[0] <= fmax(c[0], d[0]) &&
	    fmin(c[1], d[1]) <= a[1] && a[1] <= fmax(c[1], d[1]))
		return 1;
	if (o4 == 0 && fmin(c[0], d[0]) <= b[0] && b[0] <= fmax(c[0], d[0]) &&
	    fmin(c[1], d[1]) <= b[1] && b[1] <= fmax(c[1], d[1]))
		return 1;
	return 0;
}

/*
 * Would the new segment u-v cross an existing one? Segments that share an
 * end with u-v are skipped. Returns the position of the first crossed
 * segment or SIZE_MAX.
 */
static size_t crossing(const vw_editor *ed, uint32_t u, uint32_t v)
{
	size_t m = ed->st.n_bound, i, n_seg = ed->st.gap ? m - 1 : m;

	for (i = 0; i < n_seg; i++) {
		uint32_t a = ed->st.bound[i], b = ed->st.bound[(i + 1) % m];

		if (a == u || a == v || b == u || b == v)
			continue;
		if (segments_meet(&ed->pts[u], &ed->pts[v], &ed->pts[a],
				  &ed->pts[b]))
			return i;
	}
	return SIZE_MAX;
}

static int pick_delete_point(vw_editor *ed, uint32_t idx)
{
	struct vw_ed_state *s = &ed->st;
	size_t p = bound_pos(ed, idx), m = s->n_bound;
	int rc;

	if (s->deleted[idx])
		return refuse(ed, "point %u is deleted already", idx);
	if (p != SIZE_MAX) {
		uint32_t prev = s->bound[(p + m - 1) % m], next = s->bound[(p + 1) % m];
		size_t c;

		if (s->gap && (p == 0 || p == m - 1))
			return refuse(ed, "point %u is an end of the open gap: "
					  "close it with INSERT-LINE first", idx);
		if (m <= 3)
			return refuse(ed, "point %u is one of the last 3 boundary "
					  "vertices", idx);
		c = crossing(ed, prev, next);
		if (c != SIZE_MAX && s->bound[c] != idx &&
		    s->bound[(c + 1) % m] != idx)
			return refuse(ed, "taking boundary point %u out would "
					  "make line %u-%u cross line %u-%u",
				      idx, prev, next, s->bound[c],
				      s->bound[(c + 1) % m]);
	}
	rc = undo_push(ed);
	if (rc)
		return rc;
	if (p != SIZE_MAX) {
		memmove(&s->bound[p], &s->bound[p + 1],
			(m - p - 1) * sizeof(*s->bound));
		memmove(&s->inserted[p], &s->inserted[p + 1], m - p - 1);
		s->n_bound = --m;
		/* The joining segment prev -> next is new. */
		s->inserted[(p + m - 1) % m] = 1;
		say(ed, "point %u deleted and taken out of the boundary", idx);
	} else {
		say(ed, "point %u deleted", idx);
	}
	s->deleted[idx] = 1;
	return 0;
}

static int pick_insert_point(vw_editor *ed, uint32_t idx)
{
	int rc;

	if (!ed->st.deleted[idx])
		return refuse(ed, "point %u is not deleted: INSERT-POINT puts "
				  "deleted (red) points back", idx);
	rc = undo_push(ed);
	if (rc)
		return rc;
	ed->st.deleted[idx] = 0;
	say(ed, "point %u re-inserted", idx);
	return 0;
}

static int pick_delete_line(vw_editor *ed, uint32_t idx)
{
	struct vw_ed_state *s = &ed->st;
	size_t m = s->n_bound, pa, pb, k, j;
	uint32_t *nb;
	uint8_t *ni;
	int rc;

	if (s->gap)
		return refuse(ed, "the boundary is open from %u to %u: close it "
				  "with INSERT-LINE first", s->bound[m - 1],
			      s->bound[0]);
	pb = bound_pos(ed, idx);
	if (pb == SIZE_MAX)
		return refuse(ed, "point %u is not on the boundary", idx);
	if (ed->pending == UINT32_MAX) {
		ed->pending = idx;
		say(ed, "first end %u; pick the second boundary point", idx);
		return 0;
	}
	if (idx == ed->pending)
		return refuse(ed, "point %u is the first end already: pick a "
				  "different boundary point", idx);
	pa = bound_pos(ed, ed->pending);
	rc = undo_push(ed);
	if (rc)
		return rc;
	/* Keep the chain B ... A: m - k vertices, k = those strictly between
	 * A and B going forward, which leave the boundary. */
	k = (pb + m - pa - 1) % m;
	nb = malloc((m - k) * sizeof(*nb));
	ni = malloc(m - k);
	if (!nb || !ni) {
		free(nb);
		free(ni);
		vw_editor_undo(ed);
		say(ed, "out of memory: change not made");
		return -ENOMEM;
	}
	for (j = 0; j < m - k; j++) {
		nb[j] = s->bound[(pb + j) % m];
		ni[j] = s->inserted[(pb + j) % m];
	}
	ni[m - k - 1] = 0;
	memcpy(s->bound, nb, (m - k) * sizeof(*nb));
	memcpy(s->inserted, ni, m - k);
	free(nb);
	free(ni);
	s->n_bound = m - k;
	s->gap = 1;
	say(ed, "%zu line%s from %u to %u deleted; INSERT-LINE: pick points "
		"from %u on, then %u", k + 1, k ? "s" : "", ed->pending, idx,
	    ed->pending, idx);
	ed->pending = UINT32_MAX;
	ed->mode = VW_ED_INSERT_LINE;
	return 0;
}

static int pick_insert_line(vw_editor *ed, uint32_t idx)
{
	struct vw_ed_state *s = &ed->st;
	size_t m = s->n_bound, c;
	uint32_t tail, head;
	int rc;

	if (!s->gap)
		return refuse(ed, "no gap to fill: DELETE-LINE first, INSERT-LINE "
				  "then joins its ends");
	tail = s->bound[m - 1];
	head = s->bound[0];
	if (idx == tail)
		return refuse(ed, "point %u is the current end of the line: pick "
				  "the next point", idx);
	if (s->deleted[idx])
		return refuse(ed, "point %u is deleted: INSERT-POINT it first",
			      idx);
	if (idx != head && bound_pos(ed, idx) != SIZE_MAX)
		return refuse(ed, "point %u is on the boundary already", idx);
	if (idx == head && m < 3)
		return refuse(ed, "closing now leaves fewer than 3 vertices: pick "
				  "another point first");
	c = crossing(ed, tail, idx);
	if (c != SIZE_MAX)
		return refuse(ed, "line %u-%u would cross line %u-%u", tail, idx,
			      s->bound[c], s->bound[(c + 1) % m]);
	rc = undo_push(ed);
	if (rc)
		return rc;
	if (idx == head) {
		s->inserted[m - 1] = 1;
		s->gap = 0;
		say(ed, "line %u-%u inserted; the boundary is closed", tail, idx);
		return 0;
	}
	s->bound[m] = idx;
	s->inserted[m - 1] = 1;
	s->inserted[m] = 0;
	s->n_bound = m + 1;
	say(ed, "line %u-%u inserted; next point, or %u to close", tail, idx,
	    head);
	return 0;
}

int vw_editor_pick(vw_editor *ed, uint32_t idx)
{
	if (idx >= ed->n_pts) {
		say(ed, "point %u does not exist (%zu points)", idx, ed->n_pts);
		return VW_E_INDEX;
	}
	switch (ed->mode) {
	case VW_ED_DELETE_POINT:
		return pick_delete_point(ed, idx);
	case VW_ED_INSERT_POINT:
		return pick_insert_point(ed, idx);
	case VW_ED_DELETE_LINE:
		return pick_delete_line(ed, idx);
	case VW_ED_INSERT_LINE:
		return pick_insert_line(ed, idx);
	case VW_ED_ZOOM:
		return refuse(ed, "ZOOM mode: clicks zoom; choose a DELETE or "
				  "INSERT mode to pick points");
	default:
		return refuse(ed, "ROTATION mode: use X, Y, Z (SHIFT reverses); "
				  "choose a DELETE or INSERT mode to pick points");
	}
}

/* Pixels per mm at zoom 1 (the x-y box fills 92 % of the drawing area)
 * and the drawing area's centre. */
static double ed_scale(const vw_editor *ed, int w, int h, double *cx,
		       double *cy)
{
	double ah = h - VW_ED_TOP - VW_ED_BOTTOM;

	if (ah < 10)
		ah = 10;
	*cx = 0.5 * w;
	*cy = VW_ED_TOP + 0.5 * ah;
	return 0.92 * fmin(w / (2.0 * ed->half[0]), ah / (2.0 * ed->half[1]));
}

void vw_editor_project(const vw_editor *ed, uint32_t idx, int w, int h,
		       double *x, double *y)
{
	const surf_point *p = &ed->pts[idx];
	double d[3] = { p->x - ed->centre[0], p->y - ed->centre[1],
			p->z - ed->centre[2] };
	double ex = ed->rot[0] * d[0] + ed->rot[1] * d[1] + ed->rot[2] * d[2];
	double ey = ed->rot[3] * d[0] + ed->rot[4] * d[1] + ed->rot[5] * d[2];
	double cx, cy, s = ed_scale(ed, w, h, &cx, &cy) * ed->zoom;

	*x = cx + (ex - ed->zc[0]) * s;
	*y = cy - (ey - ed->zc[1]) * s;
}

int vw_editor_click(vw_editor *ed, double x, double y, int w, int h)
{
	double best = (double)VW_ED_PICK_PX * VW_ED_PICK_PX, cx, cy, s;
	uint32_t i, found = UINT32_MAX;

	if (ed->mode == VW_ED_ZOOM) {
		s = ed_scale(ed, w, h, &cx, &cy) * ed->zoom;
		if (!ed->zoom_set) {
			ed->zc[0] += (x - cx) / s;
			ed->zc[1] -= (y - cy) / s;
			ed->zoom_set = 1;
			say(ed, "zoom centre set; each click doubles (now x%g)",
			    ed->zoom);
		} else if (ed->zoom < 1024) {
			ed->zoom *= 2.0;
			say(ed, "zoom x%g", ed->zoom);
		} else {
			return refuse(ed, "zoom x%g is the limit", ed->zoom);
		}
		return 0;
	}
	if (ed->mode == VW_ED_ROTATE)
		return refuse(ed, "ROTATION mode: use X, Y, Z (SHIFT reverses); "
				  "choose a DELETE or INSERT mode to pick points");
	for (i = 0; i < ed->n_pts; i++) {
		double px, py, d;
		int del = ed->st.deleted[i];

		if ((ed->mode == VW_ED_INSERT_POINT) != !!del)
			continue;
		vw_editor_project(ed, i, w, h, &px, &py);
		d = (px - x) * (px - x) + (py - y) * (py - y);
		if (d < best) {
			best = d;
			found = i;
		}
	}
	if (found == UINT32_MAX)
		return refuse(ed, "no %spoint within %d pixels of the click",
			      ed->mode == VW_ED_INSERT_POINT ? "deleted " : "",
			      VW_ED_PICK_PX);
	return vw_editor_pick(ed, found);
}

void vw_editor_rotate(vw_editor *ed, int axis, int sign)
{
	double r[9], deg = (sign < 0 ? -1 : 1) * vw_steps_deg[ed->step];

	vw_mat3_axis(axis, deg, r);
	vw_mat3_mul(r, ed->rot, ed->rot);
	vw_mat3_orthonormalise(ed->rot);
	say(ed, "rotated %g degrees about %c", deg, "XYZ"[axis % 3]);
}

void vw_editor_step_change(vw_editor *ed, int dir)
{
	ed->step += dir > 0 ? 1 : -1;
	if (ed->step < 0)
		ed->step = 0;
	if (ed->step >= VW_N_STEPS)
		ed->step = VW_N_STEPS - 1;
	say(ed, "rotation step %g degrees", vw_steps_deg[ed->step]);
}

void vw_editor_reset_view(vw_editor *ed)
{
	vw_mat3_identity(ed->rot);
	ed->zoom = 1.0;
	ed->zc[0] = ed->zc[1] = 0;
	ed->zoom_set = 0;
	say(ed, "view reset");
}

void vw_editor_zoom_by(vw_editor *ed, double clicks)
{
	ed->zoom *= pow(1.1, clicks);
	if (ed->zoom < 0.1)
		ed->zoom = 0.1;
	if (ed->zoom > 1024)
		ed->zoom = 1024;
}

int vw_editor_check(vw_editor *ed)
{
	const struct vw_ed_state *s = &ed->st;
	size_t m = s->n_bound, i, sa = 0, sb = 0;
	double area = 0;
	int rc;

	if (s->gap) {
		say(ed, "cannot save: the boundary is open from %u to %u; close "
			"it with INSERT-LINE", s->bound[m - 1], s->bound[0]);
		return VW_E_NOT_SIMPLE;
	}
	if (m < 3) {
		say(ed, "cannot save: %zu boundary vertices, 3 at least", m);
		return VW_E_NOT_SIMPLE;
	}
	for (i = 0; i < m; i++) {
		const surf_point *a = &ed->pts[s->bound[i]];
		const surf_point *b = &ed->pts[s->bound[(i + 1) % m]];

		if (s->deleted[s->bound[i]]) {
			say(ed, "cannot save: deleted point %u is on the boundary",
			    s->bound[i]);
			return VW_E_NOT_SIMPLE;
		}
		area += a->x * b->y - b->x * a->y;
	}
	if (!(area > 0)) {
		say(ed, "cannot save: the boundary runs clockwise (or encloses "
			"nothing)");
		return VW_E_NOT_SIMPLE;
	}
	rc = surf_boundary_check(ed->pts, ed->n_pts, s->bound, m, &sa, &sb);
	if (rc == SURF_E_BOUNDARY) {
		if (sa < m && sb < m && sa != sb)
			say(ed, "cannot save: line %u-%u crosses line %u-%u",
			    s->bound[sa], s->bound[(sa + 1) % m], s->bound[sb],
			    s->bound[(sb + 1) % m]);
		else
			say(ed, "cannot save: the boundary is not a simple "
				"polygon (at vertex %u)",
			    s->bound[sa < m ? sa : 0]);
		return VW_E_NOT_SIMPLE;
	}
	if (rc) {
		say(ed, "cannot save: %s", surf_strerror(rc));
		return VW_E_NOT_SIMPLE;
	}
	say(ed, "boundary of %zu vertices is a simple polygon", m);
	return 0;
}

const uint32_t *vw_editor_boundary(const vw_editor *ed, size_t *n)
{
	*n = ed->st.n_bound;
	return ed->st.bound;
}

int vw_editor_gap_open(const vw_editor *ed)
{
	return ed->st.gap;
}

int vw_editor_segment_inserted(const vw_editor *ed, size_t i)
{
	return i < ed->st.n_bound && ed->st.inserted[i];
}

int vw_editor_point_deleted(const vw_editor *ed, uint32_t idx)
{
	return idx < ed->n_pts && ed->st.deleted[idx];
}

size_t vw_editor_deleted(const vw_editor *ed, uint32_t *out, size_t cap)
{
	size_t i, n = 0;

	for (i = 0; i < ed->n_pts; i++)
		if (ed->st.deleted[i]) {
			if (n < cap)
				out[n] = (uint32_t)i;
			n++;
		}
	return n;
}

uint32_t vw_editor_pending(const vw_editor *ed)
{
	return ed->pending;
}
