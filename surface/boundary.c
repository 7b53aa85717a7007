/*
 * Boundary generation (thesis 3.5.3) and the boundary from projector labels.
 *
 * The thesis method, step by step:
 *   1-2. the bounding rectangle, divided into rows x cols blocks;
 *   3.   the extreme point of each outermost block, counter-clockwise from
 *        the bottom-left block, searching inwards past empty blocks; at the
 *        corners the point farthest from the centre of the region;
 *   4.   those points joined into the preliminary list;
 *   5.   points outside (or on) a segment inserted recursively, the one
 *        farthest outside first (figures 3.19, 3.20);
 *   3.5.3.3: the angle constraint straightens two segments meeting at less
 *        than 90 degrees.
 * What we add so that the result is always usable without a human edit:
 *   - repair: the walk can produce crossing segments (figures 3.17, 3.22);
 *     each crossing is undone by reversing the run between the two
 *     segments (a 2-opt move, which shortens the polygon, so it ends); if
 *     the walk still gives no valid polygon the convex hull starts instead;
 *   - concavity tracing (beyond the thesis): a segment that passes through
 *     empty space (farther than 0.75 of the local dot spacing from every
 *     point) is replaced by two through the point inside that sees it under
 *     the widest angle, as long as the triangle cut off holds no point and
 *     the polygon stays simple. This follows notches, the waist and the
 *     gaps beside the arms to their bottom, which the block walk cannot see;
 *   - the angle constraint only straightens a reflex vertex (a convex one
 *     would be left outside), never by more than 1.5 spacings of depth and
 *     never with a new segment through empty space, so it smooths the
 *     jagged runs and leaves real concavities alone.
 * Every decision of side and crossing uses the exact predicates.
 *
 * The boundary from labels (beyond the thesis): the outer contour of the
 * labelled lattice's cells, where two label neighbours count as adjacent
 * only if their 3-D distance is at most SURF_LABELS_JUMP_FACTOR (2.5) times
 * the median of the same direction's pairs in the 5 x 5 labels around
 * them. On the fixture scans the body's own pairs (slopes, flanks at
 * grazing incidence, the gluteal cleft) reach 2.35 times that median, the
 * jumps between an arm and the trunk 2.6-4.5, so the contour follows the
 * depth discontinuity into the gap beside the arm. The largest connected
 * piece of cells is the subject; other pieces are left outside and
 * counted (surf_labels_report).
 */
#include "surface/surface.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BND_EMPTY_FACTOR 0.75 /* empty space: farther than this x spacing */
#define BND_DEPTH_FACTOR 1.5  /* the angle constraint cuts at most this deep */
#define BND_MAX_BLOCKS ((size_t)1 << 24)
/* Squares of coordinate differences must stay finite. */
#define BND_MAX_COORD 1e150

/* ------------------------------------------------------------ geometry */

/*
 * fmin and fmax (a NaN argument gives the other one) inline: libm's are
 * calls, and the crossing checks make hundreds of thousands of them.
 */
static inline double bmin(double a, double b)
{
	return a < b || isnan(b) ? a : b;
}

static inline double bmax(double a, double b)
{
	return a > b || isnan(b) ? a : b;
}

static double orient(const surf_point *p, uint32_t a, uint32_t b, uint32_t c)
{
	double pa[2] = { p[a].x, p[a].y };
	double pb[2] = { p[b].x, p[b].y };
	double pc[2] = { p[c].x, p[c].y };

	return surf_orient2d(pa, pb, pc);
}

static int sgn(double v)
{
	return (v > 0) - (v < 0);
}

/* c lies on the closed segment a-b, given that a, b, c are collinear. */
static int within(const surf_point *p, uint32_t a, uint32_t b, uint32_t c)
{
	return bmin(p[a].x, p[b].x) <= p[c].x && p[c].x <= bmax(p[a].x, p[b].x) &&
	       bmin(p[a].y, p[b].y) <= p[c].y && p[c].y <= bmax(p[a].y, p[b].y);
}

/* The closed segments a-b and c-d have a point in common. */
static int seg_meet(const surf_point *p, uint32_t a, uint32_t b, uint32_t c,
		    uint32_t d)
{
	int o1 = sgn(orient(p, a, b, c)), o2 = sgn(orient(p, a, b, d));
	int o3 = sgn(orient(p, c, d, a)), o4 = sgn(orient(p, c, d, b));

	if (o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0) {
		if (o1 || o2 || o3 || o4)
			return 1;
	}
	if (o1 == 0 && within(p, a, b, c))
		return 1;
	if (o2 == 0 && within(p, a, b, d))
		return 1;
	if (o3 == 0 && within(p, c, d, a))
		return 1;
	if (o4 == 0 && within(p, c, d, b))
		return 1;
	return 0;
}

/* Segments s-a and s-b share the end s; do they overlap beyond it? */
static int seg_overlap(const surf_point *p, uint32_t s, uint32_t a, uint32_t b)
{
	double dx1, dy1, dx2, dy2;

	if (orient(p, s, a, b) != 0)
		return 0;
	dx1 = p[a].x - p[s].x;
	dy1 = p[a].y - p[s].y;
	dx2 = p[b].x - p[s].x;
	dy2 = p[b].y - p[s].y;
	return dx1 * dx2 + dy1 * dy2 > 0;
}

static double dist2(const surf_point *p, uint32_t a, uint32_t b)
{
	double dx = p[a].x - p[b].x, dy = p[a].y - p[b].y;

	return dx * dx + dy * dy;
}

/* --------------------------------------------------- polygon checking */

/* The bounding box of segment (a, b): x0, x1, y0, y1. */
static void seg_box(const surf_point *p, uint32_t a, uint32_t b, double box[4])
{
	box[0] = bmin(p[a].x, p[b].x);
	box[1] = bmax(p[a].x, p[b].x);
	box[2] = bmin(p[a].y, p[b].y);
	box[3] = bmax(p[a].y, p[b].y);
}

/* Are the boxes of two segments apart (find_crossing's first test)? */
static int boxes_apart(const double *A, const double *B)
{
	return B[1] < A[0] || B[0] > A[1] || B[3] < A[2] || B[2] > A[3];
}

/*
 * Do segments i < j of seq (boxes not apart, no repeated vertex between
 * them) cross? Neighbours in the sequence share their vertex, so for them
 * it is whether they overlap beyond it.
 */
static int pair_meets(const surf_point *p, const uint32_t *seq, size_t h,
		      size_t i, size_t j)
{
	const uint32_t a = seq[i], b = seq[(i + 1) % h];
	const uint32_t c = seq[j], d = seq[(j + 1) % h];

	if (j == i + 1)
		return seg_overlap(p, b, a, d) || (h == 3 && seg_overlap(p, a, b, d));
	if (i == 0 && j == h - 1)
		return seg_overlap(p, a, b, c);
	return seg_meet(p, a, b, c, d);
}

static int cmp_u32(const void *x, const void *y)
{
	const uint32_t a = *(const uint32_t *)x, b = *(const uint32_t *)y;

	return (a > b) - (a < b);
}

/*
 * Is seq surely simple? 1 when no vertex repeats and no two segments
 * cross, found through a uniform grid of about h cells (two segments whose
 * boxes overlap share a cell); 0 when something crosses or this could not
 * tell (no memory, coordinates not finite, segments far longer than the
 * cells): then the ordered scan decides.
 */
static int surely_simple(const surf_point *p, const uint32_t *seq, size_t h,
			 const double *box)
{
	const size_t cap = 16 * h;
	uint32_t *sorted = malloc(h * sizeof(*sorted));
	size_t *start = NULL, i, k, n_ent = 0, nx, ny;
	uint32_t *ent = NULL;
	double x0 = box[0], x1 = box[1], y0 = box[2], y1 = box[3], cs;
	int ok = 0;

	if (!sorted)
		return 0;
	memcpy(sorted, seq, h * sizeof(*sorted));
	qsort(sorted, h, sizeof(*sorted), cmp_u32);
	for (i = 1; i < h; i++)
		if (sorted[i] == sorted[i - 1])
			goto out;
	for (i = 0; i < h; i++) {
		const double *B = box + 4 * i;

		if (!isfinite(B[0]) || !isfinite(B[1]) || !isfinite(B[2]) || !isfinite(B[3]))
			goto out;
		x0 = bmin(x0, B[0]);
		x1 = bmax(x1, B[1]);
		y0 = bmin(y0, B[2]);
		y1 = bmax(y1, B[3]);
	}
	cs = sqrt((x1 - x0) * (y1 - y0) / (double)h);
	if (!(cs > 0))
		cs = bmax(x1 - x0, y1 - y0) / (double)h;
	if (!(cs > 0) || !isfinite(cs))
		goto out;
	nx = (size_t)bmin((x1 - x0) / cs, 4.0 * (double)h) + 1;
	ny = (size_t)bmin((y1 - y0) / cs, 4.0 * (double)h) + 1;
	start = calloc(nx * ny + 1, sizeof(*start));
	ent = malloc(cap * sizeof(*ent));
	if (!start || !ent)
		goto out;
#define CELL_RANGE(B, ax, bx, ay, by)                                                     \
	do {                                                                              \
		ax = (size_t)bmin(bmax(((B)[0] - x0) / cs, 0), (double)(nx - 1));         \
		bx = (size_t)bmin(bmax(((B)[1] - x0) / cs, 0), (double)(nx - 1));         \
		ay = (size_t)bmin(bmax(((B)[2] - y0) / cs, 0), (double)(ny - 1));         \
		by = (size_t)bmin(bmax(((B)[3] - y0) / cs, 0), (double)(ny - 1));         \
	} while (0)
	/* the entries per cell counted, then placed (cell by cell, segments in order) */
	for (i = 0; i < h; i++) {
		size_t ax, bx, ay, by, cx, cy;

		CELL_RANGE(box + 4 * i, ax, bx, ay, by);
		if ((bx - ax + 1) * (by - ay + 1) > cap - n_ent)
			goto out;
		n_ent += (bx - ax + 1) * (by - ay + 1);
		for (cy = ay; cy <= by; cy++)
			for (cx = ax; cx <= bx; cx++)
				start[cy * nx + cx + 1]++;
	}
	for (k = 0; k < nx * ny; k++)
		start[k + 1] += start[k];
	for (i = 0; i < h; i++) {
		size_t ax, bx, ay, by, cx, cy;

		CELL_RANGE(box + 4 * i, ax, bx, ay, by);
		for (cy = ay; cy <= by; cy++)
			for (cx = ax; cx <= bx; cx++)
				ent[start[cy * nx + cx]++] = (uint32_t)i;
	}
#undef CELL_RANGE
	/* start[k] is now the end of cell k; cell k begins at start[k - 1] */
	for (k = 0; k < nx * ny; k++) {
		const size_t e0 = k ? start[k - 1] : 0, e1 = start[k];
		size_t s, t;

		for (s = e0; s < e1; s++)
			for (t = s + 1; t < e1; t++) {
				const size_t a = ent[s], b = ent[t];

				if (!boxes_apart(box + 4 * a, box + 4 * b) &&
				    pair_meets(p, seq, h, a, b))
					goto out;
			}
	}
	ok = 1;
out:
	free(sorted);
	free(start);
	free(ent);
	return ok;
}

