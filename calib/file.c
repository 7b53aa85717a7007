/*
 * calib/file.c: the calibration file (OpenCV FileStorage YAML through
 * cv/). Parsing and formatting work on memory; load and save are the only
 * functions of calib that touch the file system.
 */
#include "calib/calib.h"
#include "calib/internal.h"
#include "cv/cv.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define RAY_COLS 8

static int all_finite(const double *v, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return 0;
	return 1;
}

/* Reads a matrix of exactly rows x cols (or cols x rows for vectors). */
static int read_fixed(cvw_fs *fs, const char *name, const char *key, int rows,
		      int cols, double *out, char *err, size_t err_len)
{
	int r, c, rc;

	rc = cvw_fs_read_mat(fs, key, &r, &c, NULL, 0);
	if (rc) {
		calib_set_err(err, err_len, "%s: %s", name, cvw_fs_error(fs));
		return CALIB_E_KEY;
	}
	if (!((r == rows && c == cols) || (r == cols && c == rows && (rows == 1 || cols == 1)))) {
		calib_set_err(err, err_len, "%s: %s: is %dx%d, expected %dx%d", name,
			      key, r, c, rows, cols);
		return CALIB_E_KEY;
	}
	rc = cvw_fs_read_mat(fs, key, &r, &c, out, (size_t)rows * (size_t)cols);
	if (rc) {
		calib_set_err(err, err_len, "%s: %s", name, cvw_fs_error(fs));
		return CALIB_E_KEY;
	}
	if (!all_finite(out, (size_t)rows * (size_t)cols)) {
		calib_set_err(err, err_len, "%s: %s: not finite", name, key);
		return CALIB_E_KEY;
	}
	return 0;
}

/* The distortion vector: 4, 5, 8, 12 or 14 entries; we keep the first 5, rest must be 0. */
static int read_dist(cvw_fs *fs, const char *name, const char *key,
		     double dist[5], char *err, size_t err_len)
{
	double d[14] = { 0 };
	int r, c, n, rc, i;

	rc = cvw_fs_read_mat(fs, key, &r, &c, NULL, 0);
	if (rc || (r != 1 && c != 1)) {
		calib_set_err(err, err_len, "%s: %s", name,
			      rc ? cvw_fs_error(fs) : "distortion_coefficients: not a vector");
		return CALIB_E_KEY;
	}
	n = r * c;
	if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
		calib_set_err(err, err_len, "%s: %s: %d coefficients", name, key, n);
		return CALIB_E_KEY;
	}
	rc = cvw_fs_read_mat(fs, key, &r, &c, d, 14);
	if (rc || !all_finite(d, (size_t)n)) {
		calib_set_err(err, err_len, "%s: %s: unreadable or not finite", name, key);
		return CALIB_E_KEY;
	}
	for (i = 5; i < n; i++)
		if (d[i] != 0) {
			calib_set_err(err, err_len,
				      "%s: %s: rational/thin-prism terms are not supported",
				      name, key);
			return CALIB_E_KEY;
		}
	memcpy(dist, d, 5 * sizeof(double));
	return 0;
}

static int check_K(const double K[9], const char *name, const char *key,
		   char *err, size_t err_len)
{
	if (!(K[0] > 0) || !(K[4] > 0) || K[3] != 0 || K[6] != 0 || K[7] != 0 ||
	    K[8] != 1) {
		calib_set_err(err, err_len, "%s: %s: not a camera matrix", name, key);
		return CALIB_E_KEY;
	}
	return 0;
}

static int read_int(cvw_fs *fs, const char *name, const char *key, int *v,
		    int lo, int hi, char *err, size_t err_len)
{
	if (cvw_fs_read_int(fs, key, v)) {
		calib_set_err(err, err_len, "%s: %s", name, cvw_fs_error(fs));
		return CALIB_E_KEY;
	}
	if (*v < lo || *v > hi) {
		calib_set_err(err, err_len, "%s: %s: %d not in %d..%d", name, key, *v,
			      lo, hi);
		return CALIB_E_KEY;
	}
	return 0;
}

