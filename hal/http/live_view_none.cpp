// The live view in builds without cpp-httplib or libjpeg-turbo: start() says it is not in this build.
#include "hal/http/live_view.hpp"

namespace arkin::hal {

struct LiveView::Impl {
  std::atomic<bool> paused{false};
  std::atomic<std::uint64_t> repicks{0};
  std::atomic<int> mode{kLiveModeInteractive};
};

bool live_view_in_build() noexcept {
  return false;
}

LiveView::LiveView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LiveView::~LiveView() = default;

std::unique_ptr<LiveView> LiveView::start(const LiveViewConfig& /*config*/, std::string& error) {
  error = "the live view (--http) is not in this build (no cpp-httplib / libjpeg-turbo)";
  return nullptr;
}

void LiveView::offer_frame(ImageView<const Rgb8> /*frame*/, std::uint64_t /*sequence*/, std::int64_t /*now_ns*/) {}
void LiveView::push_line(std::string_view /*json*/, std::uint64_t /*sequence*/) {}
void LiveView::set_summary(std::string /*json*/, bool /*ended*/) {}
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
  return 0;
}
std::string LiveView::url() const {
  return "";
}
std::uint64_t LiveView::frames_encoded() const noexcept {
  return 0;
}
std::uint64_t LiveView::refusals() const noexcept {
  return 0;
}
void LiveView::stop() {}

}  // namespace arkin::hal
