/*
 * reconstruct: projected dots to 3-D points.
 *
 * Detection of the dots on `dots - ambient` (8 or 16 bit), labelling of
 * each dot with its projector (row, col) from the reference marker with
 * the epipolar constraint, the working depth range and grid-neighbour
 * consistency, triangulation (midpoint of the camera ray and the projector
 * ray, the miss distance as each point's quality) and segmentation of the
 * subject (the connected part of the lattice; the wall and stray blobs are
 * dropped).
 *
 * A compute module: no file I/O, no threads, no globals. A session is
 * created for one image size, one calibration and a dot capacity; every
 * buffer is allocated then and reused frame after frame (nothing is
 * allocated by rec_session_run or rec_detect).
 *
 * Conventions are calib's (calib/calib.h): image pixels in OpenCV's
 * convention (the centre of the top-left pixel at (0, 0)); points in the
 * station frame, mm.
 */
#ifndef RECONSTRUCT_RECONSTRUCT_H
#define RECONSTRUCT_RECONSTRUCT_H

#include <stddef.h>
#include <stdint.h>

#include "calib/calib.h"
#include "cv/cv.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Project-specific errors (below -4096, never an errno; calib is -7xxx). */
#define REC_ERRORS(X)                                                          \
	X(REC_E_SIZE, -8001, "image size differs from the session's")          \
	X(REC_E_DEPTH, -8002, "image depth not 8 or 16 bit, or frames differ") \
	X(REC_E_NODOTS, -8003, "no dots found in the image")                   \
	X(REC_E_NOMARKER, -8004, "reference marker not found")                 \
	X(REC_E_CAPACITY, -8005, "more blobs than the session can hold")       \
	X(REC_E_CALIB, -8006, "calibration has no projector model")            \
	X(REC_E_MARKER_RANGE, -8007, "reference marker outside the depth range")

enum rec_error {
#define REC_ERROR_ENUM(name, value, text) name = value,
	REC_ERRORS(REC_ERROR_ENUM)
#undef REC_ERROR_ENUM
};

/* Text for a reconstruct, calib, cv or errno code (static, never NULL). */
const char *rec_strerror(int err);

/* What became of a detected dot (rec_dot.status). */
#define REC_STATUS(X)                                                          \
	X(REC_DOT_POINT, "point on the subject")                               \
	X(REC_DOT_UNLABELLED, "no consistent label")                           \
	X(REC_DOT_AMBIGUOUS, "two labels fit equally")                         \
	X(REC_DOT_MISS, "rays miss: mislabel rejected")                        \
	X(REC_DOT_DETACHED, "not connected to the subject (wall, stray)")     \
	X(REC_DOT_CONFLICT, "label claimed by two dots")

enum rec_dot_status {
#define REC_STATUS_ENUM(name, text) name,
	REC_STATUS(REC_STATUS_ENUM)
#undef REC_STATUS_ENUM
	REC_DOT_N_STATUS
};

/* Text for a rec_dot_status (static, never NULL). */
const char *rec_status_str(int status);

/* Tuning. rec_opts_default gives values that suit the standard station. */
typedef struct rec_opts {
	/* detection */
	int tile;                /* background tile, px (16..256) */
	double thresh_sigma;     /* pixel threshold above background, noise sigmas */
	double peak_sigma;       /* a dot's peak must reach this many sigmas */
	double min_noise;        /* floor of the noise estimate, sensor units */
	int min_area, max_area;  /* thresholded pixels of a dot */
	double max_elongation;   /* ratio of the axes of a dot's second moments */
	double max_sigma_ratio;  /* a dot's width / the frame's median width, maximum */
	double marker_ratio;     /* marker flux / its neighbours' median flux, minimum */
	int split_touching;      /* 1: split touching dots (a blob with separate
				  * peaks) and fit them jointly; 0 (default):
				  * reject such blobs, neither centre is sure */
	/* labelling and triangulation */
	double depth_min, depth_max; /* working range, camera depth, mm */
	int ray_table;           /* 1: the calibration's per-dot rays where valid;
				  * 0: the projector model for every dot; -1
				  * (default): the rays if the calibration's
				  * held-out 3-D error was lower with them */
	double max_miss_mm;      /* camera ray / projector ray miss: above = mislabel */
	double miss_ratio;       /* a miss above ratio x the frame's median: mislabel */
	double miss_floor_mm;    /* ... but never below this */
	double edge_flux_ratio;  /* an edge dot brighter than this x every labelled
				  * neighbour is taken for an aliased wall dot */
	double max_step_mm;      /* depth change between grid neighbours, mm */
	double search_px;        /* match radius around a predicted dot, px (0: auto) */
	size_t min_component;    /* smallest lattice part kept as subject */
} rec_opts;

void rec_opts_default(rec_opts *o);

/* One detected dot (a row of dots.tsv). */
typedef struct rec_dot {
	double u, v;       /* centroid, px (distorted image) */
	double area;       /* thresholded pixels */
	double peak;       /* background-subtracted peak, sensor units */
	double flux;       /* background-subtracted sum over its thresholded pixels */
	double sigma;      /* Gaussian width from the second moments, px */
	int32_t row, col;  /* projector label, -1 if none */
	int32_t point;     /* index into the points, -1 if none */
	int status;        /* enum rec_dot_status */
	int marker;        /* 1 for the reference marker */
} rec_dot;