static void read_opt_real(cvw_fs *fs, const char *key, double *v)
{
	if (cvw_fs_has(fs, key) && cvw_fs_read_real(fs, key, v))
		*v = 0;
}

static int is_rotation(const double R[9])
{
	double Rt[9], P[9];
	int i;

	m3_transpose(R, Rt);
	m3_mul(R, Rt, P);
	for (i = 0; i < 9; i++)
		if (fabs(P[i] - (i % 4 == 0 ? 1 : 0)) > 1e-6)
			return 0;
	return 1;
}

int calib_station_parse(const char *text, size_t len, const char *name,
			calib_station *out, char *err, size_t err_len)
{
	cvw_fs *fs = NULL;
	calib_station st;
	double *tab = NULL;
	int rc, v;

	if (!name)
		name = "calibration";
	calib_station_init(&st);
	rc = cvw_fs_open_read(text, len, &fs, err, err_len);
	if (rc) {
		char why[256];
		snprintf(why, sizeof(why), "%s", err ? err : "");
		calib_set_err(err, err_len, "%s: %s", name, why);
		rc = CALIB_E_FILE;
		goto err;
	}
	rc = read_int(fs, name, "image_width", &st.camera.width, 1, 65536, err, err_len);
	if (!rc)
		rc = read_int(fs, name, "image_height", &st.camera.height, 1, 65536, err, err_len);
	if (!rc)
		rc = read_fixed(fs, name, "camera_matrix", 3, 3, st.camera.K, err, err_len);
	if (!rc)
		rc = check_K(st.camera.K, name, "camera_matrix", err, err_len);
	if (!rc)
		rc = read_dist(fs, name, "distortion_coefficients", st.camera.dist, err, err_len);
	if (rc)
		goto err;
	if (cvw_fs_has(fs, "avg_reprojection_error"))
		read_opt_real(fs, "avg_reprojection_error", &st.figures.camera_rms_px);

	if (cvw_fs_has(fs, "projector")) {
		calib_projector *p = &st.projector;

		st.has_projector = 1;
		rc = read_int(fs, name, "projector.rows", &p->rows, 1, 100000, err, err_len);
		if (!rc)
			rc = read_int(fs, name, "projector.cols", &p->cols, 1, 100000, err, err_len);
		if (!rc)
			rc = read_int(fs, name, "projector.marker_row", &p->marker_row, 0,
				      p->rows - 1, err, err_len);
		if (!rc)
			rc = read_int(fs, name, "projector.marker_col", &p->marker_col, 0,
				      p->cols - 1, err, err_len);
		if (!rc)
			rc = read_fixed(fs, name, "projector.camera_matrix", 3, 3, p->K, err, err_len);
		if (!rc)
			rc = check_K(p->K, name, "projector.camera_matrix", err, err_len);
		if (!rc)
			rc = read_dist(fs, name, "projector.distortion_coefficients", p->dist,
				       err, err_len);
		if (!rc)
			rc = read_fixed(fs, name, "projector.R", 3, 3, p->R, err, err_len);
		if (!rc && !is_rotation(p->R)) {
			calib_set_err(err, err_len, "%s: projector.R: not a rotation", name);
			rc = CALIB_E_KEY;
		}
		if (!rc)
			rc = read_fixed(fs, name, "projector.t", 3, 1, p->t, err, err_len);
		if (rc)
			goto err;
		if (cvw_fs_has(fs, "projector.marker_kind") &&
		    cvw_fs_read_string(fs, "projector.marker_kind", p->marker_kind,
				       sizeof(p->marker_kind)))
			p->marker_kind[0] = 0;
		read_opt_real(fs, "projector.avg_reprojection_error", &st.figures.projector_rms);

		if (cvw_fs_has(fs, "ray_table")) {
			size_t n = (size_t)p->rows * (size_t)p->cols, i;
			int r, c;

			rc = cvw_fs_read_mat(fs, "ray_table", &r, &c, NULL, 0);
			if (rc || (size_t)r != n || c != RAY_COLS) {
				calib_set_err(err, err_len,
					      "%s: ray_table: %s (expected %zux%d)", name,
					      rc ? cvw_fs_error(fs) : "wrong size", n, RAY_COLS);
				rc = CALIB_E_KEY;
				goto err;
			}
			tab = malloc(n * RAY_COLS * sizeof(double));
			st.rays = calloc(n, sizeof(*st.rays));
			if (!tab || !st.rays) {
				rc = -ENOMEM;
				calib_set_err(err, err_len, "%s: out of memory", name);
				goto err;
			}
			st.n_rays = n;
			rc = cvw_fs_read_mat(fs, "ray_table", &r, &c, tab, n * RAY_COLS);
			if (rc) {
				calib_set_err(err, err_len, "%s: %s", name, cvw_fs_error(fs));
				rc = CALIB_E_KEY;
				goto err;
			}
			for (i = 0; i < n; i++) {
				calib_ray *ray = &st.rays[i];
				const double *t = tab + i * RAY_COLS;

				memcpy(ray->origin, t, 3 * sizeof(double));
				memcpy(ray->dir, t + 3, 3 * sizeof(double));
				ray->n_poses = (int)t[6];
				ray->rms_mm = t[7];
				ray->valid = ray->n_poses >= 2;
				if (ray->valid && (!all_finite(t, RAY_COLS) ||
						   fabs(v3_norm(ray->dir) - 1) > 1e-6)) {
					calib_set_err(err, err_len,
						      "%s: ray_table: row %zu (dot %zu,%zu): invalid ray",
						      name, i, i / (size_t)p->cols, i % (size_t)p->cols);
					rc = CALIB_E_KEY;
					goto err;
				}
			}
		}
	}

	if (cvw_fs_has(fs, "station_frame")) {
		rc = read_fixed(fs, name, "station_frame.R", 3, 3, st.station_R, err, err_len);
		if (!rc && !is_rotation(st.station_R)) {
			calib_set_err(err, err_len, "%s: station_frame.R: not a rotation", name);
			rc = CALIB_E_KEY;
		}
		if (!rc)
			rc = read_fixed(fs, name, "station_frame.t", 3, 1, st.station_t, err, err_len);
		if (!rc)
			rc = read_int(fs, name, "station_frame.reference_pose", &v, 0, 1, err,
				      err_len);
		if (rc)
			goto err;
		st.has_reference_pose = v;
	}
	if (cvw_fs_has(fs, "calibration")) {
		if (cvw_fs_has(fs, "calibration.n_poses") &&
		    cvw_fs_read_int(fs, "calibration.n_poses", &st.figures.n_poses))
			st.figures.n_poses = 0;
		read_opt_real(fs, "calibration.camera_rms_px", &st.figures.camera_rms_px);
		read_opt_real(fs, "calibration.projector_rms", &st.figures.projector_rms);
		read_opt_real(fs, "calibration.projector_rms_px", &st.figures.projector_rms_px);
		read_opt_real(fs, "calibration.holdout_model_mm", &st.figures.holdout_model_mm);
		read_opt_real(fs, "calibration.holdout_rays_mm", &st.figures.holdout_rays_mm);
		read_opt_real(fs, "calibration.camera_cx_sd_px", &st.figures.camera_cx_sd_px);
		read_opt_real(fs, "calibration.camera_cy_sd_px", &st.figures.camera_cy_sd_px);
	}
	free(tab);
	cvw_fs_close(fs);
	*out = st;
	return 0;
err:
	free(tab);
	cvw_fs_close(fs);
	calib_station_free(&st);
	memset(out, 0, sizeof(*out));
	return rc;
}

