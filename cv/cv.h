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

#ifdef __cplusplus
}
#endif

#endif /* CV_CV_H */
