/*
 * Coincident (x, y) point detection by hashing the coordinates' bits
 * (expected O(n)). The thesis (3.3.2, 5.2) notes that coincident points make
 * the triangulation loop forever; they are found before it starts.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "surface/internal.h"
#include "surface/surface.h"

static uint64_t bits_of(double v)
{
	uint64_t b;

	if (v == 0.0)
		v = 0.0; /* -0.0 and +0.0 coincide */
	memcpy(&b, &v, sizeof(b));
	return b;
}

static uint64_t point_hash(double x, double y)
{
	uint64_t h = bits_of(x) * 0x9E3779B97F4A7C15ull;

	h ^= bits_of(y) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
	h ^= h >> 31;
	h *= 0xBF58476D1CE4E5B9ull;
	h ^= h >> 29;
	return h;
}

size_t surf_dedup(const surf_point *pts, size_t n, const uint8_t *skip,
		  uint32_t *table, size_t tmask, uint32_t *dup_of)
{
	size_t n_dups = 0;

	for (size_t i = 0; i <= tmask; i++)
		table[i] = SURF_NONE;
	for (size_t i = 0; i < n; i++) {
		size_t slot;

		dup_of[i] = SURF_NONE;
		if (skip && skip[i])
			continue;
		slot = (size_t)point_hash(pts[i].x, pts[i].y) & tmask;
		for (;;) {
			uint32_t j = table[slot];

			if (j == SURF_NONE) {
				table[slot] = (uint32_t)i;
				break;
			}
			if (pts[j].x == pts[i].x && pts[j].y == pts[i].y) {
				dup_of[i] = j;
				n_dups++;
				break;
			}
			slot = (slot + 1) & tmask;
		}
	}
	return n_dups;
}

int surf_points_find_duplicates(const surf_point *pts, size_t n_pts,
				surf_dup *out, size_t cap, size_t *n_out)
{
	uint32_t *table = NULL, *dup_of = NULL;
	size_t tsize, n_dups, k = 0;
	int ret = 0;

	if (!n_out || (n_pts && !pts) || (cap && !out))
		return -EINVAL;
	*n_out = 0;
	if (n_pts == 0)
		return 0;
	if (n_pts >= UINT32_MAX)
		return -EINVAL;
	for (size_t i = 0; i < n_pts; i++)
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y))
			return SURF_E_NONFINITE;

	tsize = surf_pow2(2 * n_pts);
	table = malloc(tsize * sizeof(*table));
	if (!table)
		return -ENOMEM;
	dup_of = malloc(n_pts * sizeof(*dup_of));
	if (!dup_of) {
		ret = -ENOMEM;
		goto err_free_table;
	}
	n_dups = surf_dedup(pts, n_pts, NULL, table, tsize - 1, dup_of);
	for (size_t i = 0; i < n_pts && k < cap; i++) {
		if (dup_of[i] == SURF_NONE)
			continue;
		out[k].dropped = (uint32_t)i;
		out[k].kept = dup_of[i];
		k++;
	}
	*n_out = n_dups;
	free(dup_of);
err_free_table:
	free(table);
	return ret;
}
