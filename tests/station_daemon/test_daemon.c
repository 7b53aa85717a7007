/*
 * station.daemon.* and station.replay.*: stationd and `station capture`
 * run as the user runs them (subprocesses), the test acting as systemd
 * (NOTIFY_SOCKET) and as the CLI (the control socket).
 */
#define _GNU_SOURCE
#include "harness.h"
#include "truth_calib.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "station/config.h"
#include "station/ctl.h"
#include "station/hash.h"
#include "calib/calib.h"

/* A test station: a temporary directory with its config and calibration. */
struct tst {
	char dir[PATH_MAX];
	char conf[PATH_MAX + 32];
	char calib[PATH_MAX + 32];
	char sock[PATH_MAX + 32];
	char data[PATH_MAX + 32];
	char state[PATH_MAX + 32];
	char log[PATH_MAX + 32];
	char notify[PATH_MAX + 32];
	const char *scan;
	char small[PATH_MAX + 32];
	pid_t pid;
	int nfd; /* our NOTIFY_SOCKET */
	/* A thread drains the notify socket (as systemd does: the daemon's
	 * sd_notify would block on a full datagram queue) into nbuf. */
	pthread_t thr;
	int thr_running;
	pthread_mutex_t mu;
	pthread_cond_t cv;
	char nbuf[1 << 19];
	size_t nlen, npos;
};

static void msleep(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };

	nanosleep(&ts, NULL);
}

/* argv: ... SCAN_DIR TRUTH_JSON; 77 when the fixtures are not there. */
static int tst_init(struct tst *t, const char *scan, const char *truth)
{
	char p[PATH_MAX + 32];
	int rc;

	memset(t, 0, offsetof(struct tst, nbuf));
	t->nbuf[0] = 0;
	t->nfd = -1;
	snprintf(p, sizeof(p), "%s/dots.png", scan);
	if (access(p, R_OK) != 0 || access(truth, R_OK) != 0) {
		fprintf(stderr, "SKIP: fixture %s or %s not there\n", scan, truth);
		return 77;
	}
	t->scan = scan;
	t_tmpdir(t->dir, sizeof(t->dir));
	snprintf(t->conf, sizeof(t->conf), "%s/station.conf", t->dir);
	snprintf(t->calib, sizeof(t->calib), "%s/calib.yml", t->dir);
	snprintf(t->sock, sizeof(t->sock), "%s/s.sock", t->dir);
	snprintf(t->data, sizeof(t->data), "%s/data", t->dir);
	snprintf(t->state, sizeof(t->state), "%s/projector", t->dir);
	snprintf(t->log, sizeof(t->log), "%s/stationd.log", t->dir);
	snprintf(t->notify, sizeof(t->notify), "%s/notify", t->dir);
	rc = t_calib_from_truth(truth, t->calib, 0, 0, 0, 0);
	if (rc < 0) {
		fprintf(stderr, "calibration from %s: %s\n", truth, strerror(-rc));
		return 1;
	}
	return 0;
}

static int tst_conf(struct tst *t, const char *extra)
{
	FILE *f = fopen(t->conf, "w");

	if (!f)
		return -errno;
	/* Relative paths: resolved against the config's directory. */
	fprintf(f,
		"[station]\nname = test bay\ndata_dir = data\ncalibration = calib.yml\n"
		"log_level = debug\n"
		"[camera]\nbackend = replay\nreplay_dir = %s\n"
		"[projector]\nsim_state_file = projector\nmax_on_ms = 2000\n"
		"[control]\nsocket = s.sock\n"
		"[pipeline]\nmin_points = 100\n%s",
		t->scan, extra ? extra : "");
	return fclose(f) == 0 ? 0 : -EIO;
}

static char projector_state(const struct tst *t)
{
	char c = '?';
	int fd = open(t->state, O_RDONLY);

	if (fd >= 0) {
		if (read(fd, &c, 1) != 1)
			c = '?';
		close(fd);
	}
	return c;
}

static void *notify_drain(void *arg)
{
	struct tst *t = arg;
	char buf[4096];

	for (;;) {
		ssize_t n = recv(t->nfd, buf, sizeof(buf) - 1, 0);

		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			break; /* shut down */
		pthread_mutex_lock(&t->mu);
		if (t->nlen + (size_t)n + 2 < sizeof(t->nbuf)) {
			memcpy(t->nbuf + t->nlen, buf, (size_t)n);
			t->nlen += (size_t)n;
			t->nbuf[t->nlen++] = '\n';
			t->nbuf[t->nlen] = 0;
		}
		pthread_cond_broadcast(&t->cv);
		pthread_mutex_unlock(&t->mu);
	}
	return NULL;
}

/* Waits until a notification not seen before contains `want`. */
static int wait_notify(struct tst *t, const char *want, int timeout_ms,
		       char *got, size_t got_len)
{
	struct timespec dl;
	int rc = 0;
	char *hit;

	clock_gettime(CLOCK_REALTIME, &dl);
	dl.tv_sec += timeout_ms / 1000;
	dl.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
	if (dl.tv_nsec >= 1000000000L) {
		dl.tv_sec++;
		dl.tv_nsec -= 1000000000L;
	}
	pthread_mutex_lock(&t->mu);
	while (!(hit = strstr(t->nbuf + t->npos, want)) && rc == 0)
		rc = pthread_cond_timedwait(&t->cv, &t->mu, &dl);
	if (hit) {
		t->npos = (size_t)(hit - t->nbuf) + strlen(want);
		if (got)
			snprintf(got, got_len, "%s", hit);
	}
	pthread_mutex_unlock(&t->mu);
	return hit ? 0 : -ETIMEDOUT;
}

