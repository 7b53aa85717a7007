#include "validate.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NONE UINT32_MAX

static int fail(char *msg, size_t len, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, len, fmt, ap);
	va_end(ap);
	return -1;
}

static const surf_point *g_pts;

static int cmp_xy(const void *a, const void *b)
{
	const surf_point *p = &g_pts[*(const uint32_t *)a];
	const surf_point *q = &g_pts[*(const uint32_t *)b];

	if (p->x != q->x)
		return p->x < q->x ? -1 : 1;
	if (p->y != q->y)
		return p->y < q->y ? -1 : 1;
	return 0;
}

/* Indices of the distinct non-excluded points, sorted by (x, y). */
static uint32_t *distinct_sorted(const surf_point *pts, size_t n,
				 const uint8_t *ex, size_t *n_out)
{
	uint32_t *idx = malloc((n + 1) * sizeof(*idx));
	size_t k = 0, d = 0;

	if (!idx)
		return NULL;
	for (size_t i = 0; i < n; i++)
		if (!ex || !ex[i])
			idx[k++] = (uint32_t)i;
	g_pts = pts;
	qsort(idx, k, sizeof(*idx), cmp_xy);
	for (size_t i = 0; i < k; i++)
		if (d == 0 || cmp_xy(&idx[d - 1], &idx[i]) != 0)
			idx[d++] = idx[i];
	*n_out = d;
	return idx;
}

size_t val_count_distinct(const surf_point *pts, size_t n_pts,
			  const uint8_t *excluded)
{
	size_t d = 0;
	uint32_t *idx = distinct_sorted(pts, n_pts, excluded, &d);

	free(idx);
	return d;
}

static double orient(const surf_point *a, const surf_point *b,
		     const surf_point *c)
{
	double pa[2] = { a->x, a->y }, pb[2] = { b->x, b->y },
	       pc[2] = { c->x, c->y };

	return surf_orient2d(pa, pb, pc);
}

/* Hull with collinear boundary points, CCW; returns its length. */
static size_t hull(const surf_point *pts, const uint32_t *s, size_t n,
		   uint32_t *h)
{
	size_t k = 0;

	if (n < 3) {
		for (size_t i = 0; i < n; i++)
			h[i] = s[i];
		return n;
	}
	for (size_t i = 0; i < n; i++) {
		while (k >= 2 &&
		       orient(&pts[h[k - 2]], &pts[h[k - 1]], &pts[s[i]]) < 0)
			k--;
		h[k++] = s[i];
	}
	for (size_t i = n - 1, t = k + 1; i-- > 0;) {
		while (k >= t &&
		       orient(&pts[h[k - 2]], &pts[h[k - 1]], &pts[s[i]]) < 0)
			k--;
		h[k++] = s[i];
	}
	return k - 1;
}

size_t val_hull_count(const surf_point *pts, size_t n_pts,
		      const uint8_t *excluded)
{
	size_t d = 0, k;
	uint32_t *s = distinct_sorted(pts, n_pts, excluded, &d);
	uint32_t *h = malloc((2 * d + 2) * sizeof(*h));

	k = hull(pts, s, d, h);
	free(s);
	free(h);
	return k;
}

typedef struct edge {
	uint64_t key;
	uint32_t opp; /* the triangle's third vertex */
} edge;

static int cmp_edge(const void *a, const void *b)
{
	uint64_t x = ((const edge *)a)->key, y = ((const edge *)b)->key;

	return x < y ? -1 : x > y;
}

