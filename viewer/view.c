/* The display's view state and its key and mouse actions (no GL). */
#include "viewer/internal.h"

#include <math.h>
#include <string.h>

const double vw_steps_deg[VW_N_STEPS] = { 1, 2, 5, 10, 15, 30, 45, 90 };

void vw_mat3_identity(double m[9])
{
	memset(m, 0, 9 * sizeof(*m));
	m[0] = m[4] = m[8] = 1.0;
}

void vw_mat3_mul(const double a[9], const double b[9], double out[9])
{
	double r[9];
	int i, j;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
				       a[3 * i + 2] * b[6 + j];
	memcpy(out, r, sizeof(r));
}

/* Right-handed rotation by deg about axis 0 (x), 1 (y), 2 (z). */
void vw_mat3_axis(int axis, double deg, double out[9])
{
	double a = deg * M_PI / 180.0, c = cos(a), s = sin(a);

	vw_mat3_identity(out);
	switch (axis) {
	case 0:
		out[4] = c, out[5] = -s, out[7] = s, out[8] = c;
		break;
	case 1:
		out[0] = c, out[2] = s, out[6] = -s, out[8] = c;
		break;
	default:
		out[0] = c, out[1] = -s, out[3] = s, out[4] = c;
		break;
	}
}

/* Gram-Schmidt on the rows, so that many small steps stay a rotation. */
void vw_mat3_orthonormalise(double m[9])
{
	double *r0 = m, *r1 = m + 3, *r2 = m + 6, l, d;
	int k;

	l = sqrt(r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2]);
	for (k = 0; k < 3; k++)
		r0[k] /= l;
	d = r0[0] * r1[0] + r0[1] * r1[1] + r0[2] * r1[2];
	for (k = 0; k < 3; k++)
		r1[k] -= d * r0[k];
	l = sqrt(r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2]);
	for (k = 0; k < 3; k++)
		r1[k] /= l;
	r2[0] = r0[1] * r1[2] - r0[2] * r1[1];
	r2[1] = r0[2] * r1[0] - r0[0] * r1[2];
	r2[2] = r0[0] * r1[1] - r0[1] * r1[0];
}

void vw_view_init(vw_view *v)
{
	memset(v, 0, sizeof(*v));
	vw_mat3_identity(v->rot);
	v->zoom = 1.0;
	v->step = 2; /* 5 degrees */
	v->color = VW_COLOR_DEPTH;
	v->color_bar = 1;
	v->light[0] = -0.8;
	v->light[1] = 1.0;
	v->light[2] = 2.0;
	v->ambient = 0.25;
	v->diffuse = 0.75;
}

void vw_view_rotate(vw_view *v, int axis, double deg)
{
	double r[9];

	/* Screen axes: the new rotation is applied after the current one. */
	vw_mat3_axis(axis, deg, r);
	vw_mat3_mul(r, v->rot, v->rot);
	vw_mat3_orthonormalise(v->rot);
}

void vw_view_rotate_step(vw_view *v, int axis, int sign)
{
	vw_view_rotate(v, axis, (sign < 0 ? -1.0 : 1.0) * vw_steps_deg[v->step]);
}

void vw_view_step_change(vw_view *v, int dir)
{
	v->step += dir > 0 ? 1 : -1;
	if (v->step < 0)
		v->step = 0;
	if (v->step >= VW_N_STEPS)
		v->step = VW_N_STEPS - 1;
}

void vw_view_reset(vw_view *v)
{
	vw_mat3_identity(v->rot);
	v->zoom = 1.0;
	v->pan[0] = v->pan[1] = 0;
}

void vw_view_set_euler(vw_view *v, double x_deg, double y_deg, double z_deg)
{
	vw_mat3_identity(v->rot);
	vw_view_rotate(v, 0, x_deg);
	vw_view_rotate(v, 1, y_deg);
	vw_view_rotate(v, 2, z_deg);
}

void vw_view_orbit(vw_view *v, double dx, double dy)
{
	/* Half a degree a pixel: a drag to the right turns the near side
	 * right (about +y), a drag down turns it down (about +x). */
	if (dx != 0)
		vw_view_rotate(v, 1, 0.5 * dx);
	if (dy != 0)
		vw_view_rotate(v, 0, 0.5 * dy);
}

void vw_view_zoom_by(vw_view *v, double clicks)
{
	v->zoom *= pow(1.1, clicks);
	if (v->zoom < 0.05)
		v->zoom = 0.05;
	if (v->zoom > 100.0)
		v->zoom = 100.0;
}

int vw_view_bar_width(const vw_view *v, int w)
{
	(void)w;
	return v->color_bar ? 110 : 0;
}

double vw_view_scale(const vw_scene *s, const vw_view *v, int w, int h)
{
	double aw = (w - vw_view_bar_width(v, w)) * 0.92, ah = h * 0.92;
	double dx = fmax(s->hi[0] - s->lo[0], 1e-6);
	double dy = fmax(s->hi[1] - s->lo[1], 1e-6);

	if (aw < 1)
		aw = 1;
	if (ah < 1)
		ah = 1;
	return fmin(aw / dx, ah / dy);
}

void vw_view_fit_size(const vw_scene *s, const vw_view *v, int max_px, int *w,
		      int *h)
{
	double dx = fmax(s->hi[0] - s->lo[0], 1e-6);
	double dy = fmax(s->hi[1] - s->lo[1], 1e-6);

	if (dx >= dy) {
		*w = max_px;
		*h = (int)lround(max_px * dy / dx);
	} else {
		*h = max_px;
		*w = (int)lround(max_px * dx / dy);
	}
	if (*w < 200)
		*w = 200;
	if (*h < 200)
		*h = 200;
	*w += vw_view_bar_width(v, *w);
}

const char *vw_view_help_text(void)
{
	return "KEYS\n"
	       "LEFT RIGHT     ROTATE ABOUT Y\n"
	       "UP DOWN        ROTATE ABOUT X\n"
	       "SHIFT/ALT + LEFT RIGHT   ABOUT Z\n"
	       "+ -            ROTATION STEP\n"
	       "R              RESET\n"
	       ".              TRIANGLE EDGES\n"
	       "C              DEPTH / ASYMMETRY\n"
	       "B              COLOUR BAR\n"
	       "H F1           THIS HELP\n"
	       "E Q ESC        EXIT\n"
	       "MOUSE: LEFT DRAG ORBIT, RIGHT OR\n"
	       "MIDDLE DRAG PAN, WHEEL ZOOM";
}
