/*
 * Readers and writers of the visit formats (SPEC section 3): points
 * ("x y z"), index lists ("i"), triangles ("i j k"), labels ("row col").
 * Every line is one record; the record index is the line number from 0.
 * Errors name the file and the line: "A:12: reason".
 */
#include "surface/surface.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define IO_MAX_LINE 4096
#define IO_MAX_COORD 1e12 /* mm: a million km; anything larger is garbage */
#define IO_MAX_RECORDS ((size_t)1 << 28)

typedef struct io_reader {
	FILE *f;
	const char *name;
	char *err;
	size_t err_len;
	char *line;
	size_t cap;
	size_t lineno; /* 1-based number of the line in `line` */
	const char *pos;
} io_reader;

static int io_fail(io_reader *r, int rc, const char *fmt, ...)
{
	va_list ap;
	int k;

	if (!r->err || !r->err_len)
		return rc;
	k = snprintf(r->err, r->err_len, "%s:%zu: ", r->name ? r->name : "(input)",
		     r->lineno);
	if (k < 0 || (size_t)k >= r->err_len)
		return rc;
	va_start(ap, fmt);
	vsnprintf(r->err + k, r->err_len - (size_t)k, fmt, ap);
	va_end(ap);
	return rc;
}

/*
 * Next line into r->line without its end of line (LF or CRLF). Returns 1 on
 * a line, 0 at the end of the file, a negative code on error.
 */
static int io_next(io_reader *r)
{
	ssize_t len;

	errno = 0;
	len = getline(&r->line, &r->cap, r->f);
	if (len < 0) {
		if (ferror(r->f)) {
			int e = errno ? errno : EIO;

			r->lineno++;
			return io_fail(r, -e, "read error: %s", strerror(e));
		}
		if (errno == ENOMEM)
			return io_fail(r, -ENOMEM, "out of memory");
		return 0;
	}
	r->lineno++;
	if (strlen(r->line) != (size_t)len)
		return io_fail(r, SURF_E_PARSE, "NUL byte in line");
	if (len > IO_MAX_LINE)
		return io_fail(r, SURF_E_PARSE, "line longer than %d characters",
			       IO_MAX_LINE);
	if (len > 0 && r->line[len - 1] == '\n')
		r->line[--len] = '\0';
	if (len > 0 && r->line[len - 1] == '\r')
		r->line[--len] = '\0';
	r->pos = r->line;
	return 1;
}

static void io_skip_space(io_reader *r)
{
	while (*r->pos == ' ' || *r->pos == '\t')
		r->pos++;
}

/* Nonzero if only blanks remain on the line. */
static int io_at_end(io_reader *r)
{
	io_skip_space(r);
	return *r->pos == '\0';
}

/* A token ends at a blank or the end of the line. */
static int io_token_end(char c)
{
	return c == '\0' || c == ' ' || c == '\t';
}

static int io_double(io_reader *r, const char *what, size_t want, size_t have,
		     double *out)
{
	char *end;
	double v;

	io_skip_space(r);
	if (*r->pos == '\0')
		return io_fail(r, SURF_E_PARSE,
			       "expected %zu numbers, found %zu (missing %s)", want,
			       have, what);
	errno = 0;
	v = strtod(r->pos, &end);
	if (end == r->pos || !io_token_end(*end)) {
		const char *t = r->pos;
		size_t k = 0;

		while (!io_token_end(t[k]) && k < 24)
			k++;
		return io_fail(r, SURF_E_PARSE, "%s: '%.*s' is not a number",
			       what, (int)k, t);
	}
	if (errno == ERANGE && fabs(v) > 1.0)
		return io_fail(r, SURF_E_PARSE, "%s: number out of range", what);
	if (isnan(v) || isinf(v))
		return io_fail(r, SURF_E_NONFINITE, "%s: not a finite number",
			       what);
	if (fabs(v) > IO_MAX_COORD)
		return io_fail(r, SURF_E_PARSE,
			       "%s: number out of range (beyond 1e12 mm)", what);
	r->pos = end;
	*out = v;
	return 0;
}

