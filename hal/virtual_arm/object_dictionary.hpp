// A CANopen object dictionary with fixed storage: entries of up to 32 bits, looked up by index/sub-index.
#pragma once

#include <cstdint>

#include "base/static_vector.hpp"
#include "hal/limits.hpp"

namespace arkin::hal {

struct OdEntry {
  enum Access : std::uint8_t { kReadOnly = 0, kReadWrite = 1 };
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 4;  // bytes: 1, 2 or 4
  Access access = kReadOnly;
  bool mappable = false;
  std::uint32_t value = 0;
};

class ObjectDictionary {
 public:
  // Start-up: false when full.
  bool add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, OdEntry::Access access, std::uint32_t value,
           bool mappable = false) noexcept {
    return entries_.push_back(OdEntry{index, sub, size, access, mappable, value});
  }
  OdEntry* find(std::uint16_t index, std::uint8_t sub) noexcept {
    for (OdEntry& e : entries_) {
      if (e.index == index && e.sub == sub) return &e;
    }
    return nullptr;
  }
  [[nodiscard]] const OdEntry* find(std::uint16_t index, std::uint8_t sub) const noexcept {
    for (const OdEntry& e : entries_) {
      if (e.index == index && e.sub == sub) return &e;
    }
    return nullptr;
  }
  [[nodiscard]] bool has_index(std::uint16_t index) const noexcept {
    for (const OdEntry& e : entries_) {
      if (e.index == index) return true;
    }
    return false;
  }
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub) const noexcept {
    const OdEntry* e = find(index, sub);
    return e ? e->value : 0;
  }
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) noexcept {
    if (OdEntry* e = find(index, sub)) e->value = value;
  }

 private:
  StaticVector<OdEntry, limits::kMaxOdEntries> entries_;
};

}  // namespace arkin::hal