#define W(call)                                                                \
	do {                                                                   \
		rc = (call);                                                   \
		if (rc)                                                        \
			goto err_write;                                        \
	} while (0)

int calib_station_format(const calib_station *st, char **text, size_t *len,
			 char *err, size_t err_len)
{
	cvw_fs *fs = NULL;
	double *tab = NULL;
	int rc;

	*text = NULL;
	*len = 0;
	rc = cvw_fs_open_write(&fs, err, err_len);
	if (rc)
		return rc;
	W(cvw_fs_write_comment(fs, "station calibration (docs/calibration.md); "
				   "camera part in OpenCV's names"));
	W(cvw_fs_write_int(fs, "image_width", st->camera.width));
	W(cvw_fs_write_int(fs, "image_height", st->camera.height));
	W(cvw_fs_write_mat(fs, "camera_matrix", 3, 3, st->camera.K));
	W(cvw_fs_write_mat(fs, "distortion_coefficients", 5, 1, st->camera.dist));
	W(cvw_fs_write_real(fs, "avg_reprojection_error", st->figures.camera_rms_px));
	if (st->has_projector) {
		const calib_projector *p = &st->projector;

		W(cvw_fs_begin_map(fs, "projector"));
		W(cvw_fs_write_int(fs, "rows", p->rows));
		W(cvw_fs_write_int(fs, "cols", p->cols));
		W(cvw_fs_write_int(fs, "marker_row", p->marker_row));
		W(cvw_fs_write_int(fs, "marker_col", p->marker_col));
		W(cvw_fs_write_string(fs, "marker_kind", p->marker_kind));
		W(cvw_fs_write_mat(fs, "camera_matrix", 3, 3, p->K));
		W(cvw_fs_write_mat(fs, "distortion_coefficients", 5, 1, p->dist));
		W(cvw_fs_write_mat(fs, "R", 3, 3, p->R));
		W(cvw_fs_write_mat(fs, "t", 3, 1, p->t));
		W(cvw_fs_write_real(fs, "avg_reprojection_error", st->figures.projector_rms));
		W(cvw_fs_end_map(fs));
		if (st->rays && st->n_rays == (size_t)p->rows * (size_t)p->cols) {
			size_t i;

			tab = calloc(st->n_rays * RAY_COLS, sizeof(double));
			if (!tab) {
				rc = -ENOMEM;
				goto err_write;
			}
			for (i = 0; i < st->n_rays; i++) {
				const calib_ray *r = &st->rays[i];
				double *t = tab + i * RAY_COLS;

				if (!r->valid)
					continue;
				memcpy(t, r->origin, 3 * sizeof(double));
				memcpy(t + 3, r->dir, 3 * sizeof(double));
				t[6] = r->n_poses;
				t[7] = r->rms_mm;
			}
			W(cvw_fs_write_comment(fs, "ray_table: row*cols+col: ox oy oz dx dy dz "
						   "n_poses rms_mm (camera frame, mm); n_poses < 2: "
						   "not valid"));
			W(cvw_fs_write_mat(fs, "ray_table", (int)st->n_rays, RAY_COLS, tab));
		}
	}
	W(cvw_fs_begin_map(fs, "station_frame"));
	W(cvw_fs_write_mat(fs, "R", 3, 3, st->station_R));
	W(cvw_fs_write_mat(fs, "t", 3, 1, st->station_t));
	W(cvw_fs_write_int(fs, "reference_pose", st->has_reference_pose ? 1 : 0));
	W(cvw_fs_end_map(fs));
	W(cvw_fs_begin_map(fs, "calibration"));
	W(cvw_fs_write_int(fs, "n_poses", st->figures.n_poses));
	W(cvw_fs_write_real(fs, "camera_rms_px", st->figures.camera_rms_px));
	W(cvw_fs_write_real(fs, "projector_rms", st->figures.projector_rms));
	W(cvw_fs_write_real(fs, "projector_rms_px", st->figures.projector_rms_px));
	W(cvw_fs_write_real(fs, "holdout_model_mm", st->figures.holdout_model_mm));
	W(cvw_fs_write_real(fs, "holdout_rays_mm", st->figures.holdout_rays_mm));
	W(cvw_fs_write_real(fs, "camera_cx_sd_px", st->figures.camera_cx_sd_px));
	W(cvw_fs_write_real(fs, "camera_cy_sd_px", st->figures.camera_cy_sd_px));
	W(cvw_fs_end_map(fs));
	W(cvw_fs_finish(fs, text, len));
	free(tab);
	cvw_fs_close(fs);
	return 0;
err_write:
	calib_set_err(err, err_len, "formatting the calibration: %s", cvw_fs_error(fs));
	free(tab);
	cvw_fs_close(fs);
	return rc;
}

