// The live view's server: cpp-httplib (header-only, Debian's libcpp-httplib-dev) and libjpeg-turbo's TurboJPEG API.
#include "hal/http/live_view.hpp"

#include <httplib.h>
#include <turbojpeg.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "hal/http/live_page.hpp"
#include "hal/http/live_ring.hpp"

namespace arkin::hal {

namespace {

constexpr std::size_t kFrameSlots = 4;    // encoded frames held (a client more than 4 behind loses the oldest)
constexpr std::size_t kLineSlots = 256;   // per-frame lines held for the SSE clients
constexpr std::size_t kLineBytes = 4096;  // one per-frame JSON line at most
constexpr char kBoundary[] = "arkinframe";

}  // namespace

struct LiveView::Impl {
  LiveViewConfig config;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  ByteRing frames;
  ByteRing lines;
  ClientSlots stream_clients;
  ClientSlots event_clients;
  std::atomic<bool> paused{false};
  std::atomic<std::uint64_t> repicks{0};
  std::atomic<int> mode{kLiveModeInteractive};
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> encoded{0}, client_skips{0};
  tjhandle encoder = nullptr;
  std::vector<unsigned char> jpeg;  // the encoder's output buffer (tjBufSize), sink thread only
  std::int64_t last_encode_ns = 0;
  bool encoded_once = false;
  mutable std::mutex summary_mutex;
  std::string summary = "{}";
  bool ended = false;

