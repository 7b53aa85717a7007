/* station export: the mesh as PLY (binary or ASCII), OBJ or STL. */
#include "station/cli_surface.h"
#include "station/station.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station export A --format ply|obj|stl [--ascii] [--surface FILE]\n"
		"                        [-o FILE] [--force|--new-version]\n"
		"Writes the points of A and the triangles of A.surface as a mesh for\n"
		"MeshLab, CloudCompare or 3D Slicer (vertex i is point i of A; mm).\n\n"
		"  --format F      ply (binary little-endian; --ascii for text), obj, stl\n"
		"  --surface FILE  triangles (default A.surface)\n"
		"  -o FILE         output (default A.ply, A.obj or A.stl)\n"
		"  --force         overwrite an existing output\n"
		"  --new-version   write the next free FILE.2, FILE.3, ... instead\n"
		"Exit: 0 ok, 1 failed, 2 usage, 3 bad input, 4 output not written.\n");
}

int st_cmd_export(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "format", required_argument, NULL, 'F' },
		{ "ascii", no_argument, NULL, 'a' },
		{ "surface", required_argument, NULL, 's' },
		{ "output", required_argument, NULL, 'o' },
		{ "force", no_argument, NULL, 'f' },
		{ "new-version", no_argument, NULL, 'n' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	char def[PATH_MAX], out[PATH_MAX], srf[PATH_MAX];
	const char *o_path = NULL, *s_path = NULL, *fmt_name = NULL, *ext;
	enum st_mesh_format fmt;
	int c, force = 0, newv = 0, ascii = 0, rc;

	optind = 1;
	opterr = 1;
	while ((c = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
		switch (c) {
		case 'F': fmt_name = optarg; break;
		case 'a': ascii = 1; break;
		case 's': s_path = optarg; break;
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
	if (optind + 1 != argc || !fmt_name) {
		if (!fmt_name && optind + 1 == argc)
			fprintf(stderr, "%s export: --format ply|obj|stl is required\n",
				st_progname);
		usage(stderr);
		return ST_EXIT_USAGE;
	}
	if (!strcmp(fmt_name, "ply")) {
		fmt = ascii ? ST_MESH_PLY_ASCII : ST_MESH_PLY;
		ext = "ply";
	} else if (!strcmp(fmt_name, "obj") && !ascii) {
		fmt = ST_MESH_OBJ;
		ext = "obj";
	} else if (!strcmp(fmt_name, "stl") && !ascii) {
		fmt = ST_MESH_STL;
		ext = "stl";
	} else {
		fprintf(stderr, "%s export: --format %s%s: expected ply, obj or stl "
			"(--ascii only with ply)\n", st_progname, fmt_name,
			ascii ? " --ascii" : "");
		return ST_EXIT_USAGE;
	}
	if (!s_path) {
		snprintf(srf, sizeof(srf), "%s.surface", argv[optind]);
		s_path = srf;
	}
	snprintf(def, sizeof(def), "%s.%s", argv[optind], ext);
	rc = st_file_output(o_path ? o_path : def, force, newv, out, sizeof(out));
	if (rc)
		return rc;
	return st_stage_export(argv[optind], s_path, fmt, out);
}
