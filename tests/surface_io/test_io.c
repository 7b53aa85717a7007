/*
 * surface.io.*, surface.export.*, surface.quality.*: the readers of the
 * visit formats on good and bad input, the mesh writers re-read by small
 * independent readers here, and the thesis 4.1 quality figures.
 * Usage: test_io CASE
 */
#include "surface/surface.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tests/check.h"

static int failures;


static FILE *mem(const char *text)
{
	return fmemopen((void *)text, strlen(text), "r");
}

/* ------------------------------------------------------------ parsers */

typedef struct bad {
	const char *kind; /* points, indices, tris, labels */
	const char *text;
	int rc;
	const char *where; /* expected "name:line:" prefix */
	const char *why;   /* a word of the reason */
} bad;

static const bad bad_inputs[] = {
	{ "points", "", SURF_E_EMPTY, "A:1:", "empty" },
	{ "points", "1 2 3\n4 5 nan\n", SURF_E_NONFINITE, "A:2:", "finite" },
	{ "points", "1 2 3\n4 5 inf\n", SURF_E_NONFINITE, "A:2:", "finite" },
	{ "points", "1 2 3\n4 5\n", SURF_E_PARSE, "A:2:", "expected 3" },
	{ "points", "1 2 3\n4 5 6 7\n", SURF_E_PARSE, "A:2:", "more than 3" },
	{ "points", "1 2 3\n4 5 6x\n", SURF_E_PARSE, "A:2:", "not a number" },
	{ "points", "1 2 3\n\n4 5 6\n", SURF_E_PARSE, "A:2:", "empty line" },
	{ "points", "1 2 3\n4 5 1e999\n", SURF_E_PARSE, "A:2:", "out of range" },
	{ "points", "1 2 3\n4 -5e13 1\n", SURF_E_PARSE, "A:2:", "out of range" },
	{ "points", "1 2 3\n4 5", SURF_E_PARSE, "A:2:", "expected 3" },
	{ "points", "1 2 3\n4 5 6e", SURF_E_PARSE, "A:2:", "not a number" },
	{ "points", "1 2 3\n4,5,6\n", SURF_E_PARSE, "A:2:", "not a number" },
	{ "indices", "", SURF_E_EMPTY, "A.boundary:1:", "empty" },
	{ "indices", "0\n1\n9\n", SURF_E_INDEX, "A.boundary:3:", "out of range" },
	{ "indices", "0\n1\n-1\n", SURF_E_INDEX, "A.boundary:3:", "out of range" },
	{ "indices", "0\n1\n0\n", SURF_E_PARSE, "A.boundary:3:", "repeated (first on line 1)" },
	{ "indices", "0\n1 2\n", SURF_E_PARSE, "A.boundary:2:", "more than 1" },
	{ "indices", "0\n1.5\n", SURF_E_PARSE, "A.boundary:2:", "not an integer" },
	{ "indices", "0\n99999999999999999999999\n", SURF_E_INDEX, "A.boundary:2:", "out of range" },
	{ "tris", "0 1 2\n0 1 5\n", SURF_E_INDEX, "A.surface:2:", "out of range" },
	{ "tris", "0 1 2\n0 1 1\n", SURF_E_PARSE, "A.surface:2:", "repeats" },
	{ "tris", "0 1 2\n0 1\n", SURF_E_PARSE, "A.surface:2:", "expected 3" },
	{ "tris", "0 1 2 3\n", SURF_E_PARSE, "A.surface:1:", "more than 3" },
	{ "labels", "0 0\n0 1\n", SURF_E_PARSE, "A.labels:2:", "2 labels for 5" },
	{ "labels", "0 0\n0 1\n1 0\n1 1\n2 2\n3 3\n", SURF_E_PARSE, "A.labels:6:", "more labels" },
	{ "labels", "0 0\n-1 4\n", SURF_E_PARSE, "A.labels:2:", "both" },
	{ "labels", "0 0\n-2 -2\n", SURF_E_PARSE, "A.labels:2:", "not in" },
	{ "labels", "0 0\n0\n", SURF_E_PARSE, "A.labels:2:", "expected 2" },
};

