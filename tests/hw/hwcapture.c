/*
 * tests/hw/hwcapture.c: runs inside the test VM (see run-vm.sh) against
 * real kernel drivers: v4l2loopback fed by a "virtual projector" (this
 * program's `vproj` mode, which watches the gpio-sim line and writes the
 * dot or the ambient frame), gpio-sim for the projector and trigger
 * lines, vivid for format negotiation, vimc through libcamera.
 * `vprojraw` feeds recorded frames (a fixture scan, converted by
 * hwframe) for the stationd case, where stationd itself captures.
 * Prints "HW-RESULT PASS|FAIL <case> [reason]" per case.
 */
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "capture/capture.h"

static char why[512];
static int bad;

static void fail(const char *fmt, ...)
{
	va_list ap;

	if (bad++)
		return; /* keep the first reason */
	va_start(ap, fmt);
	vsnprintf(why, sizeof(why), fmt, ap);
	va_end(ap);
}

static int result(const char *name)
{
	if (bad)
		printf("HW-RESULT FAIL %s: %s\n", name, why);
	else
		printf("HW-RESULT PASS %s\n", name);
	fflush(stdout);
	int r = bad;
	bad = 0;
	why[0] = 0;
	return r ? 1 : 0;
}

static void msleep(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000 };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

static int read_int(const char *path)
{
	char b[32] = { 0 };
	int fd = open(path, O_RDONLY);
	ssize_t n;

	if (fd < 0)
		return -1;
	n = read(fd, b, sizeof(b) - 1);
	close(fd);
	return n > 0 ? atoi(b) : -1;
}

static void write_str(const char *path, const char *s)
{
	int fd = open(path, O_WRONLY);

	if (fd >= 0) {
		if (write(fd, s, strlen(s)) < 0)
			fail("write %s: %s", path, strerror(errno));
		close(fd);
	}
}

/* The two frames, a function of (x, y) known to both sides. */
static uint8_t amb_px(int x, int y)
{
	return (uint8_t)(20 + ((x * 3 + y * 5) & 0x7f));
}

static uint8_t dot_px(int x, int y)
{
	return x % 16 < 4 && y % 16 < 4 ? (uint8_t)(250 - (x + y) % 7) : amb_px(x, y);
}

static int equals(const cvw_image *im, uint8_t (*f)(int, int), int *x0, int *y0)
{
	for (int y = 0; y < im->height; y++)
		for (int x = 0; x < im->width; x++)
			if (((const uint8_t *)im->data)[y * im->stride + x] != f(x, y)) {
				*x0 = x;
				*y0 = y;
				return 0;
			}
	return 1;
}

/* ---- vproj: the virtual projector feeding v4l2loopback ---- */

#define HOLD_FLAG "/tmp/vproj-hold-when-on"

/* The whole of a raw frame file of exactly len bytes (hwframe's output). */
static uint8_t *read_raw(const char *path, size_t len)
{
	uint8_t *b = malloc(len + 1);
	FILE *f = fopen(path, "rb");
	size_t n = 0;

	if (f && b)
		n = fread(b, 1, len + 1, f);
	if (f)
		fclose(f);
	if (!b || n != len) {
		fprintf(stderr, "vproj: %s: not a %zu-byte raw frame\n", path, len);
		free(b);
		return NULL;
	}
	return b;
}

