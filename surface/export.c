/*
 * Mesh export for other tools (MeshLab, CloudCompare, 3D Slicer): PLY
 * (binary little-endian or ASCII), Wavefront OBJ, binary STL. Every point
 * of the set is written as a vertex (so vertex i is point i of A, also the
 * unused ones); faces are the triangles, counter-clockwise seen from +z, so
 * their normals face the camera.
 */
#include "surface/surface.h"

#include <errno.h>
#include <math.h>
#include <string.h>

static int check_mesh(const surf_point *pts, size_t n_pts,
		      const surf_tri *tris, size_t n_tris)
{
	size_t i;

	if (n_pts > INT32_MAX || n_tris > UINT32_MAX)
		return -EINVAL;
	for (i = 0; i < n_pts; i++)
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y) ||
		    !isfinite(pts[i].z))
			return SURF_E_NONFINITE;
	for (i = 0; i < n_tris; i++)
		if (tris[i].v[0] >= n_pts || tris[i].v[1] >= n_pts ||
		    tris[i].v[2] >= n_pts)
			return SURF_E_INDEX;
	return 0;
}

static void put_u32le(unsigned char *b, uint32_t v)
{
	b[0] = (unsigned char)(v & 0xff);
	b[1] = (unsigned char)((v >> 8) & 0xff);
	b[2] = (unsigned char)((v >> 16) & 0xff);
	b[3] = (unsigned char)((v >> 24) & 0xff);
}

static void put_f32le(unsigned char *b, double d)
{
	float f = (float)d;
	uint32_t v;

	memcpy(&v, &f, sizeof(v));
	put_u32le(b, v);
}

static int out_status(FILE *f)
{
	return ferror(f) ? -EIO : 0;
}

int surf_export_ply(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris, int binary)
{
	size_t i;
	int rc;

	rc = check_mesh(pts, n_pts, tris, n_tris);
	if (rc < 0)
		return rc;
	if (fprintf(f,
		    "ply\n"
		    "format %s 1.0\n"
		    "comment trunk-surface station, units mm, station frame\n"
		    "element vertex %zu\n"
		    "property float x\n"
		    "property float y\n"
		    "property float z\n"
		    "element face %zu\n"
		    "property list uchar int vertex_indices\n"
		    "end_header\n",
		    binary ? "binary_little_endian" : "ascii", n_pts,
		    n_tris) < 0)
		return -EIO;
	for (i = 0; i < n_pts; i++) {
		if (binary) {
			unsigned char b[12];

			put_f32le(b, pts[i].x);
			put_f32le(b + 4, pts[i].y);
			put_f32le(b + 8, pts[i].z);
			if (fwrite(b, sizeof(b), 1, f) != 1)
				return -EIO;
		} else if (fprintf(f, "%.9g %.9g %.9g\n", (double)(float)pts[i].x,
				   (double)(float)pts[i].y,
				   (double)(float)pts[i].z) < 0) {
			return -EIO;
		}
	}
	for (i = 0; i < n_tris; i++) {
		if (binary) {
			unsigned char b[13];

			b[0] = 3;
			put_u32le(b + 1, tris[i].v[0]);
			put_u32le(b + 5, tris[i].v[1]);
			put_u32le(b + 9, tris[i].v[2]);
			if (fwrite(b, sizeof(b), 1, f) != 1)
				return -EIO;
		} else if (fprintf(f, "3 %u %u %u\n", (unsigned)tris[i].v[0],
				   (unsigned)tris[i].v[1],
				   (unsigned)tris[i].v[2]) < 0) {
			return -EIO;
		}
	}
	return out_status(f);
}

int surf_export_obj(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris)
{
	size_t i;
	int rc;

	rc = check_mesh(pts, n_pts, tris, n_tris);
	if (rc < 0)
		return rc;
	if (fprintf(f, "# trunk-surface station, units mm, station frame\n"
		       "# %zu vertices, %zu faces\n", n_pts, n_tris) < 0)
		return -EIO;
	for (i = 0; i < n_pts; i++)
		if (fprintf(f, "v %.10g %.10g %.10g\n", pts[i].x, pts[i].y,
			    pts[i].z) < 0)
			return -EIO;
	for (i = 0; i < n_tris; i++)
		if (fprintf(f, "f %lu %lu %lu\n",
			    (unsigned long)tris[i].v[0] + 1,
			    (unsigned long)tris[i].v[1] + 1,
			    (unsigned long)tris[i].v[2] + 1) < 0)
			return -EIO;
	return out_status(f);
}

int surf_export_stl(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris)
{
	unsigned char head[84];
	size_t i;
	int rc;

	rc = check_mesh(pts, n_pts, tris, n_tris);
	if (rc < 0)
		return rc;
	memset(head, 0, sizeof(head));
	/* The header must not start with "solid" (ASCII STL's keyword). */
	snprintf((char *)head, 80, "binary STL, trunk-surface station, mm");
	put_u32le(head + 80, (uint32_t)n_tris);
	if (fwrite(head, sizeof(head), 1, f) != 1)
		return -EIO;
	for (i = 0; i < n_tris; i++) {
		const surf_point *a = &pts[tris[i].v[0]];
		const surf_point *b = &pts[tris[i].v[1]];
		const surf_point *c = &pts[tris[i].v[2]];
		double u[3] = { b->x - a->x, b->y - a->y, b->z - a->z };
		double v[3] = { c->x - a->x, c->y - a->y, c->z - a->z };
		double nrm[3], len;
		unsigned char rec[50];
		int k;

		nrm[0] = u[1] * v[2] - u[2] * v[1];
		nrm[1] = u[2] * v[0] - u[0] * v[2];
		nrm[2] = u[0] * v[1] - u[1] * v[0];
		len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
		for (k = 0; k < 3; k++)
			put_f32le(rec + 4 * k, len > 0 ? nrm[k] / len : 0.0);
		put_f32le(rec + 12, a->x);
		put_f32le(rec + 16, a->y);
		put_f32le(rec + 20, a->z);
		put_f32le(rec + 24, b->x);
		put_f32le(rec + 28, b->y);
		put_f32le(rec + 32, b->z);
		put_f32le(rec + 36, c->x);
		put_f32le(rec + 40, c->y);
		put_f32le(rec + 44, c->z);
		rec[48] = rec[49] = 0;
		if (fwrite(rec, sizeof(rec), 1, f) != 1)
			return -EIO;
	}
	return out_status(f);
}
