#include "hal/canopen/eds.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace arkin::hal::canopen {

namespace {

struct Value {
  std::string text;
  int line = 0;
};

struct Section {
  std::string name;  // as written
  int line = 0;
  std::map<std::string, Value> keys;  // lower-case key
};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// A CiA 306 number: 0x.. hex, 0-prefixed octal, or decimal; a trailing "; comment" is ignored.
bool parse_number(std::string_view s, std::uint64_t max, std::uint64_t& out) {
  if (const std::size_t semicolon = s.find(';'); semicolon != std::string_view::npos) s = s.substr(0, semicolon);
  s = trim(s);
  if (s.empty()) return false;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.size() > 1 && s[0] == '0') {
    base = 8;
    s.remove_prefix(1);
  }
  std::uint64_t v = 0;
  for (char c : s) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    if (digit < 0 || digit >= base) return false;
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(digit);
    if (v > max) return false;
  }
  out = v;
  return true;
}

bool parse_hex(std::string_view s, std::uint32_t max, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
    v = v * 16 +
        static_cast<std::uint32_t>(std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(c) - 'a' + 10);
  }
  if (v > max) return false;
  out = v;
  return true;
}

// "1018" -> index; "1018sub2" -> index and sub. Other sections (FileInfo, 1018Name, ...) are not objects.
bool object_section(const std::string& name, std::uint16_t& index, int& sub) {
  const std::string l = lower(name);
  const std::size_t at = l.find("sub");
  std::uint32_t i = 0, s = 0;
  if (at == std::string::npos) {
    if (l.size() != 4 || !parse_hex(l, 0xFFFF, i)) return false;
    index = static_cast<std::uint16_t>(i);
    sub = -1;
    return true;
  }
  if (at != 4 || !parse_hex(l.substr(0, 4), 0xFFFF, i) || !parse_hex(l.substr(at + 3), 0xFF, s)) return false;
  index = static_cast<std::uint16_t>(i);
  sub = static_cast<int>(s);
  return true;
}

class Parser {
 public:
  Parser(const std::string& file) : file_(file) {}

  void problem(int line, const std::string& what) {
    errors_ += file_ + ":" + std::to_string(line) + ": " + what + "\n";
  }
  std::string& errors() { return errors_; }

  void read(std::string_view text) {
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    int line_no = 0;
    Section* current = nullptr;
    std::size_t at = 0;
    while (at < text.size()) {
      std::size_t end = text.find_first_of("\r\n", at);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view raw = text.substr(at, end - at);
      at = end;
      if (at < text.size() && text[at] == '\r') ++at;
      if (at < text.size() && text[at] == '\n') ++at;
      ++line_no;
      const std::string_view line = trim(raw);
      if (line.empty() || line[0] == ';' || line[0] == '#') continue;
      if (line[0] == '[') {
        const std::size_t close = line.find(']');
        if (close == std::string_view::npos) {
          problem(line_no, "section header without ']'");
          current = nullptr;
          continue;
        }
        const std::string name(trim(line.substr(1, close - 1)));
        const std::string key = lower(name);
        if (name.empty()) {
          problem(line_no, "empty section name");
          current = nullptr;
          continue;
        }
        if (const auto it = sections_.find(key); it != sections_.end()) {
          problem(line_no, "section [" + name + "] repeated (first at line " + std::to_string(it->second.line) + ")");
          current = nullptr;
          continue;
        }
        Section& s = sections_[key];
        s.name = name;
        s.line = line_no;
        current = &s;
        continue;
      }
      const std::size_t eq = line.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        problem(line_no, "expected [section] or key=value, got '" + std::string(line.substr(0, 40)) + "'");
        continue;
      }
      if (!current) continue;  // keys of a section already reported as broken
      current->keys[lower(trim(line.substr(0, eq)))] = Value{std::string(trim(line.substr(eq + 1))), line_no};
    }
  }

  const Section* section(const std::string& lower_name) const {
    const auto it = sections_.find(lower_name);
    return it == sections_.end() ? nullptr : &it->second;
  }
  const std::map<std::string, Section>& sections() const { return sections_; }

  // A numeric key; `required` keys that are missing are reported.
  bool number(const Section& s, const char* key, std::uint64_t max, std::uint64_t& out, bool required) {
    const auto it = s.keys.find(lower(key));
    if (it == s.keys.end()) {
      if (required) problem(s.line, "[" + s.name + "] has no " + key);
      return false;
    }
    if (!parse_number(it->second.text, max, out)) {
      problem(it->second.line, "[" + s.name + "] " + key + ": expected a number up to " + std::to_string(max) +
                                   " (0x.. or decimal), got '" + it->second.text + "'");
      return false;
    }
    return true;
  }
  static std::string text(const Section& s, const char* key) {
    const auto it = s.keys.find(lower(key));
    return it == s.keys.end() ? std::string() : it->second.text;
  }

 private:
  std::string file_;
  std::string errors_;
  std::map<std::string, Section> sections_;
};

