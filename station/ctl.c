/* Control socket: one JSON line each way over a UNIX stream socket. */
#define _GNU_SOURCE /* struct ucred */
#include "station/ctl.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

static int make_addr(const char *path, struct sockaddr_un *a, char *err,
		     size_t err_len)
{
	memset(a, 0, sizeof(*a));
	a->sun_family = AF_UNIX;
	if (strlen(path) >= sizeof(a->sun_path)) {
		snprintf(err, err_len, "%s: socket path longer than %zu bytes",
			 path, sizeof(a->sun_path) - 1);
		return -ENAMETOOLONG;
	}
	strcpy(a->sun_path, path);
	return 0;
}

int st_ctl_connect(const char *path, int *fd_out, char *err, size_t err_len)
{
	struct sockaddr_un a;
	int fd, rc;

	*fd_out = -1;
	rc = make_addr(path, &a, err, err_len);
	if (rc < 0)
		return rc;
	fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		rc = -errno;
		snprintf(err, err_len, "socket: %s", strerror(-rc));
		return rc;
	}
	if (connect(fd, (struct sockaddr *)&a, sizeof(a)) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: cannot connect: %s%s", path,
			 strerror(-rc),
			 rc == -ENOENT || rc == -ECONNREFUSED ?
				 " (is stationd running?)" : "");
		close(fd);
		return rc;
	}
	*fd_out = fd;
	return 0;
}

int st_ctl_listen(const char *path, int *fd_out, char *err, size_t err_len)
{
	struct sockaddr_un a;
	struct stat sb;
	int fd, probe, rc;
	mode_t old;

	*fd_out = -1;
	rc = make_addr(path, &a, err, err_len);
	if (rc < 0)
		return rc;
	if (lstat(path, &sb) == 0) {
		if (!S_ISSOCK(sb.st_mode)) {
			snprintf(err, err_len, "%s: exists and is not a socket",
				 path);
			return -EEXIST;
		}
		if (st_ctl_connect(path, &probe, (char[8]){ 0 }, 8) == 0) {
			close(probe);
			snprintf(err, err_len,
				 "%s: another daemon is listening", path);
			return -EADDRINUSE;
		}
		unlink(path); /* stale */
	}
	fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	if (fd < 0) {
		rc = -errno;
		snprintf(err, err_len, "socket: %s", strerror(-rc));
		return rc;
	}
	/* Created 0660 from the start: no window with wider permissions. */
	old = umask(0117);
	rc = bind(fd, (struct sockaddr *)&a, sizeof(a));
	umask(old);
	if (rc != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: bind: %s", path, strerror(-rc));
		goto err_close;
	}
	if (chmod(path, 0660) != 0 || listen(fd, 16) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: %s", path, strerror(-rc));
		unlink(path);
		goto err_close;
	}
	*fd_out = fd;
	return 0;

err_close:
	close(fd);
	return rc;
}

int st_ctl_peer(int fd, pid_t *pid, uid_t *uid, gid_t *gid)
{
	struct ucred c;
	socklen_t len = sizeof(c);

	if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &c, &len) != 0)
		return -errno;
	if (pid)
		*pid = c.pid;
	if (uid)
		*uid = c.uid;
	if (gid)
		*gid = c.gid;
	return 0;
}

static int write_all(int fd, const char *p, size_t n)
{
	while (n) {
		ssize_t w = send(fd, p, n, MSG_NOSIGNAL);

		if (w < 0) {
			if (errno == EINTR)
				continue;
			if (errno == EAGAIN) {
				struct pollfd pf = { .fd = fd, .events = POLLOUT };

				if (poll(&pf, 1, 2000) <= 0)
					return -ETIMEDOUT;
				continue;
			}
			return -errno;
		}
		p += w;
		n -= (size_t)w;
	}
	return 0;
}

