/*
 * station.conf: the one configuration of the station (INI, parsed by
 * libinih). One table of {section, key, type, offset, min, max, default,
 * help} drives parsing, validation, the defaults and the printout of the
 * effective configuration (`stationd -T`).
 *
 * Relative paths in the file are resolved against the directory of the
 * file itself, so a checkout runs as it is from any working directory.
 */
#ifndef STATION_CONFIG_H
#define STATION_CONFIG_H

#include <limits.h>
#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ST_CONFIG_MAX_IDS 16
#define ST_CONFIG_PATH_MAX 1024

/* A list of numeric user or group ids ("0, 1000"). */
typedef struct st_idlist {
	size_t n;
	unsigned long id[ST_CONFIG_MAX_IDS];
} st_idlist;

enum st_cam_backend { ST_CAM_REPLAY, ST_CAM_V4L2, ST_CAM_LIBCAMERA };
enum st_proj_backend { ST_PROJ_SIMULATED, ST_PROJ_GPIO };
enum st_boundary_mode { ST_BOUNDARY_AUTO, ST_BOUNDARY_LABELS, ST_BOUNDARY_GRID };

typedef struct st_config {
	/* Where it came from (for messages) and the directory relative paths
	 * are resolved against. */
	char source[ST_CONFIG_PATH_MAX];
	char base_dir[ST_CONFIG_PATH_MAX];

	/* [station] */
	char station_name[64];
	char data_dir[ST_CONFIG_PATH_MAX];
	char calibration[ST_CONFIG_PATH_MAX];
	char default_patient[65];
	int log_level; /* 3 err .. 7 debug (syslog levels) */

	/* [camera] */
	int cam_backend; /* enum st_cam_backend */
	char cam_device[256];
	char replay_dir[ST_CONFIG_PATH_MAX];
	int cam_width, cam_height; /* 0 = the device's default */
	int exposure_us;
	double gain;
	int frame_timeout_ms;
	int average; /* frames averaged per image */

	/* [projector] */
	int proj_backend; /* enum st_proj_backend */
	char proj_chip[64];
	int proj_line;
	int proj_active_low;
	int max_on_ms;
	int settle_ms;
	char sim_state_file[ST_CONFIG_PATH_MAX];

	/* [trigger] */
	int trig_enabled;
	char trig_chip[64];
	int trig_line;
	int trig_active_low;
	int debounce_ms;

	/* [control] */
	char socket_path[108]; /* sun_path */
	st_idlist allowed_uids;
	st_idlist allowed_gids;

	/* [pipeline] */
	int boundary_mode; /* enum st_boundary_mode */
	int ply_binary;
	char capture_name[32];
	int min_points;

	/* Line of the file each key was set on (0 = default), by table index. */
	int line[64];
} st_config;

/* Receives one message ("station.conf:12: projector.max_on_ms: 0 not in
 * 1..5000"). NULL means: print to stderr. */
typedef void (*st_config_report_fn)(void *ctx, const char *msg);

/* Fills cfg with the defaults (base_dir = "."). */
void st_config_defaults(st_config *cfg);

/*
 * Parses `path` into cfg (defaults first, then the file). Every error is
 * reported (not just the first); returns 0, -EINVAL when at least one error
 * was found (*n_errors, may be NULL, says how many), or a negative errno
 * when the file cannot be read. cfg is complete only on 0.
 */
int st_config_load(const char *path, st_config *cfg, st_config_report_fn report,
		   void *ctx, size_t *n_errors);

/* The same from a string (tests); `name` stands for the file in messages
 * and relative paths are resolved against base_dir. */
int st_config_load_string(const char *text, const char *name,
			  const char *base_dir, st_config *cfg,
			  st_config_report_fn report, void *ctx,
			  size_t *n_errors);

/*
 * Checks what the daemon needs on disk (the calibration file is readable,
 * the replay directory exists); messages name the config line. Returns 0
 * or -ENOENT / -EACCES with the count in *n_errors.
 */
int st_config_check_files(const st_config *cfg, st_config_report_fn report,
			  void *ctx, size_t *n_errors);

/* Prints the effective configuration as a valid station.conf (every key,
 * its help as a comment). */
int st_config_print(const st_config *cfg, FILE *f);

/* A 64-bit FNV-1a hash of the printed effective configuration (16 hex
 * digits + NUL into out, 17 bytes). Two configs that behave alike hash
 * alike regardless of comments and order. */
void st_config_hash(const st_config *cfg, char out[17]);

/* Table access for tests and docs: number of keys, and the i-th key's
 * section, key, type name, min, max and default. Returns -ENOENT past the
 * end. */
typedef struct st_config_keyinfo {
	const char *section, *key, *type, *def, *help;
	double min, max;
	const char *const *names; /* enum keys: NULL-terminated */
} st_config_keyinfo;
size_t st_config_key_count(void);
int st_config_key_info(size_t i, st_config_keyinfo *out);

/*
 * Is a peer (its uid and primary gid, from SO_PEERCRED) allowed on the
 * control socket? With both lists empty only `self` (the daemon's own uid)
 * is; otherwise exactly the listed uids and members of the listed gids
 * (root is not special). Returns 1 or 0.
 */
int st_config_peer_allowed(const st_config *cfg, uid_t self, uid_t uid,
			   gid_t gid);

/*
 * For the CLI: loads `path`, or when NULL $STATION_CONF, or ./station.conf;
 * when no file was named and ./station.conf does not exist, the defaults
 * (*found = 0). Errors are printed to stderr; returns 0 or a negative
 * errno / -EINVAL.
 */
int st_config_load_cli(const char *path, st_config *cfg, int *found);

/* Resolves a relative path against the config's base_dir into out. */
int st_config_path(const st_config *cfg, const char *path, char *out,
		   size_t out_len);

#ifdef __cplusplus
}
#endif

#endif /* STATION_CONFIG_H */
