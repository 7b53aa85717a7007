/*
 * The worker pool (pool.h). A pass is published under the mutex with a
 * new generation number; workers wake on the condition variable, take job
 * indices from the shared counter until none is left, and the last one
 * to finish a job signals the caller. The caller takes jobs as well, so
 * a pass costs one wake-up of the other threads and never waits for a
 * thread that has nothing to do.
 */
#include "station/pool.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define POOL_MAX 8

struct st_pool {
	pthread_mutex_t mu;
	pthread_cond_t wake; /* a new pass, or stop */
	pthread_cond_t done; /* the pass's last job returned */
	unsigned n_threads;  /* the caller included */
	unsigned n_started;  /* threads created */
	pthread_t th[POOL_MAX];

	/* the pass in progress (under mu) */
	unsigned long gen;
	rec_job_fn job;
	void *arg;
	unsigned n_jobs, next, n_done;
	int stop;
};

/* Takes and runs jobs of the current pass until none is left; mu held. */
static void take_jobs(st_pool *p)
{
	while (p->next < p->n_jobs) {
		unsigned k = p->next++;
		rec_job_fn job = p->job;
		void *arg = p->arg;

		pthread_mutex_unlock(&p->mu);
		job(arg, k);
		pthread_mutex_lock(&p->mu);
		if (++p->n_done == p->n_jobs)
			pthread_cond_signal(&p->done);
	}
}

static void *worker(void *arg)
{
	st_pool *p = arg;
	unsigned long seen = 0;

	pthread_mutex_lock(&p->mu);
	for (;;) {
		while (!p->stop && p->gen == seen)
			pthread_cond_wait(&p->wake, &p->mu);
		if (p->stop)
			break;
		seen = p->gen;
		take_jobs(p);
	}
	pthread_mutex_unlock(&p->mu);
	return NULL;
}

int st_pool_new(unsigned n_threads, st_pool **out)
{
	st_pool *p;
	unsigned k;
	int ret;

	*out = NULL;
	if (n_threads == 0) {
		long c = sysconf(_SC_NPROCESSORS_ONLN);

		n_threads = c < 1 ? 1 : c > POOL_MAX ? POOL_MAX : (unsigned)c;
	}
	if (n_threads > POOL_MAX)
		n_threads = POOL_MAX;
	p = calloc(1, sizeof(*p));
	if (!p)
		return -ENOMEM;
	p->n_threads = n_threads;
	if (pthread_mutex_init(&p->mu, NULL)) {
		free(p);
		return -ENOMEM;
	}
	if (pthread_cond_init(&p->wake, NULL)) {
		pthread_mutex_destroy(&p->mu);
		free(p);
		return -ENOMEM;
	}
	if (pthread_cond_init(&p->done, NULL)) {
		pthread_cond_destroy(&p->wake);
		pthread_mutex_destroy(&p->mu);
		free(p);
		return -ENOMEM;
	}
	for (k = 1; k < n_threads; k++) {
		ret = pthread_create(&p->th[k - 1], NULL, worker, p);
		if (ret) {
			st_pool_free(p);
			return -ret;
		}
		p->n_started++;
	}
	*out = p;
	return 0;
}

void st_pool_free(st_pool *p)
{
	unsigned k;

	if (!p)
		return;
	pthread_mutex_lock(&p->mu);
	p->stop = 1;
	pthread_cond_broadcast(&p->wake);
	pthread_mutex_unlock(&p->mu);
	for (k = 0; k < p->n_started; k++)
		pthread_join(p->th[k], NULL);
	pthread_cond_destroy(&p->done);
	pthread_cond_destroy(&p->wake);
	pthread_mutex_destroy(&p->mu);
	free(p);
}

unsigned st_pool_size(const st_pool *p)
{
	return p ? p->n_threads : 1;
}

void st_pool_run(st_pool *p, rec_job_fn job, void *arg, unsigned n)
{
	unsigned k;

	if (!p || p->n_started == 0 || n < 2) {
		for (k = 0; k < n; k++)
			job(arg, k);
		return;
	}
	pthread_mutex_lock(&p->mu);
	p->job = job;
	p->arg = arg;
	p->n_jobs = n;
	p->next = 0;
	p->n_done = 0;
	p->gen++;
	pthread_cond_broadcast(&p->wake);
	take_jobs(p);
	while (p->n_done < p->n_jobs)
		pthread_cond_wait(&p->done, &p->mu);
	pthread_mutex_unlock(&p->mu);
}

static void pool_run(void *ctx, rec_job_fn job, void *arg, unsigned n)
{
	st_pool_run(ctx, job, arg, n);
}

rec_runner st_pool_runner(st_pool *p)
{
	rec_runner r;

	memset(&r, 0, sizeof(r));
	r.run = pool_run;
	r.ctx = p;
	r.n_workers = st_pool_size(p);
	return r;
}
