/*
 * The control socket shared by stationd and the station CLI: a UNIX
 * SOCK_STREAM socket; the client sends one request and reads one reply,
 * each a JSON object on one line (terminated by '\n', at most
 * ST_CTL_MAX_LINE bytes). See docs/station.md for the requests.
 *
 *   -> {"cmd":"capture","patient":"P1","note":"..."}
 *   <- {"ok":true,"visit":"data/P1/2026-12-12T214021Z","n_points":1998,...}
 *   <- {"ok":false,"error":"..."}
 */
#ifndef STATION_CTL_H
#define STATION_CTL_H

#include <stddef.h>
#include <sys/types.h>

#include <cjson/cJSON.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ST_CTL_MAX_LINE 16384

/*
 * Creates the listening socket at `path` (mode 0660, close-on-exec,
 * non-blocking). A stale socket file (nobody listening) is replaced; a
 * live one is an error (-EADDRINUSE: another daemon runs).
 */
int st_ctl_listen(const char *path, int *fd_out, char *err, size_t err_len);
/* Connects to the daemon's socket (blocking, close-on-exec). */
int st_ctl_connect(const char *path, int *fd_out, char *err, size_t err_len);
/* The peer's credentials (SO_PEERCRED). */
int st_ctl_peer(int fd, pid_t *pid, uid_t *uid, gid_t *gid);

/* Sends msg as one line. 0 or a negative errno. */
int st_ctl_send(int fd, const cJSON *msg);
/* Sends {"ok":false,"error":text}. */
int st_ctl_send_error(int fd, const char *text);
/*
 * Reads one line (waiting at most timeout_ms; < 0 forever) and parses it.
 * *out is the caller's (cJSON_Delete). Errors: -ETIMEDOUT, -ECONNRESET
 * (closed before a full line), -EMSGSIZE, -EBADMSG (not a JSON object).
 */
int st_ctl_recv(int fd, int timeout_ms, cJSON **out, char *err,
		size_t err_len);

/* Client side: connect, send req, wait for the reply. */
int st_ctl_request(const char *path, const cJSON *req, int timeout_ms,
		   cJSON **reply, char *err, size_t err_len);

#ifdef __cplusplus
}
#endif

#endif /* STATION_CTL_H */
