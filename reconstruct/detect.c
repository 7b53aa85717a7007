/*
 * reconstruct: dot detection on `dots - ambient`.
 *
 * 1. Background and noise per tile (median and MAD of a sparse sample),
 *    interpolated bilinearly into a per-pixel threshold.
 * 2. One pass over the rows: pixels above threshold become runs, joined
 *    into 8-connected components by union-find; component statistics.
 * 3. Rejection by area, peak and shape (the axes of the second moments).
 * 4. Sub-pixel centroid: an adaptive Gaussian-weighted centroid (the
 *    weight's width follows the dot's, the step is the one that makes a
 *    Gaussian dot converge to its centre), on the window minus the median
 *    of a ring around it. Symmetric dots give unbiased centres whatever
 *    the background slope within the window.
 * 5. The reference marker: the dot whose flux stands out most against the
 *    median flux of its neighbours.
 */
#include "reconstruct/internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

typedef float rec_v4f __attribute__((vector_size(16)));
typedef int32_t rec_v4i __attribute__((vector_size(16)));

#define SELECT_SMALL 64

/*
 * The k-th smallest of n <= SELECT_SMALL values by counting ranks, four
 * comparisons at a time: no data-dependent branch to mispredict, which
 * on the short lists of detection (rings, neighbours) costs more than
 * the O(n^2) comparisons.
 */
static float select_small(const float *a, size_t n, size_t k)
{
	rec_v4f v[SELECT_SMALL / 4];
	const size_t nv = (n + 3) / 4;
	size_t i, j;

	for (j = 0; j < nv; j++)
		v[j] = (rec_v4f){ INFINITY, INFINITY, INFINITY, INFINITY };
	memcpy(v, a, n * sizeof(*a));
	for (i = 0; i < n; i++) {
		const rec_v4f x = { a[i], a[i], a[i], a[i] };
		rec_v4i lt = { 0, 0, 0, 0 }, eq = { 0, 0, 0, 0 };
		int32_t nlt, neq;

		for (j = 0; j < nv; j++) {
			/* comparisons give -1 (true) or 0 per lane */
			lt -= v[j] < x;
			eq -= v[j] == x;
		}
		nlt = lt[0] + lt[1] + lt[2] + lt[3];
		neq = eq[0] + eq[1] + eq[2] + eq[3];
		if (a[i] == INFINITY) /* the padding counted as equal */
			neq -= (int32_t)(4 * nv - n);
		if ((size_t)nlt <= k && k < (size_t)(nlt + neq))
			return a[i];
	}
	return a[k]; /* NaN among the values: no order */
}

static inline uint32_t fbits(float f)
{
	uint32_t u;

	memcpy(&u, &f, sizeof(u));
	return u;
}

static inline float bitsf(uint32_t u)
{
	float f;

	memcpy(&f, &u, sizeof(f));
	return f;
}

/*
 * Moves the elements of a[lo, hi) for which `less` holds to the front,
 * by masks instead of branches; returns where the rest begins.
 */
#define PARTITION(a, lo, hi, less, out)                                       \
	do {                                                                  \
		size_t i_, j_ = (lo);                                         \
		for (i_ = (lo); i_ < (hi); i_++) {                            \
			const float v = (a)[i_];                              \
			const uint32_t m = -(uint32_t)(less);                 \
			const uint32_t vb = fbits(v), wb = fbits((a)[j_]);    \
			(a)[i_] = bitsf((wb & m) | (vb & ~m));                \
			(a)[j_] = bitsf((vb & m) | (wb & ~m));                \
			j_ += m & 1;                                          \
		}                                                             \
		(out) = j_;                                                   \
	} while (0)

/*
 * The k-th smallest of a[0, n) (reordering a): quickselect whose
 * partitions (less than the pivot, equal, greater) are branch-free, down
 * to a short range for select_small; the classic quickselect only if the
 * values have no order (NaN).
 */
