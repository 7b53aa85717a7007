/* visit.json: who, when, which calibration and config, timings, figures. */
#include "station/pipeline.h"

#include <cjson/cJSON.h>
#include <pwd.h>
#include <stdlib.h>
#include <string.h>

#include "capture/capture.h"

static double ms_rel(int64_t t, int64_t t0)
{
	return t < 0 || t0 < 0 ? -1 : (double)(t - t0) / 1e6;
}

static void add_str(cJSON *o, const char *k, const char *v)
{
	if (v)
		cJSON_AddStringToObject(o, k, v);
	else
		cJSON_AddNullToObject(o, k);
}

char *st_visit_json(const st_visit_info *vi)
{
	const st_config *cfg = vi->cfg;
	const st_capture_result *r = vi->res;
	const rec_summary *s = vi->summary;
	cJSON *root, *o, *a;
	char *text = NULL, user[64] = "";
	struct passwd pw, *pwp = NULL;
	char pwbuf[1024];
	size_t i;

	root = cJSON_CreateObject();
	if (!root)
		return NULL;
	cJSON_AddStringToObject(root, "format", "trunk-station visit 1");
	o = cJSON_AddObjectToObject(root, "software");
	cJSON_AddStringToObject(o, "name", "station");
	cJSON_AddStringToObject(o, "version", STATION_VERSION);
	cJSON_AddStringToObject(root, "station", cfg->station_name);
	cJSON_AddStringToObject(root, "patient", vi->req->patient);
	add_str(root, "note", vi->req->note);
	cJSON_AddStringToObject(root, "created_utc", vi->created_utc);

	o = cJSON_AddObjectToObject(root, "requested_by");
	cJSON_AddStringToObject(o, "origin", vi->req->origin);
	cJSON_AddNumberToObject(o, "uid", (double)vi->req->uid);
	if (getpwuid_r(vi->req->uid, &pw, pwbuf, sizeof(pwbuf), &pwp) == 0 &&
	    pwp)
		snprintf(user, sizeof(user), "%s", pw.pw_name);
	add_str(o, "user", user[0] ? user : NULL);
	if (vi->req->pid)
		cJSON_AddNumberToObject(o, "pid", (double)vi->req->pid);

	o = cJSON_AddObjectToObject(root, "calibration");
	cJSON_AddStringToObject(o, "path", vi->calibration_path);
	cJSON_AddStringToObject(o, "sha256", vi->calibration_sha256);
	o = cJSON_AddObjectToObject(root, "config");
	cJSON_AddStringToObject(o, "path", cfg->source);
	cJSON_AddStringToObject(o, "hash_fnv1a64", vi->config_hash);

	o = cJSON_AddObjectToObject(root, "camera");
	add_str(o, "name", vi->camera_name);
	add_str(o, "driver", vi->camera_driver);
	cJSON_AddNumberToObject(o, "width", vi->width);
	cJSON_AddNumberToObject(o, "height", vi->height);
	cJSON_AddNumberToObject(o, "bit_depth", vi->bit_depth);
	cJSON_AddNumberToObject(o, "exposure_us", cfg->exposure_us);
	cJSON_AddNumberToObject(o, "gain", cfg->gain);

	if (vi->seq) {
		const cap_sequence_timing *t = &vi->seq->timing;

		o = cJSON_AddObjectToObject(root, "sequence");
		cJSON_AddStringToObject(o, "times", "ms from the sequence start");
		cJSON_AddNumberToObject(o, "end", ms_rel(t->end_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "projector_on",
					ms_rel(t->projector_on_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "projector_off",
					ms_rel(t->projector_off_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "settle", (double)t->settle_ns / 1e6);
		cJSON_AddNumberToObject(o, "ambient_exposure_start",
					ms_rel(t->ambient_exposure_start_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "ambient_timestamp",
					ms_rel(t->ambient_timestamp_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "dots_exposure_start",
					ms_rel(t->dots_exposure_start_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "dots_timestamp",
					ms_rel(t->dots_timestamp_ns, t->start_ns));
		cJSON_AddNumberToObject(o, "exposure",
					t->exposure_ns < 0 ? -1 : (double)t->exposure_ns / 1e6);
		cJSON_AddBoolToObject(o, "exposure_estimated", t->exposure_estimated);
		cJSON_AddNumberToObject(o, "ambient_sequence", (double)t->ambient_sequence);
		cJSON_AddNumberToObject(o, "dots_sequence", (double)t->dots_sequence);
		cJSON_AddNumberToObject(o, "n_average", t->n_average);
		cJSON_AddNumberToObject(o, "frames_discarded", t->frames_discarded);
	}

	o = cJSON_AddObjectToObject(root, "timings_ms");
	cJSON_AddNumberToObject(o, "sequence", r->t.sequence_ms);
	cJSON_AddNumberToObject(o, "reconstruct", r->t.reconstruct_ms);
	cJSON_AddNumberToObject(o, "boundary", r->t.boundary_ms);
	cJSON_AddNumberToObject(o, "mclain", r->t.mclain_ms);
	cJSON_AddNumberToObject(o, "encode", r->t.encode_ms);

	o = cJSON_AddObjectToObject(root, "result");
	cJSON_AddNumberToObject(o, "n_blobs", (double)s->n_blobs);
	cJSON_AddNumberToObject(o, "n_dots", (double)s->n_dots);
	cJSON_AddNumberToObject(o, "n_labelled", (double)s->n_labelled);
	cJSON_AddNumberToObject(o, "n_points", (double)r->n_points);
	cJSON_AddNumberToObject(o, "n_boundary", (double)r->n_boundary);
	cJSON_AddStringToObject(o, "boundary_method", r->boundary_method);
	cJSON_AddNumberToObject(o, "n_triangles", (double)r->n_triangles);
	cJSON_AddNumberToObject(o, "angle_ratio_2d", vi->angle_ratio_2d);
	cJSON_AddNumberToObject(o, "angle_ratio_3d", r->angle_ratio_3d);
	cJSON_AddNumberToObject(o, "area_3d_mm2", vi->area_3d);
	cJSON_AddBoolToObject(o, "marker_found", s->marker_found);
	cJSON_AddNumberToObject(o, "noise", s->noise);
	cJSON_AddNumberToObject(o, "dot_sigma_px", s->dot_sigma);
	cJSON_AddNumberToObject(o, "miss_rms_mm", s->miss_rms_mm);
	cJSON_AddNumberToObject(o, "miss_max_mm", s->miss_max_mm);
	cJSON_AddNumberToObject(o, "depth_lo_mm", s->depth_lo_mm);
	cJSON_AddNumberToObject(o, "depth_hi_mm", s->depth_hi_mm);
	a = cJSON_AddObjectToObject(o, "dots_by_status");
	for (i = 0; i < REC_DOT_N_STATUS; i++)
		cJSON_AddNumberToObject(a, rec_status_str((int)i),
					(double)s->n_status[i]);

	a = cJSON_AddArrayToObject(root, "files");
	for (i = 0; i < vi->n_files; i++)
		cJSON_AddItemToArray(a, cJSON_CreateString(vi->files[i]));

	text = cJSON_Print(root);
	cJSON_Delete(root);
	return text;
}
