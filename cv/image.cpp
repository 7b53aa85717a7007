/*
 * cv/image.cpp: grey image I/O over OpenCV's imgcodecs. Every extern "C"
 * entry point catches everything; reasons go into the caller's buffer.
 */
#include "cv/cv.h"
#include "cv/internal.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

extern "C" const char *cvw_strerror(int err)
{
	switch (err) {
#define CVW_ERROR_CASE(name, value, text) \
	case name:                        \
		return text;
		CVW_ERRORS(CVW_ERROR_CASE)
#undef CVW_ERROR_CASE
	default:
		break;
	}
	if (err < 0 && err > -4096)
		return std::strerror(-err);
	return err == 0 ? "success" : "unknown error";
}

void cvw_set_err(char *err, size_t err_len, const char *fmt, ...)
{
	va_list ap;

	if (!err || !err_len)
		return;
	va_start(ap, fmt);
	std::vsnprintf(err, err_len, fmt, ap);
	va_end(ap);
}

cv::Mat cvw_mat_wrap(const cvw_image *img)
{
	int type = img->depth == 16 ? CV_16UC1 : CV_8UC1;

	return cv::Mat(img->height, img->width, type, img->data, img->stride);
}

int cvw_image_check(const cvw_image *img, char *err, size_t err_len)
{
	if (!img || !img->data || img->width <= 0 || img->height <= 0 ||
	    (img->depth != 8 && img->depth != 16) ||
	    img->stride < (size_t)img->width * (size_t)(img->depth / 8)) {
		cvw_set_err(err, err_len, "invalid image (size, depth or stride)");
		return -EINVAL;
	}
	return 0;
}

/* Copies a grey 8/16-bit Mat into a new owned image. */
int cvw_image_from_mat(const cv::Mat &m, cvw_image *out)
{
	int depth = m.depth() == CV_16U ? 16 : 8;
	int rc = cvw_image_new(m.cols, m.rows, depth, out);

	if (rc)
		return rc;
	cv::Mat dst = cvw_mat_wrap(out);
	m.copyTo(dst);
	return 0;
}

extern "C" int cvw_image_new(int width, int height, int depth, cvw_image *out)
{
	size_t stride;
	void *data;

	if (!out)
		return -EINVAL;
	std::memset(out, 0, sizeof(*out));
	if (width <= 0 || height <= 0 || (depth != 8 && depth != 16) ||
	    width > 65536 || height > 65536)
		return -EINVAL;
	stride = (size_t)width * (size_t)(depth / 8);
	data = std::calloc((size_t)height, stride);
	if (!data)
		return -ENOMEM;
	out->width = width;
	out->height = height;
	out->depth = depth;
	out->stride = stride;
	out->data = data;
	out->owned = 1;
	return 0;
}

extern "C" void cvw_image_release(cvw_image *img)
{
	if (!img)
		return;
	if (img->owned)
		std::free(img->data);
	std::memset(img, 0, sizeof(*img));
}

/*
 * Brings a decoded Mat to grey 8 or 16 bit: colour to grey, other depths
 * rejected (a 32-bit float TIFF is not a camera frame).
 */
static int to_grey(const cv::Mat &in, cv::Mat &out, const char *what,
		   char *err, size_t err_len)
{
	cv::Mat g;

	if (in.depth() != CV_8U && in.depth() != CV_16U) {
		cvw_set_err(err, err_len, "%s: unsupported sample type (not 8 or 16 bit)", what);
		return CVW_E_FORMAT;
	}
	if (in.channels() == 1)
		g = in;
	else if (in.channels() == 3)
		cv::cvtColor(in, g, cv::COLOR_BGR2GRAY);
	else if (in.channels() == 4)
		cv::cvtColor(in, g, cv::COLOR_BGRA2GRAY);
	else {
		cvw_set_err(err, err_len, "%s: unsupported channel count %d", what,
			    in.channels());
		return CVW_E_FORMAT;
	}
	out = g;
	return 0;
}

