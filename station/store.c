/* The visit store: whole visits on disk, and their SQLite index. */
#define _GNU_SOURCE /* renameat2 */
#include "station/store.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

struct st_store {
	char dir[PATH_MAX];
	sqlite3 *db;
	long fault_nth; /* < 0: none */
	int fault_errno;
};

int st_patient_check(const char *id, char *why, size_t why_len)
{
	size_t i, n = strlen(id);

	if (n == 0) {
		snprintf(why, why_len, "patient identifier is empty");
		return -EINVAL;
	}
	if (n > ST_PATIENT_MAX) {
		snprintf(why, why_len,
			 "patient identifier longer than %d characters",
			 ST_PATIENT_MAX);
		return -EINVAL;
	}
	if (id[0] == '-') {
		snprintf(why, why_len,
			 "patient identifier '%s' must not start with '-'", id);
		return -EINVAL;
	}
	for (i = 0; i < n; i++) {
		unsigned char c = (unsigned char)id[i];

		if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
		      (c >= '0' && c <= '9') || c == '_' || c == '-')) {
			snprintf(why, why_len,
				 "patient identifier: character %zu (0x%02x) is not one of A-Z a-z 0-9 _ -",
				 i + 1, c);
			return -EINVAL;
		}
	}
	return 0;
}

static int mkdir_p(const char *path)
{
	char buf[PATH_MAX];
	char *p;

	if (strlen(path) >= sizeof(buf))
		return -ENAMETOOLONG;
	strcpy(buf, path);
	for (p = buf + 1; *p; p++) {
		if (*p != '/')
			continue;
		*p = 0;
		if (mkdir(buf, 0755) != 0 && errno != EEXIST)
			return -errno;
		*p = '/';
	}
	if (mkdir(buf, 0755) != 0 && errno != EEXIST)
		return -errno;
	return 0;
}

/* Removes the plain files of a directory (one level) and the directory. */
static int remove_flat_dir(int parent_fd, const char *name)
{
	int fd = openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	DIR *d;
	struct dirent *e;
	int rc = 0;

	if (fd < 0)
		return -errno;
	d = fdopendir(fd);
	if (!d) {
		rc = -errno;
		close(fd);
		return rc;
	}
	while ((e = readdir(d)))
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
		    unlinkat(fd, e->d_name, 0) != 0)
			rc = -errno;
	closedir(d);
	if (unlinkat(parent_fd, name, AT_REMOVEDIR) != 0 && !rc)
		rc = -errno;
	return rc;
}

static int is_tmp_name(const char *n)
{
	size_t len = strlen(n);

	return n[0] == '.' && len > 5 && !strcmp(n + len - 4, ".tmp");
}

/* Leftovers of an interrupted write: <patient>/.<stamp>.tmp */
static void remove_leftovers(const char *dir)
{
	DIR *top = opendir(dir);
	struct dirent *p, *v;

	if (!top)
		return;
	while ((p = readdir(top))) {
		int pfd;
		DIR *pd;

		if (p->d_name[0] == '.' ||
		    st_patient_check(p->d_name, (char[8]){ 0 }, 8) < 0)
			continue;
		pfd = openat(dirfd(top), p->d_name,
			     O_RDONLY | O_DIRECTORY | O_CLOEXEC);
		if (pfd < 0)
			continue;
		pd = fdopendir(pfd);
		if (!pd) {
			close(pfd);
			continue;
		}
		while ((v = readdir(pd)))
			if (is_tmp_name(v->d_name))
				remove_flat_dir(dirfd(pd), v->d_name);
		closedir(pd);
	}
	closedir(top);
}

static const char schema[] =
	"CREATE TABLE IF NOT EXISTS visits ("
	" id INTEGER PRIMARY KEY,"
	" patient TEXT NOT NULL,"
	" stamp TEXT NOT NULL,"
	" path TEXT NOT NULL UNIQUE," /* relative to the data directory */
	" note TEXT,"
	" n_points INTEGER,"
	" n_triangles INTEGER,"
	" quality REAL);"
	"CREATE INDEX IF NOT EXISTS visits_patient ON visits(patient, stamp);";

