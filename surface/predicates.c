/*
 * Exact adaptive geometric predicates: orientation and in-circle.
 *
 * Our implementation of the technique J. R. Shewchuk published in
 * "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
 * Predicates" (Discrete Comput. Geom. 18, 1997): a floating-point filter
 * with a proven error bound decides the sign in the common case; when it
 * cannot, the determinant is recomputed with error-free transformations
 * (Two-Sum, Two-Product by Dekker's split) as a nonoverlapping expansion,
 * in stages of increasing cost, the last of which is exact.
 *
 * The error-free transformations need IEEE-754 double arithmetic rounded to
 * nearest with no extended precision (x86-64 SSE2 is) and no contraction of
 * a*b+c into a fused multiply-add: GCC does not contract in ISO C mode
 * (-std=c11), and the pragmas below forbid it explicitly.
 */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <math.h>

#include "surface/internal.h"
#include "surface/surface.h"

#if defined(__FLT_EVAL_METHOD__) && __FLT_EVAL_METHOD__ != 0
#error "surface/predicates.c needs FLT_EVAL_METHOD == 0 (e.g. SSE2 doubles)"
#endif

/* 2^-53: half an ulp of 1.0, the unit roundoff. */
#define EPS 1.1102230246251565404e-16
/* 2^27 + 1, Dekker's splitter for 53-bit doubles. */
#define SPLITTER 134217729.0

#define RESULTERRBOUND ((3.0 + 8.0 * EPS) * EPS)
#define CCWERRBOUND_A ((3.0 + 16.0 * EPS) * EPS)
#define CCWERRBOUND_B ((2.0 + 12.0 * EPS) * EPS)
#define CCWERRBOUND_C ((9.0 + 64.0 * EPS) * EPS * EPS)
#define ICCERRBOUND_A ((10.0 + 96.0 * EPS) * EPS)
#define ICCERRBOUND_B ((4.0 + 48.0 * EPS) * EPS)

/* ------------------------------------------- error-free transformations */

/* x + y = a + b exactly, x = fl(a + b); requires |a| >= |b|. */
static inline void fast_two_sum(double a, double b, double *x, double *y)
{
	double s = a + b;
	double bv = s - a;

	*x = s;
	*y = b - bv;
}

/* x + y = a + b exactly, x = fl(a + b). */
static inline void two_sum(double a, double b, double *x, double *y)
{
	double s = a + b;
	double bv = s - a;
	double av = s - bv;
	double br = b - bv;
	double ar = a - av;

	*x = s;
	*y = ar + br;
}

/* The roundoff of x = fl(a - b). */
static inline double two_diff_tail(double a, double b, double x)
{
	double bv = a - x;
	double av = x + bv;
	double br = bv - b;
	double ar = a - av;

	return ar + br;
}

static inline void two_diff(double a, double b, double *x, double *y)
{
	double d = a - b;

	*x = d;
	*y = two_diff_tail(a, b, d);
}

/* a = hi + lo, each with at most 26 significant bits. */
static inline void split(double a, double *hi, double *lo)
{
	double c = SPLITTER * a;
	double big = c - a;
	double h = c - big;

	*hi = h;
	*lo = a - h;
}

/* x + y = a * b exactly, x = fl(a * b). */
static inline void two_product(double a, double b, double *x, double *y)
{
	double p = a * b;
	double ahi, alo, bhi, blo;
	double e1, e2, e3;

	split(a, &ahi, &alo);
	split(b, &bhi, &blo);
	e1 = p - ahi * bhi;
	e2 = e1 - alo * bhi;
	e3 = e2 - ahi * blo;
	*x = p;
	*y = alo * blo - e3;
}

/* (a1 + a0) - (b1 + b0) as a four-component expansion x[0..3]. */
static inline void two_two_diff(double a1, double a0, double b1, double b0,
				double x[4])
{
	double i, j, k, z;

	/* two_one_diff(a1, a0, b0) -> j, z, x0 */
	two_diff(a0, b0, &i, &x[0]);
	two_sum(a1, i, &j, &z);
	/* two_one_diff(j, z, b1) -> x3, x2, x1 */
	two_diff(z, b1, &i, &x[1]);
	two_sum(j, i, &k, &x[2]);
	x[3] = k;
}

/* --------------------------------------------------- expansion arithmetic */

/*
 * h = e + f, zero components eliminated. e and f are nonoverlapping
 * expansions in increasing magnitude; h may not alias them. Returns the
 * length of h (at most elen + flen).
 */
