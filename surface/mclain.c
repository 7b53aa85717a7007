/*
 * McLain's triangulation (thesis 3.2-3.5, Appendix A.1 and A.2), with a
 * uniform grid (bucket) index for the point search (the thesis's future-work
 * item 1), exact predicates for every decision, and a constrained mode in
 * which a boundary polygon bounds the triangulated region.
 *
 * The line list. Every open line ("front edge") is a directed edge (u, v)
 * whose left side still waits for its triangle; the triangle on its right
 * exists already (or, at the start, nothing exists on either side). The
 * list is the thesis's: append at the tail, pop at the head, and the line
 * the last triangle left open is taken next (temp_line). The open lines are
 * also kept at their first point (two slots a point, a rare third line in
 * a hash table), so "is this line in the list" and delete are O(1) (a
 * deleted line's queue entry is skipped when popped). A new triangle
 * (a, b, c) closes each of its edges x->y that is in the list
 * (List_Delete) and appends the reversed y->x of each that is not
 * (List_Append); the thesis's status rules (Unconnected/Connected/Boundary)
 * decide when the list must be searched at all: a line touching an
 * Unconnected point cannot be in it.
 *
 * The point for a line (u, v) (Appendix A.1, part 2): among the points
 * strictly left of u->v, the one whose circumcircle with u, v has its centre
 * at the least signed distance from the line. For points on the same side
 * this order is decided exactly by the in-circle predicate: q beats the
 * current best p iff incircle(u, v, p, q) > 0 (q inside the circle), ties
 * (= 0) are cocircular and are kept; they are sorted by the angle at u
 * (the maximum-angle rule of 3.2.2, decided by exact orientation) and
 * connected as a fan, which triangulates the whole cocircular cell at once
 * so that no other line can triangulate it differently.
 *
 * The search visits grid buckets in square rings around where the circle's
 * centre is expected, skipping buckets wholly right of the line or beyond
 * the best circle so far; once a point is found, only buckets meeting its
 * circle can hold a better one, and the search stops when the rings cover
 * them all. A line with nothing near searches only the part of the grid
 * left of it.
 *
 * Two searches share that walk. The key search (scan_cell_key, SSE2) goes
 * first: every point of a bucket is taken, two at a time, without a
 * data-dependent branch, by its float key t = (p - u).(p - v) /
 * cross(v - u, p - u) (the same order as the in-circle test) with a proven
 * error interval; the 3 x 3 buckets around the centre are read as three
 * runs of a row; before that, its fast path (find_points_fast) reads the
 * cells of the circle expected from u and v alone, and most lines end
 * there. Its winner is taken only when it is certain: no point
 * was too near the line to tell its side, and every other point's lower
 * end lies above the winner's upper end. Otherwise (near-ties, cocircular
 * points, near-collinear ones) the exact search (scan_cell) decides with
 * the exact predicates, as described above. In constrained mode the key
 * search's winner is taken when the boundary does not hide it.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "surface/internal.h"
#include "surface/surface.h"

enum {
	ST_NOT_CONN = 0, /* Unconnected: no triangle touches it yet */
	ST_CONN = 1,     /* Connected */
	ST_BOUND = 2,    /* Boundary point (constrained mode) */
};

/* Per-input-point flags. */
enum {
	PF_USE = 0,
	PF_DELETED = 1,
	PF_DUP = 2,
	PF_OUTSIDE = 3,
};

/* The internal failure code for "the line list became inconsistent": it
 * cannot happen with exact predicates; kept as a guard, never a crash. */
#define ERR_INTERNAL (-EDOM)

/* the fast path's larger box: radius FAST_G2 |uv|, at least FAST_R2 mean
 * point spacings */
#define FAST_G2 1.4
#define FAST_R2 1.5

typedef struct box {
	int i0, i1, j0, j1; /* inclusive cell ranges; empty when i0 > i1 */
} box;

struct surf_mclain {
	size_t max_pts;

	/* per input point */
	uint8_t *flag;
	uint32_t *dup_of;
	uint32_t *cellof; /* scratch: cell of the k-th used point */
	uint32_t *used;   /* input indices of the used points */

	/* per internal point (bucket order) */
	uint32_t *orig;
	double *xy;
	uint8_t *status;
	uint32_t *ties;

	/* the grid */
	uint32_t *cstart; /* n_cells + 1 */
	int gx, gy;
	double x0, y0, x1, y1, ix, iy;
	double cw, ch; /* cell width and height (0 with ix, iy 0) */
	double gxm, gym; /* gx - 1, gy - 1 */
	double cw2, ch2; /* cw^2, ch^2 */
	int cell_tests;  /* ix, iy > 0: a 2-D grid, cells can be skipped */
	double fast_r2; /* the larger box's least radius */
	/* Cells are stored by tiles of 8 x 8 (tile rows of tiles, row-major
	 * inside a tile): neighbours in the plane stay near in memory, which
	 * keeps a growing front within few pages. tshift 0: plain rows. */
	int tshift, tx;
	/* cell (ci, cj) is colidx[ci] + rowidx[cj] (gx and gy entries) */
	uint32_t *colidx, *rowidx;
	size_t n_cells;   /* including the tiles' padding */
	size_t cells_cap; /* cstart and seg_start entries allocated */

	/* the line list: a queue (append at the tail, pop at the head) and
	 * the hash set of the open lines (O(1) search and delete) */
	uint64_t *queue;
	size_t q_head, q_tail, q_cap;
	uint64_t *table;
	size_t tmask, n_open, open_cap;
	uint32_t *out; /* 2 per point: the open lines out of it */
	size_t ovf_base, n_ovf;
	uint64_t last_append;

	/* output */
	surf_tri *tris;
	size_t n_tris, cap, bound;
	size_t bound_lines; /* lines closed with no point: Boundary lines */

	/* the float key search may be used (coordinates within +-2^100:
	 * its error bounds hold) */
	int keyed;

	/* constrained mode */
	int constrained;
	uint32_t *poly; /* the boundary polygon (input, then internal indices) */
	uint32_t *poly2;
	size_t n_poly;
	uint32_t *inv;      /* input index -> internal index */
	double *segxy;      /* segment k: x0 y0 x1 y1 */
	uint32_t *seg_start; /* cell -> segments (CSR), n_cells + 1 */
	uint32_t *seg_ids;
	size_t seg_ids_cap;
	uint32_t *seg_stamp;
	uint32_t stamp;
	uint32_t last_block; /* the segment that hid the last candidate */
	struct onseg *onseg; /* points found on a boundary segment */
};

struct onseg {
	uint32_t seg, pt;
	double t; /* position along the segment */
};

/* ------------------------------------------------------------ line list */

#define LINE_EMPTY UINT64_MAX

static inline uint64_t line_key(uint32_t u, uint32_t v)
{
	return (uint64_t)u << 32 | v;
}

/*
 * The open lines out of point u are kept at u: out[2 u] and out[2 u + 1]
 * hold v for up to two open lines u->v (SURF_NONE: free). More lines out
 * of one point at once (the front touching itself at u; rare) go to the
 * hash table, n_ovf of them. A line's slot number is its out index, or
 * ovf_base + its table slot.
 *
 * In the table the home slot keeps the lines of one point together.
 */
static inline size_t line_home(const surf_mclain *m, uint64_t k)
{
	return (size_t)((k >> 31) ^ (k & 1)) & m->tmask;
}

/* The table slot holding line k, or SIZE_MAX. */
static inline size_t hash_find(const surf_mclain *m, uint64_t k)
{
	for (size_t s = line_home(m, k);; s = (s + 1) & m->tmask) {
		uint64_t e = m->table[s];

		if (e == k)
			return s;
		if (e == LINE_EMPTY)
			return SIZE_MAX;
	}
}

/* The slot of open line k, or SIZE_MAX. */
static inline size_t line_find(const surf_mclain *m, uint64_t k)
{
	size_t o = 2 * (size_t)(k >> 32);
	uint32_t v = (uint32_t)k;

	if (m->out[o] == v)
		return o;
	if (m->out[o + 1] == v)
		return o + 1;
	if (m->n_ovf) {
		size_t s = hash_find(m, k);

		if (s != SIZE_MAX)
			return m->ovf_base + s;
	}
	return SIZE_MAX;
}

/* List_Append: into the set of open lines and at the tail of the list. */
static int line_append(surf_mclain *m, uint64_t k)
{
	size_t o = 2 * (size_t)(k >> 32);
	uint32_t v = (uint32_t)k;

	if (m->q_tail >= m->q_cap || m->n_open >= m->open_cap)
		return ERR_INTERNAL;
	/* k open already would mean a second triangle on its side */
	if (m->out[o] == v || m->out[o + 1] == v ||
	    (m->n_ovf && hash_find(m, k) != SIZE_MAX))
		return ERR_INTERNAL;
	if (m->out[o] == SURF_NONE) {
		m->out[o] = v;
	} else if (m->out[o + 1] == SURF_NONE) {
		m->out[o + 1] = v;
	} else {
		size_t s = line_home(m, k);

		while (m->table[s] != LINE_EMPTY)
			s = (s + 1) & m->tmask;
		m->table[s] = k;
		m->n_ovf++;
	}
	m->n_open++;
	m->queue[m->q_tail++] = k;
	m->last_append = k;
	return 0;
}

/*
 * List_Delete of the line in slot s. Its entry in the list's queue stays
 * and is skipped when popped (it is no longer open).
 */
static void line_delete(surf_mclain *m, size_t s)
{
	size_t i, j;

	m->n_open--;
	if (s < m->ovf_base) {
		m->out[s] = SURF_NONE;
		return;
	}
	m->n_ovf--;
	/* Backward-shift deletion keeps the probe sequences unbroken. */
	for (i = s - m->ovf_base;;) {
		m->table[i] = LINE_EMPTY;
		j = i;
		for (;;) {
			size_t h;

			j = (j + 1) & m->tmask;
			if (m->table[j] == LINE_EMPTY)
				return;
			h = line_home(m, m->table[j]);
			if (i <= j ? (i < h && h <= j) : (i < h || h <= j))
				continue;
			m->table[i] = m->table[j];
			i = j;
			break;
		}
	}
}

/* List_Pop: the first listed line that is still open (its table slot in
 * *slot), or LINE_EMPTY. */
static uint64_t line_pop(surf_mclain *m, size_t *slot)
{
	while (m->q_head < m->q_tail) {
		uint64_t k = m->queue[m->q_head++];

		*slot = line_find(m, k);
		if (*slot != SIZE_MAX)
			return k;
	}
	return LINE_EMPTY;
}

/*
 * A new triangle has the directed edge x->y with its interior on the left:
 * if x->y is an open line it is now closed (List_Delete), otherwise y->x
 * opens (List_Append). `fresh`: x or y was Unconnected, so the line cannot
 * be in the list and no search is needed.
 */
static int line_toggle(surf_mclain *m, uint32_t x, uint32_t y, int fresh)
{
	if (!fresh) {
		size_t s = line_find(m, line_key(x, y));

		if (s != SIZE_MAX) {
			line_delete(m, s);
			return 0;
		}
	}
	/* (y->x open too, a second triangle on this side, is found by the
	 * append's probe) */
	return line_append(m, line_key(y, x));
}

/* ----------------------------------------------------------------- grid */

/* b < a ? b : a and b > a ? b : a (minsd, maxsd: no branch) */
static inline double dmin(double a, double b)
{
#if defined(__SSE2__)
	return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
	return b < a ? b : a;
#endif
}

static inline double dmax(double a, double b)
{
#if defined(__SSE2__)
	return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
	return b > a ? b : a;
#endif
}

/* c ? a : b (c is 0 or 1), without a branch */
static inline double dsel(int c, double a, double b)
{
	uint64_t ua, ub, mk = (uint64_t)0 - (uint64_t)c;
	double r;

	memcpy(&ua, &a, sizeof(ua));
	memcpy(&ub, &b, sizeof(ub));
	ua = (ua & mk) | (ub & ~mk);
	memcpy(&r, &ua, sizeof(r));
	return r;
}

/* The column (row) of x (y), clamped to the grid (NaN: 0), by minsd and
 * maxsd rather than branches. */
static inline int cell_x(const surf_mclain *m, double x)
{
	double t = (x - m->x0) * m->ix;

	return (int)dmin(dmax(0.0, t), m->gxm);
}

static inline int cell_y(const surf_mclain *m, double y)
{
	double t = (y - m->y0) * m->iy;

	return (int)dmin(dmax(0.0, t), m->gym);
}

