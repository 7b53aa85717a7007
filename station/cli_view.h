/*
 * What the viewer commands (station view, preview, edit-boundary, and
 * model's --view) share: whether there is a display, the --size WxH
 * option and a snapshot rendered offscreen into a PNG.
 * Messages go to stderr as "PROG: CMD: ...", CMD being the command's name
 * the caller passes; results are enum st_exit values. station/ only.
 */
#ifndef STATION_CLI_VIEW_H
#define STATION_CLI_VIEW_H

#include <stdint.h>

#include "viewer/viewer.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * An X11 or Wayland display named in the environment (DISPLAY or
 * WAYLAND_DISPLAY set and not empty): 1, else 0.
 */
int st_have_display(void);

/*
 * The --size WxH option: W and H whole numbers in min..8192 with an x or X
 * between. Sets *w and *h and returns 0; otherwise says "--size S:
 * expected WxH, MIN..8192 each" and returns ST_EXIT_USAGE.
 */
int st_parse_size(const char *cmd, const char *s, int min, int *w, int *h);

/*
 * Draws into rgba (w*h*4 bytes) with an open offscreen renderer, as the
 * vw_offscreen_draw_* functions do: 0 or a VW_E_* code. ctx is the
 * caller's.
 */
typedef int (*st_snapshot_draw_fn)(vw_offscreen *o, const void *ctx,
				   uint8_t *rgba);

/* st_snapshot_write flags. */
enum {
	/* The messages name the image size: "wrote OUT (WxH)", and running
	 * out of memory for the image is reported (else it is silent). */
	ST_SNAPSHOT_SIZE = 1,
};

/*
 * Renders a w x h picture offscreen with draw and writes it to out as a
 * PNG, atomically (st_atomic_write); says "wrote OUT" on success. Returns
 * ST_EXIT_OK, ST_EXIT_FAIL (out of memory), ST_EXIT_DEVICE (no offscreen
 * OpenGL, or drawing failed) or ST_EXIT_IO (out not written).
 */
int st_snapshot_write(const char *cmd, int w, int h, st_snapshot_draw_fn draw,
		      const void *ctx, const char *out, unsigned flags);

#ifdef __cplusplus
}
#endif

#endif /* STATION_CLI_VIEW_H */
