/* tests: the checks of the test programs, with where and why they failed. */
#ifndef TESTS_CHECK_H
#define TESTS_CHECK_H

#include <stdio.h>

/* Prints "file:line: check failed: cond: " and the printf-style message. */
#define CHECK_REPORT(cond, ...)                                              \
	do {                                                                 \
		fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__,      \
			__LINE__, #cond);                                    \
		fprintf(stderr, __VA_ARGS__);                                \
		fputc('\n', stderr);                                         \
	} while (0)

/* In a function returning int: on failure prints where and why, returns 1. */
#define CHECK(cond, ...)                                                     \
	do {                                                                 \
		if (!(cond)) {                                               \
			CHECK_REPORT(cond, __VA_ARGS__);                     \
			return 1;                                            \
		}                                                            \
	} while (0)

/* On failure prints where and why, counts it in `failures` and goes on. */
#define CHECK_COUNT(cond, ...)                                               \
	do {                                                                 \
		if (!(cond)) {                                               \
			CHECK_REPORT(cond, __VA_ARGS__);                     \
			failures++;                                          \
		}                                                            \
	} while (0)

#endif /* TESTS_CHECK_H */
