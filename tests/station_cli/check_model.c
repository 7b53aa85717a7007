/*
 * check_model A SURFACE BOUNDARY [PLY]: an independent check of a model
 * written by `station model`: read back with the surface readers, every
 * triangle counter-clockwise (exact orientation), every directed edge at
 * most once and every interior edge used in both directions, the only
 * unpaired edges exactly the boundary's segments, the triangles' area
 * equal to the boundary polygon's, and the PLY (if given) holding the same
 * vertices and faces. Exit 0 if all holds.
 */
#include "surface/surface.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *msg, long a, long b)
{
	fprintf(stderr, "check_model: %s (%ld, %ld)\n", msg, a, b);
	return 1;
}

typedef struct edge {
	uint32_t a, b;
} edge;

static int cmp_edge(const void *x, const void *y)
{
	const edge *p = x, *q = y;

	if (p->a != q->a)
		return p->a < q->a ? -1 : 1;
	return (p->b > q->b) - (p->b < q->b);
}

static int has(const edge *e, size_t n, uint32_t a, uint32_t b)
{
	edge k = { a, b };

	return bsearch(&k, e, n, sizeof(*e), cmp_edge) != NULL;
}

int main(int argc, char **argv)
{
	surf_point *p = NULL;
	surf_tri *t = NULL;
	uint32_t *bnd = NULL;
	size_t n, nt, nb, k, ne;
	char err[512];
	edge *e;
	double area_t = 0, area_b = 0;
	FILE *f;

	if (argc < 4)
		return fail("usage: check_model A SURFACE BOUNDARY [PLY]", 0, 0);
	if (!(f = fopen(argv[1], "r")) || surf_points_read(f, argv[1], &p, &n, err, sizeof(err)))
		return fail(err, 0, 0);
	fclose(f);
	if (!(f = fopen(argv[2], "r")) || surf_tris_read(f, argv[2], n, &t, &nt, err, sizeof(err)))
		return fail(err, 0, 0);
	fclose(f);
	if (!(f = fopen(argv[3], "r")) ||
	    surf_indices_read(f, argv[3], n, &bnd, &nb, err, sizeof(err)))
		return fail(err, 0, 0);
	fclose(f);
	if (surf_boundary_check(p, n, bnd, nb, NULL, NULL) != 0)
		return fail("boundary not simple and counter-clockwise", 0, 0);
	e = malloc(3 * nt * sizeof(*e));
	for (k = 0; k < nt; k++) {
		const uint32_t *v = t[k].v;
		double a[2] = { p[v[0]].x, p[v[0]].y }, b[2] = { p[v[1]].x, p[v[1]].y };
		double c[2] = { p[v[2]].x, p[v[2]].y };

		if (!(surf_orient2d(a, b, c) > 0))
			return fail("triangle not counter-clockwise", (long)k, 0);
		area_t += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
		e[3 * k] = (edge){ v[0], v[1] };
		e[3 * k + 1] = (edge){ v[1], v[2] };
		e[3 * k + 2] = (edge){ v[2], v[0] };
	}
	ne = 3 * nt;
	qsort(e, ne, sizeof(*e), cmp_edge);
	for (k = 1; k < ne; k++)
		if (!cmp_edge(&e[k - 1], &e[k]))
			return fail("directed edge used twice", e[k].a, e[k].b);
	/* unpaired edges are the boundary's segments, and each of those is used */
	{
		size_t unpaired = 0;

		for (k = 0; k < ne; k++)
			if (!has(e, ne, e[k].b, e[k].a))
				unpaired++;
		for (k = 0; k < nb; k++)
			if (!has(e, ne, bnd[k], bnd[(k + 1) % nb]))
				return fail("boundary segment not an edge of a triangle",
					    bnd[k], bnd[(k + 1) % nb]);
		if (unpaired != nb)
			return fail("unpaired edges vs boundary segments", (long)unpaired,
				    (long)nb);
	}
	for (k = 0; k < nb; k++) {
		const surf_point *u = &p[bnd[k]], *v = &p[bnd[(k + 1) % nb]];

		area_b += 0.5 * ((u->x - p[bnd[0]].x) * (v->y - p[bnd[0]].y) -
				 (v->x - p[bnd[0]].x) * (u->y - p[bnd[0]].y));
	}
	if (fabs(area_t - area_b) > 1e-9 * area_b)
		return fail("triangle area differs from the boundary's", (long)area_t,
			    (long)area_b);
	if (argc > 4) {
		char line[256], fmt[64] = "";
		long nv = -1, nf = -1;

		if (!(f = fopen(argv[4], "rb")))
			return fail("cannot open the PLY", 0, 0);
		while (fgets(line, sizeof(line), f) && strcmp(line, "end_header\n")) {
			sscanf(line, "format %63s", fmt);
			sscanf(line, "element vertex %ld", &nv);
			sscanf(line, "element face %ld", &nf);
		}
		if (strcmp(fmt, "binary_little_endian") || nv != (long)n || nf != (long)nt)
			return fail("PLY header", nv, nf);
		for (k = 0; k < n; k++) {
			float xyz[3];

			if (fread(xyz, 4, 3, f) != 3 || xyz[0] != (float)p[k].x ||
			    xyz[1] != (float)p[k].y || xyz[2] != (float)p[k].z)
				return fail("PLY vertex", (long)k, 0);
		}
		for (k = 0; k < nt; k++) {
			unsigned char c;
			int32_t v[3];

			if (fread(&c, 1, 1, f) != 1 || c != 3 || fread(v, 4, 3, f) != 3 ||
			    (uint32_t)v[0] != t[k].v[0] || (uint32_t)v[1] != t[k].v[1] ||
			    (uint32_t)v[2] != t[k].v[2])
				return fail("PLY face", (long)k, 0);
		}
		if (fgetc(f) != EOF)
			return fail("PLY: trailing bytes", 0, 0);
		fclose(f);
	}
	printf("check_model: %zu triangles, %zu boundary segments, area %.1f mm^2: ok\n",
	       nt, nb, area_t);
	free(p);
	free(t);
	free(bnd);
	free(e);
	return 0;
}
