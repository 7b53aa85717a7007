/*
 * capture/trigger.c: the foot switch, a libgpiod 1.6 edge-event line,
 * with debounce.
 */
#include <errno.h>
#include <gpiod.h>
#include <limits.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include "capture/internal.h"

struct cap_trigger {
	struct gpiod_chip *chip;
	struct gpiod_line *line;
	cap_debounce deb;
	int epfd, tfd;
	char label[96];
	char err[CAP_ERR_LEN];
};

void cap_debounce_init(cap_debounce *d, int debounce_ms)
{
	d->window_ns = (int64_t)(debounce_ms < 0 ? 0 : debounce_ms) * 1000000;
	d->last_edge_ns = INT64_MIN;
	d->pressed = 0;
	d->raw = 0;
}

int cap_debounce_feed(cap_debounce *d, int64_t t_ns, int pressed)
{
	int accepted = 0;

	pressed = !!pressed;
	if (d->last_edge_ns == INT64_MIN || t_ns - d->last_edge_ns >= d->window_ns) {
		/* The level before this edge was stable for the window: it is
		 * the debounced state (a press hidden in bounce is found here). */
		if (d->raw && !d->pressed)
			accepted = 1;
		d->pressed = d->raw;
		/* This edge follows a quiet line: it takes effect at once. */
		if (pressed && !d->pressed)
			accepted = 1;
		d->pressed = pressed;
	}
	d->raw = pressed;
	if (d->last_edge_ns == INT64_MIN || t_ns > d->last_edge_ns)
		d->last_edge_ns = t_ns;
	return accepted;
}

int cap_debounce_settle(cap_debounce *d, int64_t now_ns)
{
	int accepted;

	if (d->raw == d->pressed || d->last_edge_ns == INT64_MIN ||
	    now_ns - d->last_edge_ns < d->window_ns)
		return 0;
	accepted = d->raw && !d->pressed;
	d->pressed = d->raw;
	return accepted;
}

int64_t cap_debounce_deadline_ns(const cap_debounce *d)
{
	if (d->raw == d->pressed || d->last_edge_ns == INT64_MIN)
		return -1;
	return d->last_edge_ns + d->window_ns;
}

int cap_trigger_open(const cap_trigger_config *cfg, cap_trigger **out,
		     char *err, size_t err_len)
{
	cap_trigger *t;
	int rc;
	struct gpiod_line_request_config rq = {
		.consumer = cfg->consumer ? cfg->consumer : "station",
		.request_type = GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES,
		.flags = cfg->active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0,
	};

	*out = NULL;
	if (!cfg->chip || !*cfg->chip) {
		cap_errf(err, err_len, "trigger: no GPIO chip given");
		return -EINVAL;
	}
	if (cfg->debounce_ms < 0 || cfg->debounce_ms > 1000) {
		cap_errf(err, err_len, "trigger: debounce_ms %d not in 0..1000",
			 cfg->debounce_ms);
		return -EINVAL;
	}
	t = calloc(1, sizeof(*t));
	if (!t) {
		cap_errf(err, err_len, "trigger: out of memory");
		return -ENOMEM;
	}
	snprintf(t->label, sizeof(t->label), "%s line %u", cfg->chip, cfg->line);
	cap_debounce_init(&t->deb, cfg->debounce_ms);
	t->chip = gpiod_chip_open_lookup(cfg->chip);
	if (!t->chip) {
		rc = -errno;
		cap_errf(err, err_len, "trigger %s: gpiod_chip_open_lookup: %s",
			 t->label, strerror(errno));
		goto err_free;
	}
	if (cfg->line >= gpiod_chip_num_lines(t->chip)) {
		cap_errf(err, err_len, "trigger %s: chip %s has %u lines",
			 t->label, gpiod_chip_name(t->chip),
			 gpiod_chip_num_lines(t->chip));
		rc = -EINVAL;
		goto err_chip;
	}
	t->line = gpiod_chip_get_line(t->chip, cfg->line);
	if (!t->line || gpiod_line_request(t->line, &rq, 0) < 0) {
		rc = -errno;
		cap_errf(err, err_len,
			 "trigger %s: gpiod_line_request_both_edges_events: %s",
			 t->label, strerror(errno));
		goto err_chip;
	}
	/* Start from the line's current level, so a held switch is no press. */
	rc = gpiod_line_get_value(t->line);
	t->deb.pressed = t->deb.raw = rc > 0;
	t->tfd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
	t->epfd = epoll_create1(EPOLL_CLOEXEC);
	if (t->tfd < 0 || t->epfd < 0) {
		rc = -errno;
		cap_errf(err, err_len, "trigger %s: timerfd/epoll: %s", t->label,
			 strerror(errno));
		goto err_fds;
	}
	{
		struct epoll_event ev = { .events = EPOLLIN };
		ev.data.fd = gpiod_line_event_get_fd(t->line);
		if (epoll_ctl(t->epfd, EPOLL_CTL_ADD, ev.data.fd, &ev) < 0)
			goto err_epoll;
		ev.data.fd = t->tfd;
		if (epoll_ctl(t->epfd, EPOLL_CTL_ADD, t->tfd, &ev) < 0)
			goto err_epoll;
	}
	*out = t;
	return 0;

err_epoll:
	rc = -errno;
	cap_errf(err, err_len, "trigger %s: epoll_ctl: %s", t->label, strerror(errno));
err_fds:
	if (t->tfd >= 0)
		close(t->tfd);
	if (t->epfd >= 0)
		close(t->epfd);
	gpiod_line_release(t->line);
err_chip:
	gpiod_chip_close(t->chip);
err_free:
	free(t);
	return rc;
}

