// The imaging module's HTTP server for illum lookdev --serve (imaging_api.h): cpp-httplib,
// so that the executable links no HTTP or TLS library.
#include "imaging/module/live_server.h"

#include <httplib.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <thread>

#include "imaging/imaging_api.h"

namespace illum {

struct LiveServer {
  httplib::Server server;
  LiveServerHandlers handlers;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::atomic<int> eventStreams{0};  // open ones
  int port = 0;
};

namespace {

// Each open event stream holds one of cpp-httplib's worker threads (8 by default) for as long as
// the page is open: more workers, and at most kMaxEventStreams streams (the others are answered
// 503 at once), so that the page and its image always find a free worker.
constexpr size_t kWorkerThreads = 32;
constexpr int kMaxEventStreams = 16;

// Takes one of the kMaxEventStreams places; false when all are taken.
bool takeEventStream(LiveServer* self) {
  if (self->eventStreams.fetch_add(1) < kMaxEventStreams) return true;
  self->eventStreams.fetch_sub(1);
  return false;
}

}  // namespace

LiveServer* startLiveServer(const std::string& host, int port, const LiveServerHandlers& handlers,
                            std::string* error) {
  auto s = std::make_unique<LiveServer>();
  s->handlers = handlers;
  LiveServer* self = s.get();
  s->server.new_task_queue = [] { return new httplib::ThreadPool(kWorkerThreads); };
  s->server.Get(handlers.eventPath, [self](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    if (!takeEventStream(self)) {
      res.status = 503;
      res.set_header("Retry-After", "5");
      res.set_content("too many event streams\n", "text/plain");
      return;
    }
    auto version = std::make_shared<uint64_t>(0);
    // A client that went away fails the next write (a keep-alive at least every 500 ms), which
    // ends the stream; the releaser then gives its place back.
    res.set_chunked_content_provider(
        "text/event-stream",
        [self, version](size_t, httplib::DataSink& sink) {
          if (self->stopping.load() || !sink.is_writable()) return false;
          std::string data = self->handlers.nextEvent(version.get(), 500);
          std::string chunk =
              data.empty() ? std::string(": keep-alive\n\n") : "data: " + data + "\n\n";
          return sink.write(chunk.data(), chunk.size()) && !self->stopping.load();
        },
        [self](bool) { self->eventStreams.fetch_sub(1); });
  });
  s->server.Get(".*", [self](const httplib::Request& req, httplib::Response& res) {
    HttpReply r = self->handlers.get(req.path);
    res.status = r.status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::move(r.body), r.contentType.c_str());
  });
  errno = 0;
  if (port == 0) {
    s->port = s->server.bind_to_any_port(host.c_str());
    if (s->port < 0) s->port = 0;
  } else if (s->server.bind_to_port(host.c_str(), port)) {
    s->port = port;
  }
  if (s->port <= 0) {
    // (The failed bind's errno, "Address already in use" mostly; cpp-httplib keeps no reason.)
    const int why = errno;
    *error = "cannot listen on " + host + ":" + std::to_string(port) +
             (why ? std::string(": ") + std::strerror(why) : std::string());
    return nullptr;
  }
  s->thread = std::thread([self] { self->server.listen_after_bind(); });
  return s.release();
}

int liveServerPort(const LiveServer* s) { return s->port; }

void stopLiveServer(LiveServer* s) {
  if (!s) return;
  s->stopping.store(true);
  s->server.stop();
  if (s->thread.joinable()) s->thread.join();
  delete s;
}

}  // namespace illum
