/* station.store.*: visits on disk and the index. */
#include "harness.h"
#include "station/store.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

int t_store_patient_ids(int argc, char **argv)
{
	static const char *const good[] = { "P1", "anna_k-2", "0", "A-", "x_" };
	static const char *const bad[] = {
		"", ".", "..", "../x", "a/b", "-rf", ".hidden", "a b", "a\n",
		"é", "a.b", "a\\b",
		"12345678901234567890123456789012345678901234567890123456789012345",
	};
	char why[160];
	size_t i;

	(void)argc;
	(void)argv;
	for (i = 0; i < sizeof(good) / sizeof(good[0]); i++)
		CHECK(st_patient_check(good[i], why, sizeof(why)) == 0);
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		why[0] = 0;
		if (st_patient_check(bad[i], why, sizeof(why)) != -EINVAL) {
			fprintf(stderr, "accepted '%s'\n", bad[i]);
			t_failures++;
		}
		CHECK(why[0] != 0);
	}
	CHECK(st_patient_check("1234567890123456789012345678901234567890123456789012345678901234",
			       why, sizeof(why)) == 0); /* 64 */
	return 0;
}

static int write_text(FILE *f, void *ctx)
{
	return fputs(ctx, f) < 0 ? -EIO : 0;
}

static int write_fail(FILE *f, void *ctx)
{
	(void)ctx;
	fputs("partial", f);
	return -ENOSPC;
}

struct rows {
	size_t n;
	char path[8][512];
	char note[8][64];
	long long n_points[8];
};

static int collect(const st_visit_row *r, void *ctx)
{
	struct rows *rows = ctx;

	if (rows->n < 8) {
		snprintf(rows->path[rows->n], 512, "%s", r->path);
		snprintf(rows->note[rows->n], 64, "%s", r->note ? r->note : "");
		rows->n_points[rows->n] = r->n_points;
		rows->n++;
	}
	return 0;
}

/* Entries of a directory (hidden ones too), "." and ".." excepted. */
static size_t count_entries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	size_t n = 0;

	if (!d)
		return 0;
	while ((e = readdir(d)))
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
			n++;
	closedir(d);
	return n;
}

static int read_file(const char *path, char *buf, size_t len)
{
	FILE *f = fopen(path, "r");
	size_t n;

	if (!f)
		return -errno;
	n = fread(buf, 1, len - 1, f);
	buf[n] = 0;
	fclose(f);
	return 0;
}