/* Starts stationd on the test config; waits for READY=1. */
static int tst_start(struct tst *t, const char *stationd, char *const env[])
{
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	int i;

	t->nfd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	if ((size_t)snprintf(a.sun_path, sizeof(a.sun_path), "%s", t->notify) >=
	    sizeof(a.sun_path)) {
		fprintf(stderr, "%s: path too long for a socket\n", t->notify);
		return -1;
	}
	unlink(t->notify);
	if (t->nfd < 0 || bind(t->nfd, (struct sockaddr *)&a, sizeof(a)) != 0) {
		perror("notify socket");
		return -1;
	}
	pthread_mutex_init(&t->mu, NULL);
	pthread_cond_init(&t->cv, NULL);
	t->nlen = t->npos = 0;
	t->nbuf[0] = 0;
	if (pthread_create(&t->thr, NULL, notify_drain, t) != 0)
		return -1;
	t->thr_running = 1;
	t->pid = fork();
	if (t->pid == 0) {
		int lfd = open(t->log, O_WRONLY | O_CREAT | O_APPEND, 0644);

		dup2(lfd, 2);
		setenv("NOTIFY_SOCKET", t->notify, 1);
		for (i = 0; env && env[i]; i++)
			putenv(env[i]);
		execl(stationd, stationd, "-c", t->conf, (char *)NULL);
		_exit(127);
	}
	if (wait_notify(t, "READY=1", 20000, NULL, 0) < 0) {
		char cmd[PATH_MAX + 64];

		fprintf(stderr, "stationd did not become ready; its log:\n");
		snprintf(cmd, sizeof(cmd), "cat '%s' >&2", t->log);
		if (system(cmd) != 0)
			fprintf(stderr, "(no log)\n");
		kill(t->pid, SIGKILL);
		waitpid(t->pid, NULL, 0);
		t->pid = 0;
		return -1;
	}
	return 0;
}

/* SIGTERM, wait; returns the exit status (or -1 when killed). */
static int tst_stop(struct tst *t)
{
	int st = 0;

	if (t->pid <= 0)
		return -1;
	kill(t->pid, SIGTERM);
	if (waitpid(t->pid, &st, 0) < 0)
		return -1;
	t->pid = 0;
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void tst_fini(struct tst *t)
{
	if (t->pid > 0) {
		kill(t->pid, SIGKILL);
		waitpid(t->pid, NULL, 0);
	}
	if (t->thr_running) {
		shutdown(t->nfd, SHUT_RDWR);
		pthread_join(t->thr, NULL);
		t->thr_running = 0;
	}
	if (t->nfd >= 0)
		close(t->nfd);
	if (t->dir[0] && !t_failures)
		t_rmtree(t->dir);
	else if (t->dir[0])
		fprintf(stderr, "kept %s for inspection\n", t->dir);
}

static cJSON *request(const struct tst *t, const char *json, char *err,
		      size_t err_len)
{
	cJSON *req = cJSON_Parse(json), *reply = NULL;

	if (st_ctl_request(t->sock, req, 60000, &reply, err, err_len) < 0)
		reply = NULL;
	cJSON_Delete(req);
	return reply;
}

static int reply_ok(const cJSON *r)
{
	return r && cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(r, "ok"));
}

static const char *reply_str(const cJSON *r, const char *k)
{
	const cJSON *v = r ? cJSON_GetObjectItemCaseSensitive(r, k) : NULL;

	return cJSON_IsString(v) ? v->valuestring : "";
}

static double reply_num(const cJSON *r, const char *k)
{
	const cJSON *v = r ? cJSON_GetObjectItemCaseSensitive(r, k) : NULL;

	return cJSON_IsNumber(v) ? v->valuedouble : -1;
}

static int file_contains(const char *path, const char *needle)
{
	char *buf;
	FILE *f = fopen(path, "rb");
	long n;
	int found;

	if (!f)
		return 0;
	fseek(f, 0, SEEK_END);
	n = ftell(f);
	fseek(f, 0, SEEK_SET);
	buf = calloc(1, (size_t)n + 1);
	if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n)
		n = 0;
	fclose(f);
	found = buf && strstr(buf, needle) != NULL;
	free(buf);
	return found;
}

/* Entries of <data>/<patient>, hidden ones included. */
static size_t n_entries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	size_t n = 0;

	if (!d)
		return 0;
	while ((e = readdir(d)))
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
			n++;
	closedir(d);
	return n;
}

static const char *const visit_files[] = {
	"A", "A.labels", "A.boundary", "A.surface", "A.ply", "ambient.png",
	"dots.png", "dots.tsv", "visit.json",
};