static int expansion_sum(int elen, const double *e, int flen, const double *f,
			 double *h)
{
	double q, qn, hh;
	double enow, fnow;
	int ei = 0, fi = 0, hi = 0;

	if (elen == 0) {
		for (int i = 0; i < flen; i++)
			h[i] = f[i];
		return flen;
	}
	if (flen == 0) {
		for (int i = 0; i < elen; i++)
			h[i] = e[i];
		return elen;
	}
	enow = e[0];
	fnow = f[0];
	if ((fnow > enow) == (fnow > -enow)) {
		q = enow;
		enow = ++ei < elen ? e[ei] : 0.0;
	} else {
		q = fnow;
		fnow = ++fi < flen ? f[fi] : 0.0;
	}
	if (ei < elen && fi < flen) {
		if ((fnow > enow) == (fnow > -enow)) {
			fast_two_sum(enow, q, &qn, &hh);
			enow = ++ei < elen ? e[ei] : 0.0;
		} else {
			fast_two_sum(fnow, q, &qn, &hh);
			fnow = ++fi < flen ? f[fi] : 0.0;
		}
		q = qn;
		if (hh != 0.0)
			h[hi++] = hh;
		while (ei < elen && fi < flen) {
			if ((fnow > enow) == (fnow > -enow)) {
				two_sum(q, enow, &qn, &hh);
				enow = ++ei < elen ? e[ei] : 0.0;
			} else {
				two_sum(q, fnow, &qn, &hh);
				fnow = ++fi < flen ? f[fi] : 0.0;
			}
			q = qn;
			if (hh != 0.0)
				h[hi++] = hh;
		}
	}
	while (ei < elen) {
		two_sum(q, enow, &qn, &hh);
		enow = ++ei < elen ? e[ei] : 0.0;
		q = qn;
		if (hh != 0.0)
			h[hi++] = hh;
	}
	while (fi < flen) {
		two_sum(q, fnow, &qn, &hh);
		fnow = ++fi < flen ? f[fi] : 0.0;
		q = qn;
		if (hh != 0.0)
			h[hi++] = hh;
	}
	if (q != 0.0 || hi == 0)
		h[hi++] = q;
	return hi;
}

/* h = e * b, zero components eliminated; h may not alias e. Length <= 2 elen. */
static int expansion_scale(int elen, const double *e, double b, double *h)
{
	double q, sum, hh, p1, p0;
	int hi = 0;

	if (elen == 0)
		return 0;
	two_product(e[0], b, &q, &hh);
	if (hh != 0.0)
		h[hi++] = hh;
	for (int i = 1; i < elen; i++) {
		two_product(e[i], b, &p1, &p0);
		two_sum(q, p0, &sum, &hh);
		if (hh != 0.0)
			h[hi++] = hh;
		fast_two_sum(p1, sum, &q, &hh);
		if (hh != 0.0)
			h[hi++] = hh;
	}
	if (q != 0.0 || hi == 0)
		h[hi++] = q;
	return hi;
}

/* The floating-point sum of an expansion (an approximation of its value). */
static double expansion_estimate(int elen, const double *e)
{
	double q = e[0];

	for (int i = 1; i < elen; i++)
		q += e[i];
	return q;
}

#define MUL_MAX 512

/*
 * h = e * f for short expansions (elen, flen <= 16); h holds up to
 * 2 * elen * flen components. Used only on the exact (rare) path.
 */
static int expansion_mul(int elen, const double *e, int flen, const double *f,
			 double *h)
{
	double t[32], acc[2][MUL_MAX];
	int alen = 0, cur = 0;

	for (int i = 0; i < flen; i++) {
		int tlen = expansion_scale(elen, e, f[i], t);

		alen = expansion_sum(alen, acc[cur], tlen, t, acc[cur ^ 1]);
		cur ^= 1;
	}
	for (int i = 0; i < alen; i++)
		h[i] = acc[cur][i];
	if (alen == 0) {
		h[0] = 0.0;
		alen = 1;
	}
	return alen;
}

static void expansion_negate(int elen, double *e)
{
	for (int i = 0; i < elen; i++)
		e[i] = -e[i];
}

/* ------------------------------------------------------------- orient2d */

