/*
 * Logging of the station (the only module that logs). Lines go to stderr
 * with the syslog level prefix systemd's journal understands ("<3>" error
 * .. "<7>" debug) and the function that logged:
 *   <4>st_daemon_accept: peer uid 1000 gid 1000 refused
 * The level is checked before anything is formatted.
 */
#ifndef STATION_LOG_H
#define STATION_LOG_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

enum st_log_level {
	ST_LOG_ERR = 3,
	ST_LOG_WARNING = 4,
	ST_LOG_NOTICE = 5,
	ST_LOG_INFO = 6,
	ST_LOG_DEBUG = 7,
};

/* The most verbose level logged (default ST_LOG_INFO). The one global of
 * the station's logger: a process has one log. */
void st_log_set_level(int level);
int st_log_get_level(void);
/* Where lines go (default stderr); tests may pass a tmpfile. */
void st_log_set_stream(FILE *f);

void st_log_write(int level, const char *func, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

#define st_log(level, ...)                                                   \
	do {                                                                 \
		if ((level) <= st_log_get_level())                           \
			st_log_write((level), __func__, __VA_ARGS__);        \
	} while (0)

#define st_err(...) st_log(ST_LOG_ERR, __VA_ARGS__)
#define st_warn(...) st_log(ST_LOG_WARNING, __VA_ARGS__)
#define st_notice(...) st_log(ST_LOG_NOTICE, __VA_ARGS__)
#define st_info(...) st_log(ST_LOG_INFO, __VA_ARGS__)
#define st_debug(...) st_log(ST_LOG_DEBUG, __VA_ARGS__)

#ifdef __cplusplus
}
#endif

#endif /* STATION_LOG_H */