float rec_select(float *a, size_t n, size_t k)
{
	size_t lo = 0, hi = n - 1;

	if (n <= SELECT_SMALL)
		return select_small(a, n, k);
	{
		size_t l = 0, h = n;

		while (h - l > SELECT_SMALL) {
			float x = a[l], y = a[l + (h - l) / 2], z = a[h - 1], p;
			size_t j, e;

			/* pivot: the median of three */
			p = x < y ? (y < z ? y : x < z ? z : x) : (x < z ? x : y < z ? z : y);
			PARTITION(a, l, h, v < p, j);
			if (k < j) {
				h = j;
				continue;
			}
			PARTITION(a, j, h, v == p, e);
			if (k < e)
				return p;
			if (e == l)
				break; /* no progress: NaN */
			l = e;
		}
		if (h - l <= SELECT_SMALL)
			return select_small(a + l, h - l, k - l);
	}

	while (lo < hi) {
		float pivot = a[lo + (hi - lo) / 2];
		size_t i = lo, j = hi;

		while (i <= j) {
			while (a[i] < pivot)
				i++;
			while (a[j] > pivot)
				j--;
			if (i <= j) {
				float t = a[i];

				a[i] = a[j];
				a[j] = t;
				i++;
				if (j == 0)
					break;
				j--;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			break;
	}
	return a[k];
}

/* Pixel access on either depth. */
static inline float px_diff(const cvw_image *d, const cvw_image *a, int x,
			    int y)
{
	if (d->depth == 8) {
		const uint8_t *pd = (const uint8_t *)d->data + (size_t)y * d->stride;
		float v = pd[x];

		if (a) {
			const uint8_t *pa = (const uint8_t *)a->data +
					    (size_t)y * a->stride;
			v -= pa[x];
		}
		return v;
	} else {
		const uint16_t *pd = (const uint16_t *)((const uint8_t *)d->data +
							(size_t)y * d->stride);
		float v = pd[x];

		if (a) {
			const uint16_t *pa = (const uint16_t *)((const uint8_t *)a->data +
								(size_t)y * a->stride);
			v -= pa[x];
		}
		return v;
	}
}

/*
 * Threshold mask of row y as bits (bit x % 64 of word x / 64): dots -
 * ambient above the integer threshold (T16 for 8-bit frames, T32 for
 * 16-bit ones). The hot loop of detection: 8-bit rows go 16 pixels at a
 * time in SSE2 (16-bit differences, one compare, one movemask).
 */
static void row_mask(const cvw_image *d, const cvw_image *a, int y, int w,
		     const struct rec_work *wk, uint64_t *m)
{
	const int16_t *T16 = wk->thr_i16;
	const int32_t *T32 = wk->thr_int;
	const uint8_t *T8 = wk->thr_fast ? wk->thr_u8 : NULL;
	int x = 0;

	memset(m, 0, (((size_t)w + 63) / 64) * sizeof(*m));
	if (d->depth == 8) {
		const uint8_t *pd = (const uint8_t *)d->data + (size_t)y * d->stride;
		const uint8_t *pa = a ? (const uint8_t *)a->data + (size_t)y * a->stride : NULL;
#ifdef __SSE2__
		const __m128i zero = _mm_setzero_si128();

		/*
		 * Thresholds T in [0, 254] (T8 = T + 1): d - a > T exactly
		 * when the saturated d - a is at least T + 1 (where d <= a
		 * it saturates to 0, below every T + 1), so 16 pixels take
		 * one subtraction and one compare in bytes.
		 */
		for (; T8 && x + 64 <= w; x += 64) {
			uint64_t word = 0;
			int k;

			/* a whole word of the mask, 16 pixels at a time */
			for (k = 0; k < 64; k += 16) {
				__m128i vd = _mm_loadu_si128((const __m128i *)(pd + x + k));
				__m128i df = pa ? _mm_subs_epu8(vd, _mm_loadu_si128(
								       (const __m128i *)(pa + x + k))) :
						vd;
				__m128i t1 = _mm_loadu_si128((const __m128i *)(T8 + x + k));
				__m128i ge = _mm_cmpeq_epi8(_mm_max_epu8(df, t1), df);

				word |= (uint64_t)(unsigned)_mm_movemask_epi8(ge) << k;
			}
			m[x >> 6] = word;
		}
		for (; x + 16 <= w; x += 16) {
			__m128i vd = _mm_loadu_si128((const __m128i *)(pd + x));
			__m128i va = pa ? _mm_loadu_si128((const __m128i *)(pa + x)) : zero;
			__m128i lo = _mm_sub_epi16(_mm_unpacklo_epi8(vd, zero),
						   _mm_unpacklo_epi8(va, zero));
			__m128i hi = _mm_sub_epi16(_mm_unpackhi_epi8(vd, zero),
						   _mm_unpackhi_epi8(va, zero));
			__m128i tlo = _mm_loadu_si128((const __m128i *)(T16 + x));
			__m128i thi = _mm_loadu_si128((const __m128i *)(T16 + x + 8));
			__m128i gt = _mm_packs_epi16(_mm_cmpgt_epi16(lo, tlo),
						     _mm_cmpgt_epi16(hi, thi));
			uint64_t bits = (uint64_t)(unsigned)_mm_movemask_epi8(gt);

			/* x is a multiple of 16: the 16 bits stay in one word */
			m[x >> 6] |= bits << (x & 63);
		}
#endif
		for (; x < w; x++)
			if ((int32_t)pd[x] - (pa ? (int32_t)pa[x] : 0) > T16[x])
				m[x >> 6] |= (uint64_t)1 << (x & 63);
	} else {
		const uint16_t *pd = (const uint16_t *)((const uint8_t *)d->data +
							(size_t)y * d->stride);
		const uint16_t *pa = a ? (const uint16_t *)((const uint8_t *)a->data +
							    (size_t)y * a->stride) : NULL;
#ifdef __SSE2__
		/*
		 * Thresholds T >= 0: d - a > T exactly when the saturated
		 * d - a exceeds min(T, 65535) as unsigned words (compared
		 * signed, both offset by 0x8000), 8 pixels at a time
		 */
		const __m128i bias = _mm_set1_epi16((int16_t)0x8000);

		for (; wk->thr_fast && x + 64 <= w; x += 64) {
			uint64_t word = 0;
			int k;

			for (k = 0; k < 64; k += 16) {
				__m128i d0 = _mm_loadu_si128((const __m128i *)(pd + x + k));
				__m128i d1 = _mm_loadu_si128((const __m128i *)(pd + x + k + 8));
				__m128i t0 = _mm_loadu_si128((const __m128i *)(wk->thr_w16 + x + k));
				__m128i t1 = _mm_loadu_si128((const __m128i *)(wk->thr_w16 + x + k + 8));
				__m128i g0, g1;

				if (pa) {
					d0 = _mm_subs_epu16(d0, _mm_loadu_si128(
								    (const __m128i *)(pa + x + k)));
					d1 = _mm_subs_epu16(d1, _mm_loadu_si128(
								    (const __m128i *)(pa + x + k + 8)));
				}
				g0 = _mm_cmpgt_epi16(_mm_xor_si128(d0, bias), t0);
				g1 = _mm_cmpgt_epi16(_mm_xor_si128(d1, bias), t1);
				word |= (uint64_t)(unsigned)_mm_movemask_epi8(
						_mm_packs_epi16(g0, g1)) << k;
			}
			m[x >> 6] = word;
		}
#endif
		for (; x < w; x++)
			if ((int32_t)pd[x] - (pa ? (int32_t)pa[x] : 0) > T32[x])
				m[x >> 6] |= (uint64_t)1 << (x & 63);
	}
}

/*
 * Median and median absolute deviation (unscaled) of n integer values
 * counted in hist[0..510] (bin b holds the value base + b; the bins below
 * lo are empty): the same values as selecting them, without the
 * selection's unpredictable branches.
 */
static void hist_median_mad(const uint16_t *hist, size_t n, int lo, int base,
			    float *med, float *mad)
{
	const size_t k = n / 2;
	size_t c = 0;
	int b, r;

	for (b = lo; b < 510; b++) {
		c += hist[b];
		if (c > k)
			break;
	}
	/* the k-th smallest |v - med|: the least r holding more than k values */
	c = hist[b];
	for (r = 0; c <= k && r < 511; ) {
		r++;
		c += (b - r >= 0 ? hist[b - r] : 0) + (b + r <= 510 ? hist[b + r] : 0);
	}
	*med = (float)(b + base);
	*mad = (float)r;
}

/* The tiles' interpolation weights along x, the same for every frame. */
void rec_xlerp(rec_session *s)
{
	const int T = s->tile;
	int x;

	for (x = 0; x < s->w; x++) {
		double fx = (x + 0.5) / T - 0.5;
		int t0 = rec_ifloor(fx);
		double f = fx - t0;

		if (t0 < 0) {
			s->xl_ta[x] = s->xl_tb[x] = 0;
			f = 0;
		} else if (t0 >= s->ntx - 1) {
			s->xl_ta[x] = s->xl_tb[x] = s->ntx - 1;
			f = 0;
		} else {
			s->xl_ta[x] = t0;
			s->xl_tb[x] = t0 + 1;
		}
		s->xl_f[x] = f;
	}
}

/*
 * Background and noise of the tiles in rows [ty0, ty1) of tiles, then
 * their rows interpolated along x (samp: scratch of a tile's samples).
 */
static void background(rec_session *s, const cvw_image *d, const cvw_image *a,
		       int ty0, int ty1, float *samp)
{
	const int T = s->tile, step = T >= 64 ? T / 12 : 2;
	int tx, ty, x, y;

	for (ty = ty0; ty < ty1; ty++) {
		for (tx = 0; tx < s->ntx; tx++) {
			int x0 = tx * T, y0 = ty * T;
			int x1 = x0 + T < s->w ? x0 + T : s->w;
			int y1 = y0 + T < s->h ? y0 + T : s->h;
			size_t n = 0, i;
			float med, mad;

			if (d->depth == 8) {
				uint16_t hist[511] = { 0 };
				int lo = 510;

				for (y = y0 + step / 2; y < y1; y += step) {
					const uint8_t *pd = (const uint8_t *)d->data +
							    (size_t)y * d->stride;
					const uint8_t *pa = a ? (const uint8_t *)a->data +
								(size_t)y * a->stride :
							      NULL;

					for (x = x0 + step / 2; x < x1; x += step, n++) {
						const int b = 255 + pd[x] - (pa ? pa[x] : 0);

						hist[b]++;
						lo = b < lo ? b : lo;
					}
				}
				if (!n) {
					lo = 255 + (int)px_diff(d, a, x0, y0);
					hist[lo]++;
					n++;
				}
				hist_median_mad(hist, n, lo, -255, &med, &mad);
			} else {
				float vlo = INFINITY, vhi = -INFINITY;

				for (y = y0 + step / 2; y < y1; y += step)
					for (x = x0 + step / 2; x < x1; x += step) {
						const float v = px_diff(d, a, x, y);

						samp[n++] = v;
						vlo = v < vlo ? v : vlo;
						vhi = v > vhi ? v : vhi;
					}
				if (!n)
					vlo = vhi = samp[n++] = px_diff(d, a, x0, y0);
				if (vhi - vlo <= 510) {
					/* the samples (integers) within 511 bins: counted */
					uint16_t hist[511] = { 0 };

					for (i = 0; i < n; i++)
						hist[(int)(samp[i] - vlo)]++;
					hist_median_mad(hist, n, 0, (int)vlo, &med, &mad);
				} else {
					med = rec_select(samp, n, n / 2);
					for (i = 0; i < n; i++)
						samp[i] = fabsf(samp[i] - med);
					mad = rec_select(samp, n, n / 2);
				}
			}
			mad *= 1.4826f;
			if (mad < s->o.min_noise)
				mad = (float)s->o.min_noise;
			s->tile_bg[ty * s->ntx + tx] = med;
			s->tile_sig[ty * s->ntx + tx] = mad;
		}
	}
	/* Along x: linear between tile centres, constant beyond (rec_xlerp) */
	for (ty = ty0; ty < ty1; ty++) {
		for (x = 0; x < s->w; x++) {
			const int ta = s->xl_ta[x], tb = s->xl_tb[x];
			const double f = s->xl_f[x];
			float bg, sg;

			bg = (float)((1 - f) * s->tile_bg[ty * s->ntx + ta] +
				     f * s->tile_bg[ty * s->ntx + tb]);
			sg = (float)((1 - f) * s->tile_sig[ty * s->ntx + ta] +
				     f * s->tile_sig[ty * s->ntx + tb]);
			s->bg_rows[(size_t)ty * s->w + x] = bg;
			s->thr_rows[(size_t)ty * s->w + x] =
				bg + (float)s->o.thresh_sigma * sg;
		}
	}
}

/* Job k of the background pass: its share of the rows of tiles. */
static void background_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	size_t t0, t1;

	rec_share(s, k, (size_t)s->nty, &t0, &t1);
	background(s, s->fd, s->fa, (int)t0, (int)t1, s->work[k].samp);
}

/* Interpolation weights along y for row y: rows ta, tb, fraction f. */
static void ylerp(const rec_session *s, int y, int *ta, int *tb, float *f)
{
	double fy = (y + 0.5) / s->tile - 0.5;
	int t0 = rec_ifloor(fy);

	if (t0 < 0) {
		*ta = *tb = 0;
		*f = 0;
	} else if (t0 >= s->nty - 1) {
		*ta = *tb = s->nty - 1;
		*f = 0;
	} else {
		*ta = t0;
		*tb = t0 + 1;
		*f = (float)(fy - t0);
	}
}

/* The background at column x between tile rows ta and tb (ylerp's weights). */
static inline float bg_lerp(const rec_session *s, int ta, int tb, float f, int x)
{
	return (1 - f) * s->bg_rows[(size_t)ta * s->w + x] +
	       f * s->bg_rows[(size_t)tb * s->w + x];
}

static float bg_at(const rec_session *s, int x, int y)
{
	int ta, tb;
	float f;

	ylerp(s, y, &ta, &tb, &f);
	return bg_lerp(s, ta, tb, f, x);
}

static float sig_at(const rec_session *s, int x, int y)
{
	int tx = x / s->tile, ty = y / s->tile;

	return s->tile_sig[ty * s->ntx + tx];
}

static int32_t uf_find(struct rec_run *r, int32_t i)
{
	while (r[i].parent != i) {
		r[i].parent = r[r[i].parent].parent;
		i = r[i].parent;
	}
	return i;
}

static void uf_union(struct rec_run *r, int32_t a, int32_t b)
{
	a = uf_find(r, a);
	b = uf_find(r, b);
	if (a < b)
		r[b].parent = a;
	else if (b < a)
		r[a].parent = b;
}

/*
 * The sums of run r ([x0, x1] of row y of an 8-bit frame, background bg)
 * in integers, when every pixel of it lies above bg (as it does but for
 * a run at the threshold's edge): returns 1, or 0 to leave it to the
 * general loop. The same values as adding pixel by pixel, but for the
 * rounding of the sums.
 */
static int run_sums8(struct rec_run *r, const cvw_image *d, const cvw_image *a,
		     int y, int x0, int x1, float bg)
{
	const uint8_t *pd = (const uint8_t *)d->data + (size_t)y * d->stride;
	const uint8_t *pa = a ? (const uint8_t *)a->data + (size_t)y * a->stride : NULL;
	int64_t S = 0, SX = 0, SXX = 0;
	int vmax = -256, vmin = 256, px = x0, x;
	double n, X, XX;

	for (x = x0; x <= x1; x++) {
		const int v = (int)pd[x] - (pa ? (int)pa[x] : 0);

		S += v;
		SX += (int64_t)v * x;
		SXX += (int64_t)v * x * x;
		if (v > vmax) {
			vmax = v;
			px = x;
		}
		vmin = v < vmin ? v : vmin;
	}
	if (!((float)vmin - bg > 0))
		return 0;
	/* n, the sums of x and of x^2 over the run, in closed form */
	n = x1 - x0 + 1;
	X = 0.5 * n * ((double)x0 + x1);
	XX = ((double)x1 * (x1 + 1) * (2.0 * x1 + 1) -
	      (double)(x0 - 1) * x0 * (2.0 * x0 - 1)) / 6;
	r->sum = (double)S - n * bg;
	r->sx = (double)SX - X * bg;
	r->sxx = (double)SXX - XX * bg;
	r->peak = (float)vmax - bg;
	r->px = px;
	return 1;
}

/*
 * A run [x0, x1] of row y in band w: a new union-find node, joined with
 * the runs of the previous row it touches (8-connected). *p is the first
 * run of the previous row that can touch this one or a later one; prev1
 * is the end of that row's runs.
 */
static int run_add(rec_session *s, struct rec_work *w, const cvw_image *d,
		   const cvw_image *a, int y, int x0, int x1, float bg, size_t *p,
		   size_t prev1)
{
	struct rec_run *r;
	int32_t me;
	size_t q;

	if (w->n_runs >= w->run_room)
		return -1;
	me = (int32_t)(w->run0 + w->n_runs++);
	r = &s->runs[me];
	r->y = y;
	r->x0 = x0;
	r->x1 = x1;
	r->parent = me;
	if (d->depth != 8 || !run_sums8(r, d, a, y, x0, x1, bg)) {
		/* the run's sums while its pixels are at hand */
		double sum = 0, sx = 0, sxx = 0;
		float peak = -1e30f;
		int px = x0, x;

		for (x = x0; x <= x1; x++) {
			float v = px_diff(d, a, x, y) - bg;

			if (v > peak) {
				peak = v;
				px = x;
			}
			if (v > 0) {
				sum += v;
				sx += v * x;
				sxx += (double)v * x * x;
			}
		}
		r->sum = sum;
		r->sx = sx;
		r->sxx = sxx;
		r->peak = peak;
		r->px = px;
	}
	while (*p < prev1 && s->runs[*p].x1 < x0 - 1)
		(*p)++;
	for (q = *p; q < prev1 && s->runs[q].x0 <= x1 + 1; q++)
		uf_union(s->runs, (int32_t)q, me);
	return 0;
}

/*
 * The 8-bit thresholds of the current rows as bytes T + 1 (row_mask's
 * byte path), if every one lies in [0, 254]; thr_fast says whether.
 */
static void thr_bytes(struct rec_work *wk, int w)
{
	int x = 0, lo = 0, hi = 254;

#ifdef __SSE2__
	{
		const __m128i one = _mm_set1_epi16(1);
		__m128i vlo = _mm_set1_epi16(0), vhi = _mm_set1_epi16(254);

		for (; x + 16 <= w; x += 16) {
			__m128i t0 = _mm_loadu_si128((const __m128i *)(wk->thr_i16 + x));
			__m128i t1 = _mm_loadu_si128((const __m128i *)(wk->thr_i16 + x + 8));

			vlo = _mm_min_epi16(vlo, _mm_min_epi16(t0, t1));
			vhi = _mm_max_epi16(vhi, _mm_max_epi16(t0, t1));
			_mm_storeu_si128((__m128i *)(wk->thr_u8 + x),
					 _mm_packus_epi16(_mm_add_epi16(t0, one),
							  _mm_add_epi16(t1, one)));
		}
		/* the lanes' extremes: min/max of 8 shorts by halving */
		vlo = _mm_min_epi16(vlo, _mm_srli_si128(vlo, 8));
		vlo = _mm_min_epi16(vlo, _mm_srli_si128(vlo, 4));
		vlo = _mm_min_epi16(vlo, _mm_srli_si128(vlo, 2));
		vhi = _mm_max_epi16(vhi, _mm_srli_si128(vhi, 8));
		vhi = _mm_max_epi16(vhi, _mm_srli_si128(vhi, 4));
		vhi = _mm_max_epi16(vhi, _mm_srli_si128(vhi, 2));
		lo = (int16_t)_mm_cvtsi128_si32(vlo);
		hi = (int16_t)_mm_cvtsi128_si32(vhi);
	}
#endif
	for (; x < w; x++) {
		const int t = wk->thr_i16[x];

		lo = t < lo ? t : lo;
		hi = t > hi ? t : hi;
		wk->thr_u8[x] = (uint8_t)(t < 0 ? 0 : t > 254 ? 255 : t + 1);
	}
	wk->thr_fast = lo >= 0 && hi <= 254;
}

/*
 * The 16-bit thresholds of the current rows as row_mask's offset words
 * (min(T, 65535) ^ 0x8000), if every one is at least 0; thr_fast says
 * whether.
 */
static void thr_words(struct rec_work *wk, int w)
{
	int x, ok = 1;

	for (x = 0; x < w; x++) {
		const int32_t t = wk->thr_int[x];

		ok &= t >= 0;
		wk->thr_w16[x] = (uint16_t)((t > 65535 ? 65535 : t < 0 ? 0 : t) ^ 0x8000);
	}
	wk->thr_fast = ok;
}

/*
 * Threshold pass over the rows [wk->y0, wk->y1) of band wk: its runs and
 * their union-find (runs[wk->run0, ...)). wk->full: out of room.
 */
static void segment(rec_session *s, struct rec_work *wk, const cvw_image *d,
		    const cvw_image *a)
{
	const int w = s->w, nw = (w + 63) / 64;
	size_t prev0 = wk->run0, prev1 = wk->run0; /* runs of the previous row */
	int y, x, ta, tb;
	float f;

	wk->n_runs = 0;
	wk->full = 0;
	wk->thr_fast = 0;
	for (y = wk->y0; y < wk->y1; y++) {
		const float *A, *B;
		size_t cur0 = wk->run0 + wk->n_runs, p = prev0;
		int wi, ba, bb, ret;
		float fb;

		ylerp(s, y, &ba, &bb, &fb); /* the background's weights at this row */

		if (y % 8 == 0 || y == wk->y0) {
			/* the threshold interpolated at this band of 8 rows */
			const int yb = y & ~7;

			ylerp(s, yb < s->h - 4 ? yb + 4 : yb, &ta, &tb, &f);
			A = s->thr_rows + (size_t)ta * w;
			B = s->thr_rows + (size_t)tb * w;
			x = 0;
#ifdef __SSE2__
			if (d->depth == 8) {
				/*
				 * 8 at a time; 8-bit differences lie in
				 * [-255, 255], so saturating at 16 bits loses
				 * nothing
				 */
				const __m128 vf = _mm_set1_ps(f), vg = _mm_set1_ps(1 - f);
				const __m128 lim = _mm_set1_ps(1e9f), nlim = _mm_set1_ps(-1e9f);

				for (; x + 8 <= w; x += 8) {
					__m128i q[2];
					int j;

					for (j = 0; j < 2; j++) {
						__m128 t = _mm_add_ps(_mm_mul_ps(vg, _mm_loadu_ps(A + x + 4 * j)),
								      _mm_mul_ps(vf, _mm_loadu_ps(B + x + 4 * j)));
						__m128i ti;

						t = _mm_max_ps(_mm_min_ps(t, lim), nlim);
						ti = _mm_cvttps_epi32(t);
						/* floor: one less where truncation went up */
						q[j] = _mm_add_epi32(ti, _mm_castps_si128(
									 _mm_cmplt_ps(t, _mm_cvtepi32_ps(ti))));
					}
					_mm_storeu_si128((__m128i *)(wk->thr_i16 + x),
							 _mm_packs_epi32(q[0], q[1]));
				}
			}
#endif
			for (; x < w; x++) {
				float t = (1 - f) * A[x] + f * B[x];
				int32_t ti;

				t = t > 1e9f ? 1e9f : t < -1e9f ? -1e9f : t;
				ti = (int32_t)t;
				ti -= t < (float)ti; /* floor */
				wk->thr_int[x] = ti;
				wk->thr_i16[x] = (int16_t)(ti > 32767 ? 32767 :
							  ti < -32768 ? -32768 : ti);
			}
			if (d->depth == 8)
				thr_bytes(wk, w);
			else
				thr_words(wk, w);
		}
		row_mask(d, a, y, w, wk, wk->mask);
		for (wi = 0; wi < nw; wi++) {
			uint64_t word = wk->mask[wi];

			while (word) {
				int b0 = __builtin_ctzll(word), x0 = wi * 64 + b0, x1;
				uint64_t rest = ~word & (~(uint64_t)0 << b0);

				if (rest) {
					int b1 = __builtin_ctzll(rest);

					x1 = wi * 64 + b1;
					word &= ~(uint64_t)0 << b1;
				} else {
					/* the run goes on into the next words */
					int wj = wi + 1;

					while (wj < nw && wk->mask[wj] == ~(uint64_t)0)
						wj++;
					if (wj < nw) {
						int b1 = __builtin_ctzll(~wk->mask[wj]);

						x1 = wj * 64 + b1;
						wk->mask[wj] &= ~(uint64_t)0 << b1;
					} else {
						x1 = w;
					}
					word = 0;
					wi = wj - 1;
				}
				/* the background at the run's middle (bg_at) */
				ret = run_add(s, wk, d, a, y, x0, x1 - 1,
					      bg_lerp(s, ba, bb, fb, (x0 + x1 - 1) / 2),
					      &p, prev1);
				if (ret) {
					wk->full = 1;
					return;
				}
			}
		}
		prev0 = cur0;
		prev1 = wk->run0 + wk->n_runs;
	}
}

/*
 * Job k of the threshold pass: band k of rows (each band's runs have a
 * region of band_cap of their own, in band order, so run indices stay in
 * row order across bands).
 */
static void segment_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	struct rec_work *wk = &s->work[k];
	size_t y0, y1;

	rec_share(s, k, (size_t)s->h, &y0, &y1);
	wk->y0 = (int)y0;
	wk->y1 = (int)y1;
	wk->run0 = k * s->band_cap;
	wk->run_room = s->band_cap;
	segment(s, wk, s->fd, s->fa);
}

