/*
 * calib: the station model (camera + projector as an inverse camera +
 * per-dot ray table + station frame), its calibration file, and the
 * calibration estimation (calib/estimate.c, declared further down).
 *
 * A compute module: data in, data out, no globals, no threads. The only
 * functions that touch the file system are calib_station_load and
 * calib_station_save, and they only do what their names say.
 *
 * Conventions
 * - Camera frame: OpenCV's (x right, y down, z forward along the optical
 *   axis), mm. Image pixels: OpenCV's (u right, v down, the centre of the
 *   top-left pixel at (0, 0)).
 * - Station frame (SPEC section 3): X_s = R_s X_c + t_s. Default R_s =
 *   diag(1, -1, -1), t_s = 0 (camera frame with y and z negated: x right,
 *   y up, z toward the camera). A reference pose may replace it.
 * - Projector "image": grid coordinates, u = column, v = row of the dot
 *   (dot (row, col) sits at projector pixel (col, row)). Its model is a
 *   pinhole + distortion like the camera's, with the pose of the camera
 *   in the projector frame: X_p = R X_c + t.
 * - Depth: the camera-frame z of a point, mm (> 0 in front of the camera).
 * - Matrices are row-major double[9]; distortion is OpenCV's order
 *   (k1, k2, p1, p2, k3).
 */
#ifndef CALIB_CALIB_H
#define CALIB_CALIB_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Project-specific errors (below -4096, never an errno; cv uses -6xxx). */
#define CALIB_ERRORS(X)                                                        \
	X(CALIB_E_FILE, -7001, "calibration file malformed")                   \
	X(CALIB_E_KEY, -7002, "calibration file: key missing or invalid")      \
	X(CALIB_E_RANGE, -7003, "point not in front of the camera or projector") \
	X(CALIB_E_DOT, -7004, "dot label outside the projector grid")          \
	X(CALIB_E_SIZE, -7005, "image size differs from the calibration")      \
	X(CALIB_E_BOARD, -7006, "chessboard not found")                        \
	X(CALIB_E_DATA, -7007, "too little usable calibration data")           \
	X(CALIB_E_DEGENERATE, -7008, "calibration data degenerate")            \
	X(CALIB_E_LABEL, -7009, "dots could not be labelled")

enum calib_error {
#define CALIB_ERROR_ENUM(name, value, text) name = value,
	CALIB_ERRORS(CALIB_ERROR_ENUM)
#undef CALIB_ERROR_ENUM
};

/* Text for a calib, cv or errno code (never NULL, static storage). */
const char *calib_strerror(int err);

/* ---- The model ------------------------------------------------------- */

typedef struct calib_camera {
	int width, height;  /* image size, pixels */
	double K[9];        /* fx 0 cx / 0 fy cy / 0 0 1 */
	double dist[5];     /* k1 k2 p1 p2 k3 */
} calib_camera;

typedef struct calib_projector {
	int rows, cols;               /* the dot grid */
	int marker_row, marker_col;   /* the reference marker's dot */
	char marker_kind[32];         /* as described by the capture, "" if unknown */
	double K[9];                  /* in grid units (see conventions) */
	double dist[5];
	double R[9];                  /* X_p = R X_c + t */
	double t[3];                  /* mm */
} calib_projector;

/*
 * One dot's ray, camera frame: points origin + s * dir (|dir| = 1,
 * pointing away from the projector). Valid when the dot was seen on at
 * least two poses at different depths; otherwise the pinhole model is
 * used.
 */
typedef struct calib_ray {
	double origin[3];
	double dir[3];
	int n_poses;   /* poses the dot was measured on */
	double rms_mm; /* RMS distance of its measured points from the ray */
	int valid;
} calib_ray;

/* Figures of the calibration that produced the model (informative). */
typedef struct calib_figures {
	int n_poses;                /* station poses used (0: camera only) */
	double camera_rms_px;       /* camera reprojection RMS, px */
	double projector_rms;       /* projector reprojection RMS, grid units */
	double projector_rms_px;    /* the same expressed in camera px */
	double holdout_model_mm;    /* 3-D RMS on the held-out pose, pinhole model */
	double holdout_rays_mm;     /* 3-D RMS on the held-out pose, ray table */
	double camera_cx_sd_px;     /* standard error of cx, px (0: unknown) */
	double camera_cy_sd_px;     /* standard error of cy, px (0: unknown) */
} calib_figures;

