/*
 * cv/fs.cpp: FileStorage YAML in memory behind an opaque C handle. The
 * last error message lives in the handle.
 */
#include "cv/cv.h"
#include "cv/internal.hpp"

#include <opencv2/core.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

struct cvw_fs {
	cv::FileStorage fs;
	bool writing;
	char msg[512];
};

#define FS_CATCH(rc, h, label)                                                  \
	catch (const cv::Exception &e)                                         \
	{                                                                      \
		rc = CVW_E_OPENCV;                                             \
		cvw_set_err(h->msg, sizeof(h->msg), "%s: %s", label, e.what()); \
	}                                                                      \
	catch (const std::bad_alloc &)                                         \
	{                                                                      \
		rc = -ENOMEM;                                                  \
		cvw_set_err(h->msg, sizeof(h->msg), "%s: out of memory", label); \
	}                                                                      \
	catch (...)                                                            \
	{                                                                      \
		rc = CVW_E_OPENCV;                                             \
		cvw_set_err(h->msg, sizeof(h->msg), "%s: unexpected exception", label); \
	}

extern "C" int cvw_fs_open_read(const char *text, size_t len, cvw_fs **out,
				char *err, size_t err_len)
{
	cvw_fs *h;
	int rc;

	if (!out || (!text && len)) {
		cvw_set_err(err, err_len, "invalid argument");
		return -EINVAL;
	}
	*out = nullptr;
	h = new (std::nothrow) cvw_fs();
	if (!h) {
		cvw_set_err(err, err_len, "out of memory");
		return -ENOMEM;
	}
	h->writing = false;
	h->msg[0] = 0;
	if (!len) {
		cvw_set_err(err, err_len, "empty document");
		delete h;
		return CVW_E_FORMAT;
	}
	try {
		std::string s(text, len);
		if (s.compare(0, 5, "%YAML") != 0 && s.find_first_not_of(" \t\r\n") != std::string::npos &&
		    s[s.find_first_not_of(" \t\r\n")] != '{')
			s = "%YAML:1.0\n---\n" + s;
		h->fs.open(s, cv::FileStorage::READ | cv::FileStorage::MEMORY |
				      cv::FileStorage::FORMAT_YAML);
		if (!h->fs.isOpened()) {
			cvw_set_err(err, err_len, "not a FileStorage YAML document");
			delete h;
			return CVW_E_FORMAT;
		}
		*out = h;
		return 0;
	} catch (const cv::Exception &e) {
		rc = CVW_E_FORMAT;
		/* OpenCV's parser puts "(line): reason" into e.func. */
		if (e.code == cv::Error::StsParseError)
			cvw_set_err(err, err_len, "YAML line %s", e.func.c_str());
		else
			cvw_set_err(err, err_len, "YAML: %s", e.err.c_str());
	} catch (const std::bad_alloc &) {
		rc = -ENOMEM;
		cvw_set_err(err, err_len, "out of memory");
	} catch (...) {
		rc = CVW_E_FORMAT;
		cvw_set_err(err, err_len, "YAML: unexpected exception");
	}
	delete h;
	return rc;
}

extern "C" int cvw_fs_open_write(cvw_fs **out, char *err, size_t err_len)
{
	cvw_fs *h;
	int rc;

	if (!out)
		return -EINVAL;
	*out = nullptr;
	h = new (std::nothrow) cvw_fs();
	if (!h) {
		cvw_set_err(err, err_len, "out of memory");
		return -ENOMEM;
	}
	h->writing = true;
	h->msg[0] = 0;
	try {
		h->fs.open("out.yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
					      cv::FileStorage::FORMAT_YAML);
		if (!h->fs.isOpened()) {
			cvw_set_err(err, err_len, "cannot open FileStorage for writing");
			delete h;
			return CVW_E_OPENCV;
		}
		*out = h;
		return 0;
	}
	catch (const cv::Exception &e) {
		rc = CVW_E_OPENCV;
		cvw_set_err(err, err_len, "FileStorage: %s", e.what());
	} catch (...) {
		rc = -ENOMEM;
		cvw_set_err(err, err_len, "FileStorage: out of memory");
	}
	delete h;
	return rc;
}

extern "C" void cvw_fs_close(cvw_fs *fs)
{
	if (!fs)
		return;
	try {
		fs->fs.release();
	} catch (...) {
	}
	delete fs;
}

extern "C" const char *cvw_fs_error(const cvw_fs *fs)
{
	return fs ? fs->msg : "no FileStorage handle";
}

/* Follows a dotted path; an empty node if any part is missing. */
static cv::FileNode lookup(cvw_fs *h, const char *key)
{
	std::string k(key);
	size_t start = 0, dot;
	cv::FileNode n = h->fs.root();

	while ((dot = k.find('.', start)) != std::string::npos) {
		n = n[k.substr(start, dot - start)];
		if (!n.isMap())
			return cv::FileNode();
		start = dot + 1;
	}
	return n[k.substr(start)];
}

static int missing(cvw_fs *h, const char *key, const char *what)
{
	cvw_set_err(h->msg, sizeof(h->msg), "%s: %s", key, what);
	return CVW_E_KEY;
}

extern "C" int cvw_fs_has(cvw_fs *fs, const char *key)
{
	try {
		return fs && key && !fs->writing && !lookup(fs, key).empty();
	} catch (...) {
		return 0;
	}
}

