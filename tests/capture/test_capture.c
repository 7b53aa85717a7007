/*
 * tests/capture: the acquisition sequence with a simulated projector and
 * a fake clock, the projector's max-on and switch-off on every exit
 * path, the replay camera, the V4L2 pixel conversions and the trigger
 * debounce. Run as `test_capture <case>`; exit 0 pass, 1 fail, 77 skip.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "capture/capture.h"
#include "capture/internal.h"
#include "tests/check.h"

static int failures;


/* ---- fake clock ---- */

struct fake {
	int64_t now;
};

static int64_t fake_now(void *ctx)
{
	return ((struct fake *)ctx)->now;
}

static int fake_sleep(void *ctx, int64_t t)
{
	struct fake *f = ctx;

	if (t > f->now)
		f->now = t;
	return 0;
}

/* ---- fixtures: our own PNGs ---- */

static char tmpdir[256];

static void cleanup_dir(void)
{
	char p[512];

	if (!tmpdir[0])
		return;
	snprintf(p, sizeof(p), "%s/ambient.png", tmpdir);
	unlink(p);
	snprintf(p, sizeof(p), "%s/dots.png", tmpdir);
	unlink(p);
	snprintf(p, sizeof(p), "%s/state", tmpdir);
	unlink(p);
	rmdir(tmpdir);
}

static int write_png(const char *path, const cvw_image *img)
{
	unsigned char *buf;
	size_t len;
	char err[256];
	FILE *f;
	int rc = cvw_image_encode_png(img, &buf, &len, err, sizeof(err));

	if (rc) {
		fprintf(stderr, "encode %s: %s\n", path, err);
		return rc;
	}
	f = fopen(path, "wb");
	if (!f || fwrite(buf, 1, len, f) != len) {
		fprintf(stderr, "write %s: %s\n", path, strerror(errno));
		free(buf);
		if (f)
			fclose(f);
		return -EIO;
	}
	free(buf);
	return fclose(f) ? -EIO : 0;
}

static uint32_t px(const cvw_image *im, int x, int y)
{
	const uint8_t *row = (const uint8_t *)im->data + y * im->stride;

	return im->depth == 8 ? row[x] : ((const uint16_t *)row)[x];
}

static void setpx(cvw_image *im, int x, int y, uint32_t v)
{
	uint8_t *row = (uint8_t *)im->data + y * im->stride;

	if (im->depth == 8)
		row[x] = (uint8_t)v;
	else
		((uint16_t *)row)[x] = (uint16_t)v;
}

static cvw_image g_amb, g_dots;

/* Ambient: a gradient. Dots: ambient plus bright spots on a grid. */
static int make_scan(int depth)
{
	const char *base = getenv("TMPDIR");
	char p[512];
	int W = 64, H = 48;
	uint32_t maxv = depth == 8 ? 255 : 4095;

	snprintf(tmpdir, sizeof(tmpdir), "%s/capture-test-XXXXXX",
		 base && *base ? base : "/tmp");
	if (!mkdtemp(tmpdir)) {
		fprintf(stderr, "mkdtemp %s: %s\n", tmpdir, strerror(errno));
		tmpdir[0] = 0;
		return -1;
	}
	atexit(cleanup_dir);
	if (cvw_image_new(W, H, depth, &g_amb) || cvw_image_new(W, H, depth, &g_dots))
		return -1;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			uint32_t a = (uint32_t)(10 + x + y) * (maxv / 255);
			uint32_t d = a;
			if (x % 8 >= 3 && x % 8 <= 4 && y % 8 >= 3 && y % 8 <= 4)
				d = maxv - (uint32_t)(x + y);
			setpx(&g_amb, x, y, a);
			setpx(&g_dots, x, y, d);
		}
	snprintf(p, sizeof(p), "%s/ambient.png", tmpdir);
	if (write_png(p, &g_amb))
		return -1;
	snprintf(p, sizeof(p), "%s/dots.png", tmpdir);
	return write_png(p, &g_dots);
}

static int same_image(const cvw_image *a, const cvw_image *b)
{
	if (a->width != b->width || a->height != b->height || a->depth != b->depth)
		return 0;
	for (int y = 0; y < a->height; y++)
		for (int x = 0; x < a->width; x++)
			if (px(a, x, y) != px(b, x, y))
				return 0;
	return 1;
}

/* ---- a rig: fake clock, sim projector, replay camera ---- */

struct rig {
	double fps;
	struct fake fk;
	cap_clock clock;
	cap_projector *proj;
	cap_camera *cam;
	int state_fd;
};

static int rig_eof_only;

static int rig_open(struct rig *r, double fps, int64_t exposure_us,
		    int max_on_ms, cap_replay_fault fault, int64_t t0)
{
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM,
				    .max_on_ms = max_on_ms,
				    .sim_state_fd = -1 };
	cap_camera_config cc = { .backend = CAP_BACKEND_REPLAY,
				 .device = tmpdir,
				 .fps = fps,
				 .exposure_us = exposure_us };
	char err[256];
	int rc;

	memset(r, 0, sizeof(*r));
	r->fps = fps;
	r->fk.now = t0;
	r->clock = (cap_clock){ fake_now, fake_sleep, &r->fk };
	pc.clock = &r->clock;
	rc = cap_projector_open(&pc, &r->proj, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "projector: %s\n", err);
		return rc;
	}
	cc.clock = &r->clock;
	cc.projector = r->proj;
	cc.fault = fault;
	cc.replay_eof_only = rig_eof_only;
	rc = cap_camera_open(&cc, &r->cam, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "camera: %s\n", err);
		cap_projector_close(r->proj);
		return rc;
	}
	rc = cap_camera_start(r->cam);
	if (rc)
		fprintf(stderr, "start: %s\n", cap_camera_error(r->cam));
	return rc;
}

static void rig_close(struct rig *r)
{
	cap_camera_close(r->cam);
	cap_projector_close(r->proj);
}

/*
 * Checks a successful sequence against the projector's own history:
 * the dot frame's exposure lies inside one on-period, after on+settle,
 * the ambient exposure inside an off-period, and the pixels are exactly
 * the recorded frames (never a mix).
 */
