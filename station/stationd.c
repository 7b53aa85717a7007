#define _GNU_SOURCE /* accept4 */
/*
 * stationd: the station daemon. systemd Type=notify (no fork, no pidfile):
 * one epoll loop over a signalfd (SIGTERM, SIGINT, SIGHUP), the control
 * socket, the trigger line and the watchdog timerfd. Captures run the
 * pipeline and write one visit each. The projector is switched off on
 * every way out.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include "capture/capture.h"
#include "station/config.h"
#include "station/ctl.h"
#include "station/log.h"
#include "station/pipeline.h"
#include "station/station.h"
#include "station/store.h"

const char *st_progname = "stationd";

struct daemon {
	st_config cfg;
	char data_dir[ST_CONFIG_PATH_MAX];
	char sock_path[ST_CONFIG_PATH_MAX];
	st_store *store;
	st_pipeline *pipe;
	cap_trigger *trig;
	int epfd, sfd, lfd, tfd;
	unsigned long n_captures, n_failures;
	char last_visit[PATH_MAX];
	char last_error[512];
	uid_t self;
};

enum { EV_SIGNAL = 1, EV_LISTEN, EV_TRIGGER, EV_WATCHDOG };

static void report_log(void *ctx, const char *msg)
{
	(void)ctx;
	st_err("%s", msg);
}

static void report_stderr(void *ctx, const char *msg)
{
	(void)ctx;
	fprintf(stderr, "%s\n", msg);
}

/* Fatal signals that signalfd does not take: light off, then die. */
static void fatal_signal(int sig)
{
	cap_projector_emergency_off();
	signal(sig, SIG_DFL);
	raise(sig);
}

static int epoll_add(int epfd, int fd, uint32_t tag)
{
	struct epoll_event ev = { .events = EPOLLIN, .data.u32 = tag };

	return epoll_ctl(epfd, EPOLL_CTL_ADD, fd, &ev) == 0 ? 0 : -errno;
}

static void vm_figures(long *rss_kb, long *n_fds)
{
	char line[256];
	FILE *f = fopen("/proc/self/status", "r");
	DIR *dir;
	struct dirent *e;

	*rss_kb = -1;
	*n_fds = -1;
	if (f) {
		while (fgets(line, sizeof(line), f))
			if (sscanf(line, "VmRSS: %ld", rss_kb) == 1)
				break;
		fclose(f);
	}
	dir = opendir("/proc/self/fd");
	if (dir) {
		*n_fds = -1; /* the directory's own descriptor */
		while ((e = readdir(dir)))
			if (e->d_name[0] != '.')
				(*n_fds)++;
		closedir(dir);
	}
}

/* Opens what a configuration needs: store, pipeline, trigger, socket. */
static int devices_open(struct daemon *d, const st_config *cfg, char *err,
			size_t err_len)
{
	char m[512];
	st_config c = *cfg;
	int rc;

	rc = st_config_path(cfg, cfg->data_dir, d->data_dir, sizeof(d->data_dir));
	if (rc == 0)
		rc = st_config_path(cfg, cfg->socket_path, d->sock_path,
				    sizeof(d->sock_path));
	if (rc < 0) {
		snprintf(err, err_len, "path too long");
		return rc;
	}
	rc = st_store_open(d->data_dir, &d->store, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "store: %s", m);
		return rc;
	}
	if (st_pipeline_fault_from_env() >= 0)
		st_store_fault_set(d->store, st_pipeline_fault_from_env(), ENOSPC);
	rc = st_pipeline_open(&c, NULL, &d->pipe, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "%s", m);
		goto err_store;
	}
	if (cfg->trig_enabled) {
		cap_trigger_config tc = {
			.chip = cfg->trig_chip,
			.line = (unsigned)cfg->trig_line,
			.active_low = cfg->trig_active_low,
			.debounce_ms = cfg->debounce_ms,
			.consumer = "station",
		};

		rc = cap_trigger_open(&tc, &d->trig, m, sizeof(m));
		if (rc < 0) {
			snprintf(err, err_len, "trigger: %s", m);
			goto err_pipe;
		}
	}
	rc = st_ctl_listen(d->sock_path, &d->lfd, m, sizeof(m));
	if (rc < 0) {
		snprintf(err, err_len, "control socket: %s", m);
		goto err_trig;
	}
	if ((rc = epoll_add(d->epfd, d->lfd, EV_LISTEN)) < 0 ||
	    (d->trig && (rc = epoll_add(d->epfd, cap_trigger_fd(d->trig),
					EV_TRIGGER)) < 0)) {
		snprintf(err, err_len, "epoll: %s", strerror(-rc));
		goto err_sock;
	}
	return 0;