static int visit_complete(const char *visit)
{
	char p[PATH_MAX + 64];
	size_t i;
	struct stat sb;
	int ok = 1;

	for (i = 0; i < sizeof(visit_files) / sizeof(visit_files[0]); i++) {
		snprintf(p, sizeof(p), "%s/%s", visit, visit_files[i]);
		if (stat(p, &sb) != 0 || sb.st_size == 0) {
			fprintf(stderr, "%s: missing or empty\n", p);
			ok = 0;
		}
	}
	return ok && n_entries(visit) == i;
}

/* ------------------------------------------------------------ -t / -T */

static int run_capture(const char *prog, char *const argv[], char *out,
		       size_t out_len, const char *errfile)
{
	int pfd[2], st;
	pid_t pid;
	size_t n = 0;
	ssize_t r;

	if (pipe(pfd) != 0)
		return -1;
	pid = fork();
	if (pid == 0) {
		int efd = open(errfile, O_WRONLY | O_CREAT | O_TRUNC, 0644);

		dup2(pfd[1], 1);
		dup2(efd, 2);
		close(pfd[0]);
		execv(prog, argv);
		_exit(127);
	}
	close(pfd[1]);
	while (n + 1 < out_len && (r = read(pfd[0], out + n, out_len - 1 - n)) > 0)
		n += (size_t)r;
	out[n] = 0;
	close(pfd[0]);
	waitpid(pid, &st, 0);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int t_daemon_check_config(int argc, char **argv)
{
	char dir[PATH_MAX], conf[PATH_MAX + 32], errf[PATH_MAX + 32];
	char out[65536], p[PATH_MAX + 32];
	st_config a, b;
	char ha[17], hb[17];
	size_t n_err;
	FILE *f;

	if (argc < 2)
		return 2;
	t_tmpdir(dir, sizeof(dir));
	snprintf(conf, sizeof(conf), "%s/good.conf", dir);
	snprintf(errf, sizeof(errf), "%s/err", dir);
	snprintf(p, sizeof(p), "%s/calib.yml", dir);
	f = fopen(p, "w");
	fputs("%YAML:1.0\n", f);
	fclose(f);
	snprintf(p, sizeof(p), "%s/scan", dir);
	mkdir(p, 0755);
	f = fopen(conf, "w");
	fputs("[station]\ncalibration = calib.yml\n[camera]\nreplay_dir = scan\n"
	      "[projector]\nmax_on_ms = 300\n", f);
	fclose(f);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "-t", "-c", conf, NULL },
			  out, sizeof(out), errf) == 0);
	CHECK(strstr(out, "configuration OK") != NULL);

	/* -T prints a config that parses back to the same one. */
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "-T", "-c", conf, NULL },
			  out, sizeof(out), errf) == 0);
	CHECK(strstr(out, "max_on_ms = 300\n") != NULL);
	CHECK(st_config_load(conf, &a, NULL, NULL, &n_err) == 0);
	CHECK(st_config_load_string(out, "printed", dir, &b, NULL, NULL, &n_err) == 0);
	st_config_hash(&a, ha);
	st_config_hash(&b, hb);
	CHECK_STR(ha, hb);

	/* A missing file named by the config: -t fails and says which. */
	f = fopen(conf, "w");
	fputs("[station]\ncalibration = nosuch.yml\n[camera]\nreplay_dir = scan\n", f);
	fclose(f);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "-t", "-c", conf, NULL },
			  out, sizeof(out), errf) == 3);
	CHECK(file_contains(errf, "good.conf:2: station.calibration: "));
	CHECK(file_contains(errf, "nosuch.yml: No such file or directory"));

	/* Bad values: every one reported, then the count. */
	f = fopen(conf, "w");
	fputs("[projector]\nmax_on_ms = 0\nbogus = 1\n[camera]\ngain = x\n", f);
	fclose(f);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "-t", "-c", conf, NULL },
			  out, sizeof(out), errf) == 3);
	CHECK(file_contains(errf, "good.conf:2: projector.max_on_ms: 0 not in 1..5000\n"));
	CHECK(file_contains(errf, "good.conf:3: projector.bogus: unknown key\n"));
	CHECK(file_contains(errf, "good.conf:5: camera.gain: 'x' is not a number\n"));
	CHECK(file_contains(errf, "3 error(s)"));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "-x", NULL }, out,
			  sizeof(out), errf) == 2);
	t_rmtree(dir);
	return 0;
}

/* --------------------------------------------------------- the daemon */

int t_daemon_notify_stop(int argc, char **argv)
{
	struct tst t;
	char got[4096];
	cJSON *r;
	char err[512];
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	CHECK(tst_start(&t, argv[1], (char *[]){ "WATCHDOG_USEC=200000", NULL }) == 0);
	if (t_failures)
		goto out;
	/* Watchdog pings at half WATCHDOG_USEC, from the loop. */
	CHECK(wait_notify(&t, "WATCHDOG=1", 1000, NULL, 0) == 0);
	CHECK(wait_notify(&t, "WATCHDOG=1", 1000, NULL, 0) == 0);
	r = request(&t, "{\"cmd\":\"ping\"}", err, sizeof(err));
	CHECK(reply_ok(r));
	cJSON_Delete(r);
	r = request(&t, "{\"cmd\":\"status\"}", err, sizeof(err));
	CHECK(reply_ok(r));
	CHECK(reply_num(r, "fds") > 3);
	CHECK(reply_num(r, "vm_rss_kb") > 0);
	cJSON_Delete(r);
	r = request(&t, "{\"cmd\":\"explode\"}", err, sizeof(err));
	CHECK(r && !reply_ok(r));
	CHECK(strstr(reply_str(r, "error"), "unknown request 'explode'") != NULL);
	cJSON_Delete(r);
	CHECK(projector_state(&t) == '0');
	kill(t.pid, SIGTERM);
	CHECK(wait_notify(&t, "STOPPING=1", 5000, got, sizeof(got)) == 0);
	t.pid = -t.pid;
	{
		int st;

		CHECK(waitpid(-t.pid, &st, 0) == -t.pid);
		CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
		t.pid = 0;
	}
	CHECK(access(t.sock, F_OK) != 0); /* the socket is removed */
	CHECK(projector_state(&t) == '0');
	CHECK(file_contains(t.log, "<5>main: ready: "));
out:
	tst_fini(&t);
	return 0;
}