bool valid_access(const std::string& a) {
  return a == "ro" || a == "wo" || a == "rw" || a == "rwr" || a == "rww" || a == "const";
}

// One variable (a VAR section, or a sub-index section of a record/array).
void read_variable(Parser& p, const Section& s, std::uint16_t index, std::uint8_t sub, Eds& out) {
  EdsObject o;
  o.index = index;
  o.sub = sub;
  o.name = Parser::text(s, "ParameterName");
  if (o.name.empty()) p.problem(s.line, "[" + s.name + "] has no ParameterName");
  std::uint64_t v = 0;
  if (p.number(s, "DataType", 0xFFFF, v, true)) o.data_type = static_cast<std::uint16_t>(v);
  o.access = lower(Parser::text(s, "AccessType"));
  if (o.access.empty()) {
    p.problem(s.line, "[" + s.name + "] has no AccessType");
  } else if (!valid_access(o.access)) {
    p.problem(s.keys.at("accesstype").line,
              "[" + s.name + "] AccessType: expected ro, wo, rw, rwr, rww or const, got '" + o.access + "'");
  }
  if (p.number(s, "PDOMapping", 1, v, false)) o.pdo_mapping = v != 0;
  o.default_value = s.keys.count("defaultvalue") ? Parser::text(s, "DefaultValue") : Parser::text(s, "ParameterValue");
  out.objects.push_back(std::move(o));
}

void read_object(Parser& p, const Section& s, std::uint16_t index, Eds& out) {
  std::uint64_t type = 0x7;
  if (s.keys.count("objecttype") && !p.number(s, "ObjectType", 0xFF, type, true)) return;
  if (type == 0x5 || type == 0x6) return;  // DEFTYPE / DEFSTRUCT: data type definitions, not objects
  if (type == 0x7 || type == 0x2) {        // VAR, DOMAIN
    read_variable(p, s, index, 0, out);
    return;
  }
  if (type != 0x8 && type != 0x9) {
    p.problem(s.keys.at("objecttype").line, "[" + s.name + "] ObjectType: expected 0x2, 0x7, 0x8 or 0x9, got '" +
                                                Parser::text(s, "ObjectType") + "'");
    return;
  }
  std::uint64_t compact = 0;
  if (p.number(s, "CompactSubObj", 0xFE, compact, false) && compact > 0) {
    // CompactSubObj: sub 0 holds the count, subs 1..N share the object's type, access and mapping.
    EdsObject count;
    count.index = index;
    count.name = "Number of entries";
    count.data_type = 0x0005;
    count.access = "ro";
    count.default_value = std::to_string(compact);
    out.objects.push_back(count);
    const std::size_t problems_before = p.errors().size();
    for (std::uint64_t i = 1; i <= compact && p.errors().size() == problems_before; ++i) {  // report once
      read_variable(p, s, index, static_cast<std::uint8_t>(i), out);
      out.objects.back().name += " " + std::to_string(i);
    }
    return;
  }
  std::uint64_t declared = 0;
  (void)p.number(s, "SubNumber", 0xFF, declared, false);
  std::size_t found = 0;
  for (const auto& [key, sub_section] : p.sections()) {
    std::uint16_t i = 0;
    int sub = -1;
    if (!object_section(sub_section.name, i, sub) || i != index || sub < 0) continue;
    read_variable(p, sub_section, index, static_cast<std::uint8_t>(sub), out);
    ++found;
  }
  if (found == 0) p.problem(s.line, "[" + s.name + "] is a record/array without any [" + s.name + "subN] section");
  if (s.keys.count("subnumber") && declared != found) {
    p.problem(s.keys.at("subnumber").line, "[" + s.name + "] SubNumber=" + Parser::text(s, "SubNumber") + " but " +
                                               std::to_string(found) + " sub-index sections");
  }
}

}  // namespace