/*
 * The threshold pass in bands, then the unions across the bands' seams
 * (the runs of a band's first row with those of the last row above it).
 * The union-find keeps the lowest run index as each root, so components
 * and their order do not depend on the bands.
 */
static int segment_bands(rec_session *s, char *err, size_t err_len)
{
	unsigned k;

	rec_parallel(s, segment_job, s->n_work);
	for (k = 0; k < s->n_work; k++)
		if (s->work[k].full)
			break;
	if (k < s->n_work && s->n_work > 1) {
		/* a band too full for its share: the frame in one band */
		struct rec_work *wk = &s->work[0];

		wk->y0 = 0;
		wk->y1 = s->h;
		wk->run0 = 0;
		wk->run_room = s->run_cap;
		segment(s, wk, s->fd, s->fa);
		for (k = 1; k < s->n_work; k++)
			s->work[k].n_runs = 0;
	}
	s->n_runs = 0;
	for (k = 0; k < s->n_work; k++) {
		s->n_runs += s->work[k].n_runs;
		if (s->work[k].full || s->n_runs > s->run_cap) {
			snprintf(err, err_len,
				 "more than %zu above-threshold runs: not a dot frame, or the background is not flat",
				 s->run_cap);
			return REC_E_CAPACITY;
		}
	}
	for (k = 1; k < s->n_work; k++) {
		const struct rec_work *up = &s->work[k - 1], *wk = &s->work[k];
		size_t end = up->run0 + up->n_runs, p = end, i;

		/* the last row of the band above: its runs end its region */
		while (p > up->run0 && s->runs[p - 1].y == wk->y0 - 1)
			p--;
		for (i = wk->run0; i < wk->run0 + wk->n_runs &&
				   s->runs[i].y == wk->y0; i++) {
			const struct rec_run *r = &s->runs[i];
			size_t q;

			while (p < end && s->runs[p].x1 < r->x0 - 1)
				p++;
			for (q = p; q < end && s->runs[q].x0 <= r->x1 + 1; q++)
				uf_union(s->runs, (int32_t)q, (int32_t)i);
		}
	}
	return 0;
}

/* Run r added to component c's statistics. */
static inline void comp_add(struct rec_comp *c, const struct rec_run *r)
{
	if (r->x0 < c->xmin)
		c->xmin = r->x0;
	if (r->x1 > c->xmax)
		c->xmax = r->x1;
	if (r->y > c->ymax)
		c->ymax = r->y;
	c->area += r->x1 - r->x0 + 1;
	if (r->peak > c->peak) {
		c->peak = r->peak;
		c->px = r->px;
		c->py = r->y;
	}
	c->sum += r->sum;
	c->sx += r->sx;
	c->sy += r->sum * r->y;
	c->sxx += r->sxx;
	c->syy += r->sum * r->y * r->y;
	c->sxy += r->sx * r->y;
}

/*
 * The components, in three passes over the bands (each band's runs one
 * job) so that no job writes what another reads:
 *   roots: each run's root (run_aux), the band's number of roots;
 *   start: the band's components numbered from its comp0 in run order,
 *          each started at its root (whose parent becomes -1 - index);
 *   sums:  each run added to its component if the root is in the band;
 *          the others (components reaching down from a band above) are
 *          listed and added afterwards, in band and run order.
 * So every component gets its runs in run order, as in one pass: the
 * sums are the same bit for bit however many bands there are.
 */
