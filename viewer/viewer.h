/*
 * viewer: the surface display (thesis Appendix A.3), the boundary editor
 * (thesis 3.5.4) and the offscreen snapshot, over OpenGL 3.3 core.
 *
 * Depends on the surface types only (surf_point, surf_tri) and on
 * surf_boundary_check for the editor's save check. Three layers:
 *
 *  - pure C, no GL, no display: vw_scene (mesh, normals, colour scalars,
 *    asymmetry), vw_view (orientation, zoom, pan, options and the key
 *    actions), vw_editor (the boundary editor's state machine: picks in,
 *    state and messages out). Tests drive these without any display.
 *  - drawing: the same GL code renders into a GLFW window and into an
 *    offscreen framebuffer of an EGL context on Mesa's surfaceless platform
 *    (vw_offscreen: no window and no display needed).
 *  - GLFW: vw_window (display) and vw_editor_window (editor) only
 *    translate input into view and editor actions. The callbacks are public
 *    so tests inject events exactly as GLFW would deliver them.
 *
 * Units: mm (station frame: x right, y up, z toward the camera). Screen
 * coordinates are pixels with the origin top-left, y down (as GLFW's
 * cursor). RGBA images are 4 bytes a pixel, rows top to bottom.
 */
#ifndef VIEWER_VIEWER_H
#define VIEWER_VIEWER_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "surface/surface.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- errors */

/* Module codes lie in -10001..-10099; everything else is a negative errno. */
#define VW_ERRORS(X)                                                          \
	X(VW_E_EMPTY, -10001, "nothing to show (no points or no triangles)")   \
	X(VW_E_INDEX, -10002, "a triangle names a point that does not exist")  \
	X(VW_E_NONFINITE, -10003, "non-finite coordinate")                     \
	X(VW_E_NO_DISPLAY, -10004, "no display available")                     \
	X(VW_E_NO_GL, -10005, "no usable OpenGL 3.3 core context")            \
	X(VW_E_GL, -10006, "OpenGL error (shader or framebuffer)")            \
	X(VW_E_PNG, -10007, "PNG encoding failed")                             \
	X(VW_E_REFUSED, -10008, "selection refused")                           \
	X(VW_E_NOT_SIMPLE, -10009, "boundary is not a simple polygon")         \
	X(VW_E_CANCELLED, -10010, "closed without saving")                     \
	X(VW_E_NOTHING, -10011, "nothing to undo")

enum vw_error {
#define VW_ERROR_ENUM(name, value, text) name = value,
	VW_ERRORS(VW_ERROR_ENUM)
#undef VW_ERROR_ENUM
};

/* A static string for any value returned by this module (errno too). */
const char *vw_strerror(int err);

/* ----------------------------------------------------------------- scene */

enum vw_color_mode {
	VW_COLOR_DEPTH = 0,     /* z, blue (far) to red (near) */
	VW_COLOR_ASYMMETRY = 1, /* z minus the mirror's z, diverging map */
	VW_COLOR_N_MODES
};

typedef struct vw_scene vw_scene;

/*
 * A displayable mesh. Copies pts and tris (the caller keeps its arrays).
 * Computes the bounding box, smooth vertex normals (area-weighted face
 * normals), the depth and asymmetry scalars and their colour ranges.
 * Errors: VW_E_EMPTY (no point or no triangle), VW_E_INDEX (the first bad
 * triangle's position in *bad when bad != NULL), VW_E_NONFINITE, -ENOMEM.
 * Free with vw_scene_free.
 */
int vw_scene_new(const surf_point *pts, size_t n_pts, const surf_tri *tris,
		 size_t n_tris, size_t *bad, vw_scene **out);
void vw_scene_free(vw_scene *s); /* accepts NULL */

/* Bounding box of the points used by triangles: lo[3], hi[3] (mm). */
void vw_scene_bounds(const vw_scene *s, double lo[3], double hi[3]);

/* Sum of the triangles' areas projected on x-y (mm^2). */
double vw_scene_area_xy(const vw_scene *s);