/*
 * Position of the first crossing in seq (0 if simple); *i < *j name the
 * segments, or the two positions of a repeated vertex (*rep = 1). A
 * polygon the grid shows simple needs no more; otherwise the pairs are
 * tried in order (i, then j), each first by its bounding boxes.
 */
static int find_crossing(const surf_point *p, const uint32_t *seq, size_t h,
			 size_t *ci, size_t *cj, int *rep)
{
	double *box = h > 3 ? malloc(4 * h * sizeof(*box)) : NULL;
	size_t i, j;
	int found = 0;

	*rep = 0;
	if (box) {
		for (i = 0; i < h; i++)
			seg_box(p, seq[i], seq[(i + 1) % h], box + 4 * i);
		if (surely_simple(p, seq, h, box)) {
			free(box);
			return 0;
		}
	}
	for (i = 0; i < h && !found; i++) {
		double own[4];
		const double *A = box ? box + 4 * i : own;

		if (!box)
			seg_box(p, seq[i], seq[(i + 1) % h], own);
		for (j = i + 1; j < h; j++) {
			double tmp[4];
			const double *B = box ? box + 4 * j : tmp;

			if (seq[j] == seq[i]) {
				*rep = 1;
				found = 1;
				break;
			}
			if (!box)
				seg_box(p, seq[j], seq[(j + 1) % h], tmp);
			if (!boxes_apart(A, B) && pair_meets(p, seq, h, i, j)) {
				found = 1;
				break;
			}
		}
		if (found) {
			*ci = i;
			*cj = j;
		}
	}
	free(box);
	return found;
}

/* Orientation of a simple polygon: the sign at its lowest-leftmost vertex. */
static int poly_orientation(const surf_point *p, const uint32_t *seq, size_t h)
{
	size_t i, m = 0;

	for (i = 1; i < h; i++)
		if (p[seq[i]].x < p[seq[m]].x ||
		    (p[seq[i]].x == p[seq[m]].x && p[seq[i]].y < p[seq[m]].y))
			m = i;
	return sgn(orient(p, seq[(m + h - 1) % h], seq[m], seq[(m + 1) % h]));
}

static void reverse(uint32_t *seq, size_t i, size_t j)
{
	while (i < j) {
		uint32_t t = seq[i];

		seq[i++] = seq[j];
		seq[j--] = t;
	}
}

/*
 * -1 outside, 0 on the boundary, 1 inside (crossing number, exact), over
 * the edges `list` of the polygon seq (all edges if list is NULL): every
 * edge that spans the height of q must be in the list.
 */
static int classify_edges(const surf_point *p, const uint32_t *seq, size_t h,
			  const uint32_t *list, size_t n_list, uint32_t q)
{
	int in = 0;
	size_t k;

	for (k = 0; k < n_list; k++) {
		size_t i = list ? list[k] : k;
		uint32_t a = seq[i], b = seq[(i + 1) % h];
		int up;

		if ((p[a].y > p[q].y) == (p[b].y > p[q].y)) {
			if (p[a].y == p[q].y && p[b].y == p[q].y &&
			    bmin(p[a].x, p[b].x) <= p[q].x &&
			    p[q].x <= bmax(p[a].x, p[b].x))
				return 0;
			if ((p[a].x == p[q].x && p[a].y == p[q].y) ||
			    (p[b].x == p[q].x && p[b].y == p[q].y))
				return 0;
			continue;
		}
		up = p[b].y > p[a].y;
		{
			double o = orient(p, a, b, q);

			if (o == 0)
				return 0;
			if (up ? o > 0 : o < 0)
				in = !in;
		}
	}
	return in ? 1 : -1;
}

static int classify(const surf_point *p, const uint32_t *seq, size_t h,
		    uint32_t q)
{
	return classify_edges(p, seq, h, NULL, h, q);
}

/* Horizontal slabs of the polygon's edges, for classifying many points. */
typedef struct bnd_slabs {
	double y0, y1, dy;
	size_t ns;
	size_t *start; /* ns + 1 */
	uint32_t *edge;
} bnd_slabs;

static size_t slab_of(const bnd_slabs *sl, double y)
{
	double s = floor((y - sl->y0) / sl->dy);

	return (size_t)bmax(0, bmin(s, (double)sl->ns - 1));
}

static int slabs_build(bnd_slabs *sl, const surf_point *p, const uint32_t *seq,
		       size_t h)
{
	size_t k, total = 0, *fill;

	memset(sl, 0, sizeof(*sl));
	sl->y0 = INFINITY;
	sl->y1 = -INFINITY;
	for (k = 0; k < h; k++) {
		sl->y0 = bmin(sl->y0, p[seq[k]].y);
		sl->y1 = bmax(sl->y1, p[seq[k]].y);
	}
	sl->ns = h;
	sl->dy = (sl->y1 - sl->y0) / (double)sl->ns;
	if (!(sl->dy > 0))
		sl->dy = 1;
	sl->start = calloc(sl->ns + 1, sizeof(*sl->start));
	if (!sl->start)
		return -ENOMEM;
	for (k = 0; k < h; k++) {
		double ya = p[seq[k]].y, yb = p[seq[(k + 1) % h]].y;
		size_t s0 = slab_of(sl, bmin(ya, yb)), s1 = slab_of(sl, bmax(ya, yb));

		total += s1 - s0 + 1;
	}
	for (k = 0; k < h; k++) {
		double ya = p[seq[k]].y, yb = p[seq[(k + 1) % h]].y;
		size_t s0 = slab_of(sl, bmin(ya, yb)), s1 = slab_of(sl, bmax(ya, yb)), s;

		for (s = s0; s <= s1; s++)
			sl->start[s + 1]++;
	}
	for (k = 0; k < sl->ns; k++)
		sl->start[k + 1] += sl->start[k];
	sl->edge = malloc((total ? total : 1) * sizeof(*sl->edge));
	fill = malloc(sl->ns * sizeof(*fill));
	if (!sl->edge || !fill) {
		free(fill);
		return -ENOMEM;
	}
	memcpy(fill, sl->start, sl->ns * sizeof(*fill));
	for (k = 0; k < h; k++) {
		double ya = p[seq[k]].y, yb = p[seq[(k + 1) % h]].y;
		size_t s0 = slab_of(sl, bmin(ya, yb)), s1 = slab_of(sl, bmax(ya, yb)), s;

		for (s = s0; s <= s1; s++)
			sl->edge[fill[s]++] = (uint32_t)k;
	}
	free(fill);
	return 0;
}

static void slabs_free(bnd_slabs *sl)
{
	free(sl->start);
	free(sl->edge);
}

static int slabs_classify(const bnd_slabs *sl, const surf_point *p,
			  const uint32_t *seq, size_t h, uint32_t q)
{
	size_t s;

	if (p[q].y < sl->y0 || p[q].y > sl->y1)
		return -1;
	s = slab_of(sl, p[q].y);
	return classify_edges(p, seq, h, sl->edge + sl->start[s],
			      sl->start[s + 1] - sl->start[s], q);
}

/* ------------------------------------------------------- bucket index */

typedef struct bnd_grid {
	double x0, y0, cell;
	size_t nx, ny;
	size_t *start; /* nx*ny + 1 */
	uint32_t *item;
} bnd_grid;

static int grid_build(bnd_grid *g, const surf_point *p, const uint32_t *act,
		      size_t n_act, double x0, double y0, double x1, double y1)
{
	double w = bmax(x1 - x0, 1e-300), hgt = bmax(y1 - y0, 1e-300);
	size_t i, cells;

	g->cell = sqrt(w * hgt / (double)n_act);
	if (!(g->cell > 0) || !isfinite(g->cell))
		g->cell = bmax(w, hgt);
	g->nx = (size_t)bmin(w / g->cell, 4096.0) + 1;
	g->ny = (size_t)bmin(hgt / g->cell, 4096.0) + 1;
	g->cell = bmax(w / (double)g->nx, hgt / (double)g->ny) * (1 + 1e-9);
	if (!(g->cell > 0))
		g->cell = 1;
	g->x0 = x0;
	g->y0 = y0;
	cells = g->nx * g->ny;
	g->start = calloc(cells + 1, sizeof(*g->start));
	g->item = malloc((n_act ? n_act : 1) * sizeof(*g->item));
	if (!g->start || !g->item)
		return -ENOMEM;
	for (i = 0; i < n_act; i++) {
		size_t cx = (size_t)bmin((p[act[i]].x - x0) / g->cell, (double)(g->nx - 1));
		size_t cy = (size_t)bmin((p[act[i]].y - y0) / g->cell, (double)(g->ny - 1));

		g->start[cy * g->nx + cx + 1]++;
	}
	for (i = 0; i < cells; i++)
		g->start[i + 1] += g->start[i];
	{
		size_t *fill = malloc(cells * sizeof(*fill));

		if (!fill)
			return -ENOMEM;
		memcpy(fill, g->start, cells * sizeof(*fill));
		for (i = 0; i < n_act; i++) {
			size_t cx = (size_t)bmin((p[act[i]].x - x0) / g->cell, (double)(g->nx - 1));
			size_t cy = (size_t)bmin((p[act[i]].y - y0) / g->cell, (double)(g->ny - 1));

			g->item[fill[cy * g->nx + cx]++] = act[i];
		}
		free(fill);
	}
	return 0;
}

static void grid_free(bnd_grid *g)
{
	free(g->start);
	free(g->item);
}