static void check_result(struct rig *r, const cap_sequence_config *sc,
			 const cap_sequence_result *res, int64_t exposure_ns)
{
	const cap_sequence_timing *t = &res->timing;
	int64_t ds = t->dots_exposure_start_ns, as = t->ambient_exposure_start_ns;

	CHECK_COUNT(same_image(&res->dots, &g_dots), "dot frame is not dots.png (a mixed or ambient frame)");
	CHECK_COUNT(same_image(&res->ambient, &g_amb), "ambient frame is not ambient.png");
	CHECK_COUNT(ds >= t->projector_on_ns + (int64_t)sc->settle_ms * 1000000,
	      "dot exposure %lld starts before on %lld + settle %d ms",
	      (long long)ds, (long long)t->projector_on_ns, sc->settle_ms);
	CHECK_COUNT(ds + exposure_ns <= t->projector_off_ns,
	      "dot exposure ends %lld after off %lld",
	      (long long)(ds + exposure_ns), (long long)t->projector_off_ns);
	CHECK_COUNT(cap_projector_on_fraction(r->proj, ds, ds + exposure_ns) == 1.0,
	      "projector not on throughout the dot exposure");
	CHECK_COUNT(cap_projector_on_fraction(r->proj, as, as + exposure_ns) == 0.0,
	      "projector not off throughout the ambient exposure");
	CHECK_COUNT(as + exposure_ns <= t->projector_on_ns, "ambient exposure overlaps the switch-on");
	/* no frame waited for in vain: the first usable one starts within a
	 * period of on + settle (two when its start is estimated) */
	int64_t period = (int64_t)(1e9 / r->fps + 0.5);
	int64_t bound = (int64_t)sc->settle_ms * 1000000 + exposure_ns +
			(t->exposure_estimated ? 2 : 1) * period + 1000000;
	if (sc->n_average <= 1)
		CHECK_COUNT(t->projector_off_ns - t->projector_on_ns <= bound,
		      "on for %lld ns, bound %lld", (long long)(t->projector_off_ns - t->projector_on_ns),
		      (long long)bound);
	CHECK_COUNT(!cap_projector_get(r->proj), "projector left on");
	CHECK_COUNT(t->dots_sequence > t->ambient_sequence, "frame order");
}

/* ---- sequence ---- */

static void seq_sweep(int depth)
{
	/* Frame rates, exposures, settle times and phases of the start
	 * against the frame grid: every combination gives clean frames. */
	static const double fps[] = { 15, 30, 60, 90 };
	static const int settle[] = { 0, 1, 7, 20, 33, 50 };
	int runs = 0;

	if (make_scan(depth))
		exit(1);
	for (size_t i = 0; i < sizeof(fps) / sizeof(fps[0]); i++)
		for (size_t j = 0; j < sizeof(settle) / sizeof(settle[0]); j++)
			for (int phase = 0; phase < 7; phase++) {
				struct rig r;
				int64_t period = (int64_t)(1e9 / fps[i] + 0.5);
				int64_t exp_us = (period / 1000) * (2 + phase % 3) / 5;
				cap_sequence_config sc = { .settle_ms = settle[j], .off_settle_ms = 2 };
				cap_sequence_result res = { 0 };
				int rc;

				/* odd phases: end-of-frame timestamps only, the
				 * exposure start is estimated */
				rig_eof_only = phase & 1;
				if (rig_open(&r, fps[i], exp_us, 500, (cap_replay_fault){ 0, 0 },
					     1000000000LL + phase * 3137))
					exit(1);
				sc.clock = &r.clock;
				/* shift the sequence start against the frame grid */
				r.fk.now += period * phase / 7 + phase * 1000;
				rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
				CHECK_COUNT(rc == 0, "fps %g settle %d phase %d: %s", fps[i],
				      settle[j], phase, res.error);
				if (rc == 0) {
					check_result(&r, &sc, &res, exp_us * 1000);
					CHECK_COUNT(res.timing.exposure_estimated == rig_eof_only,
					      "exposure_estimated %d", res.timing.exposure_estimated);
				}
				/* a second run on the same stream reuses the images */
				void *keep = res.dots.data;
				rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
				CHECK_COUNT(rc == 0 && res.dots.data == keep, "second run: %s", res.error);
				if (rc == 0)
					check_result(&r, &sc, &res, exp_us * 1000);
				cap_sequence_result_free(&res);
				rig_close(&r);
				rig_eof_only = 0;
				runs++;
			}
	fprintf(stderr, "%d configurations\n", runs);
}

static void t_sequence_clean_8bit(void)
{
	seq_sweep(8);
}

static void t_sequence_clean_16bit(void)
{
	seq_sweep(16);
}

/* The replay camera really does produce mixed frames when exposed while
 * the projector switches: a naive "grab the next frame" is caught. */
static void t_sequence_naive_is_caught(void)
{
	struct rig r;
	cap_frame f;
	int mixed = 0, stale = 0;

	if (make_scan(8) || rig_open(&r, 30, 30000, 500, (cap_replay_fault){ 0, 0 }, 5000000000LL))
		exit(1);
	for (int k = 0; k < 10; k++) {
		/* a fresh stream: frame 0 is exposed from now for 30 ms;
		 * switch on in its middle and take it */
		cap_camera_stop(r.cam);
		cap_camera_start(r.cam);
		r.fk.now += 15000000 + k * 100000;
		cap_projector_set(r.proj, 1);
		CHECK_COUNT(cap_camera_grab(r.cam, 1000, &f) == 0, "grab");
		if (!same_image(&f.image, &g_dots) && !same_image(&f.image, &g_amb))
			mixed++;
		cap_projector_set(r.proj, 0);
		/* a grab long after: the queue holds stale frames */
		r.fk.now += 500000000;
		cap_projector_set(r.proj, 1);
		CHECK_COUNT(cap_camera_grab(r.cam, 1000, &f) == 0, "grab");
		if (f.exposure_start_ns < cap_projector_last_switch_ns(r.proj))
			stale++;
		cap_projector_set(r.proj, 0);
		r.fk.now += 100000000;
	}
	CHECK_COUNT(mixed == 10, "mixed frames: %d of 10", mixed);
	CHECK_COUNT(stale == 10, "stale frames: %d of 10", stale);
	rig_close(&r);
}

static void t_sequence_stale_queue(void)
{
	struct rig r;
	cap_sequence_config sc = { .settle_ms = 10 };
	cap_sequence_result res = { 0 };
	int rc;

	if (make_scan(8) || rig_open(&r, 30, 10000, 500, (cap_replay_fault){ 0, 0 }, 0))
		exit(1);
	sc.clock = &r.clock;
	/* a previous on-period, then nobody grabs for 2 s: four stale buffers */
	cap_projector_set(r.proj, 1);
	r.fk.now += 100000000;
	cap_projector_set(r.proj, 0);
	r.fk.now += 2000000000;
	rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
	CHECK_COUNT(rc == 0, "%s", res.error);
	if (rc == 0) {
		check_result(&r, &sc, &res, 10000000);
		CHECK_COUNT(res.timing.frames_discarded >= 4, "discarded %u stale frames",
		      res.timing.frames_discarded);
		CHECK_COUNT(res.timing.ambient_exposure_start_ns >= res.timing.start_ns,
		      "ambient frame older than the sequence");
	}
	/* a day without grabbing: still the right frames, at once */
	r.fk.now += 86400LL * 1000000000;
	rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
	CHECK_COUNT(rc == 0, "after a day: %s", res.error);
	if (rc == 0)
		check_result(&r, &sc, &res, 10000000);
	cap_sequence_result_free(&res);
	rig_close(&r);
}

