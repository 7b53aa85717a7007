/*
 * cv/solve.cpp: chessboard corners and the calibration solvers
 * (calibrateCamera, solvePnP) behind a C face.
 */
#include "cv/cv.h"
#include "cv/internal.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

#define CVW_CATCH(rc, err, err_len, label)                                      \
	catch (const cv::Exception &e)                                         \
	{                                                                      \
		rc = CVW_E_OPENCV;                                             \
		cvw_set_err(err, err_len, "%s: OpenCV: %s", label, e.what());   \
	}                                                                      \
	catch (const std::bad_alloc &)                                         \
	{                                                                      \
		rc = -ENOMEM;                                                  \
		cvw_set_err(err, err_len, "%s: out of memory", label);          \
	}                                                                      \
	catch (...)                                                            \
	{                                                                      \
		rc = CVW_E_OPENCV;                                             \
		cvw_set_err(err, err_len, "%s: unexpected exception", label);   \
	}

extern "C" int cvw_chessboard_find(const cvw_image *img, int cols, int rows,
				   int win, double *corners, char *err,
				   size_t err_len)
{
	int rc;

	rc = cvw_image_check(img, err, err_len);
	if (rc)
		return rc;
	if (cols < 2 || rows < 2 || !corners) {
		cvw_set_err(err, err_len, "chessboard: invalid size %dx%d", cols, rows);
		return -EINVAL;
	}
	if (win <= 0)
		win = 11;
	try {
		cv::Mat m = cvw_mat_wrap(img), g;
		std::vector<cv::Point2f> pts;

		if (img->depth == 16) /* the detector wants 8 bit */
			cv::normalize(m, g, 0, 255, cv::NORM_MINMAX, CV_8U);
		else
			g = m;
		bool found = cv::findChessboardCorners(
			g, cv::Size(cols, rows), pts,
			cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_FAST_CHECK |
				cv::CALIB_CB_NORMALIZE_IMAGE);
		if (!found || pts.size() != (size_t)cols * (size_t)rows) {
			cvw_set_err(err, err_len, "no %dx%d chessboard found", cols, rows);
			return CVW_E_NOTFOUND;
		}
		cv::cornerSubPix(g, pts, cv::Size(win, win), cv::Size(-1, -1),
				 cv::TermCriteria(cv::TermCriteria::EPS +
							  cv::TermCriteria::COUNT,
						  30, 0.1));
		for (size_t i = 0; i < pts.size(); i++) {
			corners[2 * i] = pts[i].x;
			corners[2 * i + 1] = pts[i].y;
		}
		return 0;
	}
	CVW_CATCH(rc, err, err_len, "chessboard")
	return rc;
}