static int parse(const bad *b, char *err, size_t len)
{
	FILE *f = mem(b->text);
	int rc = -1;

	if (!strcmp(b->kind, "points")) {
		surf_point *p = NULL;
		size_t n;

		rc = surf_points_read(f, "A", &p, &n, err, len);
		free(p);
	} else if (!strcmp(b->kind, "indices")) {
		uint32_t *i = NULL;
		size_t n;

		rc = surf_indices_read(f, "A.boundary", 5, &i, &n, err, len);
		free(i);
	} else if (!strcmp(b->kind, "tris")) {
		surf_tri *t = NULL;
		size_t n;

		rc = surf_tris_read(f, "A.surface", 5, &t, &n, err, len);
		free(t);
	} else {
		int32_t *l = NULL;

		rc = surf_labels_read(f, "A.labels", 5, &l, err, len);
		free(l);
	}
	fclose(f);
	return rc;
}

static void case_bad(const char *kind)
{
	size_t k, m = 0;

	for (k = 0; k < sizeof(bad_inputs) / sizeof(bad_inputs[0]); k++) {
		const bad *b = &bad_inputs[k];
		char err[256] = "";
		int rc;

		if (strcmp(b->kind, kind))
			continue;
		m++;
		rc = parse(b, err, sizeof(err));
		CHECK_COUNT(rc == b->rc, "%s input %zu: rc %d (%s), expected %d; '%s'", kind,
		      k, rc, surf_strerror(rc), b->rc, err);
		CHECK_COUNT(!strncmp(err, b->where, strlen(b->where)),
		      "%s input %zu: message '%s' does not start with '%s'", kind, k,
		      err, b->where);
		CHECK_COUNT(strstr(err, b->why) != NULL,
		      "%s input %zu: message '%s' does not say '%s'", kind, k, err,
		      b->why);
		printf("%-8s %-34.34s -> %s\n", kind, b->text, err);
	}
	CHECK_COUNT(m > 0, "no inputs for %s", kind);
}

static void case_roundtrip(void)
{
	surf_point p[3] = { { -185.5483807, 73.99100267, -1291.076566 },
			    { 1e-300, -0.0, 1e11 },
			    { 123456.789, -0.001, 3 } };
	surf_point *q = NULL;
	uint32_t idx[4] = { 3, 0, 2, 1 }, *ri = NULL;
	surf_tri t[2] = { { { 0, 1, 2 } }, { { 2, 1, 3 } } }, *rt = NULL;
	int32_t lab[6] = { 0, 1, -1, -1, 40, 50 }, *rl = NULL;
	char buf[4096], err[256];
	size_t n, k;
	FILE *f;

	f = fmemopen(buf, sizeof(buf), "w");
	CHECK_COUNT(surf_points_write(f, p, 3) == 0, "write");
	fclose(f);
	f = mem(buf);
	CHECK_COUNT(surf_points_read(f, "A", &q, &n, err, sizeof(err)) == 0, "%s", err);
	fclose(f);
	CHECK_COUNT(n == 3, "n %zu", n);
	for (k = 0; q && k < 3; k++)
		CHECK_COUNT(fabs(q[k].x - p[k].x) <= 1e-9 * fabs(p[k].x) &&
		      fabs(q[k].y - p[k].y) <= 1e-9 * fabs(p[k].y) &&
		      fabs(q[k].z - p[k].z) <= 1e-9 * fabs(p[k].z), "point %zu", k);
	free(q);
	/* CRLF, blanks, no final newline */
	f = mem("1 2 3\r\n\t4  5 6 \r\n7 8 9");
	CHECK_COUNT(surf_points_read(f, "A", &q, &n, err, sizeof(err)) == 0 && n == 3 &&
	      q[2].z == 9, "CRLF: %s", err);
	fclose(f);
	free(q);

	f = fmemopen(buf, sizeof(buf), "w");
	CHECK_COUNT(surf_indices_write(f, idx, 4) == 0, "write");
	fclose(f);
	f = mem(buf);
	CHECK_COUNT(surf_indices_read(f, "B", 4, &ri, &n, err, sizeof(err)) == 0 && n == 4 &&
	      !memcmp(ri, idx, sizeof(idx)), "indices: %s", err);
	fclose(f);
	free(ri);

	f = fmemopen(buf, sizeof(buf), "w");
	CHECK_COUNT(surf_tris_write(f, t, 2) == 0, "write");
	fclose(f);
	f = mem(buf);
	CHECK_COUNT(surf_tris_read(f, "S", 4, &rt, &n, err, sizeof(err)) == 0 && n == 2 &&
	      !memcmp(rt, t, sizeof(t)), "tris: %s", err);
	fclose(f);
	free(rt);

	f = fmemopen(buf, sizeof(buf), "w");
	CHECK_COUNT(surf_labels_write(f, lab, 3) == 0, "write");
	fclose(f);
	f = mem(buf);
	CHECK_COUNT(surf_labels_read(f, "L", 3, &rl, err, sizeof(err)) == 0 &&
	      !memcmp(rl, lab, sizeof(lab)), "labels: %s", err);
	fclose(f);
	free(rl);
	CHECK_COUNT(!strcmp(surf_strerror(SURF_E_COLLINEAR), "all points are collinear"),
	      "strerror");
	CHECK_COUNT(strlen(surf_strerror(-5)) > 0 && strcmp(surf_strerror(-5), "unknown error"),
	      "errno text");
	CHECK_COUNT(!strcmp(surf_strerror(-9999), "unknown error"), "unknown");
}