/* An integer in [lo, hi]. */
static int io_long(io_reader *r, const char *what, size_t want, size_t have,
		   long long lo, long long hi, long long *out)
{
	char *end;
	long long v;

	io_skip_space(r);
	if (*r->pos == '\0')
		return io_fail(r, SURF_E_PARSE,
			       "expected %zu integers, found %zu (missing %s)",
			       want, have, what);
	errno = 0;
	v = strtoll(r->pos, &end, 10);
	if (end == r->pos || !io_token_end(*end)) {
		const char *t = r->pos;
		size_t k = 0;

		while (!io_token_end(t[k]) && k < 24)
			k++;
		return io_fail(r, SURF_E_PARSE, "%s: '%.*s' is not an integer",
			       what, (int)k, t);
	}
	if (errno == ERANGE || v < lo || v > hi) {
		int rc = lo == 0 ? SURF_E_INDEX : SURF_E_PARSE;

		if (errno == ERANGE)
			return io_fail(r, rc, "%s: %.*s is out of range %lld..%lld",
				       what, (int)(end - r->pos > 24 ? 24 : end - r->pos),
				       r->pos, lo, hi);
		if (lo == 0)
			return io_fail(r, rc,
				       "%s %lld out of range (%lld points: 0..%lld)",
				       what, v, hi + 1, hi);
		return io_fail(r, rc, "%s: %lld not in %lld..%lld", what, v,
			       lo, hi);
	}
	r->pos = end;
	*out = v;
	return 0;
}

static int io_trailing(io_reader *r, size_t want)
{
	if (io_at_end(r))
		return 0;
	return io_fail(r, SURF_E_PARSE,
		       "more than %zu values on the line (trailing '%.24s')", want,
		       r->pos);
}

/* Grows *buf (elements of size `size`) to hold at least n + 1. */
static int io_grow(void **buf, size_t *cap, size_t n, size_t size)
{
	size_t ncap;
	void *p;

	if (n < *cap)
		return 0;
	if (n >= IO_MAX_RECORDS)
		return -E2BIG;
	ncap = *cap ? *cap * 2 : 256;
	p = realloc(*buf, ncap * size);
	if (!p)
		return -ENOMEM;
	*buf = p;
	*cap = ncap;
	return 0;
}

static void io_init(io_reader *r, FILE *f, const char *name, char *err,
		    size_t err_len)
{
	memset(r, 0, sizeof(*r));
	r->f = f;
	r->name = name;
	r->err = err;
	r->err_len = err_len;
	if (err && err_len)
		err[0] = '\0';
}

static int io_empty(io_reader *r, const char *expect)
{
	r->lineno = 1;
	return io_fail(r, SURF_E_EMPTY, "empty file (expected %s)", expect);
}

/* A blank line is an error: the record index is the line number. */
static int io_blank(io_reader *r)
{
	return io_fail(r, SURF_E_PARSE,
		       "empty line (each line is one record, numbered from 0)");
}

int surf_points_read(FILE *f, const char *name, surf_point **pts,
		     size_t *n_pts, char *err, size_t err_len)
{
	static const char *const what[3] = { "x", "y", "z" };
	io_reader r;
	surf_point *buf = NULL;
	size_t n = 0, cap = 0;
	int rc;

	io_init(&r, f, name, err, err_len);
	while ((rc = io_next(&r)) > 0) {
		double v[3];
		int k;

		if (io_at_end(&r)) {
			rc = io_blank(&r);
			goto err_free;
		}
		for (k = 0; k < 3; k++) {
			rc = io_double(&r, what[k], 3, (size_t)k, &v[k]);
			if (rc < 0)
				goto err_free;
		}
		rc = io_trailing(&r, 3);
		if (rc < 0)
			goto err_free;
		rc = io_grow((void **)&buf, &cap, n, sizeof(*buf));
		if (rc < 0) {
			rc = io_fail(&r, rc, "too many points");
			goto err_free;
		}
		buf[n].x = v[0];
		buf[n].y = v[1];
		buf[n].z = v[2];
		n++;
	}
	if (rc < 0)
		goto err_free;
	if (n == 0) {
		rc = io_empty(&r, "one 'x y z' per line");
		goto err_free;
	}
	free(r.line);
	*pts = buf;
	*n_pts = n;
	return 0;

err_free:
	free(r.line);
	free(buf);
	return rc;
}

