/*
 * capture/projector.c: the dot projector on a libgpiod 1.6 output line,
 * or simulated. Max-on enforcement (deadline checks, a watchdog thread
 * with the real clock), a registry of open projectors for the
 * async-signal-safe emergency switch-off and the atexit() handler.
 */
#include <errno.h>
#include <gpiod.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "capture/internal.h"

#define HIST_LEN 256
#define REG_SLOTS 16

struct cap_projector {
	enum cap_projector_backend backend;
	struct gpiod_chip *chip;
	struct gpiod_line *line;
	int sim_fd;
	const cap_clock *clock;
	int real_clock;
	int64_t max_on_ns;
	char label[96];

	pthread_mutex_t mu;
	pthread_cond_t cond;
	pthread_t thread;
	int have_thread;
	int quit;

	int on;
	int64_t deadline;
	int forced_unacked;   /* set(1) refused until the owner switches off */
	int forced_unreported; /* cap_projector_check reports it once */
	cap_projector_switch hist[HIST_LEN];
	size_t n_hist; /* total recorded */
	int slot;
	char err[CAP_ERR_LEN];
};

/*
 * The registry: the one global of this module, read by
 * cap_projector_emergency_off() from signal handlers. A slot is claimed
 * (FREE -> BUSY) by open, published (-> LIVE) once the line is usable,
 * and withdrawn (-> BUSY -> FREE) before the line is released.
 */
enum { SLOT_FREE, SLOT_BUSY, SLOT_LIVE };
static struct {
	atomic_int state;
	struct gpiod_line *_Atomic line;
	atomic_int sim_fd;
} registry[REG_SLOTS];
static pthread_once_t atexit_once = PTHREAD_ONCE_INIT;

static void sim_write(int fd, int on)
{
	if (fd >= 0) {
		ssize_t n = pwrite(fd, on ? "1" : "0", 1, 0);
		(void)n;
	}
}

void cap_projector_emergency_off(void)
{
	int saved = errno;

	for (int i = 0; i < REG_SLOTS; i++) {
		if (atomic_load(&registry[i].state) != SLOT_LIVE)
			continue;
		struct gpiod_line *line = atomic_load(&registry[i].line);
		if (line)
			gpiod_line_set_value(line, 0); /* one ioctl, no allocation */
		sim_write(atomic_load(&registry[i].sim_fd), 0);
	}
	errno = saved;
}

static void atexit_off(void)
{
	cap_projector_emergency_off();
}

static void register_atexit(void)
{
	atexit(atexit_off);
}

static int registry_claim(void)
{
	for (int i = 0; i < REG_SLOTS; i++) {
		int expect = SLOT_FREE;
		if (atomic_compare_exchange_strong(&registry[i].state, &expect,
						   SLOT_BUSY))
			return i;
	}
	return -1;
}

static void line_write(cap_projector *p, int on)
{
	if (p->backend == CAP_PROJECTOR_GPIOD) {
		if (gpiod_line_set_value(p->line, on) < 0)
			snprintf(p->err, sizeof(p->err),
				 "projector %s: gpiod_line_set_value(%d): %s",
				 p->label, on, strerror(errno));
	} else {
		sim_write(p->sim_fd, on);
	}
}

static void record(cap_projector *p, int64_t t, int on, int forced)
{
	cap_projector_switch *s = &p->hist[p->n_hist % HIST_LEN];

	s->t_ns = t;
	s->on = on;
	s->forced = forced;
	p->n_hist++;
}

/* With p->mu held: switch off if the deadline has passed. */
static void enforce_locked(cap_projector *p)
{
	int64_t now, t;

	if (!p->on)
		return;
	now = cap_clock_now(p->clock);
	if (now < p->deadline)
		return;
	line_write(p, 0);
	/* With an injected clock there is no watchdog thread: a virtual one
	 * would have fired at the deadline, so that is the switch time. */
	t = p->real_clock ? now : p->deadline;
	p->on = 0;
	p->deadline = -1;
	p->forced_unacked = 1;
	p->forced_unreported = 1;
	record(p, t, 0, 1);
	snprintf(p->err, sizeof(p->err),
		 "projector %s: on for %lld ms, max_on_ms %lld reached: forced off",
		 p->label, (long long)((t - p->hist[(p->n_hist - 2) % HIST_LEN].t_ns) / 1000000),
		 (long long)(p->max_on_ns / 1000000));
}

