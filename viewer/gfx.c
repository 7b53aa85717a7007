/*
 * The OpenGL 3.3 core drawing shared by the window and the offscreen
 * renderer: the shaded mesh (positional light, ambient + diffuse, smooth
 * normals, back faces in their own colour), triangle edges, and a 2-D
 * overlay (colour bar, text in our bitmap font, help panel, the editor).
 */
#include "viewer/internal.h"

#include <epoxy/gl.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct ovl_vertex {
	float x, y, r, g, b, a;
};

struct vw_gfx {
	GLuint mesh_prog, ovl_prog;
	GLuint mesh_vao, mesh_vbo[3], mesh_ibo;
	GLuint ovl_vao, ovl_vbo;
	const vw_scene *scene; /* uploaded scene (identity only) */
	size_t scene_tris;
	int scene_color;       /* colour mode of the uploaded colours */
	GLint u_rot, u_scale, u_offset, u_zscale, u_light, u_ambient,
		u_diffuse, u_back, u_edges, u_edge_col;
	GLint u_size;
	GLuint tex_prog, tex_vao, tex_vbo, tex;
	GLint u_tex_size, u_tex_gain, u_tex;
	struct ovl_vertex *ovl;
	size_t n_ovl, cap_ovl;
	int ovl_oom;
};

static const char *mesh_vs =
	"#version 330 core\n"
	"layout(location = 0) in vec3 a_pos;\n"
	"layout(location = 1) in vec3 a_nrm;\n"
	"layout(location = 2) in vec3 a_col;\n"
	"uniform mat3 u_rot;\n"
	"uniform vec2 u_scale;\n"
	"uniform vec2 u_offset;\n"
	"uniform float u_zscale;\n"
	"out vec3 v_eye;\n"
	"out vec3 v_nrm;\n"
	"out vec3 v_col;\n"
	"void main() {\n"
	"  vec3 e = u_rot * a_pos;\n"
	"  v_eye = e;\n"
	"  v_nrm = u_rot * a_nrm;\n"
	"  v_col = a_col;\n"
	"  gl_Position = vec4(e.xy * u_scale + u_offset, -e.z * u_zscale, 1.0);\n"
	"}\n";

static const char *mesh_fs =
	"#version 330 core\n"
	"in vec3 v_eye;\n"
	"in vec3 v_nrm;\n"
	"in vec3 v_col;\n"
	"uniform vec3 u_light;\n"
	"uniform float u_ambient;\n"
	"uniform float u_diffuse;\n"
	"uniform vec3 u_back;\n"
	"uniform int u_edges;\n"
	"uniform vec3 u_edge_col;\n"
	"out vec4 o_col;\n"
	"void main() {\n"
	"  if (u_edges != 0) { o_col = vec4(u_edge_col, 1.0); return; }\n"
	"  vec3 n = normalize(v_nrm);\n"
	"  vec3 base = v_col;\n"
	"  if (!gl_FrontFacing) { n = -n; base = u_back; }\n"
	"  vec3 l = normalize(u_light - v_eye);\n"
	"  float d = max(dot(n, l), 0.0);\n"
	"  o_col = vec4(base * (u_ambient + u_diffuse * d), 1.0);\n"
	"}\n";

static const char *ovl_vs =
	"#version 330 core\n"
	"layout(location = 0) in vec2 a_px;\n"
	"layout(location = 1) in vec4 a_col;\n"
	"uniform vec2 u_size;\n"
	"out vec4 v_col;\n"
	"void main() {\n"
	"  v_col = a_col;\n"
	"  gl_Position = vec4(a_px.x / u_size.x * 2.0 - 1.0,\n"
	"                     1.0 - a_px.y / u_size.y * 2.0, 0.0, 1.0);\n"
	"}\n";

static const char *ovl_fs =
	"#version 330 core\n"
	"in vec4 v_col;\n"
	"out vec4 o_col;\n"
	"void main() { o_col = v_col; }\n";

static const char *tex_vs =
	"#version 330 core\n"
	"layout(location = 0) in vec2 a_px;\n"
	"layout(location = 1) in vec2 a_uv;\n"
	"uniform vec2 u_size;\n"
	"out vec2 v_uv;\n"
	"void main() {\n"
	"  v_uv = a_uv;\n"
	"  gl_Position = vec4(a_px.x / u_size.x * 2.0 - 1.0,\n"
	"                     1.0 - a_px.y / u_size.y * 2.0, 0.0, 1.0);\n"
	"}\n";