err_sock:
	close(d->lfd);
	d->lfd = -1;
	unlink(d->sock_path);
err_trig:
	cap_trigger_close(d->trig);
	d->trig = NULL;
err_pipe:
	st_pipeline_close(d->pipe);
	d->pipe = NULL;
err_store:
	st_store_close(d->store);
	d->store = NULL;
	return rc;
}

static void devices_close(struct daemon *d)
{
	/* The projector goes off first (st_pipeline_close). */
	st_pipeline_close(d->pipe);
	d->pipe = NULL;
	if (d->lfd >= 0) {
		epoll_ctl(d->epfd, EPOLL_CTL_DEL, d->lfd, NULL);
		close(d->lfd);
		unlink(d->sock_path);
		d->lfd = -1;
	}
	if (d->trig) {
		epoll_ctl(d->epfd, EPOLL_CTL_DEL, cap_trigger_fd(d->trig), NULL);
		cap_trigger_close(d->trig);
		d->trig = NULL;
	}
	st_store_close(d->store);
	d->store = NULL;
}

static void notify_idle(struct daemon *d)
{
	sd_notifyf(0, "STATUS=Idle; %lu captures, %lu failed%s%s",
		   d->n_captures, d->n_failures,
		   d->last_visit[0] ? "; last " : "", d->last_visit);
}

/* A pending SIGTERM/SIGINT (blocked, so it waits in the signalfd). */
static int stop_pending(void *ctx)
{
	sigset_t s;

	(void)ctx;
	if (sigpending(&s) != 0)
		return 0;
	return sigismember(&s, SIGTERM) || sigismember(&s, SIGINT);
}

static int do_capture(struct daemon *d, const st_capture_req *req,
		      st_capture_result *res, char *err, size_t err_len)
{
	int rc;

	if (!d->pipe) {
		/* The camera was lost: try the devices again. */
		char m[512];

		rc = st_pipeline_open(&d->cfg, NULL, &d->pipe, m, sizeof(m));
		if (rc < 0) {
			d->n_failures++;
			snprintf(err, err_len, "devices unavailable: %s", m);
			snprintf(d->last_error, sizeof(d->last_error), "%s", err);
			st_err("%s", err);
			sd_notifyf(0, "STATUS=Devices unavailable: %s", m);
			return rc;
		}
		st_notice("devices reopened: %s", st_pipeline_describe(d->pipe));
	}
	sd_notifyf(0, "STATUS=Capturing (patient %s, %s)", req->patient,
		   req->origin);
	st_info("capture for patient %s (%s, uid %u)", req->patient,
		req->origin, (unsigned)req->uid);
	rc = st_pipeline_capture(d->pipe, d->store, req, stop_pending, d, res,
				 err, err_len);
	if (rc == -ENODEV) {
		/* Projector off and camera closed now; reopened on demand. */
		st_err("camera gone: closing the devices until the next capture");
		st_pipeline_close(d->pipe);
		d->pipe = NULL;
	}
	if (rc < 0) {
		d->n_failures++;
		snprintf(d->last_error, sizeof(d->last_error), "%s", err);
		st_err("capture for patient %s failed: %s", req->patient, err);
	} else {
		char abs[PATH_MAX];

		/* The client may run elsewhere: give it an absolute path. */
		if (realpath(res->visit, abs))
			snprintf(res->visit, sizeof(res->visit), "%s", abs);
		d->n_captures++;
		snprintf(d->last_visit, sizeof(d->last_visit), "%s", res->visit);
		st_notice("visit %s: %zu points, %zu triangles, %.0f ms",
			  res->visit, res->n_points, res->n_triangles,
			  res->t.total_ms);
	}
	notify_idle(d);
	return rc;
}

static const char *json_str(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	return cJSON_IsString(v) ? v->valuestring : NULL;
}

