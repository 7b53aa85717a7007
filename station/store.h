/*
 * The visit store: visits on disk in <data>/<patient>/<date-time>/, each
 * written whole or not at all, and the SQLite index <data>/index.sqlite
 * that lists them. The directories are the truth; the index can be rebuilt
 * from them (st_store_reindex).
 */
#ifndef STATION_STORE_H
#define STATION_STORE_H

#include <stddef.h>
#include <stdio.h>
#include <time.h>

#include "station/station.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ST_PATIENT_MAX 64

/*
 * Patient identifiers: 1..64 characters of [A-Za-z0-9_-], not starting with
 * '-' (so no path tricks and no option look-alikes). Returns 0 or -EINVAL
 * with the reason in why.
 */
int st_patient_check(const char *id, char *why, size_t why_len);

typedef struct st_store st_store;

/*
 * Opens (creating when missing) the data directory and its index. Leftover
 * hidden temporary visits of an interrupted run (<patient>/.<name>.tmp) are
 * removed. Free with st_store_close.
 */
int st_store_open(const char *data_dir, st_store **out, char *err,
		  size_t err_len);
void st_store_close(st_store *s); /* accepts NULL */

/* One file of a visit: `name` inside the visit directory, produced by
 * `write` (which returns 0 or a negative errno / module error). */
typedef struct st_visit_file {
	const char *name;
	st_writer_fn write;
	void *ctx;
} st_visit_file;

/* What the index keeps of a visit besides its place. */
typedef struct st_visit_meta {
	const char *note;     /* may be NULL */
	size_t n_points, n_triangles;
	double quality;       /* mean 3-D angle ratio, or 0 */
} st_visit_meta;

/*
 * Writes a visit: builds <data>/<patient>/.<stamp>.tmp/, writes and fsyncs
 * every file, fsyncs the directory, renames it to <data>/<patient>/<stamp>/
 * (stamp = UTC date-time of `when`, "-2", "-3", ... appended when taken),
 * fsyncs the patient directory and adds the index row. On any failure the
 * temporary directory is removed and nothing new is visible; the message
 * names the file and the reason. The visit path goes to path_out.
 * An index failure after the rename leaves the visit in place (the
 * directories are the truth) and returns the error.
 */
int st_store_visit_write(st_store *s, const char *patient, time_t when,
			 const st_visit_file *files, size_t n_files,
			 const st_visit_meta *meta, char *path_out,
			 size_t path_len, char *err, size_t err_len);

/*
 * Fault injection for tests: the `nth` file write (0-based, counting from
 * now, across visits) fails with -err_no as if the disk were full; nth < 0
 * disables.
 */
void st_store_fault_set(st_store *s, long nth, int err_no);

/* A row of the index. Strings are borrowed for the callback's duration. */
typedef struct st_visit_row {
	const char *patient, *stamp, *path, *note;
	long long n_points, n_triangles;
	double quality;
} st_visit_row;

/* Calls fn for each visit (of `patient`, or all when NULL), oldest first;
 * fn returns 0 to go on. */
int st_store_list(st_store *s, const char *patient,
		  int (*fn)(const st_visit_row *row, void *ctx), void *ctx,
		  char *err, size_t err_len);

/* Rebuilds the index from the directories; *n_out (may be NULL) = visits. */
int st_store_reindex(st_store *s, size_t *n_out, char *err, size_t err_len);

#ifdef __cplusplus
}
#endif

#endif /* STATION_STORE_H */
