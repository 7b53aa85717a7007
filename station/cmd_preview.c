/*
 * station preview: the camera's frames as they arrive (a recorded scan
 * replayed, with the simulated projector), each run through the
 * acquisition sequence and the dot detector (and, with a calibration, the
 * labelling), shown with the dots coloured by what became of them and a
 * status line: dot count, points, marker, and whether the subject is well
 * placed in the picture.
 */
#include "station/cli_view.h"
#include "station/station.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib/calib.h"
#include "capture/capture.h"
#include "cv/cv.h"
#include "reconstruct/reconstruct.h"
#include "viewer/viewer.h"

#define PREVIEW_DOT_CAP 16384

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: station preview --replay DIR [OPTIONS]\n"
		"Live view for placing the subject: grabs frames (projector off, on,\n"
		"off, as a capture does), finds the dots and shows them over the dot\n"
		"frame, coloured: green a point on the subject, yellow no label,\n"
		"red a rejected label, blue-grey off the subject (wall), magenta the\n"
		"reference marker. The status line gives the counts and whether the\n"
		"subject is well placed.\n\n"
		"Options:\n"
		"  --replay DIR       a recorded scan (ambient.png, dots.png), replayed\n"
		"                     with the simulated projector\n"
		"  --calib FILE       station calibration: label the dots (without it\n"
		"                     detection only)\n"
		"  --frames N         stop after N frames (default: until the window\n"
		"                     is closed; 1 with --snapshot)\n"
		"  --snapshot OUT.png render the last frame offscreen to a PNG (no\n"
		"                     window, no display needed)\n"
		"  --size WxH         window or snapshot size (default 960x640)\n"
		"  -h, --help         this text\n\n"
		"Keys: Q, E or Esc close the window.\n"
		"Exit codes: 0 ok, 1 a frame failed, 2 usage, 3 bad input (scan or\n"
		"calibration), 4 snapshot not written, 5 no display or no OpenGL.\n");
}

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
	(void)sig;
	stop_requested = 1;
}

static enum vw_mark_state mark_state(const rec_dot *d, int labelled)
{
	if (d->marker)
		return VW_MARK_MARKER;
	if (!labelled)
		return VW_MARK_UNLABELLED;
	switch (d->status) {
	case REC_DOT_POINT:
		return VW_MARK_POINT;
	case REC_DOT_DETACHED:
		return VW_MARK_DETACHED;
	case REC_DOT_MISS:
	case REC_DOT_CONFLICT:
	case REC_DOT_AMBIGUOUS:
		return VW_MARK_REJECTED;
	default:
		return VW_MARK_UNLABELLED;
	}
}

/*
 * The placement verdict from the subject's dots (points, or every dot
 * without labels): their centroid within 6 % of the picture's width of its
 * centre left to right (the floor marks put the patient there: 80 mm at
 * 1.3 m; the fixtures' centred subjects are within 2 %, the one moved 120
 * mm sideways 10 % off) and within 12 % of its height up and down (the
 * patient's height moves the back), and their box clear of the edges by 3 %.
 */
#define PLACE_TOL_U 0.06
#define PLACE_TOL_V 0.12

static void placement(const vw_mark *m, size_t n, int labelled, int w, int h,
		      char *out, size_t len)
{
	double su = 0, sv = 0, lo_u = INFINITY, hi_u = -INFINITY;
	double lo_v = INFINITY, hi_v = -INFINITY, cu, cv;
	size_t i, k = 0;

	for (i = 0; i < n; i++) {
		if (labelled ? m[i].state != VW_MARK_POINT
			     : m[i].state == VW_MARK_MARKER)
			continue;
		su += m[i].u;
		sv += m[i].v;
		lo_u = fmin(lo_u, m[i].u);
		hi_u = fmax(hi_u, m[i].u);
		lo_v = fmin(lo_v, m[i].v);
		hi_v = fmax(hi_v, m[i].v);
		k++;
	}
	if (k < 50) {
		snprintf(out, len, "NO SUBJECT IN VIEW");
		return;
	}
	cu = su / k / w - 0.5;
	cv = sv / k / h - 0.5;
	if (lo_u < 0.03 * w || hi_u > 0.97 * w || lo_v < 0.03 * h ||
	    hi_v > 0.97 * h)
		snprintf(out, len, "SUBJECT CUT BY THE %s EDGE",
			 lo_u < 0.03 * w ? "LEFT" : hi_u > 0.97 * w ? "RIGHT"
				 : lo_v < 0.03 * h ? "TOP" : "BOTTOM");
	else if (fabs(cu) > PLACE_TOL_U)
		snprintf(out, len, "SUBJECT %s OF CENTRE BY %.0f %%",
			 cu < 0 ? "LEFT" : "RIGHT", 100 * fabs(cu));
	else if (fabs(cv) > PLACE_TOL_V)
		snprintf(out, len, "SUBJECT %s CENTRE BY %.0f %%",
			 cv < 0 ? "ABOVE" : "BELOW", 100 * fabs(cv));
	else
		snprintf(out, len, "WELL PLACED");
}

