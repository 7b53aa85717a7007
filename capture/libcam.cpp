/*
 * capture/libcam.cpp: the libcamera 0.0.3 backend behind capture/libcam.h.
 * Camera manager (one per process, shared), configuration (Raw role if it
 * offers a grey format, else Viewfinder), FrameBufferAllocator, requests
 * recycled from start to stop, completion through an eventfd so the C side
 * can poll, controls AeEnable off / ExposureTime / AnalogueGain. Every
 * extern "C" function catches every exception.
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <libcamera/libcamera.h>

#include "capture/libcam.h"

using namespace libcamera;

namespace {

std::mutex manager_mu;
std::unique_ptr<CameraManager> manager;
int manager_users;

int manager_get(std::string &why)
{
	std::lock_guard<std::mutex> lock(manager_mu);
	if (!manager_users) {
		auto m = std::make_unique<CameraManager>();
		int rc = m->start();
		if (rc) {
			why = std::string("CameraManager::start: ") + strerror(-rc);
			return rc;
		}
		manager = std::move(m);
	}
	manager_users++;
	return 0;
}

void manager_put()
{
	std::lock_guard<std::mutex> lock(manager_mu);
	if (--manager_users == 0) {
		manager->stop();
		manager.reset();
	}
}

struct Mapping {
	void *addr = MAP_FAILED;
	size_t len = 0;
	size_t offset = 0; /* of plane 0 within the mapping */
};

} /* namespace */

struct cap_lc {
	std::shared_ptr<Camera> camera;
	std::unique_ptr<CameraConfiguration> config;
	std::unique_ptr<FrameBufferAllocator> allocator;
	Stream *stream = nullptr;
	std::vector<std::unique_ptr<Request>> requests;
	std::vector<Mapping> maps; /* per buffer */
	std::mutex mu;
	std::deque<Request *> done;
	Request *held = nullptr;
	bool running = false, acquired = false, have_manager = false;
	std::atomic<bool> gone{ false }; /* set from libcamera's thread */
	int efd = -1;
	cap_lc_config cfg{};
	std::string id_str;
	ControlList pending;
	cap_lc_info info{};
	char err[256] = "no error";

	void completed(Request *r)
	{
		if (r->status() == Request::RequestCancelled)
			return;
		{
			std::lock_guard<std::mutex> lock(mu);
			done.push_back(r);
		}
		uint64_t one = 1;
		ssize_t n = write(efd, &one, sizeof(one));
		(void)n;
	}

	void disconnect()
	{
		gone = true;
		uint64_t one = 1;
		ssize_t n = write(efd, &one, sizeof(one));
		(void)n;
	}
};

static void set_err(cap_lc *lc, const char *fmt, const char *a, const char *b)
{
	snprintf(lc->err, sizeof(lc->err), fmt, a, b);
}

static void errout(char *err, size_t len, const std::string &s)
{
	if (err && len)
		snprintf(err, len, "%s", s.c_str());
}

static const uint32_t preferred[] = {
	CAP_LC_R8, CAP_LC_YUYV, CAP_LC_NV12, CAP_LC_YUV420, CAP_LC_BGR888,
	CAP_LC_RGB888,
};

static bool choose_format(const StreamConfiguration &sc, uint32_t want,
			  PixelFormat &out)
{
	std::vector<PixelFormat> offered = sc.formats().pixelformats();
	for (uint32_t f : preferred) {
		if (want && want != f)
			continue;
		for (const PixelFormat &p : offered)
			if (p.fourcc() == f && p.modifier() == 0) {
				out = p;
				return true;
			}
	}
	return false;
}