static void t_sequence_average(void)
{
	struct rig r;
	cap_sequence_config sc = { .settle_ms = 5, .n_average = 4 };
	cap_sequence_result res = { 0 };
	int rc;

	if (make_scan(16) || rig_open(&r, 60, 8000, 500, (cap_replay_fault){ 0, 0 }, 0))
		exit(1);
	sc.clock = &r.clock;
	rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
	CHECK_COUNT(rc == 0, "%s", res.error);
	if (rc == 0) {
		check_result(&r, &sc, &res, 8000000);
		CHECK_COUNT(res.timing.n_average == 4, "n_average");
		/* all four dot frames inside the on-period */
		int64_t last = res.timing.dots_exposure_start_ns + 3 * 16666667 + 8000000;
		CHECK_COUNT(last <= res.timing.projector_off_ns, "4th frame ends after off");
		CHECK_COUNT(cap_projector_on_fraction(r.proj, res.timing.dots_exposure_start_ns, last - 1000) == 1.0,
		      "projector off during the averaged frames");
	}
	cap_sequence_result_free(&res);
	rig_close(&r);
}

static void expect_off_after_fault(int error)
{
	int seen = 0;

	if (make_scan(8))
		exit(1);
	for (uint64_t at = 0; at < 8; at++) {
		struct rig r;
		/* 30 fps, settle 100 ms: one ambient grab and four dot grabs */
		cap_sequence_config sc = { .settle_ms = 100, .timeout_ms = 200 };
		cap_sequence_result res = { 0 };
		cap_projector_switch h[16];
		size_t n;
		int rc;

		if (rig_open(&r, 30, 10000, 500, (cap_replay_fault){ at, error }, 0))
			exit(1);
		sc.clock = &r.clock;
		rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
		n = cap_projector_history(r.proj, h, 16);
		CHECK_COUNT(!cap_projector_get(r.proj), "fault at grab %llu: projector on",
		      (unsigned long long)at);
		CHECK_COUNT(n >= 1 && !h[(n < 16 ? n : 16) - 1].on, "last switch is not off");
		if (rc) {
			seen++;
			CHECK_COUNT(rc == error, "fault at grab %llu: rc %d (%s), want %d",
			      (unsigned long long)at, rc, cap_strerror(rc), error);
			CHECK_COUNT(strlen(res.error) > 0 && strstr(res.error, "injected"),
			      "message: '%s'", res.error);
		} else {
			/* the fault fell after the last grab of the sequence */
			check_result(&r, &sc, &res, 10000000);
		}
		if (rc && res.timing.projector_on_ns >= 0)
			CHECK_COUNT(res.timing.projector_off_ns >= res.timing.projector_on_ns,
			      "off time not recorded");
		cap_sequence_result_free(&res);
		rig_close(&r);
	}
	CHECK_COUNT(seen == 5, "%d of 8 injected faults hit the sequence, want 5", seen);
}

static void t_sequence_timeout_off(void)
{
	expect_off_after_fault(-ETIMEDOUT);
}

static void t_sequence_enodev_off(void)
{
	expect_off_after_fault(-ENODEV);
}

static void t_sequence_failed_frame_off(void)
{
	expect_off_after_fault(CAP_E_FRAME);
}

static void t_sequence_maxon(void)
{
	struct rig r;
	/* 30 fps, settle 40 ms, max on 50 ms: no frame can start after the
	 * settle and end before the deadline. */
	cap_sequence_config sc = { .settle_ms = 40 };
	cap_sequence_result res = { 0 };
	cap_projector_switch h[16];
	size_t n;
	int rc;

	if (make_scan(8) || rig_open(&r, 30, 20000, 50, (cap_replay_fault){ 0, 0 }, 0))
		exit(1);
	sc.clock = &r.clock;
	rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
	CHECK_COUNT(rc == CAP_E_MAXON, "rc %d (%s): %s", rc, cap_strerror(rc), res.error);
	CHECK_COUNT(!cap_projector_get(r.proj), "projector on");
	n = cap_projector_history(r.proj, h, 16);
	for (size_t i = 1; i < n && i < 16; i++)
		if (h[i - 1].on && !h[i].on)
			CHECK_COUNT(h[i].t_ns - h[i - 1].t_ns <= 50000000,
			      "on for %lld ns > max_on", (long long)(h[i].t_ns - h[i - 1].t_ns));
	fprintf(stderr, "error: %s\n", res.error);
	cap_sequence_result_free(&res);
	rig_close(&r);
}

/* ---- projector ---- */

static void t_projector_maxon_fake(void)
{
	struct fake fk = { 1000 };
	cap_clock c = { fake_now, fake_sleep, &fk };
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM, .max_on_ms = 100,
				    .clock = &c, .sim_state_fd = -1 };
	cap_projector *p;
	cap_projector_switch h[8];
	char err[256];

	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) == 0, "%s", err);
	CHECK_COUNT(cap_projector_set(p, 1) == 0, "on");
	fk.now += 99999999;
	CHECK_COUNT(cap_projector_get(p) == 1, "off before the deadline");
	CHECK_COUNT(cap_projector_check(p) == 0, "check before the deadline");
	fk.now += 5000000; /* past the deadline by 4.999 ms */
	CHECK_COUNT(cap_projector_check(p) == CAP_E_MAXON, "no CAP_E_MAXON");
	CHECK_COUNT(cap_projector_check(p) == 0, "reported twice");
	CHECK_COUNT(cap_projector_get(p) == 0, "still on");
	CHECK_COUNT(cap_projector_set(p, 1) == CAP_E_MAXON, "switched on again without ack");
	CHECK_COUNT(strstr(cap_projector_error(p), "max_on"), "message: %s", cap_projector_error(p));
	size_t n = cap_projector_history(p, h, 8);
	CHECK_COUNT(n == 3 && h[2].forced && h[2].t_ns - h[1].t_ns == 100000000,
	      "forced off at the deadline: n %zu dt %lld", n,
	      n == 3 ? (long long)(h[2].t_ns - h[1].t_ns) : -1LL);
	CHECK_COUNT(cap_projector_set(p, 0) == 0 && cap_projector_set(p, 1) == 0, "ack and on");
	CHECK_COUNT(cap_projector_get(p) == 1, "on after ack");
	cap_projector_close(p);
}

static int read_state(int fd)
{
	char c = '?';

	if (pread(fd, &c, 1, 0) != 1)
		return -1;
	return c == '1' ? 1 : c == '0' ? 0 : -1;
}

static int state_file(void)
{
	char p[512];
	int fd;

	if (make_scan(8))
		exit(1);
	snprintf(p, sizeof(p), "%s/state", tmpdir);
	fd = open(p, O_RDWR | O_CREAT | O_TRUNC, 0600);
	if (fd < 0) {
		fprintf(stderr, "%s: %s\n", p, strerror(errno));
		exit(1);
	}
	return fd;
}

