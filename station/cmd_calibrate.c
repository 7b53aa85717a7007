/*
 * station calibrate: `camera` (chessboard intrinsics, OpenCV's layout) and
 * `station` (the whole station from a calibration capture directory).
 * This file does the I/O (images, capture.json, the output); calib/ does
 * the work.
 */
#include "calib/calib.h"
#include "cv/cv.h"
#include "station/station.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct text_ctx {
	const char *text;
	size_t len;
};

static int write_text(FILE *f, void *ctx)
{
	struct text_ctx *t = ctx;

	if (fwrite(t->text, 1, t->len, f) != t->len)
		return -EIO;
	return 0;
}

static void calibrate_usage(FILE *out)
{
	fprintf(out,
		"Usage: station calibrate camera --board COLSxROWS --square MM [--fix-aspect]\n"
		"                                [--zero-tangent] [--fix-k3] IMAGE... -o camera.yml\n"
		"       station calibrate station DIR [--fix-aspect] [--reference-pose N] -o calib.yml\n\n"
		"camera: camera intrinsics from chessboard images (COLSxROWS inner corners,\n"
		"  squares MM apart): pinhole + radial/tangential distortion, RMS reprojection\n"
		"  error overall and per view, outlier views flagged; written as OpenCV\n"
		"  FileStorage YAML in the layout of OpenCV's calibration sample.\n"
		"station: the whole station from a calibration capture directory described by\n"
		"  DIR/capture.json (format in docs/calibration.md): camera intrinsics (from\n"
		"  the boards of the poses and of the optional chessboard-only camera_poses),\n"
		"  the projector as an inverse camera, the per-dot ray table, the station frame,\n"
		"  and a report (camera and projector RMS, 3-D error on a held-out pose,\n"
		"  warnings for too few or too similar poses). --reference-pose N makes the\n"
		"  board of pose N (from 1) the station frame (x along its rows, y up it, z\n"
		"  toward the camera); by default it is the camera frame with y, z negated.\n"
		"Progress goes to stderr, the report to stdout. Exit codes: 0 ok, 1 the\n"
		"calibration failed, 2 bad command line, 3 bad input, 4 output not written.\n");
}

static int parse_board(const char *s, calib_board *b)
{
	char x;

	if (sscanf(s, "%d%c%d", &b->cols, &x, &b->rows) != 3 || (x != 'x' && x != 'X') ||
	    b->cols < 2 || b->rows < 2 || b->cols > 100 || b->rows > 100)
		return -EINVAL;
	return 0;
}