/* Cell range covering [x0,x1] x [y0,y1], clamped. */
static void grid_range(const bnd_grid *g, double x0, double y0, double x1,
		       double y1, size_t r[4])
{
	double a = floor((x0 - g->x0) / g->cell), b = floor((x1 - g->x0) / g->cell);
	double c = floor((y0 - g->y0) / g->cell), d = floor((y1 - g->y0) / g->cell);

	r[0] = (size_t)bmax(0, bmin(a, (double)g->nx - 1));
	r[1] = (size_t)bmax(0, bmin(b, (double)g->nx - 1));
	r[2] = (size_t)bmax(0, bmin(c, (double)g->ny - 1));
	r[3] = (size_t)bmax(0, bmin(d, (double)g->ny - 1));
}

/* The nearest point to (x, y) and its squared distance. */
static uint32_t grid_nearest(const bnd_grid *g, const surf_point *p, double x,
			     double y, uint32_t skip, double *d2_out)
{
	long cx = (long)floor((x - g->x0) / g->cell);
	long cy = (long)floor((y - g->y0) / g->cell);
	long nx = (long)g->nx, ny = (long)g->ny, ring, maxr = nx > ny ? nx : ny;
	double best = INFINITY;
	uint32_t bi = UINT32_MAX;

	if (cx < 0)
		cx = 0;
	if (cx >= nx)
		cx = nx - 1;
	if (cy < 0)
		cy = 0;
	if (cy >= ny)
		cy = ny - 1;
	for (ring = 0; ring <= maxr; ring++) {
		long i, j;

		for (j = cy - ring; j <= cy + ring; j++) {
			if (j < 0 || j >= ny)
				continue;
			for (i = cx - ring; i <= cx + ring; i++) {
				size_t k, c;

				if (i < 0 || i >= nx)
					continue;
				if (j != cy - ring && j != cy + ring &&
				    i != cx - ring && i != cx + ring)
					continue;
				c = (size_t)j * g->nx + (size_t)i;
				for (k = g->start[c]; k < g->start[c + 1]; k++) {
					uint32_t q = g->item[k];
					double dx = p[q].x - x, dy = p[q].y - y;
					double d2 = dx * dx + dy * dy;

					if (q != skip && d2 < best) {
						best = d2;
						bi = q;
					}
				}
			}
		}
		/* Every unvisited cell is at least `ring` cells away. */
		if (bi != UINT32_MAX && (double)ring * g->cell >= sqrt(best))
			break;
	}
	*d2_out = best;
	return bi;
}

/* Mean distance of point q to its 3 nearest neighbours (its dot spacing:
 * the same inside the lattice, on its sides and nearly so at corners). */
static double grid_spacing(const bnd_grid *g, const surf_point *p, uint32_t q)
{
	long cx = (long)floor((p[q].x - g->x0) / g->cell);
	long cy = (long)floor((p[q].y - g->y0) / g->cell);
	long nx = (long)g->nx, ny = (long)g->ny, ring, maxr = nx > ny ? nx : ny;
	double best[3] = { INFINITY, INFINITY, INFINITY };
	int k, have = 0;

	if (cx >= nx)
		cx = nx - 1;
	if (cy >= ny)
		cy = ny - 1;
	for (ring = 0; ring <= maxr; ring++) {
		long i, j;

		for (j = cy - ring; j <= cy + ring; j++) {
			if (j < 0 || j >= ny)
				continue;
			for (i = cx - ring; i <= cx + ring; i++) {
				size_t m, c;

				if (i < 0 || i >= nx)
					continue;
				if (j != cy - ring && j != cy + ring &&
				    i != cx - ring && i != cx + ring)
					continue;
				c = (size_t)j * g->nx + (size_t)i;
				for (m = g->start[c]; m < g->start[c + 1]; m++) {
					double d2 = dist2(p, q, g->item[m]);

					if (g->item[m] == q || d2 >= best[2])
						continue;
					for (k = 2; k > 0 && best[k - 1] > d2; k--)
						best[k] = best[k - 1];
					best[k] = d2;
					if (have < 3)
						have++;
				}
			}
		}
		if (have == 3 && (double)(ring) * g->cell >= sqrt(best[2]))
			break;
	}
	if (have == 0)
		return 0;
	{
		double s = 0;

		for (k = 0; k < have; k++)
			s += sqrt(best[k]);
		return s / have;
	}
}

/* ------------------------------------------------------ the workspace */

typedef struct bnd_ctx {
	const surf_point *p;
	size_t n;
	unsigned char *active;  /* takes part (not deleted, not a duplicate) */
	unsigned char *vertex;  /* is a vertex of the current polygon */
	uint32_t *act;          /* the active points */
	size_t n_act;
	double *spacing;        /* per point (active only) */
	double s_med;
	bnd_grid g;
	uint32_t *seq;          /* the polygon, capacity n_act + 1 */
	size_t h;
	int thesis_only;
	double cos_limit;       /* cos of the angle threshold */
	surf_boundary_report *rep;
} bnd_ctx;

static int seq_insert(bnd_ctx *c, size_t pos, uint32_t q)
{
	if (c->h >= c->n_act)
		return SURF_E_CAPACITY;
	memmove(c->seq + pos + 1, c->seq + pos, (c->h - pos) * sizeof(*c->seq));
	c->seq[pos] = q;
	c->h++;
	c->vertex[q] = 1;
	return 0;
}

static void seq_remove(bnd_ctx *c, size_t pos)
{
	c->vertex[c->seq[pos]] = 0;
	memmove(c->seq + pos, c->seq + pos + 1, (c->h - pos - 1) * sizeof(*c->seq));
	c->h--;
}

static void mark_vertices(bnd_ctx *c)
{
	size_t i;

	memset(c->vertex, 0, c->n);
	for (i = 0; i < c->h; i++)
		c->vertex[c->seq[i]] = 1;
}

/*
 * Can the segment u-v join the polygon, the edges starting at positions
 * skip1 and skip2 being removed? Edges sharing u or v may only touch there.
 */
static int edge_clear(const bnd_ctx *c, uint32_t u, uint32_t v, size_t skip1,
		      size_t skip2)
{
	const surf_point *p = c->p;
	double x0 = bmin(p[u].x, p[v].x), x1 = bmax(p[u].x, p[v].x);
	double y0 = bmin(p[u].y, p[v].y), y1 = bmax(p[u].y, p[v].y);
	size_t k;

	for (k = 0; k < c->h; k++) {
		uint32_t a = c->seq[k], b = c->seq[(k + 1) % c->h];

		if (k == skip1 || k == skip2)
			continue;
		if (bmax(p[a].x, p[b].x) < x0 || bmin(p[a].x, p[b].x) > x1 ||
		    bmax(p[a].y, p[b].y) < y0 || bmin(p[a].y, p[b].y) > y1)
			continue;
		if (a == u || a == v || b == u || b == v) {
			uint32_t s = (a == u || a == v) ? a : b;
			uint32_t o1 = s == a ? b : a, o2 = s == u ? v : u;

			if ((a == u && b == v) || (a == v && b == u))
				return 0;
			if (seg_overlap(p, s, o1, o2))
				return 0;
			/* the far end must not touch the other segment */
			if (orient(p, u, v, o1) == 0 && within(p, u, v, o1))
				return 0;
			continue;
		}
		if (seg_meet(p, u, v, a, b))
			return 0;
	}
	return 1;
}

/* Does the segment a-b pass through empty space (beyond the thesis)? */
static int through_empty(const bnd_ctx *c, uint32_t a, uint32_t b)
{
	const surf_point *p = c->p;
	double len = sqrt(dist2(p, a, b));
	double step = 0.2 * bmin(c->spacing[a], c->spacing[b]);
	size_t k, m;

	if (!(step > 0) || len < 1.5 * BND_EMPTY_FACTOR * bmin(c->spacing[a], c->spacing[b]))
		return 0;
	m = (size_t)bmin(ceil(len / step), 20000.0);
	for (k = 1; k < m; k++) {
		double t = (double)k / (double)m, d2;
		double x = p[a].x + t * (p[b].x - p[a].x);
		double y = p[a].y + t * (p[b].y - p[a].y);
		uint32_t q = grid_nearest(&c->g, p, x, y, UINT32_MAX, &d2);

		if (q == UINT32_MAX)
			return 0;
		if (sqrt(d2) > BND_EMPTY_FACTOR * c->spacing[q])
			return 1;
	}
	return 0;
}

/* --------------------------------------------- the thesis's grid walk */

typedef struct bnd_blocks {
	unsigned rows, cols;
	double x0, y0, bw, bh;
	size_t *start; /* rows*cols + 1, row-major from the bottom-left */
	uint32_t *item;
} bnd_blocks;

static int blocks_build(bnd_blocks *b, const bnd_ctx *c, double x0, double y0,
			double x1, double y1)
{
	size_t i, nb = (size_t)b->rows * b->cols;
	size_t *fill;

	b->x0 = x0;
	b->y0 = y0;
	b->bw = (x1 - x0) / b->cols;
	b->bh = (y1 - y0) / b->rows;
	b->start = calloc(nb + 1, sizeof(*b->start));
	b->item = malloc(c->n_act * sizeof(*b->item));
	fill = malloc(nb * sizeof(*fill));
	if (!b->start || !b->item || !fill) {
		free(fill);
		return -ENOMEM;
	}
#define BLOCK_OF(q)                                                             \
	((size_t)bmax(0, bmin(floor((c->p[q].y - y0) / b->bh), b->rows - 1.0)) *   \
		 b->cols +                                                          \
	 (size_t)bmax(0, bmin(floor((c->p[q].x - x0) / b->bw), b->cols - 1.0)))
	for (i = 0; i < c->n_act; i++)
		b->start[BLOCK_OF(c->act[i]) + 1]++;
	for (i = 0; i < nb; i++)
		b->start[i + 1] += b->start[i];
	memcpy(fill, b->start, nb * sizeof(*fill));
	for (i = 0; i < c->n_act; i++)
		b->item[fill[BLOCK_OF(c->act[i])]++] = c->act[i];
#undef BLOCK_OF
	free(fill);
	return 0;
}

static void blocks_free(bnd_blocks *b)
{
	free(b->start);
	free(b->item);
}

enum { EXT_MIN_Y, EXT_MAX_X, EXT_MAX_Y, EXT_MIN_X };