int t_daemon_refuse_peer(int argc, char **argv)
{
	struct tst t;
	char extra[128], want[128], err[512];
	cJSON *r;
	struct stat sb;
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	/* Allowed: somebody else only. */
	snprintf(extra, sizeof(extra), "[control]\nallowed_uids = %u\nallowed_gids = %u\n",
		 (unsigned)getuid() + 4242, (unsigned)getgid() + 4242);
	/* [control] appears twice: the second header continues the section,
	 * the key is new there. */
	CHECK(tst_conf(&t, extra) == 0);
	CHECK(tst_start(&t, argv[1], NULL) == 0);
	if (t_failures)
		goto out;
	CHECK(stat(t.sock, &sb) == 0 && (sb.st_mode & 0777) == 0660);
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"P1\"}", err, sizeof(err));
	CHECK(r && !reply_ok(r));
	snprintf(want, sizeof(want), "permission denied: uid %u gid %u is not allowed",
		 (unsigned)getuid(), (unsigned)getgid());
	CHECK(strstr(reply_str(r, "error"), want) != NULL);
	cJSON_Delete(r);
	CHECK(n_entries(t.data) == 1); /* index.sqlite only: no visit */
	CHECK(tst_stop(&t) == 0);
	CHECK(file_contains(t.log, "<4>handle_client: refused peer pid "));
out:
	tst_fini(&t);
	return 0;
}

int t_daemon_capture(int argc, char **argv)
{
	struct tst t;
	char err[512], p[PATH_MAX + 64], sha[65];
	const char *visit;
	cJSON *r, *j;
	char *text;
	FILE *f;
	long n;
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	CHECK(tst_start(&t, argv[1], NULL) == 0);
	if (t_failures)
		goto out;
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"P7\",\"note\":\"first visit\"}",
		    err, sizeof(err));
	CHECK(reply_ok(r));
	if (!reply_ok(r)) {
		fprintf(stderr, "%s %s\n", err, reply_str(r, "error"));
		cJSON_Delete(r);
		goto out;
	}
	visit = reply_str(r, "visit");
	CHECK(strstr(visit, "/data/P7/") != NULL);
	CHECK(visit_complete(visit));
	CHECK(reply_num(r, "n_points") > 1000);
	CHECK(projector_state(&t) == '0');
	snprintf(p, sizeof(p), "%s/visit.json", visit);
	f = fopen(p, "rb");
	CHECK(f != NULL);
	fseek(f, 0, SEEK_END);
	n = ftell(f);
	fseek(f, 0, SEEK_SET);
	text = calloc(1, (size_t)n + 1);
	CHECK(fread(text, 1, (size_t)n, f) == (size_t)n);
	fclose(f);
	j = cJSON_Parse(text);
	free(text);
	CHECK(j != NULL);
	CHECK(st_sha256_file(t.calib, sha) == 0);
	CHECK_STR(reply_str(cJSON_GetObjectItem(j, "calibration"), "sha256"), sha);
	CHECK_STR(reply_str(j, "patient"), "P7");
	CHECK_STR(reply_str(j, "note"), "first visit");
	CHECK_STR(reply_str(j, "station"), "test bay");
	CHECK_STR(reply_str(cJSON_GetObjectItem(j, "requested_by"), "origin"), "socket");
	CHECK(reply_num(cJSON_GetObjectItem(j, "requested_by"), "uid") == getuid());
	CHECK(strlen(reply_str(cJSON_GetObjectItem(j, "config"), "hash_fnv1a64")) == 16);
	CHECK(reply_num(cJSON_GetObjectItem(j, "result"), "n_points") ==
	      reply_num(r, "n_points"));
	{
		const cJSON *s = cJSON_GetObjectItem(j, "sequence");
		/* The dot frame started after the projector switched on and
		 * settled, and before it went off. */
		CHECK(reply_num(s, "dots_exposure_start") >=
		      reply_num(s, "projector_on") + reply_num(s, "settle") - 1e-6);
		CHECK(reply_num(s, "projector_off") > reply_num(s, "dots_exposure_start"));
	}
	cJSON_Delete(j);
	cJSON_Delete(r);
	/* Bad requests are refused clearly. */
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"../etc\"}", err, sizeof(err));
	CHECK(r && !reply_ok(r));
	CHECK(strstr(reply_str(r, "error"), "patient identifier") != NULL);
	cJSON_Delete(r);
	CHECK(tst_stop(&t) == 0);