struct preview {
	calib_station calib;
	int have_calib;
	cap_projector *proj;
	cap_camera *cam;
	cap_camera_info info;
	rec_session *rec;
	cap_sequence_result seq;
	vw_mark *marks;
	char status[256];
	vw_preview_frame frame;
};

static void preview_close(struct preview *p)
{
	cap_sequence_result_free(&p->seq);
	rec_session_free(p->rec);
	cap_camera_close(p->cam);
	cap_projector_close(p->proj);
	if (p->have_calib)
		calib_station_free(&p->calib);
	free(p->marks);
}

static int preview_open(struct preview *p, const char *replay,
			const char *calib)
{
	cap_projector_config pc;
	cap_camera_config cc;
	char m[512];
	int rc;

	memset(p, 0, sizeof(*p));
	if (calib) {
		rc = calib_station_load(calib, &p->calib, m, sizeof(m));
		if (rc < 0) {
			fprintf(stderr, "%s: preview: %s\n", st_progname, m);
			return ST_EXIT_INPUT;
		}
		p->have_calib = 1;
	}
	memset(&pc, 0, sizeof(pc));
	pc.backend = CAP_PROJECTOR_SIM;
	pc.max_on_ms = 1000;
	pc.consumer = "station";
	pc.sim_state_fd = -1;
	rc = cap_projector_open(&pc, &p->proj, m, sizeof(m));
	if (rc < 0) {
		fprintf(stderr, "%s: preview: projector: %s\n", st_progname, m);
		return ST_EXIT_DEVICE;
	}
	memset(&cc, 0, sizeof(cc));
	cc.backend = CAP_BACKEND_REPLAY;
	cc.device = replay;
	cc.projector = p->proj;
	cc.fps = 200;
	rc = cap_camera_open(&cc, &p->cam, m, sizeof(m));
	if (rc < 0) {
		fprintf(stderr, "%s: preview: camera: %s\n", st_progname, m);
		return rc == -ENOENT || rc == CAP_E_REPLAY ? ST_EXIT_INPUT
							   : ST_EXIT_DEVICE;
	}
	rc = cap_camera_start(p->cam);
	if (rc < 0) {
		fprintf(stderr, "%s: preview: camera %s: start: %s\n",
			st_progname, replay, cap_camera_error(p->cam));
		return ST_EXIT_DEVICE;
	}
	cap_camera_get_info(p->cam, &p->info);
	rc = rec_session_new(p->have_calib ? &p->calib : NULL, p->info.width,
			     p->info.height, PREVIEW_DOT_CAP, NULL, &p->rec, m,
			     sizeof(m));
	if (rc < 0) {
		fprintf(stderr, "%s: preview: %s%s%s\n", st_progname,
			calib ? calib : "", calib ? ": " : "", m);
		return ST_EXIT_INPUT;
	}
	p->marks = malloc(PREVIEW_DOT_CAP * sizeof(*p->marks));
	if (!p->marks)
		return ST_EXIT_FAIL;
	return 0;
}

/* One frame: the sequence, detection (and labelling), marks, status. */
static int preview_frame(struct preview *p, unsigned index)
{
	cap_sequence_config sc;
	rec_result res;
	char m[512], place[96];
	size_t i, n;
	int rc, labelled = p->have_calib;

	memset(&sc, 0, sizeof(sc));
	sc.settle_ms = 20;
	sc.off_settle_ms = 20;
	rc = cap_sequence_run(p->cam, p->proj, &sc, &p->seq);
	if (rc < 0) {
		fprintf(stderr, "%s: preview: frame %u: %s\n", st_progname, index,
			p->seq.error);
		return ST_EXIT_FAIL;
	}
	memset(&res, 0, sizeof(res));
	m[0] = 0;
	if (labelled)
		rc = rec_session_run(p->rec, &p->seq.dots, &p->seq.ambient, &res,
				     m, sizeof(m));
	else
		rc = rec_detect(p->rec, &p->seq.dots, &p->seq.ambient, &res, m,
				sizeof(m));
	if (rc < 0 && !res.n_dots) {
		/* Nothing to show but the frame. */
		snprintf(p->status, sizeof(p->status), "FRAME %u: %.200s", index,
			 m[0] ? m : rec_strerror(rc));
		n = 0;
	} else {
		n = res.n_dots < PREVIEW_DOT_CAP ? res.n_dots : PREVIEW_DOT_CAP;
		for (i = 0; i < n; i++) {
			p->marks[i].u = (float)res.dots[i].u;
			p->marks[i].v = (float)res.dots[i].v;
			p->marks[i].state = mark_state(&res.dots[i], labelled && rc == 0);
		}
		placement(p->marks, n, labelled && rc == 0, p->info.width,
			  p->info.height, place, sizeof(place));
		if (labelled && rc == 0)
			snprintf(p->status, sizeof(p->status),
				 "%zu DOTS, %zu POINTS, MARKER %s - %s", res.n_dots,
				 res.summary.n_points,
				 res.summary.marker_found ? "OK" : "MISSING", place);
		else if (labelled)
			snprintf(p->status, sizeof(p->status), "%zu DOTS - %.200s",
				 res.n_dots, m[0] ? m : rec_strerror(rc));
		else
			snprintf(p->status, sizeof(p->status),
				 "%zu DOTS, MARKER %s (NO CALIBRATION) - %s",
				 res.n_dots,
				 res.summary.marker_found ? "OK" : "MISSING", place);
	}
	p->frame.image.width = p->seq.dots.width;
	p->frame.image.height = p->seq.dots.height;
	p->frame.image.depth = p->seq.dots.depth;
	p->frame.image.bit_depth = p->seq.bit_depth;
	p->frame.image.stride = p->seq.dots.stride;
	p->frame.image.data = p->seq.dots.data;
	p->frame.marks = p->marks;
	p->frame.n_marks = n;
	p->frame.status = p->status;
	return 0;
}