int calib_station_load(const char *path, calib_station *out, char *err,
		       size_t err_len)
{
	FILE *f;
	char *buf = NULL;
	size_t len = 0, cap = 0, n;
	int rc;

	memset(out, 0, sizeof(*out));
	f = fopen(path, "rb");
	if (!f) {
		rc = -errno;
		calib_set_err(err, err_len, "%s: %s", path, strerror(errno));
		return rc;
	}
	for (;;) {
		if (len + 4096 > cap) {
			char *nb;
			cap = cap ? cap * 2 : 65536;
			if (cap > (size_t)256 << 20) {
				calib_set_err(err, err_len, "%s: too large", path);
				rc = CALIB_E_FILE;
				goto out;
			}
			nb = realloc(buf, cap);
			if (!nb) {
				rc = -ENOMEM;
				calib_set_err(err, err_len, "%s: out of memory", path);
				goto out;
			}
			buf = nb;
		}
		n = fread(buf + len, 1, cap - len - 1, f);
		len += n;
		if (n == 0)
			break;
	}
	if (ferror(f)) {
		rc = -EIO;
		calib_set_err(err, err_len, "%s: read error", path);
		goto out;
	}
	if (len == 0) {
		rc = CALIB_E_FILE;
		calib_set_err(err, err_len, "%s: empty file", path);
		goto out;
	}
	buf[len] = 0;
	rc = calib_station_parse(buf, len, path, out, err, err_len);
out:
	free(buf);
	fclose(f);
	return rc;
}