/* amb/dots NULL: the synthetic frames (amb_px, dot_px). Takes both. */
static int vproj(const char *dev, const char *value_path, int w, int h, int period_ms,
		 uint8_t *amb, uint8_t *dots)
{
	struct v4l2_format f = { .type = V4L2_BUF_TYPE_VIDEO_OUTPUT };
	struct v4l2_streamparm parm = { .type = V4L2_BUF_TYPE_VIDEO_OUTPUT };
	struct timespec next;
	int synthetic = !amb || !dots;
	int fd = open(dev, O_RDWR);

	if (synthetic) {
		free(amb);
		free(dots);
		amb = malloc((size_t)w * h);
		dots = malloc((size_t)w * h);
	}
	if (fd < 0 || !amb || !dots) {
		fprintf(stderr, "vproj: open %s: %s\n", dev, strerror(errno));
		goto fail;
	}
	for (int y = 0; synthetic && y < h; y++)
		for (int x = 0; x < w; x++) {
			amb[y * w + x] = amb_px(x, y);
			dots[y * w + x] = dot_px(x, y);
		}
	f.fmt.pix.width = (unsigned)w;
	f.fmt.pix.height = (unsigned)h;
	f.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
	f.fmt.pix.field = V4L2_FIELD_NONE;
	f.fmt.pix.bytesperline = (unsigned)w;
	f.fmt.pix.sizeimage = (unsigned)(w * h);
	if (ioctl(fd, VIDIOC_S_FMT, &f) < 0) {
		fprintf(stderr, "vproj: %s: VIDIOC_S_FMT: %s\n", dev, strerror(errno));
		goto fail;
	}
	parm.parm.output.timeperframe.numerator = (unsigned)period_ms;
	parm.parm.output.timeperframe.denominator = 1000;
	if (ioctl(fd, VIDIOC_S_PARM, &parm) < 0)
		fprintf(stderr, "vproj: %s: VIDIOC_S_PARM: %s\n", dev, strerror(errno));
	clock_gettime(CLOCK_MONOTONIC, &next);
	for (;;) {
		/* The frame shows what the line says at the moment it is made. */
		int on = read_int(value_path) == 1;
		/* The stall test's flag: a camera that dies once the projector is on. */
		if (on && access(HOLD_FLAG, F_OK) == 0)
			goto next_frame;
		if (write(fd, on ? dots : amb, (size_t)w * h) != (ssize_t)(w * h)) {
			fprintf(stderr, "vproj: write %s: %s\n", dev, strerror(errno));
			goto fail;
		}
next_frame:
		next.tv_nsec += (long)period_ms * 1000000;
		while (next.tv_nsec >= 1000000000) {
			next.tv_nsec -= 1000000000;
			next.tv_sec++;
		}
		clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
	}
fail:
	if (fd >= 0)
		close(fd);
	free(amb);
	free(dots);
	return 1;
}

/* ---- seq: the acquisition sequence on v4l2loopback + gpio-sim ---- */

static void on_fatal(int sig)
{
	cap_projector_emergency_off();
	signal(sig, SIG_DFL);
	raise(sig);
}

static int open_proj(const char *chip, unsigned line, int active_low, int max_on,
		     cap_projector **p)
{
	cap_projector_config pc = { .backend = CAP_PROJECTOR_GPIOD, .chip = chip,
				    .line = line, .active_low = active_low,
				    .max_on_ms = max_on, .sim_state_fd = -1 };
	char err[256];
	int rc = cap_projector_open(&pc, p, err, sizeof(err));

	if (rc)
		fail("%s", err);
	return rc;
}