static void comp_roots_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	struct rec_work *wk = &s->work[k];
	size_t i, n = 0;

	for (i = wk->run0; i < wk->run0 + wk->n_runs; i++) {
		int32_t j = (int32_t)i;

		while (s->runs[j].parent != j)
			j = s->runs[j].parent;
		s->run_aux[i] = j;
		n += j == (int32_t)i;
	}
	wk->n_roots = n;
}

static void comp_start_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	const struct rec_work *wk = &s->work[k];
	size_t i, n = wk->comp0;

	for (i = wk->run0; i < wk->run0 + wk->n_runs; i++) {
		struct rec_run *r = &s->runs[i];
		struct rec_comp *c = &s->comps[n];

		if (s->run_aux[i] != (int32_t)i)
			continue;
		memset(c, 0, sizeof(*c));
		c->xmin = r->x0;
		c->xmax = r->x1;
		c->ymin = r->y;
		c->ymax = r->y;
		c->peak = -1e30f;
		r->parent = -(int32_t)n - 1; /* the root marks its component */
		n++;
	}
}

static void comp_sum_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	struct rec_work *wk = &s->work[k];
	size_t i, m = 0;

	for (i = wk->run0; i < wk->run0 + wk->n_runs; i++) {
		const int32_t root = s->run_aux[i];
		const int32_t c = -s->runs[root].parent - 1;

		if ((size_t)root >= wk->run0) {
			comp_add(&s->comps[c], &s->runs[i]);
		} else {
			/* not a root: its parent is free to carry the component */
			s->runs[i].parent = -c - 1;
			s->run_aux[wk->run0 + m++] = (int32_t)i;
		}
	}
	wk->n_foreign = m;
}

/* Components: resolve roots, accumulate statistics. */
static size_t components(rec_session *s, int *overflow)
{
	size_t n = 0, m;
	unsigned b;

	*overflow = 0;
	rec_parallel(s, comp_roots_job, s->n_work);
	for (b = 0; b < s->n_work; b++) {
		s->work[b].comp0 = n;
		n += s->work[b].n_roots;
	}
	if (n > s->comp_cap) {
		*overflow = 1;
		return s->comp_cap;
	}
	rec_parallel(s, comp_start_job, s->n_work);
	rec_parallel(s, comp_sum_job, s->n_work);
	for (b = 1; b < s->n_work; b++)
		for (m = 0; m < s->work[b].n_foreign; m++) {
			const struct rec_run *r = &s->runs[s->run_aux[s->work[b].run0 + m]];

			comp_add(&s->comps[-r->parent - 1], r);
		}
	return n;
}

/*
 * e^x in four lanes for x <= 0 (below -87, e^-87 ~ 1.6e-38: nothing, as
 * a weight): 2^n p(r), n the nearest integer to x / ln 2, r = x - n ln 2
 * in two parts (Cody and Waite), p Cephes' polynomial for expf; relative
 * error about 2e-7, far below what the weights of a centroid need.
 */
static inline rec_v4f v4_exp(rec_v4f x)
{
	const rec_v4f lo = { -87.f, -87.f, -87.f, -87.f };
	rec_v4f r, z, p, nf;
	rec_v4i n;

#ifdef __SSE2__
	x = (rec_v4f)_mm_max_ps((__m128)x, (__m128)lo);
#else
	{
		const rec_v4i small = x < lo;

		x = (rec_v4f)(((rec_v4i)lo & small) | ((rec_v4i)x & ~small));
	}
#endif
	/* x / ln 2 - 1/2 truncated towards 0: the nearest integer (x <= 0) */
	n = __builtin_convertvector(x * 1.44269504088896341f - 0.5f, rec_v4i);
	nf = __builtin_convertvector(n, rec_v4f);
	r = x - nf * 0.693359375f;
	r = r - nf * -2.12194440e-4f;
	z = r * r;
	p = 1.9875691500e-4f * r + 1.3981999507e-3f;
	p = p * r + 8.3334519073e-3f;
	p = p * r + 4.1665795894e-2f;
	p = p * r + 1.6666665459e-1f;
	p = p * r + 5.0000001201e-1f;
	p = p * z + r + 1.0f;
	return p * (rec_v4f)((n + 127) << 23);
}

/*
 * w[k] = exp(-(t0 + k)^2 inv) for k < n, and 0 for n <= k < 4 nv (the
 * lanes past the window): a sampled Gaussian, four weights at a time.
 */
static inline void gauss_row(float t0, float inv, int n, int nv, float *w)
{
	rec_v4f k = { 0, 1, 2, 3 };
	int j;

	for (j = 0; j < nv; j++, k += 4) {
		const rec_v4f t = t0 + k;
		const rec_v4i in = k < (float)n;
		rec_v4f g = v4_exp(-(t * t) * inv);

		g = (rec_v4f)((rec_v4i)g & in);
		memcpy(w + 4 * j, &g, sizeof(g));
	}
}

static inline float v4_sum(rec_v4f v)
{
	return (v[0] + v[1]) + (v[2] + v[3]);
}

/*
 * A window row's stride: a whole number of 4-float vectors, 12 or 16
 * floats for the usual windows (up to 16 wide) so that their moments run
 * on registers.
 */
#define WIN_STRIDE(W) ((W) <= 12 ? 12 : (W) <= 16 ? 16 : ((W) + 3) & ~3)

/*
 * Background-subtracted window of radius R around (cx, cy) into win
 * (rows of WIN_STRIDE(2R + 1) floats, zero beyond the image; the lanes
 * of a row past the window's 2R + 1 may hold anything, their column
 * moments are never read), minus the Gaussian models of blended
 * neighbours (sub: n_sub quadruples u, v, amplitude, sigma).
 */
static void window_load(const rec_session *s, float *win, const cvw_image *d,
			const cvw_image *a, int cx, int cy, int R, double b,
			const double *sub, size_t n_sub)
{
	const int W = 2 * R + 1, WS = WIN_STRIDE(W);
	int x, y;
	size_t k;

#ifdef __SSE2__
	if (d->depth == 8 && W <= 16 && cx - R >= 0 && cy - R >= 0 &&
	    cy + R < s->h && cx - R + 16 <= s->w) {
		/*
		 * The usual window, inside the image, of an 8-bit frame: each
		 * row 16 differences at once (the lanes past the window hold
		 * pixels, not zeros: their column moments are never read)
		 */
		const __m128i z = _mm_setzero_si128();
		const __m128 vb = _mm_set1_ps((float)b);
		const uint8_t *pd = (const uint8_t *)d->data +
				    (size_t)(cy - R) * d->stride + (cx - R);
		const uint8_t *pa = a ? (const uint8_t *)a->data +
					(size_t)(cy - R) * a->stride + (cx - R) :
				      NULL;
		float *row = win;

		for (y = 0; y < W; y++, pd += d->stride, row += WS) {
			__m128i vd = _mm_loadu_si128((const __m128i *)pd);
			__m128i va = z, lo, hi;

			if (pa) {
				va = _mm_loadu_si128((const __m128i *)pa);
				pa += a->stride;
			}
			lo = _mm_sub_epi16(_mm_unpacklo_epi8(vd, z), _mm_unpacklo_epi8(va, z));
			hi = _mm_sub_epi16(_mm_unpackhi_epi8(vd, z), _mm_unpackhi_epi8(va, z));
			_mm_storeu_ps(row, _mm_sub_ps(_mm_cvtepi32_ps(_mm_srai_epi32(
							     _mm_unpacklo_epi16(lo, lo), 16)), vb));
			_mm_storeu_ps(row + 4, _mm_sub_ps(_mm_cvtepi32_ps(_mm_srai_epi32(
								 _mm_unpackhi_epi16(lo, lo), 16)), vb));
			_mm_storeu_ps(row + 8, _mm_sub_ps(_mm_cvtepi32_ps(_mm_srai_epi32(
								 _mm_unpacklo_epi16(hi, hi), 16)), vb));
			if (WS == 16)
				_mm_storeu_ps(row + 12, _mm_sub_ps(_mm_cvtepi32_ps(_mm_srai_epi32(
									  _mm_unpackhi_epi16(hi, hi), 16)), vb));
		}
		goto blended;
	}
	if (d->depth == 16 && W <= 16 && cx - R >= 0 && cy - R >= 0 &&
	    cy + R < s->h && cx - R + 16 <= s->w) {
		/*
		 * The same for a 16-bit frame: four differences at a time in
		 * 32-bit lanes (the lanes past the window hold pixels too)
		 */
		const __m128i z = _mm_setzero_si128();
		const __m128 vb = _mm_set1_ps((float)b);
		const uint8_t *pd = (const uint8_t *)d->data +
				    (size_t)(cy - R) * d->stride + 2 * (size_t)(cx - R);
		const uint8_t *pa = a ? (const uint8_t *)a->data +
					(size_t)(cy - R) * a->stride + 2 * (size_t)(cx - R) :
				      NULL;
		float *row = win;

		for (y = 0; y < W; y++, pd += d->stride, row += WS) {
			int j;

			for (j = 0; j < WS / 4; j++) {
				__m128i v = _mm_unpacklo_epi16(
					_mm_loadl_epi64((const __m128i *)(pd + 8 * j)), z);

				if (pa)
					v = _mm_sub_epi32(v, _mm_unpacklo_epi16(_mm_loadl_epi64(
									(const __m128i *)(pa + 8 * j)),
								z));
				_mm_storeu_ps(row + 4 * j, _mm_sub_ps(_mm_cvtepi32_ps(v), vb));
			}
			if (pa)
				pa += a->stride;
		}
		goto blended;
	}
#endif
	for (y = 0; y < W; y++) {
		int yy = cy - R + y;
		float *row = win + (size_t)y * WS;

		if (yy < 0 || yy >= s->h) {
			for (x = 0; x < WS; x++)
				row[x] = 0;
			continue;
		}
		{
			/* the part of the row inside the image, by depth */
			int x0 = cx - R < 0 ? R - cx : 0;
			int x1 = cx + R >= s->w ? s->w - 1 - (cx - R) : W - 1;
			const float fb = (float)b;

			x = 0;
			if (d->depth == 8) {
				const uint8_t *pd = (const uint8_t *)d->data +
						    (size_t)yy * d->stride + (cx - R);
				const uint8_t *pa = a ? (const uint8_t *)a->data +
							(size_t)yy * a->stride + (cx - R) :
						      NULL;
#ifdef __SSE2__
				if (x0 == 0 && W <= 16 && cx - R + 16 <= s->w) {
					/* 16 pixels at once, the lanes past the window zeroed below */
					const __m128i z = _mm_setzero_si128();
					const __m128 vb = _mm_set1_ps(fb);
					__m128i vd = _mm_loadu_si128((const __m128i *)pd);
					__m128i va = pa ? _mm_loadu_si128((const __m128i *)pa) : z;
					__m128i lo = _mm_sub_epi16(_mm_unpacklo_epi8(vd, z),
								   _mm_unpacklo_epi8(va, z));
					__m128i hi = _mm_sub_epi16(_mm_unpackhi_epi8(vd, z),
								   _mm_unpackhi_epi8(va, z));
					__m128i q[4];
					int j;

					q[0] = _mm_srai_epi32(_mm_unpacklo_epi16(lo, lo), 16);
					q[1] = _mm_srai_epi32(_mm_unpackhi_epi16(lo, lo), 16);
					q[2] = _mm_srai_epi32(_mm_unpacklo_epi16(hi, hi), 16);
					q[3] = _mm_srai_epi32(_mm_unpackhi_epi16(hi, hi), 16);
					for (j = 0; j < WS / 4; j++)
						_mm_storeu_ps(row + 4 * j,
							      _mm_sub_ps(_mm_cvtepi32_ps(q[j]), vb));
					/*
					 * the lanes past the window hold pixels, not
					 * zeros: their column moments are never read
					 */
					continue;
				}
#endif
				for (; x < x0; x++)
					row[x] = 0;
				for (; x <= x1; x++)
					row[x] = (float)((int)pd[x] - (pa ? (int)pa[x] : 0)) - fb;
			} else {
				const uint16_t *pd = (const uint16_t *)((const uint8_t *)d->data +
									(size_t)yy * d->stride) +
						     (cx - R);
				const uint16_t *pa = a ? (const uint16_t *)((const uint8_t *)a->data +
									    (size_t)yy * a->stride) +
							 (cx - R) :
						       NULL;

				for (; x < x0; x++)
					row[x] = 0;
				for (; x <= x1; x++)
					row[x] = (float)((int)pd[x] - (pa ? (int)pa[x] : 0)) - fb;
			}
			for (; x < WS; x++)
				row[x] = 0;
		}
	}
#ifdef __SSE2__
blended:
#endif
	for (k = 0; k < n_sub; k++) {
		const double *q = sub + 4 * k;
		double inv = 1.0 / (2 * q[3] * q[3]);

		for (y = 0; y < W; y++) {
			double dy = cy - R + y - q[1];
			float *row = win + (size_t)y * WS;

			if (dy * dy * inv > 12)
				continue;
			for (x = 0; x < W; x++) {
				double dx = cx - R + x - q[0];

				row[x] -= (float)(q[2] * exp(-(dx * dx + dy * dy) * inv));
			}
		}
	}
}