static void t_projector_watchdog_thread(void)
{
	int fd = state_file();
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM, .max_on_ms = 30,
				    .sim_state_fd = fd };
	cap_projector *p;
	char err[256];
	struct timespec ts = { 0, 5000000 };

	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) == 0, "%s", err);
	CHECK_COUNT(read_state(fd) == 0, "not off after open");
	CHECK_COUNT(cap_projector_set(p, 1) == 0, "on");
	CHECK_COUNT(read_state(fd) == 1, "not on");
	/* The owner does nothing (it only watches the line's mirror, without
	 * calling the projector): the watchdog thread must act. */
	int waited = 0;
	while (read_state(fd) == 1 && waited < 2000) {
		while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
			;
		ts = (struct timespec){ 0, 5000000 };
		waited += 5;
	}
	CHECK_COUNT(read_state(fd) == 0, "line still on 2 s after switching on with max_on_ms 30");
	cap_projector_switch h[4];
	size_t n = cap_projector_history(p, h, 4);
	CHECK_COUNT(n == 3 && h[2].forced, "no forced switch recorded");
	if (n == 3) {
		int64_t dt = h[2].t_ns - h[1].t_ns;
		fprintf(stderr, "watchdog switched off after %.2f ms\n", dt / 1e6);
		/* never early; late only by the scheduler's wake-up latency */
		CHECK_COUNT(dt >= 30000000 && dt < 1000000000, "off after %lld ns", (long long)dt);
	}
	CHECK_COUNT(cap_projector_check(p) == CAP_E_MAXON, "not reported");
	cap_projector_close(p);
	close(fd);
}

static void t_projector_close_off(void)
{
	int fd = state_file();
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM, .max_on_ms = 1000,
				    .sim_state_fd = fd };
	cap_projector *p;
	char err[256];

	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) == 0, "%s", err);
	cap_projector_set(p, 1);
	CHECK_COUNT(read_state(fd) == 1, "not on");
	cap_projector_close(p);
	CHECK_COUNT(read_state(fd) == 0, "close left it on");
	cap_projector_close(NULL);
	close(fd);
}

/* The handler a program installs (as docs/capture.md shows): switch
 * off, then die of the signal as if unhandled. */
static void on_fatal_signal(int sig)
{
	cap_projector_emergency_off();
	signal(sig, SIG_DFL);
	raise(sig);
}

/* A child switches on and then dies in the given way; the parent reads
 * the line state the child left. */
static void child_dies(int how)
{
	int fd = state_file();
	int pipefd[2], gofd[2];
	pid_t pid;
	char c;

	if (pipe(pipefd) || pipe(gofd))
		exit(1);
	pid = fork();
	if (pid == 0) {
		cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM,
					    .max_on_ms = 5000, .sim_state_fd = fd };
		cap_projector *p;
		char err[256];
		if (how == SIGTERM || how == SIGINT) {
			struct sigaction sa = { 0 };
			sa.sa_handler = on_fatal_signal;
			sigaction(how, &sa, NULL);
		}
		if (cap_projector_open(&pc, &p, err, sizeof(err)) ||
		    cap_projector_set(p, 1))
			_exit(2);
		if (write(pipefd[1], "r", 1) != 1)
			_exit(2);
		if (how == 0) {
			/* normal exit without closing, once the parent looked */
			if (read(gofd[0], &c, 1) != 1)
				_exit(2);
			exit(0);
		}
		for (;;)
			pause(); /* until the signal */
	}
	close(pipefd[1]);
	CHECK_COUNT(read(pipefd[0], &c, 1) == 1, "child not ready");
	CHECK_COUNT(read_state(fd) == 1, "child did not switch on");
	CHECK_COUNT(write(gofd[1], "g", 1) == 1, "go");
	if (how)
		kill(pid, how);
	int st;
	waitpid(pid, &st, 0);
	if (how)
		CHECK_COUNT(WIFSIGNALED(st) && WTERMSIG(st) == how, "child status 0x%x", st);
	else
		CHECK_COUNT(WIFEXITED(st) && WEXITSTATUS(st) == 0, "child status 0x%x", st);
	CHECK_COUNT(read_state(fd) == 0, "child left the projector on");
	close(pipefd[0]);
	close(gofd[0]);
	close(gofd[1]);
	close(fd);
}

static void t_projector_sigterm_child(void)
{
	child_dies(SIGTERM);
}

static void t_projector_sigint_child(void)
{
	child_dies(SIGINT);
}

static void t_projector_exit_child(void)
{
	child_dies(0);
}

static void t_projector_bad_config(void)
{
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM, .max_on_ms = 0,
				    .sim_state_fd = -1 };
	cap_projector *p = (cap_projector *)&pc;
	char err[256] = "";

	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) == -EINVAL && !p,
	      "max_on_ms 0 accepted");
	CHECK_COUNT(strstr(err, "max_on_ms"), "message: %s", err);
	pc.max_on_ms = 100;
	pc.backend = CAP_PROJECTOR_GPIOD;
	pc.chip = "no-such-gpiochip";
	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) < 0 && !p, "bad chip accepted");
	CHECK_COUNT(strstr(err, "no-such-gpiochip") && strstr(err, "gpiod_chip_open_lookup"),
	      "message: %s", err);
	fprintf(stderr, "%s\n", err);
}

static void t_projector_on_fraction(void)
{
	struct fake fk = { 0 };
	cap_clock c = { fake_now, fake_sleep, &fk };
	cap_projector_config pc = { .backend = CAP_PROJECTOR_SIM, .max_on_ms = 60000,
				    .clock = &c, .sim_state_fd = -1 };
	cap_projector *p;
	char err[256];

	CHECK_COUNT(cap_projector_open(&pc, &p, err, sizeof(err)) == 0, "%s", err);
	/* on [100, 200), [300, 350) */
	fk.now = 100; cap_projector_set(p, 1);
	fk.now = 200; cap_projector_set(p, 0);
	fk.now = 300; cap_projector_set(p, 1);
	fk.now = 350; cap_projector_set(p, 0);
	CHECK_COUNT(cap_projector_on_fraction(p, 0, 100) == 0, "before");
	CHECK_COUNT(cap_projector_on_fraction(p, 100, 200) == 1, "inside");
	CHECK_COUNT(cap_projector_on_fraction(p, 150, 250) == 0.5, "half");
	CHECK_COUNT(cap_projector_on_fraction(p, 0, 400) == 150.0 / 400, "two periods");
	CHECK_COUNT(cap_projector_on_fraction(p, 320, 320) == 1, "instant on");
	CHECK_COUNT(cap_projector_on_fraction(p, 360, 360) == 0, "instant off");
	CHECK_COUNT(cap_projector_last_switch_ns(p) == 350, "last switch");
	/* more than the 256 kept: the oldest are forgotten, the newest hold */
	for (int i = 0; i < 600; i++) {
		fk.now = 1000 + 10 * i;
		cap_projector_set(p, !(i & 1));
	}
	CHECK_COUNT(cap_projector_on_fraction(p, 1000 + 10 * 598, 1000 + 10 * 599) == 1, "recent");
	CHECK_COUNT(cap_projector_on_fraction(p, 1000 + 10 * 599, 1000 + 10 * 600) == 0, "recent off");
	cap_projector_close(p);
}

/* ---- replay ---- */

