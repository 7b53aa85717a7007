/*
 * bench_pipeline: the pipeline's stage times on a scan, in-process (the
 * figures of docs/station.md). Not a pass/fail test: bench_pipeline.sh
 * prints the table over the fixture scans.
 *   test_station_daemon bench_pipeline SCAN_DIR TRUTH_JSON N
 */
#include "harness.h"
#include "truth_calib.h"

#include <errno.h>
#include <limits.h>
#include <unistd.h>

#include "station/config.h"
#include "station/pipeline.h"
#include "station/store.h"

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof(*v), cmp);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int t_bench_pipeline(int argc, char **argv)
{
	char dir[PATH_MAX], calib[PATH_MAX + 16], data[PATH_MAX + 16];
	char conf[PATH_MAX + 64], err[1024];
	double t[7][64];
	st_capture_result r;
	st_capture_req req = { .patient = "bench", .origin = "replay" };
	st_pipeline *p;
	st_store *s;
	st_config cfg;
	size_t n_err;
	int n, i, rc;
	const char *name;

	if (argc < 4)
		return 2;
	n = atoi(argv[3]);
	if (n < 1 || n > 64)
		return 2;
	t_tmpdir(dir, sizeof(dir));
	snprintf(calib, sizeof(calib), "%s/calib.yml", dir);
	snprintf(data, sizeof(data), "%s/data", dir);
	if (t_calib_from_truth(argv[2], calib, 0, 0, 0, 0) < 0)
		return 1;
	snprintf(conf, sizeof(conf), "[station]\ncalibration = %s\n", calib);
	if (st_config_load_string(conf, "bench.conf", dir, &cfg, NULL, NULL,
				  &n_err) < 0)
		return 1;
	rc = st_pipeline_open(&cfg, argv[1], &p, err, sizeof(err));
	if (rc == 0)
		rc = st_store_open(data, &s, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "%s\n", err);
		return 1;
	}
	for (i = 0; i < n; i++) {
		rc = st_pipeline_capture(p, s, &req, NULL, NULL, &r, err, sizeof(err));
		if (rc < 0) {
			fprintf(stderr, "%s\n", err);
			break;
		}
		t[0][i] = r.t.sequence_ms;
		t[1][i] = r.t.reconstruct_ms;
		t[2][i] = r.t.boundary_ms;
		t[3][i] = r.t.mclain_ms;
		t[4][i] = r.t.reconstruct_ms + r.t.boundary_ms + r.t.mclain_ms;
		t[5][i] = r.t.encode_ms;
		t[6][i] = r.t.write_ms;
		t_rmtree(r.visit);
	}
	st_store_close(s);
	st_pipeline_close(p);
	t_rmtree(dir);
	if (i < n)
		return 1;
	name = strrchr(argv[1], '/');
	name = name ? name + 1 : argv[1];
	printf("| %-20s | %5zu | %5zu | %6zu | %8.1f | %8.1f | %6.2f | %6.2f | %8.1f | %7.1f | %6.1f |\n",
	       name, r.n_dots, r.n_points, r.n_triangles, median(t[0], n),
	       median(t[1], n), median(t[2], n), median(t[3], n),
	       median(t[4], n), median(t[5], n), median(t[6], n));
	return 0;
}