static double orient2d_adapt(const double *pa, const double *pb,
			     const double *pc, double detsum)
{
	double acx, acy, bcx, bcy, acxt, acyt, bcxt, bcyt;
	double dl, dlt, dr, drt, s1, s0, t1, t0;
	double B[4], u[4], C1[8], C2[12], D[16];
	double det, errbound;
	int c1len, c2len, dlen;

	acx = pa[0] - pc[0];
	bcx = pb[0] - pc[0];
	acy = pa[1] - pc[1];
	bcy = pb[1] - pc[1];

	two_product(acx, bcy, &dl, &dlt);
	two_product(acy, bcx, &dr, &drt);
	two_two_diff(dl, dlt, dr, drt, B);

	det = expansion_estimate(4, B);
	errbound = CCWERRBOUND_B * detsum;
	if (det >= errbound || -det >= errbound)
		return det;

	acxt = two_diff_tail(pa[0], pc[0], acx);
	bcxt = two_diff_tail(pb[0], pc[0], bcx);
	acyt = two_diff_tail(pa[1], pc[1], acy);
	bcyt = two_diff_tail(pb[1], pc[1], bcy);
	if (acxt == 0.0 && acyt == 0.0 && bcxt == 0.0 && bcyt == 0.0)
		return det;

	errbound = CCWERRBOUND_C * detsum + RESULTERRBOUND * fabs(det);
	det += (acx * bcyt + bcy * acxt) - (acy * bcxt + bcx * acyt);
	if (det >= errbound || -det >= errbound)
		return det;

	two_product(acxt, bcy, &s1, &s0);
	two_product(acyt, bcx, &t1, &t0);
	two_two_diff(s1, s0, t1, t0, u);
	c1len = expansion_sum(4, B, 4, u, C1);

	two_product(acx, bcyt, &s1, &s0);
	two_product(acy, bcxt, &t1, &t0);
	two_two_diff(s1, s0, t1, t0, u);
	c2len = expansion_sum(c1len, C1, 4, u, C2);

	two_product(acxt, bcyt, &s1, &s0);
	two_product(acyt, bcxt, &t1, &t0);
	two_two_diff(s1, s0, t1, t0, u);
	dlen = expansion_sum(c2len, C2, 4, u, D);

	return D[dlen - 1];
}

double surf_orient2d(const double a[2], const double b[2], const double c[2])
{
	double detleft = (a[0] - c[0]) * (b[1] - c[1]);
	double detright = (a[1] - c[1]) * (b[0] - c[0]);
	double det = detleft - detright;
	double detsum;

	if (detleft > 0.0) {
		if (detright <= 0.0)
			return det;
		detsum = detleft + detright;
	} else if (detleft < 0.0) {
		if (detright >= 0.0)
			return det;
		detsum = -detleft - detright;
	} else {
		return det;
	}
	if (det >= CCWERRBOUND_A * detsum || -det >= CCWERRBOUND_A * detsum)
		return det;
	return orient2d_adapt(a, b, c, detsum);
}

/* ------------------------------------------------------------- incircle */

/* a*b as an expansion of at most 8 components, a and b two-component. */
static int mul22(const double a[2], const double b[2], double *h)
{
	return expansion_mul(2, a, 2, b, h);
}

/*
 * The exact in-circle determinant from the original coordinates: every
 * difference is an exact two-component expansion, every product and sum
 * exact. Returns the most significant component (its sign is the sign of
 * the determinant).
 */
static double incircle_exact(const double *pa, const double *pb,
			     const double *pc, const double *pd)
{
	double dx[3][2], dy[3][2];
	const double *p[3] = { pa, pb, pc };
	double t1[8], t2[8], cr[16], sq1[8], sq2[8], lift[16];
	double term[3][MUL_MAX], s[2 * MUL_MAX], fin[3 * MUL_MAX];
	int tlen[3], slen, flen;

	for (int i = 0; i < 3; i++) {
		two_diff(p[i][0], pd[0], &dx[i][1], &dx[i][0]);
		two_diff(p[i][1], pd[1], &dy[i][1], &dy[i][0]);
	}
	for (int i = 0; i < 3; i++) {
		int j = (i + 1) % 3, k = (i + 2) % 3;
		/* cross_jk = dx_j dy_k - dx_k dy_j; lift_i = dx_i^2 + dy_i^2 */
		int l1 = mul22(dx[j], dy[k], t1);
		int l2 = mul22(dx[k], dy[j], t2);
		int lc, ls1, ls2, ll;

		expansion_negate(l2, t2);
		lc = expansion_sum(l1, t1, l2, t2, cr);
		ls1 = mul22(dx[i], dx[i], sq1);
		ls2 = mul22(dy[i], dy[i], sq2);
		ll = expansion_sum(ls1, sq1, ls2, sq2, lift);
		tlen[i] = expansion_mul(ll, lift, lc, cr, term[i]);
	}
	slen = expansion_sum(tlen[0], term[0], tlen[1], term[1], s);
	flen = expansion_sum(slen, s, tlen[2], term[2], fin);
	return fin[flen - 1];
}