/* ------------------------------------------------------------- export */

/* A 4 x 3 lattice on a tilted plane, split into triangles. */
static void mesh(surf_point *p, surf_tri *t, size_t *n_tris)
{
	int r, c;
	size_t m = 0;

	for (r = 0; r < 3; r++)
		for (c = 0; c < 4; c++) {
			p[r * 4 + c].x = c * 9.5 - 14.25;
			p[r * 4 + c].y = r * 9.0 + 0.125;
			p[r * 4 + c].z = -1300 + 0.5 * c;
		}
	for (r = 0; r < 2; r++)
		for (c = 0; c < 3; c++) {
			uint32_t a = (uint32_t)(r * 4 + c), b = a + 1, d = a + 4, e = a + 5;

			t[m++] = (surf_tri){ { a, b, e } };
			t[m++] = (surf_tri){ { a, e, d } };
		}
	*n_tris = m;
}

static uint32_t le32(const unsigned char *b)
{
	return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
	       (uint32_t)b[3] << 24;
}

static float lef(const unsigned char *b)
{
	uint32_t v = le32(b);
	float f;

	memcpy(&f, &v, 4);
	return f;
}

static const char *ply_header(const char *format)
{
	static char h[512];

	snprintf(h, sizeof(h),
		 "ply\nformat %s 1.0\n"
		 "comment trunk-surface station, units mm, station frame\n"
		 "element vertex 12\nproperty float x\nproperty float y\n"
		 "property float z\nelement face 12\n"
		 "property list uchar int vertex_indices\nend_header\n", format);
	return h;
}

