// Status and Expected<T>: how per-frame code reports failure (no exceptions on realtime paths).
// Messages are static strings: building a Status never allocates.
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

namespace arkin {

enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,   // input outside the documented domain (NaN, wrong size, bad value)
  kCapacityExceeded,  // a fixed cap was hit; results so far are kept
  kNotFound,          // nothing to report (no marker, no solution)
  kOutOfRange,        // target outside the reachable / allowed set
  kTimeout,           // a deadline or watchdog expired
  kIoError,           // the OS said no (socket, file, device)
  kParseError,        // malformed input file
  kFault,             // a device or peer reported a fault
  kUnavailable,       // resource not present here (no CAN support, no display)
};

const char* to_string(StatusCode code) noexcept;

class [[nodiscard]] Status {
 public:
  constexpr Status() noexcept = default;
  constexpr Status(StatusCode code, const char* message) noexcept : code_(code), message_(message) {}
  static constexpr Status ok() noexcept { return {}; }

  [[nodiscard]] constexpr bool is_ok() const noexcept { return code_ == StatusCode::kOk; }
  constexpr explicit operator bool() const noexcept { return is_ok(); }
  [[nodiscard]] constexpr StatusCode code() const noexcept { return code_; }
  // Never null.
  [[nodiscard]] constexpr const char* message() const noexcept { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  const char* message_ = "ok";
};

// Either a T or a non-ok Status. T must be nothrow-movable (it lives on realtime paths).
template <typename T>
class [[nodiscard]] Expected {
  static_assert(std::is_nothrow_move_constructible_v<T>);

 public:
  Expected(T value) noexcept : has_value_(true) {  // NOLINT(google-explicit-constructor)
    ::new (static_cast<void*>(&storage_.value)) T(std::move(value));
  }
  Expected(Status status) noexcept : has_value_(false) {  // NOLINT(google-explicit-constructor)
    storage_.status =
        status.is_ok() ? Status(StatusCode::kInvalidArgument, "Expected built from an ok Status") : status;
  }
  Expected(const Expected& other) noexcept(std::is_nothrow_copy_constructible_v<T>) : has_value_(other.has_value_) {
    if (has_value_) {
      ::new (static_cast<void*>(&storage_.value)) T(other.storage_.value);
    } else {
      storage_.status = other.storage_.status;
    }
  }
  Expected(Expected&& other) noexcept : has_value_(other.has_value_) {
    if (has_value_) {
      ::new (static_cast<void*>(&storage_.value)) T(std::move(other.storage_.value));
    } else {
      storage_.status = other.storage_.status;
    }
  }
  Expected& operator=(Expected other) noexcept {
    this->~Expected();
    ::new (static_cast<void*>(this)) Expected(std::move(other));
    return *this;
  }
  ~Expected() {
    if (has_value_) {
      storage_.value.~T();
    }
  }

  [[nodiscard]] bool has_value() const noexcept { return has_value_; }
  explicit operator bool() const noexcept { return has_value_; }
  // Only when has_value().
  T& value() noexcept { return storage_.value; }
  const T& value() const noexcept { return storage_.value; }
  T& operator*() noexcept { return storage_.value; }
  const T& operator*() const noexcept { return storage_.value; }
  T* operator->() noexcept { return &storage_.value; }
  const T* operator->() const noexcept { return &storage_.value; }
  // Ok when has_value().
  [[nodiscard]] Status status() const noexcept { return has_value_ ? Status::ok() : storage_.status; }
  T value_or(T fallback) const noexcept { return has_value_ ? storage_.value : fallback; }

 private:
  union Storage {
    Storage() noexcept : status() {}
    ~Storage() {}
    Status status;
    T value;
  } storage_;
  bool has_value_;
};

}  // namespace arkin
