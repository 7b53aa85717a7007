/* tests/reconstruct: synthetic dot frames with known centres. */
#include "tests/reconstruct/synth.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng_next(uint64_t *s)
{
	uint64_t x = *s;

	x ^= x << 13;
	x ^= x >> 7;
	x ^= x << 17;
	*s = x;
	return x;
}

static double rng_uniform(uint64_t *s)
{
	return (rng_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

static double rng_gauss(uint64_t *s)
{
	double a = rng_uniform(s), b = rng_uniform(s);

	if (a < 1e-300)
		a = 1e-300;
	return sqrt(-2 * log(a)) * cos(2 * M_PI * b);
}

static double pix_frac(double x, double c, double sigma)
{
	double k = 1.0 / (sigma * sqrt(2.0));

	return 0.5 * (erf((x + 0.5 - c) * k) - erf((x - 0.5 - c) * k));
}

static void put(cvw_image *img, int x, int y, double v)
{
	double maxv = img->depth == 8 ? 255 : 65535;
	long q;

	if (v < 0)
		v = 0;
	if (v > maxv)
		v = maxv;
	q = lround(v);
	if (img->depth == 8)
		((uint8_t *)img->data)[(size_t)y * img->stride + x] = (uint8_t)q;
	else
		((uint16_t *)((uint8_t *)img->data + (size_t)y * img->stride))[x] = (uint16_t)q;
}

int synth_render(const synth_opts *o, const synth_dot *dots, size_t n,
		 cvw_image *ambient, cvw_image *frame)
{
	uint64_t rs = 0x9e3779b97f4a7c15ull ^ o->seed;
	double *acc;
	size_t i;
	int x, y, ret;

	ret = cvw_image_new(o->width, o->height, o->depth, ambient);
	if (ret)
		return ret;
	ret = cvw_image_new(o->width, o->height, o->depth, frame);
	if (ret) {
		cvw_image_release(ambient);
		return ret;
	}
	acc = calloc((size_t)o->width * o->height, sizeof(*acc));
	if (!acc) {
		cvw_image_release(ambient);
		cvw_image_release(frame);
		return -12;
	}
	for (i = 0; i < n; i++) {
		const synth_dot *d = &dots[i];
		int R = (int)ceil(5 * d->sigma);
		int cx = (int)lround(d->u), cy = (int)lround(d->v);

		for (y = cy - R; y <= cy + R; y++) {
			double fy;

			if (y < 0 || y >= o->height)
				continue;
			fy = pix_frac(y, d->v, d->sigma);
			for (x = cx - R; x <= cx + R; x++) {
				if (x < 0 || x >= o->width)
					continue;
				acc[(size_t)y * o->width + x] +=
					d->flux * fy * pix_frac(x, d->u, d->sigma);
			}
		}
	}
	for (y = 0; y < o->height; y++)
		for (x = 0; x < o->width; x++) {
			double b = o->ramp0 + o->ramp_x * x + o->ramp_y * y;

			put(ambient, x, y, b + o->noise * rng_gauss(&rs));
			put(frame, x, y, b + acc[(size_t)y * o->width + x] +
						 o->noise * rng_gauss(&rs));
		}
	free(acc);
	return 0;
}

size_t synth_lattice(int n_rows, int n_cols, double x0, double y0,
		     double pitch, double flux, double sigma, int mr, int mc,
		     unsigned seed, synth_dot *out, size_t cap)
{
	uint64_t rs = 0x2545f4914f6cdd1dull ^ seed;
	size_t n = 0;
	int r, c;

	for (r = 0; r < n_rows; r++)
		for (c = 0; c < n_cols && n < cap; c++) {
			synth_dot *d = &out[n++];

			d->u = x0 + c * pitch + 0.15 * pitch * (rng_uniform(&rs) - 0.5) +
			       0.03 * r * pitch;
			d->v = y0 + r * pitch + 0.15 * pitch * (rng_uniform(&rs) - 0.5);
			d->flux = flux * (0.7 + 0.6 * rng_uniform(&rs));
			d->sigma = sigma * (0.9 + 0.2 * rng_uniform(&rs));
			if (r == mr && c == mc) {
				d->flux *= 3;
				d->sigma *= 1.6;
			}
		}
	return n;
}