extern "C" int cvw_fs_read_int(cvw_fs *fs, const char *key, int *v)
{
	int rc;

	if (!fs || !key || !v || fs->writing)
		return -EINVAL;
	try {
		cv::FileNode n = lookup(fs, key);
		if (n.empty())
			return missing(fs, key, "missing");
		if (!n.isInt())
			return missing(fs, key, "not an integer");
		*v = (int)n;
		return 0;
	}
	FS_CATCH(rc, fs, key)
	return rc;
}

extern "C" int cvw_fs_read_real(cvw_fs *fs, const char *key, double *v)
{
	int rc;

	if (!fs || !key || !v || fs->writing)
		return -EINVAL;
	try {
		cv::FileNode n = lookup(fs, key);
		if (n.empty())
			return missing(fs, key, "missing");
		if (!n.isReal() && !n.isInt())
			return missing(fs, key, "not a number");
		*v = (double)n;
		return 0;
	}
	FS_CATCH(rc, fs, key)
	return rc;
}

extern "C" int cvw_fs_read_string(cvw_fs *fs, const char *key, char *buf,
				  size_t len)
{
	int rc;

	if (!fs || !key || !buf || !len || fs->writing)
		return -EINVAL;
	try {
		cv::FileNode n = lookup(fs, key);
		if (n.empty())
			return missing(fs, key, "missing");
		if (!n.isString())
			return missing(fs, key, "not a string");
		std::string s = (std::string)n;
		std::strncpy(buf, s.c_str(), len - 1);
		buf[len - 1] = 0;
		return 0;
	}
	FS_CATCH(rc, fs, key)
	return rc;
}

extern "C" int cvw_fs_read_mat(cvw_fs *fs, const char *key, int *rows,
			       int *cols, double *data, size_t cap)
{
	int rc;

	if (!fs || !key || !rows || !cols || fs->writing)
		return -EINVAL;
	try {
		cv::FileNode n = lookup(fs, key);
		cv::Mat m, d;

		if (n.empty())
			return missing(fs, key, "missing");
		if (!n.isMap() || n["data"].empty())
			return missing(fs, key, "not a matrix");
		n >> m;
		if (m.empty() || m.channels() != 1)
			return missing(fs, key, "not a one-channel matrix");
		*rows = m.rows;
		*cols = m.cols;
		if (!data)
			return 0;
		if ((size_t)m.rows * (size_t)m.cols > cap)
			return missing(fs, key, "matrix larger than expected");
		m.convertTo(d, CV_64F);
		for (int r = 0; r < d.rows; r++)
			for (int c = 0; c < d.cols; c++) {
				double x = d.at<double>(r, c);
				data[(size_t)r * (size_t)d.cols + (size_t)c] = x;
			}
		return 0;
	}
	FS_CATCH(rc, fs, key)
	return rc;
}

#define FS_WRITE_BODY(stmt)                                                    \
	int rc;                                                                \
	if (!fs || !fs->writing)                                               \
		return -EINVAL;                                                \
	try {                                                                  \
		stmt;                                                          \
		return 0;                                                      \
	}                                                                      \
	FS_CATCH(rc, fs, key ? key : "write")                                  \
	return rc;

extern "C" int cvw_fs_write_int(cvw_fs *fs, const char *key, int v)
{
	FS_WRITE_BODY(fs->fs << key << v)
}

extern "C" int cvw_fs_write_real(cvw_fs *fs, const char *key, double v)
{
	FS_WRITE_BODY(fs->fs << key << v)
}

extern "C" int cvw_fs_write_string(cvw_fs *fs, const char *key, const char *v)
{
	FS_WRITE_BODY(fs->fs << key << std::string(v ? v : ""))
}

extern "C" int cvw_fs_write_mat(cvw_fs *fs, const char *key, int rows,
				int cols, const double *data)
{
	if (rows <= 0 || cols <= 0 || !data)
		return -EINVAL;
	FS_WRITE_BODY(fs->fs << key
			     << cv::Mat(rows, cols, CV_64F, const_cast<double *>(data)))
}

extern "C" int cvw_fs_write_comment(cvw_fs *fs, const char *text)
{
	const char *key = "comment";
	FS_WRITE_BODY(fs->fs.writeComment(text ? text : ""))
}

extern "C" int cvw_fs_begin_map(cvw_fs *fs, const char *key)
{
	FS_WRITE_BODY(fs->fs << key << "{")
}

extern "C" int cvw_fs_end_map(cvw_fs *fs)
{
	const char *key = "end of map";
	FS_WRITE_BODY(fs->fs << "}")
}

extern "C" int cvw_fs_finish(cvw_fs *fs, char **text, size_t *len)
{
	int rc;

	if (!fs || !fs->writing || !text || !len)
		return -EINVAL;
	*text = nullptr;
	*len = 0;
	try {
		std::string s = fs->fs.releaseAndGetString();
		char *p = static_cast<char *>(std::malloc(s.size() + 1));
		if (!p) {
			cvw_set_err(fs->msg, sizeof(fs->msg), "out of memory");
			return -ENOMEM;
		}
		std::memcpy(p, s.c_str(), s.size() + 1);
		*text = p;
		*len = s.size();
		fs->writing = false;
		return 0;
	}
	FS_CATCH(rc, fs, "finish")
	return rc;
}
