/* tests: a whole file read into memory, for the test programs of every suite. */
#ifndef TESTS_SLURP_H
#define TESTS_SLURP_H

#include <stdio.h>
#include <stdlib.h>

/*
 * The file at path as a NUL-terminated string (the caller frees it), its
 * length in *len if len is not NULL; NULL if it cannot be read.
 */
static inline char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *text = NULL;
	long n;

	if (!f)
		return NULL;
	if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0) {
		rewind(f);
		text = calloc(1, (size_t)n + 1);
		if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
			free(text);
			text = NULL;
		}
		if (text && len)
			*len = (size_t)n;
	}
	fclose(f);
	return text;
}

#endif /* TESTS_SLURP_H */