extern "C" int cvw_calibrate(size_t n_views, const size_t *n_points,
			     const double *obj, const double *img, int width,
			     int height, int flags, double K[9], double dist[5],
			     double *rvecs, double *tvecs, double *rms,
			     double *per_view, char *err, size_t err_len)
{
	int rc;

	if (!n_views || !n_points || !obj || !img || !K || !dist || width <= 0 ||
	    height <= 0) {
		cvw_set_err(err, err_len, "calibrate: invalid argument");
		return -EINVAL;
	}
	try {
		std::vector<std::vector<cv::Point3f>> op(n_views);
		std::vector<std::vector<cv::Point2f>> ip(n_views);
		std::vector<cv::Mat> rv, tv;
		size_t off = 0;
		int cf = cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5 | cv::CALIB_FIX_K6;

		for (size_t v = 0; v < n_views; v++) {
			if (n_points[v] < 4) {
				cvw_set_err(err, err_len, "calibrate: view %zu has %zu points",
					    v, n_points[v]);
				return -EINVAL;
			}
			for (size_t i = 0; i < n_points[v]; i++, off++) {
				op[v].emplace_back((float)obj[3 * off],
						   (float)obj[3 * off + 1],
						   (float)obj[3 * off + 2]);
				ip[v].emplace_back((float)img[2 * off],
						   (float)img[2 * off + 1]);
			}
		}
		if (flags & CVW_CALIB_FIX_ASPECT)
			cf |= cv::CALIB_FIX_ASPECT_RATIO;
		if (flags & CVW_CALIB_ZERO_TANGENT)
			cf |= cv::CALIB_ZERO_TANGENT_DIST;
		if (flags & CVW_CALIB_FIX_K3)
			cf |= cv::CALIB_FIX_K3;
		if (flags & CVW_CALIB_FIX_PRINCIPAL)
			cf |= cv::CALIB_FIX_PRINCIPAL_POINT;
		if (flags & CVW_CALIB_USE_GUESS)
			cf |= cv::CALIB_USE_INTRINSIC_GUESS;
		if (flags & CVW_CALIB_FIX_INTRINSIC)
			cf |= cv::CALIB_FIX_FOCAL_LENGTH | cv::CALIB_FIX_PRINCIPAL_POINT |
			      cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 |
			      cv::CALIB_FIX_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS;

		cv::Mat Km(3, 3, CV_64F), Dm = cv::Mat::zeros(8, 1, CV_64F);
		for (int i = 0; i < 9; i++)
			Km.at<double>(i / 3, i % 3) = K[i];
		if (cf & cv::CALIB_USE_INTRINSIC_GUESS)
			for (int i = 0; i < 5; i++)
				Dm.at<double>(i) = dist[i];
		double r = cv::calibrateCamera(op, ip, cv::Size(width, height), Km, Dm,
					       rv, tv, cf);
		for (int i = 0; i < 9; i++)
			K[i] = Km.at<double>(i / 3, i % 3);
		for (int i = 0; i < 5; i++)
			dist[i] = Dm.at<double>(i);
		if (rms)
			*rms = r;
		for (size_t v = 0; v < n_views; v++) {
			cv::Mat rd, td;
			rv[v].convertTo(rd, CV_64F);
			tv[v].convertTo(td, CV_64F);
			for (int i = 0; i < 3; i++) {
				if (rvecs)
					rvecs[3 * v + i] = rd.at<double>(i);
				if (tvecs)
					tvecs[3 * v + i] = td.at<double>(i);
			}
			if (per_view) {
				std::vector<cv::Point2f> proj;
				cv::projectPoints(op[v], rv[v], tv[v], Km, Dm, proj);
				double e = cv::norm(ip[v], proj, cv::NORM_L2);
				per_view[v] = std::sqrt(e * e / (double)op[v].size());
			}
		}
		if (!std::isfinite(r)) {
			cvw_set_err(err, err_len, "calibrate: did not converge");
			return CVW_E_OPENCV;
		}
		return 0;
	}
	CVW_CATCH(rc, err, err_len, "calibrate")
	return rc;
}

extern "C" int cvw_solve_pnp(size_t n, const double *obj, const double *img,
			     const double K[9], const double dist[5],
			     double rvec[3], double tvec[3], char *err,
			     size_t err_len)
{
	int rc;

	if (n < 4 || !obj || !img || !K || !dist || !rvec || !tvec) {
		cvw_set_err(err, err_len, "solvePnP: invalid argument");
		return -EINVAL;
	}
	try {
		cv::Mat op((int)n, 3, CV_64F, const_cast<double *>(obj));
		cv::Mat ip((int)n, 2, CV_64F, const_cast<double *>(img));
		cv::Mat Km(3, 3, CV_64F, const_cast<double *>(K));
		cv::Mat Dm(5, 1, CV_64F, const_cast<double *>(dist));
		cv::Mat rv, tv;

		if (!cv::solvePnP(op, ip, Km, Dm, rv, tv, false, cv::SOLVEPNP_ITERATIVE)) {
			cvw_set_err(err, err_len, "solvePnP: no solution");
			return CVW_E_NOTFOUND;
		}
		rv.convertTo(rv, CV_64F);
		tv.convertTo(tv, CV_64F);
		for (int i = 0; i < 3; i++) {
			rvec[i] = rv.at<double>(i);
			tvec[i] = tv.at<double>(i);
		}
		return 0;
	}
	CVW_CATCH(rc, err, err_len, "solvePnP")
	return rc;
}
