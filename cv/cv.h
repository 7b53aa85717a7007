/*
 * cv: the one thin C face over OpenCV (C++ inside). Image I/O, blobs,
 * chessboards, calibration solvers, FileStorage. The only code of the
 * station that includes an OpenCV header. No exception crosses this
 * header: every entry point returns 0 or a negative error and, where it
 * takes an `err` buffer, writes the reason there.
 */
#ifndef CV_CV_H
#define CV_CV_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Project-specific errors (below -4096, never an errno). */
#define CVW_ERRORS(X)                                                         \
	X(CVW_E_DECODE, -6001, "image cannot be decoded")                     \
	X(CVW_E_FORMAT, -6002, "unsupported image format")                    \
	X(CVW_E_OPENCV, -6003, "OpenCV raised an error")                      \
	X(CVW_E_NOTFOUND, -6004, "pattern not found")                         \
	X(CVW_E_KEY, -6005, "key missing or of the wrong type")

enum cvw_error {
#define CVW_ERROR_ENUM(name, value, text) name = value,
	CVW_ERRORS(CVW_ERROR_ENUM)
#undef CVW_ERROR_ENUM
};

const char *cvw_strerror(int err);

/*
 * A grey image, 8 or 16 bits per sample, rows `stride` bytes apart.
 * Images returned by cvw_image_read / cvw_image_new own their pixels
 * (free them with cvw_image_release); an image the caller fills in
 * itself (wrapping its own buffer) is only borrowed by cvw functions.
 */
typedef struct cvw_image {
	int width, height;
	int depth;     /* bits per sample: 8 or 16 */
	size_t stride; /* bytes from one row to the next */
	void *data;
	int owned;     /* nonzero: data was allocated by cvw */
} cvw_image;

/* A new zeroed image. */
int cvw_image_new(int width, int height, int depth, cvw_image *out);
/* Frees owned pixels and zeroes *img; accepts NULL and borrowed images. */
void cvw_image_release(cvw_image *img);

/*
 * Reads a PNG (or any format OpenCV decodes) as grey, keeping 16-bit
 * samples 16-bit; colour is converted to grey. Errors name the file.
 */
int cvw_image_read(const char *path, cvw_image *out, char *err,
		   size_t err_len);
/* Decodes from memory. */
int cvw_image_decode(const void *buf, size_t len, cvw_image *out, char *err,
		     size_t err_len);
/*
 * Encodes as PNG into a malloc'd buffer (caller frees with free()). The
 * bytes depend only on the pixels (fixed compression settings), so
 * regenerated fixtures are byte-identical.
 */
int cvw_image_encode_png(const cvw_image *img, unsigned char **buf,
			 size_t *len, char *err, size_t err_len);

/*
 * zlib levels: the fixtures' default, and the fast one for the frame path
 * (lossless too; a 1920x1200 frame in tens of milliseconds, not seconds).
 * Levels 1 to 3 code Huffman only (no match search).
 */
#define CVW_PNG_LEVEL_DEFAULT 6
#define CVW_PNG_LEVEL_FAST 1

/* The same at a chosen zlib level, 0..9 (-EINVAL otherwise). */
int cvw_image_encode_png_level(const cvw_image *img, int level,
			       unsigned char **buf, size_t *len, char *err,
			       size_t err_len);

/* ---- Chessboards and calibration solvers ----------------------------- */

/*
 * Finds the cols x rows inner corners of a chessboard (OpenCV's
 * findChessboardCorners with adaptive threshold, normalisation and the
 * fast check, as OpenCV's calibration sample does), refines them with
 * cornerSubPix (win x win half-size, 11 if win <= 0; the sample's stop
 * rule: 30 iterations or a move below 0.1 px) and writes 2 * cols * rows
 * doubles (u, v) in OpenCV's order into corners. Returns 0,
 * CVW_E_NOTFOUND, or another error.
 */
int cvw_chessboard_find(const cvw_image *img, int cols, int rows, int win,
			double *corners, char *err, size_t err_len);

/* Flags for cvw_calibrate (mapped onto OpenCV's CALIB_* flags). */
enum cvw_calib_flag {
	CVW_CALIB_FIX_ASPECT = 1 << 0,    /* fx/fy fixed to K's initial ratio */
	CVW_CALIB_ZERO_TANGENT = 1 << 1,  /* p1 = p2 = 0 */
	CVW_CALIB_FIX_K3 = 1 << 2,
	CVW_CALIB_FIX_PRINCIPAL = 1 << 3, /* cx, cy fixed at K's initial values */
	CVW_CALIB_USE_GUESS = 1 << 4,     /* start from K and dist */
	CVW_CALIB_FIX_INTRINSIC = 1 << 5, /* only extrinsics (with USE_GUESS) */
};

/*
 * calibrateCamera with the 5-coefficient model (k1 k2 p1 p2 k3; k4..k6
 * fixed at 0). n_views views; view i has n_points[i] points, its object
 * points (x, y, z) and image points (u, v) follow the previous view's in
 * obj and img. K (row-major 3x3) and dist are in/out; rvecs/tvecs (3 per
 * view, Rodrigues vector and translation of the object in the camera
 * frame) may be NULL. *rms: OpenCV's RMS over all points. per_view (may
 * be NULL): each view's RMS reprojection error, px.
 */
