/*
 * capture: the hardware half of the station. Camera backends (V4L2,
 * libcamera, replay of a recorded capture directory), the dot projector
 * (a libgpiod 1.6 output line, or simulated), the foot-switch trigger (a
 * libgpiod edge-event line with debounce), and the acquisition sequence
 * (ambient frame, projector on, settle, dot frame, projector off).
 * Knows no geometry.
 *
 * Conventions: fallible functions return 0 or a negative errno / CAP_E_*
 * (CVW_E_* may come through from image decoding); constructors return
 * through an out-pointer and write a message naming the device and the
 * failing call into `err`; after that, the last message of an object is
 * available from cap_*_error(). Destroyers accept NULL. All times are
 * CLOCK_MONOTONIC nanoseconds (the clock of V4L2 buffer timestamps, GPIO
 * edge events and libcamera's SensorTimestamp), or the injected clock's.
 * Objects are not thread-safe: one thread uses an object at a time (the
 * projector's watchdog is internal and safe against its owner).
 */
#ifndef CAPTURE_CAPTURE_H
#define CAPTURE_CAPTURE_H

#include <stddef.h>
#include <stdint.h>

#include "cv/cv.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Project-specific errors (below -4096, never an errno). */
#define CAP_ERRORS(X)                                                         \
	X(CAP_E_NOTCAPTURE, -9001, "not a streaming video capture device")    \
	X(CAP_E_FORMAT, -9002, "no supported pixel format")                   \
	X(CAP_E_FRAME, -9003, "frame failed (flagged bad or short payload)")  \
	X(CAP_E_MAXON, -9004, "projector reached its maximum on-time")        \
	X(CAP_E_REPLAY, -9005, "replay directory unusable")                   \
	X(CAP_E_LIBCAMERA, -9006, "libcamera error")                          \
	X(CAP_E_STATE, -9007, "operation not valid in this state")            \
	X(CAP_E_NOFRAME, -9008, "no frame exposed inside the allowed window")

enum cap_error {
#define CAP_ERROR_ENUM(name, value, text) name = value,
	CAP_ERRORS(CAP_ERROR_ENUM)
#undef CAP_ERROR_ENUM
};

/* Text for a CAP_E_*, CVW_E_* or negative errno; never NULL. */
const char *cap_strerror(int err);

/* ------------------------------------------------------------------ */
/* Clock                                                               */

/*
 * The clock every object of this module reads. Tests inject a fake one
 * whose sleep advances its time. now_ns returns CLOCK_MONOTONIC-like ns;
 * sleep_until_ns blocks until now_ns() >= t_ns (0, or -EINTR when a
 * signal interrupted the sleep). The V4L2 and libcamera backends always
 * use the real monotonic clock (their timestamps are in it); the replay
 * camera, the projector and the sequence use the injected one.
 */
typedef struct cap_clock {
	int64_t (*now_ns)(void *ctx);
	int (*sleep_until_ns)(void *ctx, int64_t t_ns);
	void *ctx;
} cap_clock;

/* The real CLOCK_MONOTONIC clock (a static object, never freed). */
const cap_clock *cap_clock_monotonic(void);

/* ------------------------------------------------------------------ */
/* Projector                                                           */

enum cap_projector_backend {
	CAP_PROJECTOR_GPIOD, /* a libgpiod 1.6 output line */
	CAP_PROJECTOR_SIM,   /* simulated: records the switch times */
};

typedef struct cap_projector_config {
	enum cap_projector_backend backend;
	const char *chip;     /* gpiod: "gpiochip0", "/dev/gpiochip0", "0" or a label (gpiod_chip_open_lookup) */
	unsigned line;        /* gpiod: line offset on the chip */
	int active_low;       /* gpiod: the line is active-low */
	int max_on_ms;        /* hard limit of one on-period, 1..60000 */
	const char *consumer; /* gpiod consumer label; NULL = "station" */
	const cap_clock *clock; /* NULL = cap_clock_monotonic() */
	/*
	 * sim: if >= 0, a file descriptor whose byte 0 is pwrite()n '1' or
	 * '0' at every switch (also by cap_projector_emergency_off), so that
	 * another process can see the state. Not closed by the projector.
	 * Set to -1 when unused (a zeroed config means fd 0: set it).
	 */
	int sim_state_fd;
} cap_projector_config;

