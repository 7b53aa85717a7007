#ifndef TESTS_STATION_DAEMON_TRUTH_CALIB_H
#define TESTS_STATION_DAEMON_TRUTH_CALIB_H
/* Writes out_yml (a calibration file) from the simulator's truth.json,
 * for the whole frame (w = 0) or a crop of it. */
int t_calib_from_truth(const char *truth_json, const char *out_yml, int x0,
		       int y0, int w, int h);
/* A w x h crop of a scan around its reference marker (from truth.tsv),
 * into out_dir (ambient.png, dots.png); the crop's origin into *x0, *y0. */
int t_scan_crop(const char *scan, int marker_row, int marker_col, int w,
		int h, const char *out_dir, int *x0, int *y0);
#endif
