/* surf_strerror: one string for every value the module returns. */
#include "surface/surface.h"

#include <string.h>

const char *surf_strerror(int err)
{
	switch (err) {
	case 0:
		return "success";
#define SURF_ERROR_CASE(name, value, text) \
	case name:                         \
		return text;
		SURF_ERRORS(SURF_ERROR_CASE)
#undef SURF_ERROR_CASE
	default:
		break;
	}
	if (err < 0 && err > -4096)
		return strerror(-err); /* glibc: a static table string */
	return "unknown error";
}