static const edge *edge_find(const edge *e, size_t n, uint64_t key)
{
	size_t lo = 0, hi = n;

	while (lo < hi) {
		size_t mid = (lo + hi) / 2;

		if (e[mid].key < key)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < n && e[lo].key == key ? &e[lo] : NULL;
}

static long double area2(const surf_point *a, const surf_point *b,
			 const surf_point *c, const surf_point *o)
{
	long double ax = (long double)a->x - o->x, ay = (long double)a->y - o->y;
	long double bx = (long double)b->x - o->x, by = (long double)b->y - o->y;
	long double cx = (long double)c->x - o->x, cy = (long double)c->y - o->y;

	return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Crossing number with exact orientation: 1 inside, 0 outside, 2 on. */
static int point_in_poly(const surf_point *pts, const uint32_t *poly, size_t m,
			 const surf_point *p)
{
	int inside = 0;

	for (size_t i = 0; i < m; i++) {
		const surf_point *a = &pts[poly[i]], *b = &pts[poly[(i + 1) % m]];
		double o = orient(a, b, p);

		if (o == 0 && fmin(a->x, b->x) <= p->x &&
		    p->x <= fmax(a->x, b->x) && fmin(a->y, b->y) <= p->y &&
		    p->y <= fmax(a->y, b->y))
			return 2;
		if ((a->y > p->y) != (b->y > p->y)) {
			/* crossing to the right of p? */
			if ((b->y > a->y) ? o > 0 : o < 0)
				inside ^= 1;
		}
	}
	return inside;
}

int val_check(const surf_point *pts, size_t n_pts, const surf_tri *tris,
	      size_t n_tris, const val_opts *o, char *msg, size_t msg_len)
{
	static const val_opts none;
	const uint8_t *ex;
	edge *e = NULL;
	uint32_t *next = NULL, *dist = NULL, *h = NULL;
	uint8_t *used = NULL;
	size_t ne = 3 * n_tris, nb = 0, nd = 0, nh = 0, nv = 0;
	long double area = 0, want = 0;
	int ret = -1;

	if (!o)
		o = &none;
	ex = o->excluded;
	e = malloc((ne + 1) * sizeof(*e));
	next = malloc((n_pts + 1) * sizeof(*next));
	used = calloc(n_pts + 1, 1);
	if (!e || !next || !used) {
		fail(msg, msg_len, "out of memory");
		goto out;
	}
	for (size_t i = 0; i < n_pts; i++)
		next[i] = NONE;

	/* 1. indices, exclusion, counter-clockwise */
	for (size_t t = 0; t < n_tris; t++) {
		const uint32_t *v = tris[t].v;

		for (int k = 0; k < 3; k++) {
			if (v[k] >= n_pts) {
				fail(msg, msg_len, "tri %zu: index %u", t, v[k]);
				goto out;
			}
			if (ex && ex[v[k]]) {
				fail(msg, msg_len, "tri %zu uses excluded %u", t,
				     v[k]);
				goto out;
			}
			used[v[k]] = 1;
			e[3 * t + k].key = (uint64_t)v[k] << 32 | v[(k + 1) % 3];
			e[3 * t + k].opp = v[(k + 2) % 3];
		}
		if (!(orient(&pts[v[0]], &pts[v[1]], &pts[v[2]]) > 0)) {
			fail(msg, msg_len, "tri %zu (%u %u %u) not CCW", t, v[0],
			     v[1], v[2]);
			goto out;
		}
		area += area2(&pts[v[0]], &pts[v[1]], &pts[v[2]], &pts[v[0]]);
	}

	/* 2. each directed edge once; pairing; local Delaunay */
	qsort(e, ne, sizeof(*e), cmp_edge);
	for (size_t i = 1; i < ne; i++)
		if (e[i].key == e[i - 1].key) {
			fail(msg, msg_len, "directed edge %u->%u used twice",
			     (unsigned)(e[i].key >> 32), (unsigned)e[i].key);
			goto out;
		}
	for (size_t i = 0; i < ne; i++) {
		uint32_t a = (uint32_t)(e[i].key >> 32), b = (uint32_t)e[i].key;
		const edge *r = edge_find(e, ne, (uint64_t)b << 32 | a);

		if (!r) {
			if (next[a] != NONE) {
				fail(msg, msg_len, "boundary not a simple cycle at %u",
				     a);
				goto out;
			}
			next[a] = b;
			nb++;
			continue;
		}
		if (o->check_delaunay && a < b) {
			const surf_point *pa = &pts[a], *pb = &pts[b];
			const surf_point *pc = &pts[e[i].opp], *pd = &pts[r->opp];
			double A[2] = { pa->x, pa->y }, B[2] = { pb->x, pb->y };
			double C[2] = { pc->x, pc->y }, D[2] = { pd->x, pd->y };

			if (surf_incircle(A, B, C, D) > 0) {
				fail(msg, msg_len,
				     "edge %u-%u not locally Delaunay (%u, %u)", a,
				     b, e[i].opp, r->opp);
				goto out;
			}
		}
	}
	/* the boundary is one cycle */
	if (nb) {
		size_t steps = 0;
		uint32_t start = NONE, x;

		for (size_t i = 0; i < n_pts && start == NONE; i++)
			if (next[i] != NONE)
				start = (uint32_t)i;
		x = start;
		do {
			x = next[x];
			steps++;
		} while (x != NONE && x != start && steps <= nb);
		if (x != start || steps != nb) {
			fail(msg, msg_len, "boundary is not one cycle (%zu of %zu)",
			     steps, nb);
			goto out;
		}
	}
	for (size_t i = 0; i < n_pts; i++)
		nv += used[i];

	if (!o->poly) {
		/* 3. unconstrained: hull, count, coverage, area */
		size_t d = 0;

		dist = distinct_sorted(pts, n_pts, ex, &d);
		h = malloc((2 * d + 2) * sizeof(*h));
		if (!dist || !h) {
			fail(msg, msg_len, "out of memory");
			goto out;
		}
		nd = d;
		nh = hull(pts, dist, d, h);
		if (nv != nd) {
			fail(msg, msg_len, "%zu vertices used, %zu distinct", nv,
			     nd);
			goto out;
		}
		if (nb != nh) {
			fail(msg, msg_len, "%zu boundary edges, hull has %zu", nb,
			     nh);
			goto out;
		}
		if (n_tris != 2 * nd - 2 - nh) {
			fail(msg, msg_len, "%zu triangles, want 2n-2-h = %zu",
			     n_tris, 2 * nd - 2 - nh);
			goto out;
		}
		for (size_t i = 0; i + 2 < nh; i++)
			want += area2(&pts[h[0]], &pts[h[i + 1]], &pts[h[i + 2]],
				      &pts[h[0]]);
		if ((double)nd * (double)nb <= 5e7) {
			for (size_t a = 0; a < n_pts; a++) {
				if (next[a] == NONE)
					continue;
				for (size_t k = 0; k < nd; k++)
					if (orient(&pts[a], &pts[next[a]],
						   &pts[dist[k]]) < 0) {
						fail(msg, msg_len,
						     "boundary edge %zu->%u has %u to its outside",
						     a, next[a], dist[k]);
						goto out;
					}
			}
		}
	} else {
		/* 3'. constrained: boundary = polygon, coverage, count, area */
		size_t steps = 0, m = o->n_poly;

		for (size_t i = 0; i < m; i++) {
			uint32_t p = o->poly[i], q = o->poly[(i + 1) % m];
			uint32_t x = p;

			while (x != q) {
				uint32_t y = x < n_pts ? next[x] : NONE;

				if (y == NONE ||
				    orient(&pts[p], &pts[q], &pts[y]) != 0 ||
				    steps > nb) {
					fail(msg, msg_len,
					     "polygon segment %u->%u not an edge chain of the output",
					     p, q);
					goto out;
				}
				x = y;
				steps++;
			}
			want += area2(&pts[o->poly[0]], &pts[p], &pts[q],
				      &pts[o->poly[0]]);
		}
		if (steps != nb) {
			fail(msg, msg_len, "%zu boundary edges, polygon chain %zu",
			     nb, steps);
			goto out;
		}
		for (size_t i = 0; i < n_pts; i++) {
			int in;

			if (ex && ex[i])
				continue;
			in = point_in_poly(pts, o->poly, m, &pts[i]);
			if (!in && used[i]) {
				fail(msg, msg_len, "outside point %zu used", i);
				goto out;
			}
		}
		dist = distinct_sorted(pts, n_pts, ex, &nd);
		if (!dist) {
			fail(msg, msg_len, "out of memory");
			goto out;
		}
		{
			size_t n_in = 0;

			for (size_t k = 0; k < nd; k++)
				if (point_in_poly(pts, o->poly, m, &pts[dist[k]]))
					n_in++;
			if (nv != n_in) {
				fail(msg, msg_len,
				     "%zu vertices used, %zu distinct points inside/on",
				     nv, n_in);
				goto out;
			}
		}
		if (n_tris != 2 * nv - 2 - nb) {
			fail(msg, msg_len, "%zu triangles, want 2n-2-b = %zu",
			     n_tris, 2 * nv - 2 - nb);
			goto out;
		}
	}
	if (fabsl(area - want) > 1e-9L * fabsl(want)) {
		fail(msg, msg_len, "area %.17Lg, region %.17Lg", area, want);
		goto out;
	}
	ret = 0;
out:
	free(e);
	free(next);
	free(used);
	free(dist);
	free(h);
	return ret;
}