static void t_replay_by_state(void)
{
	struct rig r;
	cap_frame f;

	if (make_scan(16) || rig_open(&r, 50, 10000, 5000, (cap_replay_fault){ 0, 0 }, 0))
		exit(1);
	CHECK_COUNT(cap_camera_grab(r.cam, 100, &f) == 0, "grab");
	CHECK_COUNT(same_image(&f.image, &g_amb) && f.sequence == 0 && f.bit_depth == 16,
	      "off: not ambient");
	CHECK_COUNT(f.exposure_start_ns == 0 && f.exposure_ns == 10000000 &&
	      f.timestamp_ns == 10000000, "timestamps %lld %lld %lld",
	      (long long)f.exposure_start_ns, (long long)f.exposure_ns,
	      (long long)f.timestamp_ns);
	/* on from 25 ms: frame 1 (20..30 ms) is half exposed, frame 2 fully */
	r.fk.now = 25000000;
	cap_projector_set(r.proj, 1);
	CHECK_COUNT(cap_camera_grab(r.cam, 100, &f) == 0 && f.sequence == 1, "grab 1");
	int ok = 1;
	for (int y = 0; y < f.image.height; y++)
		for (int x = 0; x < f.image.width; x++) {
			double want = px(&g_amb, x, y) + 0.5 * ((double)px(&g_dots, x, y) - px(&g_amb, x, y));
			if ((double)px(&f.image, x, y) < want - 0.51 || (double)px(&f.image, x, y) > want + 0.51)
				ok = 0;
		}
	CHECK_COUNT(ok, "half-exposed frame is not the 50 %% mix");
	CHECK_COUNT(cap_camera_grab(r.cam, 100, &f) == 0 && f.sequence == 2, "grab 2");
	CHECK_COUNT(same_image(&f.image, &g_dots), "on: not dots");
	cap_projector_set(r.proj, 0);
	CHECK_COUNT(cap_camera_grab(r.cam, 100, &f) == 0 && f.sequence == 3, "grab 3");
	/* off at 50 ms (time of the last grab), frame 3 is 60..70 ms */
	CHECK_COUNT(same_image(&f.image, &g_amb), "off again: not ambient");
	CHECK_COUNT(cap_camera_grab(r.cam, 5, &f) == -ETIMEDOUT, "a 5 ms timeout with 20 ms frames");
	CHECK_COUNT(cap_camera_fd(r.cam) == -1, "replay fd");
	rig_close(&r);
}

static void t_replay_bad_dir(void)
{
	cap_camera_config cc = { .backend = CAP_BACKEND_REPLAY,
				 .device = "no/such/scan" };
	cap_camera *cam = NULL;
	char err[256] = "";
	char p[512];

	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) < 0 && !cam, "opened");
	CHECK_COUNT(strstr(err, "no/such/scan/ambient.png"), "message: %s", err);
	fprintf(stderr, "%s\n", err);
	/* sizes differ */
	if (make_scan(8))
		exit(1);
	cvw_image small;
	cvw_image_new(10, 10, 8, &small);
	snprintf(p, sizeof(p), "%s/dots.png", tmpdir);
	write_png(p, &small);
	cvw_image_release(&small);
	cc.device = tmpdir;
	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) == CAP_E_REPLAY, "size mismatch: %s", err);
	CHECK_COUNT(strstr(err, "64x48") && strstr(err, "10x10"), "message: %s", err);
	fprintf(stderr, "%s\n", err);
	/* truncated PNG */
	FILE *f = fopen(p, "r+b");
	if (f) {
		CHECK_COUNT(ftruncate(fileno(f), 20) == 0, "truncate");
		fclose(f);
	}
	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) < 0, "truncated PNG accepted");
	CHECK_COUNT(strstr(err, "dots.png"), "message: %s", err);
	fprintf(stderr, "%s\n", err);
}

/* A committed fixture scan (fixtures/scans/<name>, rendered by the
 * simulator): the sequence serves exactly its two frames. */
static const char *scan_arg;

static int t_replay_fixture_scan(void)
{
	char p[1024], err[256];
	struct stat st;
	struct rig r;
	cap_sequence_config sc = { .settle_ms = 15, .n_average = 2 };
	cap_sequence_result res = { 0 };
	int rc;

	if (!scan_arg || stat(scan_arg, &st) < 0) {
		fprintf(stderr, "no fixture scan %s\n", scan_arg ? scan_arg : "(none given)");
		return 77;
	}
	snprintf(tmpdir, sizeof(tmpdir), "%s", scan_arg);
	snprintf(p, sizeof(p), "%s/ambient.png", scan_arg);
	CHECK_COUNT(cvw_image_read(p, &g_amb, err, sizeof(err)) == 0, "%s", err);
	snprintf(p, sizeof(p), "%s/dots.png", scan_arg);
	CHECK_COUNT(cvw_image_read(p, &g_dots, err, sizeof(err)) == 0, "%s", err);
	if (failures || rig_open(&r, 60, 5000, 500, (cap_replay_fault){ 0, 0 }, 0)) {
		tmpdir[0] = 0;
		return 1;
	}
	tmpdir[0] = 0; /* not ours: never cleaned up */
	sc.clock = &r.clock;
	rc = cap_sequence_run(r.cam, r.proj, &sc, &res);
	CHECK_COUNT(rc == 0, "%s", res.error);
	if (rc == 0) {
		check_result(&r, &sc, &res, 5000000);
		fprintf(stderr, "%dx%d %d-bit: on %.1f ms\n", res.dots.width, res.dots.height,
			res.dots.depth, (res.timing.projector_off_ns - res.timing.projector_on_ns) / 1e6);
	}
	cap_sequence_result_free(&res);
	rig_close(&r);
	return 0;
}

/* ---- V4L2 conversions ---- */

static void t_v4l2_y10(void)
{
	uint8_t buf[4 * 40]; /* 3x4 pixels, stride 40 (padded) */
	cvw_image d;
	int ok = 1;

	memset(buf, 0xee, sizeof(buf));
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 3; x++) {
			unsigned v = (unsigned)(x * 300 + y * 7) & 0x3ff;
			/* garbage in the 6 high bits must be masked off */
			unsigned w = v | 0xfc00;
			buf[y * 40 + 2 * x] = (uint8_t)(w & 0xff);
			buf[y * 40 + 2 * x + 1] = (uint8_t)(w >> 8);
		}
	cvw_image_new(3, 4, 16, &d);
	CHECK_COUNT(cap_convert_y10(buf, sizeof(buf), 40, &d) == 0, "convert");
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 3; x++)
			if (px(&d, x, y) != ((unsigned)(x * 300 + y * 7) & 0x3ff))
				ok = 0;
	CHECK_COUNT(ok, "Y10 values");
	CHECK_COUNT(cap_convert_y10(buf, 3 * 40 + 5, 40, &d) == CAP_E_FRAME, "short buffer accepted");
	CHECK_COUNT(cap_convert_y10(buf, sizeof(buf), 4, &d) == -EINVAL, "stride < row accepted");
	cvw_image_release(&d);
}

