/*
 * Offscreen rendering without a window or a display: EGL on Mesa's
 * surfaceless platform (EGL_MESA_platform_surfaceless through
 * eglGetPlatformDisplayEXT), an OpenGL 3.3+ core context with no surface,
 * and a framebuffer object with colour and depth renderbuffers.
 */
#include "viewer/internal.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct vw_offscreen {
	int w, h;
	EGLDisplay dpy;
	EGLContext ctx;
	GLuint fbo, rb_color, rb_depth;
	vw_gfx *gfx;
};

static int has_ext(const char *list, const char *name)
{
	size_t n = strlen(name);
	const char *p = list;

	while (p && (p = strstr(p, name))) {
		if ((p == list || p[-1] == ' ') && (p[n] == ' ' || !p[n]))
			return 1;
		p += n;
	}
	return 0;
}

static int egl_fail(char *err, size_t len, const char *step)
{
	snprintf(err, len, "EGL (Mesa surfaceless): %s failed (0x%04x)", step,
		 (unsigned)eglGetError());
	return VW_E_NO_GL;
}

int vw_offscreen_open(int w, int h, vw_offscreen **out, char *err,
		      size_t err_len)
{
	static const EGLint cfg_attr[] = {
		EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
		EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
		EGL_NONE
	};
	static const EGLint ctx_attr[] = {
		EGL_CONTEXT_MAJOR_VERSION, 3,
		EGL_CONTEXT_MINOR_VERSION, 3,
		EGL_CONTEXT_OPENGL_PROFILE_MASK,
		EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
		EGL_NONE
	};
	vw_offscreen *o;
	const char *ext;
	EGLConfig cfg = NULL;
	EGLint major, minor, n_cfg = 0;
	int rc;

	if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
		snprintf(err, err_len, "image size %dx%d out of 1..16384", w, h);
		return -EINVAL;
	}
	ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
	if (!ext || !has_ext(ext, "EGL_EXT_platform_base") ||
	    !has_ext(ext, "EGL_MESA_platform_surfaceless")) {
		snprintf(err, err_len,
			 "EGL: no EGL_MESA_platform_surfaceless (is Mesa's "
			 "libegl-mesa0 installed?)");
		return VW_E_NO_GL;
	}
	o = calloc(1, sizeof(*o));
	if (!o)
		return -ENOMEM;
	o->w = w;
	o->h = h;
	o->dpy = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA,
					  EGL_DEFAULT_DISPLAY, NULL);
	if (o->dpy == EGL_NO_DISPLAY) {
		rc = egl_fail(err, err_len, "eglGetPlatformDisplayEXT");
		goto err_free;
	}
	if (!eglInitialize(o->dpy, &major, &minor)) {
		rc = egl_fail(err, err_len, "eglInitialize");
		o->dpy = EGL_NO_DISPLAY;
		goto err_free;
	}
	if (!eglBindAPI(EGL_OPENGL_API)) {
		rc = egl_fail(err, err_len, "eglBindAPI(OpenGL)");
		goto err_terminate;
	}
	/* A config is optional with EGL_KHR_no_config_context. */
	if (!eglChooseConfig(o->dpy, cfg_attr, &cfg, 1, &n_cfg) || !n_cfg)
		cfg = NULL;
	if (!cfg && !epoxy_has_egl_extension(o->dpy, "EGL_KHR_no_config_context")) {
		rc = egl_fail(err, err_len, "eglChooseConfig");
		goto err_terminate;
	}
	o->ctx = eglCreateContext(o->dpy, cfg ? cfg : EGL_NO_CONFIG_KHR,
				  EGL_NO_CONTEXT, ctx_attr);
	if (o->ctx == EGL_NO_CONTEXT) {
		rc = egl_fail(err, err_len, "eglCreateContext(OpenGL 3.3 core)");
		goto err_terminate;
	}
	if (!eglMakeCurrent(o->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, o->ctx)) {
		rc = egl_fail(err, err_len, "eglMakeCurrent(no surface)");
		goto err_context;
	}
	glGenFramebuffers(1, &o->fbo);
	glGenRenderbuffers(1, &o->rb_color);
	glGenRenderbuffers(1, &o->rb_depth);
	glBindRenderbuffer(GL_RENDERBUFFER, o->rb_color);
	glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
	glBindRenderbuffer(GL_RENDERBUFFER, o->rb_depth);
	glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
	glBindFramebuffer(GL_FRAMEBUFFER, o->fbo);
	glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
				  GL_RENDERBUFFER, o->rb_color);
	glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT,
				  GL_RENDERBUFFER, o->rb_depth);
	if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
		snprintf(err, err_len, "OpenGL: framebuffer %dx%d incomplete", w,
			 h);
		rc = VW_E_GL;
		goto err_fbo;
	}
	rc = vw_gfx_new(&o->gfx);
	if (rc) {
		snprintf(err, err_len, "OpenGL %s (%s): %s",
			 (const char *)glGetString(GL_VERSION),
			 (const char *)glGetString(GL_RENDERER), vw_strerror(rc));
		goto err_fbo;
	}
	*out = o;
	return 0;

err_fbo:
	glDeleteFramebuffers(1, &o->fbo);
	glDeleteRenderbuffers(1, &o->rb_color);
	glDeleteRenderbuffers(1, &o->rb_depth);
	eglMakeCurrent(o->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
err_context:
	eglDestroyContext(o->dpy, o->ctx);
err_terminate:
	eglTerminate(o->dpy);
err_free:
	free(o);
	return rc;
}

void vw_offscreen_close(vw_offscreen *o)
{
	if (!o)
		return;
	eglMakeCurrent(o->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, o->ctx);
	vw_gfx_free(o->gfx);
	glDeleteFramebuffers(1, &o->fbo);
	glDeleteRenderbuffers(1, &o->rb_color);
	glDeleteRenderbuffers(1, &o->rb_depth);
	eglMakeCurrent(o->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
	eglDestroyContext(o->dpy, o->ctx);
	eglTerminate(o->dpy);
	eglReleaseThread();
	free(o);
}

static int make_current(vw_offscreen *o)
{
	if (!eglMakeCurrent(o->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, o->ctx))
		return VW_E_NO_GL;
	glBindFramebuffer(GL_FRAMEBUFFER, o->fbo);
	return 0;
}

int vw_offscreen_draw_scene(vw_offscreen *o, const vw_scene *s,
			    const vw_view *v, uint8_t *rgba)
{
	int rc = make_current(o);

	if (rc)
		return rc;
	/* A scene may be new at a freed one's address: always upload. */
	vw_gfx_forget(o->gfx);
	rc = vw_gfx_draw_scene(o->gfx, s, v, o->w, o->h);
	if (rc)
		return rc;
	glFinish();
	vw_gfx_read(o->w, o->h, rgba);
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

int vw_offscreen_draw_editor(vw_offscreen *o, const vw_editor *ed,
			     uint8_t *rgba)
{
	int rc = make_current(o);

	if (rc)
		return rc;
	rc = vw_gfx_draw_editor(o->gfx, ed, o->w, o->h);
	if (rc)
		return rc;
	glFinish();
	vw_gfx_read(o->w, o->h, rgba);
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

int vw_offscreen_draw_preview(vw_offscreen *o, const vw_preview_frame *f,
			      uint8_t *rgba)
{
	int rc = make_current(o);

	if (rc)
		return rc;
	rc = vw_gfx_draw_preview(o->gfx, f, o->w, o->h);
	if (rc)
		return rc;
	glFinish();
	vw_gfx_read(o->w, o->h, rgba);
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}
