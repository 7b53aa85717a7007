/*
 * surface: points, boundary generation, McLain triangulation (plain and
 * constrained by a boundary), quality measures, mesh export.
 *
 * Pure C11 + libm. Knows nothing else of the station. Opens no file on its
 * own initiative: readers and writers take a FILE * the caller opened.
 * Geometry writes into caller-sized buffers (see the *_bound functions).
 *
 * The 2-D projection plane for triangulation is x-y (thesis 3.1); z is depth.
 * Triangles are counter-clockwise seen from +z.
 */
#ifndef SURFACE_SURFACE_H
#define SURFACE_SURFACE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- errors */

/*
 * Fallible functions return 0 or a negative number: a negative errno
 * (-ENOMEM, -EINVAL, -EIO) or one of these project codes, which lie below
 * -4096 so they never collide with an errno.
 */
#define SURF_ERRORS(X)                                                        \
	X(SURF_E_TOO_FEW, -5001, "fewer than 3 distinct points")              \
	X(SURF_E_COLLINEAR, -5002, "all points are collinear")                \
	X(SURF_E_DUPLICATE, -5003, "coincident (x,y) points")                 \
	X(SURF_E_NONFINITE, -5004, "non-finite coordinate")                   \
	X(SURF_E_BOUNDARY, -5005, "boundary is not a simple polygon")         \
	X(SURF_E_INDEX, -5006, "point index out of range")                    \
	X(SURF_E_PARSE, -5007, "malformed input")                             \
	X(SURF_E_CAPACITY, -5008, "output buffer too small")                  \
	X(SURF_E_EMPTY, -5009, "empty input")

enum surf_error {
#define SURF_ERROR_ENUM(name, value, text) name = value,
	SURF_ERRORS(SURF_ERROR_ENUM)
#undef SURF_ERROR_ENUM
};

/* A static string for any value returned by this module (errno too). */
const char *surf_strerror(int err);

/* ------------------------------------------------------------ the types */

typedef struct surf_point {
	double x, y, z; /* mm, station frame */
} surf_point;

typedef struct surf_tri {
	uint32_t v[3]; /* point indices, counter-clockwise seen from +z */
} surf_tri;

/* A pair found by duplicate detection: `dropped` coincides with `kept`. */
typedef struct surf_dup {
	uint32_t dropped, kept;
} surf_dup;

/* ------------------------------------------------------------ predicates */

/*
 * Exact adaptive predicates (a floating-point filter, exact expansion
 * arithmetic when the filter cannot decide).
 * surf_orient2d: > 0 if a, b, c turn counter-clockwise, < 0 clockwise,
 * 0 collinear. surf_incircle: > 0 if d lies inside the circle through the
 * counter-clockwise a, b, c, < 0 outside, 0 cocircular. Only the sign of
 * the result is meaningful.
 */
double surf_orient2d(const double a[2], const double b[2], const double c[2]);
double surf_incircle(const double a[2], const double b[2], const double c[2],
		     const double d[2]);

/* ---------------------------------------------------------------- McLain */

/*
 * Duplicate (coincident x,y) detection. Writes at most `cap` pairs to `out`
 * (may be NULL when cap is 0) and the total number of pairs to *n_out. The
 * first point of each group (lowest index) is the one kept.
 */
int surf_points_find_duplicates(const surf_point *pts, size_t n_pts,
				surf_dup *out, size_t cap, size_t *n_out);

typedef struct surf_mclain surf_mclain; /* reusable workspace */

/*
 * Workspace for up to max_pts points (< 2^30), allocated once: runs on it
 * allocate nothing (a constrained run may grow its boundary index once; it
 * is kept). About 100 bytes per point. Free with surf_mclain_free. One
 * workspace serves one thread at a time.
 */
int surf_mclain_new(size_t max_pts, surf_mclain **out);
void surf_mclain_free(surf_mclain *m); /* accepts NULL */

