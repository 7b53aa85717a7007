/*
 * station edit-boundary: the technician's boundary correction (thesis
 * 3.5.4), in a window or from an edit script, writing A.final_bound and
 * A.delete_point atomically.
 */
#include "station/cli_view.h"
#include "station/station.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "surface/surface.h"
#include "viewer/viewer.h"

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: station edit-boundary A [OPTIONS]\n"
		"Shows the points of A and their boundary (A.final_bound if it exists,\n"
		"else A.boundary) for correction, then writes the result to\n"
		"A.final_bound and the deleted points to A.delete_point.\n\n"
		"Options:\n"
		"  --boundary FILE    start from this boundary instead\n"
		"  --script FILE      apply an edit script instead of opening a window\n"
		"                     ('-' reads standard input)\n"
		"  --snapshot OUT.png after the script (if any), render the editor to a\n"
		"                     PNG offscreen instead of opening a window\n"
		"  --size WxH         window or snapshot size (default 900x800)\n"
		"  -n, --dry-run      check and report, write nothing\n"
		"  -h, --help         this text\n\n"
		"In the window: 1 Delete-Point, 2 Insert-Point, 3 Delete-Line, 4\n"
		"Insert-Line, 5 Zoom, 6 Rotation; left click picks; X, Y, Z (Shift\n"
		"reverses) and the arrows rotate, + and - change the step, R resets the\n"
		"view, the wheel zooms, U or Ctrl+Z undoes, E saves and exits (only a\n"
		"simple counter-clockwise polygon is saved), Q or Esc leaves without\n"
		"saving.\n\n"
		"Edit script: one command a line, '#' starts a comment:\n"
		"  delete-line A B      take out the lines from A to B (boundary order)\n"
		"  insert-line P Q ...  lines from the gap's start through P, Q, ...;\n"
		"                       naming the gap's end closes it\n"
		"  delete-point N ...   insert-point N ...   undo [COUNT]\n"
		"  rotate X|Y|Z DEG     view only (for --snapshot)\n"
		"Any refused step stops the script with its line and reason.\n\n"
		"Exit codes: 0 saved, 1 not saved (closed, or not a simple polygon),\n"
		"2 usage, 3 bad or missing input, 4 output not written, 5 no display.\n");
}

static int read_file(const char *path, int kind, size_t n_pts,
		     surf_point **pts, size_t *n_out, uint32_t **idx)
{
	char err[512];
	FILE *f = fopen(path, "r");
	int rc;

	if (!f) {
		rc = -errno;
		fprintf(stderr, "%s: edit-boundary: %s: %s\n", st_progname, path,
			strerror(-rc));
		return rc;
	}
	if (kind == 0)
		rc = surf_points_read(f, path, pts, n_out, err, sizeof(err));
	else
		rc = surf_indices_read(f, path, n_pts, idx, n_out, err,
				       sizeof(err));
	fclose(f);
	if (rc)
		fprintf(stderr, "%s: edit-boundary: %s\n", st_progname, err);
	return rc;
}

struct idx_ctx {
	const uint32_t *idx;
	size_t n;
};

static int write_indices(FILE *f, void *ctx)
{
	const struct idx_ctx *c = ctx;

	return surf_indices_write(f, c->idx, c->n);
}

/* Parses an unsigned index; 0 on success. */
static int parse_index(const char *s, uint32_t *out)
{
	char *end;
	unsigned long v;

	if (!isdigit((unsigned char)*s))
		return -EINVAL;
	errno = 0;
	v = strtoul(s, &end, 10);
	if (*end || errno || v >= UINT32_MAX)
		return -EINVAL;
	*out = (uint32_t)v;
	return 0;
}

/*
 * Applies an edit script. Returns 0, or ST_EXIT_INPUT after printing
 * "script:line: reason".
 */
