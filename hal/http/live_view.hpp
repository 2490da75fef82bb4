// The live operator view (`arkin run --http ADDR:PORT`, `[outputs] http`): an HTTP server on the output side that
// serves the augmented frames as MJPEG, a page with the stream and the run's health, JSON endpoints and a
// Server-Sent Events stream of per-frame telemetry (docs/LIVE_VIEW.md).
//
// Threads: the sink thread feeds it (offer_frame, push_line, set_summary: JPEG encoding through libjpeg-turbo at
// the configured rate into a fixed ring); cpp-httplib's worker pool (a fixed number of threads) serves the
// clients, each reading the rings with its own cursor. Neither is a realtime thread, and nothing here is called
// from the frame or CAN threads: a slow client waits on its own socket, loses its oldest frames (drop-oldest),
// and never slows the loop.
//
// Endpoints (all read-only; every one needs the token when one is set: "Authorization: Bearer T" or "?token=T"):
//   GET /              the page (embedded, no downloads)
//   GET /stream.mjpg   multipart/x-mixed-replace JPEG stream          (at most max_clients at once, else 503)
//   GET /events        text/event-stream, one event per frame: the per-frame JSON line (at most max_clients)
//   GET /frame.jpg     the newest JPEG
//   GET /api/summary   the run's summary, the keys of summary.json (live while running, final after)
//   GET /api/frame     the newest per-frame JSON line
//   GET /api/status    the view's own state: clients, refusals, frames encoded, paused, ended
//   POST /api/control/pause, /api/control/resume, /api/control/repick (the pen's pick starts again),
//        /api/control/mode (body "interactive" or "replay": 409 when the scene cannot run it, 400 otherwise)
//                      only with control on (--http-control) and a token
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "base/image_view.hpp"

namespace arkin::hal {

struct LiveViewConfig {
  std::string host = "127.0.0.1";  // localhost unless told otherwise
  int port = 8080;                 // 0: any free port (live_view.port() tells which)
  double fps = 10.0;               // JPEG frames per second at most (wall clock)
  int quality = 80;                // JPEG quality 1..100
  int max_clients = 8;             // streaming clients of each kind (MJPEG, SSE); past it: 503
  std::string token;               // empty: no token asked
  bool control = false;            // pause / resume (needs a token)
  int width = 0, height = 0;       // the frames' size
  std::string info_json = "{}";    // static facts for the page: scene, mode, robot (a JSON object)
  // The modes (kLiveModeInteractive / kLiveModeReplay): the one the run starts in, and which the scene can run
  // (replay: it names a trajectory; interactive: it has the sensor marker).
  int start_mode = 0;
  bool interactive_available = true;
  bool replay_available = false;
};

inline constexpr int kLiveModeInteractive = 0;
inline constexpr int kLiveModeReplay = 1;

// "HOST:PORT", ":PORT" (localhost) or "PORT" -> host and port; an error text, or empty.
std::string parse_http_address(const std::string& text, std::string& host, int& port);

// True when this build has the live view (cpp-httplib and libjpeg-turbo were found).
bool live_view_in_build() noexcept;

class LiveView {
 public:
  // Binds and starts serving; null with `error` set when the address cannot be bound or the config is wrong.
  static std::unique_ptr<LiveView> start(const LiveViewConfig& config, std::string& error);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // Sink thread. Encodes `frame` when the rate allows it (and someone watches, or once a second for /frame.jpg).
  void offer_frame(ImageView<const Rgb8> frame, std::uint64_t sequence, std::int64_t now_ns);
  // Sink thread. One per-frame JSON line (without the newline).
  void push_line(std::string_view json, std::uint64_t sequence);
  // Sink thread (or the main thread at the end). The summary JSON; `ended`: the run is over.
  void set_summary(std::string json, bool ended);

  // Set by POST /api/control/pause (and cleared by resume); read by the capture thread (lock-free atomic).
  [[nodiscard]] const std::atomic<bool>& pause_flag() const noexcept;
  // Counts POST /api/control/repick (same rules); the frame thread restarts the pen's pick when it moves on.
  [[nodiscard]] const std::atomic<std::uint64_t>& repick_requests() const noexcept;
  // The mode asked for by POST /api/control/mode (kLiveModeInteractive / kLiveModeReplay; starts at the run's
  // mode); the frame thread reads it once per frame and switches when it differs from the mode in force.
  [[nodiscard]] const std::atomic<int>& mode_request() const noexcept;
  [[nodiscard]] int port() const noexcept;
  [[nodiscard]] std::string url() const;  // "http://HOST:PORT/"
  [[nodiscard]] std::uint64_t frames_encoded() const noexcept;
  [[nodiscard]] std::uint64_t refusals() const noexcept;
  // Stops serving: wakes every stream, joins the server (also done by the destructor).
  void stop();

  struct Impl;

 private:
  explicit LiveView(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace arkin::hal
