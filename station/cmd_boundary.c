/* station boundary: generate A.boundary (thesis 3.5.3, or from labels). */
#include "station/cli_surface.h"
#include "station/station.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station boundary A [--grid RxC] [--from-labels|--thesis]\n"
		"                          [--delete FILE] [-o FILE] [--force|--new-version]\n"
		"Generates the boundary of the points in A (one 'x y z' per line) and\n"
		"writes A.boundary: point indices, counter-clockwise seen from +z.\n\n"
		"  --from-labels   the outer contour of the labelled lattice (A.labels)\n"
		"  --thesis        the grid method of thesis 3.5.3, with concavity tracing\n"
		"                  (default: --from-labels if A.labels exists, else --thesis)\n"
		"  --grid RxC      grid rows x columns (default 35x40 for 2,000 points,\n"
		"                  scaled by sqrt(n))\n"
		"  --delete FILE   points to leave out (default A.delete_point if present)\n"
		"  -o FILE         output (default A.boundary)\n"
		"  --force         overwrite an existing output\n"
		"  --new-version   write the next free FILE.2, FILE.3, ... instead\n"
		"Exit: 0 ok, 1 failed, 2 usage, 3 bad input, 4 output not written.\n");
}

int st_cmd_boundary(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "grid", required_argument, NULL, 'g' },
		{ "from-labels", no_argument, NULL, 'l' },
		{ "thesis", no_argument, NULL, 't' },
		{ "delete", required_argument, NULL, 'd' },
		{ "output", required_argument, NULL, 'o' },
		{ "force", no_argument, NULL, 'f' },
		{ "new-version", no_argument, NULL, 'n' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	char def[PATH_MAX], out[PATH_MAX], del[PATH_MAX];
	const char *o_path = NULL, *d_path = NULL;
	enum st_boundary_method method = ST_BOUNDARY_AUTO;
	unsigned rows = 0, cols = 0;
	int c, force = 0, newv = 0, rc;

	optind = 1;
	opterr = 1;
	while ((c = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
		switch (c) {
		case 'g':
			if (st_parse_grid(optarg, &rows, &cols) < 0) {
				fprintf(stderr, "%s boundary: --grid %s: expected RxC, "
					"each 2..4096\n", st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			break;
		case 'l':
			method = ST_BOUNDARY_LABELS;
			break;
		case 't':
			method = ST_BOUNDARY_THESIS;
			break;
		case 'd':
			d_path = optarg;
			break;
		case 'o':
			o_path = optarg;
			break;
		case 'f':
			force = 1;
			break;
		case 'n':
			newv = 1;
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind + 1 != argc) {
		usage(stderr);
		return ST_EXIT_USAGE;
	}
	if (method == ST_BOUNDARY_LABELS && (rows || cols))
		fprintf(stderr, "%s boundary: --grid is ignored with --from-labels\n",
			st_progname);
	snprintf(def, sizeof(def), "%s.boundary", argv[optind]);
	rc = st_file_output(o_path ? o_path : def, force, newv, out, sizeof(out));
	if (rc)
		return rc;
	if (!d_path) {
		snprintf(del, sizeof(del), "%s.delete_point", argv[optind]);
		if (st_file_exists(del))
			d_path = del;
	}
	return st_stage_boundary(argv[optind], out, method, rows, cols, d_path);
}