/* The extreme point of block (i, j) in the given sense, or UINT32_MAX. */
static uint32_t block_extreme(const bnd_blocks *b, const surf_point *p,
			      unsigned i, unsigned j, int mode)
{
	size_t c = (size_t)i * b->cols + j, k;
	uint32_t best = UINT32_MAX;

	for (k = b->start[c]; k < b->start[c + 1]; k++) {
		uint32_t q = b->item[k];
		double v, w;

		if (best == UINT32_MAX) {
			best = q;
			continue;
		}
		switch (mode) {
		case EXT_MIN_Y: v = p[best].y - p[q].y; w = p[best].x - p[q].x; break;
		case EXT_MAX_X: v = p[q].x - p[best].x; w = p[best].y - p[q].y; break;
		case EXT_MAX_Y: v = p[q].y - p[best].y; w = p[q].x - p[best].x; break;
		default:        v = p[best].x - p[q].x; w = p[q].y - p[best].y; break;
		}
		if (v > 0 || (v == 0 && w > 0))
			best = q;
	}
	return best;
}

/* Inward search (3.5.3.2 step 3): from the outer block of a row or column
 * towards the centre until a block holds a point. */
static uint32_t walk_search(const bnd_blocks *b, const surf_point *p,
			    unsigned fixed, int mode)
{
	unsigned k;

	switch (mode) {
	case EXT_MIN_Y: /* bottom row, column `fixed`, upwards */
		for (k = 0; k < b->rows; k++) {
			uint32_t q = block_extreme(b, p, k, fixed, mode);
			if (q != UINT32_MAX)
				return q;
		}
		break;
	case EXT_MAX_Y:
		for (k = b->rows; k-- > 0;) {
			uint32_t q = block_extreme(b, p, k, fixed, mode);
			if (q != UINT32_MAX)
				return q;
		}
		break;
	case EXT_MAX_X: /* right column, row `fixed`, leftwards */
		for (k = b->cols; k-- > 0;) {
			uint32_t q = block_extreme(b, p, fixed, k, mode);
			if (q != UINT32_MAX)
				return q;
		}
		break;
	default:
		for (k = 0; k < b->cols; k++) {
			uint32_t q = block_extreme(b, p, fixed, k, mode);
			if (q != UINT32_MAX)
				return q;
		}
		break;
	}
	return UINT32_MAX;
}

/* Corner: the point farthest from the centre, in the corner block if it
 * holds any, else among what the two inward searches found. */
static uint32_t walk_corner(const bnd_blocks *b, const surf_point *p,
			    unsigned i, unsigned j, int mode_row, int mode_col,
			    double cx, double cy)
{
	size_t c = (size_t)i * b->cols + j, k;
	uint32_t cand[2], best = UINT32_MAX;
	double bd = -1;

	for (k = b->start[c]; k < b->start[c + 1]; k++) {
		uint32_t q = b->item[k];
		double d = (p[q].x - cx) * (p[q].x - cx) + (p[q].y - cy) * (p[q].y - cy);

		if (d > bd || (d == bd && q < best)) {
			bd = d;
			best = q;
		}
	}
	if (best != UINT32_MAX)
		return best;
	cand[0] = walk_search(b, p, j, mode_row);
	cand[1] = walk_search(b, p, i, mode_col);
	for (k = 0; k < 2; k++) {
		uint32_t q = cand[k];
		double d;

		if (q == UINT32_MAX)
			continue;
		d = (p[q].x - cx) * (p[q].x - cx) + (p[q].y - cy) * (p[q].y - cy);
		if (d > bd) {
			bd = d;
			best = q;
		}
	}
	return best;
}

static void walk_push(bnd_ctx *c, uint32_t q)
{
	if (q == UINT32_MAX || c->vertex[q])
		return; /* a point found twice stays where it came first */
	c->vertex[q] = 1;
	c->seq[c->h++] = q;
}

static int thesis_walk(bnd_ctx *c, unsigned rows, unsigned cols, double x0,
		       double y0, double x1, double y1)
{
	bnd_blocks b;
	double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
	unsigned i, j;
	int rc;

	memset(&b, 0, sizeof(b));
	b.rows = rows;
	b.cols = cols;
	rc = blocks_build(&b, c, x0, y0, x1, y1);
	if (rc < 0)
		goto out;
	c->h = 0;
	memset(c->vertex, 0, c->n);
	walk_push(c, walk_corner(&b, c->p, 0, 0, EXT_MIN_Y, EXT_MIN_X, cx, cy));
	for (j = 1; j + 1 < cols; j++)
		walk_push(c, walk_search(&b, c->p, j, EXT_MIN_Y));
	walk_push(c, walk_corner(&b, c->p, 0, cols - 1, EXT_MIN_Y, EXT_MAX_X, cx, cy));
	for (i = 1; i + 1 < rows; i++)
		walk_push(c, walk_search(&b, c->p, i, EXT_MAX_X));
	walk_push(c, walk_corner(&b, c->p, rows - 1, cols - 1, EXT_MAX_Y, EXT_MAX_X, cx, cy));
	for (j = cols - 1; j-- > 1;)
		walk_push(c, walk_search(&b, c->p, j, EXT_MAX_Y));
	walk_push(c, walk_corner(&b, c->p, rows - 1, 0, EXT_MAX_Y, EXT_MIN_X, cx, cy));
	for (i = rows - 1; i-- > 1;)
		walk_push(c, walk_search(&b, c->p, i, EXT_MIN_X));
out:
	blocks_free(&b);
	return rc;
}

/* Undo crossings by 2-opt moves; make it counter-clockwise. Returns 1 if
 * the polygon is simple afterwards. */
static int repair(bnd_ctx *c)
{
	size_t guard = 4 * c->h + 64, i, j;
	int rep, o;

	while (c->h >= 3 && find_crossing(c->p, c->seq, c->h, &i, &j, &rep)) {
		if (!guard--)
			return 0;
		if (rep) {
			seq_remove(c, j); /* cannot happen after walk_push */
		} else if (j == i + 1 || (i == 0 && j == c->h - 1)) {
			/* two consecutive segments fold back: drop the tip */
			size_t tip = j == i + 1 ? j : 0;

			seq_remove(c, tip);
		} else {
			reverse(c->seq, i + 1, j);
		}
		c->rep->n_repaired++;
	}
	mark_vertices(c);
	if (c->h < 3)
		return 0;
	o = poly_orientation(c->p, c->seq, c->h);
	if (o == 0)
		return 0;
	if (o < 0)
		reverse(c->seq, 0, c->h - 1);
	return 1;
}

/* Step 5: recursive enclosure of the points `set` outside segment a-b,
 * inserted after position pos. Returns the number inserted or < 0. */
static long enclose_seg(bnd_ctx *c, size_t pos, uint32_t a, uint32_t b,
			uint32_t *set, size_t n_set)
{
	const surf_point *p = c->p;
	double best = -1, len2 = dist2(p, a, b);
	size_t k, bk = 0, n_l = 0, n_r;
	uint32_t q;
	long got, got2;
	int rc;

	if (n_set == 0)
		return 0;
	for (k = 0; k < n_set; k++) {
		double o = -orient(p, a, b, set[k]);
		/* distance beyond the line, then along it for points on it */
		double along = (p[set[k]].x - p[a].x) * (p[b].x - p[a].x) +
			       (p[set[k]].y - p[a].y) * (p[b].y - p[a].y);
		double key = o > 0 ? o : -1e-300 * (1 + fabs(along));

		if (best < 0 || key > best) {
			best = key;
			bk = k;
		}
	}
	q = set[bk];
	set[bk] = set[n_set - 1];
	n_set--;
	rc = seq_insert(c, pos + 1, q);
	if (rc < 0)
		return rc;
	/* split the rest into those beyond a-q and beyond q-b */
	for (k = 0; k < n_set; k++) {
		uint32_t r = set[k];
		double ta = (p[r].x - p[a].x) * (p[q].x - p[a].x) +
			    (p[r].y - p[a].y) * (p[q].y - p[a].y);

		if (orient(p, a, q, r) <= 0 && ta > 0 && ta < dist2(p, a, q)) {
			set[k] = set[n_l];
			set[n_l++] = r;
		}
	}
	n_r = 0;
	for (k = n_l; k < n_set; k++) {
		uint32_t r = set[k];
		double tb = (p[r].x - p[q].x) * (p[b].x - p[q].x) +
			    (p[r].y - p[q].y) * (p[b].y - p[q].y);

		if (orient(p, q, b, r) <= 0 && tb > 0 && tb < dist2(p, q, b))
			set[n_l + n_r++] = r;
	}
	(void)len2;
	got = enclose_seg(c, pos, a, q, set, n_l);
	if (got < 0)
		return got;
	got2 = enclose_seg(c, pos + 1 + (size_t)got, q, b, set + n_l, n_r);
	if (got2 < 0)
		return got2;
	return 1 + got + got2;
}

/* One pass of step 5 over every segment. Returns inserted count or < 0. */
static long enclose(bnd_ctx *c)
{
	const surf_point *p = c->p;
	uint32_t *out = NULL, *owner = NULL, *set = NULL;
	size_t n_out = 0, k, i, total = 0;
	long rc = 0;

	out = malloc(c->n_act * sizeof(*out));
	owner = malloc(c->n_act * sizeof(*owner));
	set = malloc(c->n_act * sizeof(*set));
	if (!out || !owner || !set) {
		rc = -ENOMEM;
		goto done;
	}
	{
		bnd_slabs sl;

		if (slabs_build(&sl, p, c->seq, c->h) < 0) {
			slabs_free(&sl);
			rc = -ENOMEM;
			goto done;
		}
		for (k = 0; k < c->n_act; k++) {
			uint32_t q = c->act[k];

			if (!c->vertex[q] &&
			    slabs_classify(&sl, p, c->seq, c->h, q) <= 0)
				out[n_out++] = q;
		}
		slabs_free(&sl);
	}
	if (n_out == 0)
		goto done;
	/* each point to the nearest segment that has it beyond or on it,
	 * between its ends */
	for (k = 0; k < n_out; k++) {
		uint32_t q = out[k];
		double bd = INFINITY;

		owner[k] = UINT32_MAX;
		for (i = 0; i < c->h; i++) {
			uint32_t a = c->seq[i], b = c->seq[(i + 1) % c->h];
			double l2 = dist2(p, a, b), t, o, d;

			t = (p[q].x - p[a].x) * (p[b].x - p[a].x) +
			    (p[q].y - p[a].y) * (p[b].y - p[a].y);
			if (!(t > 0 && t < l2))
				continue;
			o = orient(p, a, b, q);
			if (o > 0)
				continue;
			d = fabs(o) / sqrt(l2);
			if (d < bd) {
				bd = d;
				owner[k] = (uint32_t)i;
			}
		}
	}
	/* segments from the last to the first so positions stay valid */
	for (i = c->h; i-- > 0;) {
		size_t n_set = 0;
		long got;

		for (k = 0; k < n_out; k++)
			if (owner[k] == i)
				set[n_set++] = out[k];
		if (!n_set)
			continue;
		got = enclose_seg(c, i, c->seq[i], c->seq[(i + 1) % c->h], set,
				  n_set);
		if (got < 0) {
			rc = got;
			goto done;
		}
		total += (size_t)got;
	}
	rc = (long)total;
done:
	free(out);
	free(owner);
	free(set);
	return rc;
}