static int cmd_camera(int argc, char **argv)
{
	calib_board board = { 0, 0, 0 };
	const char *out_path = NULL, **names = NULL;
	double *corners = NULL;
	calib_camera_result res;
	char err[1024];
	char *text = NULL;
	size_t len, n_img = 0, n_ok = 0, per, i;
	int flags = 0, width = 0, height = 0, rc, ret = ST_EXIT_FAIL;
	char **imgs;

	memset(&res, 0, sizeof(res));
	imgs = calloc((size_t)argc, sizeof(*imgs));
	names = calloc((size_t)argc, sizeof(*names));
	if (!imgs || !names) {
		fprintf(stderr, "station calibrate camera: out of memory\n");
		goto out;
	}
	for (i = 1; i < (size_t)argc; i++) {
		const char *a = argv[i];

		if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
			calibrate_usage(stdout);
			ret = ST_EXIT_OK;
			goto out;
		} else if (!strcmp(a, "--board") && i + 1 < (size_t)argc) {
			if (parse_board(argv[++i], &board)) {
				fprintf(stderr, "station calibrate camera: --board %s: expected COLSxROWS inner corners, e.g. 9x6\n",
					argv[i]);
				ret = ST_EXIT_USAGE;
				goto out;
			}
		} else if (!strcmp(a, "--square") && i + 1 < (size_t)argc) {
			char *end;
			board.square_mm = strtod(argv[++i], &end);
			if (*end || !(board.square_mm > 0) || !isfinite(board.square_mm)) {
				fprintf(stderr, "station calibrate camera: --square %s: expected a positive size in mm\n",
					argv[i]);
				ret = ST_EXIT_USAGE;
				goto out;
			}
		} else if (!strcmp(a, "--fix-aspect")) {
			flags |= CALIB_FIX_ASPECT;
		} else if (!strcmp(a, "--zero-tangent")) {
			flags |= CALIB_ZERO_TANGENT;
		} else if (!strcmp(a, "--fix-k3")) {
			flags |= CALIB_FIX_K3;
		} else if (!strcmp(a, "-o") && i + 1 < (size_t)argc) {
			out_path = argv[++i];
		} else if (a[0] == '-') {
			fprintf(stderr, "station calibrate camera: unknown or incomplete option '%s'\n", a);
			ret = ST_EXIT_USAGE;
			goto out;
		} else {
			imgs[n_img++] = argv[i];
		}
	}
	if (!board.cols || !(board.square_mm > 0) || !out_path || n_img == 0) {
		fprintf(stderr, "station calibrate camera: --board, --square, -o and at least one image are required (see --help)\n");
		ret = ST_EXIT_USAGE;
		goto out;
	}
	per = (size_t)board.cols * (size_t)board.rows;
	corners = malloc(n_img * per * 2 * sizeof(double));
	if (!corners) {
		fprintf(stderr, "station calibrate camera: out of memory\n");
		goto out;
	}
	for (i = 0; i < n_img; i++) {
		cvw_image img;

		rc = cvw_image_read(imgs[i], &img, err, sizeof(err));
		if (rc) {
			fprintf(stderr, "station calibrate camera: %s\n", err);
			ret = ST_EXIT_INPUT;
			goto out;
		}
		if (n_ok == 0 && width == 0) {
			width = img.width;
			height = img.height;
		} else if (img.width != width || img.height != height) {
			fprintf(stderr, "station calibrate camera: %s: image is %dx%d, the first was %dx%d\n",
				imgs[i], img.width, img.height, width, height);
			cvw_image_release(&img);
			ret = ST_EXIT_INPUT;
			goto out;
		}
		rc = calib_board_find(&img, &board, corners + n_ok * per * 2, err, sizeof(err));
		cvw_image_release(&img);
		if (rc == CALIB_E_BOARD) {
			fprintf(stderr, "station calibrate camera: %s: %s; view skipped\n", imgs[i], err);
			continue;
		}
		if (rc) {
			fprintf(stderr, "station calibrate camera: %s: %s\n", imgs[i], err);
			goto out;
		}
		fprintf(stderr, "station calibrate camera: %s: %zu corners\n", imgs[i], per);
		names[n_ok++] = imgs[i];
	}
	fprintf(stderr, "station calibrate camera: calibrating from %zu of %zu views\n", n_ok, n_img);
	rc = calib_camera_estimate(&board, n_ok, corners, width, height, flags, &res, err,
				   sizeof(err));
	if (rc) {
		fprintf(stderr, "station calibrate camera: %s\n", err);
		ret = rc == CALIB_E_DATA ? ST_EXIT_INPUT : ST_EXIT_FAIL;
		goto out;
	}
	printf("camera %dx%d from %zu views: RMS %.4f px\n", width, height, n_ok, res.rms_px);
	printf("fx %.4f fy %.4f cx %.4f cy %.4f\n", res.camera.K[0], res.camera.K[4],
	       res.camera.K[2], res.camera.K[5]);
	printf("k1 %.6f k2 %.6f p1 %.6f p2 %.6f k3 %.6f\n", res.camera.dist[0],
	       res.camera.dist[1], res.camera.dist[2], res.camera.dist[3], res.camera.dist[4]);
	for (i = 0; i < n_ok; i++)
		printf("view %2zu %-40s RMS %.4f px%s\n", i, names[i], res.view_rms_px[i],
		       res.outlier[i] ? "  OUTLIER (> 3x the median view)" : "");
	rc = calib_camera_result_format(&res, &board, names, &text, &len, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "station calibrate camera: %s\n", err);
		goto out;
	}
	{
		struct text_ctx t = { text, len };
		rc = st_atomic_write(out_path, write_text, &t, err, sizeof(err));
	}
	if (rc) {
		fprintf(stderr, "station calibrate camera: %s\n", err);
		ret = ST_EXIT_IO;
		goto out;
	}
	fprintf(stderr, "station calibrate camera: wrote %s\n", out_path);
	ret = ST_EXIT_OK;
out:
	free(text);
	calib_camera_result_free(&res);
	free(corners);
	free(imgs);
	free(names);
	return ret;
}


