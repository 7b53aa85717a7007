/*
 * calib/internal.h: helpers shared by the files of calib/ only.
 */
#ifndef CALIB_INTERNAL_H
#define CALIB_INTERNAL_H

#include "calib/calib.h"

#include <stdarg.h>
#include <stddef.h>

void calib_set_err(char *err, size_t err_len, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Small 3-vector / 3x3 helpers (row-major). */
void m3_mul_v(const double m[9], const double v[3], double out[3]);
void m3t_mul_v(const double m[9], const double v[3], double out[3]);
void m3_mul(const double a[9], const double b[9], double out[9]);
void m3_transpose(const double m[9], double out[9]);
double v3_dot(const double a[3], const double b[3]);
double v3_norm(const double a[3]);
void v3_cross(const double a[3], const double b[3], double out[3]);
void v3_normalize(double a[3]);
/* Rodrigues vector <-> rotation matrix. */
void rodrigues_to_matrix(const double r[3], double R[9]);
void matrix_to_rodrigues(const double R[9], double r[3]);
/* Symmetric 3x3 eigen-decomposition (Jacobi): values ascending, vectors as columns. */
void sym3_eigen(const double A[9], double w[3], double V[9]);

/* Projection of a camera-frame (or projector-frame) point with a pinhole + distortion model. */
void model_project(const double K[9], const double dist[5], const double x[3],
		   double uv[2]);
/* Undistorts a pixel to a normalised ray direction (x, y, 1). */
void model_unproject(const double K[9], const double dist[5], double u,
		     double v, double xy[2]);



/* Median of n doubles (copies). */
double calib_median(const double *v, size_t n);
/* The board's inner corners in board coordinates, 3 per corner, findChessboardCorners order. */
void calib_board_points(const calib_board *board, double *obj);
/*
 * calib_camera_estimate with a board per view (boards[v]); corners holds
 * 2 * cols * rows doubles of each view's board, the views one after the
 * other.
 */
int calib_camera_estimate_boards(const calib_board *const *boards,
				 size_t n_views, const double *corners,
				 int width, int height, int flags,
				 calib_camera_result *out, char *err,
				 size_t err_len);
/* The chessboard of an observation: the capture's camera_board for a
 * camera-only view when the capture has one, its board otherwise. */
const calib_board *calib_obs_board(const calib_capture_desc *desc,
				   const calib_pose_obs *obs);

/* The joint refinement (calib/refine.c). */
struct ba_dot {
	int pose;          /* index into the problem's poses */
	int row, col;
	double u, v;       /* measured centroid, distorted px */
};
struct ba_problem {
	const calib_board *const *boards; /* per pose: its chessboard */
	int cam_flags;             /* calib_camera_flag */
	size_t n_poses;
	const double *const *corners; /* per pose: 2 * cols * rows, or NULL */
	const struct ba_dot *dots;
	size_t n_dots;
	/*
	 * Output if not NULL: the standard errors of the camera's fx, fy, cx,
	 * cy (px) at the solution, from the inverse normal matrix scaled by
	 * the residual variance (all unknowns free, correlations included).
	 */
	double *cam_sd;
};
/*
 * Refines camera (K, dist), the board poses (rvecs/tvecs: board ->
 * camera, 3 per pose) and the projector (K, dist k1 k2 p1 p2, R, t:
 * camera -> projector) in place. *rms_px: RMS of all residuals, px.
 */
int calib_bundle_adjust(const struct ba_problem *pb, calib_camera *cam,
			double *rvecs, double *tvecs, double projK[9],
			double projDist[5], double projR[9], double projT[3],
			double *rms_px);

#endif /* CALIB_INTERNAL_H */