typedef struct cap_projector cap_projector;

/* One switch of the projector, in the projector's clock. */
typedef struct cap_projector_switch {
	int64_t t_ns;
	int on;
	int forced; /* switched off by the max-on enforcement, not by the owner */
} cap_projector_switch;

/*
 * Opens the projector and switches it off. Max-on enforcement:
 *  - every call on the projector first checks the deadline (the time of
 *    the last switch on + max_on_ms) and switches off when it has passed
 *    (cap_projector_set(p, 1) then fails with CAP_E_MAXON until the
 *    owner switches off explicitly);
 *  - with the real clock (config.clock NULL or cap_clock_monotonic()), a
 *    watchdog thread owned by the projector sleeps until the deadline and
 *    switches the line off itself, so a blocked owner cannot keep it on;
 *  - with an injected clock there is no thread: the owner calls
 *    cap_projector_check() (the sequence does after every frame).
 * Every open projector is registered for cap_projector_emergency_off()
 * and for an atexit() handler that switches it off.
 */
int cap_projector_open(const cap_projector_config *cfg, cap_projector **out,
		       char *err, size_t err_len);
/* Switches off (always, even after errors), releases the line, frees. */
void cap_projector_close(cap_projector *p);
/*
 * Switches on (1) or off (0) and records the time of the switch.
 * Switching off always succeeds as far as the line allows; switching on
 * fails with CAP_E_MAXON if the watchdog forced it off and the owner has
 * not acknowledged by switching off.
 */
int cap_projector_set(cap_projector *p, int on);
/* The state as last set (1 on, 0 off), after the deadline check. */
int cap_projector_get(cap_projector *p);
/* Time of the last switch (on or off), -1 before any. */
int64_t cap_projector_last_switch_ns(const cap_projector *p);
/*
 * Enforces the deadline now: 0 if within it (or off), CAP_E_MAXON if it
 * had passed and the projector was (or, by the watchdog, had been)
 * switched off. The error is reported once per forced switch-off.
 */
int cap_projector_check(cap_projector *p);
/* The deadline of the current on-period, -1 when off. */
int64_t cap_projector_deadline_ns(const cap_projector *p);
/*
 * Fraction (0..1) of [t0_ns, t1_ns] during which the projector was on,
 * from its recorded switches (the last 256 are kept). For the replay
 * camera, which decides by it what an exposure saw; if t1 <= t0, the
 * state at t0 (0 or 1).
 */
double cap_projector_on_fraction(const cap_projector *p, int64_t t0_ns,
				 int64_t t1_ns);
/*
 * Copies up to n of the recorded switches (oldest first) into out and
 * returns how many were recorded in all (may exceed n and 256).
 */
size_t cap_projector_history(const cap_projector *p, cap_projector_switch *out,
			     size_t n);
const char *cap_projector_error(const cap_projector *p);

/*
 * Switches every open projector of the process off. Async-signal-safe:
 * call it from a SIGTERM/SIGINT/SIGSEGV handler (then re-raise or
 * _exit). It reads a process-wide registry of open projectors (the one
 * global of this module, kept for this purpose only) and issues only the
 * line-value ioctl (gpiod) or pwrite (sim). A daemon that takes signals
 * through signalfd does not need it: it closes the projector in its loop.
 */
void cap_projector_emergency_off(void);

/* ------------------------------------------------------------------ */
/* Camera                                                              */

enum cap_backend {
	CAP_BACKEND_V4L2,
	CAP_BACKEND_LIBCAMERA,
	CAP_BACKEND_REPLAY,
};

/* Requested pixel format; AUTO takes the first the device offers of
 * GREY, Y16, Y10, YUYV, MJPEG (V4L2) or R8/YUV420/NV12/YUYV (libcamera). */