static int run_script(vw_editor *ed, FILE *f, const char *name)
{
	char line[4096];
	unsigned lineno = 0;

	while (fgets(line, sizeof(line), f)) {
		char *save = NULL, *cmd, *tok, *hash;
		enum vw_ed_mode mode;
		int n_args = 0, rc = 0;

		lineno++;
		if (!strchr(line, '\n') && !feof(f)) {
			fprintf(stderr, "%s:%u: line too long\n", name, lineno);
			return ST_EXIT_INPUT;
		}
		hash = strchr(line, '#');
		if (hash)
			*hash = 0;
		cmd = strtok_r(line, " \t\r\n", &save);
		if (!cmd)
			continue;
		if (!strcmp(cmd, "undo")) {
			uint32_t count = 1, i;

			tok = strtok_r(NULL, " \t\r\n", &save);
			if (tok && (parse_index(tok, &count) || !count)) {
				fprintf(stderr, "%s:%u: undo: '%s' is not a count\n",
					name, lineno, tok);
				return ST_EXIT_INPUT;
			}
			for (i = 0; i < count; i++)
				if (vw_editor_undo(ed)) {
					fprintf(stderr, "%s:%u: undo: %s\n", name,
						lineno, vw_editor_message(ed));
					return ST_EXIT_INPUT;
				}
			continue;
		}
		if (!strcmp(cmd, "rotate")) {
			char *axis = strtok_r(NULL, " \t\r\n", &save);
			char *deg = strtok_r(NULL, " \t\r\n", &save), *end = NULL;
			double d = deg ? strtod(deg, &end) : 0;
			int ax = axis && axis[1] == 0 ? tolower((unsigned char)*axis) - 'x' : -1;
			int i, steps;

			if (ax < 0 || ax > 2 || !deg || *end) {
				fprintf(stderr, "%s:%u: rotate: expected X, Y or Z and "
						"degrees (a multiple of 5)\n",
					name, lineno);
				return ST_EXIT_INPUT;
			}
			/* The editor's steps: use 5-degree steps. */
			steps = (int)(d / 5.0 + (d < 0 ? -0.5 : 0.5));
			for (i = 0; i < abs(steps); i++)
				vw_editor_rotate(ed, ax, steps < 0 ? -1 : 1);
			continue;
		}
		if (!strcmp(cmd, "delete-line"))
			mode = VW_ED_DELETE_LINE;
		else if (!strcmp(cmd, "insert-line"))
			mode = VW_ED_INSERT_LINE;
		else if (!strcmp(cmd, "delete-point"))
			mode = VW_ED_DELETE_POINT;
		else if (!strcmp(cmd, "insert-point"))
			mode = VW_ED_INSERT_POINT;
		else {
			fprintf(stderr, "%s:%u: unknown command '%s'\n", name,
				lineno, cmd);
			return ST_EXIT_INPUT;
		}
		/* Delete-Line switches to Insert-Line by itself; keep it. */
		if (vw_editor_mode(ed) != mode)
			vw_editor_set_mode(ed, mode);
		while ((tok = strtok_r(NULL, " \t\r\n", &save))) {
			uint32_t idx;

			if (parse_index(tok, &idx)) {
				fprintf(stderr, "%s:%u: %s: '%s' is not a point "
						"index\n",
					name, lineno, cmd, tok);
				return ST_EXIT_INPUT;
			}
			rc = vw_editor_pick(ed, idx);
			if (rc) {
				fprintf(stderr, "%s:%u: %s %u: %s\n", name, lineno,
					cmd, idx, vw_editor_message(ed));
				return ST_EXIT_INPUT;
			}
			n_args++;
		}
		if (mode == VW_ED_DELETE_LINE ? n_args != 2 : n_args < 1) {
			fprintf(stderr, "%s:%u: %s: expected %s\n", name, lineno,
				cmd,
				mode == VW_ED_DELETE_LINE ? "two boundary points"
							  : "point indices");
			return ST_EXIT_INPUT;
		}
	}
	if (ferror(f)) {
		fprintf(stderr, "%s: read error\n", name);
		return ST_EXIT_INPUT;
	}
	return 0;
}