static int seq(const char *capdev, const char *chip, const char *sys, int w, int h)
{
	char v0[256], v1[256];
	cap_camera_config cc = { .backend = CAP_BACKEND_V4L2, .device = capdev,
				 .width = w, .height = h, .format = CAP_FMT_GREY };
	cap_camera *cam = NULL;
	cap_projector *p = NULL;
	char err[256];
	int fails = 0, x, y;

	snprintf(v0, sizeof(v0), "%s/sim_gpio0/value", sys);
	snprintf(v1, sizeof(v1), "%s/sim_gpio1/value", sys);

	/* 1. five sequences, frames compared with what the projector fed */
	if (!open_proj(chip, 0, 0, 1000, &p)) {
		int rc = cap_camera_open(&cc, &cam, err, sizeof(err));
		if (rc)
			fail("%s", err);
		else if (cap_camera_start(cam))
			fail("%s", cap_camera_error(cam));
		for (int k = 0; !bad && k < 5; k++) {
			cap_sequence_config sc = { .settle_ms = 40, .off_settle_ms = 10,
						   .timeout_ms = 2000 };
			cap_sequence_result res = { 0 };
			rc = cap_sequence_run(cam, p, &sc, &res);
			const cap_sequence_timing *t = &res.timing;
			if (rc)
				fail("run %d: %s (%s)", k, res.error, cap_strerror(rc));
			else if (!equals(&res.ambient, amb_px, &x, &y))
				fail("run %d: ambient differs from the fed frame at (%d,%d)", k, x, y);
			else if (!equals(&res.dots, dot_px, &x, &y))
				fail("run %d: dots differ from the fed frame at (%d,%d)", k, x, y);
			else if (read_int(v0) != 0)
				fail("run %d: line on after the sequence", k);
			printf("  run %d: on %.1f ms, dots exposure from +%.1f ms (seq %llu, est %d), discarded %u, total %.1f ms\n",
			       k, (t->projector_off_ns - t->projector_on_ns) / 1e6,
			       (t->dots_exposure_start_ns - t->projector_on_ns) / 1e6,
			       (unsigned long long)t->dots_sequence, t->exposure_estimated,
			       t->frames_discarded, (t->end_ns - t->start_ns) / 1e6);
			cap_sequence_result_free(&res);
		}
		cap_camera_close(cam);
		cap_projector_close(p);
		if (read_int(v0) != 0)
			fail("line on after close");
	}
	fails += result("hw.v4l2loopback_sequence");

	/* 2. the watchdog thread switches the real line off */
	if (!open_proj(chip, 0, 0, 100, &p)) {
		cap_projector_set(p, 1);
		if (read_int(v0) != 1)
			fail("line not on after set(1): %d", read_int(v0));
		msleep(400);
		if (read_int(v0) != 0)
			fail("line still on 400 ms after set(1) with max_on_ms 100");
		if (cap_projector_check(p) != CAP_E_MAXON)
			fail("max-on not reported");
		cap_projector_close(p);
	}
	fails += result("hw.gpio_watchdog");

	/* 3. active-low: off = high. A released line is not driven: the
	 * board's pull-up (here gpio-sim's) keeps an active-low projector off. */
	char pull1[256];
	snprintf(pull1, sizeof(pull1), "%s/sim_gpio1/pull", sys);
	write_str(pull1, "pull-up");
	if (!open_proj(chip, 1, 1, 1000, &p)) {
		if (read_int(v1) != 1)
			fail("active-low off should read 1, reads %d", read_int(v1));
		cap_projector_set(p, 1);
		if (read_int(v1) != 0)
			fail("active-low on should read 0, reads %d", read_int(v1));
		cap_projector_close(p);
		if (read_int(v1) != 1)
			fail("active-low after close should read 1, reads %d", read_int(v1));
	}
	write_str(pull1, "pull-down");
	fails += result("hw.gpio_active_low");

	/* 4. SIGTERM to a process holding the line on */
	{
		int ready[2];
		if (pipe(ready))
			fail("pipe");
		pid_t pid = fork();
		if (pid == 0) {
			signal(SIGTERM, on_fatal);
			if (open_proj(chip, 0, 0, 5000, &p) || cap_projector_set(p, 1))
				_exit(2);
			if (write(ready[1], "r", 1) != 1)
				_exit(2);
			for (;;)
				pause();
		}
		char c;
		int st = 0;
		if (read(ready[0], &c, 1) != 1)
			fail("child did not start");
		else if (read_int(v0) != 1)
			fail("child's line not on");
		kill(pid, SIGTERM);
		waitpid(pid, &st, 0);
		if (!WIFSIGNALED(st) || WTERMSIG(st) != SIGTERM)
			fail("child status 0x%x", st);
		if (read_int(v0) != 0)
			fail("line on after SIGTERM");
		close(ready[0]);
		close(ready[1]);
	}
	fails += result("hw.gpio_sigterm");
	return fails;
}

/* ---- trigger: debounced edge events from gpio-sim pulls ---- */

