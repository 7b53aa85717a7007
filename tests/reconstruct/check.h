/* tests/reconstruct: the check of a condition, with a message, that fails the test case. */
#ifndef TESTS_RECONSTRUCT_CHECK_H
#define TESTS_RECONSTRUCT_CHECK_H

#include <stdio.h>

/* In a function returning int: prints where and why, returns 1. */
#define CHECK(cond, ...)                                                  \
	do {                                                              \
		if (!(cond)) {                                            \
			fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, \
				__LINE__, #cond);                         \
			fprintf(stderr, __VA_ARGS__);                     \
			fprintf(stderr, "\n");                            \
			return 1;                                         \
		}                                                         \
	} while (0)

#endif /* TESTS_RECONSTRUCT_CHECK_H */