int t_store_write_list(int argc, char **argv)
{
	char dir[PATH_MAX], err[512], p1[PATH_MAX], p2[PATH_MAX], p3[PATH_MAX];
	char buf[64], f[PATH_MAX + 32];
	st_visit_file files[] = { { "A", write_text, "1 2 3\n" },
				  { "visit.json", write_text, "{}\n" } };
	st_visit_meta meta = { .note = "first", .n_points = 1 };
	struct rows rows = { 0 };
	st_store *s;
	time_t t = 1797100000; /* 2026-12-12 */

	(void)argc;
	(void)argv;
	t_tmpdir(dir, sizeof(dir));
	strcat(dir, "/data");
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	CHECK(st_store_visit_write(s, "P1", t, files, 2, &meta, p1, sizeof(p1),
				   err, sizeof(err)) == 0);
	meta.note = "second";
	meta.n_points = 2;
	/* Same second: a second visit gets a suffix, never overwrites. */
	CHECK(st_store_visit_write(s, "P1", t, files, 2, &meta, p2, sizeof(p2),
				   err, sizeof(err)) == 0);
	CHECK(strcmp(p1, p2) != 0);
	CHECK(st_store_visit_write(s, "Q2", t + 60, files, 2, NULL, p3,
				   sizeof(p3), err, sizeof(err)) == 0);
	snprintf(f, sizeof(f), "%s/A", p1);
	CHECK(read_file(f, buf, sizeof(buf)) == 0);
	CHECK_STR(buf, "1 2 3\n");
	CHECK(strstr(p1, "/P1/2026-") != NULL);
	CHECK(st_store_visit_write(s, "../etc", t, files, 2, NULL, p3,
				   sizeof(p3), err, sizeof(err)) == -EINVAL);
	CHECK(st_store_list(s, "P1", collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 2);
	CHECK_STR(rows.path[0], p1);
	CHECK_STR(rows.path[1], p2);
	CHECK_STR(rows.note[1], "second");
	CHECK(rows.n_points[1] == 2);
	rows.n = 0;
	CHECK(st_store_list(s, NULL, collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 3);
	st_store_close(s);
	/* The index persists. */
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	rows.n = 0;
	CHECK(st_store_list(s, "Q2", collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 1);
	st_store_close(s);
	*strrchr(dir, '/') = 0;
	t_rmtree(dir);
	return 0;
}

int t_store_fault_no_half_visit(int argc, char **argv)
{
	char dir[PATH_MAX], err[512], p[PATH_MAX], pdir[PATH_MAX + 8];
	st_visit_file files[] = { { "A", write_text, "1 2 3\n" },
				  { "A.surface", write_text, "0 1 2\n" },
				  { "visit.json", write_text, "{}\n" } };
	st_visit_file failing[] = { { "A", write_text, "1 2 3\n" },
				    { "A.surface", write_fail, NULL } };
	struct rows rows = { 0 };
	st_store *s;
	long nth;

	(void)argc;
	(void)argv;
	t_tmpdir(dir, sizeof(dir));
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	snprintf(pdir, sizeof(pdir), "%s/P1", dir);
	/* Each file in turn fails as on a full disk. */
	for (nth = 0; nth < 3; nth++) {
		st_store_fault_set(s, nth, ENOSPC);
		CHECK(st_store_visit_write(s, "P1", 1797100000, files, 3, NULL,
					   p, sizeof(p), err, sizeof(err)) ==
		      -ENOSPC);
		CHECK(strstr(err, "No space left on device") != NULL);
		CHECK(p[0] == 0);
		CHECK(count_entries(pdir) == 0);
	}
	/* A writer that fails half way. */
	CHECK(st_store_visit_write(s, "P1", 1797100000, failing, 2, NULL, p,
				   sizeof(p), err, sizeof(err)) == -ENOSPC);
	CHECK(strstr(err, "A.surface") != NULL);
	CHECK(count_entries(pdir) == 0);
	CHECK(st_store_list(s, NULL, collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 0);
	/* And the store still works afterwards. */
	st_store_fault_set(s, -1, 0);
	CHECK(st_store_visit_write(s, "P1", 1797100000, files, 3, NULL, p,
				   sizeof(p), err, sizeof(err)) == 0);
	CHECK(count_entries(pdir) == 1);
	CHECK(count_entries(p) == 3);
	st_store_close(s);
	t_rmtree(dir);
	return 0;
}

int t_store_leftover_removed(int argc, char **argv)
{
	char dir[PATH_MAX], err[512], tmp[PATH_MAX + 64], f[PATH_MAX + 80];
	st_store *s;
	FILE *fp;

	(void)argc;
	(void)argv;
	t_tmpdir(dir, sizeof(dir));
	snprintf(tmp, sizeof(tmp), "%s/P1", dir);
	CHECK(mkdir(tmp, 0755) == 0);
	snprintf(tmp, sizeof(tmp), "%s/P1/.2026-12-12T000000Z.tmp", dir);
	CHECK(mkdir(tmp, 0755) == 0);
	snprintf(f, sizeof(f), "%s/A", tmp);
	fp = fopen(f, "w");
	CHECK(fp != NULL);
	if (fp)
		fclose(fp);
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	CHECK(access(tmp, F_OK) != 0);
	st_store_close(s);
	t_rmtree(dir);
	return 0;
}

int t_store_reindex(int argc, char **argv)
{
	char dir[PATH_MAX], err[512], p[PATH_MAX], sq[PATH_MAX + 32];
	st_visit_file files[] = {
		{ "visit.json", write_text,
		  "{\"note\":\"n1\",\"result\":{\"n_points\":42,\"n_triangles\":70}}\n" },
	};
	struct rows rows = { 0 };
	size_t n;
	st_store *s;

	(void)argc;
	(void)argv;
	t_tmpdir(dir, sizeof(dir));
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	CHECK(st_store_visit_write(s, "P1", 1797100000, files, 1, NULL, p,
				   sizeof(p), err, sizeof(err)) == 0);
	CHECK(st_store_visit_write(s, "P2", 1797100000, files, 1, NULL, p,
				   sizeof(p), err, sizeof(err)) == 0);
	st_store_close(s);
	/* Lose the index: it is rebuilt from the directories. */
	snprintf(sq, sizeof(sq), "%s/index.sqlite", dir);
	CHECK(unlink(sq) == 0);
	CHECK(st_store_open(dir, &s, err, sizeof(err)) == 0);
	CHECK(st_store_list(s, NULL, collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 0);
	CHECK(st_store_reindex(s, &n, err, sizeof(err)) == 0);
	CHECK(n == 2);
	CHECK(st_store_list(s, "P2", collect, &rows, err, sizeof(err)) == 0);
	CHECK(rows.n == 1);
	CHECK_STR(rows.path[0], p);
	CHECK_STR(rows.note[0], "n1");
	CHECK(rows.n_points[0] == 42);
	st_store_close(s);
	t_rmtree(dir);
	return 0;
}
