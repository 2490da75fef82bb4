#include "hal/virtual_arm/node_list.hpp"

#include <algorithm>
#include <cstdlib>

namespace arkin::hal {

std::string parse_node_list(const std::string& text, std::size_t max_count, std::vector<int>& ids) {
  ids.clear();
  std::size_t at = 0;
  const std::string bad = "--nodes '" + text + "': ";
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string part = text.substr(at, comma - at);
    const std::size_t dash = part.find('-');
    char* end = nullptr;
    const long lo = std::strtol(part.c_str(), &end, 10);
    long hi = lo;
    if (part.empty() || end == part.c_str()) return bad + "expected ids like 1-6 or 1,3,5";
    if (dash != std::string::npos) {
      const char* second = part.c_str() + dash + 1;
      hi = std::strtol(second, &end, 10);
      if (end == second || *end != '\0') return bad + "expected ids like 1-6 or 1,3,5";
    } else if (*end != '\0') {
      return bad + "expected ids like 1-6 or 1,3,5";
    }
    if (lo < 1 || hi > 127 || lo > hi) return bad + "node ids are 1..127, ranges low-high";
    for (long id = lo; id <= hi; ++id) {
      if (std::find(ids.begin(), ids.end(), static_cast<int>(id)) != ids.end()) return bad + "node listed twice";
      ids.push_back(static_cast<int>(id));
    }
    at = comma + 1;
  }
  if (ids.size() > max_count) return bad + "at most " + std::to_string(max_count) + " nodes";
  return {};
}

}  // namespace arkin::hal