static int trigger(const char *chip, const char *sys)
{
	char pull[256];
	cap_trigger_config tc = { .chip = chip, .line = 2, .debounce_ms = 30 };
	cap_trigger *t;
	char err[256];
	int64_t ts = 0;

	snprintf(pull, sizeof(pull), "%s/sim_gpio2/pull", sys);
	write_str(pull, "pull-down");
	if (cap_trigger_open(&tc, &t, err, sizeof(err))) {
		fail("%s", err);
		return result("hw.gpio_trigger");
	}
	/* a press with bounce, held */
	write_str(pull, "pull-up");
	write_str(pull, "pull-down");
	write_str(pull, "pull-up");
	write_str(pull, "pull-down");
	write_str(pull, "pull-up");
	struct pollfd pfd = { .fd = cap_trigger_fd(t), .events = POLLIN };
	if (poll(&pfd, 1, 1000) != 1)
		fail("no edge event within 1 s");
	msleep(100);
	int r = cap_trigger_read(t, &ts);
	if (r != 1)
		fail("bouncy press: %d presses reported (%s)", r, cap_trigger_error(t));
	r = cap_trigger_read(t, &ts);
	if (r != 0)
		fail("second read: %d", r);
	/* release with bounce: no press */
	write_str(pull, "pull-down");
	write_str(pull, "pull-up");
	write_str(pull, "pull-down");
	msleep(100);
	r = cap_trigger_read(t, &ts);
	if (r != 0)
		fail("bouncy release counted as %d press(es)", r);
	/* a clean second press */
	write_str(pull, "pull-up");
	msleep(50);
	r = cap_trigger_read(t, &ts);
	if (r != 1)
		fail("second press: %d", r);
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	int64_t n = (int64_t)now.tv_sec * 1000000000 + now.tv_nsec;
	if (r == 1 && (ts > n || n - ts > 1000000000))
		fail("press time %lld not within the last second of %lld", (long long)ts, (long long)n);
	write_str(pull, "pull-down");
	cap_trigger_close(t);
	return result("hw.gpio_trigger");
}

/* ---- stall: the camera stops delivering (the feeder is stopped) ---- */

static int stall(const char *capdev, const char *chip, const char *sys, int w, int h,
		 pid_t feeder)
{
	char v0[256];
	cap_camera_config cc = { .backend = CAP_BACKEND_V4L2, .device = capdev,
				 .width = w, .height = h, .format = CAP_FMT_GREY };
	cap_camera *cam = NULL;
	cap_projector *p = NULL;
	cap_frame f;
	char err[256];
	int rc;

	snprintf(v0, sizeof(v0), "%s/sim_gpio0/value", sys);
	if (open_proj(chip, 0, 0, 1000, &p))
		return result("hw.v4l2_stall_projector_off");
	if (cap_camera_open(&cc, &cam, err, sizeof(err))) {
		fail("%s", err);
		cap_projector_close(p);
		return result("hw.v4l2_stall_projector_off");
	}
	if (cap_camera_start(cam) || cap_camera_grab(cam, 2000, &f))
		fail("before the stall: %s", cap_camera_error(cam));
	kill(feeder, SIGSTOP);
	msleep(100);
	/* drain what was queued before the stop, then a real timeout */
	for (int k = 0; k < 8 && (rc = cap_camera_grab(cam, 300, &f)) == 0; k++)
		;
	if (rc != -ETIMEDOUT)
		fail("grab with the feeder stopped: %d %s (want -ETIMEDOUT)", rc, cap_camera_error(cam));
	kill(feeder, SIGCONT);
	msleep(100);
	/* now the camera dies while the projector is on */
	FILE *hf = fopen(HOLD_FLAG, "w");
	if (hf)
		fclose(hf);
	cap_sequence_config sc = { .settle_ms = 40, .timeout_ms = 300 };
	cap_sequence_result res = { 0 };
	rc = cap_sequence_run(cam, p, &sc, &res);
	printf("  sequence, camera dead once the projector is on: %s (on at %.3f s, off at %.3f s)\n",
	       res.error, res.timing.projector_on_ns / 1e9, res.timing.projector_off_ns / 1e9);
	if (rc != -ETIMEDOUT)
		fail("sequence: %d (%s), want -ETIMEDOUT", rc, res.error);
	if (res.timing.projector_on_ns < 0)
		fail("the projector was never switched on: the test missed its point");
	if (read_int(v0) != 0)
		fail("projector line on after the camera timed out");
	unlink(HOLD_FLAG);
	msleep(100);
	rc = cap_sequence_run(cam, p, &sc, &res);
	int x, y;
	if (rc)
		fail("after the feeder resumed: %s", res.error);
	else if (!equals(&res.dots, dot_px, &x, &y) || !equals(&res.ambient, amb_px, &x, &y))
		fail("after the feeder resumed: frames differ at (%d,%d)", x, y);
	cap_sequence_result_free(&res);
	cap_camera_close(cam);
	cap_projector_close(p);
	if (read_int(v0) != 0)
		fail("line on after close");
	return result("hw.v4l2_stall_projector_off");
}