enum cap_pixfmt {
	CAP_FMT_AUTO,
	CAP_FMT_GREY,
	CAP_FMT_Y10,
	CAP_FMT_Y16,
	CAP_FMT_YUYV,
	CAP_FMT_MJPEG,
};

/* Replay fault injection (tests): at grab number `at_grab` (0-based),
 * fail with `error`: -ETIMEDOUT (the grab waits its timeout, then
 * fails), -ENODEV (this and every later grab fail: the camera is gone),
 * CAP_E_FRAME (this frame is bad; later ones are fine). 0 = none. */
typedef struct cap_replay_fault {
	uint64_t at_grab;
	int error;
} cap_replay_fault;

typedef struct cap_camera_config {
	enum cap_backend backend;
	/* V4L2: "/dev/videoN"; libcamera: camera id, or NULL/"" for the
	 * first camera; replay: a directory with ambient.png and dots.png. */
	const char *device;
	int width, height;      /* 0 = the device's current/default size */
	enum cap_pixfmt format;
	unsigned n_buffers;     /* 0 = 4; 2..16 */
	int64_t exposure_us;    /* > 0: manual exposure; 0 = leave as is */
	double gain;            /* > 0: manual (analogue) gain; 0 = leave */
	double fps;             /* > 0: request this rate (replay: synthetic rate; 0 = 30) */
	/* replay only: */
	const cap_clock *clock;        /* NULL = cap_clock_monotonic() */
	cap_projector *projector;      /* decides dot vs ambient; NULL = always ambient */
	cap_replay_fault fault;
	int replay_eof_only;           /* report no exposure start, as V4L2
					* devices with end-of-frame timestamps */
} cap_camera_config;

typedef struct cap_camera cap_camera;

/*
 * A grabbed frame. `image` is borrowed from the camera (image.owned = 0):
 * its pixels stay valid until the next cap_camera_grab on this camera,
 * cap_camera_release, cap_camera_stop or cap_camera_close. Grey 8-bit
 * (GREY, YUYV luminance, 8-bit MJPEG) or 16-bit (Y16; Y10 and 12-bit
 * sources unpacked to their raw values 0..2^bit_depth-1). `image` is a
 * cvw_image, so cv/ and reconstruct/ take it without copying.
 */
typedef struct cap_frame {
	cvw_image image;
	int bit_depth;             /* significant bits of each sample */
	uint32_t fourcc;           /* source format (V4L2 fourcc code) */
	uint64_t sequence;         /* driver sequence number (gaps = drops) */
	int64_t timestamp_ns;      /* buffer timestamp, CLOCK_MONOTONIC */
	int64_t exposure_start_ns; /* -1 if the device does not tell (V4L2
				    * end-of-frame timestamps: the readout
				    * time is unknown) */
	int64_t exposure_ns;       /* exposure duration, -1 if unknown */
} cap_frame;

typedef struct cap_camera_info {
	char name[128];         /* V4L2 card, libcamera model, replay directory */
	char driver[64];        /* V4L2 driver, "libcamera", "replay" */
	char bus[64];           /* V4L2 bus_info, libcamera id */
	int width, height;
	uint32_t fourcc;        /* negotiated source format */
	int bit_depth;
	int64_t frame_period_ns; /* nominal, 0 if unknown */
	int64_t exposure_us;    /* current manual exposure, 0 if unknown/auto */
	double gain;            /* current gain, 0 if unknown */
} cap_camera_info;

/*
 * Opens the device, checks it, negotiates the format and sets manual
 * exposure/gain where requested and supported (unsupported controls are
 * not an error; cap_camera_get_info says what was set). Buffers are
 * allocated at cap_camera_start and recycled; nothing is allocated per
 * frame except by MJPEG decoding.
 */
int cap_camera_open(const cap_camera_config *cfg, cap_camera **out,
		    char *err, size_t err_len);
/* Stops streaming if needed, frees buffers, closes. */
void cap_camera_close(cap_camera *cam);
int cap_camera_start(cap_camera *cam);
int cap_camera_stop(cap_camera *cam);
/*
 * Waits up to timeout_ms (< 0: forever) for the next frame and fills
 * *frame. Returns 0, -ETIMEDOUT, -ENODEV (device gone: close it),
 * CAP_E_FRAME (a bad frame, skipped: the next grab may succeed), or
 * another negative errno; EINTR and EAGAIN are retried inside with the
 * remaining time (a daemon that must react to signals at once polls
 * cap_camera_fd with its signalfd and grabs when it is readable).
 */