/* What a run did, for the summary line and visit.json. */
typedef struct rec_summary {
	size_t n_blobs;          /* connected components above threshold */
	size_t n_rej_small;      /* rejected at detection: too small */
	size_t n_rej_large;      /* too large */
	size_t n_rej_shape;      /* too elongated */
	size_t n_rej_faint;      /* peak too low */
	size_t n_rej_touching;   /* blobs of touching dots (split_touching 0) */
	size_t n_dots;           /* dots kept (rec_result.dots) */
	size_t n_labelled;       /* dots given a label */
	size_t n_points;         /* points on the subject */
	size_t n_status[REC_DOT_N_STATUS]; /* dots per status */
	int marker_found;
	double marker_u, marker_v;
	double noise;            /* median background noise, sensor units */
	double dot_sigma;        /* median dot width, px */
	double miss_rms_mm, miss_max_mm; /* over the points */
	double miss_median_mm;   /* over the labelled dots, before the miss checks */
	double depth_lo_mm, depth_hi_mm; /* depth range of the points */
	int used_ray_table;      /* 1 if the per-dot ray table was used */
} rec_summary;

/*
 * The output of a run. All arrays are owned by the session and stay valid
 * until the next run on it or rec_session_free.
 */
typedef struct rec_result {
	size_t n_points;
	const double *points;   /* 3 per point: x y z, station frame, mm */
	const int32_t *labels;  /* 2 per point: row col */
	const double *miss;     /* per point: ray miss distance, mm */
	const uint32_t *point_dot; /* per point: its index in dots */
	size_t n_dots;
	const rec_dot *dots;    /* every dot kept by detection */
	rec_summary summary;
} rec_result;

typedef struct rec_session rec_session;

/*
 * A session for frames of width x height with room for up to dot_cap
 * dots. `st` may be NULL for a detection-only session (rec_detect);
 * otherwise it is borrowed and must outlive the session, and width x
 * height must match its camera (CALIB_E_SIZE, message in err). opts may be
 * NULL (defaults). Returns 0 and *out, -ENOMEM, -EINVAL, REC_E_CALIB.
 */
int rec_session_new(const calib_station *st, int width, int height,
		    size_t dot_cap, const rec_opts *opts, rec_session **out,
		    char *err, size_t err_len);
/* Accepts NULL. */
void rec_session_free(rec_session *s);

/*
 * Parallel passes. The module starts no thread of its own: a caller with
 * cores to spare hands the session a runner, and the passes over rows and
 * over dots (background, threshold bands, centroids, merged blobs, miss
 * checks) are each split into jobs run through it: four per worker, at
 * most 8, so that a worker that starts late holds a pass up little.
 * run(ctx, job, arg, n) must call job(arg, k) exactly once for every
 * k < n, from up to n_workers threads at once, and return when every call
 * has returned. The results are the same, bit for bit, with any runner.
 */
typedef void (*rec_job_fn)(void *arg, unsigned k);
typedef struct rec_runner {
	void (*run)(void *ctx, rec_job_fn job, void *arg, unsigned n);
	void *ctx;
	unsigned n_workers; /* 1 .. 8 */
} rec_runner;

/*
 * Sets the session's runner (copied; ctx is borrowed and must outlive the
 * session's runs), or back to serial with NULL. Returns 0, -EINVAL (no run
 * function, n_workers 0 or above 8), -ENOMEM (the session stays as it was).
 */
int rec_session_set_runner(rec_session *s, const rec_runner *r);

/*
 * Detection only: the dots of `dots` (minus `ambient`, which may be NULL),
 * with sub-pixel centroids and the reference marker flagged (marker = 1)
 * if found. Labels are -1. The images are borrowed for the call; both must
 * be of the session's size and of one depth (8 or 16). On success *res
 * points at session-owned arrays (see rec_result). Errors: REC_E_SIZE,
 * REC_E_DEPTH, REC_E_CAPACITY (with the reason in err).
 */
int rec_detect(rec_session *s, const cvw_image *dots, const cvw_image *ambient,
	       rec_result *res, char *err, size_t err_len);

/*
 * The whole pipeline: detection, labelling, triangulation, segmentation.
 * Needs a session made with a calibration. Every detected dot appears in
 * res->dots with its status; the points are the dots with status
 * REC_DOT_POINT, in increasing dot order. Errors: those of rec_detect,
 * REC_E_NODOTS, REC_E_NOMARKER, REC_E_MARKER_RANGE, REC_E_CALIB, and
 * CALIB_E_LABEL when fewer than opts.min_component dots connect to the
 * marker; on an error after detection res still holds the detected dots
 * (n_points 0).
 */
int rec_session_run(rec_session *s, const cvw_image *dots,
		    const cvw_image *ambient, rec_result *res, char *err,
		    size_t err_len);

/*
 * Midpoint triangulation of two rays (o1 + s d1, o2 + t d2, unit d):
 * writes the midpoint of their closest points and returns the miss
 * distance (>= 0), or -1 if the rays are parallel.
 */
double rec_rays_midpoint(const double o1[3], const double d1[3],
			 const double o2[3], const double d2[3], double x[3]);

#ifdef __cplusplus
}
#endif

#endif /* RECONSTRUCT_RECONSTRUCT_H */