static void t_v4l2_y10p(void)
{
	/* 4x2 pixels, MIPI RAW10: p0..p3 high bytes, then the low bits */
	static const unsigned v[2][4] = { { 0, 1023, 512, 3 }, { 257, 770, 1, 1022 } };
	uint8_t buf[2 * 6];
	cvw_image d;
	int ok = 1;

	memset(buf, 0, sizeof(buf));
	for (int y = 0; y < 2; y++) {
		uint8_t lo = 0;
		for (int k = 0; k < 4; k++) {
			buf[y * 6 + k] = (uint8_t)(v[y][k] >> 2);
			lo |= (uint8_t)((v[y][k] & 3) << (2 * k));
		}
		buf[y * 6 + 4] = lo;
		buf[y * 6 + 5] = 0xaa; /* padding */
	}
	cvw_image_new(4, 2, 16, &d);
	CHECK_COUNT(cap_convert_y10p(buf, sizeof(buf), 6, &d) == 0, "convert");
	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 4; x++)
			if (px(&d, x, y) != v[y][x])
				ok = 0;
	CHECK_COUNT(ok, "Y10P values");
	cvw_image_release(&d);
}

static void t_v4l2_y16_grey(void)
{
	uint8_t buf[2 * 8];
	cvw_image d16, d8;

	for (int i = 0; i < 16; i++)
		buf[i] = (uint8_t)(i * 17);
	cvw_image_new(3, 2, 16, &d16);
	CHECK_COUNT(cap_convert_y16(buf, sizeof(buf), 8, &d16) == 0, "y16");
	CHECK_COUNT(px(&d16, 0, 0) == (unsigned)(0 | 17 << 8) && px(&d16, 2, 1) == (unsigned)(204 | 221 << 8),
	      "Y16 little endian: %u %u", px(&d16, 0, 0), px(&d16, 2, 1));
	cvw_image_new(5, 2, 8, &d8);
	CHECK_COUNT(cap_convert_grey(buf, sizeof(buf), 8, &d8) == 0, "grey");
	CHECK_COUNT(px(&d8, 4, 1) == 12 * 17 && px(&d8, 0, 1) == 8 * 17, "GREY with stride");
	cvw_image_release(&d16);
	cvw_image_release(&d8);
}

static void t_v4l2_yuyv(void)
{
	uint8_t buf[2 * 12]; /* 4x2, stride 12 */
	cvw_image d;
	int ok = 1;

	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 4; x++) {
			buf[y * 12 + 2 * x] = (uint8_t)(10 * x + 100 * y + 1); /* Y */
			buf[y * 12 + 2 * x + 1] = (uint8_t)(x & 1 ? 200 : 50); /* U / V */
		}
	cvw_image_new(4, 2, 8, &d);
	CHECK_COUNT(cap_convert_yuyv(buf, sizeof(buf), 12, &d) == 0, "convert");
	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 4; x++)
			if (px(&d, x, y) != (unsigned)(10 * x + 100 * y + 1))
				ok = 0;
	CHECK_COUNT(ok, "YUYV luminance");
	CHECK_COUNT(cap_convert_yuyv(buf, 12 + 7, 12, &d) == CAP_E_FRAME, "short accepted");
	cvw_image_release(&d);
}

/*
 * A baseline grey JPEG written here from the standard (ITU T.81): each
 * 8x8 block is constant, so only DC coefficients are coded (quantiser
 * 1, AC all zero: EOB) and the decoder must return the values exactly.
 */
struct bits {
	uint8_t *p;
	size_t n;
	uint32_t acc;
	int nacc;
};

static void put_bits(struct bits *b, uint32_t code, int len)
{
	for (int i = len - 1; i >= 0; i--) {
		b->acc = (b->acc << 1) | ((code >> i) & 1);
		if (++b->nacc == 8) {
			b->p[b->n++] = (uint8_t)b->acc;
			if ((uint8_t)b->acc == 0xff)
				b->p[b->n++] = 0; /* byte stuffing */
			b->acc = 0;
			b->nacc = 0;
		}
	}
}

/* with_dht 0: no DHT segment, as many USB cameras send MJPEG; the
 * decoder must use the standard tables (Annex K.3), so the AC EOB is
 * then coded with the standard luminance AC code 1010. */
static size_t make_jpeg_opt(uint8_t *out, int bw, int bh, const uint8_t *blocks, int with_dht);

static size_t make_jpeg(uint8_t *out, int bw, int bh, const uint8_t *blocks)
{
	return make_jpeg_opt(out, bw, bh, blocks, 1);
}

static size_t make_jpeg_opt(uint8_t *out, int bw, int bh, const uint8_t *blocks, int with_dht)
{
	/* Annex K.3 table K.3: luminance DC code lengths */
	static const uint8_t dc_bits[16] = { 0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0 };
	uint32_t dc_code[12];
	int dc_len[12];
	size_t n = 0;
	int W = bw * 8, H = bh * 8;

	/* canonical Huffman codes from the lengths */
	{
		uint32_t code = 0;
		int k = 0;
		for (int len = 1; len <= 16; len++) {
			for (int i = 0; i < dc_bits[len - 1]; i++) {
				dc_code[k] = code++;
				dc_len[k] = len;
				k++;
			}
			code <<= 1;
		}
	}
#define B(x) (out[n++] = (uint8_t)(x))
	B(0xff); B(0xd8);                           /* SOI */
	B(0xff); B(0xdb); B(0); B(67); B(0);        /* DQT, table 0, 8-bit */
	for (int i = 0; i < 64; i++) B(1);
	B(0xff); B(0xc0); B(0); B(11); B(8);        /* SOF0 */
	B(H >> 8); B(H & 0xff); B(W >> 8); B(W & 0xff);
	B(1); B(1); B(0x11); B(0);
	if (with_dht) {
		B(0xff); B(0xc4); B(0); B(3 + 16 + 12); B(0x00); /* DHT DC0 */
		for (int i = 0; i < 16; i++) B(dc_bits[i]);
		for (int i = 0; i < 12; i++) B(i);
		B(0xff); B(0xc4); B(0); B(3 + 16 + 1); B(0x10);  /* DHT AC0: EOB only */
		B(1); for (int i = 1; i < 16; i++) B(0);
		B(0x00);
	}
	B(0xff); B(0xda); B(0); B(8); B(1); B(1); B(0x00); B(0); B(63); B(0); /* SOS */
	struct bits bs = { out + n, 0, 0, 0 };
	int pred = 0;
	for (int i = 0; i < bw * bh; i++) {
		int dc = 8 * ((int)blocks[i] - 128), diff = dc - pred, mag = diff < 0 ? -diff : diff;
		int cat = 0;
		pred = dc;
		while (mag >> cat)
			cat++;
		put_bits(&bs, dc_code[cat], dc_len[cat]);
		if (cat)
			put_bits(&bs, (uint32_t)(diff < 0 ? diff + (1 << cat) - 1 : diff), cat);
		if (with_dht)
			put_bits(&bs, 0, 1); /* EOB: the one AC code, "0" */
		else
			put_bits(&bs, 0xa, 4); /* EOB in table K.5: 1010 */
	}
	while (bs.nacc)
		put_bits(&bs, 1, 1); /* pad with ones */
	n += bs.n;
	B(0xff); B(0xd9);                           /* EOI */
#undef B
	return n;
}

