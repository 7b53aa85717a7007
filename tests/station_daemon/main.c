/* Test driver of the station daemon suite: `test_station_daemon CASE ARGS`. */
#define _GNU_SOURCE
#include "harness.h"

#include <ftw.h>
#include <stdlib.h>
#include <unistd.h>

int t_failures;

void t_msgs_add(void *ctx, const char *msg)
{
	t_msgs *m = ctx;

	if (m->n < sizeof(m->msg) / sizeof(m->msg[0]))
		snprintf(m->msg[m->n++], sizeof(m->msg[0]), "%s", msg);
}

int t_msgs_has(const t_msgs *m, const char *msg)
{
	size_t i;

	for (i = 0; i < m->n; i++)
		if (!strcmp(m->msg[i], msg))
			return 1;
	return 0;
}

void t_msgs_dump(const t_msgs *m)
{
	size_t i;

	for (i = 0; i < m->n; i++)
		fprintf(stderr, "  message: %s\n", m->msg[i]);
}

void t_tmpdir(char *out, size_t len)
{
	const char *base = getenv("TMPDIR");

	snprintf(out, len, "%s/st-daemon-XXXXXX", base && *base ? base : "/tmp");
	if (!mkdtemp(out)) {
		perror("mkdtemp");
		exit(1);
	}
}

static int rm_one(const char *p, const struct stat *sb, int flag,
		  struct FTW *ftw)
{
	(void)sb;
	(void)flag;
	(void)ftw;
	return remove(p);
}

void t_rmtree(const char *path)
{
	nftw(path, rm_one, 16, FTW_DEPTH | FTW_PHYS);
}

#define CASES(X)                                                             \
	X(config_defaults)                                                   \
	X(config_bad_values)                                                 \
	X(config_all_errors_counted)                                         \
	X(config_unknown_key)                                                \
	X(config_syntax)                                                     \
	X(config_print_roundtrip)                                            \
	X(config_repo_file)                                                  \
	X(config_relative_paths)                                             \
	X(config_peer_allowed)                                               \
	X(store_patient_ids)                                                 \
	X(store_write_list)                                                  \
	X(store_fault_no_half_visit)                                         \
	X(store_leftover_removed)                                            \
	X(store_reindex)                                                      \
	X(daemon_check_config)                                               \
	X(daemon_notify_stop)                                                \
	X(daemon_refuse_peer)                                                \
	X(daemon_capture)                                                    \
	X(daemon_sigterm_mid_capture)                                        \
	X(daemon_disk_full)                                                  \
	X(daemon_reload)                                                     \
	X(daemon_soak)                                                       \
	X(daemon_camera_faults)                                              \
	X(replay_end_to_end)                                                 \
	X(replay_bad_input)                                                  \
	X(cli_list_devices)                                                  \
	X(bench_pipeline)

#define DECL(n) int t_##n(int argc, char **argv);
CASES(DECL)

static const t_case cases[] = {
#define ENTRY(n) { #n, t_##n },
	CASES(ENTRY)
};

int main(int argc, char **argv)
{
	size_t i;
	int rc;

	if (argc < 2) {
		fprintf(stderr, "usage: %s CASE [ARGS]\n", argv[0]);
		return 2;
	}
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		if (strcmp(argv[1], cases[i].name))
			continue;
		rc = cases[i].run(argc - 1, argv + 1);
		if (rc == 77)
			return 77;
		if (rc || t_failures) {
			fprintf(stderr, "%s: FAILED (%d checks)\n", argv[1],
				t_failures);
			return 1;
		}
		return 0;
	}
	fprintf(stderr, "unknown case %s\n", argv[1]);
	return 2;
}
