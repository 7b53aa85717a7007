/*
 * tests/hw/hwframe.c: host-side helper of the VM test (run-vm.sh). Writes
 * the samples of an 8-bit grey PNG (through cv/, the decoder the replay
 * camera uses) as raw GREY rows, no padding, for `hwcapture vprojraw`
 * to feed into v4l2loopback inside the guest, where there is no PNG
 * decoder. Prints "WIDTH HEIGHT" on stdout.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cv/cv.h"

int main(int argc, char **argv)
{
	cvw_image img;
	char err[256];
	FILE *f;
	int rc;

	if (argc != 3) {
		fprintf(stderr, "usage: hwframe IN.png OUT.raw\n");
		return 2;
	}
	rc = cvw_image_read(argv[1], &img, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "hwframe: %s\n", err);
		return 1;
	}
	if (img.depth != 8) {
		fprintf(stderr, "hwframe: %s: %d-bit samples, the VM test feeds GREY (8 bit)\n",
			argv[1], img.depth);
		cvw_image_release(&img);
		return 1;
	}
	f = fopen(argv[2], "wb");
	if (!f) {
		fprintf(stderr, "hwframe: %s: %s\n", argv[2], strerror(errno));
		cvw_image_release(&img);
		return 1;
	}
	for (int y = 0; y < img.height; y++)
		fwrite((const unsigned char *)img.data + (size_t)y * img.stride, 1,
		       (size_t)img.width, f);
	rc = ferror(f) | fclose(f);
	if (rc) {
		fprintf(stderr, "hwframe: %s: write failed\n", argv[2]);
		cvw_image_release(&img);
		return 1;
	}
	printf("%d %d\n", img.width, img.height);
	cvw_image_release(&img);
	return 0;
}
