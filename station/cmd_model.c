/*
 * station model: the thesis's shell-script package (Appendix A.3) without
 * the interactive steps: boundary, triangulate, export. A stage whose
 * output exists is skipped (and says so), so a re-run never overwrites a
 * result; --force re-runs every stage over the old outputs; --new-version
 * triangulates again into the next version (A.surface.2 and A.ply.2, ...)
 * for comparison, keeping the earlier ones.
 */
#include "station/cli_surface.h"
#include "station/cli_view.h"
#include "station/station.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station model A [--new-version] [--force] [--grid RxC]\n"
		"                       [--from-labels|--thesis] [--edit] [--view]\n"
		"                       [--edit-script FILE]\n"
		"The modelling package (thesis Appendix A.3): boundary (A.boundary),\n"
		"triangulation (A.surface), export (A.ply, binary PLY). A stage whose\n"
		"output exists is skipped; the technician's A.final_bound, when present,\n"
		"is used instead of A.boundary, and A.delete_point is honoured.\n\n"
		"  --new-version   triangulate and export again into the next free\n"
		"                  version (A.surface.N, A.ply.N); with --grid the\n"
		"                  boundary too (A.boundary.N)\n"
		"  --force         re-run every stage, overwriting its output\n"
		"  --grid RxC      grid of the thesis boundary method\n"
		"  --from-labels, --thesis   boundary method (see station boundary)\n"
		"  --edit          open the boundary editor (station edit-boundary)\n"
		"                  between boundary and triangulation; the surface\n"
		"                  is then made anew (a new version if one exists),\n"
		"                  and the display opens at the end. Needs a display.\n"
		"  --view          show the surface at the end (station view)\n"
		"  --edit-script FILE   the same correction from an edit script,\n"
		"                  without a display (see station edit-boundary)\n"
		"Exit: 0 ok, 1 failed, 2 usage, 3 bad input, 4 output not written.\n");
}

