/* tests/reconstruct: the simulator's ground truth (truth.tsv), tests only. */
#include "tests/reconstruct/truth.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int truth_read(const char *path, truth_dot **out, size_t *n, char *err,
	       size_t err_len)
{
	FILE *f = fopen(path, "r");
	char line[512];
	size_t cap = 0, k = 0, lineno = 0;
	truth_dot *t = NULL;

	*out = NULL;
	*n = 0;
	if (!f) {
		snprintf(err, err_len, "%s: %s", path, strerror(errno));
		return -errno;
	}
	while (fgets(line, sizeof(line), f)) {
		truth_dot d;

		lineno++;
		if (lineno == 1 && strstr(line, "row"))
			continue;
		if (line[0] == '#' || line[0] == '\n')
			continue;
		if (sscanf(line, "%d %d %d %lf %lf %lf %lf %lf", &d.row, &d.col,
			   &d.visible, &d.u, &d.v, &d.x, &d.y, &d.z) != 8) {
			snprintf(err, err_len, "%s:%zu: expected row col visible u v x y z",
				 path, lineno);
			free(t);
			fclose(f);
			return -EINVAL;
		}
		if (k == cap) {
			truth_dot *nt;

			cap = cap ? 2 * cap : 1024;
			nt = realloc(t, cap * sizeof(*t));
			if (!nt) {
				free(t);
				fclose(f);
				return -ENOMEM;
			}
			t = nt;
		}
		t[k++] = d;
	}
	fclose(f);
	*out = t;
	*n = k;
	return 0;
}

void truth_score_result(const truth_dot *t, size_t n_t, const rec_result *res,
			int marker_row, int marker_col, long *match,
			truth_score *sc)
{
	char *taken = calloc(n_t + 1, 1);
	double se = 0, se3 = 0;
	size_t i, j;

	memset(sc, 0, sizeof(*sc));
	for (j = 0; j < n_t; j++) {
		sc->n_visible += t[j].visible != 0;
		sc->n_subject += t[j].visible == 1;
	}
	for (i = 0; i < res->n_dots; i++) {
		const rec_dot *d = &res->dots[i];
		double best = 1.5 * 1.5;
		long bj = -1;

		for (j = 0; j < n_t; j++) {
			double du, dv;

			if (!t[j].visible)
				continue;
			du = t[j].u - d->u;
			dv = t[j].v - d->v;
			if (du * du + dv * dv < best) {
				best = du * du + dv * dv;
				bj = (long)j;
			}
		}
		if (match)
			match[i] = bj;
		if (bj < 0) {
			/* a real dot the truth calls hidden, found where it is? */
			double b2 = 0.3 * 0.3;

			for (j = 0; j < n_t; j++) {
				double du = t[j].u - d->u, dv = t[j].v - d->v;

				if (!t[j].visible && du * du + dv * dv < b2)
					break;
			}
			if (j < n_t)
				sc->n_hidden_exact++;
			else
				sc->n_false++;
			continue;
		}
		if (!taken[bj]) {
			taken[bj] = 1;
			sc->n_found++;
			se += best;
			if (sqrt(best) > sc->centroid_max)
				sc->centroid_max = sqrt(best);
		} else {
			sc->n_false++; /* a second detection of one dot */
		}
		if (d->marker && t[bj].row == marker_row && t[bj].col == marker_col)
			sc->marker_ok = 1;
		if (d->point >= 0) {
			const double *p = res->points + 3 * d->point;
			double e2;

			sc->n_points++;
			if (t[bj].row != d->row || t[bj].col != d->col) {
				sc->n_mislabel++;
				fprintf(stderr, "mislabel: dot %zu at (%.2f, %.2f) labelled (%d, %d), truth (%d, %d) visible %d\n",
					i, d->u, d->v, d->row, d->col, t[bj].row,
					t[bj].col, t[bj].visible);
				continue;
			}
			if (t[bj].visible == 2) {
				sc->n_wall_points++;
				continue;
			}
			e2 = (p[0] - t[bj].x) * (p[0] - t[bj].x) +
			     (p[1] - t[bj].y) * (p[1] - t[bj].y) +
			     (p[2] - t[bj].z) * (p[2] - t[bj].z);
			se3 += e2;
			sc->mean_err[0] += p[0] - t[bj].x;
			sc->mean_err[1] += p[1] - t[bj].y;
			sc->mean_err[2] += p[2] - t[bj].z;
			if (sqrt(e2) > sc->max_3d)
				sc->max_3d = sqrt(e2);
			sc->n_subject_points++;
		}
	}
	sc->centroid_rms = sc->n_found ? sqrt(se / sc->n_found) : 0;
	sc->rms_3d = sc->n_subject_points ? sqrt(se3 / sc->n_subject_points) : 0;
	for (j = 0; j < 3 && sc->n_subject_points; j++)
		sc->mean_err[j] /= sc->n_subject_points;
	free(taken);
}
