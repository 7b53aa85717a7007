/*
 * capture/devices.c: GPIO chips and their lines, for `station devices`.
 */
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <string.h>

#include "capture/internal.h"

static int list_lines(struct gpiod_chip *chip, cap_device_fn fn, void *ctx)
{
	struct gpiod_line_iter *it = gpiod_line_iter_new(chip);
	struct gpiod_line *line;
	int rc = 0;

	if (!it)
		return 0;
	gpiod_foreach_line(it, line) {
		cap_device d = { .kind = CAP_DEVICE_GPIOLINE };
		const char *name = gpiod_line_name(line);
		const char *user = gpiod_line_consumer(line);
		snprintf(d.path, sizeof(d.path), "/dev/%s", gpiod_chip_name(chip));
		snprintf(d.driver, sizeof(d.driver), "%s", gpiod_chip_name(chip));
		snprintf(d.name, sizeof(d.name), "%s", name ? name : "");
		snprintf(d.consumer, sizeof(d.consumer), "%s", user ? user : "");
		d.offset = gpiod_line_offset(line);
		d.usable = !gpiod_line_is_used(line);
		d.output = gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT;
		d.active_low = gpiod_line_active_state(line) ==
			       GPIOD_LINE_ACTIVE_STATE_LOW;
		rc = fn(&d, ctx);
		if (rc)
			break;
	}
	gpiod_line_iter_free(it);
	return rc;
}

int cap_gpio_list(cap_device_fn fn, void *ctx)
{
	struct gpiod_chip_iter *it = gpiod_chip_iter_new();
	struct gpiod_chip *chip;
	int rc = 0;

	if (!it)
		return 0; /* no /dev/gpiochip*: nothing to report */
	gpiod_foreach_chip(it, chip) {
		cap_device d = { .kind = CAP_DEVICE_GPIOCHIP };
		snprintf(d.path, sizeof(d.path), "/dev/%s", gpiod_chip_name(chip));
		snprintf(d.driver, sizeof(d.driver), "%s", gpiod_chip_name(chip));
		snprintf(d.name, sizeof(d.name), "%s", gpiod_chip_label(chip));
		d.n_lines = gpiod_chip_num_lines(chip);
		d.usable = 1;
		rc = fn(&d, ctx);
		if (!rc)
			rc = list_lines(chip, fn, ctx);
		if (rc) {
			gpiod_chip_iter_free(it);
			return rc;
		}
	}
	gpiod_chip_iter_free(it);
	return 0;
}