/* Points strictly outside, or on the boundary without being a vertex
 * (SIZE_MAX if out of memory). */
static size_t count_loose(const bnd_ctx *c)
{
	bnd_slabs sl;
	size_t k, m = 0;

	if (slabs_build(&sl, c->p, c->seq, c->h) < 0) {
		slabs_free(&sl);
		return SIZE_MAX;
	}
	for (k = 0; k < c->n_act; k++)
		if (!c->vertex[c->act[k]] &&
		    slabs_classify(&sl, c->p, c->seq, c->h, c->act[k]) <= 0)
			m++;
	slabs_free(&sl);
	return m;
}

/* ------------------------------------------- concavity tracing (ours) */

/* Is the closed triangle a b q free of active points other than its
 * corners? If not, *hit is one inside. */
static int tri_empty(const bnd_ctx *c, uint32_t a, uint32_t b, uint32_t q,
		     uint32_t *hit)
{
	const surf_point *p = c->p;
	size_t r[4], i, j, k;

	grid_range(&c->g, bmin(p[a].x, bmin(p[b].x, p[q].x)),
		   bmin(p[a].y, bmin(p[b].y, p[q].y)),
		   bmax(p[a].x, bmax(p[b].x, p[q].x)),
		   bmax(p[a].y, bmax(p[b].y, p[q].y)), r);
	for (j = r[2]; j <= r[3]; j++)
		for (i = r[0]; i <= r[1]; i++) {
			size_t cell = j * c->g.nx + i;

			for (k = c->g.start[cell]; k < c->g.start[cell + 1]; k++) {
				uint32_t t = c->g.item[k];

				if (t == a || t == b || t == q)
					continue;
				if (orient(p, a, b, t) >= 0 && orient(p, b, q, t) >= 0 &&
				    orient(p, q, a, t) >= 0) {
					*hit = t;
					return 0;
				}
			}
		}
	return 1;
}

#define BND_CANDIDATES 24

/*
 * The point to dig to from segment a-b (at position i): among the points
 * inside (left of a->b) near the segment, the one seeing a-b under the
 * widest angle that is not a vertex yet, cuts off an empty triangle and
 * keeps the polygon simple. UINT32_MAX if none.
 */
static uint32_t dig_point(const bnd_ctx *c, size_t i, uint32_t a, uint32_t b)
{
	const surf_point *p = c->p;
	double mx = 0.5 * (p[a].x + p[b].x), my = 0.5 * (p[a].y + p[b].y);
	double rad = bmax(sqrt(dist2(p, a, b)), 2 * c->spacing[a]);
	double cosv[BND_CANDIDATES];
	uint32_t cand[BND_CANDIDATES], hit;
	size_t r[4], x, y, k, m = 0;

	grid_range(&c->g, mx - rad, my - rad, mx + rad, my + rad, r);
	for (y = r[2]; y <= r[3]; y++)
		for (x = r[0]; x <= r[1]; x++) {
			size_t cell = y * c->g.nx + x;

			for (k = c->g.start[cell]; k < c->g.start[cell + 1]; k++) {
				uint32_t q = c->g.item[k];
				double ux, uy, vx, vy, cs;
				size_t j;

				if (q == a || q == b || c->vertex[q] ||
				    orient(p, a, b, q) <= 0)
					continue;
				ux = p[a].x - p[q].x;
				uy = p[a].y - p[q].y;
				vx = p[b].x - p[q].x;
				vy = p[b].y - p[q].y;
				cs = (ux * vx + uy * vy) /
				     sqrt((ux * ux + uy * uy) * (vx * vx + vy * vy));
				if (m == BND_CANDIDATES && cs >= cosv[m - 1])
					continue;
				if (m < BND_CANDIDATES)
					m++;
				for (j = m - 1; j > 0 && cosv[j - 1] > cs; j--) {
					cosv[j] = cosv[j - 1];
					cand[j] = cand[j - 1];
				}
				cosv[j] = cs;
				cand[j] = q;
			}
		}
	for (k = 0; k < m; k++) {
		uint32_t q = cand[k];

		if (tri_empty(c, a, b, q, &hit) && edge_clear(c, a, q, i, SIZE_MAX) &&
		    edge_clear(c, q, b, i, SIZE_MAX))
			return q;
	}
	return UINT32_MAX;
}

static int trace(bnd_ctx *c)
{
	size_t i = 0, guard = 4 * c->n_act + 16;
	int rc;

	while (i < c->h) {
		uint32_t a = c->seq[i], b = c->seq[(i + 1) % c->h], q;

		if (!guard--)
			break;
		if (!through_empty(c, a, b)) {
			i++;
			continue;
		}
		q = dig_point(c, i, a, b);
		if (q == UINT32_MAX) {
			i++;
			continue;
		}
		rc = seq_insert(c, i + 1, q);
		if (rc < 0)
			return rc;
		c->rep->n_traced++;
		/* look at a-q again (position i) */
	}
	return 0;
}

/* ----------------------------------------- angle constraint (3.5.3.3) */

static int angle_constraint(bnd_ctx *c)
{
	const surf_point *p = c->p;
	int changed = 1;
	size_t rounds = 0;

	while (changed && c->h > 3 && rounds++ < c->n_act + 8) {
		size_t k;

		changed = 0;
		for (k = 0; k < c->h && c->h > 3;) {
			size_t kb = (k + c->h - 1) % c->h, kd = (k + 1) % c->h;
			uint32_t b = c->seq[kb], v = c->seq[k], d = c->seq[kd];
			double ux = p[b].x - p[v].x, uy = p[b].y - p[v].y;
			double wx = p[d].x - p[v].x, wy = p[d].y - p[v].y;
			double cs = (ux * wx + uy * wy) /
				    sqrt((ux * ux + uy * uy) * (wx * wx + wy * wy));
			double o, depth;

			if (!(cs > c->cos_limit)) { /* angle >= threshold */
				k++;
				continue;
			}
			o = orient(p, b, v, d);
			depth = fabs(o) / sqrt(dist2(p, b, d));
			if (o >= 0 || /* convex: removing it leaves it outside */
			    (!c->thesis_only &&
			     (depth > BND_DEPTH_FACTOR * c->spacing[v] ||
			      through_empty(c, b, d))) ||
			    !edge_clear(c, b, d, kb, k)) {
				c->rep->n_kept++;
				k++;
				continue;
			}
			seq_remove(c, k);
			c->rep->n_smoothed++;
			changed = 1;
			if (k > 0)
				k--;
		}
		if (changed)
			c->rep->n_kept = 0; /* count the final pass only */
	}
	return 0;
}

/* ----------------------------------------------------- the convex hull */

typedef struct bnd_key {
	double x, y;
	uint32_t i;
} bnd_key;

static int cmp_key(const void *x, const void *y)
{
	const bnd_key *a = x, *b = y;

	if (a->x != b->x)
		return a->x < b->x ? -1 : 1;
	if (a->y != b->y)
		return a->y < b->y ? -1 : 1;
	return (a->i > b->i) - (a->i < b->i);
}

/*
 * The k-th smallest of a[0..n-1] (k < n; reorders a): Hoare's selection,
 * the value a sort would put at a[k].
 */
static double kth_smallest(double *a, size_t n, size_t k)
{
	size_t lo = 0, hi = n - 1;

	while (lo < hi) {
		const double x = a[lo + (hi - lo) / 2];
		size_t i = lo, j = hi;

		do {
			while (a[i] < x)
				i++;
			while (x < a[j])
				j--;
			if (i <= j) {
				const double t = a[i];

				a[i] = a[j];
				a[j] = t;
				i++;
				if (j == 0)
					break;
				j--;
			}
		} while (i <= j);
		if (j < k && k < i)
			break; /* a[k] is in place: all between j and i equal x */
		if (k <= j)
			hi = j;
		else
			lo = i;
	}
	return a[k];
}

/* `sorted` holds the active points in x, y order. */
static void hull(bnd_ctx *c, const uint32_t *sorted)
{
	size_t k, h = 0, lo;

	for (k = 0; k < c->n_act; k++) {
		while (h >= 2 && orient(c->p, c->seq[h - 2], c->seq[h - 1], sorted[k]) <= 0)
			h--;
		c->seq[h++] = sorted[k];
	}
	lo = h + 1;
	for (k = c->n_act - 1; k-- > 0;) {
		while (h >= lo && orient(c->p, c->seq[h - 2], c->seq[h - 1], sorted[k]) <= 0)
			h--;
		c->seq[h++] = sorted[k];
	}
	c->h = h - 1;
	mark_vertices(c);
}

/* -------------------------------------------------------- public API */

static double area_of(const surf_point *p, const uint32_t *seq, size_t h)
{
	double a = 0;
	size_t k;

	for (k = 0; k < h; k++) {
		const surf_point *u = &p[seq[k]], *v = &p[seq[(k + 1) % h]];

		a += (u->x - p[seq[0]].x) * (v->y - p[seq[0]].y) -
		     (v->x - p[seq[0]].x) * (u->y - p[seq[0]].y);
	}
	return 0.5 * a;
}

size_t surf_boundary_bound(size_t n_pts)
{
	return n_pts;
}

static void default_grid(size_t n, unsigned *rows, unsigned *cols)
{
	double f = sqrt((double)n / 2000.0);

	*rows = (unsigned)bmax(2, lround(35 * f));
	*cols = (unsigned)bmax(2, lround(40 * f));
}

