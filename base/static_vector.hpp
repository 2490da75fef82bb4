// StaticVector<T, N>: a vector with inline storage for at most N elements.
// Never allocates. Operations that would exceed N fail with a return value instead of growing.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace arkin {

template <typename T, std::size_t N>
class StaticVector {
 public:
  using value_type = T;
  using size_type = std::size_t;
  using iterator = T*;
  using const_iterator = const T*;

  // storage_ is raw on purpose: elements are constructed in it as they are added.
  // cppcheck-suppress uninitMemberVar
  StaticVector() noexcept = default;
  StaticVector(const StaticVector& other) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    for (const T& value : other) {
      emplace_back_unchecked(value);
    }
  }
  StaticVector& operator=(const StaticVector& other) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    if (this != &other) {
      clear();
      for (const T& value : other) {
        emplace_back_unchecked(value);
      }
    }
    return *this;
  }
  ~StaticVector() { clear(); }

  static constexpr size_type capacity() noexcept { return N; }
  [[nodiscard]] size_type size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == N; }

  // Returns false (and leaves the vector unchanged) when full.
  [[nodiscard]] bool push_back(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    if (full()) {
      return false;
    }
    emplace_back_unchecked(value);
    return true;
  }
  // Returns nullptr when full.
  template <typename... Args>
  T* emplace_back(Args&&... args) noexcept(std::is_nothrow_constructible_v<T, Args...>) {
    if (full()) {
      return nullptr;
    }
    return &emplace_back_unchecked(std::forward<Args>(args)...);
  }
  void pop_back() noexcept {
    if (size_ > 0) {
      --size_;
      data()[size_].~T();
    }
  }
  void clear() noexcept {
    while (size_ > 0) {
      pop_back();
    }
  }
  // Grows with value-initialised elements or shrinks; false when n > N.
  [[nodiscard]] bool resize(size_type n) noexcept(std::is_nothrow_default_constructible_v<T>) {
    if (n > N) {
      return false;
    }
    while (size_ > n) {
      pop_back();
    }
    while (size_ < n) {
      emplace_back_unchecked();
    }
    return true;
  }

  T& operator[](size_type i) noexcept { return data()[i]; }
  const T& operator[](size_type i) const noexcept { return data()[i]; }
  T& back() noexcept { return data()[size_ - 1]; }
  const T& back() const noexcept { return data()[size_ - 1]; }
  T* data() noexcept { return std::launder(reinterpret_cast<T*>(storage_)); }
  const T* data() const noexcept { return std::launder(reinterpret_cast<const T*>(storage_)); }
  iterator begin() noexcept { return data(); }
  iterator end() noexcept { return data() + size_; }
  const_iterator begin() const noexcept { return data(); }
  const_iterator end() const noexcept { return data() + size_; }

 private:
  template <typename... Args>
  T& emplace_back_unchecked(Args&&... args) {
    // cppcheck-suppress legacyUninitvar ; slot is initialised here, by the placement new
    T* slot = ::new (static_cast<void*>(storage_ + size_ * sizeof(T))) T(std::forward<Args>(args)...);
    ++size_;
    return *slot;
  }

  alignas(T) unsigned char storage_[N * sizeof(T)];
  size_type size_ = 0;
};

}  // namespace arkin