  Impl(const LiveViewConfig& c, std::size_t jpeg_bytes)
      : config(c),
        frames(kFrameSlots, jpeg_bytes),
        lines(kLineSlots, kLineBytes),
        stream_clients(c.max_clients),
        event_clients(c.max_clients),
        mode(c.start_mode) {}
  ~Impl() {
    if (encoder != nullptr) tjDestroy(encoder);  // also when start() fails after tjInitCompress()
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool host_ok(const httplib::Request& req) const {
    return host_header_allowed(config.host, req.get_header_value("Host"));
  }

  bool authorized(const httplib::Request& req) const {
    const std::string header = req.get_header_value("Authorization");
    const std::string param = req.get_param_value("token");
    return token_matches(config.token, request_token(header, param));
  }

  static void refuse(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content("{\"error\": \"" + message + "\"}\n", "application/json");
  }

  // Every route checks the token first: read-only endpoints and controls alike.
  template <typename Handler>
  auto guarded(Handler handler) {
    return [this, handler](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      if (!host_ok(req)) {
        refuse(res, 403, "this view answers loopback names only (Host: localhost or 127.0.0.1)");
        return;
      }
      if (!authorized(req)) {
        refuse(res, 401, "a valid token is needed: ?token=T or Authorization: Bearer T");
        return;
      }
      handler(req, res);
    };
  }

  std::string status_json() const {
    char buf[512];
    bool is_ended = false;
    {
      std::lock_guard lock(summary_mutex);
      is_ended = ended;
    }
    std::snprintf(buf, sizeof buf,
                  "{\"stream_clients\": %d, \"event_clients\": %d, \"max_clients\": %d, \"refused\": %llu, "
                  "\"frames_encoded\": %llu, \"frames_skipped_by_clients\": %llu, \"fps\": %g, \"quality\": %d, "
                  "\"control\": %s, \"paused\": %s, \"repick_requests\": %llu, \"ended\": %s, \"info\": ",
                  stream_clients.in_use(), event_clients.in_use(), config.max_clients,
                  static_cast<unsigned long long>(stream_clients.refusals() + event_clients.refusals()),
                  static_cast<unsigned long long>(encoded.load()), static_cast<unsigned long long>(client_skips.load()),
                  config.fps, config.quality, config.control ? "true" : "false", paused.load() ? "true" : "false",
                  static_cast<unsigned long long>(repicks.load()), is_ended ? "true" : "false");
    std::string modes = "[";
    if (config.interactive_available) modes += "\"interactive\"";
    if (config.replay_available) modes += config.interactive_available ? ", \"replay\"" : "\"replay\"";
    return std::string(buf) + config.info_json + ", \"mode_requested\": \"" + mode_name(mode.load()) +
           "\", \"modes\": " + modes + "]}\n";
  }

  // One streaming client of `slots` reading `ring` from its newest entry: refused with 503 past the cap; `write`
  // sends an entry (with what the read says: its sequence, how many this client skipped), `idle` runs when none
  // came within 500 ms; the slot comes back when the connection ends.
  template <typename Idle, typename Write>
  void serve_stream(httplib::Response& res, ClientSlots& slots, ByteRing& ring, const char* kind, std::size_t reserve,
                    const std::string& content_type, Idle idle, Write write) {
    if (!slots.try_acquire()) {
      refuse(res, 503,
             "the live view serves " + std::to_string(config.max_clients) + " " + kind +
                 " streams at most ([outputs] http_max_clients); try again later");
      return;
    }
    // The client's place in the ring and its copy of the entry, shared by the provider's copies.
    struct Client {
      std::uint64_t cursor = 0;
      std::vector<unsigned char> entry;
    };
    auto client = std::make_shared<Client>();
    client->cursor = ring.newest_cursor();
    client->entry.reserve(reserve);
    res.set_chunked_content_provider(
        content_type,
        [this, &ring, client, idle, write](std::size_t, httplib::DataSink& sink) mutable {
          if (stopping.load()) return false;
          const ByteRing::Read r = ring.next(client->cursor, client->entry, 500);
          if (stopping.load()) return false;
          return r.got ? write(sink, client->entry, r) : idle(sink);
        },
        [&slots](bool) { slots.release(); });
  }

  static const char* mode_name(int m) { return m == kLiveModeReplay ? "replay" : "interactive"; }

  // POST /api/control/mode: the body names the mode. 400: not a mode; 409: this scene cannot run it.
  void set_mode(const httplib::Request& req, httplib::Response& res) {
    std::string body = req.body;
    const auto first = body.find_first_not_of(" \t\r\n");
    body = first == std::string::npos ? "" : body.substr(first, body.find_last_not_of(" \t\r\n") - first + 1);
    if (body != "interactive" && body != "replay") {
      refuse(res, 400, "expected the body \\\"interactive\\\" or \\\"replay\\\"");
      return;
    }
    const bool replay = body == "replay";
    if (replay && !config.replay_available) {
      refuse(res, 409, "this scene cannot replay: it names no [replay] trajectory");
      return;
    }
    if (!replay && !config.interactive_available) {
      refuse(res, 409, "this scene cannot run interactive: it has no marker with role \\\"sensor\\\" (marker 1)");
      return;
    }
    mode.store(replay ? kLiveModeReplay : kLiveModeInteractive);
    res.set_content(status_json(), "application/json");
  }

  void routes() {
    server.Get("/", guarded([](const httplib::Request&, httplib::Response& res) {
                 res.set_content(std::string(kLivePage), "text/html; charset=utf-8");
               }));
    server.Get("/api/summary", guarded([this](const httplib::Request&, httplib::Response& res) {
                 std::lock_guard lock(summary_mutex);
                 res.set_content(summary, "application/json");
               }));
    server.Get("/api/status", guarded([this](const httplib::Request&, httplib::Response& res) {
                 res.set_content(status_json(), "application/json");
               }));
    server.Get("/api/frame", guarded([this](const httplib::Request&, httplib::Response& res) {
                 std::uint64_t cursor = lines.newest_cursor();
                 std::vector<unsigned char> line;
                 if (!lines.next(cursor, line, 0).got) {
                   refuse(res, 404, "no frame yet");
                   return;
                 }
                 res.set_content(std::string(line.begin(), line.end()) + "\n", "application/json");
               }));
    server.Get("/frame.jpg", guarded([this](const httplib::Request&, httplib::Response& res) {
                 std::uint64_t cursor = frames.newest_cursor();
                 std::vector<unsigned char> jpeg_copy;
                 if (!frames.next(cursor, jpeg_copy, 0).got) {
                   refuse(res, 404, "no frame encoded yet");
                   return;
                 }
                 res.set_content(std::string(jpeg_copy.begin(), jpeg_copy.end()), "image/jpeg");
               }));
    server.Get("/stream.mjpg", guarded([this](const httplib::Request&, httplib::Response& res) {
                 serve_stream(
                     res, stream_clients, frames, "video", frames.slot_bytes(),
                     std::string("multipart/x-mixed-replace; boundary=") + kBoundary,
                     [](httplib::DataSink& sink) { return sink.is_writable(); },
                     [this](httplib::DataSink& sink, const std::vector<unsigned char>& jpeg, const ByteRing::Read& r) {
                       client_skips.fetch_add(r.skipped);
                       char head[160];
                       const int n = std::snprintf(
                           head, sizeof head,
                           "--%s\r\nContent-Type: image/jpeg\r\nContent-Length: %zu\r\nX-Frame: %llu\r\n\r\n",
                           kBoundary, jpeg.size(), static_cast<unsigned long long>(r.sequence));
                       return sink.write(head, static_cast<std::size_t>(n)) &&
                              sink.write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size()) &&
                              sink.write("\r\n", 2);
                     });
               }));
    server.Get("/events", guarded([this](const httplib::Request&, httplib::Response& res) {
                 std::string event;
                 event.reserve(kLineBytes + 64);
                 serve_stream(
                     res, event_clients, lines, "event", kLineBytes, "text/event-stream",
                     // A comment when idle: keeps proxies and the browser from timing the stream out.
                     [](httplib::DataSink& sink) { return sink.write(": idle\n\n", 8); },
                     [event](httplib::DataSink& sink, const std::vector<unsigned char>& line,
                             const ByteRing::Read& r) mutable {
                       event.assign("id: ");
                       event += std::to_string(r.sequence);
                       event += "\ndata: ";
                       event.append(line.begin(), line.end());
                       event += "\n\n";
                       return sink.write(event.data(), event.size());
                     });
               }));
    // What a control does once it is allowed.
    auto control = [this](const std::function<void(const httplib::Request&, httplib::Response&)>& act) {
      // Controls off first, then the checks of every route (guarded).
      return [this, checked = guarded(act)](const httplib::Request& req, httplib::Response& res) {
        if (!config.control) {
          res.set_header("Cache-Control", "no-store");
          refuse(res, 403, "controls are off (arkin run --http-control with a token turns them on)");
          return;
        }
        checked(req, res);
      };
    };
    // A control that always succeeds: act, then answer with the status.
    auto simple = [this](const std::function<void()>& act) {
      return [this, act](const httplib::Request&, httplib::Response& res) {
        act();
        res.set_content(status_json(), "application/json");
      };
    };
    server.Post("/api/control/pause", control(simple([this] { paused.store(true); })));
    server.Post("/api/control/resume", control(simple([this] { paused.store(false); })));
    server.Post("/api/control/repick", control(simple([this] { repicks.fetch_add(1); })));
    server.Post("/api/control/mode",
                control([this](const httplib::Request& req, httplib::Response& res) { set_mode(req, res); }));
  }
};

bool live_view_in_build() noexcept {
  return true;
}

LiveView::LiveView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

LiveView::~LiveView() {
  stop();
}

std::unique_ptr<LiveView> LiveView::start(const LiveViewConfig& config, std::string& error) {
  if (config.width <= 0 || config.height <= 0) {
    error = "live view: no frame size";
    return nullptr;
  }
  if (config.fps <= 0.0 || config.fps > 120.0 || config.quality < 1 || config.quality > 100 || config.max_clients < 1 ||
      config.max_clients > 64) {
    error = "live view: expected 0 < fps <= 120, 1 <= quality <= 100, 1 <= max_clients <= 64";
    return nullptr;
  }
  if (config.control && config.token.empty()) {
    error = "live view: controls (--http-control) need an access token (--http-token or [outputs] http_token)";
    return nullptr;
  }
  const auto jpeg_bytes = static_cast<std::size_t>(tjBufSize(config.width, config.height, TJSAMP_420));
  auto impl = std::make_unique<Impl>(config, jpeg_bytes);
  impl->encoder = tjInitCompress();
  if (impl->encoder == nullptr) {
    error = std::string("live view: libjpeg-turbo: ") + tjGetErrorStr();
    return nullptr;
  }
  impl->jpeg.resize(jpeg_bytes);
  // The worker pool: one thread per streaming client of each kind, and four for the page and the JSON endpoints.
  const auto workers = static_cast<std::size_t>(2 * config.max_clients + 4);
  impl->server.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  // A client that stops reading holds its worker for 5 s at most, then it is dropped.
  impl->server.set_write_timeout(5, 0);
  impl->server.set_read_timeout(5, 0);
  // One request a connection: a page's polls must not keep the four non-stream workers busy (a kept-alive
  // connection holds its worker until it closes), and bodies are tiny (controls have none).
  impl->server.set_keep_alive_max_count(1);
  impl->server.set_payload_max_length(4096);
  // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, which would let a second run share the port
  // (each answering half of the connections) instead of failing at start-up.
  impl->server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl->routes();
  if (config.port == 0) {
    impl->port = impl->server.bind_to_any_port(config.host);
  } else {
    impl->port = impl->server.bind_to_port(config.host, config.port) ? config.port : -1;
  }
  if (impl->port <= 0) {
    error = "live view: cannot listen on " + config.host + ":" + std::to_string(config.port) +
            " (in use, or not an address of this machine)";
    return nullptr;
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->server.listen_after_bind(); });
  // httplib's stop() does nothing before the listen loop runs: wait for it (5 s at most), so that a run that stops
  // right after start-up (a CAN interface that will not open) does not hang in stop().
  for (int i = 0; i < 500 && !impl->server.is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!impl->server.is_running()) {
    impl->server.stop();
    impl->thread.join();
    error = "live view: the server on " + config.host + ":" + std::to_string(impl->port) + " did not start";
    return nullptr;
  }
  return std::unique_ptr<LiveView>(new LiveView(std::move(impl)));
}

