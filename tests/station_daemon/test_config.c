/* station.config.*: the table-driven config parser. */
#include "harness.h"
#include "station/config.h"

#include <errno.h>
#include <limits.h>
#include <sys/types.h>
#include <unistd.h>

static int load(const char *text, st_config *cfg, t_msgs *m, size_t *n_err)
{
	memset(m, 0, sizeof(*m));
	return st_config_load_string(text, "bad.conf", ".", cfg, t_msgs_add, m,
				     n_err);
}

int t_config_defaults(int argc, char **argv)
{
	st_config cfg, def;
	t_msgs m;
	size_t n_err = 99;

	(void)argc;
	(void)argv;
	CHECK(load("", &cfg, &m, &n_err) == 0);
	CHECK(n_err == 0);
	st_config_defaults(&def);
	CHECK(cfg.max_on_ms == 1000);
	CHECK(cfg.cam_backend == ST_CAM_REPLAY);
	CHECK(cfg.proj_backend == ST_PROJ_SIMULATED);
	CHECK(cfg.log_level == 6);
	CHECK_STR(cfg.data_dir, "data");
	CHECK(cfg.data_dir[0] != '/' && cfg.calibration[0] != '/' &&
	      cfg.replay_dir[0] != '/' && cfg.socket_path[0] != '/');
	CHECK(cfg.allowed_uids.n == 0 && cfg.allowed_gids.n == 0);
	/* Only comments and a section: still the defaults. */
	CHECK(load("; comment\n# another\n\n[camera]\n", &cfg, &m, &n_err) == 0);
	CHECK(n_err == 0);
	return 0;
}

/* A value of the key's type that must be refused, and the reason. */
static int bad_value(const st_config_keyinfo *k, int variant, char *val,
		     size_t vlen, char *why, size_t wlen)
{
	size_t i, n;

	if (!strcmp(k->type, "integer")) {
		if (variant == 0) {
			snprintf(val, vlen, "%ld", (long)k->max + 1);
			snprintf(why, wlen, "%ld not in %ld..%ld",
				 (long)k->max + 1, (long)k->min, (long)k->max);
		} else if (variant == 1) {
			snprintf(val, vlen, "%ld", (long)k->min - 1);
			snprintf(why, wlen, "%ld not in %ld..%ld",
				 (long)k->min - 1, (long)k->min, (long)k->max);
		} else if (variant == 2) {
			snprintf(val, vlen, "12x");
			snprintf(why, wlen, "'12x' is not an integer");
		} else
			return 0;
		return 1;
	}
	if (!strcmp(k->type, "number")) {
		if (variant == 0) {
			snprintf(val, vlen, "%g", k->max * 2);
			snprintf(why, wlen, "%g not in %g..%g", k->max * 2,
				 k->min, k->max);
		} else if (variant == 1) {
			snprintf(val, vlen, "nan");
			snprintf(why, wlen, "'nan' is not a number");
		} else
			return 0;
		return 1;
	}
	if (!strcmp(k->type, "boolean")) {
		if (variant)
			return 0;
		snprintf(val, vlen, "maybe");
		snprintf(why, wlen, "'maybe' is not yes or no");
		return 1;
	}
	if (!strcmp(k->type, "string") || !strcmp(k->type, "path")) {
		if (variant == 0) {
			snprintf(val, vlen, "a\x01" "b");
			snprintf(why, wlen, "control character at position 2");
			return 1;
		}
		if (variant == 1 && k->min >= 1) {
			val[0] = 0;
			snprintf(why, wlen, "must not be empty");
			return 1;
		}
		return 0;
	}
	if (!strcmp(k->type, "choice")) {
		if (variant)
			return 0;
		snprintf(val, vlen, "bogus");
		n = (size_t)snprintf(why, wlen, "'bogus' is not one of");
		for (i = 0; k->names[i]; i++)
			n += (size_t)snprintf(why + n, wlen - n, "%s %s",
					      i ? "," : "", k->names[i]);
		return 1;
	}
	if (!strcmp(k->type, "id list")) {
		if (variant == 0) {
			snprintf(val, vlen, "0, root");
			snprintf(why, wlen, "'root' is not a numeric id");
			return 1;
		}
		return 0;
	}
	fprintf(stderr, "unknown type %s\n", k->type);
	t_failures++;
	return 0;
}