static void case_export(const char *which)
{
	surf_point p[12];
	surf_tri t[12];
	size_t nt, len, k;
	char *buf = NULL;
	FILE *f = open_memstream(&buf, &len);
	int rc;

	mesh(p, t, &nt);
	if (!strcmp(which, "ply_binary"))
		rc = surf_export_ply(f, p, 12, t, nt, 1);
	else if (!strcmp(which, "ply_ascii"))
		rc = surf_export_ply(f, p, 12, t, nt, 0);
	else if (!strcmp(which, "obj"))
		rc = surf_export_obj(f, p, 12, t, nt);
	else
		rc = surf_export_stl(f, p, 12, t, nt);
	fclose(f);
	CHECK_COUNT(rc == 0, "%s: %s", which, surf_strerror(rc));
	if (!strcmp(which, "ply_binary")) {
		const char *h = ply_header("binary_little_endian");
		const unsigned char *b = (const unsigned char *)buf + strlen(h);

		CHECK_COUNT(len == strlen(h) + 12 * 12 + nt * 13, "size %zu", len);
		CHECK_COUNT(!strncmp(buf, h, strlen(h)), "header:\n%.*s", (int)strlen(h), buf);
		for (k = 0; k < 12; k++)
			CHECK_COUNT(lef(b + 12 * k) == (float)p[k].x &&
			      lef(b + 12 * k + 4) == (float)p[k].y &&
			      lef(b + 12 * k + 8) == (float)p[k].z, "vertex %zu", k);
		b += 12 * 12;
		for (k = 0; k < nt; k++)
			CHECK_COUNT(b[13 * k] == 3 && le32(b + 13 * k + 1) == t[k].v[0] &&
			      le32(b + 13 * k + 5) == t[k].v[1] &&
			      le32(b + 13 * k + 9) == t[k].v[2], "face %zu", k);
	} else if (!strcmp(which, "ply_ascii")) {
		const char *h = ply_header("ascii");
		FILE *r;

		CHECK_COUNT(!strncmp(buf, h, strlen(h)), "header:\n%.*s", (int)strlen(h), buf);
		r = fmemopen(buf + strlen(h), len - strlen(h), "r");
		for (k = 0; k < 12; k++) {
			float x, y, z;

			CHECK_COUNT(fscanf(r, "%f %f %f", &x, &y, &z) == 3 && x == (float)p[k].x &&
			      y == (float)p[k].y && z == (float)p[k].z, "vertex %zu", k);
		}
		for (k = 0; k < nt; k++) {
			unsigned c, a, b2, d;

			CHECK_COUNT(fscanf(r, "%u %u %u %u", &c, &a, &b2, &d) == 4 && c == 3 &&
			      a == t[k].v[0] && b2 == t[k].v[1] && d == t[k].v[2],
			      "face %zu", k);
		}
		fclose(r);
	} else if (!strcmp(which, "obj")) {
		FILE *r = fmemopen(buf, len, "r");
		char line[256];
		size_t nv = 0, nf = 0;

		while (fgets(line, sizeof(line), r)) {
			double x, y, z;
			unsigned a, b2, c;

			if (sscanf(line, "v %lf %lf %lf", &x, &y, &z) == 3) {
				CHECK_COUNT(nv < 12 && fabs(x - p[nv].x) < 1e-9 &&
				      fabs(y - p[nv].y) < 1e-9 && fabs(z - p[nv].z) < 1e-9,
				      "v %zu", nv);
				nv++;
			} else if (sscanf(line, "f %u %u %u", &a, &b2, &c) == 3) {
				CHECK_COUNT(nf < nt && a == t[nf].v[0] + 1 && b2 == t[nf].v[1] + 1 &&
				      c == t[nf].v[2] + 1, "f %zu", nf);
				nf++;
			} else {
				CHECK_COUNT(line[0] == '#', "unexpected line '%s'", line);
			}
		}
		fclose(r);
		CHECK_COUNT(nv == 12 && nf == nt, "%zu v, %zu f", nv, nf);
	} else {
		const unsigned char *b = (const unsigned char *)buf;

		CHECK_COUNT(len == 84 + 50 * nt, "size %zu", len);
		CHECK_COUNT(strncmp(buf, "solid", 5) != 0, "binary STL must not start with solid");
		CHECK_COUNT(le32(b + 80) == nt, "count %u", le32(b + 80));
		for (k = 0; k < nt; k++) {
			const unsigned char *rec = b + 84 + 50 * k;
			int v, j;
			double ux = p[t[k].v[1]].x - p[t[k].v[0]].x;
			double uy = p[t[k].v[1]].y - p[t[k].v[0]].y;
			double uz = p[t[k].v[1]].z - p[t[k].v[0]].z;
			double vx = p[t[k].v[2]].x - p[t[k].v[0]].x;
			double vy = p[t[k].v[2]].y - p[t[k].v[0]].y;
			double vz = p[t[k].v[2]].z - p[t[k].v[0]].z;
			double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz;
			double nz = ux * vy - uy * vx, nl = sqrt(nx * nx + ny * ny + nz * nz);

			CHECK_COUNT(fabs(lef(rec) - nx / nl) < 1e-6 && fabs(lef(rec + 4) - ny / nl) < 1e-6 &&
			      fabs(lef(rec + 8) - nz / nl) < 1e-6 && lef(rec + 8) > 0,
			      "normal %zu (toward the camera)", k);
			for (v = 0; v < 3; v++)
				for (j = 0; j < 3; j++) {
					const surf_point *q = &p[t[k].v[v]];
					double want = j == 0 ? q->x : j == 1 ? q->y : q->z;

					CHECK_COUNT(lef(rec + 12 + 12 * v + 4 * j) == (float)want,
					      "tri %zu vertex %d", k, v);
				}
		}
	}
	free(buf);
	{
		surf_tri badt = { { 0, 1, 12 } };
		FILE *z = fopen("/dev/null", "w");

		CHECK_COUNT(surf_export_ply(z, p, 12, &badt, 1, 1) == SURF_E_INDEX, "index");
		CHECK_COUNT(surf_export_stl(z, p, 12, &badt, 1) == SURF_E_INDEX, "index");
		CHECK_COUNT(surf_export_obj(z, p, 12, &badt, 1) == SURF_E_INDEX, "index");
		fclose(z);
	}
}