int st_ctl_send(int fd, const cJSON *msg)
{
	char *text = cJSON_PrintUnformatted(msg);
	size_t n;
	int rc;

	if (!text)
		return -ENOMEM;
	n = strlen(text);
	if (n + 1 > ST_CTL_MAX_LINE) {
		free(text);
		return -EMSGSIZE;
	}
	rc = write_all(fd, text, n);
	if (!rc)
		rc = write_all(fd, "\n", 1);
	free(text);
	return rc;
}

int st_ctl_send_error(int fd, const char *text)
{
	cJSON *m = cJSON_CreateObject();
	int rc;

	if (!m)
		return -ENOMEM;
	cJSON_AddBoolToObject(m, "ok", 0);
	cJSON_AddStringToObject(m, "error", text);
	rc = st_ctl_send(fd, m);
	cJSON_Delete(m);
	return rc;
}

static int64_t now_ms(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000 + t.tv_nsec / 1000000;
}

int st_ctl_recv(int fd, int timeout_ms, cJSON **out, char *err,
		size_t err_len)
{
	char *buf;
	size_t n = 0;
	int64_t deadline = now_ms() + timeout_ms;
	int rc;

	*out = NULL;
	buf = malloc(ST_CTL_MAX_LINE + 1);
	if (!buf)
		return -ENOMEM;
	for (;;) {
		struct pollfd pf = { .fd = fd, .events = POLLIN };
		int wait = -1;
		ssize_t r;
		char *nl;

		if (timeout_ms >= 0) {
			int64_t left = deadline - now_ms();

			wait = left > 0 ? (int)left : 0;
		}
		rc = poll(&pf, 1, wait);
		if (rc < 0 && errno == EINTR)
			continue;
		if (rc == 0) {
			snprintf(err, err_len, "no reply within %d ms",
				 timeout_ms);
			rc = -ETIMEDOUT;
			goto out;
		}
		/* Read only up to the line's end: one message per line. */
		r = recv(fd, buf + n, ST_CTL_MAX_LINE - n, MSG_PEEK);
		if (r < 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			rc = -errno;
			snprintf(err, err_len, "recv: %s", strerror(-rc));
			goto out;
		}
		if (r == 0) {
			snprintf(err, err_len, "connection closed%s",
				 n ? " in the middle of a message" : "");
			rc = -ECONNRESET;
			goto out;
		}
		nl = memchr(buf + n, '\n', (size_t)r);
		if (nl)
			r = nl - (buf + n) + 1;
		r = recv(fd, buf + n, (size_t)r, 0);
		if (r <= 0) {
			rc = r < 0 ? -errno : -ECONNRESET;
			snprintf(err, err_len, "recv: %s", strerror(-rc));
			goto out;
		}
		n += (size_t)r;
		if (nl)
			break;
		if (n >= ST_CTL_MAX_LINE) {
			snprintf(err, err_len, "message longer than %d bytes",
				 ST_CTL_MAX_LINE);
			rc = -EMSGSIZE;
			goto out;
		}
	}
	buf[n] = 0;
	*out = cJSON_Parse(buf);
	if (!*out || !cJSON_IsObject(*out)) {
		cJSON_Delete(*out);
		*out = NULL;
		snprintf(err, err_len, "malformed message (not a JSON object)");
		rc = -EBADMSG;
		goto out;
	}
	rc = 0;
out:
	free(buf);
	return rc;
}

int st_ctl_request(const char *path, const cJSON *req, int timeout_ms,
		   cJSON **reply, char *err, size_t err_len)
{
	int fd, rc;

	*reply = NULL;
	rc = st_ctl_connect(path, &fd, err, err_len);
	if (rc < 0)
		return rc;
	rc = st_ctl_send(fd, req);
	if (rc < 0 && rc != -EPIPE && rc != -ECONNRESET) {
		snprintf(err, err_len, "%s: send: %s", path, strerror(-rc));
		close(fd);
		return rc;
	}
	/* Even if sending failed, a refusal may be waiting to be read. */
	rc = st_ctl_recv(fd, timeout_ms, reply, err, err_len);
	close(fd);
	return rc;
}
