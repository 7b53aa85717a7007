/* Logging: "<level>function: message" lines for the journal. */
#include "station/log.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static int log_level = ST_LOG_INFO;
static FILE *log_stream;

void st_log_set_level(int level)
{
	if (level < ST_LOG_ERR)
		level = ST_LOG_ERR;
	if (level > ST_LOG_DEBUG)
		level = ST_LOG_DEBUG;
	log_level = level;
}

int st_log_get_level(void)
{
	return log_level;
}

void st_log_set_stream(FILE *f)
{
	log_stream = f;
}

void st_log_write(int level, const char *func, const char *fmt, ...)
{
	char line[1024];
	FILE *out = log_stream ? log_stream : stderr;
	va_list ap;
	int n;
	char *nl;

	n = snprintf(line, sizeof(line), "<%d>%s: ", level, func);
	if (n < 0 || (size_t)n >= sizeof(line))
		return;
	va_start(ap, fmt);
	vsnprintf(line + n, sizeof(line) - (size_t)n, fmt, ap);
	va_end(ap);
	/* One record per line: the journal splits at newlines. */
	while ((nl = strchr(line + n, '\n')))
		*nl = ' ';
	fprintf(out, "%s\n", line);
	fflush(out);
}
