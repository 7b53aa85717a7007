/*
 * Visit files of the surface stage (SPEC section 3) for the CLI: loading
 * with messages, atomic writing, output naming. station/ only.
 * Every loader prints "station: FILE:LINE: reason" to stderr on failure and
 * returns an enum st_exit value (ST_EXIT_INPUT for a missing or bad file);
 * 0 on success. Arrays are malloc'd; the caller frees them with free().
 */
#ifndef STATION_FILES_H
#define STATION_FILES_H

#include "surface/surface.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

int st_file_exists(const char *path);

int st_file_load_points(const char *path, surf_point **pts, size_t *n_pts);
/* empty_ok: an empty file is zero indices (A.delete_point), not an error. */
int st_file_load_indices(const char *path, size_t n_pts, int empty_ok,
			 uint32_t **idx, size_t *n_idx);
int st_file_load_tris(const char *path, size_t n_pts, surf_tri **tris,
		      size_t *n_tris);
int st_file_load_labels(const char *path, size_t n_pts, int32_t **labels);

/* Writes atomically (st_atomic_write); prints the reason on failure and
 * returns ST_EXIT_IO. */
int st_file_save_indices(const char *path, const uint32_t *idx, size_t n);
int st_file_save_tris(const char *path, const surf_tri *tris, size_t n);
enum st_mesh_format { ST_MESH_PLY, ST_MESH_PLY_ASCII, ST_MESH_OBJ, ST_MESH_STL };
int st_file_save_mesh(const char *path, enum st_mesh_format fmt,
		      const surf_point *pts, size_t n_pts, const surf_tri *tris,
		      size_t n_tris);

/*
 * Output policy of the stage commands: `path` is where the output goes.
 * If it does not exist: written as is. If it exists: with new_version the
 * next free path.N (st_next_version), with force overwritten, otherwise
 * refused (returns ST_EXIT_IO with a message saying what to pass).
 * The chosen name goes to out.
 */
int st_file_output(const char *path, int force, int new_version, char *out,
		   size_t out_len);

/* Milliseconds since an arbitrary start (CLOCK_MONOTONIC). */
double st_file_now_ms(void);

#ifdef __cplusplus
}
#endif

#endif /* STATION_FILES_H */