void LiveView::offer_frame(ImageView<const Rgb8> frame, std::uint64_t sequence, std::int64_t now_ns) {
  Impl& m = *impl_;
  const auto period_ns = static_cast<std::int64_t>(1e9 / m.config.fps);
  const bool watched = m.stream_clients.in_use() > 0;
  const std::int64_t since = now_ns - m.last_encode_ns;
  if (m.encoded_once && (since < period_ns || (!watched && since < 1'000'000'000))) return;
  if (frame.width() != m.config.width || frame.height() != m.config.height) return;
  unsigned char* out = m.jpeg.data();
  unsigned long size = m.jpeg.size();
  const int rc = tjCompress2(m.encoder, reinterpret_cast<const unsigned char*>(frame.data()), frame.width(),
                             frame.stride() * 3, frame.height(), TJPF_RGB, &out, &size, TJSAMP_420, m.config.quality,
                             TJFLAG_NOREALLOC | TJFLAG_FASTDCT);
  if (rc != 0) return;
  m.encoded.fetch_add(1);  // counted before the readers can see it
  m.frames.push(out, size, sequence);
  m.last_encode_ns = now_ns;
  m.encoded_once = true;
}

void LiveView::push_line(std::string_view json, std::uint64_t sequence) {
  impl_->lines.push(json.data(), json.size(), sequence);
}

void LiveView::set_summary(std::string json, bool ended) {
  std::lock_guard lock(impl_->summary_mutex);
  impl_->summary = std::move(json);
  impl_->ended = impl_->ended || ended;
}

const std::atomic<bool>& LiveView::pause_flag() const noexcept {
  return impl_->paused;
}
const std::atomic<std::uint64_t>& LiveView::repick_requests() const noexcept {
  return impl_->repicks;
}
const std::atomic<int>& LiveView::mode_request() const noexcept {
  return impl_->mode;
}

int LiveView::port() const noexcept {
  return impl_->port;
}

std::string LiveView::url() const {
  const std::string& h = impl_->config.host;
  const bool v6 = h.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + h + "]" : h) + ":" + std::to_string(impl_->port) + "/";
}

std::uint64_t LiveView::frames_encoded() const noexcept {
  return impl_->encoded.load();
}

std::uint64_t LiveView::refusals() const noexcept {
  return impl_->stream_clients.refusals() + impl_->event_clients.refusals();
}

void LiveView::stop() {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  impl_->frames.close();
  impl_->lines.close();
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace arkin::hal
