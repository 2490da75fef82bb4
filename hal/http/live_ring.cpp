#include "hal/http/live_ring.hpp"

#include <chrono>
#include <cstring>
#include <string>

#include "hal/http/live_view.hpp"

namespace arkin::hal {

ByteRing::ByteRing(std::size_t slots, std::size_t slot_bytes)
    : slots_(slots == 0 ? 1 : slots), slot_bytes_(slot_bytes) {
  for (Slot& s : slots_) s.bytes.resize(slot_bytes_);
}

bool ByteRing::push(const void* data, std::size_t size, std::uint64_t sequence) {
  std::lock_guard lock(mutex_);
  if (size > slot_bytes_) {
    ++refused_;
    return false;
  }
  Slot& s = slots_[head_ % slots_.size()];
  if (size > 0) std::memcpy(s.bytes.data(), data, size);
  s.size = size;
  s.sequence = sequence;
  ++head_;
  arrived_.notify_all();
  return true;
}

ByteRing::Read ByteRing::next(std::uint64_t& cursor, std::vector<unsigned char>& out, int timeout_ms) {
  std::unique_lock lock(mutex_);
  arrived_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return closed_ || head_ > cursor; });
  Read r;
  if (closed_ || head_ <= cursor) return r;
  const std::uint64_t oldest = head_ > slots_.size() ? head_ - slots_.size() : 0;
  if (cursor < oldest) {
    r.skipped = oldest - cursor;
    cursor = oldest;
  }
  const Slot& s = slots_[cursor % slots_.size()];
  out.resize(s.size);
  if (s.size > 0) std::memcpy(out.data(), s.bytes.data(), s.size);
  r.got = true;
  r.sequence = s.sequence;
  ++cursor;
  return r;
}

std::uint64_t ByteRing::newest_cursor() const {
  std::lock_guard lock(mutex_);
  return head_ == 0 ? 0 : head_ - 1;
}

void ByteRing::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  arrived_.notify_all();
}

std::uint64_t ByteRing::pushed() const {
  std::lock_guard lock(mutex_);
  return head_;
}

std::uint64_t ByteRing::refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

bool ClientSlots::try_acquire() noexcept {
  int current = in_use_.load();
  while (current < capacity_) {
    if (in_use_.compare_exchange_weak(current, current + 1)) return true;
  }
  refusals_.fetch_add(1);
  return false;
}

void ClientSlots::release() noexcept {
  in_use_.fetch_sub(1);
}

bool token_matches(std::string_view expected, std::string_view given) noexcept {
  if (expected.empty()) return true;
  unsigned char diff = expected.size() == given.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    diff = static_cast<unsigned char>(diff | (static_cast<unsigned char>(expected[i]) ^ g));
  }
  return diff == 0;
}

std::string_view request_token(std::string_view authorization_header, std::string_view token_param) noexcept {
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization_header.substr(0, kBearer.size()) == kBearer) return authorization_header.substr(kBearer.size());
  return token_param;
}

namespace {
bool is_loopback_name(std::string_view host) noexcept {
  if (host == "localhost" || host == "::1") return true;
  // 127.x.y.z: digits and dots only, four parts.
  if (host.substr(0, 4) != "127." || host.size() > 15) return false;
  int dots = 0;
  for (char c : host) {
    if (c == '.')
      ++dots;
    else if (c < '0' || c > '9')
      return false;
  }
  return dots == 3;
}
}  // namespace

bool host_header_allowed(std::string_view bound_host, std::string_view host_header) noexcept {
  if (!is_loopback_name(bound_host)) return true;
  std::string_view name = host_header;
  if (!name.empty() && name.front() == '[') {  // [::1]:8080
    const std::size_t close = name.find(']');
    if (close == std::string_view::npos) return false;
    name = name.substr(1, close - 1);
  } else if (const std::size_t colon = name.rfind(':'); colon != std::string_view::npos) {
    name = name.substr(0, colon);
  }
  return is_loopback_name(name);
}

// Also in builds without the view, so that a bad address is refused the same way everywhere.
std::string parse_http_address(const std::string& text, std::string& host, int& port) {
  const std::size_t colon = text.rfind(':');
  const std::string port_text = colon == std::string::npos ? text : text.substr(colon + 1);
  std::string h = colon == std::string::npos ? "" : text.substr(0, colon);
  if (h.size() >= 2 && h.front() == '[' && h.back() == ']') h = h.substr(1, h.size() - 2);
  if (port_text.empty() || port_text.find_first_not_of("0123456789") != std::string::npos || port_text.size() > 5 ||
      std::stoi(port_text) > 65535) {
    return "http address \"" + text + "\": expected HOST:PORT, :PORT or PORT with 0 <= PORT <= 65535";
  }
  host = h.empty() ? "127.0.0.1" : h;
  port = std::stoi(port_text);
  return "";
}

}  // namespace arkin::hal