/*
 * Buckets the used points (m->used[0..n)) by counting sort; internal index
 * = position in bucket order.
 */
static inline size_t cell_index(const surf_mclain *m, int ci, int cj)
{
	return (size_t)m->colidx[ci] + m->rowidx[cj];
}

static void grid_setup(surf_mclain *m, const surf_point *pts, size_t n)
{
	double w, h, cells;

	double xl = pts[m->used[0]].x, xh = xl;
	double yl = pts[m->used[0]].y, yh = yl;

	/* the coordinates are finite (checked): plain comparisons */
	for (size_t k = 1; k < n; k++) {
		const surf_point *p = &pts[m->used[k]];

		xl = p->x < xl ? p->x : xl;
		xh = p->x > xh ? p->x : xh;
		yl = p->y < yl ? p->y : yl;
		yh = p->y > yh ? p->y : yh;
	}
	m->x0 = xl;
	m->x1 = xh;
	m->y0 = yl;
	m->y1 = yh;
	w = m->x1 - m->x0;
	h = m->y1 - m->y0;
	/* 3 points a cell: with the key search's row runs, fewer points
	 * read than at 4 for a few more cell tests (n/4 suited the exact scan,
	 * which pays a mispredicted loop exit per cell) */
	cells = fmax(1.0, (double)n / 3.0);
	if (w > 0.0 && h > 0.0 && isfinite(w / h) && isfinite(h / w)) {
		double gx = ceil(sqrt(cells * w / h));

		gx = fmin(fmax(gx, 1.0), cells);
		m->gx = (int)gx;
		m->gy = (int)fmin(fmax(ceil(cells / gx), 1.0), cells);
	} else if (w > 0.0 && (!(h > 0.0) || w > h)) {
		m->gx = (int)cells;
		m->gy = 1;
	} else {
		m->gx = 1;
		m->gy = (int)cells;
	}
	/* Overflowing w (1e308 spreads) leaves ix = 0: one column, still right. */
	m->ix = w > 0.0 && isfinite(w) ? m->gx / w : 0.0;
	m->iy = h > 0.0 && isfinite(h) ? m->gy / h : 0.0;
	m->gxm = m->gx - 1;
	m->gym = m->gy - 1;
	m->cw = m->ix > 0.0 ? 1.0 / m->ix : 0.0;
	m->ch = m->iy > 0.0 ? 1.0 / m->iy : 0.0;
	m->cell_tests = m->ix > 0.0 && m->iy > 0.0;
	m->cw2 = m->cw * m->cw;
	m->fast_r2 = FAST_R2 * sqrt(m->cw * m->ch / 3.0);
	m->ch2 = m->ch * m->ch;
	/* tiles only when both sides have 8 cells: the padding then stays
	 * below gx gy + 127 (and plain rows if it would not fit); and only
	 * from 10,000 points: below, everything stays in the caches anyway
	 * and plain rows never split a row run (with tiles 2 in 8 runs of 3
	 * cells cross a tile column) */
	m->tshift = m->gx >= 8 && m->gy >= 8 && n >= 10000 ? 3 : 0;
	for (;;) {
		m->tx = (m->gx + (1 << m->tshift) - 1) >> m->tshift;
		m->n_cells =
			((size_t)m->tx *
			 (size_t)((m->gy + (1 << m->tshift) - 1) >> m->tshift))
			<< (2 * m->tshift);
		if (m->n_cells + 1 <= m->cells_cap || m->tshift == 0)
			break;
		m->tshift = 0;
	}
	/* the tile layout as two tables (the search's inner loops then only
	 * add): the column's part and the row's part of the index */
	{
		int t = m->tshift, mk = (1 << t) - 1;

		for (int i = 0; i < m->gx; i++)
			m->colidx[i] = (uint32_t)(((size_t)(i >> t) << (2 * t)) |
						  (size_t)(i & mk));
		for (int j = 0; j < m->gy; j++)
			m->rowidx[j] = (uint32_t)((((size_t)(j >> t) * m->tx)
						   << (2 * t)) |
						  ((size_t)(j & mk) << t));
	}
}

/* Fills the grid (set up before) with the used points m->used[0..n). */
static void grid_fill(surf_mclain *m, const surf_point *pts, size_t n)
{
	size_t n_cells = m->n_cells;

	memset(m->cstart, 0, (n_cells + 1) * sizeof(*m->cstart));
	for (size_t k = 0; k < n; k++) {
		const surf_point *p = &pts[m->used[k]];
		uint32_t c = (uint32_t)cell_index(m, cell_x(m, p->x),
						  cell_y(m, p->y));

		m->cellof[k] = c;
		m->cstart[c + 1]++;
	}
	for (size_t c = 0; c < n_cells; c++)
		m->cstart[c + 1] += m->cstart[c];
	for (size_t k = 0; k < n; k++) {
		uint32_t pos = m->cstart[m->cellof[k]]++;
		const surf_point *p = &pts[m->used[k]];

		m->orig[pos] = m->used[k];
		m->xy[2 * pos] = p->x;
		m->xy[2 * pos + 1] = p->y;
	}
	/* the pad after the last point (read by scan_cell_key): NaN, which
	 * no test accepts */
	m->xy[2 * n] = NAN;
	m->xy[2 * n + 1] = NAN;
	/* cstart[c] now holds the end of c: shift back to starts. */
	for (size_t c = n_cells; c > 0; c--)
		m->cstart[c] = m->cstart[c - 1];
	m->cstart[0] = 0;
}

static void box_clip(box *b, int gx, int gy)
{
	if (b->i0 < 0)
		b->i0 = 0;
	if (b->j0 < 0)
		b->j0 = 0;
	if (b->i1 > gx - 1)
		b->i1 = gx - 1;
	if (b->j1 > gy - 1)
		b->j1 = gy - 1;
}

/*
 * The cells that can hold a point strictly left of u->v: the bounding box
 * of the grid rectangle clipped by the closed half-plane, widened by a cell
 * (conservative against rounding; exactness comes from the predicates).
 */
static box halfplane_box(const surf_mclain *m, const double *pu,
			 const double *pv)
{
	double dx = pv[0] - pu[0], dy = pv[1] - pu[1];
	double W = m->x1 - m->x0, H = m->y1 - m->y0;
	double cx[4] = { m->x0, m->x1, m->x1, m->x0 };
	double cy[4] = { m->y0, m->y0, m->y1, m->y1 };
	double tol = 1e-9 * (fabs(dx) + fabs(dy)) * (W + H);
	double slack = 1e-9 * (W + H);
	double bx0 = INFINITY, bx1 = -INFINITY, by0 = INFINITY, by1 = -INFINITY;
	box b;

#define INCLUDE(px, py)                                                       \
	do {                                                                  \
		double qx_ = dmin(dmax((px), m->x0), m->x1);                  \
		double qy_ = dmin(dmax((py), m->y0), m->y1);                  \
		bx0 = dmin(bx0, qx_);                                         \
		bx1 = dmax(bx1, qx_);                                         \
		by0 = dmin(by0, qy_);                                         \
		by1 = dmax(by1, qy_);                                         \
	} while (0)

	for (int c = 0; c < 4; c++) {
		double s = dx * (cy[c] - pu[1]) - dy * (cx[c] - pu[0]);

		if (!(s < -tol))
			INCLUDE(cx[c], cy[c]);
	}
	if (dy != 0.0) {
		for (int k = 0; k < 2; k++) {
			double y = k ? m->y1 : m->y0;
			double x = pu[0] + dx * (y - pu[1]) / dy;

			if (x >= m->x0 - slack && x <= m->x1 + slack)
				INCLUDE(x, y);
		}
	}
	if (dx != 0.0) {
		for (int k = 0; k < 2; k++) {
			double x = k ? m->x1 : m->x0;
			double y = pu[1] + dy * (x - pu[0]) / dx;

			if (y >= m->y0 - slack && y <= m->y1 + slack)
				INCLUDE(x, y);
		}
	}
#undef INCLUDE
	if (!(bx0 <= bx1) || !(by0 <= by1)) {
		b.i0 = b.j0 = 1;
		b.i1 = b.j1 = 0;
		return b;
	}
	b.i0 = cell_x(m, bx0) - 1;
	b.i1 = cell_x(m, bx1) + 1;
	b.j0 = cell_y(m, by0) - 1;
	b.j1 = cell_y(m, by1) + 1;
	box_clip(&b, m->gx, m->gy);
	return b;
}

/*
 * Narrows `b` to the cells meeting the circle through u, v, p (p strictly
 * left of u->v, orient = its orientation value), with a margin covering
 * the rounding of the centre and radius. Leaves `b` alone when the circle
 * is too ill-conditioned to bound safely.
 */
/*
 * The circle through u, v, p (p strictly left of u->v; orient its
 * orientation value): centre, radius and a margin bounding the rounding of
 * both (relative 1e-7, plus the conditioning of near-collinear triples and
 * the absolute rounding of large coordinates). Returns 0 when the triple is
 * too ill-conditioned to bound.
 */
#if defined(__GNUC__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

static ALWAYS_INLINE int circle_of(const double *pu, const double *pv,
				   const double *pp, double orient,
				   double *ccx, double *ccy, double *cr,
				   double *cm)
{
	double d1x = pv[0] - pu[0], d1y = pv[1] - pu[1];
	double d2x = pp[0] - pu[0], d2y = pp[1] - pu[1];
	double l1 = d1x * d1x + d1y * d1y, l2 = d2x * d2x + d2y * d2y;
	/* the float cross product, not the predicate's value (whose
	 * magnitude is only approximate once it leaves the filter); its
	 * error is within the margin wherever cond is accepted */
	double cross = d1x * d2y - d1y * d2x;
	double inv = 0.5 / cross;
	double ox = (d2y * l1 - d1y * l2) * inv;
	double oy = (d1x * l2 - d2x * l1) * inv;
	double r = sqrt(ox * ox + oy * oy);
	/* cond^2 = (|d1| |d2| / cross)^2 >= 1: accept up to cond = 1e6 */
	double cond2 = l1 * l2 * (4.0 * inv * inv);
	double margin, cx, cy;

	if (!(orient > 0.0) || !(cross > 0.0) || !isfinite(r) ||
	    !(cond2 <= 1e12))
		return 0;
	cx = pu[0] + ox;
	cy = pu[1] + oy;
	margin = r * (1e-7 + 1024.0 * 1.1102230246251565e-16 * cond2) +
		 1e-14 * (fabs(pu[0]) + fabs(pu[1]) + fabs(cx) + fabs(cy));
	if (!isfinite(margin))
		return 0;
	*ccx = cx;
	*ccy = cy;
	*cr = r;
	*cm = margin;
	return 1;
}

/*
 * Narrows `b` to the cells meeting the circle (centre cx, cy, radius r:
 * the circle through u, v and the best point, widened by a margin that
 * covers the rounding of its computation).
 */
static inline void circle_narrow(const surf_mclain *m, double cx, double cy,
				 double r, box *b)
{
	box c;

#if defined(__SSE2__)
	/* cell_x and cell_y of both corners, x and y side by side */
	const __m128d o = _mm_set_pd(m->y0, m->x0), k = _mm_set_pd(m->iy, m->ix);
	const __m128d top = _mm_set_pd(m->gym, m->gxm), z = _mm_setzero_pd();
	const __m128d cc = _mm_set_pd(cy, cx), rr = _mm_set1_pd(r);
	/* max(t, 0) is 0 for NaN (MAXPD returns its second operand) */
	__m128d lo = _mm_mul_pd(_mm_sub_pd(_mm_sub_pd(cc, rr), o), k);
	__m128d hi = _mm_mul_pd(_mm_sub_pd(_mm_add_pd(cc, rr), o), k);
	__m128i li = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(lo, z), top));
	__m128i hi_ = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(hi, z), top));

	c.i0 = _mm_cvtsi128_si32(li);
	c.j0 = _mm_cvtsi128_si32(_mm_srli_si128(li, 4));
	c.i1 = _mm_cvtsi128_si32(hi_);
	c.j1 = _mm_cvtsi128_si32(_mm_srli_si128(hi_, 4));
#else
	c.i0 = cell_x(m, cx - r);
	c.i1 = cell_x(m, cx + r);
	c.j0 = cell_y(m, cy - r);
	c.j1 = cell_y(m, cy + r);
#endif
	b->i0 = c.i0 > b->i0 ? c.i0 : b->i0;
	b->i1 = c.i1 < b->i1 ? c.i1 : b->i1;
	b->j0 = c.j0 > b->j0 ? c.j0 : b->j0;
	b->j1 = c.j1 < b->j1 ? c.j1 : b->j1;
}

