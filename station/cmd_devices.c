/* station devices: cameras and GPIO chips/lines found (capture/'s listing). */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "capture/capture.h"
#include "station/station.h"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station devices [--lines]\n"
		"Lists the V4L2 video devices, the libcamera cameras and the GPIO\n"
		"chips found, with the capture formats of each camera.\n\n"
		"  --lines  also list every line of each GPIO chip (offset, name,\n"
		"           direction, consumer)\n");
}

struct dev_ctx {
	int lines;
	size_t n_cam, n_chip;
};

static int print_dev(const cap_device *d, void *ctx)
{
	struct dev_ctx *c = ctx;

	switch (d->kind) {
	case CAP_DEVICE_V4L2:
		c->n_cam++;
		printf("v4l2       %-16s %s (%s, %s)%s\n", d->path, d->name,
		       d->driver, d->bus, d->usable ? "" : "  [not usable]");
		printf("           formats: %s\n", d->formats[0] ? d->formats : "-");
		break;
	case CAP_DEVICE_LIBCAMERA:
		c->n_cam++;
		printf("libcamera  %-16s %s (%s)%s\n", d->path, d->name, d->driver,
		       d->usable ? "" : "  [not usable]");
		printf("           formats: %s\n", d->formats[0] ? d->formats : "-");
		break;
	case CAP_DEVICE_GPIOCHIP:
		c->n_chip++;
		printf("gpiochip   %-16s %s [%s] %u lines\n", d->path, d->driver,
		       d->name, d->n_lines);
		break;
	case CAP_DEVICE_GPIOLINE:
		if (c->lines)
			printf("  line %3u %-20s %-6s%s %s\n", d->offset,
			       d->name[0] ? d->name : "unnamed",
			       d->output ? "output" : "input",
			       d->active_low ? " active-low" : "",
			       d->consumer[0] ? d->consumer : "(free)");
		break;
	}
	return 0;
}

int st_cmd_devices(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "lines", no_argument, NULL, 'l' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	struct dev_ctx ctx = { 0 };
	int opt;

	optind = 1;
	while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (opt) {
		case 'l':
			ctx.lines = 1;
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "station devices: unexpected argument '%s'\n",
			argv[optind]);
		return ST_EXIT_USAGE;
	}
	fprintf(stderr, "station devices: scanning /dev/video*, libcamera, /dev/gpiochip*\n");
	cap_devices_list(print_dev, &ctx);
	if (!ctx.n_cam)
		printf("no camera found\n");
	if (!ctx.n_chip)
		printf("no GPIO chip found\n");
	return ST_EXIT_OK;
}