static void teardown(cap_lc *lc)
{
	if (lc->running) {
		lc->camera->stop();
		lc->running = false;
	}
	if (lc->camera)
		lc->camera->requestCompleted.disconnect(lc, &cap_lc::completed);
	lc->requests.clear();
	for (Mapping &m : lc->maps)
		if (m.addr != MAP_FAILED)
			munmap(m.addr, m.len);
	lc->maps.clear();
	if (lc->allocator && lc->stream)
		lc->allocator->free(lc->stream);
	lc->allocator.reset();
	lc->config.reset();
	if (lc->camera) {
		lc->camera->disconnected.disconnect(lc, &cap_lc::disconnect);
		if (lc->acquired)
			lc->camera->release();
	}
	lc->camera.reset();
	if (lc->have_manager)
		manager_put();
	lc->have_manager = false;
	if (lc->efd >= 0)
		close(lc->efd);
	lc->efd = -1;
}

static int open_impl(const cap_lc_config *cfg, cap_lc **out, std::string &why)
{
	std::unique_ptr<cap_lc> lc(new cap_lc());
	std::string mwhy;
	int rc;

	lc->cfg = *cfg;
	lc->efd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
	if (lc->efd < 0) {
		why = std::string("eventfd: ") + strerror(errno);
		return -errno;
	}
	rc = manager_get(mwhy);
	if (rc) {
		why = "libcamera: " + mwhy;
		teardown(lc.get());
		return rc;
	}
	lc->have_manager = true;
	std::vector<std::shared_ptr<Camera>> cams = manager->cameras();
	if (cfg->id && *cfg->id) {
		lc->camera = manager->get(cfg->id);
		if (!lc->camera) {
			why = std::string("libcamera: no camera '") + cfg->id + "' (" +
			      std::to_string(cams.size()) + " found)";
			teardown(lc.get());
			return -ENODEV;
		}
	} else {
		if (cams.empty()) {
			why = "libcamera: no camera found";
			teardown(lc.get());
			return -ENODEV;
		}
		lc->camera = cams[0];
	}
	lc->id_str = lc->camera->id();
	rc = lc->camera->acquire();
	if (rc) {
		why = "libcamera " + lc->id_str + ": Camera::acquire: " + strerror(-rc);
		teardown(lc.get());
		return rc;
	}
	lc->acquired = true;
	lc->camera->disconnected.connect(lc.get(), &cap_lc::disconnect);

	/* Raw if it offers a grey/YUV format, else Viewfinder. */
	PixelFormat fmt;
	for (StreamRole role : { StreamRole::Raw, StreamRole::Viewfinder }) {
		std::unique_ptr<CameraConfiguration> c =
			lc->camera->generateConfiguration({ role });
		if (c && c->size() == 1 && choose_format(c->at(0), cfg->fourcc, fmt)) {
			lc->config = std::move(c);
			break;
		}
	}
	if (!lc->config) {
		why = "libcamera " + lc->id_str +
		      ": generateConfiguration: no stream offers R8, YUYV, NV12, YUV420, BGR888 or RGB888";
		teardown(lc.get());
		return -ENOTSUP;
	}
	StreamConfiguration &sc = lc->config->at(0);
	sc.pixelFormat = fmt;
	if (cfg->width > 0 && cfg->height > 0)
		sc.size = Size(cfg->width, cfg->height);
	if (cfg->n_buffers)
		sc.bufferCount = cfg->n_buffers;
	CameraConfiguration::Status st = lc->config->validate();
	if (st == CameraConfiguration::Invalid) {
		why = "libcamera " + lc->id_str + ": CameraConfiguration::validate: invalid " +
		      sc.toString();
		teardown(lc.get());
		return -EINVAL;
	}
	if (sc.pixelFormat != fmt ||
	    (cfg->width > 0 && cfg->height > 0 &&
	     sc.size != Size(cfg->width, cfg->height))) {
		why = "libcamera " + lc->id_str + ": CameraConfiguration::validate adjusted to " +
		      sc.toString();
		teardown(lc.get());
		return -EINVAL;
	}
	rc = lc->camera->configure(lc->config.get());
	if (rc) {
		why = "libcamera " + lc->id_str + ": Camera::configure(" + sc.toString() +
		      "): " + strerror(-rc);
		teardown(lc.get());
		return rc;
	}
	lc->stream = sc.stream();
	lc->allocator = std::make_unique<FrameBufferAllocator>(lc->camera);
	rc = lc->allocator->allocate(lc->stream);
	if (rc < 0) {
		why = "libcamera " + lc->id_str + ": FrameBufferAllocator::allocate: " +
		      strerror(-rc);
		teardown(lc.get());
		return rc;
	}
	const auto &bufs = lc->allocator->buffers(lc->stream);
	for (size_t i = 0; i < bufs.size(); i++) {
		const FrameBuffer::Plane &p = bufs[i]->planes()[0];
		Mapping m;
		/* Map from the start of the dmabuf through plane 0. */
		m.len = (size_t)p.offset + p.length;
		m.offset = p.offset;
		m.addr = mmap(nullptr, m.len, PROT_READ, MAP_SHARED, p.fd.get(), 0);
		if (m.addr == MAP_FAILED) {
			why = "libcamera " + lc->id_str + ": mmap buffer " +
			      std::to_string(i) + ": " + strerror(errno);
			teardown(lc.get());
			return -errno;
		}
		lc->maps.push_back(m);
		std::unique_ptr<Request> r = lc->camera->createRequest(i);
		if (!r) {
			why = "libcamera " + lc->id_str + ": Camera::createRequest failed";
			teardown(lc.get());
			return -ENOMEM;
		}
		rc = r->addBuffer(lc->stream, bufs[i].get());
		if (rc) {
			why = "libcamera " + lc->id_str + ": Request::addBuffer: " +
			      strerror(-rc);
			teardown(lc.get());
			return rc;
		}
		lc->requests.push_back(std::move(r));
	}
	lc->camera->requestCompleted.connect(lc.get(), &cap_lc::completed);

	snprintf(lc->info.id, sizeof(lc->info.id), "%s", lc->id_str.c_str());
	auto model = lc->camera->properties().get(properties::Model);
	snprintf(lc->info.model, sizeof(lc->info.model), "%s",
		 model ? model->c_str() : lc->id_str.c_str());
	lc->info.width = (int)sc.size.width;
	lc->info.height = (int)sc.size.height;
	lc->info.stride = sc.stride;
	lc->info.fourcc = sc.pixelFormat.fourcc();
	if (cfg->fps > 0)
		lc->info.frame_period_ns = (int64_t)(1e9 / cfg->fps + 0.5);
	const ControlInfoMap &cim = lc->camera->controls();
	/* find(), not count(): ControlInfoMap::count(id) only consults the
	 * id map, which names every control libcamera knows. */
	lc->info.have_exposure = cim.find(controls::ExposureTime.id()) != cim.end();
	lc->info.have_gain = cim.find(controls::AnalogueGain.id()) != cim.end();
	lc->info.have_ae = cim.find(controls::AeEnable.id()) != cim.end();
	if (cfg->exposure_us > 0)
		cap_lc_set_exposure(lc.get(), cfg->exposure_us);
	if (cfg->gain > 0)
		cap_lc_set_gain(lc.get(), cfg->gain);
	*out = lc.release();
	return 0;
}