bool EdsObject::writable() const noexcept {
  return access == "rw" || access == "wo" || access == "rwr" || access == "rww";
}

const EdsObject* Eds::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (const EdsObject& o : objects) {
    if (o.index == index && o.sub == sub) return &o;
  }
  return nullptr;
}

bool Eds::has_index(std::uint16_t index) const noexcept {
  return std::any_of(objects.begin(), objects.end(), [&](const EdsObject& o) { return o.index == index; });
}

std::string parse_eds(std::string_view text, const std::string& name, Eds& out) {
  out = Eds{};
  out.file = name;
  Parser p(name);
  p.read(text);
  const Section* device = p.section("deviceinfo");
  if (!device) {
    p.problem(1, "no [DeviceInfo] section (is this an EDS?)");
  } else {
    out.vendor_name = Parser::text(*device, "VendorName");
    out.product_name = Parser::text(*device, "ProductName");
    std::uint64_t v = 0;
    if (p.number(*device, "VendorNumber", 0xFFFFFFFFu, v, false)) out.vendor_number = static_cast<std::uint32_t>(v);
    if (p.number(*device, "ProductNumber", 0xFFFFFFFFu, v, false)) out.product_number = static_cast<std::uint32_t>(v);
  }
  // Every listed object needs its section; sections not listed are read all the same.
  for (const char* list : {"mandatoryobjects", "optionalobjects", "manufacturerobjects"}) {
    const Section* s = p.section(list);
    if (!s) continue;
    std::uint64_t count = 0;
    if (!p.number(*s, "SupportedObjects", 0xFFFF, count, true)) continue;
    for (std::uint64_t i = 1; i <= count; ++i) {
      std::uint64_t index = 0;
      if (!p.number(*s, std::to_string(i).c_str(), 0xFFFF, index, true)) continue;
      char key[8];
      std::snprintf(key, sizeof(key), "%04x", static_cast<unsigned>(index));
      if (!p.section(key)) {
        p.problem(s->keys.at(std::to_string(i)).line,
                  "[" + s->name + "] lists object " + std::string(key) + " but there is no [" + key + "] section");
      }
    }
  }
  for (const auto& [key, s] : p.sections()) {
    std::uint16_t index = 0;
    int sub = -1;
    if (!object_section(s.name, index, sub)) continue;
    if (sub >= 0) {
      char parent[8];
      std::snprintf(parent, sizeof(parent), "%04x", index);
      if (!p.section(parent)) p.problem(s.line, "[" + s.name + "] without its object section [" + parent + "]");
      continue;
    }
    read_object(p, s, index, out);
  }
  std::sort(out.objects.begin(), out.objects.end(), [](const EdsObject& a, const EdsObject& b) {
    return a.index != b.index ? a.index < b.index : a.sub < b.sub;
  });
  return std::move(p.errors());
}

std::string load_eds(const std::string& path, Eds& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out = Eds{};
    out.file = path;
    return path + ":0: cannot open the file\n";
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_eds(text.str(), path, out);
}

}  // namespace arkin::hal::canopen
