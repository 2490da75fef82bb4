#include "firmware_like/scene/scene_edit.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "base/config/reader.hpp"

namespace arkin::scene {
namespace {

// A block of lines [first, last] (1-based) that one table header opens.
struct Block {
  int first = 0;
  int last = 0;
};

void collect_headers(const toml::table& table, std::set<int>* lines) {
  for (const auto& [key, node] : table) {
    (void)key;
    if (const toml::table* t = node.as_table()) {
      if (!t->is_inline()) lines->insert(static_cast<int>(t->source().begin.line));
      collect_headers(*t, lines);
    } else if (const toml::array* a = node.as_array(); a != nullptr && a->is_array_of_tables()) {
      for (const toml::node& element : *a) {
        const toml::table* t = element.as_table();
        if (t != nullptr && !t->is_inline()) lines->insert(static_cast<int>(t->source().begin.line));
        if (t != nullptr) collect_headers(*t, lines);
      }
    }
  }
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool blank_or_comment(const std::string& line) {
  const std::size_t p = line.find_first_not_of(" \t\r");
  return p == std::string::npos || line[p] == '#';
}

// The block opened by the header at `header_line`: up to the next header, without the blank and comment lines
// that lead into it.
Block block_at(const std::vector<std::string>& lines, const std::set<int>& headers, int header_line) {
  const auto next = headers.upper_bound(header_line);
  int last = next == headers.end() ? static_cast<int>(lines.size()) : *next - 1;
  while (last > header_line && blank_or_comment(lines[static_cast<std::size_t>(last - 1)])) --last;
  return {header_line, last};
}

std::string replace_or_append(const std::vector<std::string>& lines, const Block* block, const std::string& table) {
  std::string out;
  if (block == nullptr) {
    for (const std::string& line : lines) out += line + "\n";
    if (!lines.empty() && !blank_or_comment(lines.back())) out += "\n";
    return out + table;
  }
  for (int i = 1; i <= static_cast<int>(lines.size()); ++i) {
    if (i == block->first) out += table;
    if (i >= block->first && i <= block->last) continue;
    out += lines[static_cast<std::size_t>(i - 1)] + "\n";
  }
  return out;
}

struct Parsed {
  std::optional<toml::table> root;
  std::string error;
};

Parsed parse(const std::string& text, const std::string& name) {
  try {
    return {toml::parse(text, name), ""};
  } catch (const toml::parse_error& e) {
    return {std::nullopt, name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description())};
  }
}

std::string number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

SceneEdit checked(std::string text, const std::string& name) {
  const LoadResult load = load_scene_from_string(text, name);
  if (!load.scene) return {"", "the edited scene would not load:\n" + load.errors};
  return {std::move(text), ""};
}

}  // namespace

SceneEdit set_pen_table(const std::string& text, const std::string& name, const Pen& pen) {
  const Parsed parsed = parse(text, name);
  if (!parsed.root) return {"", parsed.error};
  std::string table =
      "[pen]\nmarker = " + std::to_string(pen.marker_id) + "\ntip = [" + number(pen.tip_m.x(), 6) + ", " +
      number(pen.tip_m.y(), 6) + ", " + number(pen.tip_m.z(), 6) +
      "]  # metres, pen marker frame (arkin pen calibrate)\npivot_rms_m = " + number(pen.pivot_rms_m, 6) + "\n";
  const std::vector<std::string> lines = split_lines(text);
  std::set<int> headers;
  collect_headers(*parsed.root, &headers);
  const toml::node* existing = parsed.root->get("pen");
  if (existing == nullptr) return checked(replace_or_append(lines, nullptr, table), name);
  const toml::table* t = existing->as_table();
  if (t == nullptr || t->is_inline() || !headers.count(static_cast<int>(t->source().begin.line))) {
    return {"", name + ": pen is not a [pen] table with its own header; edit it by hand"};
  }
  const Block block = block_at(lines, headers, static_cast<int>(t->source().begin.line));
  return checked(replace_or_append(lines, &block, table), name);
}

SceneEdit set_frame(const std::string& text, const std::string& name, const CommunicationFrame& frame) {
  const Parsed parsed = parse(text, name);
  if (!parsed.root) return {"", parsed.error};
  const Eigen::Quaterniond q = Eigen::Quaterniond(frame.T_marker_frame.R).normalized();
  const Eigen::Vector3d& t = frame.T_marker_frame.t;
  const std::string table = "[[frames]]\nname = \"" + frame.name + "\"\nmarker = " + std::to_string(frame.marker_id) +
                            "\npose = { translation = [" + number(t.x(), 6) + ", " + number(t.y(), 6) + ", " +
                            number(t.z(), 6) + "], quaternion = [" + number(q.w(), 9) + ", " + number(q.x(), 9) + ", " +
                            number(q.y(), 9) + ", " + number(q.z(), 9) + "] }\n";
  if (frame.name.find_first_of("\"\\\n") != std::string::npos) return {"", "frame names must not contain quotes"};
  const std::vector<std::string> lines = split_lines(text);
  std::set<int> headers;
  collect_headers(*parsed.root, &headers);
  if (const toml::array* frames = parsed.root->get_as<toml::array>("frames")) {
    for (const toml::node& element : *frames) {
      const toml::table* f = element.as_table();
      if (f == nullptr || f->get_as<std::string>("name") == nullptr ||
          f->get_as<std::string>("name")->get() != frame.name) {
        continue;
      }
      if (f->is_inline() || !headers.count(static_cast<int>(f->source().begin.line))) {
        return {"", name + ": frame \"" + frame.name + "\" is not a [[frames]] table with its own header"};
      }
      const Block block = block_at(lines, headers, static_cast<int>(f->source().begin.line));
      return checked(replace_or_append(lines, &block, table), name);
    }
  }
  return checked(replace_or_append(lines, nullptr, table), name);
}

namespace {

std::string write_edit(const std::string& path, const SceneEdit& edit) {
  if (!edit.error.empty()) return edit.error;
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << edit.text;
    if (!out.flush()) return path + ": cannot write " + temporary;
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) return path + ": cannot replace the file: " + ec.message();
  return "";
}

std::string read_text(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot read the scene file";
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return "";
}

}  // namespace

std::string write_pen_table(const std::string& path, const Pen& pen) {
  std::string text;
  if (std::string e = read_text(path, &text); !e.empty()) return e;
  return write_edit(path, set_pen_table(text, path, pen));
}

std::string write_frame(const std::string& path, const CommunicationFrame& frame) {
  std::string text;
  if (std::string e = read_text(path, &text); !e.empty()) return e;
  return write_edit(path, set_frame(text, path, frame));
}

}  // namespace arkin::scene
