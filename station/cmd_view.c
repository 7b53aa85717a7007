/*
 * station view: the shaded surface of a model (thesis Appendix A.3) in a
 * window, or a PNG snapshot rendered offscreen without any display.
 */
#include "station/cli_view.h"
#include "station/station.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "surface/surface.h"
#include "viewer/viewer.h"

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: station view A [OPTIONS]\n"
		"Shows the surface of the points file A triangulated in A.surface:\n"
		"shaded triangles lit by a positional light, coloured by depth or by\n"
		"left-right asymmetry, with a colour bar in mm.\n\n"
		"Options:\n"
		"  --surface FILE      triangles to show (default A.surface; versions\n"
		"                      are A.surface.2, ...)\n"
		"  --snapshot OUT.png  render offscreen (no window, no display needed)\n"
		"                      and write a PNG\n"
		"  --size WxH          image or window size (default: sized to the data)\n"
		"  --rotate X,Y,Z      start orientation: degrees about x, then y, then z\n"
		"  --color MODE        depth (default) or asymmetry\n"
		"  --edges             draw the triangle edges\n"
		"  --no-bar            no colour bar\n"
		"  --light X,Y,Z       light position in model radii from its centre,\n"
		"                      x right, y up, z toward the viewer (-0.8,1,2)\n"
		"  -h, --help          this text\n\n"
		"Keys in the window: LEFT/RIGHT rotate about y, UP/DOWN about x,\n"
		"Shift or Alt + LEFT/RIGHT about z, + and - change the step (1, 2, 5,\n"
		"10, 15, 30, 45, 90 degrees), R resets, . toggles edges, C switches\n"
		"depth/asymmetry, B the colour bar, H or F1 help, E, Q or Esc exit.\n"
		"Mouse: left drag orbits, right or middle drag pans, the wheel zooms.\n\n"
		"Exit codes: 0 ok, 2 usage, 3 bad or missing input, 4 snapshot not\n"
		"written, 5 no display or no OpenGL.\n");
}

static int parse_triple(const char *s, double v[3])
{
	char *end;
	int k;

	for (k = 0; k < 3; k++) {
		v[k] = strtod(s, &end);
		if (end == s || !isfinite(v[k]))
			return -EINVAL;
		if (k < 2) {
			if (*end != ',')
				return -EINVAL;
			s = end + 1;
		} else if (*end) {
			return -EINVAL;
		}
	}
	return 0;
}

/* Reads the points and triangles, printing file:line: reason on error. */
static int load_model(const char *pts_path, const char *tri_path,
		      surf_point **pts, size_t *n_pts, surf_tri **tris,
		      size_t *n_tris)
{
	char err[512];
	FILE *f;
	int rc;

	f = fopen(pts_path, "r");
	if (!f) {
		fprintf(stderr, "%s: view: %s: %s\n", st_progname, pts_path,
			strerror(errno));
		return -errno;
	}
	rc = surf_points_read(f, pts_path, pts, n_pts, err, sizeof(err));
	fclose(f);
	if (rc) {
		fprintf(stderr, "%s: view: %s\n", st_progname, err);
		return rc;
	}
	f = fopen(tri_path, "r");
	if (!f) {
		rc = -errno;
		fprintf(stderr, "%s: view: %s: %s (triangulate first: station "
				"triangulate %s)\n",
			st_progname, tri_path, strerror(-rc), pts_path);
		goto err_pts;
	}
	rc = surf_tris_read(f, tri_path, *n_pts, tris, n_tris, err, sizeof(err));
	fclose(f);
	if (rc) {
		fprintf(stderr, "%s: view: %s\n", st_progname, err);
		goto err_pts;
	}
	return 0;

err_pts:
	free(*pts);
	*pts = NULL;
	return rc;
}

struct scene_ctx {
	const vw_scene *s;
	const vw_view *v;
};

static int draw_scene(vw_offscreen *o, const void *ctx, uint8_t *rgba)
{
	const struct scene_ctx *c = ctx;

	return vw_offscreen_draw_scene(o, c->s, c->v, rgba);
}