out:
	tst_fini(&t);
	return 0;
}

/* SIGTERM while a capture runs: no visit appears, the projector is off. */
int t_daemon_sigterm_mid_capture(int argc, char **argv)
{
	struct tst t;
	char p[PATH_MAX + 64];
	pid_t cli;
	int rc, st;

	if (argc < 5)
		return 2;
	rc = tst_init(&t, argv[3], argv[4]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	CHECK(tst_start(&t, argv[1], (char *[]){ "STATION_TEST_STAGE_DELAY_MS=300", NULL }) == 0);
	if (t_failures)
		goto out;
	cli = fork();
	if (cli == 0) {
		int fd = open("/dev/null", O_WRONLY);

		dup2(fd, 1);
		dup2(fd, 2);
		execl(argv[2], argv[2], "capture", "--config", t.conf,
		      "--patient", "P9", (char *)NULL);
		_exit(127);
	}
	/* The daemon says when the capture has started (STATUS=), then it
	 * is inside the pipeline (each stage boundary waits 300 ms). */
	CHECK(wait_notify(&t, "STATUS=Capturing (patient P9", 30000, NULL, 0) == 0);
	msleep(100);
	kill(t.pid, SIGTERM);
	CHECK(waitpid(cli, &st, 0) == cli);
	CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1); /* refused: cancelled */
	CHECK(tst_stop(&t) == 0);
	snprintf(p, sizeof(p), "%s/P9", t.data);
	CHECK(n_entries(p) == 0); /* no visit, no temporary */
	CHECK(projector_state(&t) == '0');
	CHECK(file_contains(t.log, "capture cancelled (stopping)"));
out:
	tst_fini(&t);
	return 0;
}

/* A full disk in the middle of a visit: nothing half-written is visible. */
int t_daemon_disk_full(int argc, char **argv)
{
	struct tst t;
	char err[512], p[PATH_MAX + 64];
	cJSON *r;
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	CHECK(tst_start(&t, argv[1], (char *[]){ "STATION_TEST_FAIL_WRITE=4", NULL }) == 0);
	if (t_failures)
		goto out;
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"P3\"}", err, sizeof(err));
	CHECK(r && !reply_ok(r));
	CHECK(strstr(reply_str(r, "error"), "No space left on device") != NULL);
	CHECK(strstr(reply_str(r, "error"), "A.ply") != NULL); /* the 5th file */
	cJSON_Delete(r);
	snprintf(p, sizeof(p), "%s/P3", t.data);
	CHECK(n_entries(p) == 0);
	CHECK(projector_state(&t) == '0');
	/* The fault was one-off: the next capture works. */
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"P3\"}", err, sizeof(err));
	CHECK(reply_ok(r));
	CHECK(visit_complete(reply_str(r, "visit")));
	cJSON_Delete(r);
	CHECK(n_entries(p) == 1);
	CHECK(tst_stop(&t) == 0);
out:
	tst_fini(&t);
	return 0;
}

/* SIGHUP: a bad file is refused and the daemon goes on; a good one applies. */
int t_daemon_reload(int argc, char **argv)
{
	struct tst t;
	char err[512];
	cJSON *r;
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	CHECK(tst_start(&t, argv[1], NULL) == 0);
	if (t_failures)
		goto out;
	CHECK(tst_conf(&t, "[projector]\nmax_on_ms = 0\n") == 0);
	kill(t.pid, SIGHUP);
	CHECK(wait_notify(&t, "READY=1", 10000, NULL, 0) == 0);
	CHECK(file_contains(t.log, "max_on_ms: set twice") ||
	      file_contains(t.log, "projector.max_on_ms: 0 not in 1..5000"));
	CHECK(file_contains(t.log, "keeping the running configuration"));
	r = request(&t, "{\"cmd\":\"ping\"}", err, sizeof(err));
	CHECK(reply_ok(r));
	cJSON_Delete(r);
	/* A good change: the station's name. */
	CHECK(tst_conf(&t, NULL) == 0);
	{
		FILE *f = fopen(t.conf, "r+");
		char buf[4096];
		size_t n = fread(buf, 1, sizeof(buf) - 1, f);
		char *s;

		buf[n] = 0;
		s = strstr(buf, "name = test bay");
		memcpy(s, "name = bay two!", 15);
		rewind(f);
		fwrite(buf, 1, n, f);
		fclose(f);
	}
	kill(t.pid, SIGHUP);
	CHECK(wait_notify(&t, "READY=1", 10000, NULL, 0) == 0);
	CHECK(file_contains(t.log, "<5>reload: reloaded "));
	r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"P1\"}", err, sizeof(err));
	CHECK(reply_ok(r));
	if (reply_ok(r)) {
		char p[PATH_MAX + 32];

		snprintf(p, sizeof(p), "%s/visit.json", reply_str(r, "visit"));
		CHECK(file_contains(p, "\"station\":\t\"bay two!\""));
	}
	cJSON_Delete(r);
	CHECK(tst_stop(&t) == 0);
out:
	tst_fini(&t);
	return 0;
}