/* ---- formats: V4L2 format negotiation on vivid ---- */

static volatile sig_atomic_t alarms;

static void on_alarm(int sig)
{
	(void)sig;
	alarms++;
}

static int formats(const char *dev)
{
	static const struct { enum cap_pixfmt f; const char *name; int depth, bits; } fm[] = {
		{ CAP_FMT_GREY, "GREY", 8, 8 },
		{ CAP_FMT_Y10, "Y10", 16, 10 },
		{ CAP_FMT_Y16, "Y16", 16, 16 },
		{ CAP_FMT_YUYV, "YUYV", 8, 8 },
	};
	int tested = 0;
	/* a signal every 2 ms without SA_RESTART: poll and ioctl see EINTR */
	struct sigaction sa = { .sa_handler = on_alarm };
	struct itimerval it = { { 0, 2000 }, { 0, 2000 } };
	sigaction(SIGALRM, &sa, NULL);
	setitimer(ITIMER_REAL, &it, NULL);

	for (size_t i = 0; i < sizeof(fm) / sizeof(fm[0]); i++) {
		cap_camera_config cc = { .backend = CAP_BACKEND_V4L2, .device = dev,
					 .width = 640, .height = 480, .format = fm[i].f };
		cap_camera *cam;
		cap_frame f;
		char err[256];
		int rc = cap_camera_open(&cc, &cam, err, sizeof(err));
		if (rc == CAP_E_FORMAT) {
			printf("  %s: not offered (%s)\n", fm[i].name, err);
			continue;
		}
		if (rc) {
			fail("%s: %s", fm[i].name, err);
			break;
		}
		tested++;
		if (cap_camera_start(cam))
			fail("%s: %s", fm[i].name, cap_camera_error(cam));
		int64_t last_ts = 0;
		uint64_t last_seq = 0;
		for (int k = 0; !bad && k < 3; k++) {
			rc = cap_camera_grab(cam, 2000, &f);
			if (rc) {
				fail("%s grab %d: %s", fm[i].name, k, cap_camera_error(cam));
				break;
			}
			uint32_t maxv = 0, minv = 0xffff;
			for (int y = 0; y < f.image.height; y += 7)
				for (int x = 0; x < f.image.width; x += 5) {
					const uint8_t *row = (const uint8_t *)f.image.data + y * f.image.stride;
					uint32_t v = f.image.depth == 8 ? row[x] : ((const uint16_t *)row)[x];
					maxv = v > maxv ? v : maxv;
					minv = v < minv ? v : minv;
				}
			if (f.image.width != 640 || f.image.height != 480 ||
			    f.image.depth != fm[i].depth || f.bit_depth != fm[i].bits)
				fail("%s: frame %dx%d depth %d bits %d", fm[i].name, f.image.width,
				     f.image.height, f.image.depth, f.bit_depth);
			else if (maxv >= (1u << fm[i].bits) || maxv == minv)
				fail("%s: values %u..%u", fm[i].name, minv, maxv);
			else if (k && (f.timestamp_ns <= last_ts || f.sequence <= last_seq))
				fail("%s: timestamps/sequence not increasing", fm[i].name);
			printf("  %s frame %d: seq %llu ts %.3f s values %u..%u\n", fm[i].name, k,
			       (unsigned long long)f.sequence, f.timestamp_ns / 1e9, minv, maxv);
			last_ts = f.timestamp_ns;
			last_seq = f.sequence;
		}
		cap_camera_close(cam);
		if (bad)
			break;
	}
	struct itimerval off = { { 0, 0 }, { 0, 0 } };
	setitimer(ITIMER_REAL, &off, NULL);
	printf("  %d signals (EINTR) during the grabs\n", (int)alarms);
	if (tested < 2)
		fail("only %d formats could be negotiated", tested);
	if (alarms < 50)
		fail("only %d signals arrived: EINTR not exercised", (int)alarms);
	return result("hw.vivid_formats");
}

