/*
 * The surface stages as the CLI runs them (station boundary, triangulate,
 * export, and model, which chains them). Paths are resolved by the caller;
 * each stage reads its inputs, reports what it did and how long it took on
 * stdout, writes its output atomically, and returns an enum st_exit value.
 */
#ifndef STATION_CLI_SURFACE_H
#define STATION_CLI_SURFACE_H

#include "station/files.h"

#ifdef __cplusplus
extern "C" {
#endif

enum st_boundary_method {
	ST_BOUNDARY_AUTO,   /* from POINTS.labels if it exists, else thesis */
	ST_BOUNDARY_LABELS, /* the outer contour of the labelled lattice */
	ST_BOUNDARY_THESIS, /* thesis 3.5.3 (with our concavity tracing) */
};

/* del: the deleted points' file, or NULL. rows, cols: 0 = default. */
int st_stage_boundary(const char *points, const char *out,
		      enum st_boundary_method method, unsigned rows,
		      unsigned cols, const char *del);

/* boundary: NULL = unconstrained. del: NULL = none. */
int st_stage_triangulate(const char *points, const char *boundary,
			 const char *del, int strict, const char *out);

int st_stage_export(const char *points, const char *surface,
		    enum st_mesh_format fmt, const char *out);

/* "RxC" into rows, cols; 0 on success. */
int st_parse_grid(const char *s, unsigned *rows, unsigned *cols);

#ifdef __cplusplus
}
#endif

#endif /* STATION_CLI_SURFACE_H */
