#include "tests/firmware_like/stage_work/callgrind_dump.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace arkin::stage_work {
namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// The first number of "totals: 123 ..." (events: Ir first; further events, if any, follow).
std::int64_t first_number(std::string_view rest) {
  while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
  std::int64_t value = -1;
  const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
  return ec == std::errc() && end != rest.data() ? value : -1;
}

}  // namespace

CallgrindDump parse_callgrind_dump(const std::string& text, const std::string& file) {
  CallgrindDump dump;
  dump.file = file;
  std::int64_t summary = -1;
  std::istringstream lines(text);
  std::string line;
  constexpr std::string_view kClient = "desc: Trigger: Client Request: ";
  while (std::getline(lines, line)) {
    const std::string_view l(line);
    if (starts_with(l, kClient)) {
      dump.trigger = std::string(l.substr(kClient.size()));
    } else if (starts_with(l, "desc: Trigger: Program termination")) {
      dump.termination = true;
    } else if (starts_with(l, "totals:")) {
      dump.instructions = first_number(l.substr(7));
    } else if (starts_with(l, "summary:")) {
      summary = first_number(l.substr(8));
    }
  }
  if (dump.instructions < 0) {
    dump.instructions = summary;
  }
  return dump;
}

std::vector<CallgrindDump> read_callgrind_dumps(const std::string& folder, const std::string& prefix,
                                                std::string* error) {
  namespace fs = std::filesystem;
  std::vector<std::pair<long, CallgrindDump>> numbered;
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) {
    *error = "cannot read folder " + folder + ": " + ec.message();
    return {};
  }
  for (const fs::directory_entry& entry : it) {
    const std::string name = entry.path().filename().string();
    if (!starts_with(name, prefix)) continue;
    const std::string_view suffix = std::string_view(name).substr(prefix.size());
    long n = 1L << 30;  // termination dump (no suffix) sorts last
    if (!suffix.empty()) {
      if (suffix.front() != '.') continue;
      const auto [end, parse] = std::from_chars(suffix.data() + 1, suffix.data() + suffix.size(), n);
      if (parse != std::errc() || end != suffix.data() + suffix.size()) continue;
    }
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    CallgrindDump dump = parse_callgrind_dump(text.str(), entry.path().string());
    if (dump.instructions < 0) {
      *error = entry.path().string() + ": no 'totals:' or 'summary:' line (not a callgrind dump?)";
      return {};
    }
    numbered.emplace_back(n, std::move(dump));
  }
  std::sort(numbered.begin(), numbered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<CallgrindDump> dumps;
  dumps.reserve(numbered.size());
  for (auto& [n, dump] : numbered) dumps.push_back(std::move(dump));
  return dumps;
}

}  // namespace arkin::stage_work