/* ---- unplug: the device disappears while streaming ---- */

static int unplug(const char *dev, const char *unbind, const char *name)
{
	cap_camera_config cc = { .backend = CAP_BACKEND_V4L2, .device = dev,
				 .width = 640, .height = 480, .format = CAP_FMT_GREY };
	cap_camera *cam;
	cap_frame f;
	char err[256];
	int rc;

	if (cap_camera_open(&cc, &cam, err, sizeof(err))) {
		fail("%s", err);
		return result("hw.v4l2_unplug");
	}
	if (cap_camera_start(cam) || cap_camera_grab(cam, 2000, &f))
		fail("before unplug: %s", cap_camera_error(cam));
	write_str(unbind, name); /* the driver lets go of the device */
	for (int k = 0; !bad && k < 10; k++) {
		rc = cap_camera_grab(cam, 2000, &f);
		if (rc == -ENODEV) {
			printf("  grab %d after unbind: %s\n", k, cap_camera_error(cam));
			break;
		}
		if (rc != 0)
			fail("grab after unbind: %d %s (want -ENODEV)", rc, cap_camera_error(cam));
		else if (k == 9)
			fail("still grabbing 10 frames after the unbind");
	}
	if (!bad && cap_camera_grab(cam, 100, &f) != -ENODEV)
		fail("a second grab is not -ENODEV");
	cap_camera_close(cam); /* must not hang or crash */
	return result("hw.v4l2_unplug");
}

/* ---- libcam: vimc through the libcamera backend ---- */

static int libcam(void)
{
	cap_camera_config cc = { .backend = CAP_BACKEND_LIBCAMERA, .exposure_us = 10000 };
	cap_camera *cam;
	cap_camera_info info;
	cap_frame f;
	char err[256];
	int64_t last_ts = 0;

	if (cap_camera_open(&cc, &cam, err, sizeof(err))) {
		fail("%s", err);
		return result("hw.libcamera_vimc");
	}
	cap_camera_get_info(cam, &info);
	char fc[5];
	for (int i = 0; i < 4; i++)
		fc[i] = (char)(info.fourcc >> (8 * i));
	fc[4] = 0;
	printf("  camera %s (%s) %dx%d %s, exposure %lld us, gain %g\n", info.name, info.bus,
	       info.width, info.height, fc, (long long)info.exposure_us, info.gain);
	int erc = cap_camera_set_exposure(cam, 5000);
	printf("  set_exposure: %s (%s)\n", cap_strerror(erc), erc ? cap_camera_error(cam) : "");
	if (erc && erc != -ENOTSUP)
		fail("set_exposure: %s", cap_camera_error(cam));
	/* vimc's sensor has no exposure control: none may be claimed */
	if (!erc || info.exposure_us)
		fail("vimc has no ExposureTime, but exposure %lld us was set", (long long)info.exposure_us);
	if (cap_camera_start(cam))
		fail("%s", cap_camera_error(cam));
	for (int k = 0; !bad && k < 5; k++) {
		if (cap_camera_grab(cam, 5000, &f)) {
			fail("grab %d: %s", k, cap_camera_error(cam));
			break;
		}
		int distinct = 0, seen[256] = { 0 };
		const uint8_t *row = (const uint8_t *)f.image.data + (f.image.height / 2) * f.image.stride;
		for (int x = 0; x < f.image.width; x++)
			if (!seen[row[x]]++)
				distinct++;
		printf("  frame %d: seq %llu ts %.3f s sensor ts %.3f s, %d grey levels on the middle row\n", k,
		       (unsigned long long)f.sequence, f.timestamp_ns / 1e9,
		       f.exposure_start_ns / 1e9, distinct);
		if (f.image.width != info.width || f.image.height != info.height)
			fail("frame size %dx%d", f.image.width, f.image.height);
		else if (distinct < 4)
			fail("frame %d: %d grey levels: not the test pattern", k, distinct);
		else if (k && f.timestamp_ns <= last_ts)
			fail("timestamps not increasing");
		last_ts = f.timestamp_ns;
	}
	if (cap_camera_stop(cam))
		fail("stop: %s", cap_camera_error(cam));
	cap_camera_close(cam);
	return result("hw.libcamera_vimc");
}