static void handle_request(struct daemon *d, int fd, const cJSON *req,
			   pid_t pid, uid_t uid)
{
	const char *cmd = json_str(req, "cmd");
	cJSON *r = cJSON_CreateObject();
	char err[1024];

	if (!r)
		return;
	if (!cmd) {
		st_ctl_send_error(fd, "request without \"cmd\"");
	} else if (!strcmp(cmd, "ping")) {
		cJSON_AddBoolToObject(r, "ok", 1);
		cJSON_AddStringToObject(r, "version", STATION_VERSION);
		st_ctl_send(fd, r);
	} else if (!strcmp(cmd, "status")) {
		long rss, nfd;

		vm_figures(&rss, &nfd);
		cJSON_AddBoolToObject(r, "ok", 1);
		cJSON_AddStringToObject(r, "state", "idle");
		cJSON_AddNumberToObject(r, "captures", (double)d->n_captures);
		cJSON_AddNumberToObject(r, "failures", (double)d->n_failures);
		cJSON_AddStringToObject(r, "last_visit", d->last_visit);
		cJSON_AddStringToObject(r, "last_error", d->last_error);
		cJSON_AddStringToObject(r, "devices", d->pipe ?
					st_pipeline_describe(d->pipe) : "closed (camera lost)");
		cJSON_AddStringToObject(r, "calibration_sha256", d->pipe ?
					st_pipeline_calibration_hash(d->pipe) : "");
		cJSON_AddStringToObject(r, "config", d->cfg.source);
		cJSON_AddStringToObject(r, "data_dir", d->data_dir);
		cJSON_AddNumberToObject(r, "vm_rss_kb", (double)rss);
		cJSON_AddNumberToObject(r, "fds", (double)nfd);
		st_ctl_send(fd, r);
	} else if (!strcmp(cmd, "capture")) {
		st_capture_req cr = { .origin = "socket", .uid = uid, .pid = pid };
		st_capture_result res;
		char why[160];

		cr.patient = json_str(req, "patient");
		if (!cr.patient)
			cr.patient = d->cfg.default_patient;
		cr.note = json_str(req, "note");
		if (st_patient_check(cr.patient, why, sizeof(why)) < 0) {
			st_ctl_send_error(fd, why);
		} else if (cr.note && strlen(cr.note) > 4096) {
			st_ctl_send_error(fd, "note longer than 4096 characters");
		} else if (do_capture(d, &cr, &res, err, sizeof(err)) < 0) {
			st_ctl_send_error(fd, err);
		} else {
			cJSON *t;

			cJSON_AddBoolToObject(r, "ok", 1);
			cJSON_AddStringToObject(r, "visit", res.visit);
			cJSON_AddNumberToObject(r, "n_dots", (double)res.n_dots);
			cJSON_AddNumberToObject(r, "n_points", (double)res.n_points);
			cJSON_AddNumberToObject(r, "n_triangles",
						(double)res.n_triangles);
			cJSON_AddStringToObject(r, "boundary", res.boundary_method);
			t = cJSON_AddObjectToObject(r, "timings_ms");
			cJSON_AddNumberToObject(t, "sequence", res.t.sequence_ms);
			cJSON_AddNumberToObject(t, "reconstruct", res.t.reconstruct_ms);
			cJSON_AddNumberToObject(t, "boundary", res.t.boundary_ms);
			cJSON_AddNumberToObject(t, "mclain", res.t.mclain_ms);
			cJSON_AddNumberToObject(t, "encode", res.t.encode_ms);
			cJSON_AddNumberToObject(t, "write", res.t.write_ms);
			cJSON_AddNumberToObject(t, "total", res.t.total_ms);
			st_ctl_send(fd, r);
		}
	} else {
		snprintf(err, sizeof(err),
			 "unknown request '%.64s' (ping, status, capture)", cmd);
		st_ctl_send_error(fd, err);
	}
	cJSON_Delete(r);
}

static void handle_client(struct daemon *d)
{
	char err[256], msg[2 * ST_CONFIG_PATH_MAX + 160];
	cJSON *req = NULL;
	pid_t pid = 0;
	uid_t uid = (uid_t)-1;
	gid_t gid = (gid_t)-1;
	int fd;

	fd = accept4(d->lfd, NULL, NULL, SOCK_CLOEXEC);
	if (fd < 0) {
		if (errno != EAGAIN && errno != EINTR)
			st_warn("accept on %s: %s", d->sock_path, strerror(errno));
		return;
	}
	if (st_ctl_peer(fd, &pid, &uid, &gid) < 0 ||
	    !st_config_peer_allowed(&d->cfg, d->self, uid, gid)) {
		snprintf(msg, sizeof(msg),
			 "permission denied: uid %u gid %u is not allowed on %s "
			 "(control.allowed_uids, control.allowed_gids in %s)",
			 (unsigned)uid, (unsigned)gid, d->sock_path,
			 d->cfg.source);
		st_warn("refused peer pid %ld uid %u gid %u", (long)pid,
			(unsigned)uid, (unsigned)gid);
		st_ctl_send_error(fd, msg);
		close(fd);
		return;
	}
	if (st_ctl_recv(fd, 2000, &req, err, sizeof(err)) < 0) {
		st_warn("client pid %ld: %s", (long)pid, err);
		st_ctl_send_error(fd, err);
		close(fd);
		return;
	}
	handle_request(d, fd, req, pid, uid);
	cJSON_Delete(req);
	close(fd);
}

