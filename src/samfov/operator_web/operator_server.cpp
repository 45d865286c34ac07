#include "samfov/operator_web/operator_server.hpp"

#include <httplib.h>
#include <pthread.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <mutex>
#include <thread>

#include "samfov/core/error.hpp"
#include "samfov/operator_web/input_json.hpp"

namespace samfov::teleop {

// The page's files, embedded by embed_web.cmake into the generated web_assets.cpp.
namespace web {
struct Asset {
  const char* path;
  const char* content_type;
  const unsigned char* data;
  std::size_t size;
};
extern const Asset kAssets[];
extern const std::size_t kAssetCount;
}  // namespace web

namespace {

using Clock = std::chrono::steady_clock;
using httplib::Request;
using httplib::Response;

constexpr const char* kBoundary = "samfovframe";
constexpr int kMaxStreams = 8;
// Streams hold a thread each; the rest serve the page, the state polls and the inputs.
constexpr std::size_t kServerThreads = 16;
// An idle browser connection or a half-sent request holds a thread this long at most.
constexpr time_t kTimeoutS = 2;
// A stream's provider returns to httplib this often while it waits for a frame, so that
// httplib's checks between calls run: its shutdown, and whether the client is still there (a
// peek at the socket), which ends a closed tab's stream even when no frame comes.
constexpr auto kStreamPoll = std::chrono::milliseconds(200);

struct Route {
  const char* path;
  const char* allow;
};
constexpr Route kRoutes[] = {
    {"/", "GET, HEAD"},
    {"/operator.js", "GET, HEAD"},
    {"/operator.css", "GET, HEAD"},
    {"/stream/cam0.mjpg", "GET, HEAD"},
    {"/stream/cam1.mjpg", "GET, HEAD"},
    {"/frame/cam0.jpg", "GET, HEAD"},
    {"/frame/cam1.jpg", "GET, HEAD"},
    {"/api/state", "GET, HEAD"},
    {"/api/input", "POST"},
};

const char* statusText(int status) {
  switch (status) {
    case 400:
      return "bad request";
    case 403:
      return "forbidden";
    case 404:
      return "not found";
    case 405:
      return "method not allowed";
    case 408:
      return "request timeout";
    case 413:
      return "payload too large";
    case 414:
      return "URI too long";
    case 415:
      return "unsupported media type";
    case 500:
      return "internal server error";
    case 503:
      return "service unavailable";
    default:
      return "error";
  }
}

void reply(Response& res, int status, const std::string& text) {
  res.status = status;
  res.set_content(text + "\n", "text/plain; charset=utf-8");
}

bool isLoopbackName(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

// "name:port" or "[v6]:port" -> name (with the brackets).
std::string hostName(const std::string& host_header) {
  if (!host_header.empty() && host_header.front() == '[') {
    const auto end = host_header.find(']');
    return end == std::string::npos ? host_header : host_header.substr(0, end + 1);
  }
  return host_header.substr(0, host_header.find(':'));
}

// The web page's commands. The server's threads post(), the loop's thread read()s: read()
// takes the lock only if it is free and otherwise reuses its previous copy, which is at most
// one POST (50 ms) old, so the 1 kHz loop never waits on a server thread.
class WebInput final : public InputSource {
 public:
  void post(const OperatorInput& input) {
    const std::lock_guard<std::mutex> lock(mutex_);
    latest_ = {input, Clock::now(), true};
  }
  /// From one thread only (the loop's): cached_ is its own.
  InputReading read(double t_s) override {
    {
      const std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
      if (lock.owns_lock()) cached_ = latest_;
    }
    InputReading reading;
    if (!cached_.connected) return reading;
    reading.connected = true;
    reading.input = cached_.input;
    reading.last_event_s = t_s - std::chrono::duration<double>(Clock::now() - cached_.at).count();
    return reading;
  }
  std::string describe() const override { return "web page"; }

 private:
  struct Snapshot {
    OperatorInput input;
    Clock::time_point at;
    bool connected = false;
  };
  std::mutex mutex_;
  Snapshot latest_;
  Snapshot cached_;
};

using Jpeg = std::shared_ptr<const std::vector<std::uint8_t>>;

// One MJPEG client's progress.
struct StreamClient {
  std::uint64_t seq = 0;  // of the last frame sent; frame sequence numbers start at 1
  bool sent_any = false;
  Clock::time_point next_allowed;
};

// Counts the open streams; owned by the stream's provider, so httplib's release of the
// response (client gone, stop, error) is what closes the count.
class StreamSlot {
 public:
  explicit StreamSlot(std::atomic<int>& count) : count_(count) { ++count_; }
  ~StreamSlot() { --count_; }
  StreamSlot(const StreamSlot&) = delete;
  StreamSlot& operator=(const StreamSlot&) = delete;

 private:
  std::atomic<int>& count_;
};

}  // namespace

struct OperatorServer::Impl {
  OperatorServerOptions options;
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> listen_returned{false};
  std::atomic<int> port{0};
  bool started = false;

