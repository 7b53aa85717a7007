/* station quality: thesis 4.1 figures of a model. */
#include "station/cli_surface.h"
#include "station/station.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station quality A [--surface FILE] [--json]\n"
		"Prints the quality of the triangulation of A (thesis 4.1): the mean\n"
		"ratio of the smallest to the largest angle of the triangles in the x-y\n"
		"plane and on the 3-D surface (1 = equilateral, 0.5 = a square lattice\n"
		"split in two), the triangle count and the areas (mm^2).\n\n"
		"  --surface FILE  triangles (default A.surface)\n"
		"  --json          one JSON object on stdout\n"
		"Exit: 0 ok, 1 failed, 2 usage, 3 bad input.\n");
}

int st_cmd_quality(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "surface", required_argument, NULL, 's' },
		{ "json", no_argument, NULL, 'j' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	char srf[PATH_MAX];
	const char *s_path = NULL;
	surf_point *pts = NULL;
	surf_tri *tris = NULL;
	size_t n = 0, n_tris = 0;
	surf_quality q;
	int c, json = 0, rc, e;

	optind = 1;
	opterr = 1;
	while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		switch (c) {
		case 's': s_path = optarg; break;
		case 'j': json = 1; break;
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
	if (!s_path) {
		snprintf(srf, sizeof(srf), "%s.surface", argv[optind]);
		s_path = srf;
	}
	rc = st_file_load_points(argv[optind], &pts, &n);
	if (rc)
		return rc;
	rc = st_file_load_tris(s_path, n, &tris, &n_tris);
	if (rc)
		goto out;
	e = surf_quality_compute(pts, n, tris, n_tris, &q);
	if (e < 0) {
		fprintf(stderr, "%s: %s: %s\n", st_progname, s_path, surf_strerror(e));
		rc = ST_EXIT_INPUT;
		goto out;
	}
	if (json) {
		const char *ch;

		/* the path as a JSON string */
		printf("{\"surface\": \"");
		for (ch = s_path; *ch; ch++) {
			if (*ch == '"' || *ch == '\\')
				printf("\\%c", *ch);
			else if ((unsigned char)*ch < 0x20)
				printf("\\u%04x", (unsigned char)*ch);
			else
				putchar(*ch);
		}
		printf("\", \"points\": %zu, \"triangles\": %zu, "
		       "\"angle_ratio_2d\": %.6f, \"angle_ratio_3d\": %.6f, "
		       "\"area_2d_mm2\": %.3f, \"area_3d_mm2\": %.3f}\n",
		       n, q.n_tris, q.angle_ratio_2d, q.angle_ratio_3d,
		       q.area_2d, q.area_3d);
	} else {
		printf("%s: %zu triangles over %zu points\n"
		       "  mean smallest/largest angle, x-y plane: %.4f\n"
		       "  mean smallest/largest angle, 3-D:       %.4f\n"
		       "  area, x-y plane: %.1f mm^2\n"
		       "  area, 3-D:       %.1f mm^2\n",
		       s_path, q.n_tris, n, q.angle_ratio_2d, q.angle_ratio_3d,
		       q.area_2d, q.area_3d);
	}
	rc = ST_EXIT_OK;
out:
	free(pts);
	free(tris);
	return rc;
}