int surf_indices_read(FILE *f, const char *name, size_t n_pts, uint32_t **idx,
		      size_t *n_idx, char *err, size_t err_len)
{
	io_reader r;
	uint32_t *buf = NULL;
	size_t *first = NULL; /* line on which each point index appeared */
	size_t n = 0, cap = 0;
	int rc;

	io_init(&r, f, name, err, err_len);
	if (n_pts > UINT32_MAX)
		return -EINVAL;
	first = calloc(n_pts ? n_pts : 1, sizeof(*first));
	if (!first)
		return -ENOMEM;
	while ((rc = io_next(&r)) > 0) {
		long long v;

		if (io_at_end(&r)) {
			rc = io_blank(&r);
			goto err_free;
		}
		if (n_pts == 0) {
			rc = io_fail(&r, SURF_E_INDEX,
				     "index given but there are no points");
			goto err_free;
		}
		rc = io_long(&r, "index", 1, 0, 0, (long long)n_pts - 1, &v);
		if (rc < 0)
			goto err_free;
		rc = io_trailing(&r, 1);
		if (rc < 0)
			goto err_free;
		if (first[v]) {
			rc = io_fail(&r, SURF_E_PARSE,
				     "index %lld repeated (first on line %zu)",
				     v, first[v]);
			goto err_free;
		}
		first[v] = r.lineno;
		rc = io_grow((void **)&buf, &cap, n, sizeof(*buf));
		if (rc < 0) {
			rc = io_fail(&r, rc, "too many indices");
			goto err_free;
		}
		buf[n++] = (uint32_t)v;
	}
	if (rc < 0)
		goto err_free;
	if (n == 0) {
		rc = io_empty(&r, "one point index per line");
		goto err_free;
	}
	free(first);
	free(r.line);
	*idx = buf;
	*n_idx = n;
	return 0;

err_free:
	free(first);
	free(r.line);
	free(buf);
	return rc;
}

int surf_tris_read(FILE *f, const char *name, size_t n_pts, surf_tri **tris,
		   size_t *n_tris, char *err, size_t err_len)
{
	static const char *const what[3] = { "i", "j", "k" };
	io_reader r;
	surf_tri *buf = NULL;
	size_t n = 0, cap = 0;
	int rc;

	io_init(&r, f, name, err, err_len);
	if (n_pts > UINT32_MAX)
		return -EINVAL;
	while ((rc = io_next(&r)) > 0) {
		long long v[3];
		int k;

		if (io_at_end(&r)) {
			rc = io_blank(&r);
			goto err_free;
		}
		if (n_pts == 0) {
			rc = io_fail(&r, SURF_E_INDEX,
				     "triangle given but there are no points");
			goto err_free;
		}
		for (k = 0; k < 3; k++) {
			rc = io_long(&r, what[k], 3, (size_t)k, 0,
				     (long long)n_pts - 1, &v[k]);
			if (rc < 0)
				goto err_free;
		}
		rc = io_trailing(&r, 3);
		if (rc < 0)
			goto err_free;
		if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
			rc = io_fail(&r, SURF_E_PARSE,
				     "triangle %lld %lld %lld repeats a vertex",
				     v[0], v[1], v[2]);
			goto err_free;
		}
		rc = io_grow((void **)&buf, &cap, n, sizeof(*buf));
		if (rc < 0) {
			rc = io_fail(&r, rc, "too many triangles");
			goto err_free;
		}
		for (k = 0; k < 3; k++)
			buf[n].v[k] = (uint32_t)v[k];
		n++;
	}
	if (rc < 0)
		goto err_free;
	if (n == 0) {
		rc = io_empty(&r, "one 'i j k' triangle per line");
		goto err_free;
	}
	free(r.line);
	*tris = buf;
	*n_tris = n;
	return 0;