/* ---------------------------------------------------------------- search */

static int tri_clear(surf_mclain *m, const double *a, const double *b,
		     const double *c);

typedef struct search {
	uint32_t u, v;
	const double *pu, *pv;
	uint32_t best;
	double best_orient;
	size_t n_ties;
	int changed;
	double dx, dy; /* v - u */
	int cell_tests; /* the grid has 2-D cells: cells can be skipped */
	double hp_k, hp_a, hp_b; /* side of the cell corner furthest left */
	int has_circ; /* the best point's circle, for pruning cells */
	double ccx, ccy, cr, cm;
	/* the circle for cell_skip, in cell units: centre, radius^2 */
	double ccxc, ccyc, cr2;
	double rout2, rin2; /* surely outside beyond, surely inside within */
#if defined(__SSE2__)
	/* the float key search (scan_cell_key), two lanes */
	__m128d kux, kuy, kvx, kvy, kex, key; /* u, v, v - u */
	__m128d kt, kb;	  /* per lane: least key, its point (-1: none) */
	__m128d kl1, kl2; /* per lane: the two least lower ends */
	__m128d kn;	  /* per lane: a point too near the line (all ones) */
	__m128d k01, k22;
#endif
} search;

/* Nonzero when cell (ci, cj) can be skipped: wholly right of the line, or
 * beyond the best circle (both tested on the cell widened by 1 %, which
 * covers all rounding of these tests). */
static ALWAYS_INLINE int cell_skip(const surf_mclain *m, const search *s,
				   int ci, int cj)
{
	double x, y, ex, ey;

	if (!s->cell_tests)
		return 0;
	/* the corner's side value, linear in (ci, cj); the circle test in
	 * cell units, on the cell widened by 1 % (s->cr2 is infinite while
	 * there is no circle); one branch */
	x = ci - s->ccxc;
	y = cj - s->ccyc;
	ex = dmax(dmax(x - 0.01, -1.01 - x), 0.0);
	ey = dmax(dmax(y - 0.01, -1.01 - y), 0.0);
	return (s->hp_k + s->hp_a * ci + s->hp_b * cj < 0.0) |
	       (ex * ex * m->cw2 + ey * ey * m->ch2 > s->cr2);
}

/* The circle (ccx, ccy, cr) in cell units for cell_skip. */
static inline void circle_cells(const surf_mclain *m, search *s)
{
	s->ccxc = (s->ccx - m->x0) * m->ix;
	s->ccyc = (s->ccy - m->y0) * m->iy;
	s->cr2 = s->cr * s->cr;
}

static ALWAYS_INLINE void scan_cell(surf_mclain *m, search *s, int ci, int cj)
{
	size_t c = cell_index(m, ci, cj);
	uint32_t end = m->cstart[c + 1];

	if (m->cstart[c] == end)
		return;
	if (cell_skip(m, s, ci, cj))
		return;

	for (uint32_t q = m->cstart[c]; q < end; q++) {
		const double *pq = m->xy + 2 * (size_t)q;
		double o, ic, d2;

		if (q == s->u || q == s->v)
			continue;
		/* Against the best circle first: the float distance to its centre
		 * decides whenever it is clear of the margin, the exact in-circle
		 * test otherwise (always for cocircular points). */
		d2 = -1.0;
		if (s->has_circ) {
			double ex = pq[0] - s->ccx, ey = pq[1] - s->ccy;

			d2 = ex * ex + ey * ey;
			if (d2 > s->rout2)
				continue;
		}
		o = surf_orient2d_fast(s->pu, s->pv, pq);
		if (!(o > 0.0))
			continue;
		ic = 1.0;
		if (s->best != SURF_NONE && !(d2 >= 0.0 && d2 < s->rin2)) {
			ic = surf_incircle(s->pu, s->pv,
					   m->xy + 2 * (size_t)s->best, pq);
			if (ic < 0.0)
				continue;
		}
		/* constrained: only points the boundary does not hide */
		if (m->constrained && !tri_clear(m, s->pu, s->pv, pq))
			continue;
		if (ic == 0.0) {
			m->ties[s->n_ties++] = q;
			continue;
		}
		s->best = q;
		s->best_orient = o;
		m->ties[0] = q;
		s->n_ties = 1;
		s->changed = 1;
		s->has_circ = circle_of(s->pu, s->pv, pq, o, &s->ccx, &s->ccy,
					&s->cr, &s->cm);
		if (s->has_circ) {
			double ro = s->cr + 2.0 * s->cm, ri = s->cr - 2.0 * s->cm;

			s->rout2 = ro * ro;
			s->rin2 = ri > 0.0 ? ri * ri : 0.0;
			s->cr = s->cr + s->cm;
			circle_cells(m, s);
		}
	}
}

#if defined(__SSE2__)
#define HAVE_KEY_SEARCH 1
/*
 * The float key search. For a point p strictly left of u->v the circle
 * through u, v, p has its centre at signed distance |uv| t / 2 from the
 * line, t = (p - u).(p - v) / cross(v - u, p - u): the least t is the
 * point sought (the same order as the in-circle test). Every point of a
 * cell is taken, two at a time, without a data-dependent branch: num and
 * den in floats with their permanents Pn, Pd (|num - N| <= 5 u Pn,
 * |den - D| <= 5 u Pd for the exact N, D; u = 2^-53; plus underflow, the
 * coordinates being within 2^100). A point counts only when
 * den > 2^-40 Pd + 2^-800 (surely left, the relative error of den below
 * 2^-10); then t = num / den is within
 *   err = 2^-49 ((Pn + |t| Pd) / den + |t|)  (+ 2^-200 for underflow)
 * of the exact key. Per lane the search keeps the least t and its point,
 * and the two least lower ends t - err; a point with |den| <= 2^-40 Pd +
 * 2^-800 (too near the line to tell) makes the search unsure. The winner b
 * is exact when nothing was unsure and the second least lower end exceeds
 * b's upper end (+ 2^-199): every other point then has a larger exact key.
 * Otherwise the line is searched again by the exact path (scan_cell).
 * u and v are NaN during this search: no test accepts NaN.
 */
static ALWAYS_INLINE void scan_range_key(surf_mclain *m, search *s,
					 uint32_t q0, uint32_t end)
{
	const __m128d absm =
		_mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
	const __m128d c40 = _mm_set1_pd(0x1p-40), c800 = _mm_set1_pd(0x1p-800);
	const __m128d c49 = _mm_set1_pd(0x1p-49), one = _mm_set1_pd(1.0);
	__m128d vt = s->kt, vb = s->kb, vl1 = s->kl1, vl2 = s->kl2;
	__m128d vn = s->kn, vq;

	/* an odd range's last pair reads the next point too: another cell's
	 * (a real point: taking it in changes nothing, the search only needs
	 * every point of its cells among those it reads) or the NaN pad after
	 * the last */
	vq = _mm_add_pd(_mm_set1_pd((double)q0), s->k01);
	for (uint32_t q = q0; q < end; q += 2) {
		__m128d A = _mm_loadu_pd(m->xy + 2 * (size_t)q);
		__m128d B = _mm_loadu_pd(m->xy + 2 * (size_t)q + 2);
		__m128d X = _mm_unpacklo_pd(A, B), Y = _mm_unpackhi_pd(A, B);
		__m128d ax = _mm_sub_pd(X, s->kux), ay = _mm_sub_pd(Y, s->kuy);
		__m128d bx = _mm_sub_pd(X, s->kvx), by = _mm_sub_pd(Y, s->kvy);
		__m128d nx = _mm_mul_pd(ax, bx), ny = _mm_mul_pd(ay, by);
		__m128d num = _mm_add_pd(nx, ny);
		__m128d pn = _mm_add_pd(_mm_and_pd(nx, absm),
					_mm_and_pd(ny, absm));
		__m128d dl = _mm_mul_pd(s->kex, ay), dr = _mm_mul_pd(s->key, ax);
		__m128d den = _mm_sub_pd(dl, dr);
		__m128d pd = _mm_add_pd(_mm_and_pd(dl, absm),
					_mm_and_pd(dr, absm));
		__m128d thr = _mm_add_pd(_mm_mul_pd(pd, c40), c800);
		/* all ones (a NaN) where not surely left; NaN den (u, v, the
		 * pad) gives a NaN key anyway */
		__m128d notleft = _mm_cmple_pd(den, thr);
		__m128d near = _mm_cmple_pd(_mm_and_pd(den, absm), thr);
		__m128d rden = _mm_div_pd(one, den);
		__m128d t = _mm_mul_pd(num, rden);
		__m128d at = _mm_and_pd(t, absm);
		__m128d err = _mm_mul_pd(
			_mm_add_pd(_mm_mul_pd(_mm_add_pd(pn, _mm_mul_pd(at, pd)),
					      rden),
				   at),
			c49);
		/* NaN where not left: the operand order of min and max below
		 * lets NaN change nothing */
		__m128d tl = _mm_or_pd(t, notleft);
		__m128d lo = _mm_sub_pd(tl, err);
		__m128d better = _mm_cmplt_pd(tl, vt);

		vn = _mm_or_pd(vn, near);
		vt = _mm_min_pd(tl, vt);
		vb = _mm_or_pd(_mm_and_pd(better, vq), _mm_andnot_pd(better, vb));
		/* max(vl1, NaN) = NaN, min(NaN, x) = x (MAXPD, MINPD return
		 * the second operand when one is NaN) */
		vl2 = _mm_min_pd(_mm_max_pd(vl1, lo), vl2);
		vl1 = _mm_min_pd(lo, vl1);
		vq = _mm_add_pd(vq, s->k22);
	}
	s->kt = vt;
	s->kb = vb;
	s->kl1 = vl1;
	s->kl2 = vl2;
	s->kn = vn;
}

static ALWAYS_INLINE void scan_cell_key(surf_mclain *m, search *s, int ci,
					int cj)
{
	size_t c = cell_index(m, ci, cj);
	uint32_t q0 = m->cstart[c], end = m->cstart[c + 1];

	if (q0 == end || cell_skip(m, s, ci, cj))
		return;
	scan_range_key(m, s, q0, end);
}

static void key_start(search *s)
{
	s->kux = _mm_set1_pd(s->pu[0]);
	s->kuy = _mm_set1_pd(s->pu[1]);
	s->kvx = _mm_set1_pd(s->pv[0]);
	s->kvy = _mm_set1_pd(s->pv[1]);
	s->kex = _mm_set1_pd(s->dx);
	s->key = _mm_set1_pd(s->dy);
	s->kt = s->kl1 = s->kl2 = _mm_set1_pd(INFINITY);
	s->kb = _mm_set1_pd(-1.0);
	s->kn = _mm_setzero_pd();
	s->k01 = _mm_set_pd(1.0, 0.0);
	s->k22 = _mm_set1_pd(2.0);
}

/* The best point so far (the lanes merged), or SURF_NONE. */
static ALWAYS_INLINE uint32_t key_best(const search *s)
{
	/* lane 1 when its key is less (NaN: lane 0), in registers */
	__m128d t1 = _mm_unpackhi_pd(s->kt, s->kt);
	__m128d b1 = _mm_unpackhi_pd(s->kb, s->kb);
	__m128d lt = _mm_cmplt_sd(t1, s->kt);
	double b = _mm_cvtsd_f64(_mm_or_pd(_mm_and_pd(lt, b1),
					   _mm_andnot_pd(lt, s->kb)));

	return b >= 0.0 ? (uint32_t)b : SURF_NONE;
}

/* The interval [lo, hi] of the key of p, as scan_cell_key bounds it. */
static void key_interval(const search *s, const double *pq, double *lo,
			 double *hi)
{
	double ax = pq[0] - s->pu[0], ay = pq[1] - s->pu[1];
	double bx = pq[0] - s->pv[0], by = pq[1] - s->pv[1];
	double nx = ax * bx, ny = ay * by;
	double num = nx + ny, pn = fabs(nx) + fabs(ny);
	double dl = s->dx * ay, dr = s->dy * ax;
	double den = dl - dr, pd = fabs(dl) + fabs(dr);
	double rden = 1.0 / den;
	double t = num * rden, at = fabs(t);
	double err = ((pn + at * pd) * rden + at) * 0x1p-49;

	*lo = t - err;
	*hi = t + err;
}

