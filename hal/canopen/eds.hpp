// Reading an EDS / DCF (CiA 306 electronic data sheet, INI text): which objects a device has, their data
// types, access and defaults, so a master can learn which optional objects a drive has and which are
// writable before it talks to it. Start-up only (allocates, no exceptions).
//
// Accepts what real files contain: ';' comment lines, CRLF, a UTF-8 byte-order mark, case-insensitive
// section names and keys, numbers as 0x.., decimal or 0-prefixed octal, CompactSubObj arrays, object
// sections not listed in [MandatoryObjects]/[OptionalObjects]/[ManufacturerObjects], and a DCF's
// ParameterValue (used when there is no DefaultValue). Anything else is an error naming file and line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace arkin::hal::canopen {

struct EdsObject {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::string name;
  // CiA 301 data type index: 0x0005 UNSIGNED8, 0x0006 UNSIGNED16, 0x0007 UNSIGNED32, 0x0002 INTEGER8,
  // 0x0003 INTEGER16, 0x0004 INTEGER32, 0x0009 VISIBLE_STRING
  std::uint16_t data_type = 0;
  std::string access;  // lower-case as written: ro, wo, rw, rwr, rww, const
  bool pdo_mapping = false;
  std::string default_value;                     // as written (may be empty, may be $NODEID+0x180)
  [[nodiscard]] bool writable() const noexcept;  // rw, wo, rwr, rww
};

struct Eds {
  std::string file;
  std::string vendor_name, product_name;
  std::uint32_t vendor_number = 0, product_number = 0;
  std::vector<EdsObject> objects;  // variables and the sub-entries of records/arrays (a plain VAR has sub 0)
  [[nodiscard]] const EdsObject* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  [[nodiscard]] bool has_index(std::uint16_t index) const noexcept;
};

// Empty on success; else every problem, one per line, "file:line: problem".
std::string parse_eds(std::string_view text, const std::string& name, Eds& out);
std::string load_eds(const std::string& path, Eds& out);

}  // namespace arkin::hal::canopen