extern "C" {

int cap_lc_open(const cap_lc_config *cfg, struct cap_lc **out, char *err,
		size_t err_len)
{
	*out = nullptr;
	try {
		std::string why;
		int rc = open_impl(cfg, out, why);
		if (rc)
			errout(err, err_len, why);
		return rc;
	} catch (const std::bad_alloc &) {
		errout(err, err_len, "libcamera: out of memory");
		return -ENOMEM;
	} catch (const std::exception &e) {
		errout(err, err_len, std::string("libcamera: ") + e.what());
		return -EIO;
	} catch (...) {
		errout(err, err_len, "libcamera: unknown exception");
		return -EIO;
	}
}

void cap_lc_close(struct cap_lc *lc)
{
	if (!lc)
		return;
	try {
		teardown(lc);
	} catch (...) {
	}
	delete lc;
}

void cap_lc_get_info(const struct cap_lc *lc, cap_lc_info *info)
{
	*info = lc->info;
	snprintf(info->pipeline, sizeof(info->pipeline), "libcamera");
}

static void apply_pending(cap_lc *lc, Request *r)
{
	for (const auto &kv : lc->pending)
		r->controls().set(kv.first, kv.second);
}

int cap_lc_start(struct cap_lc *lc)
{
	try {
		int rc;
		{
			std::lock_guard<std::mutex> lock(lc->mu);
			lc->done.clear();
		}
		lc->held = nullptr;
		ControlList start_ctrls(controls::controls);
		for (const auto &kv : lc->pending)
			start_ctrls.set(kv.first, kv.second);
		if (lc->cfg.fps > 0) {
			int64_t d = (int64_t)(1e6 / lc->cfg.fps + 0.5);
			int64_t lim[2] = { d, d };
			start_ctrls.set(controls::FrameDurationLimits,
					Span<const int64_t, 2>(lim));
		}
		rc = lc->camera->start(&start_ctrls);
		if (rc) {
			snprintf(lc->err, sizeof(lc->err), "libcamera %s: Camera::start: %s",
				 lc->id_str.c_str(), strerror(-rc));
			return rc;
		}
		lc->running = true;
		for (auto &r : lc->requests) {
			r->reuse(Request::ReuseBuffers);
			apply_pending(lc, r.get());
			rc = lc->camera->queueRequest(r.get());
			if (rc) {
				snprintf(lc->err, sizeof(lc->err),
					 "libcamera %s: Camera::queueRequest: %s",
					 lc->id_str.c_str(), strerror(-rc));
				lc->camera->stop();
				lc->running = false;
				return rc;
			}
		}
		return 0;
	} catch (...) {
		set_err(lc, "libcamera %s: exception in start%s", lc->id_str.c_str(), "");
		return -EIO;
	}
}

int cap_lc_stop(struct cap_lc *lc)
{
	try {
		int rc = 0;
		if (lc->running)
			rc = lc->camera->stop();
		lc->running = false;
		lc->held = nullptr;
		std::lock_guard<std::mutex> lock(lc->mu);
		lc->done.clear();
		if (rc)
			snprintf(lc->err, sizeof(lc->err), "libcamera %s: Camera::stop: %s",
				 lc->id_str.c_str(), strerror(-rc));
		return rc;
	} catch (...) {
		set_err(lc, "libcamera %s: exception in stop%s", lc->id_str.c_str(), "");
		return -EIO;
	}
}

int cap_lc_fd(const struct cap_lc *lc)
{
	return lc->efd;
}

int cap_lc_requeue(struct cap_lc *lc)
{
	try {
		Request *r = lc->held;
		if (!r || !lc->running)
			return 0;
		lc->held = nullptr;
		r->reuse(Request::ReuseBuffers);
		apply_pending(lc, r);
		int rc = lc->camera->queueRequest(r);
		if (rc)
			snprintf(lc->err, sizeof(lc->err),
				 "libcamera %s: Camera::queueRequest: %s",
				 lc->id_str.c_str(), strerror(-rc));
		return rc;
	} catch (...) {
		set_err(lc, "libcamera %s: exception in queueRequest%s", lc->id_str.c_str(), "");
		return -EIO;
	}
}

static int64_t mono_ns()
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int cap_lc_wait(struct cap_lc *lc, int timeout_ms, cap_lc_frame *f)
{
	try {
		int64_t deadline = timeout_ms < 0 ? -1 : mono_ns() + (int64_t)timeout_ms * 1000000;
		int rc = cap_lc_requeue(lc);
		if (rc)
			return rc;
		for (;;) {
			if (lc->gone) {
				snprintf(lc->err, sizeof(lc->err),
					 "libcamera %s: camera disconnected",
					 lc->id_str.c_str());
				return -ENODEV;
			}
			Request *r = nullptr;
			{
				std::lock_guard<std::mutex> lock(lc->mu);
				if (!lc->done.empty()) {
					r = lc->done.front();
					lc->done.pop_front();
				}
			}
			if (r) {
				FrameBuffer *b = r->buffers().begin()->second;
				const FrameMetadata &md = b->metadata();
				size_t idx = (size_t)r->cookie();
				const Mapping &m = lc->maps[idx];
				lc->held = r;
				memset(f, 0, sizeof(*f));
				f->data = (const uint8_t *)m.addr + m.offset;
				f->length = md.planes().size() ? md.planes()[0].bytesused :
								  b->planes()[0].length;
				f->sequence = md.sequence;
				f->timestamp_ns = (int64_t)md.timestamp;
				auto st = r->metadata().get(controls::SensorTimestamp);
				f->sensor_timestamp_ns = st ? *st : -1;
				auto ex = r->metadata().get(controls::ExposureTime);
				f->exposure_us = ex ? *ex : -1;
				f->error = md.status != FrameMetadata::FrameSuccess ||
					   r->status() != Request::RequestComplete;
				return 0;
			}
			int wait_ms = -1;
			if (deadline >= 0) {
				int64_t left = deadline - mono_ns();
				if (left <= 0) {
					snprintf(lc->err, sizeof(lc->err),
						 "libcamera %s: no request completed within %d ms",
						 lc->id_str.c_str(), timeout_ms);
					return -ETIMEDOUT;
				}
				wait_ms = (int)((left + 999999) / 1000000);
			}
			struct pollfd p = { lc->efd, POLLIN, 0 };
			int n = poll(&p, 1, wait_ms);
			if (n < 0 && errno != EINTR) {
				snprintf(lc->err, sizeof(lc->err), "libcamera %s: poll: %s",
					 lc->id_str.c_str(), strerror(errno));
				return -errno;
			}
			if (n > 0) {
				uint64_t v;
				ssize_t k = read(lc->efd, &v, sizeof(v));
				(void)k;
			}
		}
	} catch (...) {
		set_err(lc, "libcamera %s: exception while waiting%s", lc->id_str.c_str(), "");
		return -EIO;
	}
}

int cap_lc_set_exposure(struct cap_lc *lc, int64_t us)
{
	try {
		if (!lc->info.have_exposure) {
			snprintf(lc->err, sizeof(lc->err),
				 "libcamera %s: no ExposureTime control", lc->id_str.c_str());
			return -ENOTSUP;
		}
		if (lc->info.have_ae)
			lc->pending.set(controls::AeEnable, false);
		lc->pending.set(controls::ExposureTime, (int32_t)us);
		return 0;
	} catch (...) {
		return -EIO;
	}
}

int cap_lc_set_gain(struct cap_lc *lc, double gain)
{
	try {
		if (!lc->info.have_gain) {
			snprintf(lc->err, sizeof(lc->err),
				 "libcamera %s: no AnalogueGain control", lc->id_str.c_str());
			return -ENOTSUP;
		}
		if (lc->info.have_ae)
			lc->pending.set(controls::AeEnable, false);
		lc->pending.set(controls::AnalogueGain, (float)gain);
		return 0;
	} catch (...) {
		return -EIO;
	}
}

const char *cap_lc_error(const struct cap_lc *lc)
{
	return lc->err;
}

int cap_lc_list(cap_lc_list_fn fn, void *ctx)
{
	try {
		std::string why;
		if (manager_get(why))
			return 0; /* no libcamera: nothing to list */
		int rc = 0;
		for (const std::shared_ptr<Camera> &cam : manager->cameras()) {
			std::string formats;
			std::unique_ptr<CameraConfiguration> c =
				cam->generateConfiguration({ StreamRole::Viewfinder });
			if (c && c->size() == 1) {
				const StreamConfiguration &sc = c->at(0);
				for (const PixelFormat &p : sc.formats().pixelformats()) {
					SizeRange r = sc.formats().range(p);
					if (!formats.empty())
						formats += ", ";
					formats += p.toString() + " " + r.max.toString();
				}
			}
			auto model = cam->properties().get(properties::Model);
			rc = fn(cam->id().c_str(), model ? model->c_str() : "",
				formats.c_str(), ctx);
			if (rc)
				break;
		}
		manager_put();
		return rc;
	} catch (...) {
		return 0;
	}
}

} /* extern "C" */