static void t_v4l2_mjpeg(void)
{
	uint8_t blocks[4 * 3], jpg[4096];
	cvw_image d;
	char err[256] = "";
	size_t len;
	int ok = 1, rc;

	for (int i = 0; i < 12; i++)
		blocks[i] = (uint8_t)(i * 23 + 1);
	len = make_jpeg(jpg, 4, 3, blocks);
	cvw_image_new(32, 24, 8, &d);
	rc = cap_convert_mjpeg(jpg, len, &d, err, sizeof(err));
	CHECK_COUNT(rc == 0, "decode: %d %s", rc, err);
	for (int y = 0; rc == 0 && y < 24; y++)
		for (int x = 0; x < 32; x++)
			if (px(&d, x, y) != blocks[(y / 8) * 4 + x / 8]) {
				if (ok)
					fprintf(stderr, "(%d,%d): %u, want %u\n", x, y,
						px(&d, x, y), blocks[(y / 8) * 4 + x / 8]);
				ok = 0;
			}
	CHECK_COUNT(ok, "MJPEG pixels");
	/* without DHT (the usual USB camera MJPEG) */
	len = make_jpeg_opt(jpg, 4, 3, blocks, 0);
	rc = cap_convert_mjpeg(jpg, len, &d, err, sizeof(err));
	CHECK_COUNT(rc == 0, "decode without DHT: %d %s", rc, err);
	for (int y = 0; ok && rc == 0 && y < 24; y++)
		for (int x = 0; x < 32; x++)
			if (px(&d, x, y) != blocks[(y / 8) * 4 + x / 8])
				ok = 0;
	CHECK_COUNT(ok, "MJPEG pixels without DHT");
	/* a corrupt frame is a failed frame, not a crash */
	memset(jpg + 30, 0x5a, 40);
	rc = cap_convert_mjpeg(jpg, 60, &d, err, sizeof(err));
	CHECK_COUNT(rc == CAP_E_FRAME, "corrupt JPEG: %d", rc);
	/* wrong size */
	cvw_image_release(&d);
	cvw_image_new(16, 16, 8, &d);
	len = make_jpeg(jpg, 4, 3, blocks);
	rc = cap_convert_mjpeg(jpg, len, &d, err, sizeof(err));
	CHECK_COUNT(rc == CAP_E_FRAME && strstr(err, "32x24"), "size: %d %s", rc, err);
	cvw_image_release(&d);
}

static void t_v4l2_open_errors(void)
{
	cap_camera_config cc = { .backend = CAP_BACKEND_V4L2, .device = "/dev/no-such-video" };
	cap_camera *cam = NULL;
	char err[256] = "";

	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) == -ENOENT && !cam, "opened");
	CHECK_COUNT(strstr(err, "/dev/no-such-video: open"), "message: %s", err);
	fprintf(stderr, "%s\n", err);
	cc.device = "/dev/null";
	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) < 0 && !cam, "/dev/null opened");
	CHECK_COUNT(strstr(err, "/dev/null") && strstr(err, "VIDIOC_QUERYCAP"), "message: %s", err);
	fprintf(stderr, "%s\n", err);
	cc.n_buffers = 1;
	CHECK_COUNT(cap_camera_open(&cc, &cam, err, sizeof(err)) == -EINVAL, "1 buffer");
}

/* ---- trigger ---- */

static void t_trigger_debounce(void)
{
	cap_debounce d;
	const int64_t ms = 1000000;
	int presses = 0;

	cap_debounce_init(&d, 20);
	/* a press with contact bounce, held, a release with bounce */
	static const struct { int t; int v; } ev[] = {
		{ 1000, 1 }, { 1001, 0 }, { 1003, 1 }, { 1004, 0 }, { 1006, 1 },
		{ 1500, 0 }, { 1502, 1 }, { 1503, 0 }, { 1505, 1 }, { 1507, 0 },
		/* a second press 1 s later, clean */
		{ 2500, 1 }, { 2700, 0 },
		/* a glitch shorter than the window after quiet: a press */
		{ 3000, 1 }, { 3001, 0 },
		/* a pulse train with 5 ms gaps (never quiet): one press at most */
		{ 4000, 1 }, { 4005, 0 }, { 4010, 1 }, { 4015, 0 }, { 4020, 1 },
		{ 4025, 0 },
	};
	int accepted_at[8], na = 0;
	for (size_t i = 0; i < sizeof(ev) / sizeof(ev[0]); i++)
		if (cap_debounce_feed(&d, ev[i].t * ms, ev[i].v)) {
			presses++;
			if (na < 8)
				accepted_at[na++] = ev[i].t;
		}
	CHECK_COUNT(presses == 4, "presses %d, want 4", presses);
	CHECK_COUNT(na >= 4 && accepted_at[0] == 1000 && accepted_at[1] == 2500 &&
	      accepted_at[2] == 3000 && accepted_at[3] == 4000, "press times");
	/* window 0: every rising edge from released counts */
	cap_debounce_init(&d, 0);
	presses = 0;
	for (int i = 0; i < 10; i++)
		presses += cap_debounce_feed(&d, i * ms, !(i & 1));
	CHECK_COUNT(presses == 5, "no debounce: %d", presses);
	/* a press that starts inside a release's bounce window but then
	 * holds is found at the next edge; a glitch is one press at most */
	cap_debounce_init(&d, 50);
	CHECK_COUNT(cap_debounce_feed(&d, 0, 1) == 1, "first");
	CHECK_COUNT(cap_debounce_feed(&d, 100 * ms, 0) == 0, "release");
	CHECK_COUNT(cap_debounce_feed(&d, 120 * ms, 1) == 0, "inside the window");
	CHECK_COUNT(cap_debounce_feed(&d, 200 * ms, 0) == 1, "held 80 ms: a press, found late");
	CHECK_COUNT(cap_debounce_feed(&d, 260 * ms, 1) == 1, "after quiet");
	CHECK_COUNT(cap_debounce_feed(&d, 300 * ms, 0) == 0, "release");
	CHECK_COUNT(cap_debounce_feed(&d, 310 * ms, 1) == 0, "bounce");
	CHECK_COUNT(cap_debounce_feed(&d, 320 * ms, 0) == 0, "bounce");
	CHECK_COUNT(cap_debounce_feed(&d, 400 * ms, 1) == 1, "next press");
	CHECK_COUNT(cap_debounce_feed(&d, 400 * ms, 1) == 0, "the same edge twice");
	CHECK_COUNT(cap_debounce_deadline_ns(&d) == -1, "nothing pending");

	/* settling without a further edge: a bounce that ends pressed is a
	 * press once it has held for the window, found by the timer */
	cap_debounce_init(&d, 30);
	CHECK_COUNT(cap_debounce_feed(&d, 0, 0) == 0, "a falling first edge (direction misread)");
	CHECK_COUNT(cap_debounce_feed(&d, 1 * ms, 1) == 0, "bounce");
	CHECK_COUNT(cap_debounce_feed(&d, 2 * ms, 0) == 0, "bounce");
	CHECK_COUNT(cap_debounce_feed(&d, 3 * ms, 1) == 0, "bounce, ends pressed");
	CHECK_COUNT(cap_debounce_deadline_ns(&d) == 33 * ms, "deadline %lld",
	      (long long)cap_debounce_deadline_ns(&d));
	CHECK_COUNT(cap_debounce_settle(&d, 20 * ms) == 0, "settled too early");
	CHECK_COUNT(cap_debounce_settle(&d, 33 * ms) == 1, "held press not found");
	CHECK_COUNT(cap_debounce_settle(&d, 40 * ms) == 0, "found twice");
	CHECK_COUNT(cap_debounce_deadline_ns(&d) == -1, "still pending");
	/* a bounce that ends released settles to released, no press */
	CHECK_COUNT(cap_debounce_feed(&d, 500 * ms, 0) == 0, "release");
	CHECK_COUNT(cap_debounce_feed(&d, 501 * ms, 1) == 0, "bounce");
	CHECK_COUNT(cap_debounce_feed(&d, 502 * ms, 0) == 0, "bounce, ends released");
	CHECK_COUNT(cap_debounce_settle(&d, 600 * ms) == 0, "release bounce made a press");
	CHECK_COUNT(cap_debounce_feed(&d, 700 * ms, 1) == 1, "next clean press");
}

