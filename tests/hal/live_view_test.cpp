// The live view's server in-process (hal/http/live_view.hpp): a writer thread feeding frames and lines as the sink
// thread does, clients over plain sockets. The client cap with its 503 and the slot given back on disconnect, the
// token, the MJPEG parts in frame order, the SSE ids. Runs under the sanitizers too (no OpenCV, no loop).
#include "hal/http/live_view.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace arkin::hal {
namespace {

constexpr int kWidth = 64, kHeight = 48;

// A raw HTTP/1.1 client: sends `request`, reads for `read_ms` (or until the server closes).
struct RawClient {
  int fd = -1;
  explicit RawClient(int port) {
    fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      close(fd);
      fd = -1;
    }
    timeval tv{0, 100'000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawClient() {
    if (fd >= 0) close(fd);
  }
  void send_text(const std::string& request) const {
    ASSERT_EQ(send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  }
  std::string read_for(int read_ms) const {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(read_ms);
    char buf[8192];
    while (std::chrono::steady_clock::now() < end) {
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n == 0) break;
      if (n > 0) out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  // Reads until `marker` has arrived (or read_ms): a status line, without holding the connection longer.
  std::string read_until(const std::string& marker, int read_ms) const {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(read_ms);
    char buf[8192];
    while (std::chrono::steady_clock::now() < end && out.find(marker) == std::string::npos) {
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n == 0) break;
      if (n > 0) out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
};

// The numbers after each `key` in `text` (after `then` following it, when `then` is not empty).
std::vector<std::uint64_t> numbers_after(const std::string& text, const std::string& key, const std::string& then) {
  std::vector<std::uint64_t> out;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    std::size_t digits = at + key.size();
    if (!then.empty()) {
      digits = text.find(then, digits);
      if (digits == std::string::npos) break;
      digits += then.size();
    }
    std::size_t end = digits;
    while (end < text.size() && text[end] >= '0' && text[end] <= '9') ++end;
    if (end > digits) out.push_back(std::stoull(text.substr(digits, end - digits)));
  }
  return out;
}

std::string get(int port, const std::string& path, const std::string& extra_headers = "", int read_ms = 400) {
  RawClient c(port);
  c.send_text("GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra_headers + "\r\n");
  return c.read_for(read_ms);
}

class LiveViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LiveViewConfig c;
    c.port = 0;
    c.fps = 100;
    c.max_clients = 2;
    c.token = "tk";
    c.width = kWidth;
    c.height = kHeight;
    std::string error;
    view = LiveView::start(c, error);
    ASSERT_TRUE(view) << error;
    writer = std::thread([this] {
      std::vector<Rgb8> pixels(static_cast<std::size_t>(kWidth * kHeight));
      for (std::uint64_t k = 1; !stop.load(); ++k) {
        for (Rgb8& p : pixels) p = Rgb8{static_cast<std::uint8_t>(k), 40, 200};
        view->offer_frame(ImageView<const Rgb8>(pixels.data(), kWidth, kHeight, kWidth), k,
                          static_cast<std::int64_t>(k) * 20'000'000);
        const std::string line = "{\"frame\": " + std::to_string(k) + "}";
        view->push_line(line, k);
        if (k % 10 == 0) view->set_summary("{\"frames\": " + std::to_string(k) + "}", false);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    // The tests read the newest frame and line: wait until the writer gave them (two frames encoded: the first
    // line is in; at most 2 s).
    for (int i = 0; i < 200 && view->frames_encoded() < 2; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  void TearDown() override {
    stop = true;
    if (writer.joinable()) writer.join();
    if (view) view->stop();
  }
  std::unique_ptr<LiveView> view;
  std::atomic<bool> stop{false};
  std::thread writer;
};

TEST_F(LiveViewTest, TokenIsNeededEverywhere) {
  EXPECT_EQ(get(view->port(), "/").rfind("HTTP/1.1 401", 0), 0u);
  EXPECT_EQ(get(view->port(), "/api/summary?token=nope").rfind("HTTP/1.1 401", 0), 0u);
  EXPECT_EQ(get(view->port(), "/api/summary?token=tk").rfind("HTTP/1.1 200", 0), 0u);
  const std::string frame = get(view->port(), "/api/frame", "Authorization: Bearer tk\r\n");
  EXPECT_EQ(frame.rfind("HTTP/1.1 200", 0), 0u) << frame;
  EXPECT_NE(frame.find("{\"frame\": "), std::string::npos);
  // A name that is not a loopback one (a rebound DNS name) is refused, token or not.
  RawClient rebound(view->port());
  rebound.send_text("GET /api/summary?token=tk HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(rebound.read_for(400).rfind("HTTP/1.1 403", 0), 0u);
  // Controls are off in this view: 403 even with the token.
  RawClient c(view->port());
  c.send_text(
      "POST /api/control/pause?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(c.read_for(400).rfind("HTTP/1.1 403", 0), 0u);
  EXPECT_FALSE(view->pause_flag().load());
  RawClient m(view->port());
  m.send_text(
      "POST /api/control/mode?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 6\r\nConnection: close\r\n\r\n"
      "replay");
  EXPECT_EQ(m.read_for(400).rfind("HTTP/1.1 403", 0), 0u);
  EXPECT_EQ(view->mode_request().load(), kLiveModeInteractive);
}

TEST_F(LiveViewTest, ThirdStreamRefusedAndASlotComesBackOnDisconnect) {
  auto first = std::make_unique<RawClient>(view->port());
  RawClient second(view->port());
  first->send_text("GET /stream.mjpg?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  second.send_text("GET /stream.mjpg?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const std::string a = first->read_for(500);
  const std::string b = second.read_for(500);
  EXPECT_EQ(a.rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_NE(a.find("multipart/x-mixed-replace; boundary=arkinframe"), std::string::npos);
  EXPECT_EQ(b.rfind("HTTP/1.1 200", 0), 0u);
  const std::string third = get(view->port(), "/stream.mjpg?token=tk");
  EXPECT_EQ(third.rfind("HTTP/1.1 503", 0), 0u) << third.substr(0, 200);
  EXPECT_NE(third.find("2 video streams at most"), std::string::npos);
  // Event streams have their own cap.
  RawClient events(view->port());
  events.send_text("GET /events?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const std::string e = events.read_for(400);
  EXPECT_EQ(e.rfind("HTTP/1.1 200", 0), 0u);
  // The first viewer leaves: its slot comes back once the server notices (its next write fails). Each attempt
  // waits for the server's answer: a client that left before its answer would take the slot itself, on a loaded
  // host again and again.
  first.reset();
  bool accepted = false;
  for (int attempt = 0; attempt < 30 && !accepted; ++attempt) {
    RawClient again(view->port());
    again.send_text("GET /stream.mjpg?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    accepted = again.read_until("\r\n", 5000).rfind("HTTP/1.1 200", 0) == 0;
    if (!accepted) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(accepted);
  EXPECT_GE(view->refusals(), 1u);
}

TEST_F(LiveViewTest, StreamPartsAndEventsComeInFrameOrder) {
  RawClient stream(view->port());
  stream.send_text("GET /stream.mjpg?token=tk HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const std::string s = stream.read_for(800);
  std::vector<std::uint64_t> frames;
  for (const std::uint64_t n : numbers_after(s, "Content-Type: image/jpeg\r\nContent-Length: ", "X-Frame: ")) {
    frames.push_back(n);
  }
  ASSERT_GE(frames.size(), 3u);
  // Each part's JPEG follows in its own chunk: as many start-of-image markers as parts (give or take the last).
  std::size_t soi = 0;
  for (std::size_t at = s.find("\xff\xd8\xff"); at != std::string::npos; at = s.find("\xff\xd8\xff", at + 1)) ++soi;
  EXPECT_GE(soi + 1, frames.size());
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_LT(frames[i - 1], frames[i]);
  EXPECT_GE(view->frames_encoded(), frames.size());

  RawClient events(view->port());
  events.send_text("GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer tk\r\n\r\n");
  std::string e = events.read_for(500);
  e.resize(e.rfind("}\n\n") + 1);  // whole events only
  std::vector<std::uint64_t> ids = numbers_after(e, "id: ", "");
  const std::vector<std::uint64_t> data = numbers_after(e, "data: {\"frame\": ", "");
  EXPECT_EQ(ids, data);  // the id is the frame number of the event's line
  ASSERT_GE(ids.size(), 5u);
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_EQ(ids[i], ids[i - 1] + 1);  // a reader that keeps up: all
}

TEST(LiveViewStart, StoppingRightAfterStartingDoesNotHang) {
  // A run whose CAN link fails to open stops the view a moment after starting it (ctest's timeout is the guard).
  LiveViewConfig c;
  c.port = 0;
  c.width = kWidth;
  c.height = kHeight;
  for (int i = 0; i < 20; ++i) {
    std::string error;
    std::unique_ptr<LiveView> view = LiveView::start(c, error);
    ASSERT_TRUE(view) << error;
    view->stop();
  }
}

std::string post(int port, const std::string& path, const std::string& body, const std::string& token = "tk") {
  RawClient c(port);
  c.send_text("POST " + path + (token.empty() ? "" : "?token=" + token) +
              " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/plain\r\nContent-Length: " +
              std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
  return c.read_for(400);
}

TEST(LiveViewMode, TheModeControlSetsTheRequestOnlyForAModeTheSceneCanRun) {
  LiveViewConfig c;
  c.port = 0;
  c.token = "tk";
  c.control = true;
  c.width = kWidth;
  c.height = kHeight;
  c.start_mode = kLiveModeInteractive;
  c.replay_available = false;  // a scene without a trajectory
  std::string error;
  std::unique_ptr<LiveView> view = LiveView::start(c, error);
  ASSERT_TRUE(view) << error;
  const int port = view->port();
  std::string reply = post(port, "/api/control/mode", "replay");
  EXPECT_EQ(reply.rfind("HTTP/1.1 409", 0), 0u) << reply;
  EXPECT_NE(reply.find("no [replay] trajectory"), std::string::npos) << reply;
  EXPECT_EQ(view->mode_request().load(), kLiveModeInteractive);
  reply = post(port, "/api/control/mode", "fast");
  EXPECT_EQ(reply.rfind("HTTP/1.1 400", 0), 0u) << reply;
  reply = post(port, "/api/control/mode", "interactive", "");
  EXPECT_EQ(reply.rfind("HTTP/1.1 401", 0), 0u) << reply;
  reply = get(port, "/api/status?token=tk");
  EXPECT_NE(reply.find("\"mode_requested\": \"interactive\", \"modes\": [\"interactive\"]"), std::string::npos)
      << reply;
  view->stop();

  // Both modes: the request follows the body (whitespace around it is allowed), the status says so.
  c.replay_available = true;
  view = LiveView::start(c, error);
  ASSERT_TRUE(view) << error;
  reply = post(view->port(), "/api/control/mode", "replay\n");
  EXPECT_EQ(reply.rfind("HTTP/1.1 200", 0), 0u) << reply;
  EXPECT_NE(reply.find("\"mode_requested\": \"replay\", \"modes\": [\"interactive\", \"replay\"]"), std::string::npos)
      << reply;
  EXPECT_EQ(view->mode_request().load(), kLiveModeReplay);
  EXPECT_EQ(post(view->port(), "/api/control/mode", " interactive ").rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_EQ(view->mode_request().load(), kLiveModeInteractive);
  view->stop();

  // A replay scene without marker 1 cannot run interactive; the request starts at the run's mode.
  c.start_mode = kLiveModeReplay;
  c.interactive_available = false;
  view = LiveView::start(c, error);
  ASSERT_TRUE(view) << error;
  EXPECT_EQ(view->mode_request().load(), kLiveModeReplay);
  reply = post(view->port(), "/api/control/mode", "interactive");
  EXPECT_EQ(reply.rfind("HTTP/1.1 409", 0), 0u) << reply;
  EXPECT_NE(reply.find("marker 1"), std::string::npos) << reply;
  EXPECT_EQ(view->mode_request().load(), kLiveModeReplay);
  view->stop();
}

TEST(LiveViewStart, BadConfigurationsAreRefused) {
  std::string error;
  LiveViewConfig c;
  c.port = 0;
  c.width = kWidth;
  c.height = kHeight;
  c.control = true;  // without a token
  EXPECT_FALSE(LiveView::start(c, error));
  EXPECT_NE(error.find("need an access token"), std::string::npos) << error;
  c.control = false;
  c.quality = 0;
  EXPECT_FALSE(LiveView::start(c, error));
  c.quality = 80;
  c.host = "203.0.113.7";  // not this machine's
  EXPECT_FALSE(LiveView::start(c, error));
  EXPECT_NE(error.find("cannot listen on"), std::string::npos) << error;
}

}  // namespace
}  // namespace arkin::hal