/* Many captures through the daemon: memory and descriptors stay flat. */
int t_daemon_soak(int argc, char **argv)
{
	struct tst t;
	char err[512];
	long n_caps, i, rss0 = 0, fds0 = 0, rss = 0, fds = 0, warm;
	cJSON *r;
	int rc;

	if (argc < 5)
		return 2;
	n_caps = strtol(argv[4], NULL, 10);
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	/* Fast: a 640x400 crop around the marker with its own calibration
	 * (the principal point moves with the crop). */
	{
		calib_station st;
		int x0, y0;

		CHECK(calib_station_load(t.calib, &st, err, sizeof(err)) == 0);
		snprintf(t.small, sizeof(t.small), "%s/small", t.dir);
		CHECK(t_scan_crop(t.scan, st.projector.marker_row,
				  st.projector.marker_col, 640, 400, t.small, &x0,
				  &y0) == 0);
		calib_station_free(&st);
		CHECK(t_calib_from_truth(argv[3], t.calib, x0, y0, 640, 400) == 0);
		t.scan = t.small;
	}
	CHECK(tst_conf(&t, "[projector]\nsettle_ms = 1\n[camera]\nexposure_us = 1000\n") == 0);
	CHECK(tst_start(&t, argv[1], NULL) == 0);
	if (t_failures)
		goto out;
	warm = n_caps / 10 > 5 ? n_caps / 10 : 5;
	for (i = 0; i < n_caps && !t_failures; i++) {
		r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"soak\"}", err,
			    sizeof(err));
		CHECK(reply_ok(r));
		if (reply_ok(r))
			t_rmtree(reply_str(r, "visit")); /* keep the disk small */
		else
			fprintf(stderr, "capture %ld: %s %s\n", i, err,
				reply_str(r, "error"));
		cJSON_Delete(r);
		if (i + 1 == warm || i + 1 == n_caps) {
			r = request(&t, "{\"cmd\":\"status\"}", err, sizeof(err));
			rss = (long)reply_num(r, "vm_rss_kb");
			fds = (long)reply_num(r, "fds");
			cJSON_Delete(r);
			if (i + 1 == warm) {
				rss0 = rss;
				fds0 = fds;
			}
			if (i + 1 == warm || i + 1 == n_caps || (i + 1) % 100 == 0)
				fprintf(stderr, "after %ld captures: VmRSS %ld kB, %ld fds\n",
					i + 1, rss, fds);
		}
	}
	CHECK(fds == fds0);
	/* A leak of even 1 kB per capture would show over hundreds. */
	CHECK(rss <= rss0 + 1024);
	CHECK(projector_state(&t) == '0');
	CHECK(tst_stop(&t) == 0);
out:
	tst_fini(&t);
	return 0;
}

/* ------------------------------------------------ station capture --replay */

struct truth_pt {
	int row, col, vis;
	double x, y, z;
};

/* truth.tsv: row col visible u v x y z (comment lines start with '#'). */
static struct truth_pt *truth_read(const char *path, size_t *n)
{
	FILE *f = fopen(path, "r");
	char line[512];
	struct truth_pt *t = NULL, p;
	size_t cap = 0;
	double u, v;

	*n = 0;
	if (!f)
		return NULL;
	while (fgets(line, sizeof(line), f)) {
		if (sscanf(line, "%d %d %d %lf %lf %lf %lf %lf", &p.row, &p.col,
			   &p.vis, &u, &v, &p.x, &p.y, &p.z) != 8)
			continue;
		if (*n == cap) {
			cap = cap ? 2 * cap : 4096;
			t = realloc(t, cap * sizeof(*t));
		}
		t[(*n)++] = p;
	}
	fclose(f);
	return t;
}

/* Copies `repo` to the test's config, replacing the keys that name
 * places: the calibration, the data, the socket; replay_dir made absolute. */
static int repo_conf(struct tst *t, const char *repo, const char *calib)
{
	FILE *in = fopen(repo, "r"), *out = fopen(t->conf, "w");
	char line[1024];
	int n_replaced = 0;

	if (!in || !out) {
		if (in)
			fclose(in);
		if (out)
			fclose(out);
		return -errno;
	}
	while (fgets(line, sizeof(line), in)) {
		if (!strncmp(line, "calibration =", 13)) {
			fprintf(out, "calibration = %s\n", calib);
			n_replaced++;
		} else if (!strncmp(line, "data_dir =", 10)) {
			fprintf(out, "data_dir = data\n");
			n_replaced++;
		} else if (!strncmp(line, "socket =", 8)) {
			fprintf(out, "socket = s.sock\n");
			n_replaced++;
		} else if (!strncmp(line, "replay_dir =", 12)) {
			fprintf(out, "replay_dir = %s\n", t->scan);
			n_replaced++;
		} else {
			fputs(line, out);
		}
	}
	fclose(in);
	return fclose(out) == 0 && n_replaced == 4 ? 0 : -EINVAL;
}