int t_config_bad_values(int argc, char **argv)
{
	st_config_keyinfo k;
	st_config cfg;
	t_msgs m;
	size_t i, n_err, n_cases = 0;
	int v;

	(void)argc;
	(void)argv;
	for (i = 0; st_config_key_info(i, &k) == 0; i++) {
		for (v = 0; v < 4; v++) {
			char val[64], why[256], text[256], want[512];

			if (!bad_value(&k, v, val, sizeof(val), why, sizeof(why)))
				continue;
			snprintf(text, sizeof(text), "; line 1\n[%s]\n%s = %s\n",
				 k.section, k.key, val);
			snprintf(want, sizeof(want), "bad.conf:3: %s.%s: %s",
				 k.section, k.key, why);
			CHECK(load(text, &cfg, &m, &n_err) == -EINVAL);
			if (n_err != 1 || !t_msgs_has(&m, want)) {
				fprintf(stderr, "%s.%s = '%s': want '%s'\n",
					k.section, k.key, val, want);
				t_msgs_dump(&m);
				t_failures++;
			}
			n_cases++;
		}
	}
	CHECK(i == st_config_key_count());
	CHECK(n_cases >= i); /* every key has at least one bad value */
	fprintf(stderr, "%zu bad values over %zu keys\n", n_cases, i);
	return 0;
}

int t_config_all_errors_counted(int argc, char **argv)
{
	const char *text =
		"[projector]\n"
		"max_on_ms = 0\n"         /* 2 */
		"settle_ms = -1\n"        /* 3 */
		"backend = laser\n"       /* 4 */
		"[camera]\n"
		"gain = 100\n"            /* 6 */
		"colour = red\n"          /* 7 */
		"[nosuch]\n"
		"x = 1\n";                /* 9 */
	st_config cfg;
	t_msgs m;
	size_t n_err = 0;

	(void)argc;
	(void)argv;
	CHECK(load(text, &cfg, &m, &n_err) == -EINVAL);
	CHECK(n_err == 6);
	CHECK(m.n == 6);
	CHECK(t_msgs_has(&m, "bad.conf:2: projector.max_on_ms: 0 not in 1..5000"));
	CHECK(t_msgs_has(&m, "bad.conf:3: projector.settle_ms: -1 not in 0..1000"));
	CHECK(t_msgs_has(&m, "bad.conf:4: projector.backend: 'laser' is not one of simulated, gpio"));
	CHECK(t_msgs_has(&m, "bad.conf:6: camera.gain: 100 not in 1..64"));
	CHECK(t_msgs_has(&m, "bad.conf:7: camera.colour: unknown key"));
	CHECK(t_msgs_has(&m, "bad.conf:9: nosuch.x: unknown key"));
	if (t_failures)
		t_msgs_dump(&m);
	return 0;
}

int t_config_unknown_key(int argc, char **argv)
{
	st_config cfg;
	t_msgs m;
	size_t n_err;

	(void)argc;
	(void)argv;
	CHECK(load("[camera]\nbackend = v4l2\nexposure = 10\n", &cfg, &m,
		   &n_err) == -EINVAL);
	CHECK(n_err == 1);
	CHECK(t_msgs_has(&m, "bad.conf:3: camera.exposure: unknown key"));
	CHECK(load("backend = v4l2\n", &cfg, &m, &n_err) == -EINVAL);
	CHECK(t_msgs_has(&m, "bad.conf:1: backend: key outside any [section]"));
	/* A key of another section is unknown in this one. */
	CHECK(load("[camera]\nmax_on_ms = 10\n", &cfg, &m, &n_err) == -EINVAL);
	CHECK(t_msgs_has(&m, "bad.conf:2: camera.max_on_ms: unknown key"));
	if (t_failures)
		t_msgs_dump(&m);
	return 0;
}