/*
 * Left-right asymmetry (thesis future work; ISIS2's lateral asymmetry):
 * the back's vertical mid-line is x = the area-weighted centroid's x of the
 * triangles (in x-y); for each point, the mirror (2 xm - x, y) is located
 * in the triangulation and its depth interpolated linearly; asym = z - z'.
 * Points whose mirror falls outside the surface (or that no triangle uses)
 * get NAN. Writes n_pts values (borrowed; valid while s lives) and the
 * mid-line x.
 */
const double *vw_scene_asymmetry(const vw_scene *s, double *midline_x);

/*
 * The same computation on caller arrays: out[n_pts]. Returns 0, -ENOMEM,
 * VW_E_EMPTY or VW_E_INDEX. midline_x may be NULL.
 */
int vw_asymmetry_compute(const surf_point *pts, size_t n_pts,
			 const surf_tri *tris, size_t n_tris, double *out,
			 double *midline_x);

/* Colour range of a mode (mm): the colour bar's ends. */
void vw_scene_range(const vw_scene *s, enum vw_color_mode mode, double *lo,
		    double *hi);

/*
 * The colour map of a mode at t in [0,1] (clamped): rgb in [0,1].
 * Depth: dark blue, cyan, green, yellow, red (near = high z = red).
 * Asymmetry: blue (lower than the mirror), white (equal), red (higher).
 */
void vw_colormap(enum vw_color_mode mode, double t, float rgb[3]);

/* ------------------------------------------------------------------ view */

/* Rotation increments that `+` and `-` step through (degrees). */
#define VW_N_STEPS 8
extern const double vw_steps_deg[VW_N_STEPS];

typedef struct vw_view {
	double rot[9];     /* row-major orientation applied to the model */
	double zoom;       /* 1 = the model fits the drawing area */
	double pan[2];     /* pixels, x right, y up */
	int step;          /* index into vw_steps_deg */
	int edges;         /* draw triangle edges */
	int help;          /* show the help panel */
	int color_bar;     /* draw the colour bar and its labels */
	enum vw_color_mode color;
	double light[3];   /* light position, eye space, in units of the
			    * model's radius from its centre */
	double ambient, diffuse; /* lighting terms, 0..1 */
	int quit;          /* set by E, Q, Esc */
	/* mouse drag state (window only) */
	int drag;          /* 0 none, 1 orbit, 2 pan */
	double drag_x, drag_y;
} vw_view;

/* Defaults: identity, zoom 1, step 5 degrees, depth colour, light up-left
 * in front, ambient 0.25, diffuse 0.75, colour bar on, edges off. */
void vw_view_init(vw_view *v);

/* Rotate by deg about a screen axis (0 x, 1 y, 2 z), right-handed. */
void vw_view_rotate(vw_view *v, int axis, double deg);
/* Rotate by the current step; sign +1 or -1. */
void vw_view_rotate_step(vw_view *v, int axis, int sign);
/* `+` / `-`: the next larger / smaller increment (clamped). */
void vw_view_step_change(vw_view *v, int dir);
/* `R`: orientation, zoom and pan back to the start. */
void vw_view_reset(vw_view *v);
/* Apply --rotate X,Y,Z: first about x, then y, then z (degrees). */
void vw_view_set_euler(vw_view *v, double x_deg, double y_deg, double z_deg);
/* Mouse: orbit by a drag of (dx, dy) pixels, zoom by wheel clicks. */
void vw_view_orbit(vw_view *v, double dx, double dy);
void vw_view_zoom_by(vw_view *v, double clicks);

/* Colour bar width at the right of the image (pixels), 0 if none. */
int vw_view_bar_width(const vw_view *v, int w);

/*
 * Pixels per mm at zoom 1 for an image of w x h: the model's x-y bounding
 * box fills the drawing area (the image less the colour bar and a 4 %
 * margin) with its aspect kept. The model's bounding-box centre is drawn
 * at the centre of the drawing area plus pan.
 */
double vw_view_scale(const vw_scene *s, const vw_view *v, int w, int h);

/*
 * A window size for the data: the x-y bounding box aspect with the larger
 * side max_px, plus the colour bar.
 */
void vw_view_fit_size(const vw_scene *s, const vw_view *v, int max_px, int *w,
		      int *h);

/* The help text (lines separated by '\n'), static. */
const char *vw_view_help_text(void);