err_free:
	free(r.line);
	free(buf);
	return rc;
}

#define IO_MAX_LABEL 1000000

int surf_labels_read(FILE *f, const char *name, size_t n_pts,
		     int32_t **labels, char *err, size_t err_len)
{
	io_reader r;
	int32_t *buf;
	size_t n = 0;
	int rc;

	io_init(&r, f, name, err, err_len);
	if (n_pts == 0 || n_pts > ((size_t)1 << 30))
		return -EINVAL;
	buf = malloc(2 * n_pts * sizeof(*buf));
	if (!buf)
		return -ENOMEM;
	while ((rc = io_next(&r)) > 0) {
		long long row, col;

		if (io_at_end(&r)) {
			rc = io_blank(&r);
			goto err_free;
		}
		if (n == n_pts) {
			rc = io_fail(&r, SURF_E_PARSE,
				     "more labels than points (%zu points)",
				     n_pts);
			goto err_free;
		}
		rc = io_long(&r, "row", 2, 0, -1, IO_MAX_LABEL, &row);
		if (rc < 0)
			goto err_free;
		rc = io_long(&r, "col", 2, 1, -1, IO_MAX_LABEL, &col);
		if (rc < 0)
			goto err_free;
		rc = io_trailing(&r, 2);
		if (rc < 0)
			goto err_free;
		if ((row < 0) != (col < 0)) {
			rc = io_fail(&r, SURF_E_PARSE,
				     "row %lld col %lld: either both are -1 "
				     "(unlabelled) or neither", row, col);
			goto err_free;
		}
		buf[2 * n] = (int32_t)row;
		buf[2 * n + 1] = (int32_t)col;
		n++;
	}
	if (rc < 0)
		goto err_free;
	if (n == 0) {
		rc = io_empty(&r, "one 'row col' per point");
		goto err_free;
	}
	if (n != n_pts) {
		rc = io_fail(&r, SURF_E_PARSE,
			     "%zu labels for %zu points (one per point)", n,
			     n_pts);
		goto err_free;
	}
	free(r.line);
	*labels = buf;
	return 0;

err_free:
	free(r.line);
	free(buf);
	return rc;
}

static int io_status(FILE *f)
{
	return ferror(f) ? -EIO : 0;
}

int surf_points_write(FILE *f, const surf_point *pts, size_t n_pts)
{
	size_t i;

	for (i = 0; i < n_pts; i++) {
		if (!isfinite(pts[i].x) || !isfinite(pts[i].y) ||
		    !isfinite(pts[i].z))
			return SURF_E_NONFINITE;
		if (fprintf(f, "%.10g %.10g %.10g\n", pts[i].x, pts[i].y,
			    pts[i].z) < 0)
			return -EIO;
	}
	return io_status(f);
}

int surf_indices_write(FILE *f, const uint32_t *idx, size_t n_idx)
{
	size_t i;

	for (i = 0; i < n_idx; i++)
		if (fprintf(f, "%u\n", (unsigned)idx[i]) < 0)
			return -EIO;
	return io_status(f);
}

int surf_tris_write(FILE *f, const surf_tri *tris, size_t n_tris)
{
	size_t i;

	for (i = 0; i < n_tris; i++)
		if (fprintf(f, "%u %u %u\n", (unsigned)tris[i].v[0],
			    (unsigned)tris[i].v[1], (unsigned)tris[i].v[2]) < 0)
			return -EIO;
	return io_status(f);
}

int surf_labels_write(FILE *f, const int32_t *labels, size_t n_pts)
{
	size_t i;

	for (i = 0; i < n_pts; i++)
		if (fprintf(f, "%d %d\n", (int)labels[2 * i],
			    (int)labels[2 * i + 1]) < 0)
			return -EIO;
	return io_status(f);
}