int t_config_syntax(int argc, char **argv)
{
	st_config cfg;
	t_msgs m;
	size_t n_err;
	char longline[400];

	(void)argc;
	(void)argv;
	CHECK(load("[camera\nbackend = replay\n", &cfg, &m, &n_err) == -EINVAL);
	CHECK(t_msgs_has(&m, "bad.conf:1: syntax error: section without ']'"));
	CHECK(load("[camera]\njust some words\nwidth = 5\nmore words\n", &cfg,
		   &m, &n_err) == -EINVAL);
	CHECK(n_err == 2);
	CHECK(t_msgs_has(&m, "bad.conf:2: syntax error: expected 'key = value'"));
	CHECK(t_msgs_has(&m, "bad.conf:4: syntax error: expected 'key = value'"));
	CHECK(cfg.cam_width == 5);
	CHECK(load("[camera]\nwidth = 5\nwidth = 6\n", &cfg, &m, &n_err) ==
	      -EINVAL);
	CHECK(t_msgs_has(&m, "bad.conf:3: camera.width: set twice (first on line 2)"));
	/* An overlong line is reported and the numbering stays right. */
	memset(longline, 'x', sizeof(longline));
	memcpy(longline, "[camera]\nname = ", 16);
	snprintf(longline + 380, 20, "\nbad = 1\n");
	CHECK(load(longline, &cfg, &m, &n_err) == -EINVAL);
	CHECK(n_err == 2);
	CHECK(t_msgs_has(&m, "bad.conf:2: line longer than 198 characters"));
	CHECK(t_msgs_has(&m, "bad.conf:3: camera.bad: unknown key"));
	/* Cross-key rules. */
	CHECK(load("[projector]\nbackend = gpio\nline = 3\n[trigger]\nenabled = yes\nline = 3\n",
		   &cfg, &m, &n_err) == -EINVAL);
	CHECK(t_msgs_has(&m, "bad.conf:6: trigger.line: line 3 of gpiochip0 is the projector's line"));
	CHECK(load("[station]\ndefault_patient = ../../etc\n", &cfg, &m, &n_err) == -EINVAL);
	CHECK(n_err == 1);
	if (t_failures)
		t_msgs_dump(&m);
	return 0;
}

int t_config_print_roundtrip(int argc, char **argv)
{
	const char *text =
		"[station]\nname = bay 2\nlog_level = debug\n"
		"[camera]\nbackend = v4l2\ngain = 2.5\nwidth = 1920\n"
		"[projector]\nactive_low = yes\nmax_on_ms = 250\n"
		"[control]\nallowed_uids = 0, 1000,1001\nallowed_gids = 27\n";
	st_config a, b, d;
	char ha[17], hb[17], hd[17];
	char *buf = NULL;
	size_t len = 0, n_err;
	FILE *f;
	t_msgs m;

	(void)argc;
	(void)argv;
	CHECK(load(text, &a, &m, &n_err) == 0);
	CHECK(a.allowed_uids.n == 3 && a.allowed_uids.id[2] == 1001);
	CHECK(a.gain == 2.5 && a.proj_active_low == 1 && a.log_level == 7);
	f = open_memstream(&buf, &len);
	CHECK(st_config_print(&a, f) == 0);
	fclose(f);
	CHECK(load(buf, &b, &m, &n_err) == 0);
	if (n_err)
		t_msgs_dump(&m);
	st_config_hash(&a, ha);
	st_config_hash(&b, hb);
	CHECK_STR(ha, hb);
	CHECK(b.allowed_uids.n == 3 && b.allowed_gids.id[0] == 27);
	CHECK_STR(b.station_name, "bay 2");
	st_config_defaults(&d);
	st_config_hash(&d, hd);
	CHECK(strcmp(ha, hd) != 0);
	CHECK(strstr(buf, "max_on_ms = 250\n") != NULL);
	free(buf);
	return 0;
}

