/*
 * station reconstruct: a dot frame (and its ambient frame) to the points
 * file A, A.labels and dots.tsv, with the calibration of the station.
 */
#include "station/station.h"

#include <errno.h>
#include <getopt.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib/calib.h"
#include "cv/cv.h"
#include "reconstruct/reconstruct.h"
#include "station/pool.h"
#include "surface/surface.h"

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: station reconstruct --calib CALIB.yml --dots DOTS.png [--ambient AMBIENT.png] -o A\n"
		"Finds the projected dots (on dots - ambient), labels each with its\n"
		"projector row and column from the reference marker, triangulates them\n"
		"(camera ray against projector ray) and keeps the subject's lattice.\n\n"
		"Writes:\n"
		"  A          the points, one `x y z` per line, mm, station frame\n"
		"  A.labels   `row col` of each point of A, same order\n"
		"  dots.tsv   beside A: every dot found, `u v area peak row col`\n"
		"             (row/col -1 if the dot has no point)\n"
		"and prints a summary: dots found, labelled, rejected and why.\n\n"
		"Options:\n"
		"  --calib FILE       station calibration (station calibrate station)\n"
		"  --dots FILE        the frame with the projector on (8 or 16 bit grey)\n"
		"  --ambient FILE     the frame with the projector off (recommended)\n"
		"  -o, --output A     the points file to write\n"
		"  --depth-min MM     working range, camera depth (default 800)\n"
		"  --depth-max MM     (default 2500)\n"
		"  --max-miss MM      ray miss above which a label is rejected (default 0.25)\n"
		"  --threads N        threads for detection and labelling (default: one\n"
		"                     per core, at most 8; 1: this thread only). The\n"
		"                     result is the same with any number.\n"
		"  -q, --quiet        no summary\n"
		"  -h, --help         this text\n"
		"Exit codes: 0 ok, 1 reconstruction failed, 2 usage, 3 bad input, 4 output.\n");
}

struct out_ctx {
	const rec_result *res;
	surf_point *pts;
};

static int write_points(FILE *f, void *ctx)
{
	struct out_ctx *c = ctx;

	return surf_points_write(f, c->pts, c->res->n_points);
}

static int write_labels(FILE *f, void *ctx)
{
	struct out_ctx *c = ctx;

	return surf_labels_write(f, c->res->labels, c->res->n_points);
}

static int write_dots(FILE *f, void *ctx)
{
	struct out_ctx *c = ctx;
	size_t i;

	if (fprintf(f, "u\tv\tarea\tpeak\trow\tcol\n") < 0)
		return -EIO;
	for (i = 0; i < c->res->n_dots; i++) {
		const rec_dot *d = &c->res->dots[i];

		if (fprintf(f, "%.4f\t%.4f\t%.0f\t%.1f\t%d\t%d\n", d->u, d->v,
			    d->area, d->peak, (int)d->row, (int)d->col) < 0)
			return -EIO;
	}
	return ferror(f) ? -EIO : 0;
}

static int parse_mm(const char *opt, const char *s, double *out)
{
	char *end;
	double v = strtod(s, &end);

	if (end == s || *end || !(v > 0) || v > 1e6) {
		fprintf(stderr, "%s reconstruct: %s: '%s' is not a positive number of mm\n",
			st_progname, opt, s);
		return -1;
	}
	*out = v;
	return 0;
}

