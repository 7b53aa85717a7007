/*
 * viewer_fixture DIR: writes the models the command tests use.
 *   DIR/lattice, DIR/lattice.boundary   a 6 x 5 lattice, 1 mm apart, and
 *                                        its 18-vertex outline
 *   DIR/back, DIR/back.surface,          the synthetic back of synth.c
 *   DIR/back.boundary                    (41 x 51, a 12 mm hump)
 *   DIR/bad.surface                      back's triangles + one naming a
 *                                        missing point (line 3001)
 *   DIR/empty                            an empty points file
 */
#include "tests/viewer/synth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static FILE *open_out(const char *dir, const char *name)
{
	char path[4096];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	f = fopen(path, "w");
	if (!f)
		perror(path);
	return f;
}

static int write_points(const char *dir, const char *name,
			const surf_point *p, size_t n)
{
	FILE *f = open_out(dir, name);
	size_t i;

	if (!f)
		return -1;
	for (i = 0; i < n; i++)
		fprintf(f, "%.6f %.6f %.6f\n", p[i].x, p[i].y, p[i].z);
	return fclose(f);
}

static int write_indices(const char *dir, const char *name, const uint32_t *v,
			 size_t n)
{
	FILE *f = open_out(dir, name);
	size_t i;

	if (!f)
		return -1;
	for (i = 0; i < n; i++)
		fprintf(f, "%u\n", v[i]);
	return fclose(f);
}

static int write_tris(const char *dir, const char *name, const surf_tri *t,
		      size_t n, int bad)
{
	FILE *f = open_out(dir, name);
	size_t i;

	if (!f)
		return -1;
	for (i = 0; i < n; i++) {
		if (bad && i == 3000)
			fprintf(f, "%u %u 999999\n", t[i].v[0], t[i].v[1]);
		else
			fprintf(f, "%u %u %u\n", t[i].v[0], t[i].v[1], t[i].v[2]);
	}
	return fclose(f);
}

int main(int argc, char **argv)
{
	static const uint32_t outline[18] = { 0,  1,  2,  3,  4,  5,  11, 17, 23,
					      29, 28, 27, 26, 25, 24, 18, 12, 6 };
	surf_point lat[30];
	synth_opts o;
	synth_back b;
	FILE *f;
	int i, j, rc = 0;

	if (argc != 2) {
		fprintf(stderr, "usage: viewer_fixture DIR\n");
		return 2;
	}
	for (j = 0; j < 5; j++)
		for (i = 0; i < 6; i++)
			lat[j * 6 + i] = (surf_point){ i, j, -1000 + 0.1 * i };
	rc |= write_points(argv[1], "lattice", lat, 30);
	rc |= write_indices(argv[1], "lattice.boundary", outline, 18);
	synth_defaults(&o);
	o.hump = 12;
	o.jitter = 1.0;
	if (synth_make(&o, &b))
		return 1;
	rc |= write_points(argv[1], "back", b.pts, b.n_pts);
	rc |= write_tris(argv[1], "back.surface", b.tris, b.n_tris, 0);
	rc |= write_tris(argv[1], "bad.surface", b.tris, b.n_tris, 1);
	rc |= write_indices(argv[1], "back.boundary", b.bound, b.n_bound);
	f = open_out(argv[1], "empty");
	if (!f || fclose(f))
		rc = -1;
	synth_free(&b);
	return rc ? 1 : 0;
}