/* Nonzero when the key search's winner b is certain (see scan_cell_key). */
static int key_certain(const search *s, const double *pb)
{
	double l1[2], l2[2], nr[2], lo, hi, second;
	uint64_t w0, w1;

	_mm_storeu_pd(l1, s->kl1);
	_mm_storeu_pd(l2, s->kl2);
	_mm_storeu_pd(nr, s->kn);
	memcpy(&w0, &nr[0], 8);
	memcpy(&w1, &nr[1], 8);
	if (w0 | w1)
		return 0;
	if (!pb)
		return 1;
	/* the second least of the lanes' two least lower ends */
	second = dmin(dmax(l1[0], l1[1]), dmin(l2[0], l2[1]));
	key_interval(s, pb, &lo, &hi);
	return second > hi + 0x1p-199;
}
/* Cells a..b of row j as point ranges (split where the tiles are). */
static ALWAYS_INLINE void scan_run_key(surf_mclain *m, search *s, int a, int b,
				       int j)
{
	int tm = m->tshift ? (1 << m->tshift) - 1 : INT32_MAX;

	while (a <= b) {
		int e = (a | tm) < b ? (a | tm) : b;

		scan_range_key(m, s, m->cstart[cell_index(m, a, j)],
			       m->cstart[cell_index(m, e, j) + 1]);
		a = e + 1;
	}
}

/* Cells a..b of row j, less the end cells the cell tests skip (those kept
 * form an interval: both tests are convex along a row). */
static ALWAYS_INLINE void scan_row_key(surf_mclain *m, search *s, int a, int b,
				       int j)
{
	while (a <= b && cell_skip(m, s, a, j))
		a++;
	while (a < b && cell_skip(m, s, b, j))
		b--;
	scan_run_key(m, s, a, b, j);
}

/* After a ring: the best point so far, its circle when it changed. */
static ALWAYS_INLINE void key_update(surf_mclain *m, search *s)
{
	uint32_t b = key_best(s);

	s->changed = b != s->best;
	if (s->changed) {
		const double *pb = m->xy + 2 * (size_t)b;

		s->best = b;
		s->best_orient = s->dx * (pb[1] - s->pu[1]) -
				 s->dy * (pb[0] - s->pu[0]);
		s->has_circ = circle_of(s->pu, s->pv, pb, s->best_orient,
					&s->ccx, &s->ccy, &s->cr, &s->cm);
		if (s->has_circ) {
			s->cr += s->cm;
			circle_cells(m, s);
		}
	}
}
#else
#define HAVE_KEY_SEARCH 0
#endif

static inline int in_range(int x, int lo, int hi)
{
	return x >= lo && x <= hi;
}

/*
 * Find point(s) for line u->v (Appendix A.1, part 2). Returns the number
 * of optimal points, in m->ties (0: none, the line is a boundary line).
 */
#define FIND_UNSURE SIZE_MAX

static ALWAYS_INLINE size_t find_points_in(surf_mclain *m, uint32_t u,
					   uint32_t v, const double *pu,
					   const double *pv, int keyed)
{
	search s;
	box lim;
	int ci, cj, R0;
	/* The rings' centre: where the circle's centre is expected, 0.55 |uv|
	 * left of the midpoint. The exact search of a constrained line (the
	 * least circle was hidden by the boundary) starts at the midpoint:
	 * the visible points are near the line, and until one is found every
	 * point must be tested against the boundary. */
	double cf = !keyed && m->constrained ? 0.05 : 0.55;

	s.u = u;
	s.v = v;
	s.pu = pu;
	s.pv = pv;
	s.best = SURF_NONE;
	s.best_orient = 0.0;
	s.n_ties = 0;
	s.has_circ = 0;
	/* no circle yet: an infinite one for cell_skip (a circle that
	 * could not be bounded later leaves the last one, still valid) */
	s.ccx = s.ccy = s.cm = s.rout2 = s.rin2 = 0.0;
	s.cr = INFINITY;
	s.ccxc = s.ccyc = 0.0;
	s.cr2 = INFINITY;
	s.dx = s.pv[0] - s.pu[0];
	s.dy = s.pv[1] - s.pu[1];
#if HAVE_KEY_SEARCH
	if (keyed)
		key_start(&s);
#endif
	/* the corner of cell (ci, cj) furthest to the left of u->v, on the
	 * cell widened by 1 % (which covers all rounding of this test):
	 * x = x0 + (ci + ox) cw, y = y0 + (cj + oy) ch */
	s.cell_tests = m->cell_tests;
	s.hp_k = s.hp_a = s.hp_b = 0.0;
	if (s.cell_tests) {
		/* 1.01 when dy < 0 (dx > 0), else -0.01, without a branch */
		double ox = dsel(s.dy < 0.0, 1.01, -0.01);
		double oy = dsel(s.dx > 0.0, 1.01, -0.01);

		s.hp_k = s.dx * (m->y0 + oy * m->ch - s.pu[1]) -
			 s.dy * (m->x0 + ox * m->cw - s.pu[0]);
		s.hp_a = -s.dy * m->cw;
		s.hp_b = s.dx * m->ch;
	}
	lim.i0 = lim.j0 = 0;
	lim.i1 = m->gx - 1;
	lim.j1 = m->gy - 1;
	/* centre the rings near where the circle's centre is expected */
	ci = cell_x(m, 0.5 * (s.pu[0] + s.pv[0]) - cf * (s.pv[1] - s.pu[1]));
	cj = cell_y(m, 0.5 * (s.pu[1] + s.pv[1]) + cf * (s.pv[0] - s.pu[0]));

#if HAVE_KEY_SEARCH
#define SCAN(m_, s_, i_, j_)                                                  \
	do {                                                                  \
		if (keyed)                                                    \
			scan_cell_key(m_, s_, i_, j_);                        \
		else                                                          \
			scan_cell(m_, s_, i_, j_);                            \
	} while (0)
#else
#define SCAN(m_, s_, i_, j_) scan_cell(m_, s_, i_, j_)
#endif
	R0 = 0;
#if HAVE_KEY_SEARCH
	/* The key search takes the 3 x 3 cells around (ci, cj) as three runs
	 * of a row each: the centre row, then (with the circle found) the rows
	 * below and above; rings from R = 2. */
	if (keyed && s.cell_tests) {
		int a = ci > 0 ? ci - 1 : 0, b = ci < m->gx - 1 ? ci + 1 : ci;

		/* no circle yet: the end cells trimmed by the side test alone
		 * (linear along the row) */
		{
			double hr = s.hp_k + s.hp_b * cj;

			a += hr + s.hp_a * a < 0.0;
			b -= hr + s.hp_a * b < 0.0;
		}
		scan_run_key(m, &s, a, b, cj);
		key_update(m, &s);
		if (s.changed && s.has_circ)
			circle_narrow(m, s.ccx, s.ccy, s.cr, &lim);
		a = ci - 1 > lim.i0 ? ci - 1 : lim.i0;
		b = ci + 1 < lim.i1 ? ci + 1 : lim.i1;
		if (in_range(cj - 1, lim.j0, lim.j1))
			scan_row_key(m, &s, a, b, cj - 1);
		if (in_range(cj + 1, lim.j0, lim.j1))
			scan_row_key(m, &s, a, b, cj + 1);
		/* the first circle may settle it already (any circle of a
		 * point left of the line bounds the search) */
		R0 = 2;
		if (s.best != SURF_NONE && ci - 1 <= lim.i0 &&
		    ci + 1 >= lim.i1 && cj - 1 <= lim.j0 && cj + 1 >= lim.j1) {
			s.best = key_best(&s);
			R0 = -1;
		} else {
			key_update(m, &s);
			if (s.changed && s.has_circ)
				circle_narrow(m, s.ccx, s.ccy, s.cr, &lim);
			if (s.best == SURF_NONE) {
				box h = halfplane_box(m, s.pu, s.pv);

				if (h.i0 > h.i1 || h.j0 > h.j1)
					R0 = -1;
				lim = h;
			}
			if (ci - 1 <= lim.i0 && ci + 1 >= lim.i1 &&
			    cj - 1 <= lim.j0 && cj + 1 >= lim.j1)
				R0 = -1;
		}
	}
#endif
	for (int R = R0; R >= 0; R++) {
		int ilo = ci - R, ihi = ci + R, jlo = cj - R, jhi = cj + R;
		int a, b;

		s.changed = 0;
		/* bottom and top rows of the ring */
		a = ilo > lim.i0 ? ilo : lim.i0;
		b = ihi < lim.i1 ? ihi : lim.i1;
		if (in_range(jlo, lim.j0, lim.j1))
			for (int i = a; i <= b; i++)
				SCAN(m, &s, i, jlo);
		if (R > 0 && in_range(jhi, lim.j0, lim.j1))
			for (int i = a; i <= b; i++)
				SCAN(m, &s, i, jhi);
		/* left and right columns, without the corners */
		a = jlo + 1 > lim.j0 ? jlo + 1 : lim.j0;
		b = jhi - 1 < lim.j1 ? jhi - 1 : lim.j1;
		if (R > 0 && in_range(ilo, lim.i0, lim.i1))
			for (int j = a; j <= b; j++)
				SCAN(m, &s, ilo, j);
		if (R > 0 && in_range(ihi, lim.i0, lim.i1))
			for (int j = a; j <= b; j++)
				SCAN(m, &s, ihi, j);

#if HAVE_KEY_SEARCH
		if (keyed)
			key_update(m, &s);
#endif
		if (s.changed && s.has_circ)
			circle_narrow(m, s.ccx, s.ccy, s.cr, &lim);
		/* Nothing near: bound the search by the half-plane (a hull
		 * line searches only the sliver of grid left of it). */
		if (R == 1 && s.best == SURF_NONE) {
			box h = halfplane_box(m, s.pu, s.pv);

			if (h.i0 > h.i1 || h.j0 > h.j1)
				break;
			lim = h;
		}
		if (ilo <= lim.i0 && ihi >= lim.i1 && jlo <= lim.j0 &&
		    jhi >= lim.j1)
			break;
	}
#undef SCAN
#if HAVE_KEY_SEARCH
	if (keyed) {
		if (!key_certain(&s, s.best == SURF_NONE ?
					     NULL :
					     m->xy + 2 * (size_t)s.best))
			return FIND_UNSURE;
		if (s.best == SURF_NONE)
			return 0;
		m->ties[0] = s.best;
		return 1;
	}
#endif
	return s.n_ties;
}


#if HAVE_KEY_SEARCH
#define FIND_GENERAL (SIZE_MAX - 1)
#define FIND_RETRY (SIZE_MAX - 2)
/* The fast path's expected circle: centre FAST_F |uv| left of the
 * midpoint, radius FAST_G |uv| (tuned by A/B runs at 2k: 0.50 and 0.65
 * against centres 0.2 to 0.6 and radii 0.5 to 1.0) */
#define FAST_F 0.50
#define FAST_G 0.65
/* at most this many cells for the second read, else the general search */
#define FAST_MAX_CELLS 30
/* at most this many cells of halfplane_box for find_points_side */
#define FAST_SIDE_CELLS 60

/*
 * The cells of the part left of u->v (and on it) of the disc (cx, cy, r),
 * sc the side value of the centre (dx (cy - uy) - dy (cx - ux)): the
 * bounding box of u, v (where the circle meets the line) and of those of
 * the disc's four extreme points whose side value exceeds -tol (any
 * extreme point of the region that is not u or v is one of them).
 */
static ALWAYS_INLINE box left_cells(const surf_mclain *m, const double *pu,
				    const double *pv, double dx, double dy,
				    double cx, double cy, double r, double sc,
				    double tol)
{
	const __m128d o = _mm_set_pd(m->y0, m->x0), k = _mm_set_pd(m->iy, m->ix);
	const __m128d top = _mm_set_pd(m->gym, m->gxm), z = _mm_setzero_pd();
	const __m128d cc = _mm_set_pd(cy, cx), rr = _mm_set1_pd(r);
	/* the side values of the extreme points +x, +y and -x, -y */
	const __m128d nr = _mm_mul_pd(_mm_set_pd(dx, -dy), rr);
	const __m128d s0 = _mm_set1_pd(sc), mt = _mm_set1_pd(-tol);
	__m128d mhi = _mm_cmpgt_pd(_mm_add_pd(s0, nr), mt);
	__m128d mlo = _mm_cmpgt_pd(_mm_sub_pd(s0, nr), mt);
	__m128d u = _mm_loadu_pd(pu), v = _mm_loadu_pd(pv);
	__m128d uvhi = _mm_max_pd(u, v), uvlo = _mm_min_pd(u, v);
	__m128d hi = _mm_or_pd(_mm_and_pd(mhi, _mm_max_pd(uvhi, _mm_add_pd(cc, rr))),
			       _mm_andnot_pd(mhi, uvhi));
	__m128d lo = _mm_or_pd(_mm_and_pd(mlo, _mm_min_pd(uvlo, _mm_sub_pd(cc, rr))),
			       _mm_andnot_pd(mlo, uvlo));
	__m128i li, hi_;
	box b;

	/* max(t, 0) is 0 for NaN (MAXPD returns its second operand) */
	lo = _mm_mul_pd(_mm_sub_pd(lo, o), k);
	hi = _mm_mul_pd(_mm_sub_pd(hi, o), k);
	li = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(lo, z), top));
	hi_ = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(hi, z), top));
	b.i0 = _mm_cvtsi128_si32(li);
	b.j0 = _mm_cvtsi128_si32(_mm_srli_si128(li, 4));
	b.i1 = _mm_cvtsi128_si32(hi_);
	b.j1 = _mm_cvtsi128_si32(_mm_srli_si128(hi_, 4));
	return b;
}