static void summary(const rec_result *res, const char *out)
{
	const rec_summary *m = &res->summary;
	int k;

	printf("%s: %zu points\n", out, res->n_points);
	printf("dots found      %zu (blobs above threshold %zu; rejected: %zu too small, %zu too large, %zu elongated, %zu faint, %zu touching)\n",
	       m->n_dots, m->n_blobs, m->n_rej_small, m->n_rej_large,
	       m->n_rej_shape, m->n_rej_faint, m->n_rej_touching);
	if (m->marker_found)
		printf("marker          at (%.2f, %.2f)\n", m->marker_u, m->marker_v);
	else
		printf("marker          not found\n");
	printf("labelled        %zu (projector rays: %s)\n", m->n_labelled,
	       m->used_ray_table ? "calibration's ray table" : "projector model");
	for (k = 0; k < REC_DOT_N_STATUS; k++)
		if (k != REC_DOT_POINT && m->n_status[k])
			printf("  not kept      %zu: %s\n", m->n_status[k],
			       rec_status_str(k));
	printf("noise           %.2f (sensor units), dot sigma %.2f px\n", m->noise,
	       m->dot_sigma);
	if (res->n_points)
		printf("ray miss        RMS %.3f mm, max %.3f mm; depth %.0f..%.0f mm\n",
		       m->miss_rms_mm, m->miss_max_mm, m->depth_lo_mm,
		       m->depth_hi_mm);
}