static const char *tex_fs =
	"#version 330 core\n"
	"in vec2 v_uv;\n"
	"uniform sampler2D u_tex;\n"
	"uniform float u_gain;\n"
	"out vec4 o_col;\n"
	"void main() {\n"
	"  float g = clamp(texture(u_tex, v_uv).r * u_gain, 0.0, 1.0);\n"
	"  o_col = vec4(g, g, g, 1.0);\n"
	"}\n";

static GLuint compile(GLenum type, const char *src)
{
	GLuint s = glCreateShader(type);
	GLint ok = 0;

	glShaderSource(s, 1, &src, NULL);
	glCompileShader(s);
	glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
	if (!ok) {
		glDeleteShader(s);
		return 0;
	}
	return s;
}

static GLuint link_program(const char *vs, const char *fs)
{
	GLuint v = compile(GL_VERTEX_SHADER, vs);
	GLuint f = compile(GL_FRAGMENT_SHADER, fs);
	GLuint p = 0;
	GLint ok = 0;

	if (v && f) {
		p = glCreateProgram();
		glAttachShader(p, v);
		glAttachShader(p, f);
		glLinkProgram(p);
		glGetProgramiv(p, GL_LINK_STATUS, &ok);
		if (!ok) {
			glDeleteProgram(p);
			p = 0;
		}
	}
	if (v)
		glDeleteShader(v);
	if (f)
		glDeleteShader(f);
	return p;
}

int vw_gfx_new(vw_gfx **out)
{
	vw_gfx *g;

	if (epoxy_gl_version() < 33)
		return VW_E_NO_GL;
	g = calloc(1, sizeof(*g));
	if (!g)
		return -ENOMEM;
	g->mesh_prog = link_program(mesh_vs, mesh_fs);
	g->ovl_prog = link_program(ovl_vs, ovl_fs);
	g->tex_prog = link_program(tex_vs, tex_fs);
	if (!g->mesh_prog || !g->ovl_prog || !g->tex_prog) {
		vw_gfx_free(g);
		return VW_E_GL;
	}
	g->u_rot = glGetUniformLocation(g->mesh_prog, "u_rot");
	g->u_scale = glGetUniformLocation(g->mesh_prog, "u_scale");
	g->u_offset = glGetUniformLocation(g->mesh_prog, "u_offset");
	g->u_zscale = glGetUniformLocation(g->mesh_prog, "u_zscale");
	g->u_light = glGetUniformLocation(g->mesh_prog, "u_light");
	g->u_ambient = glGetUniformLocation(g->mesh_prog, "u_ambient");
	g->u_diffuse = glGetUniformLocation(g->mesh_prog, "u_diffuse");
	g->u_back = glGetUniformLocation(g->mesh_prog, "u_back");
	g->u_edges = glGetUniformLocation(g->mesh_prog, "u_edges");
	g->u_edge_col = glGetUniformLocation(g->mesh_prog, "u_edge_col");
	g->u_size = glGetUniformLocation(g->ovl_prog, "u_size");
	g->u_tex_size = glGetUniformLocation(g->tex_prog, "u_size");
	g->u_tex_gain = glGetUniformLocation(g->tex_prog, "u_gain");
	g->u_tex = glGetUniformLocation(g->tex_prog, "u_tex");
	glGenVertexArrays(1, &g->tex_vao);
	glGenBuffers(1, &g->tex_vbo);
	glGenTextures(1, &g->tex);
	glBindVertexArray(g->tex_vao);
	glBindBuffer(GL_ARRAY_BUFFER, g->tex_vbo);
	glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
			      (void *)0);
	glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
			      (void *)(2 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);
	glBindVertexArray(0);

	glGenVertexArrays(1, &g->mesh_vao);
	glGenBuffers(3, g->mesh_vbo);
	glGenBuffers(1, &g->mesh_ibo);
	glGenVertexArrays(1, &g->ovl_vao);
	glGenBuffers(1, &g->ovl_vbo);
	glBindVertexArray(g->ovl_vao);
	glBindBuffer(GL_ARRAY_BUFFER, g->ovl_vbo);
	glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(struct ovl_vertex),
			      (void *)0);
	glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(struct ovl_vertex),
			      (void *)(2 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);
	glBindVertexArray(0);
	if (glGetError() != GL_NO_ERROR) {
		vw_gfx_free(g);
		return VW_E_GL;
	}
	*out = g;
	return 0;
}