/* ---------------------------------------------------------------- editor */

enum vw_ed_mode {
	VW_ED_DELETE_POINT = 0,
	VW_ED_INSERT_POINT,
	VW_ED_DELETE_LINE,
	VW_ED_INSERT_LINE,
	VW_ED_ZOOM,
	VW_ED_ROTATE,
	VW_ED_N_MODES
};

typedef struct vw_editor vw_editor;

/*
 * An editor over pts (borrowed: must outlive the editor) with the boundary
 * `bound` (n_bound indices, a closed polygon, copied) and the points
 * already deleted (copied; may be NULL). Errors: VW_E_EMPTY (no point or
 * fewer than 3 boundary vertices), VW_E_INDEX (an index >= n_pts, a
 * boundary vertex twice, a deleted point on the boundary; *bad names the
 * offending index when bad != NULL), -ENOMEM.
 */
int vw_editor_new(const surf_point *pts, size_t n_pts, const uint32_t *bound,
		  size_t n_bound, const uint32_t *deleted, size_t n_deleted,
		  uint32_t *bad, vw_editor **out);
void vw_editor_free(vw_editor *ed); /* accepts NULL */

/* Mode changes always succeed; they drop a half-made Delete-Line pick. */
void vw_editor_set_mode(vw_editor *ed, enum vw_ed_mode mode);
enum vw_ed_mode vw_editor_mode(const vw_editor *ed);
const char *vw_editor_mode_name(enum vw_ed_mode mode);

/*
 * Select point idx in the current mode (what a click on it does). Returns
 * 0 if accepted, VW_E_REFUSED with the reason in vw_editor_message, or
 * VW_E_INDEX. Zoom and Rotation modes refuse point picks (see
 * vw_editor_click).
 */
int vw_editor_pick(vw_editor *ed, uint32_t idx);

/*
 * A click at screen (x, y) in an image of w x h: in Zoom mode the first
 * click sets the zoom centre and each later one doubles the scale; in the
 * point and line modes the nearest point (drawn, within 15 px; deleted
 * points count only in Insert-Point) is picked; Rotation mode refuses.
 */
int vw_editor_click(vw_editor *ed, double x, double y, int w, int h);

/* Undo the last accepted edit (a point or line change; up to 64 back) or
 * drop a pending first Delete-Line pick. The view (zoom, rotation) is not
 * part of the history. VW_E_NOTHING if there is nothing to undo. */
int vw_editor_undo(vw_editor *ed);

/* Rotation mode's actions (allowed in any mode): about screen axis 0/1/2
 * by sign * the step; reset puts rotation and zoom back. */
void vw_editor_rotate(vw_editor *ed, int axis, int sign);
void vw_editor_step_change(vw_editor *ed, int dir);
void vw_editor_reset_view(vw_editor *ed);
/* Wheel zoom about the image centre. */
void vw_editor_zoom_by(vw_editor *ed, double clicks);

/*
 * Checks the result: the boundary closed (no open gap), at least 3
 * vertices, a simple counter-clockwise polygon (surf_boundary_check), no
 * deleted point on it. 0 or VW_E_NOT_SIMPLE with the reason in the message.
 */
int vw_editor_check(vw_editor *ed);

/* The current boundary (borrowed until the next change). While a gap is
 * open it is the chain from the gap's end around to its start. */
const uint32_t *vw_editor_boundary(const vw_editor *ed, size_t *n);
/* Nonzero while a Delete-Line gap waits for Insert-Line to close it. */
int vw_editor_gap_open(const vw_editor *ed);
/* Segment i (boundary[i] to boundary[i+1], cyclic) was inserted. */
int vw_editor_segment_inserted(const vw_editor *ed, size_t i);
int vw_editor_point_deleted(const vw_editor *ed, uint32_t idx);
/* The deleted points in increasing order: writes up to cap, returns the
 * count. */
size_t vw_editor_deleted(const vw_editor *ed, uint32_t *out, size_t cap);
/* A pending first pick of Delete-Line, or UINT32_MAX. */
uint32_t vw_editor_pending(const vw_editor *ed);

