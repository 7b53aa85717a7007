/*
 * station capture: asks stationd for a capture over its control socket, or
 * with --replay DIR runs the whole pipeline in-process on a recorded scan
 * (replay camera, simulated projector), without a daemon.
 */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "capture/capture.h"
#include "station/config.h"
#include "station/ctl.h"
#include "station/pipeline.h"
#include "station/station.h"
#include "station/store.h"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: station capture [--patient ID] [--note TEXT] [--config FILE]\n"
		"       station capture --replay DIR [--patient ID] [--note TEXT] [--data DIR] [--config FILE]\n"
		"Captures a visit and prints its directory.\n\n"
		"Without --replay, stationd does the capture (the control socket of\n"
		"the config, control.socket). With --replay DIR the whole pipeline runs\n"
		"here on a recorded scan directory (ambient.png, dots.png): sequence\n"
		"with a simulated projector, reconstruction, boundary, McLain, PLY.\n\n"
		"  --patient ID   patient identifier ([A-Za-z0-9_-], 1..64, not\n"
		"                 starting with '-'; default station.default_patient)\n"
		"  --note TEXT    a note stored with the visit\n"
		"  --data DIR     --replay: data directory (default station.data_dir)\n"
		"  --config FILE  configuration (default $STATION_CONF or ./station.conf)\n"
		"  --timeout SEC  how long to wait for the daemon (default 60)\n");
}

static int print_figures(const char *visit, size_t n_dots, size_t n_points,
			 size_t n_tris, const char *boundary, double total_ms)
{
	fprintf(stderr,
		"station capture: %zu dots, %zu points, %zu triangles (boundary from %s), %.0f ms\n",
		n_dots, n_points, n_tris, boundary, total_ms);
	printf("%s\n", visit);
	return fflush(stdout) == 0 ? ST_EXIT_OK : ST_EXIT_IO;
}

static int exit_for(int rc)
{
	if (rc == -ENOSPC || rc == -EIO || rc == -EDQUOT || rc == -EROFS)
		return ST_EXIT_IO;
	if (rc == -ENODEV || rc == -ETIMEDOUT || rc == CAP_E_NOTCAPTURE ||
	    rc == CAP_E_FORMAT || rc == CAP_E_LIBCAMERA)
		return ST_EXIT_DEVICE;
	if (rc == CAP_E_REPLAY || rc == -ENOENT)
		return ST_EXIT_INPUT;
	return ST_EXIT_FAIL;
}

static int run_replay(const st_config *cfg, const char *replay,
		      const char *data, const char *patient, const char *note)
{
	st_capture_req req = { .patient = patient, .note = note,
			       .origin = "replay", .uid = getuid(),
			       .pid = getpid() };
	char dir[ST_CONFIG_PATH_MAX], err[1024];
	st_capture_result res;
	st_pipeline *p;
	st_store *s;
	int rc;

	if (!data) {
		if (st_config_path(cfg, cfg->data_dir, dir, sizeof(dir)) < 0) {
			fprintf(stderr, "station capture: data path too long\n");
			return ST_EXIT_INPUT;
		}
		data = dir;
	}
	fprintf(stderr, "station capture: replaying %s\n", replay);
	rc = st_pipeline_open(cfg, replay, &p, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "station capture: %s\n", err);
		return rc == -ENOENT || rc == CAP_E_REPLAY || rc < -4096 ?
			       ST_EXIT_INPUT : exit_for(rc);
	}
	rc = st_store_open(data, &s, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "station capture: %s\n", err);
		st_pipeline_close(p);
		return ST_EXIT_IO;
	}
	if (st_pipeline_fault_from_env() >= 0)
		st_store_fault_set(s, st_pipeline_fault_from_env(), ENOSPC);
	fprintf(stderr, "station capture: %s\n", st_pipeline_describe(p));
	rc = st_pipeline_capture(p, s, &req, NULL, NULL, &res, err, sizeof(err));
	st_store_close(s);
	st_pipeline_close(p);
	if (rc < 0) {
		fprintf(stderr, "station capture: %s\n", err);
		return exit_for(rc);
	}
	fprintf(stderr,
		"station capture: sequence %.1f ms, reconstruct %.1f ms, boundary %.1f ms, McLain %.1f ms, PNG %.1f ms, write %.1f ms\n",
		res.t.sequence_ms, res.t.reconstruct_ms, res.t.boundary_ms,
		res.t.mclain_ms, res.t.encode_ms, res.t.write_ms);
	return print_figures(res.visit, res.n_dots, res.n_points,
			     res.n_triangles, res.boundary_method, res.t.total_ms);
}