static int draw_editor(vw_offscreen *o, const void *ctx, uint8_t *rgba)
{
	return vw_offscreen_draw_editor(o, ctx, rgba);
}

static int save(const char *a, const uint32_t *bound, size_t n_bound,
		const uint32_t *del, size_t n_del)
{
	char path[4096], err[512];
	struct idx_ctx c;
	int rc;

	/* The deletions first: a final_bound never pairs with a stale
	 * delete_point (the triangulation reads both). */
	snprintf(path, sizeof(path), "%s.delete_point", a);
	c.idx = del;
	c.n = n_del;
	rc = st_atomic_write(path, write_indices, &c, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "%s: edit-boundary: %s\n", st_progname, err);
		return ST_EXIT_IO;
	}
	snprintf(path, sizeof(path), "%s.final_bound", a);
	if (access(path, F_OK) == 0)
		fprintf(stderr, "%s: edit-boundary: replacing %s\n", st_progname,
			path);
	c.idx = bound;
	c.n = n_bound;
	rc = st_atomic_write(path, write_indices, &c, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "%s: edit-boundary: %s\n", st_progname, err);
		return ST_EXIT_IO;
	}
	fprintf(stderr, "%s: edit-boundary: wrote %s (%zu vertices) and "
			"%s.delete_point (%zu points)\n",
		st_progname, path, n_bound, a, n_del);
	return ST_EXIT_OK;
}