typedef struct calib_station {
	calib_camera camera;
	int has_projector;          /* 0: camera-only calibration */
	calib_projector projector;
	calib_ray *rays;            /* rows*cols entries, index row*cols + col,
				     * owned (malloc); NULL if no table */
	size_t n_rays;
	double station_R[9];        /* X_s = station_R X_c + station_t */
	double station_t[3];
	int has_reference_pose;     /* 0: the default station frame */
	calib_figures figures;
} calib_station;

/*
 * Sets *st to a camera-less identity model with the default station frame
 * and no projector or rays (a starting point for filling in by hand).
 */
void calib_station_init(calib_station *st);
/* Frees the ray table and zeroes *st. Accepts NULL. */
void calib_station_free(calib_station *st);
/* Deep copy into *out (caller frees with calib_station_free). */
int calib_station_copy(const calib_station *st, calib_station *out);

/*
 * The calibration file: OpenCV FileStorage YAML with the camera part in
 * OpenCV's own names (camera_matrix, distortion_coefficients,
 * image_width, image_height) and the nodes `projector` (a map),
 * `ray_table` (a (rows*cols) x 8 matrix: ox oy oz dx dy dz n_poses
 * rms_mm), `station_frame` (a map with R, t, reference_pose) and
 * `calibration` (the figures). See docs/calibration.md.
 *
 * calib_station_parse reads from memory; `name` (e.g. the file path) is
 * used in messages only. A camera-only file (OpenCV's own output) parses
 * with has_projector = 0. On failure *out is zeroed and err names the key.
 */
int calib_station_parse(const char *text, size_t len, const char *name,
			calib_station *out, char *err, size_t err_len);
/* Formats into a malloc'd NUL-terminated text (caller frees with free()). */
int calib_station_format(const calib_station *st, char **text, size_t *len,
			 char *err, size_t err_len);
/* Reads and parses the file at `path`. */
int calib_station_load(const char *path, calib_station *out, char *err,
		       size_t err_len);
/*
 * Formats and writes `path` atomically (temporary file in the same
 * directory, fsync, rename): the old file stays intact on failure.
 */
int calib_station_save(const calib_station *st, const char *path, char *err,
		       size_t err_len);

/*
 * Re-orients the station frame by a reference pose (a board at a known
 * place, X_c = R X_board + t): the station frame becomes the board frame
 * with y and z negated (x along the board's rows, y up the board, z toward
 * the camera, origin at the board's first inner corner).
 */
void calib_station_set_reference(calib_station *st, const double R[9],
				 const double t[3]);

/* Checks that an image of width x height is what the camera model expects. */
int calib_camera_check_size(const calib_camera *cam, int width, int height,
			    char *err, size_t err_len);

/*
 * Camera model, pure functions. `uv` arrays hold n (u, v) pairs.
 * calib_camera_undistort: distorted pixels -> undistorted pixels (the
 * ideal pinhole image, same K); in-place allowed. calib_camera_distort:
 * the inverse.
 */
void calib_camera_undistort(const calib_camera *cam, const double *uv_in,
			    size_t n, double *uv_out);
void calib_camera_distort(const calib_camera *cam, const double *uv_in,
			  size_t n, double *uv_out);

/*
 * The camera ray through an undistorted pixel (u, v), station frame:
 * origin (the camera centre) and unit direction (away from the camera).
 */
void calib_camera_ray(const calib_station *st, double u, double v,
		      double origin[3], double dir[3]);
/*
 * Projects a station-frame point to the (distorted) camera image.
 * Returns CALIB_E_RANGE if the point is not in front of the camera.
 */
int calib_station_project(const calib_station *st, const double xs[3],
			  double uv[2]);

/*
 * Projects a camera-frame point to the (distorted) camera image.
 * Returns CALIB_E_RANGE if the point is not in front of the camera.
 */
int calib_camera_project(const calib_camera *cam, const double xc[3],
			 double uv[2]);

/* Station <-> camera frame. */
void calib_station_to_camera(const calib_station *st, const double xs[3],
			     double xc[3]);
void calib_camera_to_station(const calib_station *st, const double xc[3],
			     double xs[3]);

/*
 * The projector ray of dot (row, col), station frame: from the ray table
 * if the entry is valid, else the pinhole model. |dir| = 1. Returns
 * CALIB_E_DOT outside the grid, -EINVAL without a projector.
 * calib_projector_ray_model always uses the pinhole model.
 */
int calib_projector_ray(const calib_station *st, int row, int col,
			double origin[3], double dir[3]);
int calib_projector_ray_model(const calib_station *st, double row, double col,
			      double origin[3], double dir[3]);

