/*
 * station/atomic.h: atomic file output, the one way the station writes a
 * file (a half-written file is never seen). Its own small library
 * (statomic), so that the simulator (fixtures/sim) writes its fixtures the
 * same way.
 */
#ifndef STATION_ATOMIC_H
#define STATION_ATOMIC_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Atomic file output: write through `writer` to a temporary file in the
 * same directory, fflush, fsync, rename over `path`, fsync the directory.
 * `writer` returns 0 or a negative errno / module error. On failure the
 * temporary file is removed and `path` is untouched; a message naming the
 * file and the reason goes to err.
 */
typedef int (*st_writer_fn)(FILE *f, void *ctx);
int st_atomic_write(const char *path, st_writer_fn writer, void *ctx,
		    char *err, size_t err_len);

/*
 * Versioned output name (the thesis keeps versions for comparison): if
 * `path` does not exist, it is written to out as is; otherwise the first
 * free of path.2, path.3, ... Returns 0, or -ENAMETOOLONG.
 */
int st_next_version(const char *path, char *out, size_t out_len);

#ifdef __cplusplus
}
#endif

#endif /* STATION_ATOMIC_H */
