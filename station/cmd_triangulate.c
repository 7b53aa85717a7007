/* station triangulate: McLain's triangulation under the boundary -> A.surface. */
#include "station/cli_surface.h"
#include "station/station.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station triangulate A [--boundary FILE | --unconstrained]\n"
		"                             [--delete FILE] [--strict] [-o FILE]\n"
		"                             [--force|--new-version]\n"
		"McLain's triangulation (thesis 3.2-3.5) of the points in A, only inside\n"
		"the boundary; writes A.surface ('i j k' per line, counter-clockwise).\n\n"
		"  --boundary FILE   default A.final_bound if present, else A.boundary\n"
		"  --unconstrained   the whole convex hull, no boundary\n"
		"  --delete FILE     points to leave out (default A.delete_point if present)\n"
		"  --strict          coincident (x,y) points are an error, not left out\n"
		"  -o FILE           output (default A.surface)\n"
		"  --force           overwrite an existing output\n"
		"  --new-version     write the next free FILE.2, FILE.3, ... instead\n"
		"Exit: 0 ok, 1 failed, 2 usage, 3 bad input, 4 output not written.\n");
}

int st_cmd_triangulate(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "boundary", required_argument, NULL, 'b' },
		{ "unconstrained", no_argument, NULL, 'u' },
		{ "delete", required_argument, NULL, 'd' },
		{ "strict", no_argument, NULL, 's' },
		{ "output", required_argument, NULL, 'o' },
		{ "force", no_argument, NULL, 'f' },
		{ "new-version", no_argument, NULL, 'n' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	char def[PATH_MAX], out[PATH_MAX], bnd[PATH_MAX], del[PATH_MAX];
	const char *o_path = NULL, *b_path = NULL, *d_path = NULL, *a;
	int c, force = 0, newv = 0, unconstrained = 0, strict = 0, rc;

	optind = 1;
	opterr = 1;
	while ((c = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
		switch (c) {
		case 'b': b_path = optarg; break;
		case 'u': unconstrained = 1; break;
		case 'd': d_path = optarg; break;
		case 's': strict = 1; break;
		case 'o': o_path = optarg; break;
		case 'f': force = 1; break;
		case 'n': newv = 1; break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind + 1 != argc || (b_path && unconstrained)) {
		usage(stderr);
		return ST_EXIT_USAGE;
	}
	a = argv[optind];
	if (!b_path && !unconstrained) {
		snprintf(bnd, sizeof(bnd), "%s.final_bound", a);
		if (!st_file_exists(bnd))
			snprintf(bnd, sizeof(bnd), "%s.boundary", a);
		if (!st_file_exists(bnd)) {
			fprintf(stderr,
				"%s triangulate: neither %s.final_bound nor %s.boundary "
				"exists (run 'station boundary %s', or pass "
				"--unconstrained)\n", st_progname, a, a, a);
			return ST_EXIT_INPUT;
		}
		b_path = bnd;
	}
	if (!d_path) {
		snprintf(del, sizeof(del), "%s.delete_point", a);
		if (st_file_exists(del))
			d_path = del;
	}
	snprintf(def, sizeof(def), "%s.surface", a);
	rc = st_file_output(o_path ? o_path : def, force, newv, out, sizeof(out));
	if (rc)
		return rc;
	return st_stage_triangulate(a, b_path, d_path, strict, out);
}
