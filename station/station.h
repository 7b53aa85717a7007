/*
 * station: the composition root (CLI, daemon, pipeline wiring, config,
 * visit store). This header is shared by the files of station/ only.
 */
#ifndef STATION_STATION_H
#define STATION_STATION_H

#include <stddef.h>
#include <stdio.h>

#include "station/atomic.h" /* st_atomic_write, st_next_version */

#ifdef __cplusplus
extern "C" {
#endif

/* Exit codes of the `station` CLI and its subcommands. */
enum st_exit {
	ST_EXIT_OK = 0,
	ST_EXIT_FAIL = 1,   /* the work failed (bad data, a stage failed) */
	ST_EXIT_USAGE = 2,  /* bad command line */
	ST_EXIT_INPUT = 3,  /* an input file is missing or malformed */
	ST_EXIT_IO = 4,     /* an output could not be written */
	ST_EXIT_DEVICE = 5, /* a device could not be used */
	ST_EXIT_SKIP = 77,  /* tests: nothing to test on this machine */
};

/* One subcommand: `station NAME ARGS...`. argv[0] is the subcommand name. */
typedef struct st_command {
	const char *name;
	const char *summary; /* one line for `station --help` */
	int (*run)(int argc, char **argv);
} st_command;

/* The subcommands, each in its own cmd_*.c file. */
int st_cmd_calibrate(int argc, char **argv);
int st_cmd_reconstruct(int argc, char **argv);
int st_cmd_boundary(int argc, char **argv);
int st_cmd_triangulate(int argc, char **argv);
int st_cmd_quality(int argc, char **argv);
int st_cmd_export(int argc, char **argv);
int st_cmd_model(int argc, char **argv);
int st_cmd_capture(int argc, char **argv);
int st_cmd_list(int argc, char **argv);
int st_cmd_devices(int argc, char **argv);
int st_cmd_view(int argc, char **argv);
int st_cmd_edit_boundary(int argc, char **argv);
int st_cmd_preview(int argc, char **argv);

/* Program name for messages ("station"). */
extern const char *st_progname;

#ifdef __cplusplus
}
#endif

#endif /* STATION_STATION_H */
