/* station list: the visits in the store, from its SQLite index. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "station/config.h"
#include "station/station.h"
#include "station/store.h"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station list [--patient ID] [--data DIR] [--config FILE] [--reindex]\n"
		"Lists the visits (oldest first): patient, date-time (UTC), points,\n"
		"triangles, mean 3-D angle ratio, note and the visit directory.\n\n"
		"  --patient ID   only this patient's visits\n"
		"  --data DIR     the data directory (default: station.data_dir of the config)\n"
		"  --config FILE  configuration (default $STATION_CONF or ./station.conf)\n"
		"  --reindex      rebuild the index from the visit directories first\n");
}

struct list_ctx {
	size_t n;
};

static int print_row(const st_visit_row *r, void *ctx)
{
	struct list_ctx *c = ctx;

	if (c->n++ == 0)
		printf("%-20s %-22s %7s %7s %6s  %s\n", "PATIENT", "VISIT",
		       "POINTS", "TRIS", "RATIO", "NOTE / PATH");
	printf("%-20s %-22s %7lld %7lld %6.3f  %s%s%s\n", r->patient, r->stamp,
	       r->n_points, r->n_triangles, r->quality,
	       r->note ? r->note : "", r->note && *r->note ? "  " : "", r->path);
	return 0;
}

int st_cmd_list(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "patient", required_argument, NULL, 'p' },
		{ "data", required_argument, NULL, 'd' },
		{ "config", required_argument, NULL, 'c' },
		{ "reindex", no_argument, NULL, 'r' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *patient = NULL, *data = NULL, *conf = NULL;
	char dir[ST_CONFIG_PATH_MAX], err[512], why[160];
	struct list_ctx ctx = { 0 };
	st_config cfg;
	st_store *s;
	int opt, reindex = 0, found, rc;

	optind = 1;
	while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (opt) {
		case 'p':
			patient = optarg;
			break;
		case 'd':
			data = optarg;
			break;
		case 'c':
			conf = optarg;
			break;
		case 'r':
			reindex = 1;
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "station list: unexpected argument '%s'\n",
			argv[optind]);
		return ST_EXIT_USAGE;
	}
	if (patient && st_patient_check(patient, why, sizeof(why)) < 0) {
		fprintf(stderr, "station list: %s\n", why);
		return ST_EXIT_USAGE;
	}
	if (!data) {
		if (st_config_load_cli(conf, &cfg, &found) < 0)
			return ST_EXIT_INPUT;
		if (st_config_path(&cfg, cfg.data_dir, dir, sizeof(dir)) < 0) {
			fprintf(stderr, "station list: data path too long\n");
			return ST_EXIT_INPUT;
		}
		data = dir;
	}
	rc = st_store_open(data, &s, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "station list: %s\n", err);
		return ST_EXIT_INPUT;
	}
	if (reindex) {
		size_t n;

		rc = st_store_reindex(s, &n, err, sizeof(err));
		if (rc < 0) {
			fprintf(stderr, "station list: reindex: %s\n", err);
			st_store_close(s);
			return ST_EXIT_IO;
		}
		fprintf(stderr, "station list: %zu visits indexed\n", n);
	}
	rc = st_store_list(s, patient, print_row, &ctx, err, sizeof(err));
	st_store_close(s);
	if (rc < 0) {
		fprintf(stderr, "station list: %s\n", err);
		return ST_EXIT_INPUT;
	}
	if (!ctx.n)
		fprintf(stderr, "station list: no visits%s%s in %s\n",
			patient ? " of patient " : "", patient ? patient : "",
			data);
	return ST_EXIT_OK;
}