/* The committed station.conf: valid, and every key documented in it. */
int t_config_repo_file(int argc, char **argv)
{
	st_config_keyinfo k;
	st_config cfg;
	t_msgs m = { 0 };
	size_t i, n_err;
	char line[512], prev[512] = "", section[64] = "";
	char seen[64] = { 0 };
	FILE *f;

	if (argc < 2)
		return 2;
	CHECK(st_config_load(argv[1], &cfg, t_msgs_add, &m, &n_err) == 0);
	CHECK(n_err == 0);
	t_msgs_dump(&m);
	f = fopen(argv[1], "r");
	CHECK(f != NULL);
	if (!f)
		return 1;
	while (fgets(line, sizeof(line), f)) {
		char key[64];

		if (sscanf(line, "[%63[^]]]", section) == 1)
			continue;
		if (sscanf(line, "%63[a-z_] =", key) == 1) {
			for (i = 0; st_config_key_info(i, &k) == 0; i++)
				if (!strcmp(k.section, section) &&
				    !strcmp(k.key, key)) {
					seen[i] = 1;
					if (prev[0] != ';' && prev[0] != '#') {
						fprintf(stderr,
							"%s.%s: no comment above\n",
							section, key);
						t_failures++;
					}
				}
		}
		strcpy(prev, line);
	}
	fclose(f);
	for (i = 0; st_config_key_info(i, &k) == 0; i++)
		if (!seen[i]) {
			fprintf(stderr, "%s.%s: not in %s\n", k.section, k.key,
				argv[1]);
			t_failures++;
		}
	return 0;
}

int t_config_relative_paths(int argc, char **argv)
{
	st_config cfg;
	t_msgs m;
	size_t n_err;
	char p[ST_CONFIG_PATH_MAX];

	(void)argc;
	(void)argv;
	memset(&m, 0, sizeof(m));
	CHECK(st_config_load_string("[station]\ncalibration = /abs/c.yml\n",
				    "x/y/station.conf", "x/y", &cfg, t_msgs_add,
				    &m, &n_err) == 0);
	CHECK(st_config_path(&cfg, cfg.data_dir, p, sizeof(p)) == 0);
	CHECK_STR(p, "x/y/data");
	CHECK(st_config_path(&cfg, cfg.calibration, p, sizeof(p)) == 0);
	CHECK_STR(p, "/abs/c.yml");
	/* check_files names the key and its line. */
	CHECK(st_config_check_files(&cfg, t_msgs_add, &m, &n_err) < 0);
	CHECK(n_err == 2);
	CHECK(t_msgs_has(&m, "x/y/station.conf:2: station.calibration: /abs/c.yml: No such file or directory (make it with `station calibrate station CAPTURE_DIR -o FILE`)"));
	if (t_failures)
		t_msgs_dump(&m);
	/* st_config_load with a file that does not exist. */
	memset(&m, 0, sizeof(m));
	CHECK(st_config_load("no/such/station.conf", &cfg, t_msgs_add, &m,
			     &n_err) == -ENOENT);
	CHECK(t_msgs_has(&m, "no/such/station.conf: cannot open: No such file or directory"));
	return 0;
}

int t_config_peer_allowed(int argc, char **argv)
{
	st_config cfg;
	t_msgs m;
	size_t n_err;

	(void)argc;
	(void)argv;
	CHECK(load("", &cfg, &m, &n_err) == 0);
	/* Empty lists: only the daemon's own user; root is not special. */
	CHECK(st_config_peer_allowed(&cfg, 1000, 1000, 1000) == 1);
	CHECK(st_config_peer_allowed(&cfg, 1000, 0, 0) == 0);
	CHECK(st_config_peer_allowed(&cfg, 1000, 1001, 1000) == 0);
	CHECK(load("[control]\nallowed_uids = 5, 7\nallowed_gids = 20\n", &cfg,
		   &m, &n_err) == 0);
	CHECK(st_config_peer_allowed(&cfg, 1000, 5, 99) == 1);
	CHECK(st_config_peer_allowed(&cfg, 1000, 7, 99) == 1);
	CHECK(st_config_peer_allowed(&cfg, 1000, 8, 20) == 1);
	CHECK(st_config_peer_allowed(&cfg, 1000, 8, 21) == 0);
	CHECK(st_config_peer_allowed(&cfg, 1000, 1000, 1000) == 0);
	CHECK(st_config_peer_allowed(&cfg, 0, 0, 0) == 0);
	return 0;
}