void vw_gfx_free(vw_gfx *g)
{
	if (!g)
		return;
	if (g->mesh_prog)
		glDeleteProgram(g->mesh_prog);
	if (g->ovl_prog)
		glDeleteProgram(g->ovl_prog);
	if (g->mesh_vao)
		glDeleteVertexArrays(1, &g->mesh_vao);
	if (g->mesh_vbo[0])
		glDeleteBuffers(3, g->mesh_vbo);
	if (g->mesh_ibo)
		glDeleteBuffers(1, &g->mesh_ibo);
	if (g->ovl_vao)
		glDeleteVertexArrays(1, &g->ovl_vao);
	if (g->ovl_vbo)
		glDeleteBuffers(1, &g->ovl_vbo);
	if (g->tex_prog)
		glDeleteProgram(g->tex_prog);
	if (g->tex_vao)
		glDeleteVertexArrays(1, &g->tex_vao);
	if (g->tex_vbo)
		glDeleteBuffers(1, &g->tex_vbo);
	if (g->tex)
		glDeleteTextures(1, &g->tex);
	free(g->ovl);
	free(g);
}

void vw_gfx_forget(vw_gfx *g)
{
	g->scene = NULL;
}

/* ---------------------------------------------------------- the mesh */

static void point_color(const vw_scene *s, enum vw_color_mode mode, size_t i,
			float rgb[3])
{
	double lo = s->range[mode][0], hi = s->range[mode][1], v, t;

	v = mode == VW_COLOR_ASYMMETRY ? s->asym[i] : s->pts[i].z;
	if (isnan(v)) {
		rgb[0] = rgb[1] = rgb[2] = 0.62f;
		return;
	}
	t = hi > lo ? (v - lo) / (hi - lo) : 0.5;
	vw_colormap(mode, t, rgb);
}

static int upload_colors(vw_gfx *g, const vw_scene *s, enum vw_color_mode mode)
{
	float *c = malloc(3 * s->n_pts * sizeof(*c));
	size_t i;

	if (!c)
		return -ENOMEM;
	for (i = 0; i < s->n_pts; i++)
		point_color(s, mode, i, &c[3 * i]);
	glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo[2]);
	glBufferData(GL_ARRAY_BUFFER, 3 * s->n_pts * sizeof(*c), c,
		     GL_STATIC_DRAW);
	free(c);
	g->scene_color = mode;
	return 0;
}

static int upload_scene(vw_gfx *g, const vw_scene *s, enum vw_color_mode mode)
{
	float *p = malloc(3 * s->n_pts * sizeof(*p));
	uint32_t *idx = malloc(3 * s->n_tris * sizeof(*idx));
	size_t i;
	int k, rc;

	if (!p || !idx) {
		free(p);
		free(idx);
		return -ENOMEM;
	}
	for (i = 0; i < s->n_pts; i++) {
		p[3 * i] = (float)(s->pts[i].x - s->centre[0]);
		p[3 * i + 1] = (float)(s->pts[i].y - s->centre[1]);
		p[3 * i + 2] = (float)(s->pts[i].z - s->centre[2]);
	}
	for (i = 0; i < s->n_tris; i++)
		for (k = 0; k < 3; k++)
			idx[3 * i + k] = s->tris[i].v[k];
	glBindVertexArray(g->mesh_vao);
	glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo[0]);
	glBufferData(GL_ARRAY_BUFFER, 3 * s->n_pts * sizeof(*p), p,
		     GL_STATIC_DRAW);
	glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, (void *)0);
	glEnableVertexAttribArray(0);
	glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo[1]);
	glBufferData(GL_ARRAY_BUFFER, 3 * s->n_pts * sizeof(float), s->normals,
		     GL_STATIC_DRAW);
	glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, (void *)0);
	glEnableVertexAttribArray(1);
	rc = upload_colors(g, s, mode);
	glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo[2]);
	glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 0, (void *)0);
	glEnableVertexAttribArray(2);
	glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->mesh_ibo);
	glBufferData(GL_ELEMENT_ARRAY_BUFFER, 3 * s->n_tris * sizeof(*idx), idx,
		     GL_STATIC_DRAW);
	glBindVertexArray(0);
	free(p);
	free(idx);
	if (rc)
		return rc;
	g->scene = s;
	g->scene_tris = s->n_tris;
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

/* ------------------------------------------------------------ overlay */

static void ovl_push(vw_gfx *g, float x, float y, const float c[4])
{
	if (g->n_ovl == g->cap_ovl) {
		size_t cap = g->cap_ovl ? 2 * g->cap_ovl : 4096;
		struct ovl_vertex *n = realloc(g->ovl, cap * sizeof(*n));

		if (!n) {
			g->ovl_oom = 1;
			return;
		}
		g->ovl = n;
		g->cap_ovl = cap;
	}
	g->ovl[g->n_ovl++] = (struct ovl_vertex){ x, y, c[0], c[1], c[2], c[3] };
}

static void ovl_quad(vw_gfx *g, float x0, float y0, float x1, float y1,
		     const float c[4])
{
	ovl_push(g, x0, y0, c);
	ovl_push(g, x1, y0, c);
	ovl_push(g, x1, y1, c);
	ovl_push(g, x0, y0, c);
	ovl_push(g, x1, y1, c);
	ovl_push(g, x0, y1, c);
}