/* ---- devices ---- */

struct seen {
	int loop, vivid, chip, lines, libcam;
};

static int on_dev(const cap_device *d, void *ctx)
{
	struct seen *s = ctx;

	switch (d->kind) {
	case CAP_DEVICE_V4L2:
		printf("  v4l2 %s %s '%s' usable %d: %s\n", d->path, d->driver, d->name, d->usable, d->formats);
		if (strstr(d->driver, "loopback") && strstr(d->formats, "GREY"))
			s->loop++;
		if (!strcmp(d->driver, "vivid") && d->usable)
			s->vivid++;
		break;
	case CAP_DEVICE_LIBCAMERA:
		printf("  libcamera %s '%s': %s\n", d->path, d->name, d->formats);
		s->libcam++;
		break;
	case CAP_DEVICE_GPIOCHIP:
		printf("  gpiochip %s '%s' %u lines\n", d->path, d->name, d->n_lines);
		s->chip++;
		break;
	case CAP_DEVICE_GPIOLINE:
		s->lines++;
		break;
	}
	return 0;
}

static int devices(void)
{
	struct seen s = { 0 };

	cap_devices_list(on_dev, &s);
	if (!s.loop || !s.vivid || !s.chip || s.lines < 8 || !s.libcam)
		fail("found loopback %d vivid %d chips %d lines %d libcamera %d", s.loop, s.vivid,
		     s.chip, s.lines, s.libcam);
	return result("hw.devices");
}

int main(int argc, char **argv)
{
	setvbuf(stdout, NULL, _IOLBF, 0);
	if (argc == 7 && !strcmp(argv[1], "vproj"))
		return vproj(argv[2], argv[3], atoi(argv[4]), atoi(argv[5]), atoi(argv[6]),
			     NULL, NULL);
	if (argc == 9 && !strcmp(argv[1], "vprojraw")) {
		int w = atoi(argv[6]), h = atoi(argv[7]);
		uint8_t *amb, *dots;

		if (w <= 0 || h <= 0)
			return 2;
		amb = read_raw(argv[4], (size_t)w * h);
		dots = read_raw(argv[5], (size_t)w * h);
		if (!amb || !dots) {
			free(amb);
			free(dots);
			return 1;
		}
		return vproj(argv[2], argv[3], w, h, atoi(argv[8]), amb, dots);
	}
	if (argc == 8 && !strcmp(argv[1], "stall"))
		return stall(argv[2], argv[3], argv[4], atoi(argv[5]), atoi(argv[6]),
			     (pid_t)atoi(argv[7]));
	if (argc == 7 && !strcmp(argv[1], "seq"))
		return seq(argv[2], argv[3], argv[4], atoi(argv[5]), atoi(argv[6]));
	if (argc == 4 && !strcmp(argv[1], "trigger"))
		return trigger(argv[2], argv[3]);
	if (argc == 3 && !strcmp(argv[1], "formats"))
		return formats(argv[2]);
	if (argc == 5 && !strcmp(argv[1], "unplug"))
		return unplug(argv[2], argv[3], argv[4]);
	if (argc == 2 && !strcmp(argv[1], "libcam"))
		return libcam();
	if (argc == 2 && !strcmp(argv[1], "devices"))
		return devices();
	fprintf(stderr, "usage: hwcapture vproj OUT VALUE W H PERIOD_MS |\n"
			"       vprojraw OUT VALUE AMBIENT.raw DOTS.raw W H PERIOD_MS |\n"
			"       seq CAP CHIP SYSDIR W H |\n"
			"       stall CAP CHIP SYSDIR W H FEEDER_PID |\n"
			"       trigger CHIP SYSDIR | formats DEV | unplug DEV UNBIND NAME |\n"
			"       libcam | devices\n");
	return 2;
}