/*
 * Pipeline after the starting polygon: enclosure (repeated while it changes
 * things, repairing crossings it causes), tracing, angle constraint.
 * Returns 1 if the result is valid.
 */
static int finish(bnd_ctx *c)
{
	int round;
	size_t ci, cj;
	int rep;

	for (round = 0; round < 6; round++) {
		size_t loose;
		long got;

		if (!repair(c))
			return 0;
		loose = count_loose(c);
		if (loose == SIZE_MAX)
			return -ENOMEM;
		if (loose == 0)
			break;
		got = enclose(c);
		if (got < 0)
			return (int)got;
		c->rep->n_enclosed += (size_t)got;
	}
	if (!repair(c) || count_loose(c) != 0)
		return 0;
	if (!c->thesis_only) {
		int rc = trace(c);

		if (rc < 0)
			return rc;
	}
	c->rep->n_preliminary = c->h;
	angle_constraint(c);
	if (find_crossing(c->p, c->seq, c->h, &ci, &cj, &rep) ||
	    poly_orientation(c->p, c->seq, c->h) <= 0)
		return 0;
	return count_loose(c) == 0;
}

int surf_boundary_generate(const surf_point *pts, size_t n_pts,
			   const uint32_t *deleted, size_t n_deleted,
			   const surf_boundary_opts *opts, uint32_t *out,
			   size_t cap, size_t *n_out,
			   surf_boundary_report *report)
{
	surf_boundary_report rep_local;
	bnd_ctx c;
	uint32_t *sorted = NULL;
	bnd_key *keys = NULL;
	uint32_t *first = NULL;
	double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
	double angle;
	unsigned rows, cols;
	size_t k, m;
	int rc, ok, ok2;

	memset(&c, 0, sizeof(c));
	memset(&rep_local, 0, sizeof(rep_local));
	c.rep = report ? report : &rep_local;
	memset(c.rep, 0, sizeof(*c.rep));
	*n_out = 0;
	if (n_pts > UINT32_MAX - 1)
		return -EINVAL;
	c.p = pts;
	c.n = n_pts;
	c.thesis_only = opts ? opts->thesis_only : 0;
	angle = opts && opts->angle_deg > 0 ? opts->angle_deg : 90.0;
	if (!(angle < 180))
		return -EINVAL;
	c.cos_limit = cos(angle * M_PI / 180.0);
	for (k = 0; k < n_pts; k++) {
		if (!isfinite(pts[k].x) || !isfinite(pts[k].y) || !isfinite(pts[k].z))
			return SURF_E_NONFINITE;
		if (fabs(pts[k].x) > BND_MAX_COORD || fabs(pts[k].y) > BND_MAX_COORD)
			return -ERANGE;
	}
	for (k = 0; k < n_deleted; k++)
		if (deleted[k] >= n_pts)
			return SURF_E_INDEX;

	rc = -ENOMEM;
	c.active = calloc(n_pts + 1, 1);
	c.vertex = calloc(n_pts + 1, 1);
	c.act = malloc((n_pts + 1) * sizeof(*c.act));
	sorted = malloc((n_pts + 1) * sizeof(*sorted));
	keys = malloc((n_pts + 1) * sizeof(*keys));
	c.seq = malloc((2 * n_pts + 2) * sizeof(*c.seq));
	c.spacing = calloc(n_pts + 1, sizeof(*c.spacing));
	if (!c.active || !c.vertex || !c.act || !sorted || !keys || !c.seq ||
	    !c.spacing)
		goto err_free;
	memset(c.active, 1, n_pts);
	for (k = 0; k < n_deleted; k++)
		c.active[deleted[k]] = 0;
	/* coincident points: the lowest index stands for the group */
	m = 0;
	for (k = 0; k < n_pts; k++)
		if (c.active[k]) {
			keys[m].x = pts[k].x;
			keys[m].y = pts[k].y;
			keys[m++].i = (uint32_t)k;
		}
	qsort(keys, m, sizeof(*keys), cmp_key);
	for (k = 0; k < m; k++)
		sorted[k] = keys[k].i;
	free(keys);
	keys = NULL;
	c.n_act = 0;
	for (k = 0; k < m; k++) {
		uint32_t q = sorted[k];

		if (c.n_act && pts[sorted[c.n_act - 1]].x == pts[q].x &&
		    pts[sorted[c.n_act - 1]].y == pts[q].y) {
			c.active[q] = 0; /* sorted by index within the group */
			continue;
		}
		sorted[c.n_act++] = q;
	}
	memcpy(c.act, sorted, c.n_act * sizeof(*c.act));
	rc = SURF_E_TOO_FEW;
	if (c.n_act < 3)
		goto err_free;
	for (k = 0; k < c.n_act; k++) {
		const surf_point *q = &pts[c.act[k]];

		x0 = bmin(x0, q->x);
		y0 = bmin(y0, q->y);
		x1 = bmax(x1, q->x);
		y1 = bmax(y1, q->y);
	}
	rc = SURF_E_COLLINEAR;
	for (k = 2; k < c.n_act; k++)
		if (orient(pts, sorted[0], sorted[c.n_act - 1], sorted[k]) != 0 ||
		    orient(pts, sorted[0], sorted[1], sorted[k]) != 0)
			break;
	if (k == c.n_act)
		goto err_free;

	rc = grid_build(&c.g, pts, c.act, c.n_act, x0, y0, x1, y1);
	if (rc < 0)
		goto err_free;
	{
		double *tmp = malloc(c.n_act * sizeof(*tmp));

		rc = -ENOMEM;
		if (!tmp)
			goto err_free;
		for (k = 0; k < c.n_act; k++)
			tmp[k] = c.spacing[c.act[k]] = grid_spacing(&c.g, pts, c.act[k]);
		c.s_med = kth_smallest(tmp, c.n_act, c.n_act / 2);
		c.rep->spacing = c.s_med;
		free(tmp);
	}

	if (opts && opts->rows && opts->cols) {
		rows = opts->rows;
		cols = opts->cols;
	} else {
		default_grid(c.n_act, &rows, &cols);
	}
	rc = -EINVAL;
	if (rows < 1 || cols < 1 || (size_t)rows * cols > BND_MAX_BLOCKS)
		goto err_free;
	if (rows < 2)
		rows = 2;
	if (cols < 2)
		cols = 2;
	c.rep->rows = rows;
	c.rep->cols = cols;

	rc = thesis_walk(&c, rows, cols, x0, y0, x1, y1);
	if (rc < 0)
		goto err_free;
	ok = c.h >= 3 ? finish(&c) : 0;
	if (ok < 0) {
		rc = ok;
		goto err_free;
	}
	/*
	 * Beyond the thesis: the same tracing from the convex hull. The walk's
	 * polygon can hold cuts that no dig opens: a segment hugging one wall
	 * of a notch down to its bottom, or what the repair of a concavity at
	 * a corner of the grid (figure 3.22) leaves; the hull has none. The
	 * tighter of the two valid polygons is kept (fallback = 1: the hull's).
	 */
	if (!ok || !c.thesis_only) {
		surf_boundary_report walk_rep = *c.rep;
		size_t walk_h = ok ? c.h : 0;
		double walk_area = 0;

		rc = -ENOMEM;
		first = malloc((walk_h + 1) * sizeof(*first));
		if (!first)
			goto err_free;
		memcpy(first, c.seq, walk_h * sizeof(*first));
		if (ok)
			walk_area = area_of(pts, first, walk_h);
		memset(c.rep, 0, sizeof(*c.rep));
		c.rep->rows = rows;
		c.rep->cols = cols;
		c.rep->spacing = c.s_med;
		c.rep->n_repaired = walk_rep.n_repaired;
		c.rep->fallback = 1;
		hull(&c, sorted);
		ok2 = finish(&c);
		if (ok2 < 0) {
			rc = ok2;
			goto err_free;
		}
		if (ok && (!ok2 || walk_area <= area_of(pts, c.seq, c.h))) {
			*c.rep = walk_rep; /* the walk's polygon is as tight */
			memcpy(c.seq, first, walk_h * sizeof(*first));
			c.h = walk_h;
		} else if (!ok2) {
			rc = SURF_E_BOUNDARY;
			goto err_free;
		}
	}
	rc = SURF_E_CAPACITY;
	if (c.h > cap)
		goto err_free;
	memcpy(out, c.seq, c.h * sizeof(*out));
	*n_out = c.h;
	rc = 0;

err_free:
	grid_free(&c.g);
	free(c.active);
	free(c.vertex);
	free(c.act);
	free(sorted);
	free(keys);
	free(first);
	free(c.seq);
	free(c.spacing);
	return rc;
}

int surf_boundary_check(const surf_point *pts, size_t n_pts,
			const uint32_t *idx, size_t n_idx, size_t *seg_a,
			size_t *seg_b)
{
	unsigned char *seen;
	size_t k, i, j;
	int rep;

	if (seg_a)
		*seg_a = n_idx;
	if (seg_b)
		*seg_b = n_idx;
	if (n_idx < 3)
		return SURF_E_TOO_FEW;
	for (k = 0; k < n_idx; k++) {
		if (idx[k] >= n_pts)
			return SURF_E_INDEX;
		if (!isfinite(pts[idx[k]].x) || !isfinite(pts[idx[k]].y))
			return SURF_E_NONFINITE;
	}
	seen = calloc(n_pts, 1);
	if (!seen)
		return -ENOMEM;
	for (k = 0; k < n_idx; k++) {
		if (seen[idx[k]]) {
			for (i = 0; idx[i] != idx[k]; i++)
				;
			if (seg_a)
				*seg_a = i;
			if (seg_b)
				*seg_b = k;
			free(seen);
			return SURF_E_BOUNDARY;
		}
		seen[idx[k]] = 1;
	}
	free(seen);
	if (find_crossing(pts, idx, n_idx, &i, &j, &rep)) {
		if (seg_a)
			*seg_a = i;
		if (seg_b)
			*seg_b = j;
		return SURF_E_BOUNDARY;
	}
	if (poly_orientation(pts, idx, n_idx) <= 0)
		return SURF_E_BOUNDARY;
	return 0;
}