int cap_camera_grab(cap_camera *cam, int timeout_ms, cap_frame *frame);
/* Hands the borrowed frame back early (optional). */
void cap_camera_release(cap_camera *cam);
/* Manual exposure in microseconds / analogue gain; -ENOTSUP if absent. */
int cap_camera_set_exposure(cap_camera *cam, int64_t exposure_us);
int cap_camera_set_gain(cap_camera *cam, double gain);
/*
 * A descriptor that becomes readable when a frame is ready (V4L2: the
 * device; libcamera: an eventfd written on request completion), for the
 * daemon's poll loop; -1 for replay (frames come by the clock).
 */
int cap_camera_fd(const cap_camera *cam);
int cap_camera_get_info(const cap_camera *cam, cap_camera_info *info);
const char *cap_camera_error(const cap_camera *cam);

/* ------------------------------------------------------------------ */
/* Devices (for `station devices`)                                     */

enum cap_device_kind {
	CAP_DEVICE_V4L2,      /* /dev/video* */
	CAP_DEVICE_LIBCAMERA, /* a libcamera camera */
	CAP_DEVICE_GPIOCHIP,  /* /dev/gpiochip* */
	CAP_DEVICE_GPIOLINE,  /* one line of the GPIO chip reported before it */
};

typedef struct cap_device {
	enum cap_device_kind kind;
	char path[64];      /* /dev/video0, camera id, /dev/gpiochip0 */
	char driver[64];    /* V4L2 driver; libcamera pipeline; gpio chip name */
	char name[128];     /* V4L2 card; camera model; chip label; line name */
	char bus[64];       /* V4L2 bus_info */
	/* V4L2/libcamera: capture formats, "GREY 640x480, YUYV 1280x720, ..." */
	char formats[512];
	int usable;         /* V4L2: capture + streaming; gpio line: not in use */
	unsigned n_lines;   /* GPIOCHIP */
	unsigned offset;    /* GPIOLINE */
	char consumer[64];  /* GPIOLINE: current user, "" if free */
	int output, active_low; /* GPIOLINE */
} cap_device;

/*
 * Calls fn for every device found (V4L2 nodes, libcamera cameras, GPIO
 * chips each followed by their lines), stopping early if fn returns
 * nonzero (that value is returned). Devices that cannot be opened are
 * still reported (usable = 0, the reason in formats). Returns 0 or the
 * callback's value; enumeration problems are not errors.
 */
typedef int (*cap_device_fn)(const cap_device *dev, void *ctx);
int cap_devices_list(cap_device_fn fn, void *ctx);

/* ------------------------------------------------------------------ */
/* Trigger (foot switch)                                               */

typedef struct cap_trigger_config {
	const char *chip;     /* as for the projector */
	unsigned line;
	int active_low;       /* pressed = line low */
	int debounce_ms;      /* 0..1000 */
	const char *consumer; /* NULL = "station" */
} cap_trigger_config;

typedef struct cap_trigger cap_trigger;

/* Requests both edges (bounces are seen, so they can be rejected). */
int cap_trigger_open(const cap_trigger_config *cfg, cap_trigger **out,
		     char *err, size_t err_len);
void cap_trigger_close(cap_trigger *t);
/*
 * An epoll descriptor, readable when edge events are pending or when a
 * level seen inside a bounce has held for the debounce window: poll it,
 * then call cap_trigger_read.
 */
int cap_trigger_fd(const cap_trigger *t);
/*
 * Reads the pending events without blocking, then the line's level (the
 * kernel derives an edge's direction from a later level read, so fast
 * bounce can report wrong directions; the level is the truth), and
 * re-arms the settle timer. Returns 1 and the time of the (first)
 * accepted press in *press_ns, 0 if none was accepted, or a negative
 * errno.
 */