/*
 * The fast path when the first box holds no point left of the line (a
 * hull line, mostly): the cells of halfplane_box, which hold every point
 * left of the line, less those of each row wholly right of it, when they
 * are few (its points read before are not left of the line and change
 * nothing); then the answer is complete. Returns as find_points_fast, or
 * FIND_RETRY when the cells are too many (the caller then tries a larger
 * box around the expected circle).
 */
static size_t find_points_side(surf_mclain *m, search *s)
{
	box h = halfplane_box(m, s->pu, s->pv);
	uint32_t b;
	double ox, oy;

	if (h.i0 <= h.i1 && h.j0 <= h.j1) {
		if ((h.i1 - h.i0 + 1) * (h.j1 - h.j0 + 1) > FAST_SIDE_CELLS)
			return FIND_RETRY;
		/* the side of the cell corner furthest left, as in
		 * find_points_in */
		ox = dsel(s->dy < 0.0, 1.01, -0.01);
		oy = dsel(s->dx > 0.0, 1.01, -0.01);
		s->hp_k = s->dx * (m->y0 + oy * m->ch - s->pu[1]) -
			  s->dy * (m->x0 + ox * m->cw - s->pu[0]);
		s->hp_a = -s->dy * m->cw;
		s->hp_b = s->dx * m->ch;
		for (int j = h.j0; j <= h.j1; j++) {
			double hr = s->hp_k + s->hp_b * j;
			int a = h.i0, e = h.i1;

			while (a <= e && hr + s->hp_a * a < 0.0)
				a++;
			while (e > a && hr + s->hp_a * e < 0.0)
				e--;
			scan_run_key(m, s, a, e, j);
		}
	}
	b = key_best(s);
	if (!key_certain(s, b == SURF_NONE ? NULL : m->xy + 2 * (size_t)b))
		return FIND_UNSURE;
	if (b == SURF_NONE)
		return 0;
	m->ties[0] = b;
	return 1;
}

/*
 * The key search's fast path. The cells of the part left of u->v of the
 * expected circle (chosen from u and v alone, so that no branch waits for
 * a circle; left_cells) are read as one run a row, untrimmed (a side test
 * of the end cells before the loads cost more than the points it saved).
 * The winner is settled when the cells of the part left of the line of
 * its circle (with the margin of circle_of) lie within them: a point
 * beating it lies left of the line inside its circle. Otherwise the rest
 * of those cells is read once more: then every left point inside the
 * first winner's circle has been read, and a better point's circle holds
 * no left point outside that one. Returns 1 (the
 * winner in m->ties[0]), FIND_UNSURE (the key intervals cannot decide), or
 * FIND_GENERAL (no point found, the circle not bounded, or too many cells:
 * the general search decides from scratch).
 */
static ALWAYS_INLINE size_t find_points_fast(surf_mclain *m, const double *pu,
					     const double *pv)
{
	search s;
	box bb, cb;
	uint32_t b;
	const double *pb;
	double len, orient, ccx, ccy, cr, cm;

	s.pu = pu;
	s.pv = pv;
	s.dx = pv[0] - pu[0];
	s.dy = pv[1] - pu[1];
	key_start(&s);
	/* |uv| within 8 % (no square root on the way to the first loads:
	 * the box need not be exact, the settling test decides) */
	{
		double ax = fabs(s.dx), ay = fabs(s.dy);

		len = dmax(ax, ay) + 0.4 * dmin(ax, ay);
	}
	/* the expected circle's cells (clamped to the grid; any box is
	 * right, the settling test decides) */
	bb = left_cells(m, pu, pv, s.dx, s.dy, 0.5 * (pu[0] + pv[0]) - FAST_F * s.dy,
			0.5 * (pu[1] + pv[1]) + FAST_F * s.dx, FAST_G * len,
			FAST_F * (s.dx * s.dx + s.dy * s.dy), 0.0);
	if (!m->tshift) {
		/* plain rows: cell (i, j) is j gx + i, no table loads */
		const uint32_t *cs = m->cstart + (size_t)bb.j0 * (size_t)m->gx;

		for (int j = bb.j0; j <= bb.j1; j++, cs += m->gx)
			scan_range_key(m, &s, cs[bb.i0], cs[bb.i1 + 1]);
	} else {
		for (int j = bb.j0; j <= bb.j1; j++)
			scan_run_key(m, &s, bb.i0, bb.i1, j);
	}
	b = key_best(&s);
	if (b == SURF_NONE) {
		size_t r = find_points_side(m, &s);

		if (r != FIND_RETRY)
			return r;
		/* a larger box: its points read before are not left of the
		 * line and change nothing */
		bb = left_cells(m, pu, pv, s.dx, s.dy,
				0.5 * (pu[0] + pv[0]) - FAST_F * s.dy,
				0.5 * (pu[1] + pv[1]) + FAST_F * s.dx,
				dmax(FAST_G2 * len, m->fast_r2),
				FAST_F * (s.dx * s.dx + s.dy * s.dy), 0.0);
		if ((bb.i1 - bb.i0 + 1) * (bb.j1 - bb.j0 + 1) > FAST_MAX_CELLS)
			return FIND_GENERAL;
		for (int j = bb.j0; j <= bb.j1; j++)
			scan_run_key(m, &s, bb.i0, bb.i1, j);
		b = key_best(&s);
		if (b == SURF_NONE)
			return FIND_GENERAL;
	}
	pb = m->xy + 2 * (size_t)b;
	orient = s.dx * (pb[1] - pu[1]) - s.dy * (pb[0] - pu[0]);
	if (!circle_of(pu, pv, pb, orient, &ccx, &ccy, &cr, &cm))
		return FIND_GENERAL;
	{
		/* a point beating b lies left of the line inside the true
		 * circle, which the disc (ccx, ccy, cr + cm) holds; an
		 * extreme point of the true circle on the left is within
		 * 3 cm of the disc's, whose side value then exceeds
		 * -(|dx| + |dy|) 3 cm, less the rounding of that value */
		double ex = ccx - pu[0], ey = ccy - pu[1];
		double sc = s.dx * ey - s.dy * ex;
		double tol = (fabs(s.dx) + fabs(s.dy)) *
			     (4.0 * cm + 1e-12 * (cr + fabs(ex) + fabs(ey)));

		cb = left_cells(m, pu, pv, s.dx, s.dy, ccx, ccy, cr + cm, sc, tol);
	}
	if (cb.i0 < bb.i0 || cb.i1 > bb.i1 || cb.j0 < bb.j0 || cb.j1 > bb.j1) {
		box ub;

		ub.i0 = cb.i0 < bb.i0 ? cb.i0 : bb.i0;
		ub.i1 = cb.i1 > bb.i1 ? cb.i1 : bb.i1;
		ub.j0 = cb.j0 < bb.j0 ? cb.j0 : bb.j0;
		ub.j1 = cb.j1 > bb.j1 ? cb.j1 : bb.j1;
		if ((ub.i1 - ub.i0 + 1) * (ub.j1 - ub.j0 + 1) > FAST_MAX_CELLS)
			return FIND_GENERAL;
		/* the cells of ub not in bb */
		for (int j = ub.j0; j <= ub.j1; j++) {
			if (j < bb.j0 || j > bb.j1) {
				scan_run_key(m, &s, ub.i0, ub.i1, j);
				continue;
			}
			if (ub.i0 < bb.i0)
				scan_run_key(m, &s, ub.i0, bb.i0 - 1, j);
			if (ub.i1 > bb.i1)
				scan_run_key(m, &s, bb.i1 + 1, ub.i1, j);
		}
		b = key_best(&s);
		pb = m->xy + 2 * (size_t)b;
	}
	if (!key_certain(&s, pb))
		return FIND_UNSURE;
	m->ties[0] = b;
	return 1;
}
#endif

/* The exact search (rare where the key search runs): kept out of line so
 * that the key search's code stays small. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static size_t find_points_exact(surf_mclain *m, uint32_t u, uint32_t v)
{
	return find_points_in(m, u, v, m->xy + 2 * (size_t)u,
			      m->xy + 2 * (size_t)v, 0);
}

static size_t find_points(surf_mclain *m, uint32_t u, uint32_t v)
{
	if (m->keyed) {
		/* u and v are NaN during the key search (it takes every
		 * point of a cell, and no test accepts NaN) */
		double *xu = m->xy + 2 * (size_t)u, *xv = m->xy + 2 * (size_t)v;
		double su[2], sv[2];
		size_t n = FIND_GENERAL;
#if HAVE_KEY_SEARCH
		/* each point saved, set and restored by one 16-byte store:
		 * the next loads of it (16 bytes) are then forwarded from the
		 * store, where two 8-byte stores would stall them */
		__m128d xu2 = _mm_loadu_pd(xu), xv2 = _mm_loadu_pd(xv);

		_mm_storeu_pd(su, xu2);
		_mm_storeu_pd(sv, xv2);
		_mm_storeu_pd(xu, _mm_set1_pd(NAN));
		_mm_storeu_pd(xv, _mm_set1_pd(NAN));
		if (m->cell_tests)
			n = find_points_fast(m, su, sv);
#else
		su[0] = xu[0];
		su[1] = xu[1];
		sv[0] = xv[0];
		sv[1] = xv[1];
		xu[0] = xu[1] = xv[0] = xv[1] = NAN;
#endif
		if (n == FIND_GENERAL)
			n = find_points_in(m, u, v, su, sv, 1);
#if HAVE_KEY_SEARCH
		_mm_storeu_pd(xu, xu2);
		_mm_storeu_pd(xv, xv2);
#else
		xu[0] = su[0];
		xu[1] = su[1];
		xv[0] = sv[0];
		xv[1] = sv[1];
#endif
		/* constrained: the least circle of all points is the
		 * answer when the boundary does not hide it */
		if (n != FIND_UNSURE &&
		    (n == 0 || !m->constrained ||
		     tri_clear(m, xu, xv, m->xy + 2 * (size_t)m->ties[0])))
			return n;
	}
	return find_points_exact(m, u, v);
}

/* -------------------------------------------------------- the boundary */

/*
 * Constrained mode (thesis 3.5.2 and Appendix A.2, with the failure of
 * section 5.2 fixed). The thesis rejects a proposed triangle only when it
 * has a boundary point as a vertex, so a triangle of three inner points
 * can reach across the boundary (figure 5.2) and the run never ends. Here
 * the line list starts with the boundary segments themselves, each with the
 * inside of the (counter-clockwise) polygon on its left, and a point is a
 * candidate for a line only when the triangle it would make meets no
 * boundary segment: no segment crosses its edges, and no boundary vertex
 * lies inside it or inside one of its edges. Among the candidates the one
 * with the least circle wins, as before: that is the constrained Delaunay
 * triangle of the line (a candidate inside the winner's circle would be
 * visible from it). Every triangle is then inside the polygon, every line
 * in the list has the unfilled inside on its left, and the same counting
 * argument as the unconstrained case bounds the run.
 */

static inline int on_closed_segment(const double *a, const double *b,
				    const double *p)
{
	return surf_orient2d_fast(a, b, p) == 0.0 &&
	       dmin(a[0], b[0]) <= p[0] && p[0] <= dmax(a[0], b[0]) &&
	       dmin(a[1], b[1]) <= p[1] && p[1] <= dmax(a[1], b[1]);
}

/* p strictly inside segment a-b (collinear, not an endpoint). */
static inline int on_open_segment(const double *a, const double *b,
				  const double *p)
{
	if (!on_closed_segment(a, b, p))
		return 0;
	return !(p[0] == a[0] && p[1] == a[1]) && !(p[0] == b[0] && p[1] == b[1]);
}

