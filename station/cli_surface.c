/* The surface stages of the CLI: boundary, triangulate, export. */
#include "station/cli_surface.h"
#include "station/station.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int st_parse_grid(const char *s, unsigned *rows, unsigned *cols)
{
	char *end;
	unsigned long r, c;

	errno = 0;
	r = strtoul(s, &end, 10);
	if (end == s || (*end != 'x' && *end != 'X') || errno)
		return -EINVAL;
	s = end + 1;
	c = strtoul(s, &end, 10);
	if (end == s || *end || errno || r < 2 || c < 2 || r > 4096 || c > 4096)
		return -EINVAL;
	*rows = (unsigned)r;
	*cols = (unsigned)c;
	return 0;
}

/* Names the crossing segments of a bad boundary (lines are 1-based). */
static int check_boundary(const char *path, const surf_point *pts,
			  size_t n_pts, const uint32_t *idx, size_t n_idx)
{
	size_t a, b;
	int rc = surf_boundary_check(pts, n_pts, idx, n_idx, &a, &b);

	if (rc == 0)
		return 0;
	if (rc == SURF_E_BOUNDARY && a < n_idx && b < n_idx &&
	    idx[a] == idx[b])
		fprintf(stderr, "%s: %s:%zu: point %u is already on line %zu\n",
			st_progname, path, b + 1, (unsigned)idx[b], a + 1);
	else if (rc == SURF_E_BOUNDARY && a < n_idx && b < n_idx)
		fprintf(stderr,
			"%s: %s:%zu: segment %u-%u (lines %zu-%zu) crosses segment "
			"%u-%u (lines %zu-%zu)\n", st_progname, path, b + 1,
			(unsigned)idx[a], (unsigned)idx[(a + 1) % n_idx], a + 1,
			(a + 1) % n_idx + 1, (unsigned)idx[b],
			(unsigned)idx[(b + 1) % n_idx], b + 1, (b + 1) % n_idx + 1);
	else if (rc == SURF_E_BOUNDARY)
		fprintf(stderr,
			"%s: %s:1: the boundary is not counter-clockwise seen from +z "
			"(or has no area)\n", st_progname, path);
	else
		fprintf(stderr, "%s: %s:1: %s\n", st_progname, path,
			surf_strerror(rc));
	return ST_EXIT_INPUT;
}

int st_stage_boundary(const char *points, const char *out,
		      enum st_boundary_method method, unsigned rows,
		      unsigned cols, const char *del)
{
	char labels_path[PATH_MAX];
	surf_point *pts = NULL;
	uint32_t *dl = NULL, *idx = NULL;
	int32_t *labels = NULL;
	size_t n = 0, n_del = 0, h = 0, n_out = 0;
	uint32_t first_out;
	double t0, ms;
	int rc, used_labels = 0;
	surf_boundary_report rep;

	memset(&rep, 0, sizeof(rep));
	rc = st_file_load_points(points, &pts, &n);
	if (rc)
		return rc;
	if (del) {
		rc = st_file_load_indices(del, n, 1, &dl, &n_del);
		if (rc)
			goto out;
	}
	idx = malloc((surf_boundary_bound(n) + 1) * sizeof(*idx));
	rc = ST_EXIT_FAIL;
	if (!idx)
		goto out;
	snprintf(labels_path, sizeof(labels_path), "%s.labels", points);
	if (method == ST_BOUNDARY_LABELS ||
	    (method == ST_BOUNDARY_AUTO && st_file_exists(labels_path))) {
		int e;

		const char *why;
		size_t k;

		rc = st_file_load_labels(labels_path, n, &labels);
		if (rc)
			goto out;
		/* deleted points are no part of the lattice */
		for (k = 0; k < n_del; k++)
			labels[2 * dl[k]] = labels[2 * dl[k] + 1] = -1;
		t0 = st_file_now_ms();
		e = surf_boundary_from_labels(pts, labels, n, idx,
					      surf_boundary_bound(n), &h);
		ms = st_file_now_ms() - t0;
		why = e == SURF_E_DUPLICATE ? "two points carry the same label" :
					      surf_strerror(e);
		if (e == 0) {
			used_labels = 1;
			printf("%s: from the labels' outer contour: %zu vertices "
			       "(%.2f ms)\n", out, h, ms);
		} else if (method == ST_BOUNDARY_LABELS) {
			fprintf(stderr, "%s: %s: no boundary from the labels: %s\n",
				st_progname, labels_path, why);
			rc = ST_EXIT_FAIL;
			goto out;
		} else {
			fprintf(stderr,
				"%s: %s: no boundary from the labels (%s); using the "
				"thesis method\n", st_progname, labels_path, why);
		}
	}
	if (!used_labels) {
		surf_boundary_opts o = { .rows = rows, .cols = cols };
		int e;

		t0 = st_file_now_ms();
		e = surf_boundary_generate(pts, n, dl, n_del, &o, idx,
					   surf_boundary_bound(n), &h, &rep);
		ms = st_file_now_ms() - t0;
		if (e < 0) {
			fprintf(stderr, "%s: %s: boundary generation failed: %s\n",
				st_progname, points, surf_strerror(e));
			rc = e == SURF_E_NONFINITE || e == SURF_E_INDEX ?
				     ST_EXIT_INPUT : ST_EXIT_FAIL;
			goto out;
		}
		printf("%s: thesis 3.5.3 method, grid %ux%u: %zu vertices (%zu "
		       "before the angle constraint, %zu smoothed), %zu points "
		       "enclosed, %zu traced into concavities, %zu crossings "
		       "repaired%s (%.2f ms)\n", out, rep.rows, rep.cols, h,
		       rep.n_preliminary, rep.n_smoothed, rep.n_enclosed,
		       rep.n_traced, rep.n_repaired,
		       rep.fallback ? ", started from the convex hull" : "", ms);
	}
	rc = ST_EXIT_FAIL;
	if (surf_boundary_check(pts, n, idx, h, NULL, NULL) != 0) {
		fprintf(stderr, "%s: %s: internal error: boundary not simple\n",
			st_progname, out);
		goto out;
	}
	if (surf_boundary_count_outside(pts, n, dl, n_del, idx, h, &n_out,
					&first_out) == 0 && n_out)
		printf("%s: %zu points outside the boundary (first: %u); they "
		       "will be left out\n", out, n_out, (unsigned)first_out);
	rc = st_file_save_indices(out, idx, h);
out:
	free(pts);
	free(dl);
	free(idx);
	free(labels);
	return rc;
}