/* What the current mode expects (static text). */
const char *vw_editor_help(const vw_editor *ed);
/* The last message: why a pick was refused, or what it did (borrowed). */
const char *vw_editor_message(const vw_editor *ed);

/* Screen position of point idx in an image of w x h (y down). */
void vw_editor_project(const vw_editor *ed, uint32_t idx, int w, int h,
		       double *x, double *y);

/* ------------------------------------------------------------ offscreen */

typedef struct vw_offscreen vw_offscreen;

/*
 * An offscreen renderer of w x h pixels: an EGL context (OpenGL 3.3 core
 * or later) on Mesa's surfaceless platform and a framebuffer object. Needs
 * no window and no display. Errors: VW_E_NO_GL (with the EGL step and its
 * error in err), VW_E_GL, -EINVAL, -ENOMEM. Free with vw_offscreen_close.
 */
int vw_offscreen_open(int w, int h, vw_offscreen **out, char *err,
		      size_t err_len);
void vw_offscreen_close(vw_offscreen *o); /* accepts NULL */

/* Render and read back into rgba (w*h*4 bytes, caller's). */
int vw_offscreen_draw_scene(vw_offscreen *o, const vw_scene *s,
			    const vw_view *v, uint8_t *rgba);
int vw_offscreen_draw_editor(vw_offscreen *o, const vw_editor *ed,
			     uint8_t *rgba);

/* PNG (8-bit RGB, alpha dropped) to a FILE * the caller opened ("wb";
 * open_memstream gives a memory buffer). 0, VW_E_PNG or -EIO. */
int vw_png_write(FILE *f, const uint8_t *rgba, int w, int h);

/* --------------------------------------------------------------- window */

struct GLFWwindow;
typedef struct vw_window vw_window;

/*
 * A GLFW window (OpenGL 3.3 core) showing s with view v (copied), w x h
 * (0, 0: sized to the data). s is borrowed and must outlive the window.
 * Errors: VW_E_NO_DISPLAY, VW_E_NO_GL, VW_E_GL, -ENOMEM; err says why.
 * One window at a time per process (GLFW is initialised and terminated
 * with it).
 */
int vw_window_open(const vw_scene *s, const vw_view *v, int w, int h,
		   const char *title, vw_window **out, char *err,
		   size_t err_len);
void vw_window_close(vw_window *win); /* accepts NULL */

/* Draw one frame and swap; the view lives in the window. */
int vw_window_draw(vw_window *win);
/* Render the current view into the back buffer (not swapped) and read it
 * into rgba (cap bytes; -ENOSPC if the framebuffer's w * h * 4 is more).
 * *w and *h get the framebuffer's size. */
int vw_window_read(vw_window *win, uint8_t *rgba, size_t cap, int *w,
		   int *h);
vw_view *vw_window_view(vw_window *win);
struct GLFWwindow *vw_window_glfw(vw_window *win);
int vw_window_should_close(const vw_window *win);
/* Process pending events without waiting. */
void vw_window_poll(vw_window *win);
/* Draw and wait for events until E, Q, Esc or the close button. */
int vw_window_run(vw_window *win);

/*
 * The display on arrays in one call (for `station model`'s last step):
 * builds the scene, opens a window sized to the data (view may be NULL for
 * the defaults), runs until the user exits. Errors as vw_scene_new and
 * vw_window_open; err says why.
 */
int vw_display(const surf_point *pts, size_t n_pts, const surf_tri *tris,
	       size_t n_tris, const vw_view *view, const char *title,
	       char *err, size_t err_len);

/*
 * The input callbacks, as installed on every window this module opens
 * (signatures of GLFW 3.3). Work for display and editor windows alike.
 */
void vw_glfw_key(struct GLFWwindow *w, int key, int scancode, int action,
		 int mods);
void vw_glfw_char(struct GLFWwindow *w, unsigned int codepoint);
void vw_glfw_mouse_button(struct GLFWwindow *w, int button, int action,
			  int mods);
void vw_glfw_cursor_pos(struct GLFWwindow *w, double x, double y);
void vw_glfw_scroll(struct GLFWwindow *w, double dx, double dy);

