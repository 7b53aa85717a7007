/* A minimal harness: one binary, one case per invocation (argv[1]). */
#ifndef TESTS_STATION_DAEMON_HARNESS_H
#define TESTS_STATION_DAEMON_HARNESS_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

extern int t_failures;

#define CHECK(cond)                                                          \
	do {                                                                 \
		if (!(cond)) {                                               \
			fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, \
				__LINE__, #cond);                            \
			t_failures++;                                        \
		}                                                            \
	} while (0)

#define CHECK_STR(a, b)                                                      \
	do {                                                                 \
		const char *a_ = (a), *b_ = (b);                             \
		if (!a_ || !b_ || strcmp(a_, b_)) {                          \
			fprintf(stderr, "%s:%d: '%s' != '%s'\n", __FILE__,   \
				__LINE__, a_ ? a_ : "(null)",                \
				b_ ? b_ : "(null)");                         \
			t_failures++;                                        \
		}                                                            \
	} while (0)

typedef struct t_case {
	const char *name;
	int (*run)(int argc, char **argv); /* 0 pass, 77 skip, else fail */
} t_case;

/* Collected messages of the config parser. */
typedef struct t_msgs {
	size_t n;
	char msg[64][512];
} t_msgs;
void t_msgs_add(void *ctx, const char *msg);
int t_msgs_has(const t_msgs *m, const char *msg);
void t_msgs_dump(const t_msgs *m);

/* A fresh empty directory under $TMPDIR (or /tmp); path into out. */
void t_tmpdir(char *out, size_t len);
void t_rmtree(const char *path);

#endif
