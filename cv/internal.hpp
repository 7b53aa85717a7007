/*
 * cv/internal.hpp: helpers shared by the C++ files of cv/ only. Never
 * included outside cv/.
 */
#ifndef CV_INTERNAL_HPP
#define CV_INTERNAL_HPP

#include "cv/cv.h"

#include <opencv2/core.hpp>

#include <cstdarg>
#include <cstddef>

/* printf into the caller's error buffer (NULL or 0 length: ignored). */
void cvw_set_err(char *err, size_t err_len, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* A Mat header over the image's pixels (no copy; borrows img->data). */
cv::Mat cvw_mat_wrap(const cvw_image *img);
/* 0 if img is a usable 8/16-bit grey image, else -EINVAL and a message. */
int cvw_image_check(const cvw_image *img, char *err, size_t err_len);
/* Copies a grey Mat into a new owned image. */
int cvw_image_from_mat(const cv::Mat &m, cvw_image *out);

#endif /* CV_INTERNAL_HPP */
