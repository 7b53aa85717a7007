/* viewer: private helpers shared inside the module only. */
#ifndef VIEWER_INTERNAL_H
#define VIEWER_INTERNAL_H

#include "viewer/viewer.h"

#include <stddef.h>
#include <stdint.h>

struct vw_scene {
	size_t n_pts, n_tris;
	surf_point *pts;
	surf_tri *tris;
	float *normals;      /* 3 per point, unit (0 for unused points) */
	double *asym;        /* per point, NAN without a mirror */
	double lo[3], hi[3]; /* bounds of the used points */
	double centre[3];    /* bounding-box centre */
	double radius;       /* bounding sphere about centre */
	double midline_x;
	double area_xy;
	double range[VW_COLOR_N_MODES][2];
};

/* ---- editor internals the drawing code reads */
enum { VW_ED_PICK_PX = 15 };

struct vw_ed_state {
	uint32_t *bound;    /* n_bound vertices (capacity n_pts) */
	uint8_t *inserted;  /* per boundary position: segment i was inserted */
	size_t n_bound;
	uint8_t *deleted;   /* per point */
	int gap;            /* a Delete-Line gap is open (last -> first) */
};

enum { VW_ED_UNDO_MAX = 64 };

struct vw_editor {
	const surf_point *pts;
	size_t n_pts;
	double centre[3];
	double half[2];     /* half the x-y box (mm), at least 1 */
	struct vw_ed_state st;
	struct vw_ed_state undo[VW_ED_UNDO_MAX]; /* ring of snapshots */
	size_t n_undo, undo_head;
	enum vw_ed_mode mode;
	uint32_t pending;   /* Delete-Line first pick, UINT32_MAX if none */
	int step;           /* index into vw_steps_deg */
	double rot[9];
	double zoom;
	double zc[2];       /* zoom centre, eye-plane mm from the centre */
	int zoom_set;
	char msg[256];
};

/* Editor layout: a menu bar at the top, help and message lines below. */
enum { VW_ED_TOP = 30, VW_ED_BOTTOM = 52 };

/* ---- small matrix helpers (row-major 3x3) */
void vw_mat3_identity(double m[9]);
void vw_mat3_mul(const double a[9], const double b[9], double out[9]);
void vw_mat3_axis(int axis, double deg, double out[9]);
void vw_mat3_orthonormalise(double m[9]);

/* ---- the bitmap font (ours): 5x7 cells */
enum { VW_FONT_W = 5, VW_FONT_H = 7 };
/* Decodes glyph c into rows[7] (bit 4 = leftmost column); unknown -> '?'. */
void vw_font_glyph(int c, uint8_t rows[VW_FONT_H]);

/* ---- GL drawing shared by window and offscreen */
typedef struct vw_gfx vw_gfx;
int vw_gfx_new(vw_gfx **out); /* needs a current GL 3.3 core context */
void vw_gfx_free(vw_gfx *g);
/* Drop the uploaded scene so the next draw uploads again. */
void vw_gfx_forget(vw_gfx *g);
/* Draw into the bound framebuffer (w x h). */
int vw_gfx_draw_scene(vw_gfx *g, const vw_scene *s, const vw_view *v, int w,
		      int h);
int vw_gfx_draw_editor(vw_gfx *g, const vw_editor *ed, int w, int h);
int vw_gfx_draw_preview(vw_gfx *g, const vw_preview_frame *f, int w, int h);
/* glReadPixels of the bound framebuffer, flipped to top-down rows. */
void vw_gfx_read(int w, int h, uint8_t *rgba);

/* Background colour of every image (8-bit). */
#define VW_BG_R 38
#define VW_BG_G 41
#define VW_BG_B 48

#endif /* VIEWER_INTERNAL_H */
