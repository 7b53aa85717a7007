/* station.conf: one table drives parsing, validation, defaults and printing. */
#include "station/config.h"
#include "station/store.h"

#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <libgen.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum key_type { T_INT, T_DOUBLE, T_BOOL, T_STRING, T_PATH, T_ENUM, T_IDS };

static const char *const type_names[] = {
	[T_INT] = "integer", [T_DOUBLE] = "number", [T_BOOL] = "boolean",
	[T_STRING] = "string", [T_PATH] = "path", [T_ENUM] = "choice",
	[T_IDS] = "id list",
};

static const char *const cam_backends[] = { "replay", "v4l2", "libcamera", NULL };
static const char *const proj_backends[] = { "simulated", "gpio", NULL };
static const char *const boundary_modes[] = { "auto", "labels", "grid", NULL };
static const char *const log_levels[] = { "err", "warning", "notice", "info",
					  "debug", NULL };

struct key {
	const char *section, *key;
	enum key_type type;
	size_t offset, size; /* size: strings' buffer size */
	double min, max;     /* numbers: range; strings: min length */
	const char *def;
	const char *help;
	const char *const *names; /* T_ENUM */
	int base;                 /* T_ENUM: value of names[0] */
};

#define OFF(f) offsetof(st_config, f), sizeof(((st_config *)0)->f)

/*
 * The table. The defaults run on a fresh checkout: the replay camera on a
 * committed fixture scan, the simulated projector, data under ./data.
 */