static double num(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsNumber(v) ? v->valuedouble : 0;
}

static int run_daemon(const st_config *cfg, const char *patient,
		      const char *note, int timeout_s)
{
	char sock[ST_CONFIG_PATH_MAX], err[1024];
	cJSON *req, *reply = NULL;
	const cJSON *v, *t;
	int rc;

	if (st_config_path(cfg, cfg->socket_path, sock, sizeof(sock)) < 0) {
		fprintf(stderr, "station capture: socket path too long\n");
		return ST_EXIT_INPUT;
	}
	req = cJSON_CreateObject();
	if (!req)
		return ST_EXIT_FAIL;
	cJSON_AddStringToObject(req, "cmd", "capture");
	cJSON_AddStringToObject(req, "patient", patient);
	if (note)
		cJSON_AddStringToObject(req, "note", note);
	fprintf(stderr, "station capture: asking stationd (%s)\n", sock);
	rc = st_ctl_request(sock, req, timeout_s * 1000, &reply, err, sizeof(err));
	cJSON_Delete(req);
	if (rc < 0) {
		fprintf(stderr, "station capture: %s\n", err);
		return ST_EXIT_DEVICE;
	}
	v = cJSON_GetObjectItemCaseSensitive(reply, "ok");
	if (!cJSON_IsTrue(v)) {
		v = cJSON_GetObjectItemCaseSensitive(reply, "error");
		fprintf(stderr, "station capture: stationd: %s\n",
			cJSON_IsString(v) ? v->valuestring : "failed");
		cJSON_Delete(reply);
		return ST_EXIT_FAIL;
	}
	v = cJSON_GetObjectItemCaseSensitive(reply, "visit");
	if (!cJSON_IsString(v)) {
		fprintf(stderr, "station capture: stationd: reply without a visit\n");
		cJSON_Delete(reply);
		return ST_EXIT_FAIL;
	}
	t = cJSON_GetObjectItemCaseSensitive(reply, "boundary");
	rc = print_figures(v->valuestring, (size_t)num(reply, "n_dots"),
			   (size_t)num(reply, "n_points"),
			   (size_t)num(reply, "n_triangles"),
			   cJSON_IsString(t) ? t->valuestring : "?",
			   num(cJSON_GetObjectItemCaseSensitive(reply, "timings_ms"),
			       "total"));
	cJSON_Delete(reply);
	return rc;
}

int st_cmd_capture(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "patient", required_argument, NULL, 'p' },
		{ "note", required_argument, NULL, 'n' },
		{ "data", required_argument, NULL, 'd' },
		{ "config", required_argument, NULL, 'c' },
		{ "replay", required_argument, NULL, 'r' },
		{ "timeout", required_argument, NULL, 't' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *patient = NULL, *note = NULL, *data = NULL, *conf = NULL;
	const char *replay = NULL;
	char why[160];
	int opt, found, timeout_s = 60;
	st_config cfg;

	optind = 1;
	while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (opt) {
		case 'p':
			patient = optarg;
			break;
		case 'n':
			note = optarg;
			break;
		case 'd':
			data = optarg;
			break;
		case 'c':
			conf = optarg;
			break;
		case 'r':
			replay = optarg;
			break;
		case 't':
			timeout_s = atoi(optarg);
			if (timeout_s <= 0 || timeout_s > 3600) {
				fprintf(stderr, "station capture: --timeout %s: not in 1..3600\n",
					optarg);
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
	if (optind < argc) {
		fprintf(stderr, "station capture: unexpected argument '%s'\n",
			argv[optind]);
		return ST_EXIT_USAGE;
	}
	if (st_config_load_cli(conf, &cfg, &found) < 0)
		return ST_EXIT_INPUT;
	if (!patient)
		patient = cfg.default_patient;
	if (st_patient_check(patient, why, sizeof(why)) < 0) {
		fprintf(stderr, "station capture: %s\n", why);
		return ST_EXIT_USAGE;
	}
	if (note && strlen(note) > 4096) {
		fprintf(stderr, "station capture: --note longer than 4096 characters\n");
		return ST_EXIT_USAGE;
	}
	if (replay)
		return run_replay(&cfg, replay, data, patient, note);
	if (data) {
		fprintf(stderr,
			"station capture: --data needs --replay (stationd writes to its own station.data_dir)\n");
		return ST_EXIT_USAGE;
	}
	return run_daemon(&cfg, patient, note, timeout_s);
}