/* A quad whose top and bottom edges have their own colours. */
static void ovl_quad2(vw_gfx *g, float x0, float y0, float x1, float y1,
		      const float top[4], const float bottom[4])
{
	ovl_push(g, x0, y0, top);
	ovl_push(g, x1, y0, top);
	ovl_push(g, x1, y1, bottom);
	ovl_push(g, x0, y0, top);
	ovl_push(g, x1, y1, bottom);
	ovl_push(g, x0, y1, bottom);
}

static void ovl_line(vw_gfx *g, double x0, double y0, double x1, double y1,
		     double width, const float c[4])
{
	double dx = x1 - x0, dy = y1 - y0, l = sqrt(dx * dx + dy * dy);
	float nx, ny;

	if (l < 1e-9)
		return;
	nx = (float)(-dy / l * width * 0.5);
	ny = (float)(dx / l * width * 0.5);
	ovl_push(g, (float)x0 + nx, (float)y0 + ny, c);
	ovl_push(g, (float)x1 + nx, (float)y1 + ny, c);
	ovl_push(g, (float)x1 - nx, (float)y1 - ny, c);
	ovl_push(g, (float)x0 + nx, (float)y0 + ny, c);
	ovl_push(g, (float)x1 - nx, (float)y1 - ny, c);
	ovl_push(g, (float)x0 - nx, (float)y0 - ny, c);
}

/* Text at (x, y) = top-left, each font cell scale x scale pixels. Returns
 * the width drawn. */
static float ovl_text(vw_gfx *g, float x, float y, int scale, const char *s,
		      const float c[4])
{
	float x0 = x;
	uint8_t rows[VW_FONT_H];
	int r, k;

	for (; *s; s++) {
		if (*s == '\n') {
			x = x0;
			y += (VW_FONT_H + 3) * scale;
			continue;
		}
		vw_font_glyph((unsigned char)*s, rows);
		for (r = 0; r < VW_FONT_H; r++)
			for (k = 0; k < VW_FONT_W; k++)
				if (rows[r] & (1u << (VW_FONT_W - 1 - k)))
					ovl_quad(g, x + k * scale, y + r * scale,
						 x + (k + 1) * scale,
						 y + (r + 1) * scale, c);
		x += (VW_FONT_W + 1) * scale;
	}
	return x - x0;
}

static float text_width(const char *s, int scale)
{
	size_t n = 0, best = 0;

	for (; *s; s++) {
		if (*s == '\n') {
			n = 0;
			continue;
		}
		if (++n > best)
			best = n;
	}
	return (float)(best * (VW_FONT_W + 1) * scale);
}

static void ovl_flush(vw_gfx *g, int w, int h)
{
	if (!g->n_ovl)
		return;
	glDisable(GL_DEPTH_TEST);
	glDisable(GL_CULL_FACE);
	glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
	glEnable(GL_BLEND);
	glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
	glUseProgram(g->ovl_prog);
	glUniform2f(g->u_size, (float)w, (float)h);
	glBindVertexArray(g->ovl_vao);
	glBindBuffer(GL_ARRAY_BUFFER, g->ovl_vbo);
	glBufferData(GL_ARRAY_BUFFER, g->n_ovl * sizeof(*g->ovl), g->ovl,
		     GL_STREAM_DRAW);
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)g->n_ovl);
	glBindVertexArray(0);
	glDisable(GL_BLEND);
	g->n_ovl = 0;
}

static const float white[4] = { 0.92f, 0.92f, 0.92f, 1 };
static const float grey[4] = { 0.65f, 0.67f, 0.70f, 1 };

/* Tick labels: the value, with one decimal when the range is small. */
static void fmt_mm(char *buf, size_t len, double v, double range, int sign)
{
	if (fabs(v) < 1e-9)
		v = 0;
	if (range < 10)
		snprintf(buf, len, sign && v > 0 ? "+%.1f" : "%.1f", v);
	else
		snprintf(buf, len, sign && v > 0 ? "+%.0f" : "%.0f", v);
}

/* A round step (1, 2, 5 times a power of ten) of at least x. */
static double nice_step(double x)
{
	double p, f;

	if (!(x > 0))
		return 1.0;
	p = pow(10.0, floor(log10(x)));
	f = x / p;
	return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * p;
}