int t_replay_end_to_end(int argc, char **argv)
{
	struct tst t;
	char out[8192], errf[PATH_MAX + 32], truthp[PATH_MAX + 32];
	char p[PATH_MAX + 64], line[256], visit[PATH_MAX];
	struct truth_pt *tr;
	size_t n_truth, n_vis = 0, n_pts = 0, n_lab = 0, n_other = 0, i;
	size_t n_tris = 0;
	double se = 0, maxe = 0, rms_limit = 0.25;
	size_t min_percent = 95;
	FILE *fa, *fl;
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	if (argc >= 6) {
		/* The repository's station.conf with a real calibration (from
		 * `station calibrate`), its paths made to point here. */
		if (access(argv[5], R_OK) != 0) {
			fprintf(stderr, "SKIP: no calibration %s\n", argv[5]);
			tst_fini(&t);
			return 77;
		}
		CHECK(repo_conf(&t, argv[4], argv[5]) == 0);
		if (argc >= 7)
			rms_limit = strtod(argv[6], NULL);
		if (argc >= 8)
			min_percent = strtoul(argv[7], NULL, 10);
	} else {
		CHECK(tst_conf(&t, NULL) == 0);
	}
	snprintf(errf, sizeof(errf), "%s/capture.err", t.dir);
	rc = run_capture(argv[1], (char *[]){ argv[1], "capture", "--config", t.conf,
					     "--replay", (char *)t.scan, "--patient",
					     "R1", "--note", "replayed", NULL },
			 out, sizeof(out), errf);
	CHECK(rc == 0);
	if (rc) {
		snprintf(p, sizeof(p), "cat %.200s >&2", errf);
		if (system(p) != 0)
			fprintf(stderr, "no stderr\n");
		goto out;
	}
	CHECK(sscanf(out, "%4095s", visit) == 1);
	CHECK(strstr(visit, "/data/R1/") != NULL);
	CHECK(visit_complete(visit));
	CHECK(file_contains(errf, "station capture: replaying "));

	/* Points against the simulator's ground truth, by projector label. */
	snprintf(truthp, sizeof(truthp), "%s/truth.tsv", t.scan);
	tr = truth_read(truthp, &n_truth);
	CHECK(tr && n_truth > 1000);
	for (i = 0; i < n_truth; i++)
		n_vis += tr[i].vis == 1;
	snprintf(p, sizeof(p), "%s/A", visit);
	fa = fopen(p, "r");
	snprintf(p, sizeof(p), "%s/A.labels", visit);
	fl = fopen(p, "r");
	CHECK(fa && fl);
	while (fa && fl && fgets(line, sizeof(line), fa)) {
		double x, y, z;
		int row, col;
		size_t k;

		if (sscanf(line, "%lf %lf %lf", &x, &y, &z) != 3 ||
		    !fgets(line, sizeof(line), fl) ||
		    sscanf(line, "%d %d", &row, &col) != 2) {
			t_failures++;
			break;
		}
		n_pts++;
		for (k = 0; k < n_truth; k++)
			if (tr[k].row == row && tr[k].col == col)
				break;
		if (k == n_truth || tr[k].vis != 1) {
			/* Reconstruction's business (a grazing dot at the
			 * silhouette the simulator calls too faint); counted. */
			fprintf(stderr, "point %zu (%d,%d): truth says visible=%d\n",
				n_pts - 1, row, col, k == n_truth ? -1 : tr[k].vis);
			n_other++;
			continue;
		}
		n_lab++;
		{
			double e = sqrt((x - tr[k].x) * (x - tr[k].x) +
					(y - tr[k].y) * (y - tr[k].y) +
					(z - tr[k].z) * (z - tr[k].z));
			se += e * e;
			if (e > maxe)
				maxe = e;
		}
	}
	if (fa)
		fclose(fa);
	if (fl)
		fclose(fl);
	free(tr);
	fprintf(stderr, "%zu points of %zu visible dots (%zu not visible in the truth); RMS %.3f mm, max %.3f mm\n",
		n_pts, n_vis, n_other, n_lab ? sqrt(se / (double)n_lab) : -1.0, maxe);
	CHECK(n_other * 100 <= n_pts); /* at most 1 % */
	CHECK(n_pts >= n_vis * min_percent / 100);
	/* SPEC 4.3 with the exact calibration; with a measured one (repo
	 * config) the limit comes from the command line. */
	CHECK(n_lab && sqrt(se / (double)n_lab) <= rms_limit);
	CHECK(maxe <= 6 * rms_limit);

	/* The surface: valid indices, about 2 triangles per point. */
	snprintf(p, sizeof(p), "%s/A.surface", visit);
	fa = fopen(p, "r");
	while (fa && fgets(line, sizeof(line), fa)) {
		unsigned a, b, c;

		CHECK(sscanf(line, "%u %u %u", &a, &b, &c) == 3 && a < n_pts &&
		      b < n_pts && c < n_pts);
		n_tris++;
	}
	if (fa)
		fclose(fa);
	CHECK(n_tris > n_pts && n_tris <= 2 * n_pts - 5);
	snprintf(p, sizeof(p), "%s/A.ply", visit);
	CHECK(file_contains(p, "format binary_little_endian 1.0"));
	snprintf(p, sizeof(p), "%s/visit.json", visit);
	CHECK(file_contains(p, "\"origin\":\t\"replay\""));
	CHECK(file_contains(p, "\"note\":\t\"replayed\""));

	/* And it is listed. */
	rc = run_capture(argv[1], (char *[]){ argv[1], "list", "--data", t.data,
					     "--patient", "R1", NULL },
			 out, sizeof(out), errf);
	CHECK(rc == 0);
	CHECK(strstr(out, visit) != NULL);
	CHECK(strstr(out, "replayed") != NULL);
out:
	tst_fini(&t);
	return 0;
}