/* ------------------------------------------------------------ quality */

static void case_quality(const char *which)
{
	enum { K = 12 };
	surf_point p[(K + 1) * (K + 1)];
	surf_tri t[2 * K * K];
	surf_quality q;
	size_t m = 0;
	int r, c;

	if (!strcmp(which, "equilateral")) {
		/* a hexagonal lattice: all triangles equilateral */
		for (r = 0; r <= K; r++)
			for (c = 0; c <= K; c++) {
				p[r * (K + 1) + c].x = c + 0.5 * r;
				p[r * (K + 1) + c].y = r * sqrt(3) / 2;
				p[r * (K + 1) + c].z = 7;
			}
	} else {
		double tilt = !strcmp(which, "tilted_plane") ? 0.5 : 0;

		for (r = 0; r <= K; r++)
			for (c = 0; c <= K; c++) {
				p[r * (K + 1) + c].x = c * 8.0;
				p[r * (K + 1) + c].y = r * 8.0;
				p[r * (K + 1) + c].z = -1300 + tilt * c * 8.0;
			}
	}
	for (r = 0; r < K; r++)
		for (c = 0; c < K; c++) {
			uint32_t a = (uint32_t)(r * (K + 1) + c), b = a + 1;
			uint32_t d = a + K + 1, e = d + 1;

			if (!strcmp(which, "equilateral")) {
				t[m++] = (surf_tri){ { a, b, d } };
				t[m++] = (surf_tri){ { b, e, d } };
			} else {
				t[m++] = (surf_tri){ { a, b, e } };
				t[m++] = (surf_tri){ { a, e, d } };
			}
		}
	CHECK_COUNT(surf_quality_compute(p, sizeof(p) / sizeof(p[0]), t, m, &q) == 0, "compute");
	if (!strcmp(which, "square_lattice")) {
		CHECK_COUNT(fabs(q.angle_ratio_2d - 0.5) < 1e-12, "2-D %.15f", q.angle_ratio_2d);
		CHECK_COUNT(fabs(q.angle_ratio_3d - 0.5) < 1e-12, "3-D %.15f", q.angle_ratio_3d);
		CHECK_COUNT(fabs(q.area_2d - K * K * 64.0) < 1e-6, "area %f", q.area_2d);
		CHECK_COUNT(fabs(q.area_3d - q.area_2d) < 1e-6, "area 3-D %f", q.area_3d);
	} else if (!strcmp(which, "equilateral")) {
		CHECK_COUNT(fabs(q.angle_ratio_2d - 1) < 1e-12, "2-D %.15f", q.angle_ratio_2d);
		CHECK_COUNT(fabs(q.area_2d - 2 * K * K * sqrt(3) / 4) < 1e-9, "area %f", q.area_2d);
	} else {
		/* on z = x/2 the legs are 8*sqrt(1.25) and 8, still at right
		 * angles: the smallest angle is atan(1/sqrt(1.25)) */
		double want = atan2(1, sqrt(1.25)) / (M_PI / 2);

		CHECK_COUNT(fabs(q.angle_ratio_2d - 0.5) < 1e-12, "2-D %.15f", q.angle_ratio_2d);
		CHECK_COUNT(fabs(q.angle_ratio_3d - want) < 1e-12, "3-D %.15f, want %.15f",
		      q.angle_ratio_3d, want);
		CHECK_COUNT(fabs(q.area_3d - q.area_2d * sqrt(1.25)) < 1e-6, "area 3-D %f vs %f",
		      q.area_3d, q.area_2d * sqrt(1.25));
	}
	CHECK_COUNT(q.n_tris == m, "count");
	printf("%s: %zu triangles, ratio 2-D %.6f, 3-D %.6f, area %.3f / %.3f\n",
	       which, q.n_tris, q.angle_ratio_2d, q.angle_ratio_3d, q.area_2d, q.area_3d);
	t[0].v[2] = 100000;
	CHECK_COUNT(surf_quality_compute(p, sizeof(p) / sizeof(p[0]), t, m, &q) == SURF_E_INDEX,
	      "index");
	CHECK_COUNT(surf_quality_compute(p, 3, t, 0, &q) == SURF_E_EMPTY, "empty");
}