static void draw_color_bar(vw_gfx *g, const vw_scene *s, const vw_view *v,
			   int w, int h)
{
	int bw = vw_view_bar_width(v, w);
	float x0 = (float)(w - bw + 12), x1 = x0 + 22;
	float y0 = (float)(h * 0.15), y1 = (float)(h * 0.80);
	double lo = s->range[v->color][0], hi = s->range[v->color][1];
	int i, n = 64;
	char buf[32];

	if (!bw || h < 120)
		return;
	for (i = 0; i < n; i++) {
		float ct[4] = { 0, 0, 0, 1 }, cb[4] = { 0, 0, 0, 1 };
		float ya = y0 + (y1 - y0) * i / n, yb = y0 + (y1 - y0) * (i + 1) / n;

		/* Top = high value (near, or higher than the mirror). */
		vw_colormap(v->color, 1.0 - (double)i / n, ct);
		vw_colormap(v->color, 1.0 - (double)(i + 1) / n, cb);
		ovl_quad2(g, x0, ya, x1, yb, ct, cb);
	}
	if (v->color == VW_COLOR_DEPTH) {
		/* mm behind the nearest point, at round steps from 0. */
		double range = hi - lo, step = nice_step(range / 4.0), d;

		for (d = 0; range > 0 && d <= range * (1 + 1e-9); d += step) {
			float y = y0 + (float)(d / range) * (y1 - y0);

			fmt_mm(buf, sizeof(buf), d, range, 0);
			ovl_quad(g, x1 - 6, y - 1, x1, y + 1, white);
			ovl_text(g, x1 + 6, y - 7, 2, buf, white);
		}
	} else {
		for (i = 0; i <= 4; i++) {
			double t = i / 4.0, val = hi - t * (hi - lo);
			float y = y0 + (float)t * (y1 - y0);

			fmt_mm(buf, sizeof(buf), val, hi - lo, 1);
			ovl_quad(g, x1 - 6, y - 1, x1, y + 1, white);
			ovl_text(g, x1 + 6, y - 7, 2, buf, white);
		}
	}
	ovl_text(g, x0 - 6, y0 - 40, 2,
		 v->color == VW_COLOR_DEPTH ? "DEPTH" : "ASYM.", white);
	ovl_text(g, x0 - 6, y0 - 22, 2, "MM", grey);
	if (v->color == VW_COLOR_ASYMMETRY) {
		ovl_text(g, x0 - 6, y1 + 14, 1, "+ HIGHER THAN\n  ITS MIRROR", grey);
	} else {
		ovl_text(g, x0 - 6, y1 + 14, 1, "0 = NEAREST", grey);
	}
}

static void draw_help(vw_gfx *g, int w, int h)
{
	const char *t = vw_view_help_text();
	float tw = text_width(t, 2), lines = 1;
	static const float panel[4] = { 0.05f, 0.06f, 0.08f, 0.85f };
	const char *p;

	(void)w;
	(void)h;
	for (p = t; *p; p++)
		lines += *p == '\n';
	ovl_quad(g, 10, 10, 10 + tw + 24, 10 + lines * (VW_FONT_H + 3) * 2 + 20,
		 panel);
	ovl_text(g, 22, 22, 2, t, white);
}

/* The mirror line of the asymmetry map, dashed, through the model's depth
 * centre, rotated with the model. */
static void draw_midline(vw_gfx *g, const vw_scene *s, const vw_view *v,
			 double scale, double aw, int w, int h)
{
	static const float c[4] = { 0.10f, 0.10f, 0.12f, 0.8f };
	double p[2][2];
	int k, i, n = 24;

	(void)w;
	for (k = 0; k < 2; k++) {
		double d[3] = { s->midline_x - s->centre[0],
				(k ? s->hi[1] : s->lo[1]) - s->centre[1], 0 };
		double ex = v->rot[0] * d[0] + v->rot[1] * d[1] + v->rot[2] * d[2];
		double ey = v->rot[3] * d[0] + v->rot[4] * d[1] + v->rot[5] * d[2];

		p[k][0] = aw / 2 + ex * scale + v->pan[0];
		p[k][1] = h / 2.0 - ey * scale - v->pan[1];
	}
	for (i = 0; i < n; i += 2)
		ovl_line(g, p[0][0] + (p[1][0] - p[0][0]) * i / n,
			 p[0][1] + (p[1][1] - p[0][1]) * i / n,
			 p[0][0] + (p[1][0] - p[0][0]) * (i + 1) / n,
			 p[0][1] + (p[1][1] - p[0][1]) * (i + 1) / n, 1.5, c);
}