int cvw_calibrate(size_t n_views, const size_t *n_points, const double *obj,
		  const double *img, int width, int height, int flags,
		  double K[9], double dist[5], double *rvecs, double *tvecs,
		  double *rms, double *per_view, char *err, size_t err_len);

/*
 * Pose of n >= 4 object points (x, y, z) seen at image points (u, v)
 * (solvePnP, iterative): X_cam = R(rvec) X_obj + tvec.
 */
int cvw_solve_pnp(size_t n, const double *obj, const double *img,
		  const double K[9], const double dist[5], double rvec[3],
		  double tvec[3], char *err, size_t err_len);

/* ---- FileStorage (YAML) ---------------------------------------------- */

/*
 * An opaque FileStorage handle, in memory only: cvw reads text the
 * caller loaded and produces text the caller writes (so the caller can
 * write it atomically). The last error message lives in the handle
 * (cvw_fs_error). Keys for reading may be dotted paths into maps
 * ("projector.camera_matrix").
 */
typedef struct cvw_fs cvw_fs;

int cvw_fs_open_read(const char *text, size_t len, cvw_fs **out, char *err,
		     size_t err_len);
int cvw_fs_open_write(cvw_fs **out, char *err, size_t err_len);
/* Frees the handle. Accepts NULL. */
void cvw_fs_close(cvw_fs *fs);
/* The last error of an operation on fs ("" if none); valid until the next call. */
const char *cvw_fs_error(const cvw_fs *fs);

/* 1 if the key exists, 0 if not. */
int cvw_fs_has(cvw_fs *fs, const char *key);
/* Scalars: CVW_E_KEY if missing or not of that type. */
int cvw_fs_read_int(cvw_fs *fs, const char *key, int *v);
int cvw_fs_read_real(cvw_fs *fs, const char *key, double *v);
/* Copies at most len - 1 bytes and a NUL. */
int cvw_fs_read_string(cvw_fs *fs, const char *key, char *buf, size_t len);
/*
 * A matrix (!!opencv-matrix, any element type) as doubles, row-major.
 * *rows and *cols receive its size; data (capacity cap doubles) may be NULL
 * to query the size only. CVW_E_KEY if missing, not a matrix, or larger
 * than cap.
 */
int cvw_fs_read_mat(cvw_fs *fs, const char *key, int *rows, int *cols,
		    double *data, size_t cap);

int cvw_fs_write_int(cvw_fs *fs, const char *key, int v);
int cvw_fs_write_real(cvw_fs *fs, const char *key, double v);
int cvw_fs_write_string(cvw_fs *fs, const char *key, const char *v);
/* Writes a rows x cols double matrix (!!opencv-matrix, dt: d). */
int cvw_fs_write_mat(cvw_fs *fs, const char *key, int rows, int cols,
		     const double *data);
/* A YAML comment line. */
int cvw_fs_write_comment(cvw_fs *fs, const char *text);
/* Opens / closes a map node. */
int cvw_fs_begin_map(cvw_fs *fs, const char *key);
int cvw_fs_end_map(cvw_fs *fs);
/*
 * Finishes writing: *text receives a malloc'd NUL-terminated YAML
 * document (caller frees with free()), *len its length. The handle must
 * still be closed.
 */
int cvw_fs_finish(cvw_fs *fs, char **text, size_t *len);

/* ---- blobs (benchmark peer) ----------------------------------------- */
/*
 * OpenCV's SimpleBlobDetector, as the peer the station's own detector
 * (reconstruct/) is measured against in tests/bench/detect.sh. Not used
 * by the station itself.
 */
typedef struct cvw_blob {
	double u, v;  /* keypoint centre, px (OpenCV's pixel-centre convention) */
	double size;  /* keypoint diameter, px */
} cvw_blob;

typedef struct cvw_blob_params {
	double min_threshold, max_threshold, threshold_step;
	size_t min_repeatability;
	double min_dist_between_blobs;
	double min_area, max_area;      /* filterByArea */
	int filter_by_circularity;      /* with min_circularity */
	double min_circularity;
	int filter_by_inertia;          /* with min_inertia_ratio */
	double min_inertia_ratio;
	int filter_by_convexity;        /* with min_convexity */
	double min_convexity;
} cvw_blob_params;

/* OpenCV's defaults for bright blobs (blobColor 255). */
void cvw_blob_params_default(cvw_blob_params *p);

/*
 * Runs SimpleBlobDetector on an 8-bit image (borrowed, not copied) and
 * writes up to cap blobs; *n_blobs receives the number found (may exceed
 * cap: only cap are written). -EINVAL for a 16-bit image, CVW_E_OPENCV
 * or -ENOMEM with the reason in err.
 */
int cvw_blobs_simple(const cvw_image *img, const cvw_blob_params *p,
		     cvw_blob *out, size_t cap, size_t *n_blobs, char *err,
		     size_t err_len);
/* ---- end of blobs (benchmark peer) ----------------------------------- */

#ifdef __cplusplus
}
#endif

#endif /* CV_CV_H */