static void *watchdog(void *arg)
{
	cap_projector *p = arg;

	pthread_mutex_lock(&p->mu);
	while (!p->quit) {
		if (p->on) {
			struct timespec ts;
			ts.tv_sec = p->deadline / 1000000000;
			ts.tv_nsec = p->deadline % 1000000000;
			pthread_cond_timedwait(&p->cond, &p->mu, &ts);
			enforce_locked(p);
		} else {
			pthread_cond_wait(&p->cond, &p->mu);
		}
	}
	pthread_mutex_unlock(&p->mu);
	return NULL;
}

int cap_projector_open(const cap_projector_config *cfg, cap_projector **out,
		       char *err, size_t err_len)
{
	cap_projector *p;
	pthread_condattr_t ca;
	const char *consumer;
	int rc;

	*out = NULL;
	if (cfg->max_on_ms < 1 || cfg->max_on_ms > 60000) {
		cap_errf(err, err_len, "projector: max_on_ms %d not in 1..60000",
			 cfg->max_on_ms);
		return -EINVAL;
	}
	if (cfg->backend != CAP_PROJECTOR_GPIOD &&
	    cfg->backend != CAP_PROJECTOR_SIM) {
		cap_errf(err, err_len, "projector: unknown backend %d",
			 (int)cfg->backend);
		return -EINVAL;
	}
	if (cfg->backend == CAP_PROJECTOR_GPIOD && (!cfg->chip || !*cfg->chip)) {
		cap_errf(err, err_len, "projector: no GPIO chip given");
		return -EINVAL;
	}
	p = calloc(1, sizeof(*p));
	if (!p) {
		cap_errf(err, err_len, "projector: out of memory");
		return -ENOMEM;
	}
	p->backend = cfg->backend;
	p->sim_fd = cfg->backend == CAP_PROJECTOR_SIM ? cfg->sim_state_fd : -1;
	p->clock = cfg->clock ? cfg->clock : cap_clock_monotonic();
	p->real_clock = cap_clock_is_real(p->clock);
	p->max_on_ns = (int64_t)cfg->max_on_ms * 1000000;
	p->deadline = -1;
	consumer = cfg->consumer ? cfg->consumer : "station";
	if (p->backend == CAP_PROJECTOR_GPIOD)
		snprintf(p->label, sizeof(p->label), "%s line %u", cfg->chip,
			 cfg->line);
	else
		snprintf(p->label, sizeof(p->label), "simulated");

	p->slot = registry_claim();
	if (p->slot < 0) {
		cap_errf(err, err_len, "projector %s: more than %d projectors open",
			 p->label, REG_SLOTS);
		rc = -EMFILE;
		goto err_free;
	}
	pthread_once(&atexit_once, register_atexit);

	if (p->backend == CAP_PROJECTOR_GPIOD) {
		struct gpiod_line_request_config rq = {
			.consumer = consumer,
			.request_type = GPIOD_LINE_REQUEST_DIRECTION_OUTPUT,
			.flags = cfg->active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0,
		};
		p->chip = gpiod_chip_open_lookup(cfg->chip);
		if (!p->chip) {
			rc = -errno;
			cap_errf(err, err_len, "projector %s: gpiod_chip_open_lookup: %s",
				 p->label, strerror(errno));
			goto err_unclaim;
		}
		if (cfg->line >= gpiod_chip_num_lines(p->chip)) {
			cap_errf(err, err_len,
				 "projector %s: chip %s has %u lines (0..%u)",
				 p->label, gpiod_chip_name(p->chip),
				 gpiod_chip_num_lines(p->chip),
				 gpiod_chip_num_lines(p->chip) - 1);
			rc = -EINVAL;
			goto err_chip;
		}
		p->line = gpiod_chip_get_line(p->chip, cfg->line);
		if (!p->line) {
			rc = -errno;
			cap_errf(err, err_len, "projector %s: gpiod_chip_get_line: %s",
				 p->label, strerror(errno));
			goto err_chip;
		}
		if (gpiod_line_request(p->line, &rq, 0) < 0) {
			rc = -errno;
			const char *user = gpiod_line_consumer(p->line);
			cap_errf(err, err_len,
				 "projector %s: gpiod_line_request_output: %s%s%s",
				 p->label, strerror(errno),
				 user ? ", line used by " : "", user ? user : "");
			goto err_chip;
		}
		atomic_store(&registry[p->slot].line, p->line);
		atomic_store(&registry[p->slot].sim_fd, -1);
	} else {
		atomic_store(&registry[p->slot].line, NULL);
		atomic_store(&registry[p->slot].sim_fd, p->sim_fd);
		sim_write(p->sim_fd, 0);
	}

	pthread_condattr_init(&ca);
	pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
	pthread_cond_init(&p->cond, &ca);
	pthread_condattr_destroy(&ca);
	pthread_mutex_init(&p->mu, NULL);
	record(p, cap_clock_now(p->clock), 0, 0);
	if (p->real_clock) {
		rc = -pthread_create(&p->thread, NULL, watchdog, p);
		if (rc) {
			cap_errf(err, err_len, "projector %s: watchdog thread: %s",
				 p->label, strerror(-rc));
			goto err_sync;
		}
		p->have_thread = 1;
	}
	atomic_store(&registry[p->slot].state, SLOT_LIVE);
	*out = p;
	return 0;

err_sync:
	pthread_mutex_destroy(&p->mu);
	pthread_cond_destroy(&p->cond);
	if (p->line)
		gpiod_line_release(p->line);
err_chip:
	if (p->chip)
		gpiod_chip_close(p->chip);
err_unclaim:
	atomic_store(&registry[p->slot].line, NULL);
	atomic_store(&registry[p->slot].sim_fd, -1);
	atomic_store(&registry[p->slot].state, SLOT_FREE);
err_free:
	free(p);
	return rc;
}