int st_cmd_edit_boundary(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "boundary", required_argument, NULL, 'b' },
		{ "script", required_argument, NULL, 's' },
		{ "snapshot", required_argument, NULL, 'o' },
		{ "size", required_argument, NULL, 'S' },
		{ "dry-run", no_argument, NULL, 'n' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *a, *bpath = NULL, *script = NULL, *out = NULL;
	char path_fb[4096], path_b[4096], path_del[4096], err[512];
	surf_point *pts = NULL;
	uint32_t *bound = NULL, *del = NULL, *ob = NULL, *od = NULL, bad = 0;
	size_t n_pts = 0, n_bound = 0, n_del = 0, nb = 0, nd = 0;
	vw_editor *ed = NULL;
	int w = 900, h = 800, dry = 0, opt, rc, ret = ST_EXIT_INPUT;

	while ((opt = getopt_long(argc, argv, "nh", opts, NULL)) != -1) {
		switch (opt) {
		case 'b':
			bpath = optarg;
			break;
		case 's':
			script = optarg;
			break;
		case 'o':
			out = optarg;
			break;
		case 'S':
			if (st_parse_size("edit-boundary", optarg, 64, &w, &h))
				return ST_EXIT_USAGE;
			break;
		case 'n':
			dry = 1;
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
		fprintf(stderr, "%s: edit-boundary: expected one points file A "
				"(try 'station edit-boundary --help')\n",
			st_progname);
		return ST_EXIT_USAGE;
	}
	a = argv[optind];
	if (strlen(a) > sizeof(path_fb) - 32) {
		fprintf(stderr, "%s: edit-boundary: %s: name too long\n",
			st_progname, a);
		return ST_EXIT_USAGE;
	}
	snprintf(path_fb, sizeof(path_fb), "%s.final_bound", a);
	snprintf(path_b, sizeof(path_b), "%s.boundary", a);
	snprintf(path_del, sizeof(path_del), "%s.delete_point", a);
	if (!bpath)
		bpath = access(path_fb, F_OK) == 0 ? path_fb : path_b;

	if (read_file(a, 0, 0, &pts, &n_pts, NULL))
		goto out_free;
	if (read_file(bpath, 1, n_pts, NULL, &n_bound, &bound))
		goto out_free;
	if (access(path_del, F_OK) == 0 &&
	    read_file(path_del, 1, n_pts, NULL, &n_del, &del))
		goto out_free;
	rc = vw_editor_new(pts, n_pts, bound, n_bound, del, n_del, &bad, &ed);
	if (rc) {
		if (rc == VW_E_INDEX)
			fprintf(stderr, "%s: edit-boundary: %s: point %u is "
					"outside %s, on it twice, or deleted "
					"(%s)\n",
				st_progname, bpath, bad, a, path_del);
		else if (rc == VW_E_EMPTY)
			fprintf(stderr, "%s: edit-boundary: %s: a boundary needs 3 "
					"vertices at least (%zu)\n",
				st_progname, bpath, n_bound);
		else
			fprintf(stderr, "%s: edit-boundary: %s: %s\n",
				st_progname, a, vw_strerror(rc));
		ret = rc == -ENOMEM ? ST_EXIT_FAIL : ST_EXIT_INPUT;
		goto out_free;
	}
	fprintf(stderr, "%s: edit-boundary: %zu points, boundary %s (%zu "
			"vertices), %zu deleted\n",
		st_progname, n_pts, bpath, n_bound, n_del);

	if (script) {
		FILE *f = strcmp(script, "-") ? fopen(script, "r") : stdin;

		if (!f) {
			fprintf(stderr, "%s: edit-boundary: %s: %s\n", st_progname,
				script, strerror(errno));
			goto out_free;
		}
		ret = run_script(ed, f, strcmp(script, "-") ? script : "<stdin>");
		if (f != stdin)
			fclose(f);
		if (ret)
			goto out_free;
	}
	if (out) {
		ret = st_snapshot_write("edit-boundary", w, h, draw_editor, ed,
					out, 0);
		if (ret || !script)
			goto out_free;
	}
	if (script) {
		const uint32_t *b = vw_editor_boundary(ed, &nb);

		if (vw_editor_check(ed)) {
			fprintf(stderr, "%s: edit-boundary: %s\n", st_progname,
				vw_editor_message(ed));
			ret = ST_EXIT_FAIL;
			goto out_free;
		}
		nd = vw_editor_deleted(ed, NULL, 0);
		od = malloc((nd ? nd : 1) * sizeof(*od));
		if (!od) {
			ret = ST_EXIT_FAIL;
			goto out_free;
		}
		vw_editor_deleted(ed, od, nd);
		ret = dry ? ST_EXIT_OK : save(a, b, nb, od, nd);
		if (dry)
			fprintf(stderr, "%s: edit-boundary: %s (dry run: nothing "
					"written)\n",
				st_progname, vw_editor_message(ed));
		goto out_free;
	}
	if (!st_have_display()) {
		fprintf(stderr, "%s: edit-boundary: no display (DISPLAY is not "
				"set); use --script FILE to edit without one\n",
			st_progname);
		ret = ST_EXIT_DEVICE;
		goto out_free;
	}
	rc = vw_edit_boundary(pts, n_pts, bound, n_bound, del, n_del, a, &ob,
			      &nb, &od, &nd, err, sizeof(err));
	if (rc == VW_E_CANCELLED) {
		fprintf(stderr, "%s: edit-boundary: closed without saving; %s "
				"unchanged\n",
			st_progname, path_fb);
		ret = ST_EXIT_FAIL;
		goto out_free;
	}
	if (rc) {
		fprintf(stderr, "%s: edit-boundary: %s\n", st_progname, err);
		ret = rc == VW_E_NO_DISPLAY || rc == VW_E_NO_GL ? ST_EXIT_DEVICE
								: ST_EXIT_FAIL;
		goto out_free;
	}
	ret = dry ? ST_EXIT_OK : save(a, ob, nb, od, nd);

out_free:
	vw_editor_free(ed);
	free(pts);
	free(bound);
	free(del);
	free(ob);
	free(od);
	return ret;
}