  std::mutex frame_mutex;  // frames, stopping
  std::condition_variable frame_cv;
  Jpeg frames[2];
  std::uint64_t frame_seq[2] = {0, 0};
  bool stopping = false;

  std::mutex state_mutex;
  std::shared_ptr<const std::string> state;

  WebInput input;
  std::atomic<int> streams{0};
  std::atomic<long> requests{0}, rejected{0}, frames_streamed{0}, inputs{0};

  explicit Impl(const OperatorServerOptions& o) : options(o) {
    const std::string where = "http " + o.host + ":" + std::to_string(o.port);
    if (o.port < 0 || o.port > 65535) throw Error(where, "port must be in [0, 65535]");
    if (!(o.stream_fps > 0.0) || !std::isfinite(o.stream_fps)) {
      throw Error(where, "stream_fps must be a positive number");
    }
    if (o.max_body_bytes == 0) throw Error(where, "max_body_bytes must be positive");
    configure();
  }

  Jpeg latestFrame(int camera) {
    const std::lock_guard<std::mutex> lock(frame_mutex);
    return frames[camera];
  }

  bool hostAllowed(const Request& req) const {
    if (!isLoopbackName(options.host) || !req.has_header("Host")) return true;
    const std::string name = hostName(req.get_header_value("Host"));
    return isLoopbackName(name) || name == options.host;
  }

  static bool originAllowed(const Request& req) {
    if (!req.has_header("Origin")) return true;  // not a browser's cross-site request
    return req.get_header_value("Origin") == "http://" + req.get_header_value("Host");
  }

  // One part per call, or nothing when no new frame came within kStreamPoll; false ends it.
  bool streamPart(int camera, StreamClient& client, httplib::DataSink& sink) {
    Jpeg jpeg;
    {
      std::unique_lock<std::mutex> lock(frame_mutex);
      if (client.sent_any) {
        frame_cv.wait_until(lock, client.next_allowed, [&] { return stopping; });
      }
      frame_cv.wait_for(lock, kStreamPoll,
                        [&] { return stopping || frame_seq[camera] != client.seq; });
      if (stopping) return false;
      if (frame_seq[camera] == client.seq) return true;
      jpeg = frames[camera];
      client.seq = frame_seq[camera];
    }
    const std::string header =
        std::string("--") + kBoundary +
        "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(jpeg->size()) +
        "\r\n\r\n";
    if (!sink.write(header.data(), header.size()) ||
        !sink.write(reinterpret_cast<const char*>(jpeg->data()), jpeg->size()) ||
        !sink.write("\r\n", 2)) {
      return false;
    }
    const auto now = Clock::now();
    client.sent_any = true;
    client.next_allowed = now + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(1.0 / options.stream_fps));
    ++frames_streamed;
    return true;
  }

