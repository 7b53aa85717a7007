/* The viewer commands' shared pieces (cli_view.h). */
#include "station/cli_view.h"

#include <stdio.h>
#include <stdlib.h>

#include "station/station.h"

int st_have_display(void)
{
	const char *x = getenv("DISPLAY"), *w = getenv("WAYLAND_DISPLAY");

	return (x && *x) || (w && *w);
}

int st_parse_size(const char *cmd, const char *s, int min, int *w, int *h)
{
	const char *arg = s;
	char *end;
	long a, b;

	a = strtol(s, &end, 10);
	if (end == s || (*end != 'x' && *end != 'X'))
		goto err;
	s = end + 1;
	b = strtol(s, &end, 10);
	if (end == s || *end || a < min || b < min || a > 8192 || b > 8192)
		goto err;
	*w = (int)a;
	*h = (int)b;
	return 0;

err:
	fprintf(stderr, "%s: %s: --size %s: expected WxH, %d..8192 each\n",
		st_progname, cmd, arg, min);
	return ST_EXIT_USAGE;
}

struct png_ctx {
	const uint8_t *rgba;
	int w, h;
};

static int write_png(FILE *f, void *ctx)
{
	const struct png_ctx *c = ctx;

	return vw_png_write(f, c->rgba, c->w, c->h);
}

int st_snapshot_write(const char *cmd, int w, int h, st_snapshot_draw_fn draw,
		      const void *ctx, const char *out, unsigned flags)
{
	vw_offscreen *o = NULL;
	struct png_ctx pc;
	uint8_t *rgba;
	char err[512];
	int rc;

	rgba = malloc((size_t)w * h * 4);
	if (!rgba) {
		if (flags & ST_SNAPSHOT_SIZE)
			fprintf(stderr, "%s: %s: out of memory for a %dx%d "
					"image\n",
				st_progname, cmd, w, h);
		return ST_EXIT_FAIL;
	}
	rc = vw_offscreen_open(w, h, &o, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "%s: %s: cannot render offscreen: %s\n",
			st_progname, cmd, err);
		free(rgba);
		return ST_EXIT_DEVICE;
	}
	rc = draw(o, ctx, rgba);
	vw_offscreen_close(o);
	if (rc) {
		fprintf(stderr, "%s: %s: rendering failed: %s\n", st_progname,
			cmd, vw_strerror(rc));
		free(rgba);
		return ST_EXIT_DEVICE;
	}
	pc.rgba = rgba;
	pc.w = w;
	pc.h = h;
	rc = st_atomic_write(out, write_png, &pc, err, sizeof(err));
	free(rgba);
	if (rc) {
		fprintf(stderr, "%s: %s: %s\n", st_progname, cmd, err);
		return ST_EXIT_IO;
	}
	if (flags & ST_SNAPSHOT_SIZE)
		fprintf(stderr, "%s: %s: wrote %s (%dx%d)\n", st_progname, cmd,
			out, w, h);
	else
		fprintf(stderr, "%s: %s: wrote %s\n", st_progname, cmd, out);
	return ST_EXIT_OK;
}