/*
 * Where dot (row, col) appears in the (distorted) camera image when it
 * falls on a surface at camera depth `depth_mm`; the 3-D point (station
 * frame) is returned in xs if non-NULL. CALIB_E_RANGE if the ray never
 * reaches that depth in front of the camera.
 */
int calib_dot_predict(const calib_station *st, int row, int col,
		      double depth_mm, double uv[2], double xs[3]);
/*
 * The epipolar curve of dot (row, col): n >= 2 image points (distorted
 * pixels, 2n doubles into uv) for depths evenly spaced from depth_min to
 * depth_max (mm). Returns the number of points written (points whose
 * depth is unreachable are skipped), or a negative error.
 */
int calib_dot_epipolar(const calib_station *st, int row, int col,
		       double depth_min, double depth_max, size_t n,
		       double *uv);

/*
 * Intersection of the ray (o, d) with the plane n . x = c; returns 0 and
 * the point, or CALIB_E_RANGE if parallel or behind the origin.
 */
int calib_ray_plane(const double o[3], const double d[3], const double n[3],
		    double c, double x[3]);

/* ---- Estimation (calib/camera.c, calib/station.c) --------------------- */

struct cvw_image;

/*
 * A chessboard: cols x rows inner corners, square_mm apart. Board
 * coordinates: origin at the first inner corner in findChessboardCorners
 * order, x along a row of `cols` corners, y to the next row, z = 0, mm.
 */
typedef struct calib_board {
	int cols, rows;
	double square_mm;
} calib_board;

/* Flags of calib_camera_estimate. */
enum calib_camera_flag {
	CALIB_FIX_ASPECT = 1 << 0,     /* fx = fy (OpenCV's CALIB_FIX_ASPECT_RATIO, ratio 1) */
	CALIB_ZERO_TANGENT = 1 << 1,
	CALIB_FIX_K3 = 1 << 2,
	CALIB_FIX_PRINCIPAL = 1 << 3,  /* at the image centre */
};

/*
 * Finds the board's inner corners in img, refined to sub-pixel (OpenCV's
 * sample conventions): 2 * cols * rows doubles into corners. Returns 0 or
 * CALIB_E_BOARD (with a message).
 */
int calib_board_find(const struct cvw_image *img, const calib_board *board,
		     double *corners, char *err, size_t err_len);

/* The result of a camera calibration. Free with calib_camera_result_free. */
typedef struct calib_camera_result {
	calib_camera camera;
	double rms_px;        /* over all corners of all views */
	size_t n_views;
	double *view_rms_px;  /* per view, n_views (owned) */
	double *rvecs;        /* board -> camera, Rodrigues, 3 per view (owned) */
	double *tvecs;        /* mm, 3 per view (owned) */
	int *outlier;         /* 1: view RMS > 3 x the median view RMS (owned) */
	size_t n_outliers;
	int flags;            /* calib_camera_flag */
} calib_camera_result;

/*
 * Camera intrinsics from n_views views of the board: corners holds 2 *
 * cols * rows doubles per view (calib_board_find's order), all views
 * width x height. Needs n_views >= 3.
 */
int calib_camera_estimate(const calib_board *board, size_t n_views,
			  const double *corners, int width, int height,
			  int flags, calib_camera_result *out, char *err,
			  size_t err_len);
void calib_camera_result_free(calib_camera_result *res);
/*
 * The camera-only calibration file in the layout of OpenCV's calibration
 * sample (nframes, image_width, image_height, board_width, board_height,
 * square_size, [aspectRatio], flags (OpenCV's), camera_matrix,
 * distortion_coefficients, avg_reprojection_error,
 * per_view_reprojection_errors, extrinsic_parameters) plus
 * `outlier_views`. `view_names` (n_views strings, may be NULL) go into a
 * comment. Malloc'd text, caller frees.
 */
int calib_camera_result_format(const calib_camera_result *res,
			       const calib_board *board,
			       const char *const *view_names, char **text,
			       size_t *len, char *err, size_t err_len);

/*
 * The description of a station calibration capture (capture.json; the
 * caller parses it): the image, the board with its plain area where the
 * projector's dots are measured, the projector's grid and marker.
 */
typedef struct calib_capture_desc {
	int width, height, bit_depth;
	calib_board board;
	/*
	 * The chessboard of the camera-only views (capture.json camera_board)
	 * if it differs from `board`; cols = 0: those views show `board`.
	 */
	calib_board camera_board;
	double board_size_mm[2];
	double plain_area_mm[4];     /* x0 y0 x1 y1, board coordinates */
	int proj_rows, proj_cols;
	int marker_row, marker_col;
	char marker_kind[32];        /* informative; the marker is found as the
				      * blob of largest integrated intensity */
} calib_capture_desc;