int cap_trigger_read(cap_trigger *t, int64_t *press_ns);
const char *cap_trigger_error(const cap_trigger *t);

/*
 * The debounce rule, on its own for tests. An edge that comes after the
 * line was quiet for the debounce window takes effect at once (a press
 * is reported on its leading edge, without waiting); edges inside the
 * window (contact bounce) are not acted on, but the level they leave is
 * remembered, and once it has held for the window it becomes the state
 * (at the next edge, or by cap_debounce_settle once the window has
 * passed: a press hidden in bounce is reported). Each press is reported
 * once.
 */
typedef struct cap_debounce {
	int64_t window_ns;
	int64_t last_edge_ns; /* any edge; INT64_MIN before the first */
	int pressed;          /* debounced state */
	int raw;              /* the line's level after the last edge */
} cap_debounce;

void cap_debounce_init(cap_debounce *d, int debounce_ms);
/* Feeds one edge (pressed = the line's new state is "pressed"); returns
 * 1 if it is an accepted press, 0 otherwise. */
int cap_debounce_feed(cap_debounce *d, int64_t t_ns, int pressed);
/* At time now_ns (no new edge): if the level left by the last edge has
 * held for the window, it becomes the state; returns 1 if that is a press. */
int cap_debounce_settle(cap_debounce *d, int64_t now_ns);
/* When cap_debounce_settle will next decide something, -1 if never. */
int64_t cap_debounce_deadline_ns(const cap_debounce *d);

/* ------------------------------------------------------------------ */
/* Acquisition sequence                                                */

typedef struct cap_sequence_config {
	int settle_ms;     /* projector settle after switching on (0..1000) */
	int off_settle_ms; /* the ambient exposure starts this long after off */
	unsigned n_average; /* frames averaged per image; 0 or 1 = none */
	int timeout_ms;    /* per grab; 0 = 1000 */
	unsigned max_frames; /* frames grabbed at most per image; 0 = 64 */
	const cap_clock *clock; /* NULL = cap_clock_monotonic(); the camera's
				 * timestamps must be in this clock */
} cap_sequence_config;

/* Timings of one sequence, for visit.json (all in the sequence's clock). */
typedef struct cap_sequence_timing {
	int64_t start_ns, end_ns;
	int64_t projector_on_ns;   /* switch-on time */
	int64_t projector_off_ns;  /* switch-off time */
	int64_t settle_ns;         /* configured settle */
	int64_t ambient_exposure_start_ns, ambient_timestamp_ns;
	int64_t dots_exposure_start_ns, dots_timestamp_ns; /* first dot frame */
	int64_t exposure_ns;       /* -1 unknown */
	int exposure_estimated;    /* exposure start estimated from the frame period */
	uint64_t ambient_sequence, dots_sequence;
	unsigned n_average;
	unsigned frames_discarded; /* grabbed and not used (stale or during settle) */
} cap_sequence_timing;

typedef struct cap_sequence_result {
	cvw_image ambient; /* owned by the result: cap_sequence_result_free */
	cvw_image dots;
	int bit_depth;
	cap_sequence_timing timing;
	char error[256];   /* why it failed: device, step and reason */
} cap_sequence_result;

/*
 * One acquisition: projector off (and off for off_settle_ms), the
 * ambient frame(s); projector on; the first frame(s) whose exposure
 * started at or after on + settle and ended before the projector's
 * deadline (buffer timestamps against the switch time; a frame exposed
 * while the projector switched is never used); projector off. The camera
 * must be started. The projector is off when this returns, whatever
 * happened. *res must be zeroed before the first use; images of a
 * previous result of the same size are reused. Errors: those of the
 * grab, CAP_E_MAXON, CAP_E_NOFRAME (no usable frame within max_frames),
 * CAP_E_FRAME; res->error says which step failed and why.
 */
int cap_sequence_run(cap_camera *cam, cap_projector *proj,
		     const cap_sequence_config *cfg, cap_sequence_result *res);
void cap_sequence_result_free(cap_sequence_result *res);

#ifdef __cplusplus
}
#endif

#endif /* CAPTURE_CAPTURE_H */