int surf_boundary_count_outside(const surf_point *pts, size_t n_pts,
				const uint32_t *deleted, size_t n_deleted,
				const uint32_t *idx, size_t n_idx,
				size_t *n_outside, uint32_t *first)
{
	unsigned char *skip;
	size_t k, m = 0;

	*n_outside = 0;
	if (first)
		*first = UINT32_MAX;
	if (n_idx < 3)
		return SURF_E_TOO_FEW;
	for (k = 0; k < n_idx; k++)
		if (idx[k] >= n_pts)
			return SURF_E_INDEX;
	for (k = 0; k < n_deleted; k++)
		if (deleted[k] >= n_pts)
			return SURF_E_INDEX;
	skip = calloc(n_pts, 1);
	if (!skip)
		return -ENOMEM;
	for (k = 0; k < n_deleted; k++)
		skip[deleted[k]] = 1;
	for (k = 0; k < n_idx; k++)
		skip[idx[k]] = 1;
	for (k = 0; k < n_pts; k++) {
		if (skip[k] || !isfinite(pts[k].x) || !isfinite(pts[k].y))
			continue;
		if (classify(pts, idx, n_idx, (uint32_t)k) < 0) {
			if (first && m == 0)
				*first = (uint32_t)k;
			m++;
		}
	}
	free(skip);
	*n_outside = m;
	return 0;
}

/* -------------------------------------------- the boundary from labels */

#define LBL_MAX 1000000

/* 8 directions, counter-clockwise from +col: (dc, dr). */
static const int dir_dc[8] = { 1, 1, 0, -1, -1, -1, 0, 1 };
static const int dir_dr[8] = { 0, 1, 1, 1, 0, -1, -1, -1 };

static int dir_of(int dc, int dr)
{
	int d;

	for (d = 0; d < 8; d++)
		if (dir_dc[d] == dc && dir_dr[d] == dr)
			return d;
	return -1;
}

static double lattice_area(const int32_t *vr, const int32_t *vc, size_t m)
{
	double a = 0;
	size_t k;

	for (k = 0; k < m; k++) {
		size_t l = (k + 1) % m;

		a += (double)vc[k] * vr[l] - (double)vc[l] * vr[k];
	}
	return 0.5 * a;
}

/*
 * 3-D adjacency of lattice neighbours. The four forward directions of a
 * vertex, in (dc, dr): +col, +row, the diagonal (+1, +1) and the
 * anti-diagonal (-1, +1). A pair is adjacent when its 3-D length is at most
 * `factor` times the median length of the same direction's pairs within
 * LBL_WIN label steps of it (a 5 x 5 window), or when either end has no
 * finite depth (label adjacency decides then).
 */
#define LBL_WIN 2
static const int fwd_dc[4] = { 1, 0, 1, -1 };
static const int fwd_dr[4] = { 0, 1, 1, 1 };

typedef struct lbl_grid {
	size_t W, H;
	const uint32_t *occ;
	unsigned char *ok; /* per vertex and forward direction */
} lbl_grid;

/* The upper median of v[0..n-1] (n >= 1), reordering v (insertion sort:
 * n is at most 25). */
static double lbl_median(double *v, size_t n)
{
	size_t i, j;

	for (i = 1; i < n; i++) {
		double t = v[i];

		for (j = i; j > 0 && v[j - 1] > t; j--)
			v[j] = v[j - 1];
		v[j] = t;
	}
	return v[n / 2];
}

static int lbl_jumps(lbl_grid *g, const surf_point *pts, double factor,
		     surf_labels_report *rep)
{
	size_t W = g->W, H = g->H, v, n_all = 0;
	double *len = malloc(W * H * 4 * sizeof(*len));
	double *all = malloc(W * H * 4 * sizeof(*all));
	double *rmin = malloc(W * H * 4 * sizeof(*rmin));
	double win[(2 * LBL_WIN + 1) * (2 * LBL_WIN + 1)];
	int k;

	if (!len || !all || !rmin) {
		free(len);
		free(all);
		free(rmin);
		return -ENOMEM;
	}
	for (v = 0; v < W * H; v++) {
		for (k = 0; k < 4; k++) {
			long c = (long)(v % W) + fwd_dc[k];
			long r = (long)(v / W) + fwd_dr[k];
			uint32_t a = g->occ[v], b;
			double d;

			len[v * 4 + (size_t)k] = -1;
			g->ok[v * 4 + (size_t)k] = 0;
			if (a == UINT32_MAX || c < 0 || c >= (long)W || r >= (long)H)
				continue;
			b = g->occ[(size_t)r * W + (size_t)c];
			if (b == UINT32_MAX)
				continue;
			g->ok[v * 4 + (size_t)k] = 1;
			d = sqrt((pts[a].x - pts[b].x) * (pts[a].x - pts[b].x) +
				 (pts[a].y - pts[b].y) * (pts[a].y - pts[b].y) +
				 (pts[a].z - pts[b].z) * (pts[a].z - pts[b].z));
			if (!isfinite(d))
				continue;
			len[v * 4 + (size_t)k] = d;
			if (k < 2)
				all[n_all++] = d;
		}
	}
	if (n_all) {
		rep->spacing = kth_smallest(all, n_all, n_all / 2);
	}
	if (factor > 0) {
		/*
		 * The minimum of each pair's window, separably: along the
		 * rows into rmin, then down the columns into all (free now).
		 * It bounds the window's median from below, so a pair within
		 * factor of it is not cut, and most need no window at all.
		 */
		double *wmn = all;

		for (v = 0; v < W * H; v++) {
			const long c0 = (long)(v % W), ca = c0 > LBL_WIN ? c0 - LBL_WIN : 0;
			const long cb = c0 + LBL_WIN < (long)W ? c0 + LBL_WIN : (long)W - 1;

			for (k = 0; k < 4; k++) {
				double m = INFINITY;
				long c;

				for (c = ca; c <= cb; c++) {
					const double e = len[(v - (size_t)(c0 - c)) * 4 + (size_t)k];

					m = e >= 0 && e < m ? e : m;
				}
				rmin[v * 4 + (size_t)k] = m;
			}
		}
		for (v = 0; v < W * H; v++) {
			const long r0 = (long)(v / W), ra = r0 > LBL_WIN ? r0 - LBL_WIN : 0;
			const long rb = r0 + LBL_WIN < (long)H ? r0 + LBL_WIN : (long)H - 1;

			for (k = 0; k < 4; k++) {
				double m = INFINITY;
				long r;

				for (r = ra; r <= rb; r++) {
					const double e = rmin[((size_t)r * W + v % W) * 4 + (size_t)k];

					m = e < m ? e : m;
				}
				wmn[v * 4 + (size_t)k] = m;
			}
		}
		for (v = 0; v < W * H; v++) {
			long c0 = (long)(v % W), r0 = (long)(v / W);

			for (k = 0; k < 4; k++) {
				double d = len[v * 4 + (size_t)k];
				const long ra = r0 > LBL_WIN ? r0 - LBL_WIN : 0;
				const long rb = r0 + LBL_WIN < (long)H ? r0 + LBL_WIN : (long)H - 1;
				const long ca = c0 > LBL_WIN ? c0 - LBL_WIN : 0;
				const long cb = c0 + LBL_WIN < (long)W ? c0 + LBL_WIN : (long)W - 1;
				size_t nw = 0;
				long r, c;

				if (d < 0 || !(d > factor * wmn[v * 4 + (size_t)k]))
					continue;
				/* the window, clipped to the grid */
				for (r = ra; r <= rb; r++)
					for (c = ca; c <= cb; c++) {
						const double e = len[((size_t)r * W + (size_t)c) * 4 + (size_t)k];

						if (e >= 0)
							win[nw++] = e;
					}
				if (d > factor * lbl_median(win, nw)) {
					g->ok[v * 4 + (size_t)k] = 0;
					rep->n_cut++;
				}
			}
		}
	}
	free(len);
	free(all);
	free(rmin);
	return 0;
}

/* Are the lattice vertices a and b (8-neighbours) adjacent in 3-D? */
static int lbl_adjacent(const lbl_grid *g, size_t a, size_t b)
{
	long dc = (long)(b % g->W) - (long)(a % g->W);
	long dr = (long)(b / g->W) - (long)(a / g->W);
	int k;

	if (dr < 0 || (dr == 0 && dc < 0)) {
		size_t t = a;

		a = b;
		b = t;
		dc = -dc;
		dr = -dr;
	}
	for (k = 0; k < 4; k++)
		if (fwd_dc[k] == dc && fwd_dr[k] == dr)
			return g->ok[a * 4 + (size_t)k];
	return 0;
}

/*
 * The part of lattice cell `k` (corner order k, k+1, k+W+1, k+W) that
 * belongs to the region: 0 none, 1 the square (four corners, four adjacent
 * sides), 2 + i the triangle of the other three corners when corner i is
 * left out (its three sides adjacent; of two such triangles the one with
 * the shorter diagonal in 3-D).
 */
static int lbl_cell(const lbl_grid *g, const surf_point *pts, size_t k)
{
	size_t cn[4] = { k, k + 1, k + g->W + 1, k + g->W };
	int have[4], n = 0, i, best = 0;
	double best_d = INFINITY;

	for (i = 0; i < 4; i++) {
		have[i] = g->occ[cn[i]] != UINT32_MAX;
		n += have[i];
	}
	if (n < 3)
		return 0;
	if (n == 4 && lbl_adjacent(g, cn[0], cn[1]) &&
	    lbl_adjacent(g, cn[1], cn[2]) && lbl_adjacent(g, cn[2], cn[3]) &&
	    lbl_adjacent(g, cn[3], cn[0]))
		return 1;
	for (i = 0; i < 4; i++) {
		size_t a = cn[(i + 1) % 4], b = cn[(i + 2) % 4], c = cn[(i + 3) % 4];
		const surf_point *p, *q;
		double d;

		if (n == 3 && have[i])
			continue;
		if (!lbl_adjacent(g, a, b) || !lbl_adjacent(g, b, c) ||
		    !lbl_adjacent(g, c, a))
			continue;
		p = &pts[g->occ[a]];
		q = &pts[g->occ[c]];
		d = (p->x - q->x) * (p->x - q->x) + (p->y - q->y) * (p->y - q->y) +
		    (p->z - q->z) * (p->z - q->z);
		if (!best || d < best_d) {
			best = 2 + i;
			best_d = d;
		}
	}
	return best;
}