int st_cmd_model(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "new-version", no_argument, NULL, 'n' },
		{ "force", no_argument, NULL, 'f' },
		{ "grid", required_argument, NULL, 'g' },
		{ "from-labels", no_argument, NULL, 'l' },
		{ "thesis", no_argument, NULL, 't' },
		{ "edit", no_argument, NULL, 'e' },
		{ "view", no_argument, NULL, 'v' },
		{ "edit-script", required_argument, NULL, 'S' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	char bnd[PATH_MAX], fin[PATH_MAX], del[PATH_MAX], srf[PATH_MAX];
	char ply[PATH_MAX], out[PATH_MAX + 64], srf_new[PATH_MAX + 64];
	char bout[PATH_MAX], suffix[32] = "";
	const char *use_srf = srf;
	const char *a, *use_bnd, *d_path = NULL, *script = NULL;
	enum st_boundary_method method = ST_BOUNDARY_AUTO;
	unsigned rows = 0, cols = 0;
	int c, force = 0, newv = 0, edit = 0, view = 0, rc;
	double t0 = st_file_now_ms();

	optind = 1;
	opterr = 1;
	while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		switch (c) {
		case 'n': newv = 1; break;
		case 'f': force = 1; break;
		case 'l': method = ST_BOUNDARY_LABELS; break;
		case 't': method = ST_BOUNDARY_THESIS; break;
		case 'e': edit = view = 1; break;
		case 'v': view = 1; break;
		case 'S': edit = 1; script = optarg; break;
		case 'g':
			if (st_parse_grid(optarg, &rows, &cols) < 0) {
				fprintf(stderr, "%s model: --grid %s: expected RxC, each "
					"2..4096\n", st_progname, optarg);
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
	if (optind + 1 != argc || (force && newv)) {
		if (force && newv)
			fprintf(stderr, "%s model: --force and --new-version exclude "
				"each other\n", st_progname);
		usage(stderr);
		return ST_EXIT_USAGE;
	}
	a = argv[optind];
	if (strlen(a) > PATH_MAX - 64) {
		fprintf(stderr, "%s model: %.64s...: name too long\n", st_progname, a);
		return ST_EXIT_USAGE;
	}
	if (!st_file_exists(a)) {
		fprintf(stderr, "%s model: %s: no such points file\n", st_progname, a);
		return ST_EXIT_INPUT;
	}
	snprintf(bnd, sizeof(bnd), "%s.boundary", a);
	snprintf(fin, sizeof(fin), "%s.final_bound", a);
	snprintf(del, sizeof(del), "%s.delete_point", a);
	snprintf(srf, sizeof(srf), "%s.surface", a);
	snprintf(ply, sizeof(ply), "%s.ply", a);
	if (st_file_exists(del))
		d_path = del;
	if (view && !st_have_display()) {
		fprintf(stderr, "%s model: --%s needs a display (DISPLAY is not "
				"set); nothing done\n",
			st_progname, edit ? "edit" : "view");
		return ST_EXIT_DEVICE;
	}

	/* 1. boundary */
	use_bnd = bnd;
	if (st_file_exists(fin) && !(newv && rows)) {
		printf("boundary: skipped, using the technician's %s\n", fin);
		use_bnd = fin;
	} else if (st_file_exists(bnd) && !force && !(newv && rows)) {
		printf("boundary: skipped, %s exists\n", bnd);
	} else {
		rc = st_file_output(bnd, force, newv, bout, sizeof(bout));
		if (rc)
			return rc;
		rc = st_stage_boundary(a, bout, method, rows, cols, d_path);
		if (rc)
			return rc;
		use_bnd = bout;
	}

	/* 1b. the technician's corrections (thesis 3.5.4): the editor starts
	 * from the boundary just chosen and writes A.final_bound and
	 * A.delete_point; the surface under them is a new one. */
	if (edit) {
		char *ed_argv[] = { "edit-boundary", "--boundary", (char *)use_bnd,
				    (char *)a, NULL, NULL, NULL };
		int ed_argc = 4;

		if (script) {
			ed_argv[ed_argc++] = "--script";
			ed_argv[ed_argc++] = (char *)script;
		}
		optind = 0; /* a fresh getopt scan of the new argv */
		rc = st_cmd_edit_boundary(ed_argc, ed_argv);
		if (rc) {
			fprintf(stderr, "%s model: boundary not edited; stopping "
					"before triangulation\n",
				st_progname);
			return rc;
		}
		use_bnd = fin;
		d_path = del;
		if (!force)
			newv = 1;
	}

	/* one version number for the surface and its mesh */
	if (newv && (st_file_exists(srf) || st_file_exists(ply))) {
		unsigned v;

		for (v = 2; v < 100000; v++) {
			char s2[PATH_MAX + 32], p2[PATH_MAX + 32];

			snprintf(s2, sizeof(s2), "%s.%u", srf, v);
			snprintf(p2, sizeof(p2), "%s.%u", ply, v);
			if (!st_file_exists(s2) && !st_file_exists(p2))
				break;
		}
		snprintf(suffix, sizeof(suffix), ".%u", v);
	}

	/* 2. triangulate */
	if (!newv && !force && st_file_exists(srf)) {
		printf("triangulate: skipped, %s exists\n", srf);
	} else {
		snprintf(srf_new, sizeof(srf_new), "%s%s", srf, suffix);
		rc = st_stage_triangulate(a, use_bnd, d_path, 0, srf_new);
		if (rc)
			return rc;
		use_srf = srf_new;
	}

	/* 3. export */
	if (!newv && !force && st_file_exists(ply)) {
		printf("export: skipped, %s exists\n", ply);
	} else {
		snprintf(out, sizeof(out), "%s%s", ply, suffix);
		rc = st_stage_export(a, use_srf, ST_MESH_PLY, out);
		if (rc)
			return rc;
	}
	printf("model: %s done in %.1f ms\n", a, st_file_now_ms() - t0);

	/* 4. display (thesis Appendix A.3) */
	if (view) {
		char *vw_argv[] = { "view", "--surface", (char *)use_srf,
				    (char *)a, NULL };

		optind = 0;
		return st_cmd_view(4, vw_argv);
	}
	return ST_EXIT_OK;
}
