/*
 * cv: OpenCV's SimpleBlobDetector behind the C face (the benchmark peer of
 * the station's own dot detector). Every entry point catches everything.
 */
#include "cv/internal.hpp"

#include <opencv2/features2d.hpp>

#include <cerrno>
#include <new>
#include <vector>

extern "C" void cvw_blob_params_default(cvw_blob_params *p)
{
	cv::SimpleBlobDetector::Params d;

	p->min_threshold = d.minThreshold;
	p->max_threshold = d.maxThreshold;
	p->threshold_step = d.thresholdStep;
	p->min_repeatability = d.minRepeatability;
	p->min_dist_between_blobs = d.minDistBetweenBlobs;
	p->min_area = d.minArea;
	p->max_area = d.maxArea;
	p->filter_by_circularity = d.filterByCircularity;
	p->min_circularity = d.minCircularity;
	p->filter_by_inertia = d.filterByInertia;
	p->min_inertia_ratio = d.minInertiaRatio;
	p->filter_by_convexity = d.filterByConvexity;
	p->min_convexity = d.minConvexity;
}

extern "C" int cvw_blobs_simple(const cvw_image *img, const cvw_blob_params *p,
				cvw_blob *out, size_t cap, size_t *n_blobs,
				char *err, size_t err_len)
{
	int rc = cvw_image_check(img, err, err_len);

	*n_blobs = 0;
	if (rc)
		return rc;
	if (img->depth != 8) {
		cvw_set_err(err, err_len, "SimpleBlobDetector needs an 8-bit image (got %d-bit)",
			    img->depth);
		return -EINVAL;
	}
	try {
		cv::SimpleBlobDetector::Params d;
		std::vector<cv::KeyPoint> kp;
		cv::Mat m = cvw_mat_wrap(img);

		d.minThreshold = (float)p->min_threshold;
		d.maxThreshold = (float)p->max_threshold;
		d.thresholdStep = (float)p->threshold_step;
		d.minRepeatability = p->min_repeatability;
		d.minDistBetweenBlobs = (float)p->min_dist_between_blobs;
		d.filterByColor = true;
		d.blobColor = 255;
		d.filterByArea = true;
		d.minArea = (float)p->min_area;
		d.maxArea = (float)p->max_area;
		d.filterByCircularity = p->filter_by_circularity != 0;
		d.minCircularity = (float)p->min_circularity;
		d.filterByInertia = p->filter_by_inertia != 0;
		d.minInertiaRatio = (float)p->min_inertia_ratio;
		d.filterByConvexity = p->filter_by_convexity != 0;
		d.minConvexity = (float)p->min_convexity;
		cv::Ptr<cv::SimpleBlobDetector> det = cv::SimpleBlobDetector::create(d);
		det->detect(m, kp);
		*n_blobs = kp.size();
		for (size_t i = 0; i < kp.size() && i < cap; i++) {
			out[i].u = kp[i].pt.x;
			out[i].v = kp[i].pt.y;
			out[i].size = kp[i].size;
		}
		return 0;
	} catch (const cv::Exception &e) {
		cvw_set_err(err, err_len, "SimpleBlobDetector: %s", e.what());
		return CVW_E_OPENCV;
	} catch (const std::bad_alloc &) {
		cvw_set_err(err, err_len, "SimpleBlobDetector: out of memory");
		return -ENOMEM;
	} catch (...) {
		cvw_set_err(err, err_len, "SimpleBlobDetector: unknown exception");
		return CVW_E_OPENCV;
	}
}