int vw_gfx_draw_scene(vw_gfx *g, const vw_scene *s, const vw_view *v, int w,
		      int h)
{
	double scale = vw_view_scale(s, v, w, h) * v->zoom;
	double aw = w - vw_view_bar_width(v, w);
	float rot[9], light[3];
	char status[96];
	int k, rc;

	if (g->scene != s || g->scene_tris != s->n_tris) {
		rc = upload_scene(g, s, v->color);
		if (rc)
			return rc;
	} else if (g->scene_color != (int)v->color) {
		rc = upload_colors(g, s, v->color);
		if (rc)
			return rc;
	}
	for (k = 0; k < 9; k++)
		rot[k] = (float)v->rot[k];
	for (k = 0; k < 3; k++)
		light[k] = (float)(v->light[k] * s->radius);

	glViewport(0, 0, w, h);
	glClearColor(VW_BG_R / 255.0f, VW_BG_G / 255.0f, VW_BG_B / 255.0f, 1);
	glClearDepth(1.0);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glEnable(GL_DEPTH_TEST);
	glDepthFunc(GL_LESS);
	glDisable(GL_CULL_FACE);
	glDisable(GL_BLEND);

	glUseProgram(g->mesh_prog);
	glUniformMatrix3fv(g->u_rot, 1, GL_TRUE, rot);
	/* Pixels -> NDC: the drawing area's centre is at aw / 2. */
	glUniform2f(g->u_scale, (float)(2.0 * scale / w), (float)(2.0 * scale / h));
	glUniform2f(g->u_offset, (float)((aw - w) / w + 2.0 * v->pan[0] / w),
		    (float)(2.0 * v->pan[1] / h));
	glUniform1f(g->u_zscale, (float)(1.0 / (1.05 * s->radius)));
	glUniform3fv(g->u_light, 1, light);
	glUniform1f(g->u_ambient, (float)v->ambient);
	glUniform1f(g->u_diffuse, (float)v->diffuse);
	glUniform3f(g->u_back, 0.72f, 0.66f, 0.60f);
	glUniform3f(g->u_edge_col, 0.08f, 0.08f, 0.10f);
	glBindVertexArray(g->mesh_vao);

	glUniform1i(g->u_edges, 0);
	glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
	glEnable(GL_POLYGON_OFFSET_FILL);
	glPolygonOffset(1.0f, 1.0f);
	glDrawElements(GL_TRIANGLES, (GLsizei)(3 * s->n_tris), GL_UNSIGNED_INT,
		       (void *)0);
	glDisable(GL_POLYGON_OFFSET_FILL);
	if (v->edges) {
		glUniform1i(g->u_edges, 1);
		glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
		glDrawElements(GL_TRIANGLES, (GLsizei)(3 * s->n_tris),
			       GL_UNSIGNED_INT, (void *)0);
		glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
	}
	glBindVertexArray(0);

	g->ovl_oom = 0;
	if (v->color == VW_COLOR_ASYMMETRY)
		draw_midline(g, s, v, scale, aw, w, h);
	if (v->color_bar)
		draw_color_bar(g, s, v, w, h);
	snprintf(status, sizeof(status), "STEP %g DEG   H: HELP",
		 vw_steps_deg[v->step]);
	ovl_text(g, 8, (float)(h - 16), 1, status, grey);
	if (v->help)
		draw_help(g, w, h);
	ovl_flush(g, w, h);
	if (g->ovl_oom)
		return -ENOMEM;
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

/* ------------------------------------------------------------- editor */

int vw_gfx_draw_editor(vw_gfx *g, const vw_editor *ed, int w, int h)
{
	static const float c_point[4] = { 0.80f, 0.82f, 0.86f, 1 };
	static const float c_deleted[4] = { 0.95f, 0.20f, 0.20f, 1 };
	static const float c_line[4] = { 0.98f, 0.82f, 0.25f, 1 };
	static const float c_inserted[4] = { 0.25f, 0.85f, 0.95f, 1 };
	static const float c_pending[4] = { 0.95f, 0.35f, 0.95f, 1 };
	static const float c_gap[4] = { 0.35f, 0.95f, 0.40f, 1 };
	static const float c_bar[4] = { 0.12f, 0.13f, 0.16f, 1 };
	static const float c_sel[4] = { 0.25f, 0.35f, 0.55f, 1 };
	size_t i, m = ed->st.n_bound, n_seg = ed->st.gap ? m - 1 : m;
	double x0, y0, x1, y1;
	float x;
	int k, scale;
	char buf[64];

	glViewport(0, 0, w, h);
	glClearColor(VW_BG_R / 255.0f, VW_BG_G / 255.0f, VW_BG_B / 255.0f, 1);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	g->ovl_oom = 0;

	for (i = 0; i < n_seg; i++) {
		vw_editor_project(ed, ed->st.bound[i], w, h, &x0, &y0);
		vw_editor_project(ed, ed->st.bound[(i + 1) % m], w, h, &x1, &y1);
		ovl_line(g, x0, y0, x1, y1, 2.0,
			 ed->st.inserted[i] ? c_inserted : c_line);
	}
	for (i = 0; i < ed->n_pts; i++) {
		float r = ed->st.deleted[i] ? 3.0f : 1.5f;

		vw_editor_project(ed, (uint32_t)i, w, h, &x0, &y0);
		ovl_quad(g, (float)x0 - r, (float)y0 - r, (float)x0 + r,
			 (float)y0 + r,
			 ed->st.deleted[i] ? c_deleted : c_point);
	}
	if (ed->st.gap) {
		for (k = 0; k < 2; k++) {
			vw_editor_project(ed, ed->st.bound[k ? m - 1 : 0], w, h,
					  &x0, &y0);
			ovl_quad(g, (float)x0 - 4, (float)y0 - 4, (float)x0 + 4,
				 (float)y0 + 4, c_gap);
		}
	}
	if (ed->pending != UINT32_MAX) {
		vw_editor_project(ed, ed->pending, w, h, &x0, &y0);
		ovl_quad(g, (float)x0 - 5, (float)y0 - 5, (float)x0 + 5,
			 (float)y0 + 5, c_pending);
	}

	/* The menu (the thesis's Menu Window) on top. */
	ovl_quad(g, 0, 0, (float)w, VW_ED_TOP, c_bar);
	scale = w >= 1000 ? 2 : 1;
	x = 6;
	for (k = 0; k < VW_ED_N_MODES; k++) {
		float tw;

		snprintf(buf, sizeof(buf), "%d %s", k + 1, vw_editor_mode_name(k));
		tw = text_width(buf, scale);
		if (k == (int)ed->mode)
			ovl_quad(g, x - 3, 4, x + tw + 3, VW_ED_TOP - 4, c_sel);
		ovl_text(g, x, (float)(VW_ED_TOP - VW_FONT_H * scale) / 2, scale,
			 buf, white);
		x += tw + 14 * scale;
	}
	snprintf(buf, sizeof(buf), "U UNDO  E SAVE+EXIT  Q QUIT");
	if (x + text_width(buf, scale) < w)
		ovl_text(g, (float)w - text_width(buf, scale) - 6,
			 (float)(VW_ED_TOP - VW_FONT_H * scale) / 2, scale, buf,
			 grey);

	/* The help window: what this mode expects, and the last message. */
	ovl_quad(g, 0, (float)(h - VW_ED_BOTTOM), (float)w, (float)h, c_bar);
	scale = text_width(vw_editor_help(ed), 2) < w - 12 ? 2 : 1;
	ovl_text(g, 6, (float)(h - VW_ED_BOTTOM + 6), scale, vw_editor_help(ed),
		 white);
	scale = text_width(ed->msg, 2) < w - 12 ? 2 : 1;
	ovl_text(g, 6, (float)(h - VW_ED_BOTTOM + 30), scale, ed->msg,
		 c_line);
	ovl_flush(g, w, h);
	if (g->ovl_oom)
		return -ENOMEM;
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

/* ------------------------------------------------------------ preview */

enum { VW_PV_BAR = 26 };

static const float mark_colors[VW_MARK_N_STATES][4] = {
	{ 0.20f, 0.90f, 0.30f, 1 }, /* point */
	{ 0.98f, 0.85f, 0.20f, 1 }, /* unlabelled */
	{ 0.95f, 0.20f, 0.20f, 1 }, /* rejected */
	{ 0.45f, 0.55f, 0.80f, 1 }, /* detached */
	{ 0.95f, 0.30f, 0.95f, 1 }, /* marker */
};

static const char *const mark_names[VW_MARK_N_STATES] = {
	"POINT", "UNLABELLED", "REJECTED", "OFF SUBJECT", "MARKER",
};

/* Uploads the image as a single-channel texture. */
static int upload_image(vw_gfx *g, const vw_image *im)
{
	int bps = im->depth == 16 ? 2 : 1;

	if (im->width <= 0 || im->height <= 0 || !im->data ||
	    (im->depth != 8 && im->depth != 16) ||
	    im->stride < (size_t)im->width * bps || im->stride % bps)
		return -EINVAL;
	glBindTexture(GL_TEXTURE_2D, g->tex);
	glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
	glPixelStorei(GL_UNPACK_ROW_LENGTH, (GLint)(im->stride / bps));
	glTexImage2D(GL_TEXTURE_2D, 0, bps == 2 ? GL_R16 : GL_R8, im->width,
		     im->height, 0, GL_RED,
		     bps == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE, im->data);
	glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

int vw_gfx_draw_preview(vw_gfx *g, const vw_preview_frame *f, int w, int h)
{
	static const float c_bar[4] = { 0.12f, 0.13f, 0.16f, 1 };
	const vw_image *im = &f->image;
	double ah = h - VW_PV_BAR, sc, ox, oy;
	float quad[24], x;
	size_t i;
	int k, rc, bits;

	glViewport(0, 0, w, h);
	glClearColor(VW_BG_R / 255.0f, VW_BG_G / 255.0f, VW_BG_B / 255.0f, 1);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glDisable(GL_DEPTH_TEST);
	rc = upload_image(g, im);
	if (rc)
		return rc;
	if (ah < 1)
		ah = 1;
	sc = fmin((double)w / im->width, ah / im->height);
	ox = 0.5 * (w - im->width * sc);
	oy = 0.5 * (ah - im->height * sc);
	{
		float x0 = (float)ox, y0 = (float)oy;
		float x1 = (float)(ox + im->width * sc), y1 = (float)(oy + im->height * sc);
		float v[24] = { x0, y0, 0, 0, x1, y0, 1, 0, x1, y1, 1, 1,
				x0, y0, 0, 0, x1, y1, 1, 1, x0, y1, 0, 1 };

		memcpy(quad, v, sizeof(v));
	}
	bits = im->depth == 16 ? (im->bit_depth > 0 && im->bit_depth <= 16
					  ? im->bit_depth : 16)
			       : 8;
	glUseProgram(g->tex_prog);
	glUniform2f(g->u_tex_size, (float)w, (float)h);
	/* 16-bit samples hold bit_depth significant bits in the low bits. */
	glUniform1f(g->u_tex_gain,
		    im->depth == 16 ? (float)(65535.0 / ((1 << bits) - 1)) : 1.0f);
	glUniform1i(g->u_tex, 0);
	glActiveTexture(GL_TEXTURE0);
	glBindTexture(GL_TEXTURE_2D, g->tex);
	glBindVertexArray(g->tex_vao);
	glBindBuffer(GL_ARRAY_BUFFER, g->tex_vbo);
	glBufferData(GL_ARRAY_BUFFER, sizeof(quad), quad, GL_STREAM_DRAW);
	glDrawArrays(GL_TRIANGLES, 0, 6);
	glBindVertexArray(0);

	g->ovl_oom = 0;
	for (i = 0; i < f->n_marks; i++) {
		const vw_mark *m = &f->marks[i];
		int st = m->state >= 0 && m->state < VW_MARK_N_STATES ? m->state
							      : VW_MARK_UNLABELLED;
		float px = (float)(ox + (m->u + 0.5) * sc);
		float py = (float)(oy + (m->v + 0.5) * sc);
		float r = st == VW_MARK_MARKER ? 5.0f : 1.5f;

		ovl_quad(g, px - r, py - r, px + r, py + r, mark_colors[st]);
	}
	ovl_quad(g, 0, (float)(h - VW_PV_BAR), (float)w, (float)h, c_bar);
	x = (float)w - 6;
	for (k = VW_MARK_N_STATES - 1; k >= 0; k--) {
		x -= text_width(mark_names[k], 1);
		ovl_text(g, x, (float)(h - VW_PV_BAR + 10), 1, mark_names[k],
			 mark_colors[k]);
		x -= 12;
	}
	if (f->status) {
		int ts = text_width(f->status, 2) < x - 12 ? 2 : 1;

		ovl_text(g, 6, (float)(h - VW_PV_BAR + (ts == 2 ? 6 : 10)), ts,
			 f->status, white);
	}
	ovl_flush(g, w, h);
	if (g->ovl_oom)
		return -ENOMEM;
	return glGetError() == GL_NO_ERROR ? 0 : VW_E_GL;
}

void vw_gfx_read(int w, int h, uint8_t *rgba)
{
	size_t row = (size_t)w * 4;
	uint8_t *tmp;
	int y;

	glPixelStorei(GL_PACK_ALIGNMENT, 1);
	glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
	tmp = malloc(row);
	if (!tmp) {
		/* Flip in place a byte at a time. */
		for (y = 0; y < h / 2; y++) {
			uint8_t *a = rgba + (size_t)y * row;
			uint8_t *b = rgba + (size_t)(h - 1 - y) * row;
			size_t i;

			for (i = 0; i < row; i++) {
				uint8_t t = a[i];

				a[i] = b[i];
				b[i] = t;
			}
		}
		return;
	}
	for (y = 0; y < h / 2; y++) {
		uint8_t *a = rgba + (size_t)y * row;
		uint8_t *b = rgba + (size_t)(h - 1 - y) * row;

		memcpy(tmp, a, row);
		memcpy(a, b, row);
		memcpy(b, tmp, row);
	}
	free(tmp);
}
