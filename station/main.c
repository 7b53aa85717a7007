/* station: the technician's and clinician's command line. */
#include "station/station.h"

#include <stdio.h>
#include <string.h>

const char *st_progname = "station";

/* Keep in the order `station --help` shows them. */
static const st_command commands[] = {
	{ "calibrate", "calibrate the camera (chessboard) or the whole station (capture dir)", st_cmd_calibrate },
	{ "reconstruct", "dots to 3-D points: detect, label, triangulate, keep the subject", st_cmd_reconstruct },
	{ "boundary", "generate the boundary of a point set (thesis 3.5.3)", st_cmd_boundary },
	{ "triangulate", "McLain triangulation under the boundary", st_cmd_triangulate },
	{ "quality", "triangle quality and surface measures of a model", st_cmd_quality },
	{ "export", "write the mesh as PLY, OBJ or STL", st_cmd_export },
	{ "edit-boundary", "correct the boundary: delete/insert points and lines (thesis 3.5.4)", st_cmd_edit_boundary },
	{ "model", "the whole package: boundary, triangulate, export", st_cmd_model },
	{ "view", "show the shaded surface, or --snapshot it to a PNG (thesis A.3)", st_cmd_view },
	{ "preview", "live camera view with the detected dots, for placing the subject", st_cmd_preview },
	{ "capture", "capture a visit (through stationd, or --replay DIR in-process)", st_cmd_capture },
	{ "list", "list the visits of the store (SQLite index)", st_cmd_list },
	{ "devices", "cameras (V4L2, libcamera) and GPIO chips/lines found", st_cmd_devices },
};

static void usage(FILE *out)
{
	size_t i;

	fprintf(out,
		"Usage: station COMMAND [OPTIONS] ...\n"
		"Trunk-surface acquisition station (version %s).\n\n"
		"Commands:\n",
		STATION_VERSION);
	for (i = 0; i < sizeof(commands) / sizeof(commands[0]); i++)
		fprintf(out, "  %-14s %s\n", commands[i].name, commands[i].summary);
	fprintf(out,
		"\n`station COMMAND --help` describes each command.\n"
		"Exit codes: 0 ok, 1 the work failed, 2 bad command line, 3 bad or\n"
		"missing input, 4 output not written, 5 device unusable.\n");
}

int main(int argc, char **argv)
{
	size_t i;

	if (argc < 2) {
		usage(stderr);
		return ST_EXIT_USAGE;
	}
	if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
	    !strcmp(argv[1], "help")) {
		usage(stdout);
		return ST_EXIT_OK;
	}
	if (!strcmp(argv[1], "--version")) {
		printf("station %s\n", STATION_VERSION);
		return ST_EXIT_OK;
	}
	for (i = 0; i < sizeof(commands) / sizeof(commands[0]); i++)
		if (!strcmp(argv[1], commands[i].name))
			return commands[i].run(argc - 1, argv + 1);
	fprintf(stderr, "station: unknown command '%s' (try 'station --help')\n",
		argv[1]);
	return ST_EXIT_USAGE;
}