  void configure() {
    // httplib's default adds SO_REUSEPORT, with which a second server (another samfov teleop)
    // would bind the same port and silently share the clients with this one.
    server.set_socket_options([](socket_t sock) {
      const int yes = 1;
      setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    server.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_read_timeout(kTimeoutS, 0);
    server.set_write_timeout(kTimeoutS, 0);
    server.set_keep_alive_timeout(kTimeoutS);
    server.set_keep_alive_max_count(1000);  // the page polls at 5 Hz and posts at 20 Hz
    server.set_default_headers({
        {"Cache-Control", "no-store"},
        {"X-Content-Type-Options", "nosniff"},
        {"Referrer-Policy", "no-referrer"},
        {"Content-Security-Policy",
         "default-src 'self'; img-src 'self'; connect-src 'self'; frame-ancestors 'none'"},
    });

    server.set_logger([this](const Request&, const Response& res) {
      ++requests;
      if (res.status >= 400) ++rejected;
    });
    // httplib's own rejections (bad request line, 413, 414) come without a body: name them.
    server.set_error_handler(
        httplib::Server::HandlerWithResponse([](const Request&, Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          reply(res, res.status, std::to_string(res.status) + " " + statusText(res.status));
          return httplib::Server::HandlerResponse::Handled;
        }));
    server.set_exception_handler([](const Request&, Response& res, std::exception_ptr) {
      reply(res, 500, "internal server error");
    });
    // Only the documented endpoints get past here.
    server.set_pre_routing_handler([this](const Request& req, Response& res) {
      if (!hostAllowed(req)) {
        reply(res, 403, "forbidden: Host must be a loopback name for a loopback server");
        return httplib::Server::HandlerResponse::Handled;
      }
      // RFC 9110: a Content-Length that is not digits is a bad request. httplib reads "-5" as a
      // huge length or none, depending on what has arrived: answer it the same way every time.
      if (req.has_header("Content-Length")) {
        const std::string length = req.get_header_value("Content-Length");
        if (length.empty() || length.find_first_not_of("0123456789") != std::string::npos) {
          reply(res, 400,
                "bad request: Content-Length '" + length.substr(0, 20) +
                    "' is not a number of bytes");
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      for (const Route& route : kRoutes) {
        if (req.path != route.path) continue;
        const std::string allow = route.allow;
        const bool get = req.method == "GET" || req.method == "HEAD";
        if ((allow == "POST" && req.method == "POST") || (allow != "POST" && get)) {
          return httplib::Server::HandlerResponse::Unhandled;
        }
        res.set_header("Allow", allow);
        reply(res, 405, "method " + req.method + " not allowed on " + route.path);
        return httplib::Server::HandlerResponse::Handled;
      }
      reply(res, 404, "not found (the page is at /)");
      return httplib::Server::HandlerResponse::Handled;
    });

    for (std::size_t i = 0; i < web::kAssetCount; ++i) {
      const web::Asset& asset = web::kAssets[i];
      server.Get(asset.path, [&asset](const Request&, Response& res) {
        res.set_content(reinterpret_cast<const char*>(asset.data), asset.size, asset.content_type);
      });
    }
    server.Get(R"(/frame/cam([01])\.jpg)", [this](const Request& req, Response& res) {
      const int camera = req.matches[1] == "1" ? 1 : 0;
      const Jpeg jpeg = latestFrame(camera);
      if (!jpeg) {
        reply(res, 503, "no frame from cam" + std::to_string(camera) + " yet");
        return;
      }
      res.set_content(reinterpret_cast<const char*>(jpeg->data()), jpeg->size(), "image/jpeg");
    });
    server.Get(R"(/stream/cam([01])\.mjpg)", [this](const Request& req, Response& res) {
      const int camera = req.matches[1] == "1" ? 1 : 0;
      if (streams.load() >= kMaxStreams) {
        reply(res, 503, "too many streams (" + std::to_string(kMaxStreams) + " open)");
        return;
      }
      auto slot = std::make_shared<StreamSlot>(streams);
      auto client = std::make_shared<StreamClient>();
      res.set_chunked_content_provider(
          std::string("multipart/x-mixed-replace; boundary=") + kBoundary,
          [this, camera, slot, client](std::size_t, httplib::DataSink& sink) {
            return streamPart(camera, *client, sink);
          });
    });
    server.Get("/api/state", [this](const Request&, Response& res) {
      std::shared_ptr<const std::string> json;
      {
        const std::lock_guard<std::mutex> lock(state_mutex);
        json = state;
      }
      if (!json) {
        reply(res, 503, "no state published yet");
        return;
      }
      res.set_content(*json, "application/json");
    });
    server.Post("/api/input", [this](const Request& req, Response& res) {
      if (!originAllowed(req)) {
        reply(res, 403, "forbidden: Origin is not this server");
        return;
      }
      const std::string type = req.get_header_value("Content-Type");
      if (type.rfind("application/json", 0) != 0) {
        reply(res, 415, "Content-Type must be application/json");
        return;
      }
      OperatorInput parsed;
      std::string error;
      if (!parseInputJson(req.body, &parsed, &error)) {
        reply(res, 400, error);
        return;
      }
      input.post(parsed);
      ++inputs;
      res.status = 204;
    });
  }
};

OperatorServer::OperatorServer(const OperatorServerOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}

OperatorServer::~OperatorServer() { stop(); }

void OperatorServer::start() {
  Impl& m = *impl_;
  const std::string where = "http " + m.options.host + ":" + std::to_string(m.options.port);
  if (m.started) throw Error(where, "cannot listen: the server was started already");
  errno = 0;
  int port = -1;
  if (m.options.port == 0) {
    port = m.server.bind_to_any_port(m.options.host);
  } else if (m.server.bind_to_port(m.options.host, m.options.port)) {
    port = m.options.port;
  }
  if (port <= 0) {
    const int err = errno;
    throw Error(where, std::string("cannot listen: ") +
                           (err != 0 ? std::strerror(err) : "cannot bind the address"));
  }
  m.started = true;
  m.port = port;
  m.thread = std::thread([&m] {
    // A client that goes away between httplib's liveness check and a write must cost an
    // EPIPE, not the process: httplib sends without MSG_NOSIGNAL. Its worker threads are made
    // here and inherit this mask.
    sigset_t pipe;
    sigemptyset(&pipe);
    sigaddset(&pipe, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe, nullptr);
    m.server.listen_after_bind();
    m.listen_returned = true;
  });
  // httplib's stop() is a no-op until its accept loop runs; wait for it so stop() always ends.
  while (!m.server.is_running() && !m.listen_returned) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void OperatorServer::stop() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(m.frame_mutex);
    m.stopping = true;
  }
  m.frame_cv.notify_all();
  m.server.stop();
  m.thread.join();
}

int OperatorServer::port() const { return impl_->port; }

void OperatorServer::publishFrame(int camera, std::vector<std::uint8_t> jpeg) {
  if (camera != 0 && camera != 1) {
    throw Error("OperatorServer::publishFrame",
                "camera must be 0 or 1, not " + std::to_string(camera));
  }
  auto shared = std::make_shared<const std::vector<std::uint8_t>>(std::move(jpeg));
  {
    const std::lock_guard<std::mutex> lock(impl_->frame_mutex);
    impl_->frames[camera].swap(shared);
    ++impl_->frame_seq[camera];
  }
  impl_->frame_cv.notify_all();
  // The previous frame (now in `shared`) is freed here, outside the lock.
}

void OperatorServer::publishState(std::string json) {
  auto shared = std::make_shared<const std::string>(std::move(json));
  const std::lock_guard<std::mutex> lock(impl_->state_mutex);
  impl_->state.swap(shared);
}

InputSource& OperatorServer::webInput() { return impl_->input; }

OperatorServer::Stats OperatorServer::stats() const {
  Stats s;
  s.requests = impl_->requests;
  s.rejected = impl_->rejected;
  s.frames_streamed = impl_->frames_streamed;
  s.inputs = impl_->inputs;
  return s;
}

}  // namespace samfov::teleop