static int decode_mat(const cv::Mat &raw, const char *what, cvw_image *out,
		      char *err, size_t err_len)
{
	/*
	 * IMREAD_ANYDEPTH | IMREAD_ANYCOLOR keeps 16 bit; grey conversion is
	 * done by us so 16-bit colour stays 16-bit.
	 */
	cv::Mat m = cv::imdecode(raw, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
	cv::Mat g;
	int rc;

	if (m.empty()) {
		cvw_set_err(err, err_len, "%s: cannot decode image (corrupt or unknown format)",
			    what);
		return CVW_E_DECODE;
	}
	rc = to_grey(m, g, what, err, err_len);
	if (rc)
		return rc;
	rc = cvw_image_from_mat(g, out);
	if (rc)
		cvw_set_err(err, err_len, "%s: %s", what, cvw_strerror(rc));
	return rc;
}

extern "C" int cvw_image_read(const char *path, cvw_image *out, char *err,
			      size_t err_len)
{
	std::FILE *f = nullptr;
	int rc;

	if (!out || !path) {
		cvw_set_err(err, err_len, "invalid argument");
		return -EINVAL;
	}
	std::memset(out, 0, sizeof(*out));
	try {
		std::vector<unsigned char> buf;
		unsigned char chunk[65536];
		size_t n;

		f = std::fopen(path, "rb");
		if (!f) {
			rc = -errno;
			cvw_set_err(err, err_len, "%s: %s", path, std::strerror(errno));
			return rc;
		}
		while ((n = std::fread(chunk, 1, sizeof(chunk), f)) > 0)
			buf.insert(buf.end(), chunk, chunk + n);
		if (std::ferror(f)) {
			rc = -EIO;
			cvw_set_err(err, err_len, "%s: read error", path);
			std::fclose(f);
			return rc;
		}
		std::fclose(f);
		f = nullptr;
		if (buf.empty()) {
			cvw_set_err(err, err_len, "%s: empty file", path);
			return CVW_E_DECODE;
		}
		cv::Mat raw(1, (int)buf.size(), CV_8UC1, buf.data());
		return decode_mat(raw, path, out, err, err_len);
	} catch (const cv::Exception &e) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "%s: OpenCV: %s", path, e.what());
	} catch (const std::bad_alloc &) {
		rc = -ENOMEM;
		cvw_set_err(err, err_len, "%s: out of memory", path);
	} catch (...) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "%s: unexpected exception", path);
	}
	if (f)
		std::fclose(f);
	cvw_image_release(out);
	return rc;
}

extern "C" int cvw_image_decode(const void *buf, size_t len, cvw_image *out,
				char *err, size_t err_len)
{
	int rc;

	if (!out || (!buf && len)) {
		cvw_set_err(err, err_len, "invalid argument");
		return -EINVAL;
	}
	std::memset(out, 0, sizeof(*out));
	if (!len || len > (size_t)INT32_MAX) {
		cvw_set_err(err, err_len, "image buffer: empty or too large");
		return CVW_E_DECODE;
	}
	try {
		cv::Mat raw(1, (int)len, CV_8UC1, const_cast<void *>(buf));
		return decode_mat(raw, "image buffer", out, err, err_len);
	} catch (const cv::Exception &e) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "image buffer: OpenCV: %s", e.what());
	} catch (const std::bad_alloc &) {
		rc = -ENOMEM;
		cvw_set_err(err, err_len, "image buffer: out of memory");
	} catch (...) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "image buffer: unexpected exception");
	}
	cvw_image_release(out);
	return rc;
}

extern "C" int cvw_image_encode_png(const cvw_image *img, unsigned char **buf,
				    size_t *len, char *err, size_t err_len)
{
	return cvw_image_encode_png_level(img, CVW_PNG_LEVEL_DEFAULT, buf, len,
					  err, err_len);
}

extern "C" int cvw_image_encode_png_level(const cvw_image *img, int level,
					  unsigned char **buf, size_t *len,
					  char *err, size_t err_len)
{
	int rc;

	if (!buf || !len || level < 0 || level > 9) {
		cvw_set_err(err, err_len, "invalid argument");
		return -EINVAL;
	}
	*buf = nullptr;
	*len = 0;
	rc = cvw_image_check(img, err, err_len);
	if (rc)
		return rc;
	try {
		std::vector<unsigned char> out;
		/*
		 * Fixed settings: the bytes depend on the pixels and the
		 * level only. The fast levels code Huffman only: on camera
		 * frames (sensor noise, few repeats) that is both quicker and
		 * smaller than searching for matches (1920x1200 dot frame:
		 * 36 ms, 714 kB against 45 ms, 921 kB at level 1).
		 */
		std::vector<int> params = {
			cv::IMWRITE_PNG_COMPRESSION, level,
			cv::IMWRITE_PNG_STRATEGY,
			level >= 1 && level <= 3 ? cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY :
						   cv::IMWRITE_PNG_STRATEGY_DEFAULT,
		};
		cv::Mat m = cvw_mat_wrap(img);

		if (!cv::imencode(".png", m, out, params) || out.empty()) {
			cvw_set_err(err, err_len, "PNG encoding failed");
			return CVW_E_FORMAT;
		}
		*buf = static_cast<unsigned char *>(std::malloc(out.size()));
		if (!*buf) {
			cvw_set_err(err, err_len, "out of memory");
			return -ENOMEM;
		}
		std::memcpy(*buf, out.data(), out.size());
		*len = out.size();
		return 0;
	} catch (const cv::Exception &e) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "PNG encoding: OpenCV: %s", e.what());
	} catch (const std::bad_alloc &) {
		rc = -ENOMEM;
		cvw_set_err(err, err_len, "PNG encoding: out of memory");
	} catch (...) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "PNG encoding: unexpected exception");
	}
	std::free(*buf);
	*buf = nullptr;
	*len = 0;
	return rc;
}
