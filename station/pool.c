/*
 * The worker pool (pool.h). A pass is published under the mutex with a
 * new generation number; workers take job indices from the shared counter
 * until none is left, and the caller takes jobs as well, so it never
 * waits for a thread that has nothing to do. Between passes a worker
 * waits awake for a while (SPIN_NS) before it sleeps on the condition
 * variable, and so does the caller for the last jobs: a reconstruction's
 * passes follow each other within a millisecond or two, and waking a
 * sleeping thread costs as much as a short pass.
 */
#include "station/pool.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define POOL_MAX 8
/* how long a thread waits awake for the next pass, or the last job (ns):
 * a reconstruction's serial stretches between passes (the lattice growth)
 * last up to about 1.5 ms, and waking a sleeping thread takes 30-130 us */
#define SPIN_NS 3000000L

struct st_pool {
	pthread_mutex_t mu;
	pthread_cond_t wake; /* a new pass, or stop */
	pthread_cond_t done; /* the pass's last job returned */
	unsigned n_threads;  /* the caller included */
	unsigned n_started;  /* threads created */
	pthread_t th[POOL_MAX];

	/* the pass in progress (written under mu; gen and n_done also read
	 * without it while waiting awake) */
	atomic_ulong gen;
	atomic_uint n_done;
	rec_job_fn job;
	void *arg;
	unsigned n_jobs, next;
	unsigned sleepers;   /* workers in pthread_cond_wait */
	int caller_sleeps;   /* the caller in pthread_cond_wait */
	atomic_int stop;
};

static long now_ns(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec * 1000000000L + t.tv_nsec;
}

static inline void relax(void)
{
#if defined(__SSE2__)
	_mm_pause();
#endif
}

/*
 * Waits awake, up to SPIN_NS, for *gen to leave `seen` (or stop); 1 if it
 * did. A pass's jobs take tens of microseconds to a few milliseconds, and
 * a sleeping thread takes as long as the shortest of them to wake.
 */
static int spin_gen(st_pool *p, unsigned long seen)
{
	long t0 = 0;
	unsigned k;

	for (k = 0;; k++) {
		if (atomic_load_explicit(&p->gen, memory_order_acquire) != seen ||
		    atomic_load_explicit(&p->stop, memory_order_relaxed))
			return 1;
		relax();
		if ((k & 63) == 0) {
			long t = now_ns();

			if (!t0)
				t0 = t;
			else if (t - t0 > SPIN_NS)
				return 0;
		}
	}
}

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
		if (atomic_fetch_add_explicit(&p->n_done, 1, memory_order_release) + 1 ==
			    p->n_jobs &&
		    p->caller_sleeps)
			pthread_cond_signal(&p->done);
	}
}

static void *worker(void *arg)
{
	st_pool *p = arg;
	unsigned long seen = 0;

	for (;;) {
		spin_gen(p, seen);
		pthread_mutex_lock(&p->mu);
		while (!atomic_load(&p->stop) && atomic_load(&p->gen) == seen) {
			p->sleepers++;
			pthread_cond_wait(&p->wake, &p->mu);
			p->sleepers--;
		}
		if (atomic_load(&p->stop)) {
			pthread_mutex_unlock(&p->mu);
			break;
		}
		seen = atomic_load(&p->gen);
		take_jobs(p);
		pthread_mutex_unlock(&p->mu);
	}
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
	atomic_store(&p->stop, 1);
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
	atomic_store_explicit(&p->n_done, 0, memory_order_relaxed);
	atomic_fetch_add_explicit(&p->gen, 1, memory_order_release);
	if (p->sleepers)
		pthread_cond_broadcast(&p->wake);
	take_jobs(p);
	while (atomic_load(&p->n_done) < p->n_jobs) {
		/* the others' last jobs: awake a while, then asleep */
		long t0 = now_ns();

		pthread_mutex_unlock(&p->mu);
		while (atomic_load_explicit(&p->n_done, memory_order_acquire) < n &&
		       now_ns() - t0 < SPIN_NS)
			relax();
		pthread_mutex_lock(&p->mu);
		if (atomic_load(&p->n_done) < p->n_jobs) {
			p->caller_sleeps = 1;
			pthread_cond_wait(&p->done, &p->mu);
			p->caller_sleeps = 0;
		}
	}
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