/* Every writer reports a full disk (/dev/full, unbuffered) as -EIO. */
static void case_eio(void)
{
	surf_point p[12];
	surf_tri t[12];
	uint32_t idx[3] = { 0, 1, 2 };
	int32_t lab[2] = { 0, 0 };
	size_t nt;
	int k;

	mesh(p, t, &nt);
	for (k = 0; k < 8; k++) {
		FILE *f = fopen("/dev/full", "w");
		int rc;

		if (!f) {
			printf("no /dev/full: skipped\n");
			exit(77);
		}
		setvbuf(f, NULL, _IONBF, 0);
		switch (k) {
		case 0: rc = surf_export_ply(f, p, 12, t, nt, 1); break;
		case 1: rc = surf_export_ply(f, p, 12, t, nt, 0); break;
		case 2: rc = surf_export_obj(f, p, 12, t, nt); break;
		case 3: rc = surf_export_stl(f, p, 12, t, nt); break;
		case 4: rc = surf_points_write(f, p, 12); break;
		case 5: rc = surf_indices_write(f, idx, 3); break;
		case 6: rc = surf_tris_write(f, t, nt); break;
		default: rc = surf_labels_write(f, lab, 1); break;
		}
		CHECK_COUNT(rc == -EIO, "writer %d on a full disk: %d (%s)", k, rc,
		      surf_strerror(rc));
		fclose(f);
	}
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";

	if (!strcmp(c, "points_bad"))
		case_bad("points");
	else if (!strcmp(c, "indices_bad"))
		case_bad("indices");
	else if (!strcmp(c, "tris_bad"))
		case_bad("tris");
	else if (!strcmp(c, "labels_bad"))
		case_bad("labels");
	else if (!strcmp(c, "roundtrip"))
		case_roundtrip();
	else if (!strcmp(c, "eio"))
		case_eio();
	else if (!strcmp(c, "ply_binary") || !strcmp(c, "ply_ascii") ||
		 !strcmp(c, "obj") || !strcmp(c, "stl"))
		case_export(c);
	else if (!strcmp(c, "square_lattice") || !strcmp(c, "equilateral") ||
		 !strcmp(c, "tilted_plane"))
		case_quality(c);
	else {
		fprintf(stderr, "usage: %s CASE\n", argv[0]);
		return 2;
	}
	return failures ? 1 : 0;
}