static inline int sgn(double v)
{
	return (v > 0.0) - (v < 0.0);
}

/* Closed segments a-b and c-d intersect. */
static int segs_meet(const double *a, const double *b, const double *c,
		     const double *d)
{
	int o1 = sgn(surf_orient2d_fast(a, b, c));
	int o2 = sgn(surf_orient2d_fast(a, b, d));
	int o3 = sgn(surf_orient2d_fast(c, d, a));
	int o4 = sgn(surf_orient2d_fast(c, d, b));

	if (o1 * o2 < 0 && o3 * o4 < 0)
		return 1;
	return (o1 == 0 && on_closed_segment(a, b, c)) ||
	       (o2 == 0 && on_closed_segment(a, b, d)) ||
	       (o3 == 0 && on_closed_segment(c, d, a)) ||
	       (o4 == 0 && on_closed_segment(c, d, b));
}

/*
 * Calls fn on every cell segment `sg` (x0 y0 x1 y1) may touch: per column
 * slab, the rows of the segment's y-range there, all widened by 1 % of a
 * cell so that rounding cannot hide a touch.
 */
static size_t seg_cells(const surf_mclain *m, const double *sg, uint32_t id,
			uint32_t *fill)
{
	double xl = dmin(sg[0], sg[2]), xh = dmax(sg[0], sg[2]);
	double cw = m->ix > 0.0 ? 1.0 / m->ix : 0.0;
	double ch = m->iy > 0.0 ? 1.0 / m->iy : 0.0;
	int i0 = cell_x(m, xl - 0.01 * cw), i1 = cell_x(m, xh + 0.01 * cw);
	size_t count = 0;

	for (int i = i0; i <= i1; i++) {
		double xs = xl, xe = xh, ys, ye, yl, yh;
		int j0, j1;

		if (m->ix > 0.0) {
			xs = dmax(xl, m->x0 + (i - 0.01) * cw);
			xe = dmin(xh, m->x0 + (i + 1.01) * cw);
		}
		if (sg[2] != sg[0] && m->ix > 0.0) {
			double sl = (sg[3] - sg[1]) / (sg[2] - sg[0]);

			ys = sg[1] + (xs - sg[0]) * sl;
			ye = sg[1] + (xe - sg[0]) * sl;
		} else {
			ys = sg[1];
			ye = sg[3];
		}
		yl = dmax(dmin(ys, ye), dmin(sg[1], sg[3]));
		yh = dmin(dmax(ys, ye), dmax(sg[1], sg[3]));
		if (!(yl <= yh)) { /* rounding or NaN: the whole y-range */
			yl = dmin(sg[1], sg[3]);
			yh = dmax(sg[1], sg[3]);
		}
		j0 = cell_y(m, yl - 0.01 * ch);
		j1 = cell_y(m, yh + 0.01 * ch);
		for (int j = j0; j <= j1; j++) {
			size_t c = cell_index(m, i, j);

			if (fill)
				m->seg_ids[m->seg_start[c]++] = id;
			else
				m->seg_start[c + 1]++;
			count++;
		}
	}
	return count;
}

/* Builds the cell -> segments index of the polygon m->poly (coordinates in
 * m->segxy). Grows seg_ids when needed (the one allocation a constrained
 * run may make; it is kept for the next run). */
static int seg_grid_build(surf_mclain *m, size_t n_seg)
{
	size_t n_cells = m->n_cells, total = 0;

	memset(m->seg_start, 0, (n_cells + 1) * sizeof(*m->seg_start));
	for (size_t k = 0; k < n_seg; k++)
		total += seg_cells(m, m->segxy + 4 * k, (uint32_t)k, NULL);
	if (total > m->seg_ids_cap) {
		uint32_t *ids = realloc(m->seg_ids, total * sizeof(*ids));

		if (!ids)
			return -ENOMEM;
		m->seg_ids = ids;
		m->seg_ids_cap = total;
	}
	for (size_t c = 0; c < n_cells; c++)
		m->seg_start[c + 1] += m->seg_start[c];
	for (size_t k = 0; k < n_seg; k++)
		seg_cells(m, m->segxy + 4 * k, (uint32_t)k, m->seg_ids);
	for (size_t c = n_cells; c > 0; c--)
		m->seg_start[c] = m->seg_start[c - 1];
	m->seg_start[0] = 0;
	return 0;
}

static inline uint32_t next_stamp(surf_mclain *m, size_t n_seg)
{
	if (++m->stamp == 0) {
		memset(m->seg_stamp, 0, n_seg * sizeof(*m->seg_stamp));
		m->stamp = 1;
	}
	return m->stamp;
}

/*
 * Simple polygon check: no two segments meet except consecutive ones at
 * their shared vertex (and those do not fold back onto each other).
 */
static int poly_simple(surf_mclain *m, size_t n_seg)
{
	size_t n_cells = m->n_cells;

	for (size_t c = 0; c < n_cells; c++) {
		for (uint32_t x = m->seg_start[c]; x < m->seg_start[c + 1]; x++) {
			for (uint32_t y = x + 1; y < m->seg_start[c + 1]; y++) {
				uint32_t i = m->seg_ids[x], j = m->seg_ids[y];
				const double *a = m->segxy + 4 * (size_t)i;
				const double *b = m->segxy + 4 * (size_t)j;

				if (i == j)
					continue;
				if (j == (i + 1) % n_seg || i == (j + 1) % n_seg) {
					/* consecutive: p->q->r; bad when r is on
					 * p-q or p on q-r (folding back) */
					const double *p, *q, *r;

					if (j == (i + 1) % n_seg) {
						p = a;
						q = a + 2;
						r = b + 2;
					} else {
						p = b;
						q = b + 2;
						r = a + 2;
					}
					if (n_seg == 2 || on_open_segment(p, q, r) ||
					    on_open_segment(q, r, p) ||
					    (r[0] == p[0] && r[1] == p[1]))
						return SURF_E_BOUNDARY;
					/* a triangle's third segment is consecutive
					 * with both: nothing more to check */
					continue;
				}
				if (segs_meet(a, a + 2, b, b + 2))
					return SURF_E_BOUNDARY;
			}
		}
	}
	return 0;
}

/*
 * Where p is with respect to the polygon: 1 inside, 0 outside, 2 on a
 * segment (then *seg is that segment). Crossing number of the ray to +x,
 * exact: each decision is an orientation sign. The segments crossing the
 * ray's line in p's row are all listed in the cells of that row right of
 * (and including) p's cell.
 */
static int poly_locate(surf_mclain *m, size_t n_seg, const double *p,
		       uint32_t *seg)
{
	int ci = cell_x(m, p[0]), cj = cell_y(m, p[1]), inside = 0;
	uint32_t st = next_stamp(m, n_seg);

	for (int i = ci; i < m->gx; i++) {
		size_t c = cell_index(m, i, cj);

		for (uint32_t x = m->seg_start[c]; x < m->seg_start[c + 1]; x++) {
			uint32_t k = m->seg_ids[x];
			const double *a = m->segxy + 4 * (size_t)k, *b = a + 2;
			double o;

			if (m->seg_stamp[k] == st)
				continue;
			m->seg_stamp[k] = st;
			o = surf_orient2d_fast(a, b, p);
			if (o == 0.0 && on_closed_segment(a, b, p)) {
				*seg = k;
				return 2;
			}
			if ((a[1] > p[1]) != (b[1] > p[1]) &&
			    (b[1] > a[1] ? o > 0.0 : o < 0.0))
				inside ^= 1;
		}
	}
	return inside;
}

/*
 * Nonzero when boundary segment s0-s1 meets the counter-clockwise triangle
 * v[0..2] other than at its vertices or along its edges.
 */
static ALWAYS_INLINE int seg_blocks(const double *const v[3],
				    const double *s0, const double *s1)
{
	int os0[3], os1[3];

	/* the edges at the apex v[2] first: a segment that hides a far
	 * candidate crosses them */
	for (int k = 0; k < 3; k++) {
		int e = k == 2 ? 0 : k + 1;
		const double *p = v[e], *q = v[e == 2 ? 0 : e + 1];

		os0[e] = sgn(surf_orient2d_fast(p, q, s0));
		os1[e] = sgn(surf_orient2d_fast(p, q, s1));
		/* wholly right of an edge's line (the triangle is on its
		 * left): the segment cannot meet the triangle */
		if (os0[e] < 0 && os1[e] < 0)
			return 0;
		/* an endpoint inside an edge */
		if ((os0[e] == 0 && on_open_segment(p, q, s0)) ||
		    (os1[e] == 0 && on_open_segment(p, q, s1)))
			return 1;
		/* a proper crossing */
		if (os0[e] * os1[e] < 0 &&
		    sgn(surf_orient2d_fast(s0, s1, p)) *
				    sgn(surf_orient2d_fast(s0, s1, q)) <
			    0)
			return 1;
	}
	/* an endpoint strictly inside */
	return (os0[0] > 0 && os0[1] > 0 && os0[2] > 0) ||
	       (os1[0] > 0 && os1[1] > 0 && os1[2] > 0);
}

/*
 * Nonzero when the counter-clockwise triangle a, b, c meets no boundary
 * segment other than at its own vertices or along its edges. The segment
 * that blocked the last triangle is tried first: the far candidates of a
 * line that runs beside the boundary (a sliver's huge circle takes them
 * all in) are mostly hidden by the same segment.
 */
static int tri_clear(surf_mclain *m, const double *a, const double *b,
		     const double *c)
{
	const double *v[3] = { a, b, c };
	double xl, xh, yl, yh, cw = m->cw, ch = m->ch;
	int i0, i1, j0, j1;
	uint32_t st = 0;

	xl = dmin(a[0], dmin(b[0], c[0]));
	xh = dmax(a[0], dmax(b[0], c[0]));
	yl = dmin(a[1], dmin(b[1], c[1]));
	yh = dmax(a[1], dmax(b[1], c[1]));
/* a segment whose bounding box misses the triangle's cannot meet it */
#define SEG_OUT(s0_)                                                          \
	((s0_)[0] < xl && (s0_)[2] < xl) || ((s0_)[0] > xh && (s0_)[2] > xh) || \
		((s0_)[1] < yl && (s0_)[3] < yl) ||                           \
		((s0_)[1] > yh && (s0_)[3] > yh)
	if (m->last_block < m->n_poly) {
		const double *s0 = m->segxy + 4 * (size_t)m->last_block;

		if (!(SEG_OUT(s0)) && seg_blocks(v, s0, s0 + 2))
			return 0;
	}
	i0 = cell_x(m, xl - 0.01 * cw);
	i1 = cell_x(m, xh + 0.01 * cw);
	j0 = cell_y(m, yl - 0.01 * ch);
	j1 = cell_y(m, yh + 0.01 * ch);
	for (int j = j0; j <= j1; j++) {
		for (int i = i0; i <= i1; i++) {
			size_t cell = cell_index(m, i, j);

			if (m->seg_start[cell] == m->seg_start[cell + 1])
				continue;
			if (!st)
				st = next_stamp(m, m->n_poly);
			for (uint32_t x = m->seg_start[cell];
			     x < m->seg_start[cell + 1]; x++) {
				uint32_t k = m->seg_ids[x];
				const double *s0 = m->segxy + 4 * (size_t)k;

				if (m->seg_stamp[k] == st)
					continue;
				m->seg_stamp[k] = st;
				if (SEG_OUT(s0))
					continue;
				if (seg_blocks(v, s0, s0 + 2)) {
					m->last_block = k;
					return 0;
				}
			}
		}
	}
#undef SEG_OUT
	return 1;
}

static int cmp_onseg(const void *x, const void *y)
{
	const struct onseg *a = x, *b = y;

	if (a->seg != b->seg)
		return a->seg < b->seg ? -1 : 1;
	return a->t < b->t ? -1 : a->t > b->t;
}

static void seg_coords(surf_mclain *m, const surf_point *pts, size_t n_seg)
{
	for (size_t k = 0; k < n_seg; k++) {
		const surf_point *a = &pts[m->poly[k]];
		const surf_point *b = &pts[m->poly[(k + 1) % n_seg]];

		m->segxy[4 * k] = a->x;
		m->segxy[4 * k + 1] = a->y;
		m->segxy[4 * k + 2] = b->x;
		m->segxy[4 * k + 3] = b->y;
	}
}