/* ---- station calibrate station DIR ---- */

static char *read_file(const char *path, size_t *len, char *err, size_t err_len)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL;
	size_t cap = 0, n = 0, r;

	if (!f) {
		snprintf(err, err_len, "%s: %s", path, strerror(errno));
		return NULL;
	}
	for (;;) {
		if (n + 4096 > cap) {
			char *nb;
			cap = cap ? 2 * cap : 65536;
			nb = realloc(buf, cap);
			if (!nb) {
				free(buf);
				fclose(f);
				snprintf(err, err_len, "%s: out of memory", path);
				return NULL;
			}
			buf = nb;
		}
		r = fread(buf + n, 1, cap - n - 1, f);
		n += r;
		if (!r)
			break;
	}
	if (ferror(f)) {
		free(buf);
		fclose(f);
		snprintf(err, err_len, "%s: read error", path);
		return NULL;
	}
	fclose(f);
	buf[n] = 0;
	*len = n;
	return buf;
}

static int json_int(const cJSON *o, const char *key, int lo, int hi, int *v,
		    const char *path, const char *where, char *err, size_t err_len)
{
	const cJSON *j = cJSON_GetObjectItemCaseSensitive(o, key);

	if (!cJSON_IsNumber(j) || j->valuedouble != floor(j->valuedouble) ||
	    j->valuedouble < lo || j->valuedouble > hi) {
		snprintf(err, err_len, "%s: %s%s: %s", path, where, key,
			 j ? "not an integer in range" : "missing");
		return -EINVAL;
	}
	*v = (int)j->valuedouble;
	return 0;
}

static int json_reals(const cJSON *o, const char *key, int n, double *v,
		      const char *path, const char *where, char *err, size_t err_len)
{
	const cJSON *j = cJSON_GetObjectItemCaseSensitive(o, key), *e;
	int i = 0;

	if (n == 1) {
		if (!cJSON_IsNumber(j) || !isfinite(j->valuedouble)) {
			snprintf(err, err_len, "%s: %s%s: %s", path, where, key,
				 j ? "not a number" : "missing");
			return -EINVAL;
		}
		v[0] = j->valuedouble;
		return 0;
	}
	if (!cJSON_IsArray(j) || cJSON_GetArraySize(j) != n) {
		snprintf(err, err_len, "%s: %s%s: %s", path, where, key,
			 j ? "not an array of the right length" : "missing");
		return -EINVAL;
	}
	cJSON_ArrayForEach(e, j) {
		if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
			snprintf(err, err_len, "%s: %s%s[%d]: not a number", path, where, key, i);
			return -EINVAL;
		}
		v[i++] = e->valuedouble;
	}
	return 0;
}

/*
 * A chessboard object `name` of capture.json (type "chessboard",
 * inner_cols, inner_rows, square_mm) into *b; 0 or -EINVAL with err.
 */
static int json_chessboard(const cJSON *o, const char *name, calib_board *b,
			   const char *path, char *err, size_t err_len)
{
	const cJSON *type = cJSON_GetObjectItemCaseSensitive(o, "type");
	char where[32];

	if (!cJSON_IsString(type) || strcmp(type->valuestring, "chessboard")) {
		snprintf(err, err_len, "%s: %s.type: only \"chessboard\" is supported",
			 path, name);
		return -EINVAL;
	}
	snprintf(where, sizeof(where), "%s.", name);
	if (json_int(o, "inner_cols", 2, 100, &b->cols, path, where, err, err_len) ||
	    json_int(o, "inner_rows", 2, 100, &b->rows, path, where, err, err_len) ||
	    json_reals(o, "square_mm", 1, &b->square_mm, path, where, err, err_len))
		return -EINVAL;
	return 0;
}

/*
 * Parses capture.json into desc and the pose file names (malloc'd array of
 * 2 * (n_poses + n_cam) strings inside the cJSON tree, valid while *root
 * lives): the `poses` (board, dots), then the optional `camera_poses`
 * (board, NULL).
 */