static int draw_preview(vw_offscreen *o, const void *ctx, uint8_t *rgba)
{
	return vw_offscreen_draw_preview(o, ctx, rgba);
}

int st_cmd_preview(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "replay", required_argument, NULL, 'r' },
		{ "calib", required_argument, NULL, 'c' },
		{ "frames", required_argument, NULL, 'n' },
		{ "snapshot", required_argument, NULL, 'o' },
		{ "size", required_argument, NULL, 'S' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *replay = NULL, *calib = NULL, *out = NULL;
	struct preview p;
	vw_preview_window *pw = NULL;
	long frames = -1;
	unsigned i;
	char err[512], *end;
	int w = 960, h = 640, opt, rc, ret;
	struct sigaction sa;

	while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		switch (opt) {
		case 'r':
			replay = optarg;
			break;
		case 'c':
			calib = optarg;
			break;
		case 'n':
			frames = strtol(optarg, &end, 10);
			if (end == optarg || *end || frames < 1 || frames > 1000000) {
				fprintf(stderr, "%s: preview: --frames %s: expected "
						"1..1000000\n",
					st_progname, optarg);
				return ST_EXIT_USAGE;
			}
			break;
		case 'o':
			out = optarg;
			break;
		case 'S':
			if (st_parse_size("preview", optarg, 64, &w, &h))
				return ST_EXIT_USAGE;
			break;
		case 'h':
			usage(stdout);
			return ST_EXIT_OK;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind != argc || !replay) {
		fprintf(stderr, "%s: preview: --replay DIR is required (the live "
				"camera is stationd's; try 'station preview "
				"--help')\n",
			st_progname);
		return ST_EXIT_USAGE;
	}
	if (!out && !st_have_display()) {
		fprintf(stderr, "%s: preview: no display (DISPLAY is not set or empty); "
				"use --snapshot OUT.png\n",
			st_progname);
		return ST_EXIT_DEVICE;
	}
	if (out && frames < 0)
		frames = 1;

	ret = preview_open(&p, replay, calib);
	if (ret)
		goto out_close;
	if (!out) {
		rc = vw_preview_window_open(w, h, replay, &pw, err, sizeof(err));
		if (rc) {
			fprintf(stderr, "%s: preview: %s\n", st_progname, err);
			ret = ST_EXIT_DEVICE;
			goto out_close;
		}
	}
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	for (i = 0; (frames < 0 || i < (unsigned long)frames) && !stop_requested;
	     i++) {
		ret = preview_frame(&p, i);
		if (ret)
			goto out_close;
		if (pw) {
			rc = vw_preview_window_show(pw, &p.frame);
			if (rc == 1)
				break;
			if (rc < 0) {
				fprintf(stderr, "%s: preview: drawing: %s\n",
					st_progname, vw_strerror(rc));
				ret = ST_EXIT_DEVICE;
				goto out_close;
			}
		}
		if (frames > 1 || frames < 0)
			fprintf(stderr, "\r%s: preview: frame %u: %s   ",
				st_progname, i, p.status);
	}
	if (frames != 1)
		fputc('\n', stderr);
	fprintf(stderr, "%s: preview: %s\n", st_progname, p.status);
	ret = out ? st_snapshot_write("preview", w, h, draw_preview, &p.frame,
				      out, 0)
		  : ST_EXIT_OK;

out_close:
	vw_preview_window_close(pw);
	preview_close(&p);
	return ret;
}
