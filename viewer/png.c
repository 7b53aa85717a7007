/* PNG output (libpng) to a FILE * the caller opened. */
#include "viewer/internal.h"

#include <png.h>

#include <errno.h>
#include <setjmp.h>
#include <stdlib.h>

int vw_png_write(FILE *f, const uint8_t *rgba, int w, int h)
{
	png_structp png;
	png_infop info;
	uint8_t *volatile row = NULL;
	int y, x;

	if (!f || !rgba || w <= 0 || h <= 0)
		return -EINVAL;
	png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	if (!png)
		return -ENOMEM;
	info = png_create_info_struct(png);
	if (!info) {
		png_destroy_write_struct(&png, NULL);
		return -ENOMEM;
	}
	if (setjmp(png_jmpbuf(png))) {
		free(row);
		png_destroy_write_struct(&png, &info);
		return VW_E_PNG;
	}
	row = malloc((size_t)w * 3);
	if (!row)
		png_error(png, "out of memory");
	png_init_io(png, f);
	png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8,
		     PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
		     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(png, info);
	for (y = 0; y < h; y++) {
		const uint8_t *src = rgba + (size_t)y * w * 4;

		for (x = 0; x < w; x++) {
			row[3 * x] = src[4 * x];
			row[3 * x + 1] = src[4 * x + 1];
			row[3 * x + 2] = src[4 * x + 2];
		}
		png_write_row(png, row);
	}
	png_write_end(png, info);
	png_destroy_write_struct(&png, &info);
	free(row);
	if (fflush(f) != 0 || ferror(f))
		return -EIO;
	return 0;
}
