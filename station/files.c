/* Loading and saving the visit files of the surface stage, with messages. */
#include "station/files.h"
#include "station/station.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

int st_file_exists(const char *path)
{
	struct stat st;

	return stat(path, &st) == 0;
}

double st_file_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static FILE *open_input(const char *path)
{
	FILE *f = fopen(path, "r");

	if (!f)
		fprintf(stderr, "%s: %s: %s\n", st_progname, path, strerror(errno));
	return f;
}

static int report(int rc, const char *err)
{
	fprintf(stderr, "%s: %s\n", st_progname, err);
	return rc == -ENOMEM ? ST_EXIT_FAIL : ST_EXIT_INPUT;
}

int st_file_load_points(const char *path, surf_point **pts, size_t *n_pts)
{
	char err[512];
	FILE *f = open_input(path);
	int rc;

	if (!f)
		return ST_EXIT_INPUT;
	rc = surf_points_read(f, path, pts, n_pts, err, sizeof(err));
	fclose(f);
	return rc < 0 ? report(rc, err) : 0;
}

int st_file_load_indices(const char *path, size_t n_pts, int empty_ok,
			 uint32_t **idx, size_t *n_idx)
{
	char err[512];
	FILE *f = open_input(path);
	int rc;

	if (!f)
		return ST_EXIT_INPUT;
	rc = surf_indices_read(f, path, n_pts, idx, n_idx, err, sizeof(err));
	fclose(f);
	if (rc == SURF_E_EMPTY && empty_ok) {
		*idx = NULL;
		*n_idx = 0;
		return 0;
	}
	return rc < 0 ? report(rc, err) : 0;
}

int st_file_load_tris(const char *path, size_t n_pts, surf_tri **tris,
		      size_t *n_tris)
{
	char err[512];
	FILE *f = open_input(path);
	int rc;

	if (!f)
		return ST_EXIT_INPUT;
	rc = surf_tris_read(f, path, n_pts, tris, n_tris, err, sizeof(err));
	fclose(f);
	return rc < 0 ? report(rc, err) : 0;
}

int st_file_load_labels(const char *path, size_t n_pts, int32_t **labels)
{
	char err[512];
	FILE *f = open_input(path);
	int rc;

	if (!f)
		return ST_EXIT_INPUT;
	rc = surf_labels_read(f, path, n_pts, labels, err, sizeof(err));
	fclose(f);
	return rc < 0 ? report(rc, err) : 0;
}

typedef struct save_ctx {
	const void *a;
	size_t n;
	const surf_point *pts;
	size_t n_pts;
	enum st_mesh_format fmt;
} save_ctx;

static int write_indices(FILE *f, void *ctx)
{
	save_ctx *c = ctx;

	return surf_indices_write(f, c->a, c->n);
}

static int write_tris(FILE *f, void *ctx)
{
	save_ctx *c = ctx;

	return surf_tris_write(f, c->a, c->n);
}

static int write_mesh(FILE *f, void *ctx)
{
	save_ctx *c = ctx;

	switch (c->fmt) {
	case ST_MESH_PLY:
		return surf_export_ply(f, c->pts, c->n_pts, c->a, c->n, 1);
	case ST_MESH_PLY_ASCII:
		return surf_export_ply(f, c->pts, c->n_pts, c->a, c->n, 0);
	case ST_MESH_OBJ:
		return surf_export_obj(f, c->pts, c->n_pts, c->a, c->n);
	default:
		return surf_export_stl(f, c->pts, c->n_pts, c->a, c->n);
	}
}

static int save(const char *path, st_writer_fn fn, save_ctx *c)
{
	char err[PATH_MAX + 256];

	if (st_atomic_write(path, fn, c, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: %s\n", st_progname, err);
		return ST_EXIT_IO;
	}
	return 0;
}

int st_file_save_indices(const char *path, const uint32_t *idx, size_t n)
{
	save_ctx c = { .a = idx, .n = n };

	return save(path, write_indices, &c);
}

int st_file_save_tris(const char *path, const surf_tri *tris, size_t n)
{
	save_ctx c = { .a = tris, .n = n };

	return save(path, write_tris, &c);
}

int st_file_save_mesh(const char *path, enum st_mesh_format fmt,
		      const surf_point *pts, size_t n_pts, const surf_tri *tris,
		      size_t n_tris)
{
	save_ctx c = { .a = tris, .n = n_tris, .pts = pts, .n_pts = n_pts,
		       .fmt = fmt };

	return save(path, write_mesh, &c);
}

int st_file_output(const char *path, int force, int new_version, char *out,
		   size_t out_len)
{
	if (new_version) {
		if (st_next_version(path, out, out_len) < 0) {
			fprintf(stderr, "%s: %s: no free version name\n",
				st_progname, path);
			return ST_EXIT_IO;
		}
		return 0;
	}
	if ((size_t)snprintf(out, out_len, "%s", path) >= out_len) {
		fprintf(stderr, "%s: %s: name too long\n", st_progname, path);
		return ST_EXIT_IO;
	}
	if (st_file_exists(path) && !force) {
		fprintf(stderr,
			"%s: %s exists; --force overwrites it, --new-version "
			"writes the next version\n", st_progname, path);
		return ST_EXIT_IO;
	}
	return 0;
}
