/*
 * A small pool of worker threads for the compute modules' parallel passes
 * (the modules start no thread; the station lends them its cores). One
 * pass at a time: st_pool_run hands out job indices, runs some on the
 * calling thread too, and returns when every job has returned.
 */
#ifndef STATION_POOL_H
#define STATION_POOL_H

#include "reconstruct/reconstruct.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct st_pool st_pool;

/*
 * A pool of n_threads in all, the caller included (so n_threads - 1 new
 * threads); n_threads 0 means one per online core, at most 8. Returns 0
 * and *out, -ENOMEM, or -errno of pthread_create. A pool of 1 runs
 * everything on the caller.
 */
int st_pool_new(unsigned n_threads, st_pool **out);
/* Stops and joins the threads. Accepts NULL. */
void st_pool_free(st_pool *p);
unsigned st_pool_size(const st_pool *p);

/*
 * job(arg, k) for every k < n, on the pool's threads and the caller's;
 * returns when all have returned. Not reentrant: one caller at a time.
 */
void st_pool_run(st_pool *p, rec_job_fn job, void *arg, unsigned n);

/* The pool as a reconstruction session's runner (rec_session_set_runner). */
rec_runner st_pool_runner(st_pool *p);

#ifdef __cplusplus
}
#endif

#endif /* STATION_POOL_H */