static void t_trigger_bad_chip(void)
{
	cap_trigger_config tc = { .chip = "no-such-gpiochip", .line = 3, .debounce_ms = 20 };
	cap_trigger *t = NULL;
	char err[256] = "";

	CHECK_COUNT(cap_trigger_open(&tc, &t, err, sizeof(err)) < 0 && !t, "opened");
	CHECK_COUNT(strstr(err, "no-such-gpiochip"), "message: %s", err);
	tc.debounce_ms = 5000;
	CHECK_COUNT(cap_trigger_open(&tc, &t, err, sizeof(err)) == -EINVAL, "debounce range");
	CHECK_COUNT(strstr(err, "debounce_ms"), "message: %s", err);
}

/* ---- devices ---- */

struct devcount {
	int n, bad;
};

static int count_dev(const cap_device *d, void *ctx)
{
	struct devcount *c = ctx;

	c->n++;
	if (!d->path[0] || strlen(d->path) >= sizeof(d->path))
		c->bad++;
	fprintf(stderr, "  kind %d %s %s '%s' %s\n", (int)d->kind, d->path, d->driver,
		d->name, d->formats);
	return c->n == 1000 ? 1000 : 0;
}

static int stop_first(const cap_device *d, void *ctx)
{
	(void)d;
	(void)ctx;
	return 42;
}

static int t_devices_list(void)
{
	struct devcount c = { 0, 0 };

	CHECK_COUNT(cap_devices_list(count_dev, &c) == 0, "list");
	CHECK_COUNT(c.bad == 0, "%d malformed entries", c.bad);
	if (c.n == 0) {
		fprintf(stderr, "no video, camera or GPIO device here\n");
		return 77;
	}
	CHECK_COUNT(cap_devices_list(stop_first, NULL) == 42, "early stop not propagated");
	return 0;
}

static void t_strerror(void)
{
	CHECK_COUNT(!strcmp(cap_strerror(CAP_E_MAXON), "projector reached its maximum on-time"), "CAP_E_MAXON");
	CHECK_COUNT(!strcmp(cap_strerror(-ENODEV), strerror(ENODEV)), "errno");
	CHECK_COUNT(!strcmp(cap_strerror(CVW_E_DECODE), cvw_strerror(CVW_E_DECODE)), "cvw");
	CHECK_COUNT(cap_strerror(-99999) != NULL, "unknown");
}

/* ---- dispatch ---- */

struct tcase {
	const char *name;
	void (*fn)(void);
	int (*fn_rc)(void);
};

static const struct tcase cases[] = {
	{ "sequence.clean_8bit", t_sequence_clean_8bit, NULL },
	{ "sequence.clean_16bit", t_sequence_clean_16bit, NULL },
	{ "sequence.naive_is_caught", t_sequence_naive_is_caught, NULL },
	{ "sequence.stale_queue", t_sequence_stale_queue, NULL },
	{ "sequence.average", t_sequence_average, NULL },
	{ "sequence.timeout_off", t_sequence_timeout_off, NULL },
	{ "sequence.enodev_off", t_sequence_enodev_off, NULL },
	{ "sequence.failed_frame_off", t_sequence_failed_frame_off, NULL },
	{ "sequence.maxon", t_sequence_maxon, NULL },
	{ "projector.maxon_fake_clock", t_projector_maxon_fake, NULL },
	{ "projector.watchdog_thread", t_projector_watchdog_thread, NULL },
	{ "projector.close_off", t_projector_close_off, NULL },
	{ "projector.sigterm_child", t_projector_sigterm_child, NULL },
	{ "projector.sigint_child", t_projector_sigint_child, NULL },
	{ "projector.exit_child", t_projector_exit_child, NULL },
	{ "projector.bad_config", t_projector_bad_config, NULL },
	{ "projector.on_fraction", t_projector_on_fraction, NULL },
	{ "replay.by_state", t_replay_by_state, NULL },
	{ "replay.bad_dir", t_replay_bad_dir, NULL },
	{ "replay.fixture_scan", NULL, t_replay_fixture_scan },
	{ "v4l2.y10", t_v4l2_y10, NULL },
	{ "v4l2.y10p", t_v4l2_y10p, NULL },
	{ "v4l2.y16_grey", t_v4l2_y16_grey, NULL },
	{ "v4l2.yuyv", t_v4l2_yuyv, NULL },
	{ "v4l2.mjpeg", t_v4l2_mjpeg, NULL },
	{ "v4l2.open_errors", t_v4l2_open_errors, NULL },
	{ "trigger.debounce", t_trigger_debounce, NULL },
	{ "trigger.bad_chip", t_trigger_bad_chip, NULL },
	{ "devices.list", NULL, t_devices_list },
	{ "errors.strerror", t_strerror, NULL },
};

int main(int argc, char **argv)
{
	if (argc == 2 && !strcmp(argv[1], "--list")) {
		for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++)
			printf("%s\n", cases[i].name);
		return 0;
	}
	if (argc == 3)
		scan_arg = argv[2];
	if (argc != 2 && argc != 3) {
		fprintf(stderr, "usage: %s CASE [SCAN_DIR] | --list\n", argv[0]);
		return 2;
	}
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		if (strcmp(argv[1], cases[i].name))
			continue;
		int rc = 0;
		if (cases[i].fn)
			cases[i].fn();
		else
			rc = cases[i].fn_rc();
		cvw_image_release(&g_amb);
		cvw_image_release(&g_dots);
		if (failures) {
			fprintf(stderr, "%s: %d check(s) failed\n", argv[1], failures);
			return 1;
		}
		return rc;
	}
	fprintf(stderr, "%s: no case %s\n", argv[0], argv[1]);
	return 2;
}