typedef struct surf_mclain_opts {
	/* Boundary polygon (point indices, counter-clockwise, not closed: the
	 * last index joins the first), or NULL for the unconstrained
	 * triangulation of the convex hull. A clockwise polygon is reversed;
	 * deleted vertices are dropped from it; a vertex coinciding with a
	 * lower-indexed point stands for that point; points lying on a
	 * segment become vertices of it. It must then be simple (no segment
	 * meets a non-adjacent one, no vertex twice): SURF_E_BOUNDARY
	 * otherwise. Points strictly outside are left out. */
	const uint32_t *boundary;
	size_t n_boundary;
	/* Points to leave out (the technician's deletions), or NULL. */
	const uint32_t *deleted;
	size_t n_deleted;
	/* Nonzero: coincident points are an error (SURF_E_DUPLICATE) instead
	 * of being reported and left out. */
	int strict;
} surf_mclain_opts;

typedef struct surf_mclain_report {
	size_t n_used;       /* points that took part */
	size_t n_duplicates; /* coincident points left out */
	size_t n_outside;    /* points outside the boundary, left out */
	size_t n_hull;       /* unconstrained: points on the hull boundary;
			      * constrained: vertices of the polygon used */
	uint32_t first_duplicate; /* valid when n_duplicates > 0 */
	uint32_t first_duplicate_of;
} surf_mclain_report;

/*
 * The largest |x| or |y| a run accepts (-ERANGE beyond): the exact
 * predicates' products stay finite up to it. (Differences below about
 * 1e-70 would underflow them: keep points at least that far apart.)
 */
#define SURF_MCLAIN_MAX_COORD 1e60

/* Triangles a run on n points can produce at most: 2n - 5 (0 for n < 3). */
size_t surf_mclain_bound(size_t n_pts);

/*
 * McLain's triangulation (thesis 3.2-3.5, Appendix A.1/A.2). Writes the
 * triangles to `tris` (capacity `cap`, surf_mclain_bound(n_pts) always
 * suffices) and their count to *n_tris. `opts` and `report` may be NULL.
 * Every orientation and in-circle decision is exact; cocircular points
 * are connected as a fan. Constrained, the result is the constrained
 * Delaunay triangulation of the polygon: no triangle crosses a segment or
 * lies outside, the inside is covered. Terminates on every input (each
 * line is closed at most once per side, at most 2n - 5 triangles).
 * Errors: SURF_E_TOO_FEW (fewer than 3 distinct points used),
 * SURF_E_COLLINEAR, SURF_E_DUPLICATE (strict), SURF_E_NONFINITE (in a
 * point not deleted), SURF_E_BOUNDARY, SURF_E_INDEX (a boundary or deleted
 * index >= n_pts), SURF_E_CAPACITY, -ERANGE (a coordinate beyond
 * SURF_MCLAIN_MAX_COORD), -EINVAL (NULL arguments, n_pts above
 * max_pts), -ENOMEM (constrained only), -EDOM (an internal inconsistency:
 * a bug, never expected). The report is filled as far as the run got.
 */
int surf_mclain_run(surf_mclain *m, const surf_point *pts, size_t n_pts,
		    const surf_mclain_opts *opts, surf_tri *tris, size_t cap,
		    size_t *n_tris, surf_mclain_report *report);

/* ------------------------------------------------------------- boundary */

typedef struct surf_boundary_opts {
	unsigned rows, cols; /* grid resolution; 0, 0 = default from n:
			      * 35x40 for 2,000 points, scaled by sqrt(n) */
	double angle_deg;    /* angle constraint threshold; 0 = 90 */
	/* Nonzero: the thesis method only (grid walk, repair, enclosure,
	 * angle constraint), without the concavity tracing that goes beyond
	 * the thesis. The result is still simple and encloses every point. */
	int thesis_only;
} surf_boundary_opts;

typedef struct surf_boundary_report {
	unsigned rows, cols; /* the resolution used */
	size_t n_preliminary; /* vertices before the angle constraint */
	size_t n_repaired;    /* crossings found and repaired */
	size_t n_enclosed;    /* points inserted by the recursive enclosure */
	size_t n_traced;      /* vertices added by concavity tracing */
	size_t n_smoothed;    /* vertices removed by the angle constraint */
	size_t n_kept;        /* sharp vertices the constraint had to keep */
	int fallback;         /* 1: the grid walk failed, the convex hull
			       * was the starting polygon instead */
	double spacing;       /* median dot spacing found (x-y units) */
} surf_boundary_report;