static int parse_capture(const char *path, const char *text, calib_capture_desc *desc,
			 cJSON **root, const char ***files, size_t *n_poses,
			 size_t *n_cam, char *err, size_t err_len)
{
	const cJSON *img, *board, *proj, *marker, *poses, *fmt, *p, *kind, *cams, *cb;
	cJSON *r;
	size_t i = 0;

	memset(desc, 0, sizeof(*desc));
	*root = NULL;
	*files = NULL;
	r = cJSON_Parse(text);
	if (!r) {
		const char *at = cJSON_GetErrorPtr();
		int line = 1;
		for (const char *c = text; at && c < at; c++)
			line += *c == '\n';
		snprintf(err, err_len, "%s:%d: not valid JSON", path, line);
		return -EINVAL;
	}
	fmt = cJSON_GetObjectItemCaseSensitive(r, "format");
	if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, "station-calib-capture/1")) {
		snprintf(err, err_len, "%s: format: expected \"station-calib-capture/1\"", path);
		goto bad;
	}
	img = cJSON_GetObjectItemCaseSensitive(r, "image");
	board = cJSON_GetObjectItemCaseSensitive(r, "board");
	proj = cJSON_GetObjectItemCaseSensitive(r, "projector");
	poses = cJSON_GetObjectItemCaseSensitive(r, "poses");
	if (!cJSON_IsObject(img) || !cJSON_IsObject(board) || !cJSON_IsObject(proj) ||
	    !cJSON_IsArray(poses)) {
		snprintf(err, err_len, "%s: image, board, projector (objects) and poses (array) are required", path);
		goto bad;
	}
	if (json_int(img, "width", 1, 65536, &desc->width, path, "image.", err, err_len) ||
	    json_int(img, "height", 1, 65536, &desc->height, path, "image.", err, err_len) ||
	    json_int(img, "bit_depth", 1, 16, &desc->bit_depth, path, "image.", err, err_len))
		goto bad;
	if (json_chessboard(board, "board", &desc->board, path, err, err_len) ||
	    json_reals(board, "size_mm", 2, desc->board_size_mm, path, "board.", err, err_len) ||
	    json_reals(board, "plain_area_mm", 4, desc->plain_area_mm, path, "board.", err, err_len))
		goto bad;
	if (!(desc->board.square_mm > 0) || desc->plain_area_mm[2] <= desc->plain_area_mm[0] ||
	    desc->plain_area_mm[3] <= desc->plain_area_mm[1]) {
		snprintf(err, err_len, "%s: board: square_mm must be > 0 and plain_area_mm [x0,y0,x1,y1] with x0 < x1, y0 < y1", path);
		goto bad;
	}
	/*
	 * The optional separate chessboard of the camera_poses (a large board
	 * for the camera intrinsics); without it they show `board`.
	 */
	cb = cJSON_GetObjectItemCaseSensitive(r, "camera_board");
	if (cb) {
		if (!cJSON_IsObject(cb)) {
			snprintf(err, err_len, "%s: camera_board: not an object", path);
			goto bad;
		}
		if (json_chessboard(cb, "camera_board", &desc->camera_board, path,
				    err, err_len))
			goto bad;
		if (!(desc->camera_board.square_mm > 0)) {
			snprintf(err, err_len, "%s: camera_board: square_mm must be > 0", path);
			goto bad;
		}
	}
	if (json_int(proj, "rows", 2, 10000, &desc->proj_rows, path, "projector.", err, err_len) ||
	    json_int(proj, "cols", 2, 10000, &desc->proj_cols, path, "projector.", err, err_len))
		goto bad;
	marker = cJSON_GetObjectItemCaseSensitive(proj, "marker");
	if (!cJSON_IsObject(marker)) {
		snprintf(err, err_len, "%s: projector.marker: missing", path);
		goto bad;
	}
	if (json_int(marker, "row", 0, desc->proj_rows - 1, &desc->marker_row, path, "projector.marker.", err, err_len) ||
	    json_int(marker, "col", 0, desc->proj_cols - 1, &desc->marker_col, path, "projector.marker.", err, err_len))
		goto bad;
	kind = cJSON_GetObjectItemCaseSensitive(marker, "kind");
	if (cJSON_IsString(kind))
		snprintf(desc->marker_kind, sizeof(desc->marker_kind), "%s", kind->valuestring);
	*n_poses = (size_t)cJSON_GetArraySize(poses);
	if (*n_poses == 0) {
		snprintf(err, err_len, "%s: poses: empty", path);
		goto bad;
	}
	cams = cJSON_GetObjectItemCaseSensitive(r, "camera_poses");
	if (cams && !cJSON_IsArray(cams)) {
		snprintf(err, err_len, "%s: camera_poses: not an array", path);
		goto bad;
	}
	*n_cam = cams ? (size_t)cJSON_GetArraySize(cams) : 0;
	*files = calloc(2 * (*n_poses + *n_cam), sizeof(char *));
	if (!*files) {
		snprintf(err, err_len, "out of memory");
		goto bad;
	}
	cJSON_ArrayForEach(p, poses) {
		const cJSON *b = cJSON_GetObjectItemCaseSensitive(p, "board");
		const cJSON *d = cJSON_GetObjectItemCaseSensitive(p, "dots");

		if (!cJSON_IsString(b) || !cJSON_IsString(d) || strchr(b->valuestring, '/') ||
		    strchr(d->valuestring, '/')) {
			snprintf(err, err_len, "%s: poses[%zu]: board and dots must be file names in the directory", path, i);
			goto bad;
		}
		(*files)[2 * i] = b->valuestring;
		(*files)[2 * i + 1] = d->valuestring;
		i++;
	}
	if (cams) {
		size_t k = 0;

		cJSON_ArrayForEach(p, cams) {
			const cJSON *b = cJSON_GetObjectItemCaseSensitive(p, "board");

			if (!cJSON_IsString(b) || strchr(b->valuestring, '/')) {
				snprintf(err, err_len, "%s: camera_poses[%zu]: board must be a file name in the directory", path, k);
				goto bad;
			}
			(*files)[2 * i] = b->valuestring;
			(*files)[2 * i + 1] = NULL;
			i++;
			k++;
		}
	}
	*root = r;
	return 0;
