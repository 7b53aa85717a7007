/*
 * The capture pipeline: acquisition sequence (capture/) -> reconstruction
 * (reconstruct/) -> boundary and McLain's triangulation under it
 * (surface/) -> PLY -> one visit directory written whole by the store.
 * Used by stationd (devices from the config) and by `station capture
 * --replay DIR` (in-process, replay camera and simulated projector).
 */
#ifndef STATION_PIPELINE_H
#define STATION_PIPELINE_H

#include <limits.h>
#include <stddef.h>
#include <sys/types.h>

#include "reconstruct/reconstruct.h"
#include "station/config.h"
#include "station/store.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct st_pipeline st_pipeline;

/*
 * Loads the calibration, opens the projector (switched off) and the camera
 * (started), and allocates every buffer of a capture. `cfg` is copied.
 * replay_dir, if not NULL, overrides the config: replay camera on that
 * directory and the simulated projector. err names the file or device.
 */
int st_pipeline_open(const st_config *cfg, const char *replay_dir,
		     st_pipeline **out, char *err, size_t err_len);
/* Switches the projector off, closes the camera, frees. Accepts NULL. */
void st_pipeline_close(st_pipeline *p);

/* Who asked for a capture, for visit.json. */
typedef struct st_capture_req {
	const char *patient;
	const char *note;   /* may be NULL */
	const char *origin; /* "socket", "trigger", "replay" */
	uid_t uid;          /* the requesting user */
	pid_t pid;          /* the requesting process, 0 if none */
} st_capture_req;

typedef struct st_stage_times {
	double sequence_ms, reconstruct_ms, boundary_ms, mclain_ms, encode_ms,
		write_ms, total_ms;
} st_stage_times;

typedef struct st_capture_result {
	char visit[PATH_MAX];
	size_t n_dots, n_points, n_boundary, n_triangles;
	const char *boundary_method; /* "labels" or "grid" */
	double angle_ratio_3d;
	double miss_rms_mm;
	st_stage_times t;
} st_capture_result;

/*
 * Returns nonzero when the capture should be abandoned (SIGTERM arrived).
 * Polled between the stages; an abandoned capture leaves no visit and
 * returns -ECANCELED.
 */
typedef int (*st_cancel_fn)(void *ctx);

/*
 * One capture into `store`. The projector is off when this returns,
 * whatever happened. Errors: the stage's code (CAP_E_*, REC_E_*, SURF_E_*,
 * negative errno), -ECANCELED, -ENODATA (fewer points than
 * pipeline.min_points); err says which stage failed and why.
 */
int st_pipeline_capture(st_pipeline *p, st_store *store,
			const st_capture_req *req, st_cancel_fn cancel,
			void *cancel_ctx, st_capture_result *res, char *err,
			size_t err_len);

/*
 * Test hook: sleep this many ms between stages (so that a test can send
 * SIGTERM mid-capture). Read once from $STATION_TEST_STAGE_DELAY_MS by
 * st_pipeline_open; 0 = none.
 */
void st_pipeline_set_stage_delay(st_pipeline *p, int ms);
/* The store's fault hook, passed through for the daemon's tests
 * ($STATION_TEST_FAIL_WRITE=N makes the N-th file write fail ENOSPC). */
long st_pipeline_fault_from_env(void);

/* Description of the open devices for logs and `status`. */
const char *st_pipeline_describe(const st_pipeline *p);
/* The calibration's SHA-256 (64 hex digits). */
const char *st_pipeline_calibration_hash(const st_pipeline *p);

/* visit.json (visit.c): a malloc'd JSON text (caller frees with free()). */
struct cap_sequence_result;
typedef struct st_visit_info {
	const st_config *cfg;
	const st_capture_req *req;
	const char *created_utc;       /* ISO 8601 */
	const char *calibration_path, *calibration_sha256, *config_hash;
	const char *camera_name, *camera_driver;
	int width, height, bit_depth;
	const struct cap_sequence_result *seq;
	const rec_summary *summary;
	const st_capture_result *res;
	double angle_ratio_2d, area_3d;
	const char *const *files;
	size_t n_files;
} st_visit_info;
char *st_visit_json(const st_visit_info *vi);

#ifdef __cplusplus
}
#endif

#endif /* STATION_PIPELINE_H */