void cap_projector_close(cap_projector *p)
{
	sigset_t all, old;

	if (!p)
		return;
	pthread_mutex_lock(&p->mu);
	if (p->on)
		record(p, cap_clock_now(p->clock), 0, 0);
	p->on = 0;
	line_write(p, 0);
	p->quit = 1;
	pthread_cond_broadcast(&p->cond);
	pthread_mutex_unlock(&p->mu);
	if (p->have_thread)
		pthread_join(p->thread, NULL);

	/* Withdraw from the registry with signals blocked, so that no handler
	 * of this thread uses the line while it is released. */
	sigfillset(&all);
	pthread_sigmask(SIG_BLOCK, &all, &old);
	atomic_store(&registry[p->slot].state, SLOT_BUSY);
	atomic_store(&registry[p->slot].line, NULL);
	atomic_store(&registry[p->slot].sim_fd, -1);
	if (p->line)
		gpiod_line_release(p->line);
	if (p->chip)
		gpiod_chip_close(p->chip);
	atomic_store(&registry[p->slot].state, SLOT_FREE);
	pthread_sigmask(SIG_SETMASK, &old, NULL);

	pthread_mutex_destroy(&p->mu);
	pthread_cond_destroy(&p->cond);
	free(p);
}

int cap_projector_set(cap_projector *p, int on)
{
	int rc = 0;

	on = !!on;
	pthread_mutex_lock(&p->mu);
	enforce_locked(p);
	if (!on) {
		p->forced_unacked = 0;
		if (p->on) {
			p->on = 0;
			p->deadline = -1;
			line_write(p, 0);
			record(p, cap_clock_now(p->clock), 0, 0);
		} else {
			line_write(p, 0); /* make sure, it costs one ioctl */
		}
	} else if (p->forced_unacked) {
		snprintf(p->err, sizeof(p->err),
			 "projector %s: forced off after max_on_ms; switch off before switching on again",
			 p->label);
		rc = CAP_E_MAXON;
	} else if (!p->on) {
		int64_t now = cap_clock_now(p->clock);
		if (p->backend == CAP_PROJECTOR_GPIOD &&
		    gpiod_line_set_value(p->line, 1) < 0) {
			rc = -errno;
			snprintf(p->err, sizeof(p->err),
				 "projector %s: gpiod_line_set_value(1): %s",
				 p->label, strerror(errno));
			line_write(p, 0);
		} else {
			if (p->backend == CAP_PROJECTOR_SIM)
				sim_write(p->sim_fd, 1);
			p->on = 1;
			p->deadline = now + p->max_on_ns;
			record(p, now, 1, 0);
			pthread_cond_broadcast(&p->cond);
		}
	}
	pthread_mutex_unlock(&p->mu);
	return rc;
}