static void handle_trigger(struct daemon *d)
{
	st_capture_req cr = { .origin = "trigger", .uid = d->self };
	st_capture_result res;
	char err[1024];
	int64_t t;
	int rc;

	rc = cap_trigger_read(d->trig, &t);
	if (rc < 0) {
		st_err("trigger: %s", cap_trigger_error(d->trig));
		return;
	}
	if (rc == 0)
		return;
	cr.patient = d->cfg.default_patient;
	do_capture(d, &cr, &res, err, sizeof(err));
}

/* SIGHUP: parse into a fresh config; swap only if valid and usable. */
static void reload(struct daemon *d)
{
	st_config *nc = malloc(sizeof(*nc));
	char err[1024];
	size_t n_err = 0;
	int rc;

	if (!nc) {
		st_err("reload: out of memory");
		return;
	}
	sd_notify(0, "RELOADING=1\nSTATUS=Reloading configuration");
	rc = st_config_load(d->cfg.source, nc, report_log, NULL, &n_err);
	if (rc == 0)
		rc = st_config_check_files(nc, report_log, NULL, &n_err);
	if (rc < 0) {
		st_err("%s: %zu error(s); keeping the running configuration",
		       d->cfg.source, n_err);
		goto out;
	}
	devices_close(d);
	rc = devices_open(d, nc, err, sizeof(err));
	if (rc < 0) {
		st_err("%s; reopening with the previous configuration",
		       err);
		rc = devices_open(d, &d->cfg, err, sizeof(err));
		if (rc < 0) {
			st_err("previous configuration failed too: %s", err);
			free(nc);
			d->n_failures++;
			sd_notify(0, "STOPPING=1\nSTATUS=Devices lost on reload");
			exit(ST_EXIT_DEVICE); /* systemd restarts us */
		}
		goto out;
	}
	d->cfg = *nc;
	st_log_set_level(d->cfg.log_level);
	st_notice("reloaded %s: %s", d->cfg.source,
		  st_pipeline_describe(d->pipe));
out:
	free(nc);
	sd_notify(0, "READY=1");
	notify_idle(d);
}

static int watchdog_arm(struct daemon *d)
{
	uint64_t usec = 0;
	struct itimerspec its = { 0 };

	d->tfd = -1;
	if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0)
		return 0;
	d->tfd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
	if (d->tfd < 0)
		return -errno;
	usec /= 2;
	its.it_interval.tv_sec = (time_t)(usec / 1000000);
	its.it_interval.tv_nsec = (long)(usec % 1000000) * 1000;
	its.it_value = its.it_interval;
	if (timerfd_settime(d->tfd, 0, &its, NULL) != 0)
		return -errno;
	st_info("watchdog ping every %llu ms", (unsigned long long)usec / 1000);
	return epoll_add(d->epfd, d->tfd, EV_WATCHDOG);
}

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: stationd [-c FILE] [-t | -T]\n"
		"The station daemon: captures on request (control socket, foot\n"
		"switch) and writes visits. Runs in the foreground (systemd\n"
		"Type=notify).\n\n"
		"  -c FILE   configuration (default $STATION_CONF or ./station.conf)\n"
		"  -t        check the configuration (and the files it names), exit\n"
		"  -T        print the effective configuration, exit\n"
		"  -h        this help\n"
		"  --version print the version\n");
}

