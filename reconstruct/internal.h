/* reconstruct: private declarations shared by the files of the module. */
#ifndef RECONSTRUCT_INTERNAL_H
#define RECONSTRUCT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "reconstruct/reconstruct.h"

/*
 * floor, ceil and lround to int for finite values well inside the int
 * range (image and grid coordinates): without SSE4.1 the libm calls are
 * the cost of the inner loops.
 */
static inline int rec_ifloor(double x)
{
	int i = (int)x;

	return i - (x < i);
}

static inline int rec_iceil(double x)
{
	int i = (int)x;

	return i + (x > i);
}

static inline int rec_iround(double x)
{
	return x >= 0 ? (int)(x + 0.5) : -(int)(0.5 - x);
}

/* A horizontal run of above-threshold pixels, a node of the union-find. */
struct rec_run {
	int32_t y, x0, x1; /* inclusive */
	int32_t parent;    /* union-find; after resolution: component index */
	/* over the run, background-subtracted, clipped >= 0 */
	double sum, sx, sxx;
	float peak;        /* the run's brightest pixel (not clipped) */
	int32_t px;
};

/* What the first pass makes of a component. */
enum comp_verdict {
	COMP_SMALL, COMP_LARGE, COMP_SHAPE, COMP_FAINT,
	COMP_DOT,   /* a dot: u, v, sig0 */
	COMP_SPLIT, /* maybe several dots: split_peaks decides (elong, u, v, sig0) */
};

/* Statistics of one connected component. */
struct rec_comp {
	double sum, sx, sy, sxx, syy, sxy; /* background-subtracted, clipped >= 0 */
	float peak;
	int32_t px, py;   /* peak pixel */
	int32_t area;
	int32_t xmin, xmax, ymin, ymax;
	/* the first pass's verdict (enum comp_verdict), rough centre and width */
	int verdict;
	double u, v, sig0, elong;
};

/*
 * The offsets of a background ring (refine), for one checkerboard parity:
 * a ring one pixel wide holds at most about pi (2 r + 1) / 2 pixels.
 */
#define REC_RING_R 24
#define REC_RING_MAX 176
#define REC_RING_CACHE 512
struct rec_ring {
	int lo, hi, rr, par; /* dx^2 + dy^2 in [lo, hi], |dx|, |dy| <= rr */
	int n;
	int8_t dx[REC_RING_MAX], dy[REC_RING_MAX];
	size_t stride;                /* the row length in pixels off[] is for (0: none yet) */
	int32_t off[REC_RING_MAX];    /* dy * stride + dx */
};

/* Candidate label of a dot (labelling). */
struct rec_cand {
	int32_t label;  /* row * cols + col */
	float depth;    /* camera depth, mm */
	float miss;     /* ray miss, mm */
};

#define REC_MAX_CAND 6
#define REC_MAX_BLEND 6 /* dots split out of one component, at most */
#define REC_WIN_R 24   /* largest centroid window radius, px */
#define REC_WIN_MAX (2 * REC_WIN_R + 1)

/*
 * The scratch of one job of a parallel pass (work[0] also serves the
 * serial passes). A job owns its scratch for the pass, so jobs share no
 * writable memory but their own slices of the session's arrays.
 */
#define REC_MAX_JOBS 8
struct rec_work {
	float *samp;          /* samples of one tile (16-bit frames) */
	int32_t *thr_int;     /* w: integer threshold of the current rows */
	int16_t *thr_i16;     /* w: the same for 8-bit frames */
	uint8_t *thr_u8;      /* w: threshold + 1 of 8-bit frames, if thr_fast */
	uint16_t *thr_w16;    /* w: min(threshold, 65535) ^ 0x8000 of 16-bit frames, if thr_fast */
	int thr_fast;         /* the rows' thresholds allow the fast compare:
			       * 8-bit all in [0, 254], 16-bit all >= 0 */
	uint64_t *mask;       /* (w + 63) / 64 words: above-threshold bits of a row */
	size_t run0, n_runs;  /* the band's runs: runs[run0, run0 + n_runs) */
	size_t run_room;      /* the most the band may hold */
	size_t n_roots, comp0; /* its components: how many, the first's index */
	size_t n_foreign;     /* its runs of components rooted above it */
	int y0, y1;           /* the band's rows */
	int full;             /* the band ran out of room for runs */
	float *ring;          /* ring_cap floats: ring medians, other medians */
	struct rec_ring *ring_set; /* REC_RING_CACHE rings' offsets met so far */
	float *win;           /* REC_WIN_MAX^2: a dot's window */
};

struct rec_session {
	const calib_station *st;
	int w, h;
	size_t dot_cap;
	rec_opts o;

	/* background tiles */
	int tile, ntx, nty;
	float *tile_bg, *tile_sig;
	float *samp;          /* tile medians (the frame's noise) */
	float *thr_rows;      /* nty x w: threshold interpolated along x */
	float *bg_rows;       /* nty x w: background interpolated along x */
	int32_t *xl_ta, *xl_tb; /* w: the tiles either side of column x */
	double *xl_f;         /* w: the weight of xl_tb */
	uint16_t *zero_row;   /* w: the ambient when there is none */