int st_stage_triangulate(const char *points, const char *boundary,
			 const char *del, int strict, const char *out)
{
	surf_point *pts = NULL;
	uint32_t *bnd = NULL, *dl = NULL;
	surf_tri *tris = NULL;
	surf_mclain *m = NULL;
	size_t n = 0, n_b = 0, n_del = 0, n_tris = 0, cap;
	surf_mclain_report rep;
	surf_mclain_opts o;
	double t0, ms;
	int rc, e;

	memset(&rep, 0, sizeof(rep));
	memset(&o, 0, sizeof(o));
	rc = st_file_load_points(points, &pts, &n);
	if (rc)
		return rc;
	if (boundary) {
		rc = st_file_load_indices(boundary, n, 0, &bnd, &n_b);
		if (rc)
			goto out;
		rc = check_boundary(boundary, pts, n, bnd, n_b);
		if (rc)
			goto out;
	}
	if (del) {
		rc = st_file_load_indices(del, n, 1, &dl, &n_del);
		if (rc)
			goto out;
	}
	o.boundary = bnd;
	o.n_boundary = n_b;
	o.deleted = dl;
	o.n_deleted = n_del;
	o.strict = strict;
	cap = surf_mclain_bound(n);
	rc = ST_EXIT_FAIL;
	tris = malloc((cap ? cap : 1) * sizeof(*tris));
	if (!tris || surf_mclain_new(n, &m) < 0) {
		fprintf(stderr, "%s: out of memory\n", st_progname);
		goto out;
	}
	t0 = st_file_now_ms();
	e = surf_mclain_run(m, pts, n, &o, tris, cap, &n_tris, &rep);
	ms = st_file_now_ms() - t0;
	if (e < 0) {
		if (e == SURF_E_DUPLICATE)
			fprintf(stderr,
				"%s: %s:%u: point %u coincides with point %u "
				"(line %u) in x-y (--strict)\n", st_progname,
				points, (unsigned)rep.first_duplicate + 1,
				(unsigned)rep.first_duplicate,
				(unsigned)rep.first_duplicate_of,
				(unsigned)rep.first_duplicate_of + 1);
		else
			fprintf(stderr, "%s: %s: triangulation failed: %s\n",
				st_progname, points, surf_strerror(e));
		rc = e == SURF_E_DUPLICATE || e == SURF_E_NONFINITE ||
				     e == SURF_E_INDEX || e == SURF_E_BOUNDARY ?
			     ST_EXIT_INPUT : ST_EXIT_FAIL;
		goto out;
	}
	if (rep.n_duplicates)
		fprintf(stderr,
			"%s: %s: %zu coincident points left out (first: point "
			"%u = point %u)\n", st_progname, points, rep.n_duplicates,
			(unsigned)rep.first_duplicate,
			(unsigned)rep.first_duplicate_of);
	printf("%s: McLain %s: %zu triangles from %zu points (%zu outside the "
	       "boundary, %zu deleted) in %.3f ms\n", out,
	       bnd ? "under the boundary" : "unconstrained", n_tris, rep.n_used,
	       rep.n_outside, n_del, ms);
	rc = st_file_save_tris(out, tris, n_tris);
out:
	surf_mclain_free(m);
	free(pts);
	free(bnd);
	free(dl);
	free(tris);
	return rc;
}

int st_stage_export(const char *points, const char *surface,
		    enum st_mesh_format fmt, const char *out)
{
	surf_point *pts = NULL;
	surf_tri *tris = NULL;
	size_t n = 0, n_tris = 0;
	double t0;
	int rc;

	rc = st_file_load_points(points, &pts, &n);
	if (rc)
		return rc;
	rc = st_file_load_tris(surface, n, &tris, &n_tris);
	if (rc)
		goto out;
	t0 = st_file_now_ms();
	rc = st_file_save_mesh(out, fmt, pts, n, tris, n_tris);
	if (!rc)
		printf("%s: %zu vertices, %zu triangles (%.2f ms)\n", out, n,
		       n_tris, st_file_now_ms() - t0);
out:
	free(pts);
	free(tris);
	return rc;
}