int main(int argc, char **argv)
{
	struct daemon d = { .sfd = -1, .lfd = -1, .tfd = -1 };
	const char *conf = getenv("STATION_CONF");
	int check = 0, print = 0, opt, rc, running = 1;
	char err[1024];
	size_t n_err = 0;
	sigset_t mask;

	if (argc > 1 && !strcmp(argv[1], "--version")) {
		printf("stationd %s\n", STATION_VERSION);
		return 0;
	}
	if (argc > 1 && !strcmp(argv[1], "--help")) {
		usage(stdout);
		return 0;
	}
	while ((opt = getopt(argc, argv, "c:tTh")) != -1) {
		switch (opt) {
		case 'c':
			conf = optarg;
			break;
		case 't':
			check = 1;
			break;
		case 'T':
			print = 1;
			break;
		case 'h':
			usage(stdout);
			return 0;
		default:
			usage(stderr);
			return ST_EXIT_USAGE;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "stationd: unexpected argument '%s'\n", argv[optind]);
		return ST_EXIT_USAGE;
	}
	if (!conf || !*conf)
		conf = "station.conf";

	rc = st_config_load(conf, &d.cfg, check || print ? report_stderr : report_log,
			    NULL, &n_err);
	if (rc == 0 && !print)
		rc = st_config_check_files(&d.cfg, check ? report_stderr : report_log,
					   NULL, &n_err);
	if (rc < 0) {
		fprintf(stderr, "stationd: %s: %zu error(s)\n", conf, n_err);
		return ST_EXIT_INPUT;
	}
	if (print)
		return st_config_print(&d.cfg, stdout) == 0 ? 0 : ST_EXIT_IO;
	if (check) {
		printf("%s: configuration OK\n", conf);
		return 0;
	}
	st_log_set_level(d.cfg.log_level);
	d.self = geteuid();

	signal(SIGPIPE, SIG_IGN);
	signal(SIGSEGV, fatal_signal);
	signal(SIGBUS, fatal_signal);
	signal(SIGABRT, fatal_signal);
	signal(SIGFPE, fatal_signal);
	sigemptyset(&mask);
	sigaddset(&mask, SIGTERM);
	sigaddset(&mask, SIGINT);
	sigaddset(&mask, SIGHUP);
	if (sigprocmask(SIG_BLOCK, &mask, NULL) != 0 ||
	    (d.sfd = signalfd(-1, &mask, SFD_CLOEXEC | SFD_NONBLOCK)) < 0 ||
	    (d.epfd = epoll_create1(EPOLL_CLOEXEC)) < 0 ||
	    epoll_add(d.epfd, d.sfd, EV_SIGNAL) < 0) {
		st_err("signalfd/epoll: %s", strerror(errno));
		return ST_EXIT_FAIL;
	}
	sd_notify(0, "STATUS=Opening devices and calibration");
	rc = devices_open(&d, &d.cfg, err, sizeof(err));
	if (rc < 0) {
		st_err("%s", err);
		sd_notifyf(0, "STATUS=Failed: %s\nERRNO=%d", err,
			   rc > -4096 ? -rc : EIO);
		return ST_EXIT_DEVICE;
	}
	rc = watchdog_arm(&d);
	if (rc < 0)
		st_warn("watchdog timer: %s", strerror(-rc));
	st_notice("ready: %s; socket %s; data %s", st_pipeline_describe(d.pipe),
		  d.sock_path, d.data_dir);
	sd_notify(0, "READY=1");
	notify_idle(&d);

	while (running) {
		struct epoll_event ev[8];
		int i, n = epoll_wait(d.epfd, ev, 8, -1);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			st_err("epoll_wait: %s", strerror(errno));
			break;
		}
		for (i = 0; i < n && running; i++) {
			switch (ev[i].data.u32) {
			case EV_SIGNAL: {
				struct signalfd_siginfo si;

				while (read(d.sfd, &si, sizeof(si)) == sizeof(si)) {
					if (si.ssi_signo == SIGHUP) {
						reload(&d);
					} else {
						st_notice("signal %u: stopping",
							  si.ssi_signo);
						running = 0;
					}
				}
				break;
			}
			case EV_LISTEN:
				handle_client(&d);
				break;
			case EV_TRIGGER:
				handle_trigger(&d);
				break;
			case EV_WATCHDOG: {
				uint64_t x;

				if (read(d.tfd, &x, sizeof(x)) > 0)
					sd_notify(0, "WATCHDOG=1");
				break;
			}
			}
		}
	}
	sd_notify(0, "STOPPING=1\nSTATUS=Stopping");
	devices_close(&d);
	if (d.tfd >= 0)
		close(d.tfd);
	close(d.sfd);
	close(d.epfd);
	st_notice("stopped after %lu captures (%lu failed)", d.n_captures,
		  d.n_failures);
	return 0;
}