int t_replay_bad_input(int argc, char **argv)
{
	struct tst t;
	char out[4096], errf[PATH_MAX + 32], nodir[PATH_MAX + 32];
	int rc;

	if (argc < 4)
		return 2;
	rc = tst_init(&t, argv[2], argv[3]);
	if (rc)
		return rc;
	CHECK(tst_conf(&t, NULL) == 0);
	snprintf(errf, sizeof(errf), "%s/capture.err", t.dir);
	snprintf(nodir, sizeof(nodir), "%s/nosuch", t.dir);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "capture", "--config", t.conf,
					      "--replay", nodir, NULL },
			  out, sizeof(out), errf) == 3);
	CHECK(file_contains(errf, "nosuch"));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "capture", "--config", t.conf,
					      "--replay", (char *)t.scan, "--patient",
					      "../../etc", NULL },
			  out, sizeof(out), errf) == 2);
	CHECK(file_contains(errf, "patient identifier"));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "capture", "--config", t.conf,
					      "--data", t.data, NULL },
			  out, sizeof(out), errf) == 2);
	/* No daemon: a clear message, exit 5. */
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "capture", "--config", t.conf,
					      NULL },
			  out, sizeof(out), errf) == 5);
	CHECK(file_contains(errf, "is stationd running?"));
	CHECK(n_entries(t.data) <= 1);
	tst_fini(&t);
	return 0;
}

/* station list and station devices as a user runs them. */
int t_cli_list_devices(int argc, char **argv)
{
	char dir[PATH_MAX], errf[PATH_MAX + 32], out[65536];

	if (argc < 2)
		return 2;
	t_tmpdir(dir, sizeof(dir));
	snprintf(errf, sizeof(errf), "%s/err", dir);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "list", "--data", dir, NULL },
			  out, sizeof(out), errf) == 0);
	CHECK(file_contains(errf, "no visits in "));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "list", "--data", dir,
					      "--patient", "a/../b", NULL },
			  out, sizeof(out), errf) == 2);
	CHECK(file_contains(errf, "patient identifier"));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "list", "--bogus", NULL },
			  out, sizeof(out), errf) == 2);
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "list", "--help", NULL },
			  out, sizeof(out), errf) == 0);
	CHECK(strstr(out, "Usage: station list") != NULL);
	/* Whatever this machine has: every camera gets a formats line, and
	 * the absence of devices is said, not silent. */
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "devices", "--lines", NULL },
			  out, sizeof(out), errf) == 0);
	CHECK(strstr(out, "no camera found") || strstr(out, "formats: "));
	CHECK(strstr(out, "no GPIO chip found") || strstr(out, "gpiochip "));
	CHECK(run_capture(argv[1], (char *[]){ argv[1], "devices", "extra", NULL },
			  out, sizeof(out), errf) == 2);
	t_rmtree(dir);
	return 0;
}

/* The camera fails mid-sequence: the capture fails clearly, the projector
 * is off, the daemon goes on (and reopens a lost camera on demand). */
int t_daemon_camera_faults(int argc, char **argv)
{
	static const char *const faults[] = { "STATION_TEST_CAMERA_FAULT=3:ENODEV",
					      "STATION_TEST_CAMERA_FAULT=3:ETIMEDOUT" };
	struct tst t;
	char err[512];
	cJSON *r;
	int rc, k;

	if (argc < 4)
		return 2;
	for (k = 0; k < 2; k++) {
		rc = tst_init(&t, argv[2], argv[3]);
		if (rc)
			return rc;
		CHECK(tst_conf(&t, "[camera]\nframe_timeout_ms = 200\n") == 0);
		CHECK(tst_start(&t, argv[1], (char *[]){ (char *)faults[k], NULL }) == 0);
		if (t_failures) {
			tst_fini(&t);
			return 0;
		}
		r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"F1\"}", err, sizeof(err));
		CHECK(r && !reply_ok(r));
		/* Grab 3 is the first dot frame (the projector on) at normal
		 * speed; a slow build (ASan) discards more ambient frames first. */
		CHECK(strstr(reply_str(r, "error"), "acquisition: dots frame: ") ||
		      strstr(reply_str(r, "error"), "acquisition: ambient frame: "));
		fprintf(stderr, "%s: %s\n", faults[k], reply_str(r, "error"));
		cJSON_Delete(r);
		CHECK(projector_state(&t) == '0');
		r = request(&t, "{\"cmd\":\"capture\",\"patient\":\"F1\"}", err, sizeof(err));
		if (k == 0) {
			/* Reopened, and the (injected) camera is gone again. */
			CHECK(r && !reply_ok(r));
			CHECK(file_contains(t.log, "camera gone: closing the devices"));
			CHECK(file_contains(t.log, "devices reopened: "));
		} else {
			/* A timeout is not a lost camera: the next capture works. */
			CHECK(reply_ok(r));
			CHECK(visit_complete(reply_str(r, "visit")));
		}
		cJSON_Delete(r);
		CHECK(projector_state(&t) == '0');
		r = request(&t, "{\"cmd\":\"ping\"}", err, sizeof(err));
		CHECK(reply_ok(r));
		cJSON_Delete(r);
		CHECK(tst_stop(&t) == 0);
		tst_fini(&t);
	}
	return 0;
}