/* The corners of cell k's part `code` (lbl_cell), counter-clockwise. */
static int lbl_cell_corners(const lbl_grid *g, size_t k, int code,
			    size_t have[4])
{
	size_t cn[4] = { k, k + 1, k + g->W + 1, k + g->W };
	int i, n = 0;

	if (!code)
		return 0;
	for (i = 0; i < 4; i++)
		if (code != 2 + i && g->occ[cn[i]] != UINT32_MAX)
			have[n++] = cn[i];
	return n;
}

static size_t uf_find(size_t *par, size_t a)
{
	while (par[a] != a) {
		par[a] = par[par[a]];
		a = par[a];
	}
	return a;
}

static void uf_join(size_t *par, size_t a, size_t b)
{
	a = uf_find(par, a);
	b = uf_find(par, b);
	if (a != b)
		par[a < b ? b : a] = a < b ? a : b;
}

int surf_boundary_from_labels(const surf_point *pts, const int32_t *labels,
			      size_t n_pts, uint32_t *out, size_t cap,
			      size_t *n_out)
{
	return surf_boundary_from_labels_ex(pts, labels, n_pts, NULL, out, cap,
					    n_out, NULL);
}

int surf_boundary_from_labels_ex(const surf_point *pts, const int32_t *labels,
				 size_t n_pts, const surf_labels_opts *opts,
				 uint32_t *out, size_t cap, size_t *n_out,
				 surf_labels_report *report)
{
	int32_t rmin = INT32_MAX, rmax = -1, cmin = INT32_MAX, cmax = -1;
	uint32_t *occ = NULL;
	unsigned char *cnt = NULL; /* per vertex and direction: cell edges */
	unsigned char *cell = NULL, *inpoly = NULL;
	size_t *par = NULL, *csize = NULL;
	int32_t *vr = NULL, *vc = NULL;
	size_t W, H, k, n_lab = 0, m = 0, guard, root = 0;
	long sr = -1, sc = -1;
	int rc, sd = -1;
	double factor = SURF_LABELS_JUMP_FACTOR;
	surf_labels_report rep_local, *rep = report ? report : &rep_local;
	lbl_grid g = { 0 };
	bnd_slabs sl;

	memset(rep, 0, sizeof(*rep));
	if (opts && opts->jump_factor != 0)
		factor = opts->jump_factor;
	*n_out = 0;
	if (n_pts > UINT32_MAX - 1 || !(factor < 0 || factor >= 1))
		return -EINVAL;
	for (k = 0; k < n_pts; k++) {
		int32_t r = labels[2 * k], c = labels[2 * k + 1];

		if (r < 0 && c < 0)
			continue;
		if (r < 0 || c < 0 || r > LBL_MAX || c > LBL_MAX)
			return SURF_E_INDEX;
		if (!isfinite(pts[k].x) || !isfinite(pts[k].y))
			return SURF_E_NONFINITE;
		n_lab++;
		rmin = r < rmin ? r : rmin;
		rmax = r > rmax ? r : rmax;
		cmin = c < cmin ? c : cmin;
		cmax = c > cmax ? c : cmax;
	}
	if (n_lab < 3)
		return SURF_E_TOO_FEW;
	/* one vertex of margin all round keeps the walk inside the array */
	W = (size_t)(cmax - cmin) + 3;
	H = (size_t)(rmax - rmin) + 3;
	if (W * H > 64 * n_lab + 65536)
		return -EINVAL; /* labels far too sparse for a lattice */
	rc = -ENOMEM;
	occ = malloc(W * H * sizeof(*occ));
	cnt = calloc(W * H * 8, 1);
	cell = calloc(W * H, 1);
	par = malloc(W * H * sizeof(*par));
	csize = calloc(W * H, sizeof(*csize));
	g.ok = malloc(W * H * 4);
	vr = malloc((8 * n_lab + 8) * sizeof(*vr));
	vc = malloc((8 * n_lab + 8) * sizeof(*vc));
	if (!occ || !cnt || !cell || !par || !csize || !g.ok || !vr || !vc)
		goto out;
	for (k = 0; k < W * H; k++) {
		occ[k] = UINT32_MAX;
		par[k] = k;
	}
	for (k = 0; k < n_pts; k++) {
		int32_t r = labels[2 * k], c = labels[2 * k + 1];
		size_t v;

		if (r < 0)
			continue;
		v = (size_t)(r - rmin + 1) * W + (size_t)(c - cmin + 1);
		rc = SURF_E_DUPLICATE;
		if (occ[v] != UINT32_MAX)
			goto out;
		occ[v] = (uint32_t)k;
	}
	g.W = W;
	g.H = H;
	g.occ = occ;
	rc = lbl_jumps(&g, pts, factor, rep);
	if (rc < 0)
		goto out;
	/* the region's cells; their corners joined into connected pieces */
	for (k = 0; k + W + 1 < W * H; k++) {
		size_t have[4];
		int n, i;

		if (k % W == W - 1)
			continue;
		cell[k] = (unsigned char)lbl_cell(&g, pts, k);
		n = lbl_cell_corners(&g, k, cell[k], have);
		for (i = 1; i < n; i++)
			uf_join(par, have[0], have[i]);
	}
	for (k = 0; k < W * H; k++)
		if (occ[k] != UINT32_MAX)
			csize[uf_find(par, k)]++;
	/* the largest piece (most points in a cell) is the subject */
	for (k = 0; k < W * H; k++)
		if (csize[k] > 1 && (csize[k] > csize[root] || csize[root] < 2))
			root = k;
	for (k = 0; k < W * H; k++)
		if (csize[k] > 1 && k != root)
			rep->n_pieces_dropped++;
	/* cell edges of the largest piece, counter-clockwise in (col, row) */
	for (k = 0; k + W + 1 < W * H; k++) {
		size_t have[4];
		int n, i;

		if (k % W == W - 1)
			continue;
		n = lbl_cell_corners(&g, k, cell[k], have);
		if (!n || uf_find(par, have[0]) != root)
			continue;
		for (i = 0; i < n; i++) {
			size_t a = have[i], b = have[(i + 1) % n];
			int d = dir_of((int)(b % W) - (int)(a % W),
				       (int)(b / W) - (int)(a / W));

			cnt[a * 8 + (size_t)d]++;
		}
	}
	/* start: the lowest, then leftmost, vertex with a boundary edge */
	for (k = 0; k < W * H && sd < 0; k++) {
		int d;

		for (d = 0; d < 8; d++) {
			size_t b;

			if (!cnt[k * 8 + (size_t)d])
				continue;
			b = (size_t)((long)k + dir_dc[d] + dir_dr[d] * (long)W);
			if (cnt[b * 8 + (size_t)((d + 4) % 8)])
				continue;
			sr = (long)(k / W);
			sc = (long)(k % W);
			sd = d; /* the first counter-clockwise from +col */
			break;
		}
	}
	rc = SURF_E_COLLINEAR;
	if (sd < 0)
		goto out;
	{
		long r = sr, c = sc;
		int d = sd;

		guard = 8 * W * H + 8;
		do {
			size_t v;
			int back, t, nd = -1;

			rc = SURF_E_BOUNDARY;
			if (m >= 8 * n_lab + 8)
				goto out;
			vr[m] = (int32_t)r;
			vc[m] = (int32_t)c;
			m++;
			r += dir_dr[d];
			c += dir_dc[d];
			v = (size_t)r * W + (size_t)c;
			/* the rightmost boundary edge out of v */
			back = (d + 4) % 8;
			for (t = 1; t <= 8; t++) {
				int e = (back + t) % 8;
				size_t b;

				if (!cnt[v * 8 + (size_t)e])
					continue;
				b = (size_t)((long)v + dir_dc[e] + dir_dr[e] * (long)W);
				if (cnt[b * 8 + (size_t)((e + 4) % 8)])
					continue;
				nd = e;
				break;
			}
			rc = SURF_E_BOUNDARY;
			if (nd < 0 || !guard--)
				goto out;
			d = nd;
		} while (!(r == sr && c == sc && d == sd));
	}
	/* split off the loops at a vertex met twice, keep the larger */
	for (;;) {
		size_t i, j = 0, found = 0;

		for (i = 0; i < m && !found; i++)
			for (j = i + 1; j < m; j++)
				if (vr[i] == vr[j] && vc[i] == vc[j]) {
					found = 1;
					break;
				}
		if (!found)
			break;
		i--;
		if (fabs(lattice_area(vr + i, vc + i, j - i)) >
		    fabs(lattice_area(vr, vc, m)) / 2) {
			memmove(vr, vr + i, (j - i) * sizeof(*vr));
			memmove(vc, vc + i, (j - i) * sizeof(*vc));
			m = j - i;
		} else {
			memmove(vr + i, vr + j, (m - j) * sizeof(*vr));
			memmove(vc + i, vc + j, (m - j) * sizeof(*vc));
			m -= j - i;
		}
	}
	rc = SURF_E_CAPACITY;
	if (m > cap)
		goto out;
	for (k = 0; k < m; k++)
		out[k] = occ[(size_t)vr[k] * W + (size_t)vc[k]];
	/* counter-clockwise in x-y whatever the lattice's handedness */
	{
		double a = 0;

		for (k = 0; k < m; k++) {
			const surf_point *p = &pts[out[k]], *q = &pts[out[(k + 1) % m]];

			a += p->x * q->y - q->x * p->y;
		}
		if (a < 0)
			reverse(out, 0, m - 1);
	}
	rc = surf_boundary_check(pts, n_pts, out, m, NULL, NULL);
	if (rc < 0)
		goto out;
	/* labelled points the polygon leaves out (the pieces cut off) */
	rc = -ENOMEM;
	inpoly = calloc(n_pts, 1);
	if (!inpoly)
		goto out;
	for (k = 0; k < m; k++)
		inpoly[out[k]] = 1;
	if (slabs_build(&sl, pts, out, m) < 0) {
		slabs_free(&sl);
		goto out;
	}
	for (k = 0; k < n_pts; k++)
		if (labels[2 * k] >= 0 && !inpoly[k] &&
		    slabs_classify(&sl, pts, out, m, (uint32_t)k) < 0)
			rep->n_left_out++;
	slabs_free(&sl);
	*n_out = m;
	rc = 0;
out:
	free(occ);
	free(cnt);
	free(cell);
	free(par);
	free(csize);
	free(g.ok);
	free(inpoly);
	free(vr);
	free(vc);
	return rc;
}