static const struct key keys[] = {
	{ "station", "name", T_STRING, OFF(station_name), 1, 0, "station",
	  "Name of this station, recorded in every visit.json", NULL, 0 },
	{ "station", "data_dir", T_PATH, OFF(data_dir), 1, 0, "data",
	  "Visits are stored under DIR/<patient>/<date-time>/ and indexed in DIR/index.sqlite",
	  NULL, 0 },
	{ "station", "calibration", T_PATH, OFF(calibration), 1, 0,
	  "data/calib-std.yml",
	  "Calibration file (OpenCV YAML, from `station calibrate`)", NULL, 0 },
	{ "station", "default_patient", T_STRING, OFF(default_patient), 1, 0,
	  "unassigned",
	  "Patient identifier of captures that name none (the foot switch never does)",
	  NULL, 0 },
	{ "station", "log_level", T_ENUM, OFF(log_level), 0, 0, "info",
	  "Messages up to this level are logged: err, warning, notice, info, debug",
	  log_levels, 3 },

	{ "camera", "backend", T_ENUM, OFF(cam_backend), 0, 0, "replay",
	  "replay (a recorded scan directory), v4l2 or libcamera", cam_backends, 0 },
	{ "camera", "device", T_STRING, OFF(cam_device), 0, 0, "/dev/video0",
	  "v4l2: the device node; libcamera: the camera id (empty = the first)",
	  NULL, 0 },
	{ "camera", "replay_dir", T_PATH, OFF(replay_dir), 0, 0,
	  "fixtures/scans/adolescent-normal",
	  "replay: scan directory with ambient.png and dots.png", NULL, 0 },
	{ "camera", "width", T_INT, OFF(cam_width), 0, 16384, "0",
	  "Frame width in pixels (0 = the device's default)", NULL, 0 },
	{ "camera", "height", T_INT, OFF(cam_height), 0, 16384, "0",
	  "Frame height in pixels (0 = the device's default)", NULL, 0 },
	{ "camera", "exposure_us", T_INT, OFF(exposure_us), 10, 1000000, "10000",
	  "Manual exposure time in microseconds (auto exposure is off)", NULL, 0 },
	{ "camera", "gain", T_DOUBLE, OFF(gain), 1, 64, "1",
	  "Analogue gain (1 = none)", NULL, 0 },
	{ "camera", "frame_timeout_ms", T_INT, OFF(frame_timeout_ms), 10, 60000,
	  "2000", "A frame that does not arrive in this time fails the capture",
	  NULL, 0 },
	{ "camera", "average", T_INT, OFF(average), 1, 16, "1",
	  "Frames averaged into each of the ambient and the dot image", NULL, 0 },

	{ "projector", "backend", T_ENUM, OFF(proj_backend), 0, 0, "simulated",
	  "simulated (no hardware) or gpio (a libgpiod output line)",
	  proj_backends, 0 },
	{ "projector", "chip", T_STRING, OFF(proj_chip), 0, 0, "gpiochip0",
	  "gpio: the GPIO chip (name, label or /dev path)", NULL, 0 },
	{ "projector", "line", T_INT, OFF(proj_line), 0, 1023, "0",
	  "gpio: line offset on the chip", NULL, 0 },
	{ "projector", "active_low", T_BOOL, OFF(proj_active_low), 0, 0, "no",
	  "gpio: the projector is on when the line is low", NULL, 0 },
	{ "projector", "max_on_ms", T_INT, OFF(max_on_ms), 1, 5000, "1000",
	  "The projector is never on longer than this (ms)", NULL, 0 },
	{ "projector", "sim_state_file", T_PATH, OFF(sim_state_file), 0, 0, "",
	  "simulated: file whose first byte shows the state, 1 on / 0 off (empty = none)",
	  NULL, 0 },
	{ "projector", "settle_ms", T_INT, OFF(settle_ms), 0, 1000, "20",
	  "Time after switching for the light to settle before a frame may start (ms)",
	  NULL, 0 },

	{ "trigger", "enabled", T_BOOL, OFF(trig_enabled), 0, 0, "no",
	  "A foot switch on a GPIO input line starts a capture", NULL, 0 },
	{ "trigger", "chip", T_STRING, OFF(trig_chip), 0, 0, "gpiochip0",
	  "The GPIO chip of the trigger line", NULL, 0 },
	{ "trigger", "line", T_INT, OFF(trig_line), 0, 1023, "1",
	  "Line offset of the trigger input", NULL, 0 },
	{ "trigger", "active_low", T_BOOL, OFF(trig_active_low), 0, 0, "yes",
	  "The switch pulls the line low when pressed", NULL, 0 },
	{ "trigger", "debounce_ms", T_INT, OFF(debounce_ms), 0, 2000, "50",
	  "Edges closer than this to the last accepted one are ignored (ms)",
	  NULL, 0 },

	{ "control", "socket", T_PATH, OFF(socket_path), 1, 0, "data/stationd.sock",
	  "UNIX socket of the daemon (mode 0660)", NULL, 0 },
	{ "control", "allowed_uids", T_IDS, OFF(allowed_uids), 0, 0, "",
	  "User ids allowed on the socket (comma separated); with allowed_gids also empty only the daemon's own user",
	  NULL, 0 },
	{ "control", "allowed_gids", T_IDS, OFF(allowed_gids), 0, 0, "",
	  "Group ids whose members (primary group) are allowed on the socket",
	  NULL, 0 },

	{ "pipeline", "boundary", T_ENUM, OFF(boundary_mode), 0, 0, "auto",
	  "auto (from projector labels when there are labels, else grid), labels, or grid (thesis 3.5.3)",
	  boundary_modes, 0 },
	{ "pipeline", "ply_binary", T_BOOL, OFF(ply_binary), 0, 0, "yes",
	  "Write A.ply binary little-endian (no = ASCII)", NULL, 0 },
	{ "pipeline", "capture_name", T_STRING, OFF(capture_name), 1, 0, "A",
	  "Base name of the model files in a visit (A, A.boundary, ...)", NULL, 0 },
	{ "pipeline", "min_points", T_INT, OFF(min_points), 3, 1000000, "100",
	  "A capture with fewer reconstructed points fails", NULL, 0 },
};

#define N_KEYS (sizeof(keys) / sizeof(keys[0]))

_Static_assert(N_KEYS <= sizeof(((st_config *)0)->line) / sizeof(int),
	       "st_config.line too small");