int calib_station_save(const calib_station *st, const char *path, char *err,
		       size_t err_len)
{
	char *text = NULL, *tmp = NULL, *dir = NULL, *slash;
	size_t len, off = 0;
	int fd = -1, rc;

	rc = calib_station_format(st, &text, &len, err, err_len);
	if (rc)
		return rc;
	tmp = malloc(strlen(path) + 16);
	dir = strdup(path);
	if (!tmp || !dir) {
		rc = -ENOMEM;
		calib_set_err(err, err_len, "%s: out of memory", path);
		goto out;
	}
	sprintf(tmp, "%s.tmpXXXXXX", path);
	fd = mkstemp(tmp);
	if (fd < 0) {
		rc = -errno;
		calib_set_err(err, err_len, "%s: %s", tmp, strerror(errno));
		goto out;
	}
	while (off < len) {
		ssize_t w = write(fd, text + off, len - off);
		if (w < 0) {
			rc = -errno;
			calib_set_err(err, err_len, "%s: write: %s", tmp, strerror(errno));
			goto err_unlink;
		}
		off += (size_t)w;
	}
	if (fsync(fd) || fchmod(fd, 0644)) {
		rc = -errno;
		calib_set_err(err, err_len, "%s: fsync: %s", tmp, strerror(errno));
		goto err_unlink;
	}
	close(fd);
	fd = -1;
	if (rename(tmp, path)) {
		rc = -errno;
		calib_set_err(err, err_len, "%s: rename: %s", path, strerror(errno));
		goto err_unlink;
	}
	slash = strrchr(dir, '/');
	if (slash)
		*(slash == dir ? slash + 1 : slash) = 0;
	else
		strcpy(dir, ".");
	fd = open(dir, O_RDONLY | O_DIRECTORY);
	if (fd >= 0) {
		fsync(fd);
		close(fd);
	}
	fd = -1;
	rc = 0;
	goto out;
err_unlink:
	if (fd >= 0)
		close(fd);
	fd = -1;
	unlink(tmp);
out:
	free(text);
	free(tmp);
	free(dir);
	return rc;
}