/*
 * The ring of pixels around (cx, cy) from rin to rout px, every other
 * pixel (a checkerboard), into w->ring; returns how many. The offsets
 * depend on rin and rout only through the integer bounds of dx^2 + dy^2
 * and the checkerboard's parity, so they are kept for the next dot (the
 * dots of a frame share one weight width, hence one ring).
 */
/* Offset (dx, dy) in the ring of rule (lo, hi, par) of ring_samples. */
static inline int ring_has(int dx, int dy, int lo, int hi, int par)
{
	int r2 = dx * dx + dy * dy;

	return ((dx + dy) & 1) == par && r2 >= lo && r2 <= hi;
}

static size_t ring_samples(const rec_session *s, struct rec_work *w,
			   const cvw_image *d, const cvw_image *a, int cx, int cy,
			   double rin, double rout)
{
	const int Rr = rec_iceil(rout);
	const int lo = rec_iceil(rin * rin), hi = rec_ifloor(rout * rout);
	/* the checkerboard: x - cx + y - cy has this parity */
	const int par = (Rr + cx + cy) & 1;
	const int inside = cx - Rr >= 0 && cy - Rr >= 0 && cx + Rr < s->w &&
			   cy + Rr < s->h;
	struct rec_ring *rg = &w->ring_set[(unsigned)((lo * 4 + (hi - lo) % 4) * 2 + par) %
					    REC_RING_CACHE];
	size_t n = 0, k;

	if (rg->lo != lo || rg->hi != hi || rg->rr != Rr || rg->par != par) {
		int dx, dy;

		rg->n = 0;
		rg->rr = -1;
		for (dy = -Rr; dy <= Rr && Rr <= REC_RING_R; dy++)
			for (dx = -Rr; dx <= Rr; dx++) {
				if (!ring_has(dx, dy, lo, hi, par))
					continue;
				if (rg->n == REC_RING_MAX) {
					dy = Rr + 1; /* too many: not kept */
					break;
				}
				rg->dx[rg->n] = (int8_t)dx;
				rg->dy[rg->n] = (int8_t)dy;
				rg->n++;
			}
		if (Rr <= REC_RING_R && rg->n < REC_RING_MAX) {
			rg->lo = lo;
			rg->hi = hi;
			rg->rr = Rr;
			rg->par = par;
		}
		rg->stride = 0;
	}
	if (rg->rr != Rr) {
		/* not a ring the table holds: straight from the box */
		int x, y;

		for (y = cy - Rr; y <= cy + Rr; y++)
			for (x = cx - Rr; x <= cx + Rr; x++) {
				if (!ring_has(x - cx, y - cy, lo, hi, par) ||
				    x < 0 || y < 0 || x >= s->w || y >= s->h ||
				    n >= s->ring_cap)
					continue;
				w->ring[n++] = px_diff(d, a, x, y);
			}
		return n;
	}
	if (inside && (d->depth == 8 || d->stride % 2 == 0) &&
	    (!a || a->stride == d->stride) &&
	    d->stride <= INT32_MAX / (REC_RING_R + 1)) {
		/*
		 * the usual case: offsets in the frames' rows (in pixels)
		 * kept with the ring
		 */
		const size_t row = d->depth == 8 ? d->stride : d->stride / 2;
		const uint8_t *rd = (const uint8_t *)d->data + (size_t)cy * d->stride;
		const uint8_t *ra = a ? (const uint8_t *)a->data + (size_t)cy * a->stride : NULL;

		if (rg->stride != row) {
			for (k = 0; k < (size_t)rg->n; k++)
				rg->off[k] = (int32_t)(rg->dy[k] * (ptrdiff_t)row + rg->dx[k]);
			rg->stride = row;
		}
		/* the samples, for pixels of the given type */
#define RING_GATHER(type)                                                            \
	do {                                                                         \
		const type *pd = (const type *)rd + cx;                              \
		const type *pa = ra ? (const type *)ra + cx : NULL;                  \
                                                                                     \
		if (pa)                                                              \
			for (k = 0; k < (size_t)rg->n; k++)                          \
				w->ring[k] = (float)((int)pd[rg->off[k]] -           \
						     (int)pa[rg->off[k]]);           \
		else                                                                 \
			for (k = 0; k < (size_t)rg->n; k++)                          \
				w->ring[k] = (float)pd[rg->off[k]];                  \
	} while (0)
		if (d->depth == 8)
			RING_GATHER(uint8_t);
		else
			RING_GATHER(uint16_t);
#undef RING_GATHER
		return (size_t)rg->n;
	}
	if (inside && d->depth == 8) {
		const uint8_t *pd = (const uint8_t *)d->data + (size_t)cy * d->stride + cx;
		const uint8_t *pa = a ? (const uint8_t *)a->data + (size_t)cy * a->stride + cx :
				      NULL;

		for (k = 0; k < (size_t)rg->n; k++) {
			ptrdiff_t od = (ptrdiff_t)rg->dy[k] * (ptrdiff_t)d->stride + rg->dx[k];
			int v = pd[od];

			if (pa)
				v -= pa[(ptrdiff_t)rg->dy[k] * (ptrdiff_t)a->stride + rg->dx[k]];
			w->ring[n++] = (float)v;
		}
		return n;
	}
	for (k = 0; k < (size_t)rg->n; k++) {
		int x = cx + rg->dx[k], y = cy + rg->dy[k];

		if (x < 0 || y < 0 || x >= s->w || y >= s->h)
			continue;
		w->ring[n++] = px_diff(d, a, x, y);
	}
	return n;
}

/*
 * The columns of a window (rows of 4 nv floats) weighted by wy, wy dy and
 * wy dy^2 (dy = y + y0), into c0, c1, c2 (4 nv floats each): the moment
 * loop of refine, inlined for each known nv so that the accumulators stay
 * in registers.
 */
static inline __attribute__((always_inline)) void
moment_cols(const float *win, int W, const int nv, const float *wy, float y0,
	    float *c0, float *c1, float *c2)
{
	rec_v4f A0[WIN_STRIDE(REC_WIN_MAX) / 4], A1[WIN_STRIDE(REC_WIN_MAX) / 4];
	rec_v4f A2[WIN_STRIDE(REC_WIN_MAX) / 4];
	int y, k;

	for (k = 0; k < nv; k++)
		A0[k] = A1[k] = A2[k] = (rec_v4f){ 0, 0, 0, 0 };
	for (y = 0; y < W; y++) {
		const float *row = win + (size_t)y * 4 * nv;
		const float dy = (float)y + y0;
		float f0, f1, f2;
		rec_v4f w0, w1, w2;

		if (wy[y] < 1e-6f)
			continue;
		f0 = wy[y];
		f1 = wy[y] * dy;
		f2 = wy[y] * dy * dy;
		w0 = (rec_v4f){ f0, f0, f0, f0 };
		w1 = (rec_v4f){ f1, f1, f1, f1 };
		w2 = (rec_v4f){ f2, f2, f2, f2 };
		for (k = 0; k < nv; k++) {
			rec_v4f r;

			memcpy(&r, row + 4 * k, sizeof(r));
			A0[k] += w0 * r;
			A1[k] += w1 * r;
			A2[k] += w2 * r;
		}
	}
	for (k = 0; k < nv; k++) {
		memcpy(c0 + 4 * k, &A0[k], sizeof(A0[k]));
		memcpy(c1 + 4 * k, &A1[k], sizeof(A1[k]));
		memcpy(c2 + 4 * k, &A2[k], sizeof(A2[k]));
	}
}

/*
 * moment_cols for windows of 12-float rows (the usual width, up to 11
 * pixels), its nine accumulators spelled out so that they stay in
 * registers.
 */
static inline void moment_cols3(const float *win, int W, const float *wy,
				float y0, float *c0, float *c1, float *c2)
{
	rec_v4f a0 = { 0, 0, 0, 0 }, a1 = a0, a2 = a0, b0 = a0, b1 = a0, b2 = a0;
	rec_v4f e0 = a0, e1 = a0, e2 = a0;
	int y;

	for (y = 0; y < W; y++) {
		const float *row = win + (size_t)y * 12;
		const float dy = (float)y + y0, f0 = wy[y], f1 = f0 * dy, f2 = f1 * dy;
		rec_v4f r0, r1, r2, w0, w1, w2;

		if (f0 < 1e-6f)
			continue;
		w0 = (rec_v4f){ f0, f0, f0, f0 };
		w1 = (rec_v4f){ f1, f1, f1, f1 };
		w2 = (rec_v4f){ f2, f2, f2, f2 };
		memcpy(&r0, row, sizeof(r0));
		memcpy(&r1, row + 4, sizeof(r1));
		memcpy(&r2, row + 8, sizeof(r2));
		a0 += w0 * r0;
		a1 += w0 * r1;
		a2 += w0 * r2;
		b0 += w1 * r0;
		b1 += w1 * r1;
		b2 += w1 * r2;
		e0 += w2 * r0;
		e1 += w2 * r1;
		e2 += w2 * r2;
	}
	memcpy(c0, &a0, sizeof(a0));
	memcpy(c0 + 4, &a1, sizeof(a1));
	memcpy(c0 + 8, &a2, sizeof(a2));
	memcpy(c1, &b0, sizeof(b0));
	memcpy(c1 + 4, &b1, sizeof(b1));
	memcpy(c1 + 8, &b2, sizeof(b2));
	memcpy(c2, &e0, sizeof(e0));
	memcpy(c2 + 4, &e1, sizeof(e1));
	memcpy(c2 + 8, &e2, sizeof(e2));
}