/* Vertices a boundary of n points can have at most (n). */
size_t surf_boundary_bound(size_t n_pts);

/*
 * Boundary generation (thesis 3.5.3): a simple polygon of point indices,
 * counter-clockwise seen from +z, with every point not deleted inside it or
 * on it. `deleted` (may be NULL) are left out; of coincident (x,y) points
 * only the lowest index can be a vertex. Writes at most `cap` indices
 * (surf_boundary_bound(n_pts) suffices) to `out`, their count to *n_out.
 * `opts` and `report` may be NULL. Errors: SURF_E_TOO_FEW,
 * SURF_E_COLLINEAR, SURF_E_NONFINITE, -ERANGE (|x| or |y| above 1e150),
 * SURF_E_INDEX (a deleted index), SURF_E_CAPACITY, -EINVAL (grid too
 * large), -ENOMEM.
 */
int surf_boundary_generate(const surf_point *pts, size_t n_pts,
			   const uint32_t *deleted, size_t n_deleted,
			   const surf_boundary_opts *opts, uint32_t *out,
			   size_t cap, size_t *n_out,
			   surf_boundary_report *report);

/*
 * Depth jumps: two lattice neighbours (4-neighbours and diagonals) count as
 * adjacent only if their 3-D distance is at most this factor times the
 * median 3-D distance of the neighbouring pairs of the same direction in
 * the 5 x 5 labels around them. Measured on the simulated capture
 * adolescent-normal: pairs on the body, steep flanks and the gluteal
 * cleft included, reach 2.35 times their local median; the depth jumps
 * between an arm and the trunk 2.6-4.5 (a 60 mm jump at 10 mm spacing: 6).
 */
#define SURF_LABELS_JUMP_FACTOR 2.5

typedef struct surf_labels_opts {
	/* 0 = SURF_LABELS_JUMP_FACTOR; < 0 = no 3-D test (label adjacency
	 * only); otherwise at least 1. */
	double jump_factor;
} surf_labels_opts;

typedef struct surf_labels_report {
	double spacing;          /* median 3-D distance of 4-neighbour pairs */
	size_t n_cut;            /* neighbour pairs cut as depth jumps */
	size_t n_pieces_dropped; /* connected pieces other than the largest */
	size_t n_left_out;       /* labelled points strictly outside the
				  * polygon (cut-off pieces, loops dropped) */
} surf_labels_report;

/*
 * The boundary from projector labels: the outer contour of the labelled
 * lattice. labels[2*i], labels[2*i+1] = row, col of point i (-1 = none).
 * The region is the union of the lattice cells whose labelled corners are
 * adjacent in 3-D (see SURF_LABELS_JUMP_FACTOR): a square with four
 * labelled corners and four adjacent sides, else a triangle of three
 * corners with three adjacent sides (of two, the one with the shorter
 * diagonal). So the contour follows depth discontinuities (an arm hanging
 * in front of the trunk) as well as missing dots. Of the connected pieces
 * of the region the largest (in points) is the subject; the others are
 * left outside the polygon and counted in the report. The result is the
 * outer contour of that piece, so holes inside do not matter and concave
 * sides are followed exactly. Where two parts of the region touch at one
 * dot only, the smaller part is left out (so the polygon stays simple).
 * `opts` and `report` may be NULL; surf_boundary_from_labels is the same
 * with both NULL.
 * Errors: SURF_E_TOO_FEW, SURF_E_COLLINEAR (no cell with three labelled
 * adjacent corners), SURF_E_DUPLICATE (two points with one label),
 * SURF_E_INDEX (a label out of 0..1000000), SURF_E_BOUNDARY (the contour
 * crosses itself in x-y), SURF_E_CAPACITY, -EINVAL (a jump_factor in
 * (0, 1)), -ENOMEM.
 */