/*
 * Prepares the boundary: maps its vertices (deleted ones dropped,
 * duplicates to the point kept), checks it is a simple polygon, orients it
 * counter-clockwise, marks the points outside it (PF_OUTSIDE), and inserts
 * the points lying on a segment into the polygon. The grid is set up over
 * m->used[0..n) (all candidate points). Returns 0 or SURF_E_BOUNDARY,
 * -ENOMEM. *n_outside counts the points left out.
 */
static int boundary_prepare(surf_mclain *m, const surf_point *pts,
			    size_t n_pts, const surf_mclain_opts *opts,
			    size_t n, size_t *n_outside)
{
	size_t k = 0, n_seg, n_on = 0, low = 0;
	double pl[2], pp[2], pn[2];
	int ret;

	for (size_t i = 0; i < opts->n_boundary; i++) {
		uint32_t b = opts->boundary[i];

		if (m->flag[b] == PF_DELETED)
			continue;
		if (m->flag[b] == PF_DUP)
			b = m->dup_of[b];
		if (k > 0 && m->poly[k - 1] == b)
			continue;
		if (k >= n_pts) /* more vertices than points: one repeats */
			return SURF_E_BOUNDARY;
		m->poly[k++] = b;
	}
	while (k > 1 && m->poly[k - 1] == m->poly[0])
		k--;
	if (k < 3)
		return SURF_E_BOUNDARY;
	/* a vertex twice: not simple (status[] serves as the mark table) */
	memset(m->status, 0, n_pts);
	for (size_t i = 0; i < k; i++) {
		if (m->status[m->poly[i]])
			return SURF_E_BOUNDARY;
		m->status[m->poly[i]] = 1;
	}
	n_seg = k;

	/* counter-clockwise: the turn at the lowest (then leftmost) vertex */
	for (size_t i = 1; i < k; i++) {
		const surf_point *a = &pts[m->poly[i]], *b = &pts[m->poly[low]];

		if (a->y < b->y || (a->y == b->y && a->x < b->x))
			low = i;
	}
	pl[0] = pts[m->poly[(low + k - 1) % k]].x;
	pl[1] = pts[m->poly[(low + k - 1) % k]].y;
	pp[0] = pts[m->poly[low]].x;
	pp[1] = pts[m->poly[low]].y;
	pn[0] = pts[m->poly[(low + 1) % k]].x;
	pn[1] = pts[m->poly[(low + 1) % k]].y;

	grid_setup(m, pts, n);
	seg_coords(m, pts, n_seg);
	ret = seg_grid_build(m, n_seg);
	if (ret)
		return ret;
	memset(m->seg_stamp, 0, n_seg * sizeof(*m->seg_stamp));
	m->stamp = 0;
	ret = poly_simple(m, n_seg);
	if (ret)
		return ret;
	if (surf_orient2d(pl, pp, pn) < 0.0) {
		for (size_t i = 0; i < k / 2; i++) {
			uint32_t t = m->poly[i];

			m->poly[i] = m->poly[k - 1 - i];
			m->poly[k - 1 - i] = t;
		}
		seg_coords(m, pts, n_seg);
		ret = seg_grid_build(m, n_seg);
		if (ret)
			return ret;
	}

	/* classify the other points (the polygon's are marked in status[]) */
	*n_outside = 0;
	for (size_t j = 0; j < n; j++) {
		uint32_t q = m->used[j], sg = 0;
		double p[2] = { pts[q].x, pts[q].y };
		int where;

		if (m->status[q])
			continue;
		where = poly_locate(m, n_seg, p, &sg);
		if (where == 0) {
			m->flag[q] = PF_OUTSIDE;
			(*n_outside)++;
		} else if (where == 2) {
			const double *s = m->segxy + 4 * (size_t)sg;
			double dx = s[2] - s[0], dy = s[3] - s[1];

			m->onseg[n_on].seg = sg;
			m->onseg[n_on].pt = q;
			m->onseg[n_on].t = fabs(dx) >= fabs(dy) ?
						   (dx > 0 ? p[0] : -p[0]) :
						   (dy > 0 ? p[1] : -p[1]);
			n_on++;
		}
	}
	/* insert the points found on segments, in order along each */
	if (n_on) {
		size_t o = 0, w = 0;

		qsort(m->onseg, n_on, sizeof(*m->onseg), cmp_onseg);
		for (size_t i = 0; i < k; i++) {
			m->poly2[w++] = m->poly[i];
			while (o < n_on && m->onseg[o].seg == i)
				m->poly2[w++] = m->onseg[o++].pt;
		}
		memcpy(m->poly, m->poly2, w * sizeof(*m->poly));
		k = w;
	}
	m->n_poly = k;
	return 0;
}

/* ------------------------------------------------------------ the fan */

/* a before b: b is further counter-clockwise around u than a. */
static inline int fan_before(const surf_mclain *m, const double *pu,
			     uint32_t a, uint32_t b)
{
	return surf_orient2d(pu, m->xy + 2 * (size_t)a,
			     m->xy + 2 * (size_t)b) > 0.0;
}

static void fan_sift(const surf_mclain *m, const double *pu, uint32_t *t,
		     size_t root, size_t n)
{
	for (;;) {
		size_t c = 2 * root + 1;
		uint32_t tmp;

		if (c >= n)
			return;
		if (c + 1 < n && fan_before(m, pu, t[c], t[c + 1]))
			c++;
		if (!fan_before(m, pu, t[root], t[c]))
			return;
		tmp = t[root];
		t[root] = t[c];
		t[c] = tmp;
		root = c;
	}
}

/* Sorts the cocircular points by increasing angle at u from u->v. */
static void fan_sort(const surf_mclain *m, const double *pu, uint32_t *t,
		     size_t n)
{
	if (n <= 8) {
		for (size_t i = 1; i < n; i++) {
			uint32_t x = t[i];
			size_t j = i;

			while (j > 0 && fan_before(m, pu, x, t[j - 1])) {
				t[j] = t[j - 1];
				j--;
			}
			t[j] = x;
		}
		return;
	}
	for (size_t i = n / 2; i-- > 0;)
		fan_sift(m, pu, t, i, n);
	for (size_t end = n - 1; end > 0; end--) {
		uint32_t tmp = t[0];

		t[0] = t[end];
		t[end] = tmp;
		fan_sift(m, pu, t, 0, end);
	}
}

/*
 * Writes triangle (a, b, c) (counter-clockwise) and updates the line list.
 * slot_ab: the table slot of the open line a->b when the caller has it
 * (the line the triangle was found for), else SIZE_MAX.
 */
static int emit_triangle(surf_mclain *m, uint32_t a, uint32_t b, uint32_t c,
			 size_t slot_ab)
{
	int fresh = m->status[c] == ST_NOT_CONN;
	int ret;

	if (m->n_tris >= m->bound)
		return ERR_INTERNAL;
	if (m->n_tris >= m->cap)
		return SURF_E_CAPACITY;
	m->tris[m->n_tris].v[0] = a;
	m->tris[m->n_tris].v[1] = b;
	m->tris[m->n_tris].v[2] = c;
	m->n_tris++;

	if (slot_ab != SIZE_MAX) {
		line_delete(m, slot_ab);
		ret = 0;
	} else {
		ret = line_toggle(m, a, b, 0);
	}
	if (!ret)
		ret = line_toggle(m, b, c, fresh);
	if (!ret)
		ret = line_toggle(m, c, a, fresh);
	if (m->status[c] == ST_NOT_CONN)
		m->status[c] = ST_CONN;
	return ret;
}

/* ------------------------------------------------------------ the driver */

/*
 * Seed helpers. P1: the least float distance to (cx, cy), ties to the
 * lowest index; P2: the exactly nearest to P1, ties to the lowest index.
 * Both walk the grid in square rings around the cell of the target and
 * stop when every point outside the rings is surely further than the best
 * (the cells outside ring R begin R - 1 cells away even if rounding put a
 * point one cell off; 1e-9 covers the rounding of the float distances).
 * Without a 2-D grid: every point, in index order. SURF_NONE: none.
 */
static ALWAYS_INLINE void seed_try(surf_mclain *m, const double *c, int exact,
				   uint32_t skip, uint32_t k, uint32_t *best,
				   double *bd)
{
	double dx = m->xy[2 * (size_t)k] - c[0];
	double dy = m->xy[2 * (size_t)k + 1] - c[1];
	double d = dx * dx + dy * dy;

	if (!exact) {
		if (d < *bd || (d == *bd && k < *best)) {
			*bd = d;
			*best = k;
		}
		return;
	}
	/* the float distance (relative error < 4 u, coordinates bounded so
	 * nothing overflows) settles every point clearly further than the
	 * best so far; the rest go to the exact comparison */
	if (k == skip || d > *bd * (1.0 + 0x1p-40) + 0x1p-1000)
		return;
	if (*best == SURF_NONE) {
		*best = k;
		*bd = d;
		return;
	}
	{
		int cmp = surf_cmp_dist(c, m->xy + 2 * (size_t)k,
					m->xy + 2 * (size_t)*best);

		if (cmp < 0 || (cmp == 0 && k < *best)) {
			*best = k;
			*bd = d;
		}
	}
}

static ALWAYS_INLINE void seed_cell(surf_mclain *m, const double *c,
				    int exact, uint32_t skip, int i, int j,
				    uint32_t *best, double *bd)
{
	size_t cell;

	if (i < 0 || j < 0 || i >= m->gx || j >= m->gy)
		return;
	cell = cell_index(m, i, j);
	for (uint32_t k = m->cstart[cell]; k < m->cstart[cell + 1]; k++)
		seed_try(m, c, exact, skip, k, best, bd);
}

static uint32_t seed_nearest(surf_mclain *m, size_t n, const double *c,
			     int exact, uint32_t skip)
{
	uint32_t best = SURF_NONE;
	double bd = INFINITY, step;
	int ci, cj;

	if (!m->cell_tests) {
		for (uint32_t k = 0; k < n; k++)
			seed_try(m, c, exact, skip, k, &best, &bd);
		return best;
	}
	step = dmin(m->cw, m->ch);
	ci = cell_x(m, c[0]);
	cj = cell_y(m, c[1]);
	for (int R = 0;; R++) {
		double e = (R - 2) * step;

		/* ring R: its bottom and top rows, then its two columns */
		for (int i = ci - R; i <= ci + R; i++) {
			seed_cell(m, c, exact, skip, i, cj - R, &best, &bd);
			if (R > 0)
				seed_cell(m, c, exact, skip, i, cj + R, &best,
					  &bd);
		}
		for (int j = cj - R + 1; j <= cj + R - 1; j++) {
			seed_cell(m, c, exact, skip, ci - R, j, &best, &bd);
			seed_cell(m, c, exact, skip, ci + R, j, &best, &bd);
		}
		if (ci - R <= 0 && cj - R <= 0 && ci + R >= m->gx - 1 &&
		    cj + R >= m->gy - 1)
			break;
		if (best != SURF_NONE && R >= 2 && e * e > bd * (1.0 + 1e-9))
			break;
	}
	return best;
}

/*
 * The first line (Appendix A.1): P1 the point nearest the centre of the
 * region, P2 its nearest neighbour (decided exactly, so P1-P2 is a
 * Delaunay edge); both directions are listed.
 */
static int seed_lines(surf_mclain *m, size_t n, uint64_t *next)
{
	double c[2] = { 0.5 * (m->x0 + m->x1), 0.5 * (m->y0 + m->y1) };
	uint32_t p1, p2;
	int ret;

	p1 = seed_nearest(m, n, c, 0, SURF_NONE);
	p2 = seed_nearest(m, n, m->xy + 2 * (size_t)p1, 1, p1);
	m->status[p1] = ST_CONN;
	m->status[p2] = ST_CONN;
	ret = line_append(m, line_key(p2, p1));
	if (!ret)
		ret = line_append(m, line_key(p1, p2));
	*next = line_key(p1, p2);
	return ret;
}