/*
 * Sub-pixel centroid by the adaptive Gaussian-weighted centroid (weights
 * separable, on a cached background-subtracted window). With fixed_sw > 0
 * the weight's width stays fixed_sw. Returns 0 and fills the dot, or -1 if
 * it does not converge to a positive blob.
 */
static int refine(const rec_session *s, struct rec_work *w,
		  const cvw_image *d, const cvw_image *a, double u0, double v0, double sig0, double fixed_sw,
		  float *bg_io, const double *sub, size_t n_sub, double *amp,
		  rec_dot *dot)
{
	double u = u0, v = v0, sw = fixed_sw > 0 ? fixed_sw : sig0, sd = sig0;
	const double step_done = n_sub ? 1e-3 : 0.05;
	double S0 = 0, b;
	float wx[WIN_STRIDE(REC_WIN_MAX)], wy[WIN_STRIDE(REC_WIN_MAX)], inv = 0;
	int it, R, W, cx = rec_iround(u0), cy = rec_iround(v0);

	if (sig0 > 6)
		sig0 = 6;
	/* local background: median of a ring outside the dot (once per dot) */
	if (!isnan(*bg_io)) {
		b = *bg_io;
	} else {
		double rin = 3.5 * (fixed_sw > 0 ? fmax(fixed_sw, sig0) : sig0) + 1.0;
		size_t n = ring_samples(s, w, d, a, cx, cy, rin, rin + 1.0);

		b = n ? rec_select(w->ring, n, n / 2) : bg_at(s, cx, cy);
		*bg_io = (float)b;
	}
	R = fixed_sw > 0 ? rec_iceil(3.0 * sw) : rec_iceil(3.0 * fmax(sw, sig0)) + 1;
	if (R > REC_WIN_R)
		R = REC_WIN_R;
	W = 2 * R + 1;
	window_load(s, w->win, d, a, cx, cy, R, b, sub, n_sub);

	for (it = 0; it < (fixed_sw > 0 ? 10 : 6); it++) {
		double S1x = 0, S1y = 0, Sxx = 0, Syy = 0;
		double M, du, dv;
		const int WS = WIN_STRIDE(W), nv = WS / 4;
		const float x0 = (float)(cx - R - u), y0 = (float)(cy - R - v);
		float c0[WIN_STRIDE(REC_WIN_MAX)], c1[WIN_STRIDE(REC_WIN_MAX)];
		float c2[WIN_STRIDE(REC_WIN_MAX)];
		rec_v4f s0 = { 0, 0, 0, 0 }, s1x = s0, sxx = s0, s1y = s0, syy = s0;
		rec_v4f dx = x0 + (rec_v4f){ 0, 1, 2, 3 };
		int j;

		if (it == 0 || fixed_sw <= 0)
			inv = (float)(1.0 / (2 * sw * sw)); /* changes only when it adapts */
		gauss_row(x0, inv, W, nv, wx);
		gauss_row(y0, inv, W, nv, wy);
		/*
		 * The weighted moments, separably: the window's columns
		 * weighted by wy, wy dy and wy dy^2 (4 columns at a time; the
		 * usual widths with their trip count known), then those
		 * columns weighted by wx, wx dx, wx dx^2.
		 */
		if (nv == 3)
			moment_cols3(w->win, W, wy, y0, c0, c1, c2);
		else
			moment_cols(w->win, W, nv, wy, y0, c0, c1, c2);
		/* wx is 0 past the window: the lanes there add nothing */
		for (j = 0; j < nv; j++, dx += 4) {
			rec_v4f vw, v0, v1, v2, t;

			memcpy(&vw, wx + 4 * j, sizeof(vw));
			memcpy(&v0, c0 + 4 * j, sizeof(v0));
			memcpy(&v1, c1 + 4 * j, sizeof(v1));
			memcpy(&v2, c2 + 4 * j, sizeof(v2));
			t = vw * v0;
			s0 += t;
			s1x += t * dx;
			sxx += t * dx * dx;
			s1y += vw * v1;
			syy += vw * v2;
		}
		{
			/* four of the sums at once: lanes of (s0 s1x sxx s1y) */
			const rec_v4f lo01 = __builtin_shuffle(s0, s1x, (rec_v4i){ 0, 4, 1, 5 });
			const rec_v4f hi01 = __builtin_shuffle(s0, s1x, (rec_v4i){ 2, 6, 3, 7 });
			const rec_v4f lo23 = __builtin_shuffle(sxx, s1y, (rec_v4i){ 0, 4, 1, 5 });
			const rec_v4f hi23 = __builtin_shuffle(sxx, s1y, (rec_v4i){ 2, 6, 3, 7 });
			const rec_v4f p01 = lo01 + hi01; /* s0 s1x s0 s1x partials */
			const rec_v4f p23 = lo23 + hi23;
			const rec_v4f q = __builtin_shuffle(p01, p23, (rec_v4i){ 0, 1, 4, 5 }) +
					  __builtin_shuffle(p01, p23, (rec_v4i){ 2, 3, 6, 7 });

			S0 = q[0];
			S1x = q[1];
			Sxx = q[2];
			S1y = q[3];
			Syy = v4_sum(syy);
		}
		if (S0 <= 0)
			return -1;
		/* second moment of the product Gaussian -> the dot's width */
		M = (Sxx + Syy) / (2 * S0) -
		    (S1x * S1x + S1y * S1y) / (2 * S0 * S0);
		if (M > 0 && M < 0.9 * sw * sw)
			sd = sqrt(M * sw * sw / (sw * sw - M));
		else if (M >= 0.9 * sw * sw)
			sd = 1.5 * sw;
		if (sd < 0.5)
			sd = 0.5;
		if (sd > 6)
			sd = 6;
		du = S1x / S0 * (sw * sw + sd * sd) / (sw * sw);
		dv = S1y / S0 * (sw * sw + sd * sd) / (sw * sw);
		if (du > 1)
			du = 1;
		if (du < -1)
			du = -1;
		if (dv > 1)
			dv = 1;
		if (dv < -1)
			dv = -1;
		u += du;
		v += dv;
		if (fabs(u - u0) > 3 + 2 * sig0 || fabs(v - v0) > 3 + 2 * sig0)
			return -1;
		/* keep the window centred on the dot */
		if (fabs(u - cx) > 1.5 || fabs(v - cy) > 1.5) {
			cx = rec_iround(u);
			cy = rec_iround(v);
			window_load(s, w->win, d, a, cx, cy, R, b, sub, n_sub);
		}
		/*
		 * Done. With a fixed width the step is the exact correction
		 * for a Gaussian dot: what a further step would add was
		 * measured on the fixtures at about 5 % of this one (RMS
		 * 0.0016 px after steps under 0.05 px), so a step that small
		 * ends it. Blended dots, whose neighbours' models move too,
		 * go on to 1e-3.
		 */
		if (fixed_sw > 0 ? fabs(du) < step_done && fabs(dv) < step_done :
				   fabs(du) < 0.01 && fabs(dv) < 0.01 &&
					   fabs(sd - sw) < 0.02)
			break;
		if (fixed_sw <= 0) {
			sw = sd;
			if (3.0 * sw + 2 > R) {
				R = rec_iceil(3.0 * sw) + 2;
				if (R > REC_WIN_R)
					R = REC_WIN_R;
				W = 2 * R + 1;
				window_load(s, w->win, d, a, cx, cy, R, b, sub, n_sub);
			}
		}
	}
	dot->u = u;
	dot->v = v;
	dot->sigma = sd;
	if (amp) {
		/* least-squares amplitude of a Gaussian of width sw */
		double w2 = 0;
		int x, y;

		for (y = 0; y < W; y++)
			for (x = 0; x < W; x++) {
				double dx = cx - R + x - u, dy = cy - R + y - v;
				double g = exp(-(dx * dx + dy * dy) / (2 * sw * sw));

				w2 += g * g;
			}
		*amp = w2 > 0 ? S0 / w2 : 0;
	}
	return 0;
}

/*
 * The separate dots of a component that may hold several (touching dots
 * at an occluding contour): local maxima above the peak threshold with a
 * real dip between each pair. Writes up to REC_MAX_BLEND positions and
 * peak values; returns how many (1 = a single dot).
 */
static size_t split_peaks(rec_session *s, const cvw_image *d, const cvw_image *a,
			  const struct rec_comp *c, double *pu, double *pv,
			  double *pk)
{
	struct peak { int x, y; float v; } cand[16];
	const float noise = sig_at(s, c->px, c->py);
	const float bg = bg_at(s, c->px, c->py);
	const float lo = fmaxf((float)s->o.peak_sigma * noise, 0.15f * c->peak);
	size_t nc = 0, n = 0, i, j;
	int x, y;

	for (y = c->ymin; y <= c->ymax; y++) {
		if (y < 1 || y >= s->h - 1)
			continue;
		for (x = c->xmin; x <= c->xmax; x++) {
			float v, q;
			int dx, dy, ok = 1;

			if (x < 1 || x >= s->w - 1)
				continue;
			v = px_diff(d, a, x, y) - bg;
			if (v < lo)
				continue;
			for (dy = -1; dy <= 1 && ok; dy++)
				for (dx = -1; dx <= 1; dx++) {
					if (!dx && !dy)
						continue;
					q = px_diff(d, a, x + dx, y + dy) - bg;
					/* ties: the first in scan order wins */
					if (q > v || (q == v && (dy < 0 || (dy == 0 && dx < 0)))) {
						ok = 0;
						break;
					}
				}
			if (!ok)
				continue;
			if (nc < 16) {
				cand[nc].x = x;
				cand[nc].y = y;
				cand[nc].v = v;
				nc++;
			}
		}
	}
	/* strongest first */
	for (i = 1; i < nc; i++)
		for (j = i; j > 0 && cand[j].v > cand[j - 1].v; j--) {
			struct peak t = cand[j];

			cand[j] = cand[j - 1];
			cand[j - 1] = t;
		}
	for (i = 0; i < nc && n < REC_MAX_BLEND; i++) {
		int ok = 1;

		for (j = 0; j < n && ok; j++) {
			double du = pu[j] - cand[i].x, dv = pv[j] - cand[i].y;
			double dist = hypot(du, dv), lowv = 1e30, vmin;
			int k, steps = rec_iceil(dist * 2);

			if (dist < 2.0) {
				ok = 0;
				break;
			}
			for (k = 1; k < steps; k++) {
				double t = (double)k / steps;
				int xx = rec_iround(cand[i].x + t * du);
				int yy = rec_iround(cand[i].y + t * dv);
				float q = px_diff(d, a, xx, yy) - bg;

				if (q < lowv)
					lowv = q;
			}
			vmin = fmin(cand[i].v, pk[j]);
			if (lowv > vmin - fmax(3 * noise, 0.2 * vmin))
				ok = 0;
		}
		if (!ok)
			continue;
		pu[n] = cand[i].x;
		pv[n] = cand[i].y;
		pk[n] = cand[i].v;
		n++;
	}
	return n ? n : 1;
}