int surf_boundary_from_labels_ex(const surf_point *pts, const int32_t *labels,
				 size_t n_pts, const surf_labels_opts *opts,
				 uint32_t *out, size_t cap, size_t *n_out,
				 surf_labels_report *report);
int surf_boundary_from_labels(const surf_point *pts, const int32_t *labels,
			      size_t n_pts, uint32_t *out, size_t cap,
			      size_t *n_out);

/*
 * Checks that `idx` is a simple counter-clockwise polygon over `pts`.
 * On SURF_E_BOUNDARY, *seg_a and *seg_b (may be NULL) name the positions in
 * idx of the first two segments that cross (segment k joins idx[k] and
 * idx[k+1], the last one idx[n_idx-1] and idx[0]); for a repeated vertex
 * they are the two positions where it occurs; for a clockwise or
 * degenerate polygon both are n_idx. Other errors: SURF_E_TOO_FEW (fewer
 * than 3), SURF_E_INDEX, SURF_E_NONFINITE.
 */
int surf_boundary_check(const surf_point *pts, size_t n_pts,
			const uint32_t *idx, size_t n_idx, size_t *seg_a,
			size_t *seg_b);

/*
 * Counts the points (not deleted, not coincident with a vertex) strictly
 * outside the simple polygon `idx`; *first (may be NULL) is the lowest
 * such index, or UINT32_MAX if none.
 */
int surf_boundary_count_outside(const surf_point *pts, size_t n_pts,
				const uint32_t *deleted, size_t n_deleted,
				const uint32_t *idx, size_t n_idx,
				size_t *n_outside, uint32_t *first);

/* -------------------------------------------------------------- quality */

typedef struct surf_quality {
	size_t n_tris;
	double angle_ratio_2d; /* mean smallest/largest angle, x-y plane */
	double angle_ratio_3d; /* the same on the 3-D surface */
	double area_2d, area_3d; /* mm^2 */
} surf_quality;

int surf_quality_compute(const surf_point *pts, size_t n_pts,
			 const surf_tri *tris, size_t n_tris,
			 surf_quality *out);

/* --------------------------------------------------------------- export */

/* Writers to a FILE * the caller opened (binary mode for PLY/STL). */
int surf_export_ply(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris, int binary);
int surf_export_obj(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris);
int surf_export_stl(FILE *f, const surf_point *pts, size_t n_pts,
		    const surf_tri *tris, size_t n_tris);

/* -------------------------------------------------------------- readers */

/*
 * Readers of the visit formats (SPEC section 3). `name` is used in messages
 * only. Coordinates beyond 1e12 mm in magnitude are refused as out of range. On error they return SURF_E_PARSE (or -ENOMEM, -EIO, SURF_E_EMPTY,
 * SURF_E_INDEX, SURF_E_NONFINITE) and write "name:line: reason" to err.
 * Arrays are malloc'd; the caller frees them with free().
 */
int surf_points_read(FILE *f, const char *name, surf_point **pts,
		     size_t *n_pts, char *err, size_t err_len);
/* One index per line, each < n_pts, no index twice. */
int surf_indices_read(FILE *f, const char *name, size_t n_pts, uint32_t **idx,
		      size_t *n_idx, char *err, size_t err_len);
/* "i j k" per line, each < n_pts, three distinct. */
int surf_tris_read(FILE *f, const char *name, size_t n_pts, surf_tri **tris,
		   size_t *n_tris, char *err, size_t err_len);
/* "row col" per line (-1 -1 = unlabelled); exactly n_pts lines. */
int surf_labels_read(FILE *f, const char *name, size_t n_pts,
		     int32_t **labels, char *err, size_t err_len);

/* Writers of the same formats. */
int surf_points_write(FILE *f, const surf_point *pts, size_t n_pts);
int surf_indices_write(FILE *f, const uint32_t *idx, size_t n_idx);
int surf_tris_write(FILE *f, const surf_tri *tris, size_t n_tris);
int surf_labels_write(FILE *f, const int32_t *labels, size_t n_pts);

#ifdef __cplusplus
}
#endif

#endif /* SURFACE_SURFACE_H */