/* A detected image blob (a projected dot). */
typedef struct calib_blob {
	double u, v;     /* intensity-weighted centroid, px */
	double area;     /* pixels above threshold */
	double sum;      /* integrated intensity above the background */
	double peak;
} calib_blob;

/*
 * The measurements of one pose, made from its two frames (no model
 * needed): the board's corners (found = 0 if the board was not found) and
 * the blobs of `dots - board`. A camera-only view (camera_only = 1) has a
 * board frame only (capture.json `camera_poses`): its corners count for
 * the camera intrinsics and the joint refinement (its board pose a free
 * unknown there, constrained by its corners), it has no blobs. Free with
 * calib_pose_obs_free.
 */
typedef struct calib_pose_obs {
	int found;
	int camera_only;     /* a chessboard-only view, no dots */
	double *corners;     /* 2 * cols * rows (owned) */
	calib_blob *blobs;   /* owned */
	size_t n_blobs;
	char name[64];       /* for messages, e.g. "pose03" */
} calib_pose_obs;

/*
 * Measures one pose: both images must be desc->width x desc->height
 * (CALIB_E_SIZE otherwise) with the same depth. dots == NULL measures a
 * camera-only view (corners only, camera_only = 1). A pose without a board
 * is not an error (found = 0, reason in err); other errors are.
 */
int calib_pose_measure(const calib_capture_desc *desc,
		       const struct cvw_image *board,
		       const struct cvw_image *dots, const char *name,
		       calib_pose_obs *out, char *err, size_t err_len);
void calib_pose_obs_free(calib_pose_obs *obs);

/* Per-pose outcome of calib_station_estimate. */
typedef struct calib_pose_report {
	int camera_only;       /* a chessboard-only view (corners, no dots) */
	int used;              /* board found and dots labelled (camera-only
				* views: board found, used for the camera) */
	int held_out;          /* the pose kept out of the projector fit */
	double board_rms_px;   /* camera reprojection RMS of this pose */
	double depth_mm;       /* camera z of the board's plain-area centre */
	double tilt_deg;       /* board normal vs optical axis */
	size_t n_blobs, n_on_plain, n_labelled;
	size_t n_rejected;     /* labelled dots dropped by the projector fit (mislabels, bad blobs) */
	double proj_rms;       /* projector reprojection RMS of its dots (grid units) */
	int board_found;       /* board_R, board_t are valid */
	double board_R[9], board_t[3]; /* refined board pose: X_c = R X_board + t */
} calib_pose_report;

typedef struct calib_station_report {
	size_t n_poses;            /* all views: dot poses and camera-only views */
	calib_pose_report *pose;   /* n_poses (owned), in the order of obs */
	size_t n_camera_views;     /* camera-only views whose board was found */
	/*
	 * Standard errors (1 sigma, px) of the camera's fx, fy, cx, cy from the
	 * joint refinement (inverse normal matrix x residual variance), -1 if
	 * unknown. A principal-point error d turns the station frame by d / fx.
	 */
	double camera_sd_px[4];
	int held_out;              /* pose index, -1 if none */
	size_t n_rays_valid;
	double dot_pitch_px;       /* median dot spacing in the camera image */
	double depth_min_mm, depth_max_mm, tilt_max_deg;
	int n_warnings;
	char warnings[1024];       /* one per line */
} calib_station_report;
void calib_station_report_free(calib_station_report *rep);

/* Progress callback: one line of text (no newline). */
typedef void (*calib_progress_fn)(void *ctx, const char *line);

/*
 * The whole station from the measured poses: camera intrinsics from the
 * boards (of the dot poses and of the camera-only views, in any order in
 * obs), each pose's board plane, the dots' 3-D points (camera ray meets
 * board plane) labelled (row, col) from the marker by grid-neighbour
 * walking, the projector as an inverse camera (intrinsics, distortion,
 * pose relative to the camera), the per-dot ray table, the default
 * station frame, the figures, and a hold-out evaluation (one pose out of
 * the projector fit; the final model uses all poses). *out and *rep are
 * the caller's to free. progress may be NULL.
 */
int calib_station_estimate(const calib_capture_desc *desc, size_t n_poses,
			   const calib_pose_obs *obs, int camera_flags,
			   calib_progress_fn progress, void *ctx,
			   calib_station *out, calib_station_report *rep,
			   char *err, size_t err_len);

#ifdef __cplusplus
}
#endif

#endif /* CALIB_CALIB_H */