int st_cmd_view(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "surface", required_argument, NULL, 's' },
		{ "snapshot", required_argument, NULL, 'o' },
		{ "size", required_argument, NULL, 'S' },
		{ "rotate", required_argument, NULL, 'r' },
		{ "color", required_argument, NULL, 'c' },
		{ "colour", required_argument, NULL, 'c' },
		{ "edges", no_argument, NULL, 'e' },
		{ "no-bar", no_argument, NULL, 'b' },
		{ "light", required_argument, NULL, 'l' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *surface = NULL, *out = NULL, *a;
	char tri_path[4096], err[512];
	surf_point *pts = NULL;
	surf_tri *tris = NULL;
	size_t n_pts = 0, n_tris = 0, bad = 0;
	vw_scene *scene = NULL;
	vw_window *win = NULL;
	vw_view view;
	double rot[3] = { 0, 0, 0 };
	int w = 0, h = 0, opt, rc, ret = ST_EXIT_FAIL;

	vw_view_init(&view);
	while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		switch (opt) {
		case 's':
			surface = optarg;
			break;
		case 'o':
			out = optarg;
			break;
		case 'S':
			if (st_parse_size("view", optarg, 16, &w, &h))
				return ST_EXIT_USAGE;
			break;
		case 'r':
			if (parse_triple(optarg, rot)) {
				fprintf(stderr, "%s: view: --rotate %s: expected X,Y,Z "
						"in degrees\n",
					st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			break;
		case 'c':
			if (!strcmp(optarg, "depth"))
				view.color = VW_COLOR_DEPTH;
			else if (!strcmp(optarg, "asymmetry"))
				view.color = VW_COLOR_ASYMMETRY;
			else {
				fprintf(stderr, "%s: view: --color %s: expected depth "
						"or asymmetry\n",
					st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			break;
		case 'e':
			view.edges = 1;
			break;
		case 'b':
			view.color_bar = 0;
			break;
		case 'l':
			if (parse_triple(optarg, view.light)) {
				fprintf(stderr, "%s: view: --light %s: expected X,Y,Z\n",
					st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind != argc - 1) {
		fprintf(stderr, "%s: view: expected one points file A (try "
				"'station view --help')\n",
			st_progname);
		return ST_EXIT_USAGE;
	}
	a = argv[optind];
	if (!surface) {
		if (snprintf(tri_path, sizeof(tri_path), "%s.surface", a) >=
		    (int)sizeof(tri_path)) {
			fprintf(stderr, "%s: view: %s: name too long\n",
				st_progname, a);
			return ST_EXIT_USAGE;
		}
		surface = tri_path;
	}
	vw_view_set_euler(&view, rot[0], rot[1], rot[2]);

	if (load_model(a, surface, &pts, &n_pts, &tris, &n_tris))
		return ST_EXIT_INPUT;
	rc = vw_scene_new(pts, n_pts, tris, n_tris, &bad, &scene);
	if (rc) {
		if (rc == VW_E_INDEX)
			fprintf(stderr, "%s: view: %s:%zu: %s\n", st_progname,
				surface, bad + 1, vw_strerror(rc));
		else if (rc == VW_E_NONFINITE)
			fprintf(stderr, "%s: view: %s:%zu: %s\n", st_progname, a,
				bad + 1, vw_strerror(rc));
		else
			fprintf(stderr, "%s: view: %s + %s: %s\n", st_progname, a,
				surface, vw_strerror(rc));
		ret = rc == -ENOMEM ? ST_EXIT_FAIL : ST_EXIT_INPUT;
		goto out_free;
	}
	if (out) {
		struct scene_ctx sc = { scene, &view };

		if (!w || !h)
			vw_view_fit_size(scene, &view, 800, &w, &h);
		ret = st_snapshot_write("view", w, h, draw_scene, &sc, out,
					ST_SNAPSHOT_SIZE);
		goto out_free;
	}
	if (!st_have_display()) {
		fprintf(stderr, "%s: view: no display (DISPLAY is not set or empty); use "
				"--snapshot OUT.png to render without one\n",
			st_progname);
		ret = ST_EXIT_DEVICE;
		goto out_free;
	}
	rc = vw_window_open(scene, &view, w, h, a, &win, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "%s: view: %s\n", st_progname, err);
		ret = rc == -ENOMEM ? ST_EXIT_FAIL : ST_EXIT_DEVICE;
		goto out_free;
	}
	rc = vw_window_run(win);
	vw_window_close(win);
	if (rc) {
		fprintf(stderr, "%s: view: drawing failed: %s\n", st_progname,
			vw_strerror(rc));
		ret = ST_EXIT_DEVICE;
		goto out_free;
	}
	ret = ST_EXIT_OK;

out_free:
	vw_scene_free(scene);
	free(pts);
	free(tris);
	return ret;
}
