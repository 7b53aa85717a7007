/* Atomic file output: temporary file, fsync, rename, fsync of the directory. */
#include "station/atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int fsync_parent_dir(const char *path)
{
	char buf[PATH_MAX];
	int fd, rc = 0;

	if (strlen(path) >= sizeof(buf))
		return -ENAMETOOLONG;
	strcpy(buf, path);
	fd = open(dirname(buf), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		return -errno;
	if (fsync(fd) < 0 && errno != EINVAL)
		rc = -errno;
	close(fd);
	return rc;
}

int st_atomic_write(const char *path, st_writer_fn writer, void *ctx,
		    char *err, size_t err_len)
{
	char tmp[PATH_MAX];
	FILE *f;
	int fd, rc;

	if (snprintf(tmp, sizeof(tmp), "%s.tmp.XXXXXX", path) >= (int)sizeof(tmp)) {
		snprintf(err, err_len, "%s: path too long", path);
		return -ENAMETOOLONG;
	}
	fd = mkstemp(tmp);
	if (fd < 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: cannot create temporary file: %s",
			 path, strerror(-rc));
		return rc;
	}
	/* mkstemp makes 0600; results are ordinary files. */
	(void)fchmod(fd, 0644);
	f = fdopen(fd, "wb");
	if (!f) {
		rc = -errno;
		close(fd);
		snprintf(err, err_len, "%s: %s", tmp, strerror(-rc));
		goto err_unlink;
	}
	rc = writer(f, ctx);
	if (rc < 0) {
		fclose(f);
		snprintf(err, err_len, "%s: writing failed: %s", path,
			 rc > -4096 ? strerror(-rc) : "data error");
		goto err_unlink;
	}
	if (fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0) {
		rc = errno ? -errno : -EIO;
		fclose(f);
		snprintf(err, err_len, "%s: %s", path, strerror(-rc));
		goto err_unlink;
	}
	if (fclose(f) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: %s", path, strerror(-rc));
		goto err_unlink;
	}
	if (rename(tmp, path) != 0) {
		rc = -errno;
		snprintf(err, err_len, "%s: cannot rename into place: %s", path,
			 strerror(-rc));
		goto err_unlink;
	}
	rc = fsync_parent_dir(path);
	if (rc < 0) {
		snprintf(err, err_len, "%s: fsync of directory: %s", path,
			 strerror(-rc));
		return rc;
	}
	return 0;

err_unlink:
	unlink(tmp);
	return rc;
}

int st_next_version(const char *path, char *out, size_t out_len)
{
	struct stat st;
	unsigned v;

	if (stat(path, &st) != 0) {
		if ((size_t)snprintf(out, out_len, "%s", path) >= out_len)
			return -ENAMETOOLONG;
		return 0;
	}
	for (v = 2; v < 100000; v++) {
		if ((size_t)snprintf(out, out_len, "%s.%u", path, v) >= out_len)
			return -ENAMETOOLONG;
		if (stat(out, &st) != 0)
			return 0;
	}
	return -EEXIST;
}