int st_store_open(const char *data_dir, st_store **out, char *err,
		  size_t err_len)
{
	char path[PATH_MAX + 32];
	char *msg = NULL;
	st_store *s;
	int rc;

	*out = NULL;
	s = calloc(1, sizeof(*s));
	if (!s) {
		snprintf(err, err_len, "out of memory");
		return -ENOMEM;
	}
	s->fault_nth = -1;
	if (strlen(data_dir) >= sizeof(s->dir)) {
		snprintf(err, err_len, "%s: path too long", data_dir);
		rc = -ENAMETOOLONG;
		goto err_free;
	}
	strcpy(s->dir, data_dir);
	rc = mkdir_p(data_dir);
	if (rc < 0) {
		snprintf(err, err_len, "%s: cannot create: %s", data_dir,
			 strerror(-rc));
		goto err_free;
	}
	snprintf(path, sizeof(path), "%s/index.sqlite", data_dir);
	if (sqlite3_open_v2(path, &s->db,
			    SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL) !=
	    SQLITE_OK) {
		snprintf(err, err_len, "%s: %s", path,
			 s->db ? sqlite3_errmsg(s->db) : "cannot open");
		rc = -EIO;
		goto err_close_db;
	}
	sqlite3_busy_timeout(s->db, 5000);
	if (sqlite3_exec(s->db, schema, NULL, NULL, &msg) != SQLITE_OK) {
		snprintf(err, err_len, "%s: %s", path, msg ? msg : "schema");
		sqlite3_free(msg);
		rc = -EIO;
		goto err_close_db;
	}
	remove_leftovers(data_dir);
	*out = s;
	return 0;

err_close_db:
	sqlite3_close(s->db);
err_free:
	free(s);
	return rc;
}

void st_store_close(st_store *s)
{
	if (!s)
		return;
	sqlite3_close(s->db);
	free(s);
}

void st_store_fault_set(st_store *s, long nth, int err_no)
{
	s->fault_nth = nth;
	s->fault_errno = err_no;
}

/* Writes one file of the visit inside the temporary directory. */
static int write_one(st_store *s, int dfd, const st_visit_file *vf,
		     char *err, size_t err_len)
{
	FILE *f;
	int fd, rc;

	fd = openat(dfd, vf->name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
		    0644);
	if (fd < 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: cannot create: %s", vf->name,
			 strerror(-rc));
		return rc;
	}
	f = fdopen(fd, "wb");
	if (!f) {
		rc = -errno;
		close(fd);
		snprintf(err, err_len, "%s: %s", vf->name, strerror(-rc));
		return rc;
	}
	rc = vf->write(f, vf->ctx);
	if (rc < 0) {
		fclose(f);
		snprintf(err, err_len, "%s: writing failed (%d%s%s)", vf->name,
			 rc, rc > -4096 ? ": " : "",
			 rc > -4096 ? strerror(-rc) : "");
		return rc;
	}
	if (s->fault_nth == 0) {
		s->fault_nth = -1;
		fclose(f);
		rc = -s->fault_errno;
		snprintf(err, err_len, "%s: %s (injected)", vf->name,
			 strerror(s->fault_errno));
		return rc;
	}
	if (s->fault_nth > 0)
		s->fault_nth--;
	errno = 0;
	if (fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0) {
		rc = errno ? -errno : -EIO;
		fclose(f);
		snprintf(err, err_len, "%s: %s", vf->name, strerror(-rc));
		return rc;
	}
	if (fclose(f) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: %s", vf->name, strerror(-rc));
		return rc;
	}
	return 0;
}

static int index_add(st_store *s, const char *patient, const char *stamp,
		     const char *rel, const st_visit_meta *meta, char *err,
		     size_t err_len)
{
	static const char sql[] =
		"INSERT OR REPLACE INTO visits (patient, stamp, path, note,"
		" n_points, n_triangles, quality) VALUES (?, ?, ?, ?, ?, ?, ?)";
	sqlite3_stmt *st;
	int rc;

	if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		return -EIO;
	}
	sqlite3_bind_text(st, 1, patient, -1, SQLITE_TRANSIENT);
	sqlite3_bind_text(st, 2, stamp, -1, SQLITE_TRANSIENT);
	sqlite3_bind_text(st, 3, rel, -1, SQLITE_TRANSIENT);
	if (meta && meta->note)
		sqlite3_bind_text(st, 4, meta->note, -1, SQLITE_TRANSIENT);
	else
		sqlite3_bind_null(st, 4);
	sqlite3_bind_int64(st, 5, meta ? (sqlite3_int64)meta->n_points : 0);
	sqlite3_bind_int64(st, 6, meta ? (sqlite3_int64)meta->n_triangles : 0);
	sqlite3_bind_double(st, 7, meta ? meta->quality : 0);
	rc = sqlite3_step(st);
	sqlite3_finalize(st);
	if (rc != SQLITE_DONE) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		return -EIO;
	}
	return 0;
}