/*
 * Between the expansion stage and the exact one: the determinant in
 * double-double arithmetic (about 106 bits) from the exact differences.
 * With u = 2^-53, a product errs by at most 8 u^2 |a b|, a sum by 4 u^2
 * (|a| + |b|); through lifts, cross products, their products and the sum
 * the error is at most 40 u^2 (< 2^-100) times the permanent, and the
 * bound used is 2^-96 times it (the permanent as the filter computed it).
 * Away from underflow (permanent > 1e-200) and overflow only. Decides nearly all
 * inputs with inexact differences (near-duplicates, 1-ulp offsets) at a
 * small fraction of the exact stage's cost.
 */
typedef struct dd {
	double hi, lo;
} dd;

static inline dd dd_renorm(double s, double e)
{
	dd r;

	two_sum(s, e, &r.hi, &r.lo);
	return r;
}

static inline dd dd_diff(double a, double b)
{
	dd r;

	two_diff(a, b, &r.hi, &r.lo);
	return r;
}

static inline dd dd_mul(dd a, dd b)
{
	double p, e;

	two_product(a.hi, b.hi, &p, &e);
	e += a.hi * b.lo + a.lo * b.hi;
	return dd_renorm(p, e);
}

static inline dd dd_add(dd a, dd b)
{
	double s, e, t, f;
	dd r;

	two_sum(a.hi, b.hi, &s, &e);
	two_sum(a.lo, b.lo, &t, &f);
	e += t;
	r = dd_renorm(s, e);
	return dd_renorm(r.hi, r.lo + f);
}

static inline dd dd_sub(dd a, dd b)
{
	b.hi = -b.hi;
	b.lo = -b.lo;
	return dd_add(a, b);
}

static double incircle_dd(const double *pa, const double *pb,
			  const double *pc, const double *pd)
{
	dd adx = dd_diff(pa[0], pd[0]), ady = dd_diff(pa[1], pd[1]);
	dd bdx = dd_diff(pb[0], pd[0]), bdy = dd_diff(pb[1], pd[1]);
	dd cdx = dd_diff(pc[0], pd[0]), cdy = dd_diff(pc[1], pd[1]);
	dd al = dd_add(dd_mul(adx, adx), dd_mul(ady, ady));
	dd bl = dd_add(dd_mul(bdx, bdx), dd_mul(bdy, bdy));
	dd cl = dd_add(dd_mul(cdx, cdx), dd_mul(cdy, cdy));
	dd bc = dd_sub(dd_mul(bdx, cdy), dd_mul(cdx, bdy));
	dd ca = dd_sub(dd_mul(cdx, ady), dd_mul(adx, cdy));
	dd ab = dd_sub(dd_mul(adx, bdy), dd_mul(bdx, ady));
	dd det;

	/* an overflowing lift: undecided here (the exact stage decides) */
	if (!(al.hi < 1e300 && bl.hi < 1e300 && cl.hi < 1e300))
		return 0.0;
	det = dd_add(dd_add(dd_mul(al, bc), dd_mul(bl, ca)), dd_mul(cl, ab));
	return isfinite(det.hi) ? det.hi : 0.0;
}

