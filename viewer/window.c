/*
 * GLFW windows for the display and the editor. This file only translates
 * input into vw_view and vw_editor actions; drawing is gfx.c's, the same as
 * offscreen.
 */
#include "viewer/internal.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum win_kind { WIN_DISPLAY = 1, WIN_EDITOR = 2, WIN_PREVIEW = 3 };

struct win_base {
	enum win_kind kind;
	GLFWwindow *glfw;
	vw_gfx *gfx;
	double cursor_x, cursor_y; /* last position the callback saw */
	int fb_w, fb_h;            /* size of the last frame drawn */
};

struct vw_window {
	struct win_base b;
	const vw_scene *scene;
	vw_view view;
};

struct vw_preview_window {
	struct win_base b;
	int closed;
};

struct vw_editor_window {
	struct win_base b;
	vw_editor *ed;
	int state; /* 1 saved, -1 left without saving */
};

static void glfw_message(char *err, size_t len, const char *what)
{
	const char *desc = NULL;
	int code = glfwGetError(&desc);

	snprintf(err, len, "%s: %s (GLFW error 0x%x)", what,
		 desc ? desc : "unknown reason", code);
}

static void install_callbacks(GLFWwindow *w)
{
	glfwSetKeyCallback(w, vw_glfw_key);
	glfwSetCharCallback(w, vw_glfw_char);
	glfwSetMouseButtonCallback(w, vw_glfw_mouse_button);
	glfwSetCursorPosCallback(w, vw_glfw_cursor_pos);
	glfwSetScrollCallback(w, vw_glfw_scroll);
}

/* glfwInit, a 3.3 core window, its context current, the gfx. */
static int base_open(struct win_base *b, enum win_kind kind, int w, int h,
		     const char *title, char *err, size_t err_len)
{
	int rc;

	b->kind = kind;
	if (!glfwInit()) {
		glfw_message(err, err_len, "cannot open a window (no display?)");
		return VW_E_NO_DISPLAY;
	}
	glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
	glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
	glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
	glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
	glfwWindowHint(GLFW_DEPTH_BITS, 24);
	glfwWindowHint(GLFW_SAMPLES, 0);
	b->glfw = glfwCreateWindow(w, h, title ? title : "station", NULL, NULL);
	if (!b->glfw) {
		glfw_message(err, err_len,
			     "cannot create an OpenGL 3.3 core window");
		glfwTerminate();
		return VW_E_NO_GL;
	}
	glfwMakeContextCurrent(b->glfw);
	glfwSwapInterval(1);
	glfwSetWindowUserPointer(b->glfw, b);
	rc = vw_gfx_new(&b->gfx);
	if (rc) {
		snprintf(err, err_len, "OpenGL %s: %s",
			 (const char *)glGetString(GL_VERSION), vw_strerror(rc));
		glfwDestroyWindow(b->glfw);
		glfwTerminate();
		b->glfw = NULL;
		return rc;
	}
	install_callbacks(b->glfw);
	return 0;
}

static void base_close(struct win_base *b)
{
	if (!b->glfw)
		return;
	glfwMakeContextCurrent(b->glfw);
	vw_gfx_free(b->gfx);
	glfwDestroyWindow(b->glfw);
	glfwTerminate();
	b->glfw = NULL;
}