int st_store_visit_write(st_store *s, const char *patient, time_t when,
			 const st_visit_file *files, size_t n_files,
			 const st_visit_meta *meta, char *path_out,
			 size_t path_len, char *err, size_t err_len)
{
	char pdir[PATH_MAX], base[32], stamp[48], tmp[64], why[160];
	char rel[ST_PATIENT_MAX + 64];
	struct tm tm;
	struct stat sb;
	int pfd, tfd, rc;
	unsigned k;
	size_t i;

	if (path_len)
		path_out[0] = 0;
	rc = st_patient_check(patient, why, sizeof(why));
	if (rc < 0) {
		snprintf(err, err_len, "%s", why);
		return rc;
	}
	if ((size_t)snprintf(pdir, sizeof(pdir), "%s/%s", s->dir, patient) >=
	    sizeof(pdir)) {
		snprintf(err, err_len, "%s: path too long", s->dir);
		return -ENAMETOOLONG;
	}
	if (mkdir(pdir, 0755) != 0 && errno != EEXIST) {
		rc = -errno;
		snprintf(err, err_len, "%s: cannot create: %s", pdir,
			 strerror(-rc));
		return rc;
	}
	pfd = open(pdir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (pfd < 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: %s", pdir, strerror(-rc));
		return rc;
	}
	gmtime_r(&when, &tm);
	strftime(base, sizeof(base), "%Y-%m-%dT%H%M%SZ", &tm);

	/* A free name: neither the visit nor its temporary may exist. */
	for (k = 1;; k++) {
		if (k == 1)
			snprintf(stamp, sizeof(stamp), "%s", base);
		else
			snprintf(stamp, sizeof(stamp), "%s-%u", base, k);
		snprintf(tmp, sizeof(tmp), ".%s.tmp", stamp);
		if (fstatat(pfd, stamp, &sb, 0) == 0)
			continue;
		if (mkdirat(pfd, tmp, 0755) == 0)
			break;
		if (errno != EEXIST || k > 1000) {
			rc = -errno;
			snprintf(err, err_len, "%s/%s: cannot create: %s", pdir,
				 tmp, strerror(-rc));
			goto err_close_pdir;
		}
	}
	tfd = openat(pfd, tmp, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (tfd < 0) {
		rc = -errno;
		snprintf(err, err_len, "%s/%s: %s", pdir, tmp, strerror(-rc));
		goto err_remove_tmp;
	}
	for (i = 0; i < n_files; i++) {
		char m[256];

		rc = write_one(s, tfd, &files[i], m, sizeof(m));
		if (rc < 0) {
			snprintf(err, err_len, "%s/%s/%s", pdir, tmp, m);
			goto err_close_tfd;
		}
	}
	if (fsync(tfd) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s/%s: fsync: %s", pdir, tmp,
			 strerror(-rc));
		goto err_close_tfd;
	}
	close(tfd);
	rc = renameat2(pfd, tmp, pfd, stamp, RENAME_NOREPLACE);
	if (rc != 0 && errno == EINVAL) /* file system without NOREPLACE */
		rc = renameat(pfd, tmp, pfd, stamp);
	if (rc != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s/%s: cannot rename into place: %s",
			 pdir, stamp, strerror(-rc));
		goto err_remove_tmp;
	}
	snprintf(path_out, path_len, "%s/%s", pdir, stamp);
	if (fsync(pfd) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: fsync: %s", pdir, strerror(-rc));
		close(pfd);
		return rc;
	}
	close(pfd);
	snprintf(rel, sizeof(rel), "%s/%s", patient, stamp);
	return index_add(s, patient, stamp, rel, meta, err, err_len);

err_close_tfd:
	close(tfd);
err_remove_tmp:
	remove_flat_dir(pfd, tmp);
err_close_pdir:
	close(pfd);
	return rc;
}

int st_store_list(st_store *s, const char *patient,
		  int (*fn)(const st_visit_row *row, void *ctx), void *ctx,
		  char *err, size_t err_len)
{
	static const char sql[] =
		"SELECT patient, stamp, path, note, n_points, n_triangles,"
		" quality FROM visits WHERE ?1 IS NULL OR patient = ?1"
		" ORDER BY stamp, id";
	char full[PATH_MAX + ST_PATIENT_MAX + 64];
	sqlite3_stmt *st;
	int rc;

	if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		return -EIO;
	}
	if (patient)
		sqlite3_bind_text(st, 1, patient, -1, SQLITE_TRANSIENT);
	else
		sqlite3_bind_null(st, 1);
	while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
		st_visit_row row;

		snprintf(full, sizeof(full), "%s/%s", s->dir,
			 (const char *)sqlite3_column_text(st, 2));
		row.patient = (const char *)sqlite3_column_text(st, 0);
		row.stamp = (const char *)sqlite3_column_text(st, 1);
		row.path = full;
		row.note = (const char *)sqlite3_column_text(st, 3);
		row.n_points = sqlite3_column_int64(st, 4);
		row.n_triangles = sqlite3_column_int64(st, 5);
		row.quality = sqlite3_column_double(st, 6);
		if (fn(&row, ctx)) {
			rc = SQLITE_DONE;
			break;
		}
	}
	sqlite3_finalize(st);
	if (rc != SQLITE_DONE) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		return -EIO;
	}
	return 0;
}