static double incircle_adapt(const double *pa, const double *pb,
			     const double *pc, const double *pd,
			     double permanent)
{
	double adx, bdx, cdx, ady, bdy, cdy;
	double p1, p0, q1, q0;
	double bc[4], ca[4], ab[4];
	double ax[8], axx[16], ay[8], ayy[16], adet[32];
	double bx[8], bxx[16], by[8], byy[16], bdet[32];
	double cx[8], cxx[16], cy[8], cyy[16], cdet[32];
	double abdet[64], fin[96];
	int axl, axxl, ayl, ayyl, al, bxl, bxxl, byl, byyl, bl;
	int cxl, cxxl, cyl, cyyl, cl, abl, fl;
	double det;

	fin[0] = 0.0; /* expansion_sum always writes one; tell the compiler */
	adx = pa[0] - pd[0];
	bdx = pb[0] - pd[0];
	cdx = pc[0] - pd[0];
	ady = pa[1] - pd[1];
	bdy = pb[1] - pd[1];
	cdy = pc[1] - pd[1];

	two_product(bdx, cdy, &p1, &p0);
	two_product(cdx, bdy, &q1, &q0);
	two_two_diff(p1, p0, q1, q0, bc);
	axl = expansion_scale(4, bc, adx, ax);
	axxl = expansion_scale(axl, ax, adx, axx);
	ayl = expansion_scale(4, bc, ady, ay);
	ayyl = expansion_scale(ayl, ay, ady, ayy);
	al = expansion_sum(axxl, axx, ayyl, ayy, adet);

	two_product(cdx, ady, &p1, &p0);
	two_product(adx, cdy, &q1, &q0);
	two_two_diff(p1, p0, q1, q0, ca);
	bxl = expansion_scale(4, ca, bdx, bx);
	bxxl = expansion_scale(bxl, bx, bdx, bxx);
	byl = expansion_scale(4, ca, bdy, by);
	byyl = expansion_scale(byl, by, bdy, byy);
	bl = expansion_sum(bxxl, bxx, byyl, byy, bdet);

	two_product(adx, bdy, &p1, &p0);
	two_product(bdx, ady, &q1, &q0);
	two_two_diff(p1, p0, q1, q0, ab);
	cxl = expansion_scale(4, ab, cdx, cx);
	cxxl = expansion_scale(cxl, cx, cdx, cxx);
	cyl = expansion_scale(4, ab, cdy, cy);
	cyyl = expansion_scale(cyl, cy, cdy, cyy);
	cl = expansion_sum(cxxl, cxx, cyyl, cyy, cdet);

	abl = expansion_sum(al, adet, bl, bdet, abdet);
	fl = expansion_sum(abl, abdet, cl, cdet, fin);

	det = expansion_estimate(fl, fin);
	if (det >= ICCERRBOUND_B * permanent || -det >= ICCERRBOUND_B * permanent)
		return det;

	/* With exact differences the expansion above is the exact value. */
	if (two_diff_tail(pa[0], pd[0], adx) == 0.0 &&
	    two_diff_tail(pb[0], pd[0], bdx) == 0.0 &&
	    two_diff_tail(pc[0], pd[0], cdx) == 0.0 &&
	    two_diff_tail(pa[1], pd[1], ady) == 0.0 &&
	    two_diff_tail(pb[1], pd[1], bdy) == 0.0 &&
	    two_diff_tail(pc[1], pd[1], cdy) == 0.0)
		return fin[fl - 1];

	/* double-double, away from underflow and overflow */
	if (permanent > 1e-200 && permanent < 1e200) {
		double d2 = incircle_dd(pa, pb, pc, pd);

		if (d2 > 0x1p-96 * permanent || -d2 > 0x1p-96 * permanent)
			return d2;
	}
	return incircle_exact(pa, pb, pc, pd);
}

double surf_incircle(const double a[2], const double b[2], const double c[2],
		     const double d[2])
{
	double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
	double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
	double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
	double cdxady = cdx * ady, adxcdy = adx * cdy;
	double adxbdy = adx * bdy, bdxady = bdx * ady;
	double alift = adx * adx + ady * ady;
	double blift = bdx * bdx + bdy * bdy;
	double clift = cdx * cdx + cdy * cdy;
	double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
		     clift * (adxbdy - bdxady);
	double permanent = (fabs(bdxcdy) + fabs(cdxbdy)) * alift +
			   (fabs(cdxady) + fabs(adxcdy)) * blift +
			   (fabs(adxbdy) + fabs(bdxady)) * clift;
	double errbound = ICCERRBOUND_A * permanent;

	if (det > errbound || -det > errbound)
		return det;
	return incircle_adapt(a, b, c, d, permanent);
}

/* ------------------------------------------------------ distance compare */

int surf_cmp_dist(const double p[2], const double a[2], const double b[2])
{
	double ax = a[0] - p[0], ay = a[1] - p[1];
	double bx = b[0] - p[0], by = b[1] - p[1];
	double da = ax * ax + ay * ay, db = bx * bx + by * by;
	double diff = da - db;
	double e[4][2], sq[4][8], sa[16], sb[16], d[32];
	int l[4], la, lb, ld;

	/* Each squared distance has relative error <= 3 EPS; be generous. */
	if (fabs(diff) > 8.0 * EPS * (da + db))
		return diff < 0.0 ? -1 : 1;

	two_diff(a[0], p[0], &e[0][1], &e[0][0]);
	two_diff(a[1], p[1], &e[1][1], &e[1][0]);
	two_diff(b[0], p[0], &e[2][1], &e[2][0]);
	two_diff(b[1], p[1], &e[3][1], &e[3][0]);
	for (int i = 0; i < 4; i++)
		l[i] = mul22(e[i], e[i], sq[i]);
	la = expansion_sum(l[0], sq[0], l[1], sq[1], sa);
	lb = expansion_sum(l[2], sq[2], l[3], sq[3], sb);
	expansion_negate(lb, sb);
	ld = expansion_sum(la, sa, lb, sb, d);
	if (d[ld - 1] < 0.0)
		return -1;
	return d[ld - 1] > 0.0 ? 1 : 0;
}
