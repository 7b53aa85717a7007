/* Tests of cv/: image I/O. `test_cv CASE`. */
#include "cv/cv.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(cond)                                                        \
	do {                                                               \
		if (!(cond)) {                                             \
			fprintf(stderr, "%s:%d: check failed: %s\n",       \
				__FILE__, __LINE__, #cond);                \
			return 1;                                          \
		}                                                          \
	} while (0)

static unsigned sample(int x, int y, int depth)
{
	unsigned v = (unsigned)(x * 7919 + y * 104729 + x * y * 31);

	return depth == 16 ? v % 65536 : v % 256;
}

static void fill(cvw_image *img)
{
	int x, y;

	for (y = 0; y < img->height; y++)
		for (x = 0; x < img->width; x++) {
			unsigned char *row = (unsigned char *)img->data + y * img->stride;

			if (img->depth == 16)
				((unsigned short *)row)[x] = (unsigned short)sample(x, y, 16);
			else
				row[x] = (unsigned char)sample(x, y, 8);
		}
}

static int same(const cvw_image *a, const cvw_image *b)
{
	int y;
	size_t row = (size_t)a->width * (size_t)(a->depth / 8);

	if (a->width != b->width || a->height != b->height || a->depth != b->depth)
		return 0;
	for (y = 0; y < a->height; y++)
		if (memcmp((char *)a->data + y * a->stride,
			   (char *)b->data + y * b->stride, row))
			return 0;
	return 1;
}

static int roundtrip(int depth)
{
	cvw_image a, b;
	unsigned char *png = NULL;
	size_t len = 0;
	char err[256] = "";

	CHECK(cvw_image_new(37, 23, depth, &a) == 0);
	CHECK(a.owned && a.stride >= 37u * (unsigned)(depth / 8));
	fill(&a);
	CHECK(cvw_image_encode_png(&a, &png, &len, err, sizeof(err)) == 0);
	CHECK(len > 8 && !memcmp(png, "\x89PNG", 4));
	CHECK(cvw_image_decode(png, len, &b, err, sizeof(err)) == 0);
	CHECK(b.depth == depth && b.width == 37 && b.height == 23);
	CHECK(same(&a, &b));
	free(png);
	cvw_image_release(&a);
	cvw_image_release(&b);
	CHECK(b.data == NULL);
	return 0;
}

/* A borrowed image with padding in its stride encodes like a tight one. */
static int deterministic(void)
{
	cvw_image a, w;
	unsigned char *p1 = NULL, *p2 = NULL, *buf;
	size_t l1, l2;
	char err[256];
	int y;

	CHECK(cvw_image_new(64, 40, 16, &a) == 0);
	fill(&a);
	buf = calloc(40, 64 * 2 + 16);
	CHECK(buf);
	for (y = 0; y < 40; y++)
		memcpy(buf + y * (64 * 2 + 16), (char *)a.data + y * a.stride, 64 * 2);
	w = (cvw_image){ .width = 64, .height = 40, .depth = 16,
			 .stride = 64 * 2 + 16, .data = buf, .owned = 0 };
	CHECK(cvw_image_encode_png(&a, &p1, &l1, err, sizeof(err)) == 0);
	CHECK(cvw_image_encode_png(&w, &p2, &l2, err, sizeof(err)) == 0);
	CHECK(l1 == l2 && !memcmp(p1, p2, l1));
	cvw_image_release(&w); /* borrowed: must not free buf */
	CHECK(w.data == NULL);
	free(buf);
	free(p1);
	free(p2);
	cvw_image_release(&a);
	return 0;
}

/* Every zlib level is lossless; out-of-range levels are refused. */
static int levels(void)
{
	cvw_image a, b;
	unsigned char *png = NULL;
	size_t len = 0, len_fast = 0, len_best = 0;
	char err[256];
	int level;

	CHECK(cvw_image_new(200, 120, 16, &a) == 0);
	fill(&a);
	for (level = 0; level <= 9; level++) {
		CHECK(cvw_image_encode_png_level(&a, level, &png, &len, err,
						 sizeof(err)) == 0);
		CHECK(cvw_image_decode(png, len, &b, err, sizeof(err)) == 0);
		CHECK(same(&a, &b));
		cvw_image_release(&b);
		free(png);
		png = NULL;
		if (level == CVW_PNG_LEVEL_FAST)
			len_fast = len;
		if (level == 9)
			len_best = len;
	}
	CHECK(len_best <= len_fast);
	CHECK(cvw_image_encode_png_level(&a, -1, &png, &len, err, sizeof(err)) == -EINVAL);
	CHECK(cvw_image_encode_png_level(&a, 10, &png, &len, err, sizeof(err)) == -EINVAL);
	CHECK(png == NULL);
	cvw_image_release(&a);
	return 0;
}

static int corrupt(void)
{
	cvw_image a, b;
	unsigned char *png = NULL;
	size_t len;
	char err[256] = "";

	CHECK(cvw_image_new(50, 50, 8, &a) == 0);
	fill(&a);
	CHECK(cvw_image_encode_png(&a, &png, &len, err, sizeof(err)) == 0);
	/* Truncated: header intact, data cut. */
	CHECK(cvw_image_decode(png, len / 3, &b, err, sizeof(err)) < 0);
	CHECK(strlen(err) > 0 && b.data == NULL);
	fprintf(stderr, "truncated: %s\n", err);
	/* Garbage. */
	memset(png, 0x5a, len);
	err[0] = 0;
	CHECK(cvw_image_decode(png, len, &b, err, sizeof(err)) == CVW_E_DECODE);
	CHECK(strstr(err, "decode") != NULL);
	free(png);
	cvw_image_release(&a);
	return 0;
}

static int missing(void)
{
	cvw_image b;
	char err[256] = "";

	CHECK(cvw_image_read("no/such/dir/frame.png", &b, err, sizeof(err)) == -ENOENT);
	CHECK(strstr(err, "no/such/dir/frame.png") != NULL);
	return 0;
}

static int bad_args(void)
{
	cvw_image a;
	unsigned char *png;
	size_t len;
	char err[64];

	CHECK(cvw_image_new(0, 10, 8, &a) == -EINVAL);
	CHECK(cvw_image_new(10, 10, 12, &a) == -EINVAL);
	a = (cvw_image){ .width = 10, .height = 10, .depth = 8, .stride = 5,
			 .data = err };
	CHECK(cvw_image_encode_png(&a, &png, &len, err, sizeof(err)) == -EINVAL);
	CHECK(cvw_image_decode(NULL, 0, &a, err, sizeof(err)) < 0);
	cvw_image_release(NULL);
	return 0;
}

static int strerror_case(void)
{
	CHECK(!strcmp(cvw_strerror(CVW_E_KEY), "key missing or of the wrong type"));
	CHECK(strlen(cvw_strerror(-ENOENT)) > 0);
	CHECK(strlen(cvw_strerror(-99999)) > 0);
	return 0;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";

	if (!strcmp(c, "image_roundtrip_8"))
		return roundtrip(8);
	if (!strcmp(c, "image_roundtrip_16"))
		return roundtrip(16);
	if (!strcmp(c, "image_png_deterministic"))
		return deterministic();
	if (!strcmp(c, "image_png_levels"))
		return levels();
	if (!strcmp(c, "image_corrupt"))
		return corrupt();
	if (!strcmp(c, "image_missing"))
		return missing();
	if (!strcmp(c, "image_bad_args"))
		return bad_args();
	if (!strcmp(c, "strerror"))
		return strerror_case();
	fprintf(stderr, "unknown case '%s'\n", c);
	return 2;
}