int cap_projector_get(cap_projector *p)
{
	int on;

	pthread_mutex_lock(&p->mu);
	enforce_locked(p);
	on = p->on;
	pthread_mutex_unlock(&p->mu);
	return on;
}

int cap_projector_check(cap_projector *p)
{
	int rc = 0;

	pthread_mutex_lock(&p->mu);
	enforce_locked(p);
	if (p->forced_unreported) {
		p->forced_unreported = 0;
		rc = CAP_E_MAXON;
	}
	pthread_mutex_unlock(&p->mu);
	return rc;
}

int64_t cap_projector_last_switch_ns(const cap_projector *p)
{
	cap_projector *q = (cap_projector *)p;
	int64_t t;

	pthread_mutex_lock(&q->mu);
	t = q->n_hist > 1 ? q->hist[(q->n_hist - 1) % HIST_LEN].t_ns : -1;
	pthread_mutex_unlock(&q->mu);
	return t;
}

int64_t cap_projector_deadline_ns(const cap_projector *p)
{
	cap_projector *q = (cap_projector *)p;
	int64_t t;

	pthread_mutex_lock(&q->mu);
	t = q->on ? q->deadline : -1;
	pthread_mutex_unlock(&q->mu);
	return t;
}

double cap_projector_on_fraction(const cap_projector *p, int64_t t0,
				 int64_t t1)
{
	cap_projector *q = (cap_projector *)p;
	size_t first, i;
	int state = 0;
	int64_t on_ns = 0, cur;
	double f;

	pthread_mutex_lock(&q->mu);
	first = q->n_hist > HIST_LEN ? q->n_hist - HIST_LEN : 0;
	/* State at t0: the last switch at or before t0. */
	for (i = first; i < q->n_hist; i++) {
		const cap_projector_switch *s = &q->hist[i % HIST_LEN];
		if (s->t_ns > t0)
			break;
		state = s->on;
	}
	if (t1 <= t0) {
		pthread_mutex_unlock(&q->mu);
		return state;
	}
	cur = t0;
	for (; i < q->n_hist; i++) {
		const cap_projector_switch *s = &q->hist[i % HIST_LEN];
		if (s->t_ns >= t1)
			break;
		if (state)
			on_ns += s->t_ns - cur;
		cur = s->t_ns;
		state = s->on;
	}
	if (state)
		on_ns += t1 - cur;
	pthread_mutex_unlock(&q->mu);
	f = (double)on_ns / (double)(t1 - t0);
	return f < 0 ? 0 : f > 1 ? 1 : f;
}

size_t cap_projector_history(const cap_projector *p, cap_projector_switch *out,
			     size_t n)
{
	cap_projector *q = (cap_projector *)p;
	size_t first, total, k = 0;

	pthread_mutex_lock(&q->mu);
	total = q->n_hist;
	first = total > HIST_LEN ? total - HIST_LEN : 0;
	for (size_t i = first; i < total && k < n; i++)
		out[k++] = q->hist[i % HIST_LEN];
	pthread_mutex_unlock(&q->mu);
	return total;
}

const char *cap_projector_error(const cap_projector *p)
{
	return p ? p->err : "no projector";
}