/* Reads the back buffer the caller has just drawn (before any swap). */
static int base_read(struct win_base *b, uint8_t *rgba, size_t cap, int *w,
		     int *h)
{
	if (w)
		*w = b->fb_w;
	if (h)
		*h = b->fb_h;
	if ((size_t)b->fb_w * b->fb_h * 4 > cap)
		return -ENOSPC;
	glReadBuffer(GL_BACK);
	vw_gfx_read(b->fb_w, b->fb_h, rgba);
	if (w)
		*w = b->fb_w;
	if (h)
		*h = b->fb_h;
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

/* -------------------------------------------------------------- display */

int vw_window_open(const vw_scene *s, const vw_view *v, int w, int h,
		   const char *title, vw_window **out, char *err,
		   size_t err_len)
{
	vw_window *win = calloc(1, sizeof(*win));
	int rc;

	if (!win)
		return -ENOMEM;
	win->scene = s;
	if (v)
		win->view = *v;
	else
		vw_view_init(&win->view);
	if (w <= 0 || h <= 0) {
		int max_px = 800;

		/* At most 85 % of the screen's height (glfwInit may run twice;
		 * base_close terminates once). */
		if (glfwInit()) {
			GLFWmonitor *mon = glfwGetPrimaryMonitor();
			const GLFWvidmode *mode = mon ? glfwGetVideoMode(mon) : NULL;

			if (mode && mode->height > 0 && 0.85 * mode->height < max_px)
				max_px = (int)(0.85 * mode->height);
			if (max_px < 300)
				max_px = 300;
		}
		vw_view_fit_size(s, &win->view, max_px, &w, &h);
	}
	rc = base_open(&win->b, WIN_DISPLAY, w, h, title, err, err_len);
	if (rc) {
		free(win);
		return rc;
	}
	*out = win;
	return 0;
}

void vw_window_close(vw_window *win)
{
	if (!win)
		return;
	base_close(&win->b);
	free(win);
}

/* Renders the view into the back buffer; 1 if there is nothing to draw. */
static int display_render(vw_window *win)
{
	glfwMakeContextCurrent(win->b.glfw);
	glfwGetFramebufferSize(win->b.glfw, &win->b.fb_w, &win->b.fb_h);
	if (win->b.fb_w <= 0 || win->b.fb_h <= 0)
		return 1; /* iconified */
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	return vw_gfx_draw_scene(win->b.gfx, win->scene, &win->view,
				 win->b.fb_w, win->b.fb_h);
}

int vw_window_draw(vw_window *win)
{
	int rc = display_render(win);

	if (rc == 1)
		return 0;
	glfwSwapBuffers(win->b.glfw);
	return rc;
}

int vw_window_read(vw_window *win, uint8_t *rgba, size_t cap, int *w,
		   int *h)
{
	int rc = display_render(win);

	if (rc == 1)
		return -EAGAIN;
	if (rc)
		return rc;
	return base_read(&win->b, rgba, cap, w, h);
}

vw_view *vw_window_view(vw_window *win)
{
	return &win->view;
}

struct GLFWwindow *vw_window_glfw(vw_window *win)
{
	return win->b.glfw;
}

int vw_window_should_close(const vw_window *win)
{
	return win->view.quit || glfwWindowShouldClose(win->b.glfw);
}

void vw_window_poll(vw_window *win)
{
	(void)win;
	glfwPollEvents();
}

int vw_window_run(vw_window *win)
{
	int rc = 0;

	while (!vw_window_should_close(win)) {
		rc = vw_window_draw(win);
		if (rc)
			break;
		glfwWaitEvents();
	}
	return rc;
}

static void display_key(vw_window *win, int key, int mods)
{
	vw_view *v = &win->view;
	int z = mods & (GLFW_MOD_SHIFT | GLFW_MOD_ALT);

	switch (key) {
	case GLFW_KEY_LEFT:
		vw_view_rotate_step(v, z ? 2 : 1, z ? 1 : -1);
		break;
	case GLFW_KEY_RIGHT:
		vw_view_rotate_step(v, z ? 2 : 1, z ? -1 : 1);
		break;
	case GLFW_KEY_UP:
		vw_view_rotate_step(v, 0, -1);
		break;
	case GLFW_KEY_DOWN:
		vw_view_rotate_step(v, 0, 1);
		break;
	case GLFW_KEY_R:
		vw_view_reset(v);
		break;
	case GLFW_KEY_PERIOD:
		v->edges = !v->edges;
		break;
	case GLFW_KEY_C:
		v->color = (v->color + 1) % VW_COLOR_N_MODES;
		break;
	case GLFW_KEY_B:
		v->color_bar = !v->color_bar;
		break;
	case GLFW_KEY_H:
	case GLFW_KEY_F1:
		v->help = !v->help;
		break;
	case GLFW_KEY_E:
	case GLFW_KEY_Q:
	case GLFW_KEY_ESCAPE:
		v->quit = 1;
		glfwSetWindowShouldClose(win->b.glfw, GLFW_TRUE);
		break;
	default:
		break;
	}
}

/* --------------------------------------------------------------- editor */

int vw_editor_window_open(vw_editor *ed, int w, int h, const char *title,
			  vw_editor_window **out, char *err, size_t err_len)
{
	vw_editor_window *ew = calloc(1, sizeof(*ew));
	int rc;

	if (!ew)
		return -ENOMEM;
	ew->ed = ed;
	if (w <= 0 || h <= 0) {
		w = 900;
		h = 800;
	}
	rc = base_open(&ew->b, WIN_EDITOR, w, h, title, err, err_len);
	if (rc) {
		free(ew);
		return rc;
	}
	*out = ew;
	return 0;
}

void vw_editor_window_close(vw_editor_window *ew)
{
	if (!ew)
		return;
	base_close(&ew->b);
	free(ew);
}

static int editor_render(vw_editor_window *ew)
{
	glfwMakeContextCurrent(ew->b.glfw);
	glfwGetFramebufferSize(ew->b.glfw, &ew->b.fb_w, &ew->b.fb_h);
	if (ew->b.fb_w <= 0 || ew->b.fb_h <= 0)
		return 1;
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	return vw_gfx_draw_editor(ew->b.gfx, ew->ed, ew->b.fb_w, ew->b.fb_h);
}

int vw_editor_window_draw(vw_editor_window *ew)
{
	int rc = editor_render(ew);

	if (rc == 1)
		return 0;
	glfwSwapBuffers(ew->b.glfw);
	return rc;
}

int vw_editor_window_read(vw_editor_window *ew, uint8_t *rgba, size_t cap,
			  int *w, int *h)
{
	int rc = editor_render(ew);

	if (rc == 1)
		return -EAGAIN;
	if (rc)
		return rc;
	return base_read(&ew->b, rgba, cap, w, h);
}

struct GLFWwindow *vw_editor_window_glfw(vw_editor_window *ew)
{
	return ew->b.glfw;
}

int vw_editor_window_state(const vw_editor_window *ew)
{
	if (!ew->state && glfwWindowShouldClose(ew->b.glfw))
		return -1;
	return ew->state;
}

void vw_editor_window_poll(vw_editor_window *ew)
{
	(void)ew;
	glfwPollEvents();
}

static void editor_key(vw_editor_window *ew, int key, int mods)
{
	vw_editor *ed = ew->ed;
	int rev = mods & (GLFW_MOD_SHIFT | GLFW_MOD_ALT);

	if (key >= GLFW_KEY_1 && key < GLFW_KEY_1 + VW_ED_N_MODES) {
		vw_editor_set_mode(ed, (enum vw_ed_mode)(key - GLFW_KEY_1));
		return;
	}
	switch (key) {
	case GLFW_KEY_X:
		vw_editor_rotate(ed, 0, rev ? -1 : 1);
		break;
	case GLFW_KEY_Y:
		vw_editor_rotate(ed, 1, rev ? -1 : 1);
		break;
	case GLFW_KEY_Z:
		if (mods & GLFW_MOD_CONTROL)
			vw_editor_undo(ed);
		else
			vw_editor_rotate(ed, 2, rev ? -1 : 1);
		break;
	case GLFW_KEY_LEFT:
		vw_editor_rotate(ed, rev ? 2 : 1, rev ? 1 : -1);
		break;
	case GLFW_KEY_RIGHT:
		vw_editor_rotate(ed, rev ? 2 : 1, rev ? -1 : 1);
		break;
	case GLFW_KEY_UP:
		vw_editor_rotate(ed, 0, -1);
		break;
	case GLFW_KEY_DOWN:
		vw_editor_rotate(ed, 0, 1);
		break;
	case GLFW_KEY_R:
		vw_editor_reset_view(ed);
		break;
	case GLFW_KEY_U:
		vw_editor_undo(ed);
		break;
	case GLFW_KEY_E:
		if (vw_editor_check(ed) == 0) {
			ew->state = 1;
			glfwSetWindowShouldClose(ew->b.glfw, GLFW_TRUE);
		}
		break;
	case GLFW_KEY_Q:
	case GLFW_KEY_ESCAPE:
		ew->state = -1;
		glfwSetWindowShouldClose(ew->b.glfw, GLFW_TRUE);
		break;
	default:
		break;
	}
}

/* ------------------------------------------------------------ callbacks */

void vw_glfw_key(struct GLFWwindow *w, int key, int scancode, int action,
		 int mods)
{
	struct win_base *b = glfwGetWindowUserPointer(w);

	(void)scancode;
	if (!b || (action != GLFW_PRESS && action != GLFW_REPEAT))
		return;
	if (b->kind == WIN_DISPLAY) {
		display_key((vw_window *)b, key, mods);
	} else if (b->kind == WIN_EDITOR) {
		editor_key((vw_editor_window *)b, key, mods);
	} else if (key == GLFW_KEY_Q || key == GLFW_KEY_E ||
		   key == GLFW_KEY_ESCAPE) {
		((vw_preview_window *)b)->closed = 1;
		glfwSetWindowShouldClose(w, GLFW_TRUE);
	}
}

void vw_glfw_char(struct GLFWwindow *w, unsigned int codepoint)
{
	struct win_base *b = glfwGetWindowUserPointer(w);
	int dir = codepoint == '+' || codepoint == '=' ? 1
		  : codepoint == '-' || codepoint == '_' ? -1
							 : 0;

	if (!b || !dir || b->kind == WIN_PREVIEW)
		return;
	if (b->kind == WIN_DISPLAY)
		vw_view_step_change(&((vw_window *)b)->view, dir);
	else
		vw_editor_step_change(((vw_editor_window *)b)->ed, dir);
}

void vw_glfw_mouse_button(struct GLFWwindow *w, int button, int action,
			  int mods)
{
	struct win_base *b = glfwGetWindowUserPointer(w);

	(void)mods;
	if (!b || b->kind == WIN_PREVIEW)
		return;
	if (b->kind == WIN_DISPLAY) {
		vw_view *v = &((vw_window *)b)->view;

		if (action == GLFW_RELEASE) {
			v->drag = 0;
			return;
		}
		v->drag = button == GLFW_MOUSE_BUTTON_LEFT ? 1 : 2;
		v->drag_x = b->cursor_x;
		v->drag_y = b->cursor_y;
		return;
	}
	if (action == GLFW_PRESS && button == GLFW_MOUSE_BUTTON_LEFT) {
		vw_editor_window *ew = (vw_editor_window *)b;
		int ww, wh, fw, fh;

		glfwGetWindowSize(w, &ww, &wh);
		glfwGetFramebufferSize(w, &fw, &fh);
		if (ww <= 0 || wh <= 0)
			return;
		/* Clicks are in window units; drawing is in pixels. */
		vw_editor_click(ew->ed, b->cursor_x * fw / ww,
				b->cursor_y * fh / wh, fw, fh);
	}
}

void vw_glfw_cursor_pos(struct GLFWwindow *w, double x, double y)
{
	struct win_base *b = glfwGetWindowUserPointer(w);

	if (!b)
		return;
	b->cursor_x = x;
	b->cursor_y = y;
	if (b->kind == WIN_DISPLAY) {
		vw_view *v = &((vw_window *)b)->view;
		double dx = x - v->drag_x, dy = y - v->drag_y;

		if (v->drag == 1)
			vw_view_orbit(v, dx, dy);
		else if (v->drag == 2) {
			v->pan[0] += dx;
			v->pan[1] -= dy;
		}
		v->drag_x = x;
		v->drag_y = y;
	}
}

void vw_glfw_scroll(struct GLFWwindow *w, double dx, double dy)
{
	struct win_base *b = glfwGetWindowUserPointer(w);

	(void)dx;
	if (!b || b->kind == WIN_PREVIEW)
		return;
	if (b->kind == WIN_DISPLAY)
		vw_view_zoom_by(&((vw_window *)b)->view, dy);
	else
		vw_editor_zoom_by(((vw_editor_window *)b)->ed, dy);
}

int vw_display(const surf_point *pts, size_t n_pts, const surf_tri *tris,
	       size_t n_tris, const vw_view *view, const char *title,
	       char *err, size_t err_len)
{
	vw_scene *s = NULL;
	vw_window *win = NULL;
	size_t bad = 0;
	int rc;

	rc = vw_scene_new(pts, n_pts, tris, n_tris, &bad, &s);
	if (rc) {
		if (rc == VW_E_INDEX)
			snprintf(err, err_len, "triangle %zu: %s", bad,
				 vw_strerror(rc));
		else if (rc == VW_E_NONFINITE)
			snprintf(err, err_len, "point %zu: %s", bad,
				 vw_strerror(rc));
		else
			snprintf(err, err_len, "%s", vw_strerror(rc));
		return rc;
	}
	rc = vw_window_open(s, view, 0, 0, title, &win, err, err_len);
	if (rc)
		goto err_scene;
	rc = vw_window_run(win);
	if (rc)
		snprintf(err, err_len, "drawing: %s", vw_strerror(rc));
	vw_window_close(win);
err_scene:
	vw_scene_free(s);
	return rc;
}

/* -------------------------------------------------------------- preview */

int vw_preview_window_open(int w, int h, const char *title,
			   vw_preview_window **out, char *err, size_t err_len)
{
	vw_preview_window *pw = calloc(1, sizeof(*pw));
	int rc;

	if (!pw)
		return -ENOMEM;
	if (w <= 0 || h <= 0) {
		w = 960;
		h = 640;
	}
	rc = base_open(&pw->b, WIN_PREVIEW, w, h, title, err, err_len);
	if (rc) {
		free(pw);
		return rc;
	}
	*out = pw;
	return 0;
}

void vw_preview_window_close(vw_preview_window *pw)
{
	if (!pw)
		return;
	base_close(&pw->b);
	free(pw);
}

int vw_preview_window_show(vw_preview_window *pw, const vw_preview_frame *f)
{
	int rc;

	glfwPollEvents();
	if (pw->closed || glfwWindowShouldClose(pw->b.glfw))
		return 1;
	glfwMakeContextCurrent(pw->b.glfw);
	glfwGetFramebufferSize(pw->b.glfw, &pw->b.fb_w, &pw->b.fb_h);
	if (pw->b.fb_w <= 0 || pw->b.fb_h <= 0)
		return 0;
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	rc = vw_gfx_draw_preview(pw->b.gfx, f, pw->b.fb_w, pw->b.fb_h);
	glfwSwapBuffers(pw->b.glfw);
	return rc;
}

struct GLFWwindow *vw_preview_window_glfw(vw_preview_window *pw)
{
	return pw->b.glfw;
}

/* ------------------------------------------------- the editor on arrays */

int vw_edit_boundary(const surf_point *pts, size_t n_pts,
		     const uint32_t *bound, size_t n_bound,
		     const uint32_t *deleted, size_t n_deleted,
		     const char *title, uint32_t **out_bound,
		     size_t *n_out_bound, uint32_t **out_deleted,
		     size_t *n_out_deleted, char *err, size_t err_len)
{
	vw_editor *ed = NULL;
	vw_editor_window *ew = NULL;
	const uint32_t *b;
	uint32_t bad = 0, *ob = NULL, *od = NULL;
	size_t nb, nd;
	int rc, state;

	rc = vw_editor_new(pts, n_pts, bound, n_bound, deleted, n_deleted, &bad,
			   &ed);
	if (rc) {
		if (rc == VW_E_INDEX || rc == VW_E_NONFINITE)
			snprintf(err, err_len, "%s (index %u)", vw_strerror(rc),
				 bad);
		else
			snprintf(err, err_len, "%s", vw_strerror(rc));
		return rc;
	}
	rc = vw_editor_window_open(ed, 0, 0, title, &ew, err, err_len);
	if (rc)
		goto err_editor;
	while (!(state = vw_editor_window_state(ew))) {
		rc = vw_editor_window_draw(ew);
		if (rc) {
			snprintf(err, err_len, "drawing the editor: %s",
				 vw_strerror(rc));
			goto err_window;
		}
		glfwWaitEvents();
	}
	if (state < 0) {
		snprintf(err, err_len, "editor closed without saving");
		rc = VW_E_CANCELLED;
		goto err_window;
	}
	b = vw_editor_boundary(ed, &nb);
	nd = vw_editor_deleted(ed, NULL, 0);
	ob = malloc(nb * sizeof(*ob));
	od = malloc((nd ? nd : 1) * sizeof(*od));
	if (!ob || !od) {
		free(ob);
		free(od);
		rc = -ENOMEM;
		snprintf(err, err_len, "out of memory");
		goto err_window;
	}
	memcpy(ob, b, nb * sizeof(*ob));
	vw_editor_deleted(ed, od, nd);
	*out_bound = ob;
	*n_out_bound = nb;
	*out_deleted = od;
	*n_out_deleted = nd;
	rc = 0;

err_window:
	vw_editor_window_close(ew);
err_editor:
	vw_editor_free(ed);
	return rc;
}