	/* parallel passes: the caller's runner, one scratch per job */
	rec_runner runner;    /* run NULL: serial */
	unsigned n_work;      /* jobs per pass, 1 .. REC_MAX_JOBS */
	struct rec_work work[REC_MAX_JOBS];
	/* the frames of the run in progress (for the jobs) */
	const cvw_image *fd, *fa;

	/* components */
	struct rec_run *runs; /* n_work bands of band_cap each */
	size_t run_cap, n_runs; /* run_cap: the frame's most */
	size_t band_cap;
	int32_t *run_aux;     /* per run: its root, then a band's list (components) */
	struct rec_comp *comps;
	size_t comp_cap;
	size_t n_comps;       /* components of the frame (for the jobs) */
	double med_area;      /* their median area */
	size_t ring_cap;
	float *tmp;           /* dot_cap floats, medians over dots */
	float *dot_bg;        /* dot_cap: each dot's ring background */
	uint8_t *comp_mark;   /* dot_cap: scratch flags */
	int32_t *dot_group;   /* dot_cap: first dot of its touching group, or -1 */
	double *dot_amp;      /* dot_cap: Gaussian amplitude (groups), NaN = failed */

	/* dots */
	rec_dot *dots;
	size_t n_dots;
	rec_summary sum;

	/* spatial hash over the dots */
	int gcell, gw, gh;
	int32_t *ghead, *gnext;
	double pitch_px;      /* median nearest-neighbour distance */

	/* labelling (sessions with a calibration) */
	int rows, cols;
	size_t n_labels;
	int use_rays;         /* projector rays from the ray table (where valid) */
	double *pray;         /* n_labels x 6: projector ray origin, dir (camera frame) */
	double *pray_c;       /* n_labels x 6: the ray predictions use, camera frame */
	uint8_t *pray_c_ok;   /* n_labels */
	uint8_t *pray_ok;
	double *cray;         /* dot_cap x 6: camera ray of each dot (camera frame) */
	uint8_t *cray_ok;     /* dot_cap: cray computed */
	int32_t *label_dot;   /* n_labels: dot index or -1 */
	float *label_depth;   /* n_labels: depth of the labelled dot */
	int32_t *comp_of;     /* dot_cap: lattice component */
	float *dot_depth;     /* dot_cap */
	float *dot_miss;      /* dot_cap */
	double *dot_xyz;      /* dot_cap x 3 */
	uint32_t *queue;      /* dot_cap */
	struct rec_cand *cand;  /* dot_cap x REC_MAX_CAND */
	uint8_t *n_cand;      /* dot_cap */
	int32_t *hyp_label;   /* dot_cap: the label best_hypothesis last weighed, -1 */
	uint8_t *hyp_ok;      /* dot_cap: its verdict */
	uint8_t *flux_dirty;  /* dot_cap: a grid neighbour lost its label (flux_checks) */
	double *miss_region;  /* blocks of 8 x 8 labels: regional miss level */
	size_t marker_dot;    /* the marker's dot (for the jobs) */

	/* outputs */
	double *points;
	int32_t *labels;
	double *miss;
	uint32_t *point_dot;
	size_t n_points;
};

/* session.c: job(s, k) for every k < n, through the runner if any */
void rec_parallel(rec_session *s, rec_job_fn job, unsigned n);

/* Job k's share [*i0, *i1) of n items of a pass of n_work jobs. */
static inline void rec_share(const rec_session *s, unsigned k, size_t n,
			     size_t *i0, size_t *i1)
{
	*i0 = k * n / s->n_work;
	*i1 = (k + 1) * n / s->n_work;
}

/* The cells of the dot grid (ghead) a disc of radius r around (u, v) can reach. */
struct rec_cells {
	int x0, y0, x1, y1; /* inclusive, clipped to the grid */
};

static inline struct rec_cells rec_cells_near(const rec_session *s, double u,
					      double v, double r)
{
	struct rec_cells b;

	b.x0 = rec_ifloor((u - r) / s->gcell);
	b.x1 = rec_ifloor((u + r) / s->gcell);
	b.y0 = rec_ifloor((v - r) / s->gcell);
	b.y1 = rec_ifloor((v + r) / s->gcell);
	b.x0 = b.x0 < 0 ? 0 : b.x0;
	b.y0 = b.y0 < 0 ? 0 : b.y0;
	b.x1 = b.x1 >= s->gw ? s->gw - 1 : b.x1;
	b.y1 = b.y1 >= s->gh ? s->gh - 1 : b.y1;
	return b;
}

/* detect.c */
int rec_detect_run(rec_session *s, const cvw_image *dots,
		   const cvw_image *ambient, char *err, size_t err_len);
void rec_hash_build(rec_session *s);
/* Nearest dot to (u, v) within r px other than `skip`; -1 if none. */
int32_t rec_hash_nearest(const rec_session *s, double u, double v, double r,
			 int32_t skip, double *dist);
/* quickselect: the k-th smallest of a[0..n-1] (reorders a) */
float rec_select(float *a, size_t n, size_t k);
void rec_xlerp(rec_session *s);

/* label.c */
int rec_label_alloc(rec_session *s);
void rec_label_free(rec_session *s);
int rec_label_run(rec_session *s, char *err, size_t err_len);

#endif /* RECONSTRUCT_INTERNAL_H */