/* The index figures of a visit from its visit.json (missing: zeros). */
static void read_meta(const char *vdir, char **note, st_visit_meta *m)
{
	char path[PATH_MAX + 16];
	FILE *f;
	char *buf;
	long len;
	cJSON *root, *it;

	memset(m, 0, sizeof(*m));
	*note = NULL;
	if ((size_t)snprintf(path, sizeof(path), "%s/visit.json", vdir) >=
	    sizeof(path))
		return;
	f = fopen(path, "rb");
	if (!f)
		return;
	if (fseek(f, 0, SEEK_END) != 0 || (len = ftell(f)) < 0 ||
	    len > (1L << 24) || fseek(f, 0, SEEK_SET) != 0 ||
	    !(buf = malloc((size_t)len + 1))) {
		fclose(f);
		return;
	}
	buf[fread(buf, 1, (size_t)len, f)] = 0;
	fclose(f);
	root = cJSON_Parse(buf);
	free(buf);
	if (!root)
		return;
	it = cJSON_GetObjectItemCaseSensitive(root, "note");
	if (cJSON_IsString(it))
		*note = strdup(it->valuestring);
	it = cJSON_GetObjectItemCaseSensitive(root, "result");
	if (cJSON_IsObject(it)) {
		cJSON *v = cJSON_GetObjectItemCaseSensitive(it, "n_points");

		if (cJSON_IsNumber(v))
			m->n_points = (size_t)v->valuedouble;
		v = cJSON_GetObjectItemCaseSensitive(it, "n_triangles");
		if (cJSON_IsNumber(v))
			m->n_triangles = (size_t)v->valuedouble;
		v = cJSON_GetObjectItemCaseSensitive(it, "angle_ratio_3d");
		if (cJSON_IsNumber(v))
			m->quality = v->valuedouble;
	}
	m->note = *note;
	cJSON_Delete(root);
}

int st_store_reindex(st_store *s, size_t *n_out, char *err, size_t err_len)
{
	DIR *top, *pd;
	struct dirent *p, *v;
	size_t n = 0;
	int rc = 0;

	if (n_out)
		*n_out = 0;
	if (sqlite3_exec(s->db, "BEGIN; DELETE FROM visits;", NULL, NULL,
			 NULL) != SQLITE_OK) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
		return -EIO;
	}
	top = opendir(s->dir);
	if (!top) {
		rc = -errno;
		snprintf(err, err_len, "%s: %s", s->dir, strerror(-rc));
		goto out;
	}
	while (rc == 0 && (p = readdir(top))) {
		char pdir[PATH_MAX];

		if (st_patient_check(p->d_name, (char[8]){ 0 }, 8) < 0)
			continue;
		if ((size_t)snprintf(pdir, sizeof(pdir), "%s/%s", s->dir,
				     p->d_name) >= sizeof(pdir))
			continue;
		pd = opendir(pdir);
		if (!pd)
			continue;
		while (rc == 0 && (v = readdir(pd))) {
			char vdir[PATH_MAX + 80], rel[ST_PATIENT_MAX + 300];
			struct stat sb;
			st_visit_meta m;
			char *note;

			if (v->d_name[0] == '.')
				continue;
			if ((size_t)snprintf(vdir, sizeof(vdir), "%s/%s", pdir,
					     v->d_name) >= sizeof(vdir))
				continue;
			if (stat(vdir, &sb) != 0 || !S_ISDIR(sb.st_mode))
				continue;
			read_meta(vdir, &note, &m);
			if ((size_t)snprintf(rel, sizeof(rel), "%s/%s",
					     p->d_name, v->d_name) >= sizeof(rel)) {
				free(note);
				continue;
			}
			rc = index_add(s, p->d_name, v->d_name, rel, &m, err,
				       err_len);
			free(note);
			n++;
		}
		closedir(pd);
	}
	closedir(top);
out:
	if (sqlite3_exec(s->db, rc ? "ROLLBACK" : "COMMIT", NULL, NULL,
			 NULL) != SQLITE_OK && !rc) {
		snprintf(err, err_len, "%s/index.sqlite: %s", s->dir,
			 sqlite3_errmsg(s->db));
		rc = -EIO;
	}
	if (!rc && n_out)
		*n_out = n;
	return rc;
}