bad:
	free(*files);
	*files = NULL;
	cJSON_Delete(r);
	return -EINVAL;
}

static void print_progress(void *ctx, const char *line)
{
	(void)ctx;
	fprintf(stderr, "station calibrate station: %s\n", line);
}

static int cmd_station(int argc, char **argv)
{
	const char *dir = NULL, *out_path = NULL, **files = NULL;
	calib_capture_desc desc;
	calib_pose_obs *obs = NULL;
	calib_station st;
	calib_station_report rep;
	cJSON *root = NULL;
	char err[PATH_MAX + 1024], path[PATH_MAX], *json = NULL, *text = NULL;
	size_t n = 0, n_pose = 0, n_cam = 0, i, len;
	int flags = 0, rc, ret = ST_EXIT_FAIL, ref_pose = 0;

	memset(&st, 0, sizeof(st));
	memset(&rep, 0, sizeof(rep));
	for (i = 1; i < (size_t)argc; i++) {
		if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
			calibrate_usage(stdout);
			return ST_EXIT_OK;
		} else if (!strcmp(argv[i], "-o") && i + 1 < (size_t)argc) {
			out_path = argv[++i];
		} else if (!strcmp(argv[i], "--fix-aspect")) {
			flags |= CALIB_FIX_ASPECT;
		} else if (!strcmp(argv[i], "--reference-pose") && i + 1 < (size_t)argc) {
			char *end;
			long v = strtol(argv[++i], &end, 10);
			if (*end || v < 1 || v > 10000) {
				fprintf(stderr, "station calibrate station: --reference-pose %s: expected a pose number from 1\n", argv[i]);
				return ST_EXIT_USAGE;
			}
			ref_pose = (int)v;
		} else if (argv[i][0] == '-') {
			fprintf(stderr, "station calibrate station: unknown or incomplete option '%s'\n", argv[i]);
			return ST_EXIT_USAGE;
		} else if (!dir) {
			dir = argv[i];
		} else {
			fprintf(stderr, "station calibrate station: one capture directory only ('%s')\n", argv[i]);
			return ST_EXIT_USAGE;
		}
	}
	if (!dir || !out_path) {
		fprintf(stderr, "station calibrate station: a capture directory and -o are required (see --help)\n");
		return ST_EXIT_USAGE;
	}
	snprintf(path, sizeof(path), "%s/capture.json", dir);
	json = read_file(path, &len, err, sizeof(err));
	if (!json || parse_capture(path, json, &desc, &root, &files, &n_pose, &n_cam, err,
				   sizeof(err))) {
		fprintf(stderr, "station calibrate station: %s\n", err);
		ret = ST_EXIT_INPUT;
		goto out;
	}
	n = n_pose + n_cam;
	obs = calloc(n, sizeof(*obs));
	if (!obs) {
		fprintf(stderr, "station calibrate station: out of memory\n");
		goto out;
	}
	for (i = 0; i < n; i++) {
		cvw_image b, d;
		char name[64];

		snprintf(name, sizeof(name), "%.*s", (int)(strcspn(files[2 * i], "_.")), files[2 * i]);
		snprintf(path, sizeof(path), "%s/%s", dir, files[2 * i]);
		rc = cvw_image_read(path, &b, err, sizeof(err));
		if (rc) {
			fprintf(stderr, "station calibrate station: %s\n", err);
			ret = ST_EXIT_INPUT;
			goto out;
		}
		memset(&d, 0, sizeof(d));
		if (files[2 * i + 1]) {
			snprintf(path, sizeof(path), "%s/%s", dir, files[2 * i + 1]);
			rc = cvw_image_read(path, &d, err, sizeof(err));
			if (rc) {
				cvw_image_release(&b);
				fprintf(stderr, "station calibrate station: %s\n", err);
				ret = ST_EXIT_INPUT;
				goto out;
			}
		}
		rc = calib_pose_measure(&desc, &b, files[2 * i + 1] ? &d : NULL, name, &obs[i], err,
					sizeof(err));
		cvw_image_release(&b);
		if (files[2 * i + 1])
			cvw_image_release(&d);
		if (rc) {
			fprintf(stderr, "station calibrate station: %s (%s%s%s): %s\n", dir, files[2 * i],
				files[2 * i + 1] ? ", " : "", files[2 * i + 1] ? files[2 * i + 1] : "", err);
			ret = rc == CALIB_E_SIZE ? ST_EXIT_INPUT : ST_EXIT_FAIL;
			goto out;
		}
		if (obs[i].camera_only)
			fprintf(stderr, "station calibrate station: [%zu/%zu] %s: board %s (camera view)\n",
				i + 1, n, name, obs[i].found ? "found" : "NOT found");
		else
			fprintf(stderr, "station calibrate station: [%zu/%zu] %s: board %s, %zu blobs\n",
				i + 1, n, name, obs[i].found ? "found" : "NOT found", obs[i].n_blobs);
	}
	rc = calib_station_estimate(&desc, n, obs, flags, print_progress, NULL, &st, &rep, err,
				    sizeof(err));
	if (rc) {
		fprintf(stderr, "station calibrate station: %s\n", err);
		ret = rc == CALIB_E_DATA ? ST_EXIT_INPUT : ST_EXIT_FAIL;
		goto out;
	}
	if (ref_pose) {
		if ((size_t)ref_pose > n_pose || !rep.pose[ref_pose - 1].board_found) {
			fprintf(stderr, "station calibrate station: --reference-pose %d: %s\n", ref_pose,
				(size_t)ref_pose > n_pose ? "no such pose" : "its board was not found");
			ret = ST_EXIT_INPUT;
			goto out;
		}
		calib_station_set_reference(&st, rep.pose[ref_pose - 1].board_R,
					    rep.pose[ref_pose - 1].board_t);
		fprintf(stderr, "station calibrate station: station frame: the board of %s\n",
			obs[ref_pose - 1].name);
	}
	printf("station calibration from %s: %d poses used, %zu camera-only views\n", dir,
	       st.figures.n_poses, rep.n_camera_views);
	printf("camera    %dx%d  fx %.3f fy %.3f cx %.3f cy %.3f  k1 %.5f k2 %.5f p1 %.6f p2 %.6f k3 %.5f\n",
	       st.camera.width, st.camera.height, st.camera.K[0], st.camera.K[4], st.camera.K[2],
	       st.camera.K[5], st.camera.dist[0], st.camera.dist[1], st.camera.dist[2],
	       st.camera.dist[3], st.camera.dist[4]);
	printf("camera    RMS %.4f px; standard errors fx %.2f fy %.2f cx %.2f cy %.2f px\n",
	       st.figures.camera_rms_px, rep.camera_sd_px[0], rep.camera_sd_px[1],
	       rep.camera_sd_px[2], rep.camera_sd_px[3]);
	printf("projector %dx%d dots  fx %.4f fy %.4f cx %.4f cy %.4f (grid units)  k1 %.5f k2 %.5f\n",
	       st.projector.rows, st.projector.cols, st.projector.K[0], st.projector.K[4],
	       st.projector.K[2], st.projector.K[5], st.projector.dist[0], st.projector.dist[1]);
	{
		double c[3], Rt[9];
		int k;
		for (k = 0; k < 9; k++)
			Rt[k] = st.projector.R[3 * (k % 3) + k / 3];
		for (k = 0; k < 3; k++)
			c[k] = -(Rt[3 * k] * st.projector.t[0] + Rt[3 * k + 1] * st.projector.t[1] +
				 Rt[3 * k + 2] * st.projector.t[2]);
		printf("projector centre in the camera frame (%.2f, %.2f, %.2f) mm, baseline %.2f mm\n",
		       c[0], c[1], c[2], sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]));
	}
	printf("projector RMS %.5f grid units = %.4f camera px (%.2f px per dot)\n",
	       st.figures.projector_rms, st.figures.projector_rms_px, rep.dot_pitch_px);
	printf("ray table %zu of %d dots valid\n", rep.n_rays_valid,
	       st.projector.rows * st.projector.cols);
	if (rep.held_out >= 0)
		printf("hold-out  %s: 3-D RMS %.3f mm (pinhole model), %.3f mm (ray table)\n",
		       obs[rep.held_out].name, st.figures.holdout_model_mm, st.figures.holdout_rays_mm);
	printf("poses     depth %.0f..%.0f mm, tilt up to %.1f deg\n", rep.depth_min_mm,
	       rep.depth_max_mm, rep.tilt_max_deg);
	for (i = 0; i < n; i++) {
		const calib_pose_report *p = &rep.pose[i];

		if (p->camera_only) {
			printf("  %-8s %s board RMS %.4f px  depth %6.0f mm  tilt %5.1f deg  (camera view: corners only)\n",
			       obs[i].name, p->used ? "camera  " : "UNUSED  ", p->board_rms_px,
			       p->depth_mm, p->tilt_deg);
			continue;
		}
		printf("  %-8s %s board RMS %.4f px  depth %6.0f mm  tilt %5.1f deg  blobs %5zu  plain %5zu  labelled %5zu  rejected %3zu  projector RMS %.4f\n",
		       obs[i].name, p->used ? (p->held_out ? "held-out" : "used    ") : "UNUSED  ",
		       p->board_rms_px, p->depth_mm, p->tilt_deg, p->n_blobs, p->n_on_plain,
		       p->n_labelled, p->n_rejected, p->proj_rms);
	}
	if (rep.n_warnings)
		fprintf(stderr, "station calibrate station: warnings:\n%s", rep.warnings);
	rc = calib_station_format(&st, &text, &len, err, sizeof(err));
	if (rc) {
		fprintf(stderr, "station calibrate station: %s\n", err);
		goto out;
	}
	{
		struct text_ctx t = { text, len };
		rc = st_atomic_write(out_path, write_text, &t, err, sizeof(err));
	}
	if (rc) {
		fprintf(stderr, "station calibrate station: %s\n", err);
		ret = ST_EXIT_IO;
		goto out;
	}
	fprintf(stderr, "station calibrate station: wrote %s\n", out_path);
	ret = ST_EXIT_OK;
out:
	if (obs)
		for (i = 0; i < n; i++)
			calib_pose_obs_free(&obs[i]);
	free(obs);
	free(text);
	free(json);
	free(files);
	cJSON_Delete(root);
	calib_station_free(&st);
	calib_station_report_free(&rep);
	return ret;
}

int st_cmd_calibrate(int argc, char **argv)
{
	if (argc < 2) {
		calibrate_usage(stderr);
		return ST_EXIT_USAGE;
	}
	if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
		calibrate_usage(stdout);
		return ST_EXIT_OK;
	}
	if (!strcmp(argv[1], "camera"))
		return cmd_camera(argc - 1, argv + 1);
	if (!strcmp(argv[1], "station"))
		return cmd_station(argc - 1, argv + 1);
	fprintf(stderr, "station calibrate: unknown target '%s' (camera or station)\n", argv[1]);
	return ST_EXIT_USAGE;
}