void cap_trigger_close(cap_trigger *t)
{
	if (!t)
		return;
	close(t->epfd);
	close(t->tfd);
	gpiod_line_release(t->line);
	gpiod_chip_close(t->chip);
	free(t);
}

int cap_trigger_fd(const cap_trigger *t)
{
	return t->epfd;
}

static int64_t mono_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int cap_trigger_read(cap_trigger *t, int64_t *press_ns)
{
	struct gpiod_line_event ev[16];
	int fd = gpiod_line_event_get_fd(t->line);
	int found = 0;

	for (;;) {
		struct pollfd pfd = { .fd = fd, .events = POLLIN };
		int n = poll(&pfd, 1, 0);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			snprintf(t->err, sizeof(t->err), "trigger %s: poll: %s",
				 t->label, strerror(errno));
			return -errno;
		}
		if (n == 0)
			break;
		n = gpiod_line_event_read_fd_multiple(fd, ev, 16);
		if (n < 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			snprintf(t->err, sizeof(t->err),
				 "trigger %s: gpiod_line_event_read: %s",
				 t->label, strerror(errno));
			return -errno;
		}
		for (int i = 0; i < n; i++) {
			int64_t ts = (int64_t)ev[i].ts.tv_sec * 1000000000 +
				     ev[i].ts.tv_nsec;
			/* Rising = logically active (active_low is applied
			 * by the kernel to the event type). */
			int pressed = ev[i].event_type ==
				      GPIOD_LINE_EVENT_RISING_EDGE;
			if (cap_debounce_feed(&t->deb, ts, pressed) && !found) {
				found = 1;
				*press_ns = ts;
			}
		}
	}
	/* The level now is what the bounce left. */
	int level = gpiod_line_get_value(t->line);
	if (level >= 0)
		t->deb.raw = level;
	int64_t now = mono_ns();
	if (cap_debounce_settle(&t->deb, now) && !found) {
		found = 1;
		*press_ns = now;
	}
	/* Wake the owner's poll when the bounce will have settled. */
	uint64_t expirations;
	ssize_t rd = read(t->tfd, &expirations, sizeof(expirations));
	(void)rd;
	int64_t dl = cap_debounce_deadline_ns(&t->deb);
	struct itimerspec its = { { 0, 0 }, { 0, 0 } };
	if (dl >= 0) {
		if (dl <= now)
			dl = now + 1000000;
		its.it_value.tv_sec = dl / 1000000000;
		its.it_value.tv_nsec = dl % 1000000000;
	}
	if (timerfd_settime(t->tfd, TFD_TIMER_ABSTIME, &its, NULL) < 0) {
		snprintf(t->err, sizeof(t->err), "trigger %s: timerfd_settime: %s",
			 t->label, strerror(errno));
		return -errno;
	}
	return found;
}

const char *cap_trigger_error(const cap_trigger *t)
{
	return t ? t->err : "no trigger";
}
