/*
 * Test helper: a calibration file from the simulator's ground truth
 * (fixtures/calib/<set>/truth.json, "TESTS ONLY"), so that the pipeline
 * tests do not depend on the quality of `station calibrate`. The
 * simulator writes X_cam = R X_proj + t; calib/ wants X_proj = R X_cam + t.
 */
#include "harness.h"
#include "truth_calib.h"

#include <cjson/cJSON.h>
#include <errno.h>

#include "calib/calib.h"
#include "cv/cv.h"

#include <limits.h>
#include <sys/stat.h>

static int num_array(const cJSON *o, const char *k, double *out, int n)
{
	const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, k), *v;
	int i = 0;

	if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != n)
		return -EINVAL;
	cJSON_ArrayForEach(v, a) {
		if (!cJSON_IsNumber(v))
			return -EINVAL;
		out[i++] = v->valuedouble;
	}
	return 0;
}

static double num(const cJSON *o, const char *k, int *bad)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

	if (!cJSON_IsNumber(v)) {
		fprintf(stderr, "truth.json: %s missing\n", k);
		*bad = 1;
		return 0;
	}
	return v->valuedouble;
}

int t_calib_from_truth(const char *truth_json, const char *out_yml, int x0,
		       int y0, int w, int h)
{
	calib_station st;
	cJSON *root, *cam, *pr, *mk;
	double R[9], t[3];
	char err[512], *text;
	FILE *f;
	long len;
	int bad = 0, i, j, rc;

	f = fopen(truth_json, "rb");
	if (!f)
		return -errno;
	fseek(f, 0, SEEK_END);
	len = ftell(f);
	fseek(f, 0, SEEK_SET);
	text = malloc((size_t)len + 1);
	if (!text || fread(text, 1, (size_t)len, f) != (size_t)len) {
		fclose(f);
		free(text);
		return -EIO;
	}
	text[len] = 0;
	fclose(f);
	root = cJSON_Parse(text);
	free(text);
	if (!root)
		return -EBADMSG;
	cam = cJSON_GetObjectItemCaseSensitive(root, "camera");
	pr = cJSON_GetObjectItemCaseSensitive(root, "projector");
	mk = cJSON_GetObjectItemCaseSensitive(pr, "marker");
	calib_station_init(&st);
	st.camera.width = (int)num(cam, "width", &bad);
	st.camera.height = (int)num(cam, "height", &bad);
	st.camera.K[0] = num(cam, "fx", &bad);
	st.camera.K[2] = num(cam, "cx", &bad);
	st.camera.K[4] = num(cam, "fy", &bad);
	st.camera.K[5] = num(cam, "cy", &bad);
	st.camera.K[8] = 1;
	st.camera.dist[0] = num(cam, "k1", &bad);
	st.camera.dist[1] = num(cam, "k2", &bad);
	st.camera.dist[2] = num(cam, "p1", &bad);
	st.camera.dist[3] = num(cam, "p2", &bad);
	st.camera.dist[4] = num(cam, "k3", &bad);
	if (w > 0) {
		/* A crop: the same camera with its principal point moved. */
		st.camera.width = w;
		st.camera.height = h;
		st.camera.K[2] -= x0;
		st.camera.K[5] -= y0;
	}
	st.has_projector = 1;
	st.projector.rows = (int)num(pr, "rows", &bad);
	st.projector.cols = (int)num(pr, "cols", &bad);
	st.projector.marker_row = (int)num(mk, "row", &bad);
	st.projector.marker_col = (int)num(mk, "col", &bad);
	snprintf(st.projector.marker_kind, sizeof(st.projector.marker_kind),
		 "%s", "larger-brighter");
	if (num_array(pr, "camera_matrix", st.projector.K, 9) < 0 ||
	    num_array(pr, "distortion_coefficients", st.projector.dist, 5) < 0 ||
	    num_array(pr, "R", R, 9) < 0 || num_array(pr, "t", t, 3) < 0)
		bad = 1;
	cJSON_Delete(root);
	if (bad)
		return -EINVAL;
	for (i = 0; i < 3; i++) {
		st.projector.t[i] = 0;
		for (j = 0; j < 3; j++) {
			st.projector.R[3 * i + j] = R[3 * j + i];
			st.projector.t[i] -= R[3 * j + i] * t[j];
		}
	}
	rc = calib_station_save(&st, out_yml, err, sizeof(err));
	if (rc < 0)
		fprintf(stderr, "%s\n", err);
	calib_station_free(&st);
	return rc;
}

static int crop_one(const char *in, const char *out, int x0, int y0, int w,
		    int h)
{
	cvw_image src, dst;
	unsigned char *png = NULL;
	size_t len, bps, y;
	char err[256];
	FILE *f;
	int rc;

	rc = cvw_image_read(in, &src, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "%s\n", err);
		return rc;
	}
	rc = cvw_image_new(w, h, src.depth, &dst);
	if (rc < 0)
		goto out_src;
	bps = (size_t)src.depth / 8;
	for (y = 0; y < (size_t)h; y++)
		memcpy((char *)dst.data + y * dst.stride,
		       (char *)src.data + (y + (size_t)y0) * src.stride +
			       (size_t)x0 * bps,
		       (size_t)w * bps);
	rc = cvw_image_encode_png(&dst, &png, &len, err, sizeof(err));
	if (rc == 0) {
		f = fopen(out, "wb");
		if (!f || fwrite(png, 1, len, f) != len)
			rc = -EIO;
		if (f && fclose(f) != 0)
			rc = -EIO;
	}
	free(png);
	cvw_image_release(&dst);
out_src:
	cvw_image_release(&src);
	return rc;
}

int t_scan_crop(const char *scan, int marker_row, int marker_col, int w,
		int h, const char *out_dir, int *x0, int *y0)
{
	char p[PATH_MAX], q[PATH_MAX], line[512];
	double u = -1, v = -1, uu, vv;
	int row, col, vis, W = 1920, H = 1200;
	FILE *f;

	snprintf(p, sizeof(p), "%s/truth.tsv", scan);
	f = fopen(p, "r");
	if (!f)
		return -errno;
	while (fgets(line, sizeof(line), f))
		if (sscanf(line, "%d %d %d %lf %lf", &row, &col, &vis, &uu, &vv) == 5 &&
		    row == marker_row && col == marker_col) {
			u = uu;
			v = vv;
		}
	fclose(f);
	if (u < 0)
		return -ENOENT;
	*x0 = (int)u - w / 2;
	*y0 = (int)v - h / 2;
	if (*x0 < 0)
		*x0 = 0;
	if (*y0 < 0)
		*y0 = 0;
	if (*x0 + w > W)
		*x0 = W - w;
	if (*y0 + h > H)
		*y0 = H - h;
	if (mkdir(out_dir, 0755) != 0 && errno != EEXIST)
		return -errno;
	snprintf(p, sizeof(p), "%s/ambient.png", scan);
	snprintf(q, sizeof(q), "%s/ambient.png", out_dir);
	if (crop_one(p, q, *x0, *y0, w, h) < 0)
		return -EIO;
	snprintf(p, sizeof(p), "%s/dots.png", scan);
	snprintf(q, sizeof(q), "%s/dots.png", out_dir);
	return crop_one(p, q, *x0, *y0, w, h) < 0 ? -EIO : 0;
}
