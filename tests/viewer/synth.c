/* Synthetic backs: a lattice on a smooth dome with an optional hump. */
#include "tests/viewer/synth.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void synth_defaults(synth_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->nx = 41;
	o->ny = 51;
	o->dx = 8.0;
	o->dy = 8.0;
	o->x0 = -160.0;
	o->y0 = -200.0;
	o->xc = 0.0;
	o->hump_x = 60.0;
	o->hump_y = 40.0;
	o->hump_sigma = 40.0;
}

double synth_z(const synth_opts *o, double x, double y)
{
	double u = x - o->xc, z;

	/* A dome 1.4 m from the camera: 60 mm of curvature across, 30 down. */
	z = -1400.0 + 60.0 * cos(u * M_PI / 400.0) +
	    30.0 * cos((y - o->y0 - 0.5 * (o->ny - 1) * o->dy) * M_PI / 600.0);
	if (o->hump != 0) {
		double r2 = (u - o->hump_x) * (u - o->hump_x) +
			    (y - o->hump_y) * (y - o->hump_y);

		z += o->hump * exp(-r2 / (2.0 * o->hump_sigma * o->hump_sigma));
	}
	return z;
}

/* A small deterministic generator (xorshift). */
static double rnd(uint32_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 17;
	*s ^= *s << 5;
	return (*s & 0xffffff) / (double)0x1000000 * 2.0 - 1.0;
}

static int cut(const synth_opts *o, int i, int j)
{
	/* Cells of the top-left corner: i < nx / 4, j >= 3 ny / 4. */
	return o->cut_corner && i < o->nx / 4 && j >= 3 * o->ny / 4;
}

int synth_make(const synth_opts *o, synth_back *b)
{
	int nx = o->nx, ny = o->ny, i, j;
	uint32_t seed = 12345;
	size_t t = 0, k = 0;

	memset(b, 0, sizeof(*b));
	b->nx = nx;
	b->ny = ny;
	b->n_pts = (size_t)nx * ny;
	b->pts = malloc(b->n_pts * sizeof(*b->pts));
	b->tris = malloc(2 * (size_t)(nx - 1) * (ny - 1) * sizeof(*b->tris));
	b->bound = malloc(2 * (size_t)(nx + ny) * sizeof(*b->bound));
	if (!b->pts || !b->tris || !b->bound) {
		synth_free(b);
		return -1;
	}
	for (j = 0; j < ny; j++)
		for (i = 0; i < nx; i++) {
			surf_point *p = &b->pts[(size_t)j * nx + i];
			double jx = rnd(&seed) * o->jitter, jy = rnd(&seed) * o->jitter;

			if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1)
				jx = jy = 0;
			p->x = o->x0 + i * o->dx + jx;
			p->y = o->y0 + j * o->dy + jy;
			p->z = synth_z(o, p->x, p->y);
		}
	for (j = 0; j + 1 < ny; j++)
		for (i = 0; i + 1 < nx; i++) {
			uint32_t a = (uint32_t)(j * nx + i), bb = a + 1,
				 c = a + (uint32_t)nx + 1, d = a + (uint32_t)nx;

			if (cut(o, i, j))
				continue;
			/* Counter-clockwise seen from +z. */
			b->tris[t++] = (surf_tri){ { a, bb, c } };
			b->tris[t++] = (surf_tri){ { a, c, d } };
		}
	b->n_tris = t;
	/* The rectangle's outline (the corner cut is not followed). */
	for (i = 0; i < nx - 1; i++)
		b->bound[k++] = (uint32_t)i;
	for (j = 0; j < ny - 1; j++)
		b->bound[k++] = (uint32_t)(j * nx + nx - 1);
	for (i = nx - 1; i > 0; i--)
		b->bound[k++] = (uint32_t)((ny - 1) * nx + i);
	for (j = ny - 1; j > 0; j--)
		b->bound[k++] = (uint32_t)(j * nx);
	b->n_bound = k;
	return 0;
}

void synth_free(synth_back *b)
{
	free(b->pts);
	free(b->tris);
	free(b->bound);
	memset(b, 0, sizeof(*b));
}
