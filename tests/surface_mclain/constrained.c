#include <stdio.h>

int test_constrained(const char *name);

int test_constrained(const char *name)
{
	fprintf(stderr, "unknown constrained case %s\n", name);
	return 2;
}