int st_cmd_reconstruct(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "calib", required_argument, NULL, 'c' },
		{ "dots", required_argument, NULL, 'd' },
		{ "ambient", required_argument, NULL, 'a' },
		{ "output", required_argument, NULL, 'o' },
		{ "depth-min", required_argument, NULL, 1 },
		{ "depth-max", required_argument, NULL, 2 },
		{ "max-miss", required_argument, NULL, 3 },
		{ "threads", required_argument, NULL, 4 },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *calib_path = NULL, *dots_path = NULL, *amb_path = NULL;
	const char *out = NULL;
	char err[512] = "", path[PATH_MAX], dir[PATH_MAX];
	calib_station st;
	cvw_image dots = { 0 }, amb = { 0 };
	rec_session *s = NULL;
	st_pool *pool = NULL;
	unsigned threads = 0;
	rec_result res;
	rec_opts opts;
	struct out_ctx ctx = { &res, NULL };
	int quiet = 0, opt, ret, rc = ST_EXIT_FAIL;
	size_t i;

	rec_opts_default(&opts);
	optind = 1;
	opterr = 0;
	while ((opt = getopt_long(argc, argv, "c:d:a:o:qh", longopts, NULL)) != -1) {
		switch (opt) {
		case 'c':
			calib_path = optarg;
			break;
		case 'd':
			dots_path = optarg;
			break;
		case 'a':
			amb_path = optarg;
			break;
		case 'o':
			out = optarg;
			break;
		case 1:
			if (parse_mm("--depth-min", optarg, &opts.depth_min))
				return ST_EXIT_USAGE;
			break;
		case 2:
			if (parse_mm("--depth-max", optarg, &opts.depth_max))
				return ST_EXIT_USAGE;
			break;
		case 3:
			if (parse_mm("--max-miss", optarg, &opts.max_miss_mm))
				return ST_EXIT_USAGE;
			break;
		case 4: {
			char *end;
			long v;

			errno = 0;
			v = strtol(optarg, &end, 10);
			if (errno || end == optarg || *end || v < 1 || v > 8) {
				fprintf(stderr, "%s reconstruct: --threads '%s': a whole number from 1 to 8 expected\n",
					st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			threads = (unsigned)v;
			break;
		}
		case 'q':
			quiet = 1;
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			fprintf(stderr, "%s reconstruct: unknown or incomplete option '%s' (try --help)\n",
				st_progname, argv[optind - 1]);
			return ST_EXIT_USAGE;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "%s reconstruct: unexpected argument '%s' (try --help)\n",
			st_progname, argv[optind]);
		return ST_EXIT_USAGE;
	}
	if (!calib_path || !dots_path || !out) {
		fprintf(stderr, "%s reconstruct: --calib, --dots and -o are required (try --help)\n",
			st_progname);
		return ST_EXIT_USAGE;
	}
	if (opts.depth_max <= opts.depth_min) {
		fprintf(stderr, "%s reconstruct: --depth-max must exceed --depth-min\n",
			st_progname);
		return ST_EXIT_USAGE;
	}

	ret = calib_station_load(calib_path, &st, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
		return ST_EXIT_INPUT;
	}
	rc = ST_EXIT_INPUT;
	ret = cvw_image_read(dots_path, &dots, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
		goto out_calib;
	}
	if (amb_path) {
		ret = cvw_image_read(amb_path, &amb, err, sizeof(err));
		if (ret) {
			fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
			goto out_dots;
		}
		if (amb.width != dots.width || amb.height != dots.height ||
		    amb.depth != dots.depth) {
			fprintf(stderr, "%s reconstruct: %s is %dx%d %d-bit but %s is %dx%d %d-bit\n",
				st_progname, amb_path, amb.width, amb.height,
				amb.depth, dots_path, dots.width, dots.height,
				dots.depth);
			goto out_amb;
		}
	}
	ret = rec_session_new(&st, dots.width, dots.height,
			      2 * (size_t)st.projector.rows * st.projector.cols + 4096,
			      &opts, &s, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s and %s: %s\n", st_progname,
			dots_path, calib_path, err[0] ? err : rec_strerror(ret));
		goto out_amb;
	}
	if (threads != 1) {
		/* more threads only make it faster: without them, this one does it all */
		ret = st_pool_new(threads, &pool);
		if (!ret) {
			rec_runner r = st_pool_runner(pool);

			ret = rec_session_set_runner(s, &r);
		}
		if (ret)
			fprintf(stderr, "%s reconstruct: warning: no worker threads (%s): running on one\n",
				st_progname, strerror(-ret));
	}
	if (!quiet)
		fprintf(stderr, "%s reconstruct: %s: detecting, labelling, triangulating\n",
			st_progname, dots_path);
	ret = rec_session_run(s, &dots, amb_path ? &amb : NULL, &res, err,
			      sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s: %s\n", st_progname, dots_path,
			err[0] ? err : rec_strerror(ret));
		rc = ret == -ENOMEM ? ST_EXIT_FAIL :
		     ret == REC_E_SIZE || ret == REC_E_DEPTH ? ST_EXIT_INPUT :
							     ST_EXIT_FAIL;
		goto out_session;
	}

	ctx.pts = malloc((res.n_points + 1) * sizeof(*ctx.pts));
	if (!ctx.pts) {
		fprintf(stderr, "%s reconstruct: out of memory\n", st_progname);
		rc = ST_EXIT_FAIL;
		goto out_session;
	}
	for (i = 0; i < res.n_points; i++) {
		ctx.pts[i].x = res.points[3 * i];
		ctx.pts[i].y = res.points[3 * i + 1];
		ctx.pts[i].z = res.points[3 * i + 2];
	}
	rc = ST_EXIT_IO;
	if (strlen(out) + 16 >= sizeof(path)) {
		fprintf(stderr, "%s reconstruct: %s: name too long\n", st_progname, out);
		goto out_pts;
	}
	ret = st_atomic_write(out, write_points, &ctx, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
		goto out_pts;
	}
	snprintf(path, sizeof(path), "%s.labels", out);
	ret = st_atomic_write(path, write_labels, &ctx, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
		goto out_pts;
	}
	snprintf(dir, sizeof(dir), "%s", out);
	snprintf(path, sizeof(path), "%s/dots.tsv", dirname(dir));
	ret = st_atomic_write(path, write_dots, &ctx, err, sizeof(err));
	if (ret) {
		fprintf(stderr, "%s reconstruct: %s\n", st_progname, err);
		goto out_pts;
	}
	if (!quiet)
		summary(&res, out);
	rc = ST_EXIT_OK;

out_pts:
	free(ctx.pts);
out_session:
	rec_session_free(s);
	st_pool_free(pool);
out_amb:
	cvw_image_release(&amb);
out_dots:
	cvw_image_release(&dots);
out_calib:
	calib_station_free(&st);
	return rc;
}
