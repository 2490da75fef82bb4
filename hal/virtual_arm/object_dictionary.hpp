// A CANopen object dictionary with fixed storage, looked up by index/sub-index: numeric entries of up to
// 32 bits, and VISIBLE_STRING entries kept in a fixed character pool inside the dictionary (so copying a
// dictionary keeps its strings valid). Every entry carries its name and CiA 301 data type, for the EDS.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "base/static_vector.hpp"
#include "hal/limits.hpp"

namespace arkin::hal {

// CiA 301 data type indices (the EDS's DataType).
enum class OdType : std::uint16_t {
  kInteger8 = 0x0002,
  kInteger16 = 0x0003,
  kInteger32 = 0x0004,
  kUnsigned8 = 0x0005,
  kUnsigned16 = 0x0006,
  kUnsigned32 = 0x0007,
  kVisibleString = 0x0009,
};

// Bytes of a numeric type; 0 for strings (their length is the text's).
constexpr std::uint8_t od_type_size(OdType type) noexcept {
  switch (type) {
    case OdType::kInteger8:
    case OdType::kUnsigned8: return 1;
    case OdType::kInteger16:
    case OdType::kUnsigned16: return 2;
    case OdType::kInteger32:
    case OdType::kUnsigned32: return 4;
    case OdType::kVisibleString: return 0;
  }
  return 0;
}

struct OdEntry {
  // kConst: fixed for the device's life (identity, strings); kReadOnly: the device changes it.
  enum Access : std::uint8_t { kReadOnly = 0, kReadWrite = 1, kConst = 2 };
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 4;  // bytes: 1, 2 or 4; for a string its present length
  Access access = kReadOnly;
  bool mappable = false;
  OdType type = OdType::kUnsigned32;
  std::uint32_t value = 0;    // numeric value; for a string its offset in the pool
  std::uint8_t capacity = 0;  // string: bytes reserved in the pool
  const char* name = "";      // the EDS ParameterName (static text)
  [[nodiscard]] bool is_string() const noexcept { return type == OdType::kVisibleString; }
};

// A record or array (an index with sub-indices): its own name for the EDS. Plain variables need none.
struct OdObject {
  enum Kind : std::uint8_t { kArray = 0x8, kRecord = 0x9 };  // the EDS ObjectType
  std::uint16_t index = 0;
  Kind kind = kRecord;
  const char* name = "";
};

class ObjectDictionary {
 public:
  // Start-up: false when full.
  bool add(std::uint16_t index, std::uint8_t sub, const char* name, OdType type, OdEntry::Access access,
           std::uint32_t value, bool mappable = false) noexcept {
    OdEntry e;
    e.index = index;
    e.sub = sub;
    e.size = od_type_size(type);
    e.access = access;
    e.mappable = mappable;
    e.type = type;
    e.value = value;
    e.name = name;
    return entries_.push_back(e);
  }
  // A VISIBLE_STRING of at most `capacity` bytes (the text is cut there).
  bool add_string(std::uint16_t index, std::uint8_t sub, const char* name, OdEntry::Access access,
                  std::string_view text, std::uint8_t capacity) noexcept {
    if (pool_used_ + capacity > pool_.size()) return false;
    OdEntry e;
    e.index = index;
    e.sub = sub;
    e.access = access;
    e.type = OdType::kVisibleString;
    e.value = static_cast<std::uint32_t>(pool_used_);
    e.capacity = capacity;
    e.name = name;
    if (!entries_.push_back(e)) return false;
    pool_used_ += capacity;
    (void)set_string(index, sub, text);
    return true;
  }
  bool add_object(std::uint16_t index, OdObject::Kind kind, const char* name) noexcept {
    return objects_.push_back(OdObject{index, kind, name});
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
  [[nodiscard]] const OdObject* find_object(std::uint16_t index) const noexcept {
    for (const OdObject& o : objects_) {
      if (o.index == index) return &o;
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
    return e && !e->is_string() ? e->value : 0;
  }
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) noexcept {
    if (OdEntry* e = find(index, sub); e && !e->is_string()) e->value = value;
  }
  // A string entry's present text (empty for anything else).
  [[nodiscard]] std::string_view text(const OdEntry& e) const noexcept {
    if (!e.is_string()) return {};
    return {pool_.data() + e.value, e.size};
  }
  // False when the entry is not a string or the text does not fit its capacity.
  bool set_string(std::uint16_t index, std::uint8_t sub, std::string_view text) noexcept {
    OdEntry* e = find(index, sub);
    if (!e || !e->is_string() || text.size() > e->capacity) return false;
    if (!text.empty()) std::memcpy(pool_.data() + e->value, text.data(), text.size());
    e->size = static_cast<std::uint8_t>(text.size());
    return true;
  }
  [[nodiscard]] const StaticVector<OdEntry, limits::kMaxOdEntries>& entries() const noexcept { return entries_; }

 private:
  StaticVector<OdEntry, limits::kMaxOdEntries> entries_;
  StaticVector<OdObject, limits::kMaxOdObjects> objects_;
  std::array<char, limits::kOdStringPool> pool_{};
  std::size_t pool_used_ = 0;
};

}  // namespace arkin::hal