/*
 * Touching dots (a group from split_peaks): each centroid on its window
 * minus the Gaussian models of the others, alternately, with the frame's
 * dot width. A member that fails gets amplitude NaN.
 */
static void refine_groups(rec_session *s, const cvw_image *d, const cvw_image *a,
			  size_t n)
{
	const double sw = s->sum.dot_sigma;
	double sub[4 * REC_MAX_BLEND];
	size_t i = 0;

	while (i < n) {
		size_t g0 = i, gn = 1, k, j, m;
		int it;

		if (s->dot_group[i] < 0) {
			i++;
			continue;
		}
		while (g0 + gn < n && s->dot_group[g0 + gn] == (int32_t)g0)
			gn++;
		for (it = 0; it < 6; it++)
			for (k = 0; k < gn; k++) {
				rec_dot t = s->dots[g0 + k];
				float bg = s->dot_bg[g0 + k];
				double amp;

				if (isnan(s->dot_amp[g0 + k]))
					continue;
				for (j = 0, m = 0; j < gn; j++) {
					if (j == k || isnan(s->dot_amp[g0 + j]))
						continue;
					sub[4 * m] = s->dots[g0 + j].u;
					sub[4 * m + 1] = s->dots[g0 + j].v;
					sub[4 * m + 2] = s->dot_amp[g0 + j];
					sub[4 * m + 3] = sw;
					m++;
				}
				if (refine(s, &s->work[0], d, a, t.u, t.v, sw, sw, &bg,
					   sub, m, &amp,
					   &t) || !(amp > 0)) {
					s->dot_amp[g0 + k] = NAN;
					continue;
				}
				s->dots[g0 + k].u = t.u;
				s->dots[g0 + k].v = t.v;
				s->dots[g0 + k].sigma = t.sigma;
				s->dot_bg[g0 + k] = bg;
				s->dot_amp[g0 + k] = amp;
			}
		i = g0 + gn;
	}
}

void rec_hash_build(rec_session *s)
{
	size_t i;

	for (i = 0; i < (size_t)s->gw * s->gh; i++)
		s->ghead[i] = -1;
	for (i = 0; i < s->n_dots; i++) {
		int gx = (int)(s->dots[i].u / s->gcell);
		int gy = (int)(s->dots[i].v / s->gcell);

		gx = gx < 0 ? 0 : gx >= s->gw ? s->gw - 1 : gx;
		gy = gy < 0 ? 0 : gy >= s->gh ? s->gh - 1 : gy;
		s->gnext[i] = s->ghead[gy * s->gw + gx];
		s->ghead[gy * s->gw + gx] = (int32_t)i;
	}
}

int32_t rec_hash_nearest(const rec_session *s, double u, double v, double r,
			 int32_t skip, double *dist)
{
	const struct rec_cells b = rec_cells_near(s, u, v, r);
	double best = r * r;
	int32_t bi = -1;
	int gx, gy;

	for (gy = b.y0; gy <= b.y1; gy++)
		for (gx = b.x0; gx <= b.x1; gx++) {
			int32_t i;

			for (i = s->ghead[gy * s->gw + gx]; i >= 0; i = s->gnext[i]) {
				double du = s->dots[i].u - u, dv = s->dots[i].v - v;
				double d2 = du * du + dv * dv;

				if (i != skip && d2 <= best) {
					best = d2;
					bi = i;
				}
			}
		}
	if (dist)
		*dist = bi >= 0 ? sqrt(best) : -1;
	return bi;
}

/* Fluxes and widths of the dots within r px of dot i (into ring, ring + half). */
static size_t neighbours(rec_session *s, size_t i, double r, float *flux,
			 float *sig, size_t cap)
{
	const rec_dot *d = &s->dots[i];
	const struct rec_cells b = rec_cells_near(s, d->u, d->v, r);
	size_t n = 0;
	int gx, gy;

	for (gy = b.y0; gy <= b.y1; gy++)
		for (gx = b.x0; gx <= b.x1; gx++) {
			int32_t j;

			for (j = s->ghead[gy * s->gw + gx]; j >= 0; j = s->gnext[j]) {
				double du = s->dots[j].u - d->u, dv = s->dots[j].v - d->v;

				if ((size_t)j == i || du * du + dv * dv > r * r || n >= cap)
					continue;
				flux[n] = (float)s->dots[j].flux;
				if (sig)
					sig[n] = (float)s->dots[j].sigma;
				n++;
			}
		}
	return n;
}

/*
 * The reference marker: a dot wider than the frame's typical dot whose
 * flux stands far above its neighbours' median, and clearly more than any
 * other such dot's.
 */
static void find_marker(rec_session *s)
{
	double r = 2.6 * s->pitch_px, best = 0, second = 0;
	float *ring = s->work[0].ring;
	int32_t bi = -1;
	size_t i;

	for (i = 0; i < s->n_dots; i++) {
		const rec_dot *d = &s->dots[i];
		size_t n;
		double ratio;

		/* the marker is larger as well as brighter */
		if (d->sigma < 1.3 * s->sum.dot_sigma)
			continue;
		n = neighbours(s, i, r, ring, NULL, s->ring_cap);
		if (n < 3)
			continue;
		ratio = d->flux / rec_select(ring, n, n / 2);
		if (ratio > best) {
			second = best;
			best = ratio;
			bi = (int32_t)i;
		} else if (ratio > second) {
			second = ratio;
		}
	}
	s->sum.marker_found = 0;
	if (bi >= 0 && best >= s->o.marker_ratio &&
	    second < 0.8 * best) {
		s->dots[bi].marker = 1;
		s->sum.marker_found = 1;
		s->sum.marker_u = s->dots[bi].u;
		s->sum.marker_v = s->dots[bi].v;
	}
}

/*
 * Two dots too close to separate (under ~2 px) make one blob that is
 * brighter and wider than its neighbours, with a centre between the two:
 * dropped (the marker excepted).
 */
static void merged_job(void *arg, unsigned job)
{
	rec_session *s = arg;
	const size_t half = s->ring_cap / 2;
	float *ring = s->work[job].ring;
	const double r = 2.6 * s->pitch_px;
	size_t i0, i1, i;

	rec_share(s, job, s->n_dots, &i0, &i1);
	for (i = i0; i < i1; i++) {
		const rec_dot *d = &s->dots[i];
		size_t n;

		s->comp_mark[i] = 0;
		/* both tests need a blob wider than the frame's typical dot */
		if (d->marker || d->sigma < 1.05 * s->sum.dot_sigma)
			continue;
		n = neighbours(s, i, r, ring, ring + half, half);
		if (n < 3)
			continue;
		{
			/*
			 * The tests against the neighbours' median flux fmed and
			 * width smed (the (n/2)-th smallest), by counting: c v
			 * grows with v, so "x > c fmed" holds if and only if more
			 * than n/2 of the values v have x > c v
			 */
			const size_t k = n / 2;
			double fmax_nb = 0;
			size_t k2, f13 = 0, f12 = 0, s11 = 0, s125 = 0;

			for (k2 = 0; k2 < n; k2++) {
				const double f = ring[k2], sg = ring[half + k2];

				if (f > fmax_nb)
					fmax_nb = f;
				f13 += d->flux > 1.3 * f;
				f12 += d->flux > 1.2 * f;
				s11 += d->sigma > 1.1 * sg;
				s125 += d->sigma > 1.25 * sg;
			}
			if ((f13 > k && d->flux > 1.15 * fmax_nb && s11 > k) ||
			    (f12 > k && s125 > k))
				s->comp_mark[i] = 1;
		}
	}
}

static void drop_merged(rec_session *s)
{
	size_t i, k = 0;

	/* each dot judged against its neighbours (comp_mark), in parallel */
	rec_parallel(s, merged_job, s->n_work);
	for (i = 0; i < s->n_dots; i++) {
		if (s->comp_mark[i]) {
			s->sum.n_rej_touching++;
			continue;
		}
		s->dots[k++] = s->dots[i];
	}
	if (k != s->n_dots) {
		s->n_dots = k;
		rec_hash_build(s);
	}
}

#define WIDTH_SAMPLE 101 /* dots whose own widths give the frame's */

/*
 * Job k of the frame's dot width: its share of the sample of
 * WIDTH_SAMPLE dots, each with its adaptive width into tmp[k] (NaN for
 * a group's member or a dot that does not converge).
 */
static void width_job(void *arg, unsigned job)
{
	rec_session *s = arg;
	const size_t n = s->n_dots, n_s = n < WIDTH_SAMPLE ? n : WIDTH_SAMPLE;
	size_t k0, k1, k;

	rec_share(s, job, n_s, &k0, &k1);
	for (k = k0; k < k1; k++) {
		rec_dot t = s->dots[k * n / n_s];
		float bg = NAN;

		s->tmp[k] = NAN;
		if (s->dot_group[k * n / n_s] >= 0)
			continue;
		if (!refine(s, &s->work[job], s->fd, s->fa, t.u, t.v, t.sigma, 0,
			    &bg, NULL, 0, NULL, &t))
			s->tmp[k] = (float)t.sigma;
	}
}

/*
 * Job k of the first pass over the components: each one's verdict
 * (enum comp_verdict) and, for those that may be dots, the rough
 * centroid of its thresholded moments, the elongation of their axes and
 * a first width. Splitting a blob into its peaks is left to the caller.
 */
static void comp_judge_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	size_t i0, i1, i;

	rec_share(s, k, s->n_comps, &i0, &i1);
	for (i = i0; i < i1; i++) {
		struct rec_comp *c = &s->comps[i];
		double u, v, vu, vv, cuv, tr, det, l1, l2, sig0;

		if (c->area < s->o.min_area) {
			c->verdict = COMP_SMALL;
			continue;
		}
		if (c->area > s->o.max_area) {
			c->verdict = COMP_LARGE;
			continue;
		}
		if (c->xmin == 0 || c->ymin == 0 || c->xmax == s->w - 1 ||
		    c->ymax == s->h - 1) {
			/* cut by the image edge: the centroid would be biased */
			c->verdict = COMP_SHAPE;
			continue;
		}
		if (c->peak < s->o.peak_sigma * sig_at(s, c->px, c->py) ||
		    c->sum <= 0) {
			c->verdict = COMP_FAINT;
			continue;
		}
		u = c->sx / c->sum;
		v = c->sy / c->sum;
		vu = c->sxx / c->sum - u * u;
		vv = c->syy / c->sum - v * v;
		cuv = c->sxy / c->sum - u * v;
		tr = vu + vv;
		det = vu * vv - cuv * cuv;
		{
			/* the axes of the second moments (no libm call for the max) */
			double q = tr * tr / 4 - det;

			q = q > 0 ? sqrt(q) : 0;
			l1 = tr / 2 + q;
			l2 = tr / 2 - q;
		}
		c->elong = l2 > 1e-6 ? sqrt(l1 / l2) : 1e9;
		/* truncated moments underestimate the width */
		sig0 = sqrt(tr / 2) * 1.3;
		c->u = u;
		c->v = v;
		c->sig0 = sig0 < 0.7 ? 0.7 : sig0;
		c->verdict = c->elong > 1.6 || c->area > 2.2 * s->med_area ?
				     COMP_SPLIT : COMP_DOT;
	}
}