/*
 * The editor in a window. ed is borrowed. Keys: 1-6 choose the mode
 * (enum vw_ed_mode order), left click picks, x/y/z (Shift reverses) and the arrows
 * rotate, +/- change the step, R resets, U or Ctrl+Z undoes, E saves and
 * exits (refused while the boundary is not a simple polygon), Q or Esc
 * leaves without saving.
 */
typedef struct vw_editor_window vw_editor_window;
int vw_editor_window_open(vw_editor *ed, int w, int h, const char *title,
			  vw_editor_window **out, char *err, size_t err_len);
void vw_editor_window_close(vw_editor_window *ew); /* accepts NULL */
int vw_editor_window_draw(vw_editor_window *ew);
int vw_editor_window_read(vw_editor_window *ew, uint8_t *rgba, size_t cap,
			  int *w, int *h);
struct GLFWwindow *vw_editor_window_glfw(vw_editor_window *ew);
/* 1 once E saved (the check passed), -1 after Q/Esc/close, 0 running. */
int vw_editor_window_state(const vw_editor_window *ew);
void vw_editor_window_poll(vw_editor_window *ew);

/*
 * Runs the editor on arrays in a window until the user saves or quits
 * (for `station edit-boundary` and `station model --edit`). On save (0):
 * *out_bound (n_out_bound) and *out_deleted (n_out_deleted, increasing)
 * are malloc'd, the caller frees them. VW_E_CANCELLED if the user left
 * without saving; VW_E_NO_DISPLAY, VW_E_NO_GL and the vw_editor_new
 * errors otherwise, err says why.
 */
int vw_edit_boundary(const surf_point *pts, size_t n_pts,
		     const uint32_t *bound, size_t n_bound,
		     const uint32_t *deleted, size_t n_deleted,
		     const char *title, uint32_t **out_bound,
		     size_t *n_out_bound, uint32_t **out_deleted,
		     size_t *n_out_deleted, char *err, size_t err_len);

/* ---------------------------------------------------------- live preview */

/* A grey camera frame, borrowed for the call it is passed to. */
typedef struct vw_image {
	int width, height;
	int depth;       /* bits per sample in memory: 8 or 16 */
	int bit_depth;   /* significant bits (16-bit samples: 10, 12, 16) */
	size_t stride;   /* bytes from one row to the next */
	const void *data;
} vw_image;

/* What became of a detected dot, for its colour. */
enum vw_mark_state {
	VW_MARK_POINT = 0,  /* labelled, a point on the subject: green */
	VW_MARK_UNLABELLED, /* found, no label (yet): yellow */
	VW_MARK_REJECTED,   /* labelled but rejected (miss, conflict): red */
	VW_MARK_DETACHED,   /* not on the subject (wall, stray): grey-blue */
	VW_MARK_MARKER,     /* the projector's reference marker: magenta */
	VW_MARK_N_STATES
};

typedef struct vw_mark {
	float u, v; /* image pixels (centre of the top-left pixel = 0, 0) */
	int state;  /* enum vw_mark_state */
} vw_mark;

/* One preview frame: the image, the marks over it, a status line. */
typedef struct vw_preview_frame {
	vw_image image;
	const vw_mark *marks;
	size_t n_marks;
	const char *status; /* one line, drawn at the bottom */
} vw_preview_frame;

/* Offscreen: the frame scaled to the image (aspect kept), marks, status. */
int vw_offscreen_draw_preview(vw_offscreen *o, const vw_preview_frame *f,
			      uint8_t *rgba);

/*
 * A preview window (w x h; 0, 0 = 960 x 640). vw_preview_window_show draws
 * a frame and handles pending events without waiting; it returns 1 once
 * the user closed the window (Q, Esc, E or the close button), 0 otherwise,
 * or a negative error.
 */
typedef struct vw_preview_window vw_preview_window;
int vw_preview_window_open(int w, int h, const char *title,
			   vw_preview_window **out, char *err, size_t err_len);
void vw_preview_window_close(vw_preview_window *pw); /* accepts NULL */
int vw_preview_window_show(vw_preview_window *pw, const vw_preview_frame *f);
struct GLFWwindow *vw_preview_window_glfw(vw_preview_window *pw);

#ifdef __cplusplus
}
#endif

#endif /* VIEWER_VIEWER_H */