static int triangulate(surf_mclain *m, size_t n)
{
	uint64_t next;
	int ret = 0;

	if (m->constrained) {
		/* The line list starts with the boundary, inside to the left. */
		for (size_t i = 0; i < m->n_poly && !ret; i++)
			ret = line_append(m, line_key(m->poly[i],
						      m->poly[(i + 1) % m->n_poly]));
		next = LINE_EMPTY;
	} else {
		ret = seed_lines(m, n, &next);
	}
	while (!ret) {
		uint32_t u, v, prev;
		size_t nt, slot = SIZE_MAX;

		/* temp_line: the line the last triangle left open, else List_Pop */
		if (next != LINE_EMPTY)
			slot = line_find(m, next);
		if (slot == SIZE_MAX)
			next = line_pop(m, &slot);
		if (next == LINE_EMPTY)
			break;
		u = (uint32_t)(next >> 32);
		v = (uint32_t)next;
		nt = find_points(m, u, v);
		if (nt == 0) {
			/* No point: u->v is a Boundary line. */
			line_delete(m, slot);
			m->bound_lines++;
			next = LINE_EMPTY;
			continue;
		}
		if (nt > 1)
			fan_sort(m, m->xy + 2 * (size_t)u, m->ties, nt);
		m->last_append = LINE_EMPTY;
		prev = v;
		for (size_t i = 0; i < nt && !ret; i++) {
			/* constrained: a fan triangle must be clear too (the first
			 * was checked by the search) */
			if (i > 0 && m->constrained &&
			    !tri_clear(m, m->xy + 2 * (size_t)u,
				       m->xy + 2 * (size_t)prev,
				       m->xy + 2 * (size_t)m->ties[i]))
				break;
			/* the table is untouched since slot was found */
			ret = emit_triangle(m, u, prev, m->ties[i],
					    i == 0 ? slot : SIZE_MAX);
			prev = m->ties[i];
		}
		next = m->last_append;
	}
	return ret;
}

/* -------------------------------------------------------------- public */

size_t surf_mclain_bound(size_t n_pts)
{
	return n_pts < 3 ? 0 : 2 * n_pts - 5;
}

void surf_mclain_free(surf_mclain *m)
{
	if (!m)
		return;
	free(m->flag);
	free(m->dup_of);
	free(m->cellof);
	free(m->used);
	free(m->orig);
	free(m->xy);
	free(m->status);
	free(m->ties);
	free(m->cstart);
	free(m->colidx);
	free(m->rowidx);
	free(m->queue);
	free(m->table);
	free(m->out);
	free(m->poly);
	free(m->poly2);
	free(m->inv);
	free(m->segxy);
	free(m->seg_start);
	free(m->seg_ids);
	free(m->seg_stamp);
	free(m->onseg);
	free(m);
}

/*
 * The workspace arrays. Large ones are aligned to 2 MiB and offered to
 * the kernel as transparent huge pages: the growing front touches them
 * all over (the line table by point index, the points by tile), so fewer
 * TLB misses (2 to 4 % faster at 1e6 points). free() releases both kinds.
 */
static void *ws_alloc(size_t size)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
	size_t huge = (size_t)2 << 20;

	if (size >= 2 * huge) {
		size_t r = (size + huge - 1) & ~(huge - 1);
		void *p = aligned_alloc(huge, r);

		if (p)
			(void)madvise(p, r, MADV_HUGEPAGE); /* a hint only */
		return p;
	}
#endif
	return malloc(size);
}

int surf_mclain_new(size_t max_pts, surf_mclain **out)
{
	surf_mclain *m;
	size_t n;

	if (!out)
		return -EINVAL;
	*out = NULL;
	if (max_pts >= (size_t)1 << 30)
		return -EINVAL;
	n = max_pts < 3 ? 3 : max_pts;
	m = calloc(1, sizeof(*m));
	if (!m)
		return -ENOMEM;
	m->max_pts = max_pts;
	/* open lines <= edges < 3 n; appends <= 2 per triangle + 2 */
	m->open_cap = 3 * n + 8;
	m->tmask = surf_pow2(4 * n + 16) - 1;
	m->q_cap = 4 * n + 16;
	m->flag = ws_alloc(n * sizeof(*m->flag));
	m->dup_of = ws_alloc(n * sizeof(*m->dup_of));
	m->cellof = ws_alloc(n * sizeof(*m->cellof));
	m->used = ws_alloc(n * sizeof(*m->used));
	m->orig = ws_alloc(n * sizeof(*m->orig));
	m->xy = ws_alloc((2 * n + 2) * sizeof(*m->xy)); /* + a pad point */
	m->status = ws_alloc(n * sizeof(*m->status));
	m->ties = ws_alloc(n * sizeof(*m->ties));
	m->cells_cap = 2 * n + 256;
	m->cstart = ws_alloc(m->cells_cap * sizeof(*m->cstart));
	/* gx, gy <= max(1, n / 3) cells */
	m->colidx = ws_alloc(n * sizeof(*m->colidx));
	m->rowidx = ws_alloc(n * sizeof(*m->rowidx));
	m->queue = ws_alloc(m->q_cap * sizeof(*m->queue));
	m->table = ws_alloc((m->tmask + 1) * sizeof(*m->table));
	m->ovf_base = 2 * n;
	m->out = ws_alloc(m->ovf_base * sizeof(*m->out));
	m->poly = ws_alloc((n + 1) * sizeof(*m->poly));
	m->poly2 = ws_alloc((n + 1) * sizeof(*m->poly2));
	m->inv = ws_alloc(n * sizeof(*m->inv));
	m->segxy = ws_alloc(4 * (n + 1) * sizeof(*m->segxy));
	m->seg_start = ws_alloc(m->cells_cap * sizeof(*m->seg_start));
	m->seg_stamp = ws_alloc((n + 1) * sizeof(*m->seg_stamp));
	m->onseg = ws_alloc(n * sizeof(*m->onseg));
	if (!m->flag || !m->dup_of || !m->cellof || !m->used || !m->orig ||
	    !m->xy || !m->status || !m->ties || !m->cstart || !m->colidx ||
	    !m->rowidx || !m->queue || !m->out ||
	    !m->table || !m->poly || !m->poly2 || !m->inv || !m->segxy ||
	    !m->seg_start || !m->seg_stamp || !m->onseg) {
		surf_mclain_free(m);
		return -ENOMEM;
	}
	for (size_t i = 0; i <= m->tmask; i++)
		m->table[i] = LINE_EMPTY;
	memset(m->out, 0xff, m->ovf_base * sizeof(*m->out));
	*out = m;
	return 0;
}

/* Empties the line list (after a run that stopped early). */
static void lines_clear(surf_mclain *m)
{
	for (size_t i = 0; i < m->q_tail; i++) {
		size_t s = line_find(m, m->queue[i]);

		if (s != SIZE_MAX)
			line_delete(m, s);
	}
	m->q_head = m->q_tail = 0;
	m->n_open = 0;
}

/* Nonzero when every used point lies on one line. */
static int all_collinear(const surf_point *pts, const uint32_t *used, size_t n)
{
	double a[2] = { pts[used[0]].x, pts[used[0]].y };
	double b[2] = { pts[used[1]].x, pts[used[1]].y };

	for (size_t k = 2; k < n; k++) {
		double c[2] = { pts[used[k]].x, pts[used[k]].y };

		if (surf_orient2d(a, b, c) != 0.0)
			return 0;
	}
	return 1;
}

int surf_mclain_run(surf_mclain *m, const surf_point *pts, size_t n_pts,
		    const surf_mclain_opts *opts, surf_tri *tris, size_t cap,
		    size_t *n_tris, surf_mclain_report *report)
{
	static const surf_mclain_opts no_opts;
	surf_mclain_report rep;
	size_t n = 0, n_dups, dsize;
	int ret;

	if (!m || !n_tris || (n_pts && !pts) || (cap && !tris))
		return -EINVAL;
	*n_tris = 0;
	memset(&rep, 0, sizeof(rep));
	if (report)
		*report = rep;
	if (!opts)
		opts = &no_opts;
	if (n_pts > m->max_pts || (opts->n_deleted && !opts->deleted) ||
	    (opts->n_boundary && !opts->boundary))
		return -EINVAL;

	for (size_t i = 0; i < opts->n_boundary; i++)
		if (opts->boundary[i] >= n_pts)
			return SURF_E_INDEX;
	memset(m->flag, PF_USE, n_pts);
	for (size_t i = 0; i < opts->n_deleted; i++) {
		if (opts->deleted[i] >= n_pts)
			return SURF_E_INDEX;
		m->flag[opts->deleted[i]] = PF_DELETED;
	}
	for (size_t i = 0; i < n_pts; i++) {
		if (m->flag[i] != PF_USE)
			continue;
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y))
			return SURF_E_NONFINITE;
		/* beyond this the in-circle products could overflow */
		if (fabs(pts[i].x) > SURF_MCLAIN_MAX_COORD ||
		    fabs(pts[i].y) > SURF_MCLAIN_MAX_COORD)
			return -ERANGE;
		m->used[n++] = (uint32_t)i; /* duplicates are taken out below */
	}

	/* the (empty) line table doubles as the dedup table: 2 (tmask + 1)
	 * uint32 slots >= 2 n */
	dsize = surf_pow2(2 * (n_pts ? n_pts : 1));
	n_dups = surf_dedup(pts, n_pts, m->flag, (uint32_t *)m->table,
			    dsize - 1, m->dup_of);
	/* LINE_EMPTY is all ones */
	memset(m->table, 0xff, (dsize + 1) / 2 * sizeof(*m->table));
	if (n_dups) {
		for (size_t i = 0; i < n_pts; i++) {
			if (m->dup_of[i] == SURF_NONE)
				continue;
			if (!rep.n_duplicates) {
				rep.first_duplicate = (uint32_t)i;
				rep.first_duplicate_of = m->dup_of[i];
			}
			rep.n_duplicates++;
			m->flag[i] = PF_DUP;
		}
		if (report)
			*report = rep;
		if (opts->strict)
			return SURF_E_DUPLICATE;
	}

	if (n_dups) {
		n = 0;
		for (size_t i = 0; i < n_pts; i++)
			if (m->flag[i] == PF_USE)
				m->used[n++] = (uint32_t)i;
	}
	m->constrained = opts->boundary != NULL;
	if (m->constrained) {
		size_t k = 0;

		if (n < 3)
			return SURF_E_TOO_FEW;
		ret = boundary_prepare(m, pts, n_pts, opts, n, &rep.n_outside);
		if (ret)
			return ret;
		for (size_t j = 0; j < n; j++)
			if (m->flag[m->used[j]] == PF_USE)
				m->used[k++] = m->used[j];
		n = k;
	}
	rep.n_used = n;
	if (report)
		*report = rep;
	if (n < 3)
		return SURF_E_TOO_FEW;
	if (!m->constrained) {
		if (all_collinear(pts, m->used, n))
			return SURF_E_COLLINEAR;
		grid_setup(m, pts, n);
	}
	grid_fill(m, pts, n);
	memset(m->status, ST_NOT_CONN, n);
	if (m->constrained) {
		/* the polygon in internal indices, its points Boundary points,
		 * its segments (some now split) indexed again */
		for (uint32_t pos = 0; pos < n; pos++)
			m->inv[m->orig[pos]] = pos;
		for (size_t i = 0; i < m->n_poly; i++) {
			m->poly[i] = m->inv[m->poly[i]];
			m->status[m->poly[i]] = ST_BOUND;
		}
		for (size_t i = 0; i < m->n_poly; i++) {
			const double *a = m->xy + 2 * (size_t)m->poly[i];
			const double *b =
				m->xy + 2 * (size_t)m->poly[(i + 1) % m->n_poly];

			memcpy(m->segxy + 4 * i, a, 2 * sizeof(double));
			memcpy(m->segxy + 4 * i + 2, b, 2 * sizeof(double));
		}
		ret = seg_grid_build(m, m->n_poly);
		if (ret)
			return ret;
		memset(m->seg_stamp, 0, m->n_poly * sizeof(*m->seg_stamp));
		m->stamp = 0;
		m->last_block = UINT32_MAX;
	}
	m->keyed = HAVE_KEY_SEARCH && fabs(m->x0) <= 0x1p100 &&
		   fabs(m->x1) <= 0x1p100 && fabs(m->y0) <= 0x1p100 &&
		   fabs(m->y1) <= 0x1p100;
	m->tris = tris;
	m->cap = cap;
	m->bound = surf_mclain_bound(n);
	m->n_tris = 0;
	m->bound_lines = 0;
	m->q_head = m->q_tail = 0;
	m->n_open = 0;

	ret = triangulate(m, n);
	if (ret) {
		lines_clear(m);
		m->tris = NULL;
		return ret;
	}
	for (size_t t = 0; t < m->n_tris; t++)
		for (int k = 0; k < 3; k++)
			tris[t].v[k] = m->orig[tris[t].v[k]];
	*n_tris = m->n_tris;
	rep.n_hull = m->constrained ? m->n_poly : m->bound_lines;
	if (report)
		*report = rep;
	m->tris = NULL;
	return 0;
}