enum { CENTROID_OK, CENTROID_FAINT, CENTROID_SHAPE };

/*
 * Job k of the centroid pass over dots [0, n_dots): its share of them,
 * each refined in place with the frame's typical width (groups of
 * touching dots have theirs already) and its verdict in comp_mark.
 */
static void centroid_job(void *arg, unsigned k)
{
	rec_session *s = arg;
	struct rec_work *w = &s->work[k];
	size_t i0, i1, i;

	rec_share(s, k, s->n_dots, &i0, &i1);
	for (i = i0; i < i1; i++) {
		const rec_dot keep = s->dots[i];
		const double sw = keep.sigma > 1.6 * s->sum.dot_sigma ? 0 :
								s->sum.dot_sigma;

		s->comp_mark[i] = CENTROID_OK;
		if (s->dot_group[i] >= 0) {
			if (isnan(s->dot_amp[i])) {
				s->comp_mark[i] = CENTROID_FAINT;
				continue;
			}
		} else if (refine(s, w, s->fd, s->fa, keep.u, keep.v, keep.sigma,
				  sw, &s->dot_bg[i], NULL, 0, NULL, &s->dots[i])) {
			s->comp_mark[i] = CENTROID_FAINT;
			continue;
		}
		/*
		 * far wider than the rest: merged or smeared blobs; far
		 * narrower than the optics allow: noise, hot pixels
		 */
		if (s->dots[i].sigma > s->o.max_sigma_ratio * s->sum.dot_sigma ||
		    s->dots[i].sigma < 0.55 * s->sum.dot_sigma)
			s->comp_mark[i] = CENTROID_SHAPE;
	}
}

static int check_image(const rec_session *s, const cvw_image *img,
		       const char *what, char *err, size_t err_len)
{
	if (!img || !img->data) {
		snprintf(err, err_len, "%s frame: no pixels", what);
		return -EINVAL;
	}
	if (img->width != s->w || img->height != s->h) {
		snprintf(err, err_len, "%s frame is %dx%d, the session (calibration) expects %dx%d",
			 what, img->width, img->height, s->w, s->h);
		return REC_E_SIZE;
	}
	if (img->depth != 8 && img->depth != 16) {
		snprintf(err, err_len, "%s frame: %d-bit samples (8 or 16 expected)",
			 what, img->depth);
		return REC_E_DEPTH;
	}
	return 0;
}

int rec_detect_run(rec_session *s, const cvw_image *d, const cvw_image *a,
		   char *err, size_t err_len)
{
	size_t nc, i, n;
	int ret, overflow;
	double med_area;

	memset(&s->sum, 0, sizeof(s->sum));
	s->n_dots = 0;
	s->n_points = 0;
	ret = check_image(s, d, "dot", err, err_len);
	if (ret)
		return ret;
	if (a) {
		ret = check_image(s, a, "ambient", err, err_len);
		if (ret)
			return ret;
		if (a->depth != d->depth) {
			snprintf(err, err_len, "ambient frame is %d-bit, dot frame %d-bit",
				 a->depth, d->depth);
			return REC_E_DEPTH;
		}
	}
	s->fd = d;
	s->fa = a;
	rec_parallel(s, background_job, s->n_work);
	ret = segment_bands(s, err, err_len);
	if (ret)
		return ret;
	nc = components(s, &overflow);
	if (overflow) {
		snprintf(err, err_len, "more than %zu blobs: raise the dot capacity",
			 s->comp_cap);
		return REC_E_CAPACITY;
	}
	s->sum.n_blobs = nc;

	/*
	 * The typical dot area, to spot components holding several dots: the
	 * median of whole pixel counts, by counting them (selection only if
	 * the median lies beyond the counts)
	 */
	{
		uint32_t hist[1024] = { 0 };
		size_t k = 0, c = 0;
		int b;

		for (i = 0; i < nc && k < s->dot_cap; i++)
			if (s->comps[i].area >= s->o.min_area) {
				if (s->comps[i].area < 1024)
					hist[s->comps[i].area]++;
				s->tmp[k++] = (float)s->comps[i].area;
			}
		med_area = 0;
		for (b = 0; b < 1024 && k; b++) {
			c += hist[b];
			if (c > k / 2) {
				med_area = b;
				break;
			}
		}
		if (k && b == 1024)
			med_area = rec_select(s->tmp, k, k / 2);
	}
	/* first pass: acceptance and a rough centroid (comp_judge), then the dots */
	s->med_area = med_area;
	s->n_comps = nc;
	rec_parallel(s, comp_judge_job, s->n_work);
	for (i = 0; i < nc; i++) {
		const struct rec_comp *c = &s->comps[i];
		double pu[REC_MAX_BLEND], pv[REC_MAX_BLEND], pk[REC_MAX_BLEND];
		size_t n_split = 1, k;
		rec_dot *dot;

		switch (c->verdict) {
		case COMP_SMALL:
			s->sum.n_rej_small++;
			continue;
		case COMP_LARGE:
			s->sum.n_rej_large++;
			continue;
		case COMP_SHAPE:
			s->sum.n_rej_shape++;
			continue;
		case COMP_FAINT:
			s->sum.n_rej_faint++;
			continue;
		case COMP_SPLIT:
			n_split = split_peaks(s, d, a, c, pu, pv, pk);
			break;
		default:
			break;
		}
		if (n_split > 1 && !s->o.split_touching) {
			/* touching dots: neither centroid can be trusted */
			s->sum.n_rej_touching++;
			continue;
		}
		if (n_split > 1) {
			/* touching dots: one dot per peak, refined jointly later */
			if (s->n_dots + n_split > s->dot_cap) {
				snprintf(err, err_len, "more than %zu dots: raise the dot capacity",
					 s->dot_cap);
				return REC_E_CAPACITY;
			}
			for (k = 0; k < n_split; k++) {
				dot = &s->dots[s->n_dots + k];
				memset(dot, 0, sizeof(*dot));
				dot->u = pu[k];
				dot->v = pv[k];
				dot->area = (double)c->area / n_split;
				dot->peak = pk[k];
				dot->flux = c->sum / n_split;
				dot->sigma = 1.0;
				dot->row = dot->col = dot->point = -1;
				dot->status = REC_DOT_UNLABELLED;
				s->dot_bg[s->n_dots + k] = NAN;
				s->dot_group[s->n_dots + k] = (int32_t)s->n_dots;
				s->dot_amp[s->n_dots + k] = pk[k];
			}
			s->n_dots += n_split;
			continue;
		}
		if (c->elong > s->o.max_elongation) {
			s->sum.n_rej_shape++;
			continue;
		}
		if (s->n_dots >= s->dot_cap) {
			snprintf(err, err_len, "more than %zu dots: raise the dot capacity",
				 s->dot_cap);
			return REC_E_CAPACITY;
		}
		dot = &s->dots[s->n_dots];
		memset(dot, 0, sizeof(*dot));
		dot->u = c->u;
		dot->v = c->v;
		dot->area = c->area;
		dot->peak = c->peak;
		dot->flux = c->sum;
		dot->sigma = c->sig0;
		dot->row = dot->col = dot->point = -1;
		dot->status = REC_DOT_UNLABELLED;
		s->dot_bg[s->n_dots] = NAN;
		s->dot_group[s->n_dots] = -1;
		s->n_dots++;
	}
	if (!s->n_dots) {
		s->sum.n_dots = 0;
		return 0;
	}
	n = s->n_dots;
	/* the frame's dot width: adaptive centroids on a sample of the dots */
	s->n_dots = n;
	rec_parallel(s, width_job, s->n_work);
	{
		size_t n_s = n < WIDTH_SAMPLE ? n : WIDTH_SAMPLE, k, m = 0;

		for (k = 0; k < n_s; k++)
			if (!isnan(s->tmp[k]))
				s->tmp[m++] = s->tmp[k];
		s->sum.dot_sigma = m ? rec_select(s->tmp, m, m / 2) : 1.0;
	}
	/*
	 * Centroids with the frame's typical width as the weight (any
	 * symmetric weight is unbiased for a symmetric dot, and a common
	 * width is less noisy than each dot's own estimate); blobs much wider
	 * than the rest (the marker) get their own adaptive width.
	 */
	refine_groups(s, d, a, n);
	s->n_dots = n;
	rec_parallel(s, centroid_job, s->n_work);
	{
		size_t k = 0;

		for (i = 0; i < n; i++) {
			if (s->comp_mark[i] == CENTROID_FAINT) {
				s->sum.n_rej_faint++;
				continue;
			}
			if (s->comp_mark[i] == CENTROID_SHAPE) {
				s->sum.n_rej_shape++;
				continue;
			}
			s->dot_bg[k] = s->dot_bg[i];
			s->dots[k++] = s->dots[i];
		}
		s->n_dots = n = k;
		if (!n)
			return 0;
	}
	for (i = 0; i < (size_t)s->ntx * s->nty; i++)
		s->samp[i] = s->tile_sig[i];
	s->sum.noise = rec_select(s->samp, (size_t)s->ntx * s->nty,
				  (size_t)s->ntx * s->nty / 2);

	rec_hash_build(s);
	{
		/* the dot pitch in the image: median nearest-neighbour distance of a sample */
		size_t n_s = n < 257 ? n : 257, k;

		for (k = 0; k < n_s; k++) {
			const rec_dot *d = &s->dots[k * n / n_s];
			double dist;

			/*
			 * one cell's radius first: a neighbour found there is
			 * the nearest of any radius
			 */
			if (rec_hash_nearest(s, d->u, d->v, s->gcell,
					     (int32_t)(k * n / n_s), &dist) < 0)
				rec_hash_nearest(s, d->u, d->v, 4.0 * s->gcell,
						 (int32_t)(k * n / n_s), &dist);
			s->tmp[k] = dist > 0 ? (float)dist : 1e9f;
		}
		s->pitch_px = rec_select(s->tmp, n_s, n_s / 2);
	}
	if (s->pitch_px > 1e8)
		s->pitch_px = 4.0 * s->gcell;
	find_marker(s);
	drop_merged(s);
	n = s->n_dots;
	s->sum.n_dots = n;
	s->sum.n_status[REC_DOT_UNLABELLED] = n;
	return 0;
}