struct parse {
	st_config *cfg;
	const char *name; /* the file, for messages */
	st_config_report_fn report;
	void *ctx;
	size_t n_errors;
	int lineno;
	/* line reader state */
	FILE *f;
	const char *text;
	int handled;   /* the handler saw the current line */
	int content;   /* the current line needs the handler (key = value) */
};

static void report(struct parse *p, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

static void report(struct parse *p, int line, const char *fmt, ...)
{
	char msg[512];
	int n = 0;
	va_list ap;

	if (line > 0)
		n = snprintf(msg, sizeof(msg), "%s:%d: ", p->name, line);
	else
		n = snprintf(msg, sizeof(msg), "%s: ", p->name);
	va_start(ap, fmt);
	vsnprintf(msg + n, sizeof(msg) - (size_t)n, fmt, ap);
	va_end(ap);
	p->n_errors++;
	if (p->report)
		p->report(p->ctx, msg);
	else
		fprintf(stderr, "%s\n", msg);
}

static int parse_long(const char *s, long *out)
{
	char *end;

	errno = 0;
	if (!*s)
		return -EINVAL;
	*out = strtol(s, &end, 0);
	if (errno || *end)
		return -EINVAL;
	return 0;
}

/* Sets one key from text; writes the reason into why on failure. */
static int key_set(const struct key *k, st_config *cfg, const char *v,
		   char *why, size_t why_len)
{
	char *dst = (char *)cfg + k->offset;
	long l;
	double d;
	char *end;
	size_t i, len;

	switch (k->type) {
	case T_INT:
		if (parse_long(v, &l) < 0) {
			snprintf(why, why_len, "'%s' is not an integer", v);
			return -EINVAL;
		}
		if (l < (long)k->min || l > (long)k->max) {
			snprintf(why, why_len, "%ld not in %ld..%ld", l,
				 (long)k->min, (long)k->max);
			return -ERANGE;
		}
		*(int *)dst = (int)l;
		return 0;
	case T_DOUBLE:
		errno = 0;
		d = strtod(v, &end);
		if (!*v || *end || errno || !isfinite(d)) {
			snprintf(why, why_len, "'%s' is not a number", v);
			return -EINVAL;
		}
		if (d < k->min || d > k->max) {
			snprintf(why, why_len, "%g not in %g..%g", d, k->min,
				 k->max);
			return -ERANGE;
		}
		*(double *)dst = d;
		return 0;
	case T_BOOL:
		if (!strcasecmp(v, "yes") || !strcasecmp(v, "true") ||
		    !strcasecmp(v, "on") || !strcmp(v, "1")) {
			*(int *)dst = 1;
			return 0;
		}
		if (!strcasecmp(v, "no") || !strcasecmp(v, "false") ||
		    !strcasecmp(v, "off") || !strcmp(v, "0")) {
			*(int *)dst = 0;
			return 0;
		}
		snprintf(why, why_len, "'%s' is not yes or no", v);
		return -EINVAL;
	case T_STRING:
	case T_PATH:
		len = strlen(v);
		if (len >= k->size) {
			snprintf(why, why_len, "longer than %zu characters",
				 k->size - 1);
			return -ENAMETOOLONG;
		}
		if (len < (size_t)k->min) {
			snprintf(why, why_len, "must not be empty");
			return -EINVAL;
		}
		for (i = 0; i < len; i++)
			if (iscntrl((unsigned char)v[i])) {
				snprintf(why, why_len,
					 "control character at position %zu",
					 i + 1);
				return -EINVAL;
			}
		memcpy(dst, v, len + 1);
		return 0;
	case T_ENUM:
		for (i = 0; k->names[i]; i++)
			if (!strcmp(v, k->names[i])) {
				*(int *)dst = k->base + (int)i;
				return 0;
			}
		len = (size_t)snprintf(why, why_len, "'%s' is not one of", v);
		for (i = 0; k->names[i] && len < why_len; i++)
			len += (size_t)snprintf(why + len, why_len - len, "%s %s",
						i ? "," : "", k->names[i]);
		return -EINVAL;
	case T_IDS: {
		st_idlist ids = { 0 };
		const char *s = v;

		while (*s) {
			char tok[32];
			size_t n = 0;

			while (*s == ' ' || *s == ',')
				s++;
			if (!*s)
				break;
			while (*s && *s != ',' && *s != ' ' && n + 1 < sizeof(tok))
				tok[n++] = *s++;
			tok[n] = 0;
			if (parse_long(tok, &l) < 0 || l < 0 || l > 0x7fffffffL) {
				snprintf(why, why_len, "'%s' is not a numeric id",
					 tok);
				return -EINVAL;
			}
			if (ids.n == ST_CONFIG_MAX_IDS) {
				snprintf(why, why_len, "more than %d ids",
					 ST_CONFIG_MAX_IDS);
				return -E2BIG;
			}
			ids.id[ids.n++] = (unsigned long)l;
		}
		*(st_idlist *)dst = ids;
		return 0;
	}
	}
	return -EINVAL;
}

static void key_format(const struct key *k, const st_config *cfg, char *out,
		       size_t len)
{
	const char *src = (const char *)cfg + k->offset;
	size_t i, n;

	switch (k->type) {
	case T_INT:
		snprintf(out, len, "%d", *(const int *)src);
		break;
	case T_DOUBLE:
		snprintf(out, len, "%.17g", *(const double *)src);
		break;
	case T_BOOL:
		snprintf(out, len, "%s", *(const int *)src ? "yes" : "no");
		break;
	case T_STRING:
	case T_PATH:
		snprintf(out, len, "%s", src);
		break;
	case T_ENUM:
		snprintf(out, len, "%s", k->names[*(const int *)src - k->base]);
		break;
	case T_IDS: {
		const st_idlist *ids = (const st_idlist *)src;

		out[0] = 0;
		for (i = 0, n = 0; i < ids->n && n < len; i++)
			n += (size_t)snprintf(out + n, len - n, "%s%lu",
					      i ? ", " : "", ids->id[i]);
		break;
	}
	}
}

void st_config_defaults(st_config *cfg)
{
	char why[256];
	size_t i;
	int rc;

	memset(cfg, 0, sizeof(*cfg));
	strcpy(cfg->base_dir, ".");
	strcpy(cfg->source, "(defaults)");
	for (i = 0; i < N_KEYS; i++) {
		rc = key_set(&keys[i], cfg, keys[i].def, why, sizeof(why));
		/* A bad default is a bug in the table (a test checks). */
		assert(rc == 0);
		(void)rc;
	}
}

static int handler(void *user, const char *section, const char *name,
		   const char *value)
{
	struct parse *p = user;
	char why[256];
	size_t i;

	p->handled = 1;
	for (i = 0; i < N_KEYS; i++)
		if (!strcmp(section, keys[i].section) &&
		    !strcmp(name, keys[i].key))
			break;
	if (i == N_KEYS) {
		if (!*section)
			report(p, p->lineno, "%s: key outside any [section]",
			       name);
		else
			report(p, p->lineno, "%s.%s: unknown key", section,
			       name);
		return 1;
	}
	if (p->cfg->line[i]) {
		report(p, p->lineno, "%s.%s: set twice (first on line %d)",
		       section, name, p->cfg->line[i]);
		return 1;
	}
	p->cfg->line[i] = p->lineno;
	if (key_set(&keys[i], p->cfg, value, why, sizeof(why)) < 0)
		report(p, p->lineno, "%s.%s: %s", section, name, why);
	return 1;
}

/* Classifies the line just read: does it need a handler call? */
static void line_begin(struct parse *p, char *buf, int num)
{
	const char *s = buf;
	size_t len = strlen(buf);

	/* The previous line needed the handler and did not get it. */
	if (p->content && !p->handled)
		report(p, p->lineno, "syntax error: expected 'key = value'");
	p->lineno++;
	p->handled = 0;
	p->content = 0;
	if (len + 1 >= (size_t)num && buf[len - 1] != '\n') {
		report(p, p->lineno, "line longer than %d characters", num - 2);
		return;
	}
	while (*s == ' ' || *s == '\t')
		s++;
	if (!*s || *s == '\n' || *s == '\r' || *s == ';' || *s == '#')
		return;
	if (*s == '[') {
		if (!strchr(s, ']'))
			report(p, p->lineno, "syntax error: section without ']'");
		return;
	}
	p->content = 1;
}

/* Drops the rest of an overlong line so that line numbers stay right. */
static void skip_rest_file(struct parse *p)
{
	int c;

	while ((c = fgetc(p->f)) != EOF && c != '\n')
		;
}

static char *reader_file(char *str, int num, void *stream)
{
	struct parse *p = stream;
	size_t len;

	if (!fgets(str, num, p->f)) {
		line_begin(p, (char[]){ "\n" }, 2); /* flush the last line */
		return NULL;
	}
	line_begin(p, str, num);
	len = strlen(str);
	if (len + 1 >= (size_t)num && str[len - 1] != '\n') {
		skip_rest_file(p);
		str[0] = 0; /* ignore the line: already reported */
		str[1] = 0;
	}
	return str;
}

static char *reader_text(char *str, int num, void *stream)
{
	struct parse *p = stream;
	const char *nl;
	size_t len, take;

	if (!*p->text) {
		line_begin(p, (char[]){ "\n" }, 2);
		return NULL;
	}
	nl = strchr(p->text, '\n');
	len = nl ? (size_t)(nl - p->text) + 1 : strlen(p->text);
	take = len < (size_t)num - 1 ? len : (size_t)num - 1;
	memcpy(str, p->text, take);
	str[take] = 0;
	line_begin(p, str, num);
	if (take < len && str[take - 1] != '\n')
		str[0] = 0;
	p->text += len;
	return str;
}

static size_t key_index(size_t offset)
{
	size_t i;

	for (i = 0; i < N_KEYS; i++)
		if (keys[i].offset == offset)
			return i;
	return 0;
}

static int line_of(const st_config *c, size_t offset)
{
	return c->line[key_index(offset)];
}

#define LINE(f) line_of(c, offsetof(st_config, f))

/* Cross-key rules that no single range expresses. */
static void validate(struct parse *p)
{
	st_config *c = p->cfg;
	char why[160];

	if (c->trig_enabled && c->proj_backend == ST_PROJ_GPIO &&
	    !strcmp(c->trig_chip, c->proj_chip) && c->trig_line == c->proj_line)
		report(p, LINE(trig_line),
		       "trigger.line: line %d of %s is the projector's line",
		       c->trig_line, c->trig_chip);
	if (c->proj_backend == ST_PROJ_GPIO && !c->proj_chip[0])
		report(p, LINE(proj_chip),
		       "projector.chip: must be set for backend gpio");
	if (c->trig_enabled && !c->trig_chip[0])
		report(p, LINE(trig_chip),
		       "trigger.chip: must be set when trigger.enabled");
	if (c->cam_backend == ST_CAM_REPLAY && !c->replay_dir[0])
		report(p, LINE(replay_dir),
		       "camera.replay_dir: must be set for backend replay");
	if (st_patient_check(c->default_patient, why, sizeof(why)) < 0)
		report(p, LINE(default_patient), "station.default_patient: %s",
		       why);
	if (c->cam_backend == ST_CAM_V4L2 && !c->cam_device[0])
		report(p, LINE(cam_device),
		       "camera.device: must be set for backend v4l2");
}

static int load(struct parse *p, int (*run)(struct parse *), size_t *n_errors)
{
	int rc;

	rc = run(p);
	if (rc == -2) {
		if (n_errors)
			*n_errors = p->n_errors;
		return -ENOMEM;
	}
	if (rc > 0 && p->n_errors == 0)
		report(p, rc, "syntax error");
	validate(p);
	if (n_errors)
		*n_errors = p->n_errors;
	return p->n_errors ? -EINVAL : 0;
}

static int run_file(struct parse *p)
{
	return ini_parse_stream(reader_file, p, handler, p);
}

static int run_text(struct parse *p)
{
	return ini_parse_stream(reader_text, p, handler, p);
}

static int set_base(st_config *cfg, const char *name, const char *base_dir)
{
	char tmp[ST_CONFIG_PATH_MAX];

	if (strlen(name) >= sizeof(cfg->source))
		return -ENAMETOOLONG;
	strcpy(cfg->source, name);
	if (base_dir) {
		if (strlen(base_dir) >= sizeof(cfg->base_dir))
			return -ENAMETOOLONG;
		strcpy(cfg->base_dir, base_dir);
		return 0;
	}
	strcpy(tmp, name);
	strcpy(cfg->base_dir, dirname(tmp));
	return 0;
}

int st_config_load(const char *path, st_config *cfg, st_config_report_fn rep,
		   void *ctx, size_t *n_errors)
{
	struct parse p = { .cfg = cfg, .name = path, .report = rep, .ctx = ctx };
	int rc;

	if (n_errors)
		*n_errors = 0;
	st_config_defaults(cfg);
	if (set_base(cfg, path, NULL) < 0) {
		report(&p, 0, "path too long");
		if (n_errors)
			*n_errors = 1;
		return -ENAMETOOLONG;
	}
	p.f = fopen(path, "r");
	if (!p.f) {
		rc = -errno;
		report(&p, 0, "cannot open: %s", strerror(-rc));
		if (n_errors)
			*n_errors = 1;
		return rc;
	}
	rc = load(&p, run_file, n_errors);
	if (ferror(p.f) && rc == 0) {
		report(&p, 0, "read error");
		rc = -EIO;
	}
	fclose(p.f);
	return rc;
}

int st_config_load_string(const char *text, const char *name,
			  const char *base_dir, st_config *cfg,
			  st_config_report_fn rep, void *ctx, size_t *n_errors)
{
	struct parse p = { .cfg = cfg, .name = name, .report = rep, .ctx = ctx,
			   .text = text };

	if (n_errors)
		*n_errors = 0;
	st_config_defaults(cfg);
	if (set_base(cfg, name, base_dir ? base_dir : ".") < 0)
		return -ENAMETOOLONG;
	return load(&p, run_text, n_errors);
}

int st_config_path(const st_config *cfg, const char *path, char *out,
		   size_t out_len)
{
	int n;

	if (path[0] == '/' || !strcmp(cfg->base_dir, "."))
		n = snprintf(out, out_len, "%s", path);
	else
		n = snprintf(out, out_len, "%s/%s", cfg->base_dir, path);
	return n < 0 || (size_t)n >= out_len ? -ENAMETOOLONG : 0;
}

static int check_path(struct parse *p, size_t offset, int want_dir)
{
	const st_config *cfg = p->cfg;
	const struct key *k = &keys[key_index(offset)];
	const char *v = (const char *)cfg + offset;
	char path[ST_CONFIG_PATH_MAX];
	struct stat st;

	if (st_config_path(cfg, v, path, sizeof(path)) < 0) {
		report(p, cfg->line[k - keys], "%s.%s: path too long",
		       k->section, k->key);
		return -ENAMETOOLONG;
	}
	if (stat(path, &st) != 0 || access(path, R_OK) != 0) {
		int e = errno;

		report(p, cfg->line[k - keys], "%s.%s: %s: %s%s", k->section,
		       k->key, path, strerror(e),
		       offset == offsetof(st_config, calibration) && e == ENOENT ?
			       " (make it with `station calibrate station CAPTURE_DIR -o FILE`)" :
			       "");
		return -e;
	}
	if (want_dir && !S_ISDIR(st.st_mode)) {
		report(p, cfg->line[k - keys], "%s.%s: %s: not a directory",
		       k->section, k->key, path);
		return -ENOTDIR;
	}
	if (!want_dir && S_ISDIR(st.st_mode)) {
		report(p, cfg->line[k - keys], "%s.%s: %s: is a directory",
		       k->section, k->key, path);
		return -EISDIR;
	}
	return 0;
}

int st_config_check_files(const st_config *cfg, st_config_report_fn rep,
			  void *ctx, size_t *n_errors)
{
	struct parse p = { .cfg = (st_config *)cfg, .name = cfg->source,
			   .report = rep, .ctx = ctx };
	int rc = 0, r;

	r = check_path(&p, offsetof(st_config, calibration), 0);
	if (r < 0)
		rc = r;
	if (cfg->cam_backend == ST_CAM_REPLAY) {
		r = check_path(&p, offsetof(st_config, replay_dir), 1);
		if (r < 0 && !rc)
			rc = r;
	}
	if (n_errors)
		*n_errors = p.n_errors;
	return rc;
}

int st_config_print(const st_config *cfg, FILE *f)
{
	const char *section = NULL;
	char val[ST_CONFIG_PATH_MAX + 64];
	size_t i;

	fprintf(f, "; effective configuration (from %s)\n", cfg->source);
	for (i = 0; i < N_KEYS; i++) {
		if (!section || strcmp(section, keys[i].section)) {
			section = keys[i].section;
			fprintf(f, "\n[%s]\n", section);
		}
		key_format(&keys[i], cfg, val, sizeof(val));
		fprintf(f, "; %s\n%s = %s\n", keys[i].help, keys[i].key, val);
	}
	return ferror(f) ? -EIO : 0;
}

void st_config_hash(const st_config *cfg, char out[17])
{
	uint64_t h = 0xcbf29ce484222325ULL;
	char val[ST_CONFIG_PATH_MAX + 64];
	size_t i;
	const unsigned char *s;

	for (i = 0; i < N_KEYS; i++) {
		key_format(&keys[i], cfg, val, sizeof(val));
		for (s = (const unsigned char *)keys[i].section; *s; s++)
			h = (h ^ *s) * 0x100000001b3ULL;
		h = (h ^ '.') * 0x100000001b3ULL;
		for (s = (const unsigned char *)keys[i].key; *s; s++)
			h = (h ^ *s) * 0x100000001b3ULL;
		h = (h ^ '=') * 0x100000001b3ULL;
		for (s = (const unsigned char *)val; *s; s++)
			h = (h ^ *s) * 0x100000001b3ULL;
		h = (h ^ '\n') * 0x100000001b3ULL;
	}
	snprintf(out, 17, "%016llx", (unsigned long long)h);
}

size_t st_config_key_count(void)
{
	return N_KEYS;
}

int st_config_key_info(size_t i, st_config_keyinfo *out)
{
	if (i >= N_KEYS)
		return -ENOENT;
	out->section = keys[i].section;
	out->key = keys[i].key;
	out->type = type_names[keys[i].type];
	out->def = keys[i].def;
	out->help = keys[i].help;
	out->min = keys[i].min;
	out->max = keys[i].max;
	out->names = keys[i].names;
	return 0;
}

static int in_list(const st_idlist *l, unsigned long id)
{
	size_t i;

	for (i = 0; i < l->n; i++)
		if (l->id[i] == id)
			return 1;
	return 0;
}

int st_config_peer_allowed(const st_config *cfg, uid_t self, uid_t uid,
			   gid_t gid)
{
	if (!cfg->allowed_uids.n && !cfg->allowed_gids.n)
		return uid == self;
	return in_list(&cfg->allowed_uids, uid) ||
	       in_list(&cfg->allowed_gids, gid);
}

int st_config_load_cli(const char *path, st_config *cfg, int *found)
{
	const char *env = getenv("STATION_CONF");
	size_t n_err = 0;
	int rc;

	*found = 0;
	if (!path && env && *env)
		path = env;
	if (!path) {
		if (access("station.conf", F_OK) != 0) {
			st_config_defaults(cfg);
			return 0;
		}
		path = "station.conf";
	}
	rc = st_config_load(path, cfg, NULL, NULL, &n_err);
	if (rc == -EINVAL)
		fprintf(stderr, "%s: %zu error(s) in the configuration\n", path,
			n_err);
	if (rc == 0)
		*found = 1;
	return rc;
}
