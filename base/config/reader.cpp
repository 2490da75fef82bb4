// toml++'s implementation is compiled here, once for the whole program.
#define TOML_IMPLEMENTATION
#include "base/config/reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace arkin::config {

std::string Errors::text() const {
  std::string out;
  for (const std::string& message : messages_) {
    out += message;
    out += '\n';
  }
  return out;
}

std::string describe(const toml::node& node) {
  if (const auto* s = node.as_string()) {
    return "\"" + s->get() + "\"";
  }
  if (const auto* i = node.as_integer()) {
    return std::to_string(i->get());
  }
  if (const auto* f = node.as_floating_point()) {
    std::ostringstream out;
    out << f->get();
    return out.str();
  }
  if (const auto* b = node.as_boolean()) {
    return b->get() ? "true" : "false";
  }
  if (node.is_table()) {
    return "a table";
  }
  if (node.is_array()) {
    return "an array";
  }
  return "a date/time";
}

Reader::Reader(const std::shared_ptr<const toml::table>& root, std::string file, std::shared_ptr<Errors> errors)
    : Reader(root, root.get(), std::move(file), "", std::move(errors)) {}

Reader::Reader(std::shared_ptr<const toml::table> root, const toml::table* table, std::string file, std::string prefix,
               std::shared_ptr<Errors> errors)
    : root_(std::move(root)),
      table_(table),
      file_(std::move(file)),
      prefix_(std::move(prefix)),
      errors_(std::move(errors)) {}

std::string Reader::path_of(std::string_view key) const {
  if (prefix_.empty()) {
    return std::string(key);
  }
  return prefix_ + "." + std::string(key);
}

std::string Reader::location_of(std::string_view key) const {
  const toml::node* node = find(key);
  // An absent key is reported at its table's header; keys missing at the top level have no line.
  if (node == nullptr && (table_ == nullptr || table_ == root_.get())) {
    return file_;
  }
  const toml::source_region& source = node != nullptr ? node->source() : table_->source();
  if (source.begin.line == 0) {
    return file_;
  }
  return file_ + ":" + std::to_string(source.begin.line);
}

void Reader::error(std::string_view key, std::string_view problem) const {
  errors_->add(location_of(key) + ": " + path_of(key) + ": " + std::string(problem));
}

const toml::node* Reader::find(std::string_view key) const {
  return table_ == nullptr ? nullptr : table_->get(key);
}

bool Reader::has(std::string_view key) const {
  return find(key) != nullptr;
}

void Reader::type_error(std::string_view key, std::string_view expected, const toml::node& got) const {
  error(key, "expected " + std::string(expected) + ", got " + describe(got));
}

void Reader::missing(std::string_view key, std::string_view expected) const {
  if (table_ == nullptr) {
    return;  // the absent table itself was reported; its keys would only repeat it
  }
  error(key, "missing, expected " + std::string(expected));
}

namespace {
std::optional<double> as_number(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) {
    return f->get();
  }
  if (const auto* i = node.as_integer()) {
    return static_cast<double>(i->get());
  }
  return std::nullopt;
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}
}  // namespace

double Reader::number(std::string_view key) const {
  return number_in(key, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
}

double Reader::number_in(std::string_view key, double min, double max) const {
  const std::string expected = std::isinf(min) && std::isinf(max)
                                   ? "a finite number"
                                   : "a number in [" + format_number(min) + ", " + format_number(max) + "]";
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, expected);
    return 0.0;
  }
  const std::optional<double> value = as_number(*node);
  if (!value || !std::isfinite(*value) || *value < min || *value > max) {
    type_error(key, expected, *node);
    return std::isfinite(min) ? min : 0.0;
  }
  return *value;
}

double Reader::positive_number(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "a positive number");
    return 1.0;
  }
  const std::optional<double> value = as_number(*node);
  if (!value || !std::isfinite(*value) || *value <= 0.0) {
    type_error(key, "a positive number", *node);
    return 1.0;
  }
  return *value;
}

double Reader::non_negative_number(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "a number >= 0");
    return 0.0;
  }
  const std::optional<double> value = as_number(*node);
  if (!value || !std::isfinite(*value) || *value < 0.0) {
    type_error(key, "a number >= 0", *node);
    return 0.0;
  }
  return *value;
}

std::int64_t Reader::integer_in(std::string_view key, std::int64_t min, std::int64_t max) const {
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, expected);
    return min;
  }
  const auto* value = node->as_integer();
  if (value == nullptr || value->get() < min || value->get() > max) {
    type_error(key, expected, *node);
    return min;
  }
  return value->get();
}

bool Reader::boolean(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "true or false");
    return false;
  }
  const auto* value = node->as_boolean();
  if (value == nullptr) {
    type_error(key, "true or false", *node);
    return false;
  }
  return value->get();
}

std::string Reader::string(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "a string");
    return {};
  }
  const auto* value = node->as_string();
  if (value == nullptr) {
    type_error(key, "a string", *node);
    return {};
  }
  return value->get();
}

namespace {
std::string choice_list(std::initializer_list<std::string_view> choices) {
  std::string out;
  std::size_t i = 0;
  for (std::string_view choice : choices) {
    if (i > 0) {
      out += (i + 1 == choices.size()) ? " or " : ", ";
    }
    out += "\"" + std::string(choice) + "\"";
    ++i;
  }
  return out;
}
}  // namespace

std::string Reader::one_of(std::string_view key, std::initializer_list<std::string_view> choices) const {
  const std::string expected = "one of " + choice_list(choices);
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, expected);
    return choices.size() > 0 ? std::string(*choices.begin()) : std::string();
  }
  const auto* value = node->as_string();
  if (value != nullptr) {
    for (std::string_view choice : choices) {
      if (value->get() == choice) {
        return value->get();
      }
    }
  }
  type_error(key, expected, *node);
  return choices.size() > 0 ? std::string(*choices.begin()) : std::string();
}

std::vector<double> Reader::numbers(std::string_view key, std::size_t count) const {
  const std::string expected =
      count == 0 ? std::string("an array of numbers") : "an array of " + std::to_string(count) + " numbers";
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, expected);
    return std::vector<double>(count, 0.0);
  }
  const auto* array = node->as_array();
  if (array == nullptr || (count != 0 && array->size() != count)) {
    if (array != nullptr) {
      error(key, "expected " + expected + ", got " + std::to_string(array->size()));
    } else {
      type_error(key, expected, *node);
    }
    return std::vector<double>(count, 0.0);
  }
  std::vector<double> out;
  out.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const std::optional<double> value = as_number(*array->get(i));
    if (!value || !std::isfinite(*value)) {
      error(key, "expected " + expected + ", element " + std::to_string(i) + " is " + describe(*array->get(i)));
      return std::vector<double>(count, 0.0);
    }
    out.push_back(*value);
  }
  return out;
}

std::vector<std::string> Reader::strings(std::string_view key) const {
  std::vector<std::string> out;
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "an array of strings");
    return out;
  }
  const auto* array = node->as_array();
  if (array == nullptr) {
    type_error(key, "an array of strings", *node);
    return out;
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* value = array->get(i)->as_string();
    if (value == nullptr) {
      error(key, "expected an array of strings, element " + std::to_string(i) + " is " + describe(*array->get(i)));
      return {};
    }
    out.push_back(value->get());
  }
  return out;
}

double Reader::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : fallback;
}
double Reader::number_in_or(std::string_view key, double min, double max, double fallback) const {
  return has(key) ? number_in(key, min, max) : fallback;
}
double Reader::positive_number_or(std::string_view key, double fallback) const {
  return has(key) ? positive_number(key) : fallback;
}
std::int64_t Reader::integer_in_or(std::string_view key, std::int64_t min, std::int64_t max,
                                   std::int64_t fallback) const {
  return has(key) ? integer_in(key, min, max) : fallback;
}
bool Reader::boolean_or(std::string_view key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}
std::string Reader::string_or(std::string_view key, std::string fallback) const {
  return has(key) ? string(key) : std::move(fallback);
}
std::string Reader::one_of_or(std::string_view key, std::initializer_list<std::string_view> choices,
                              std::string fallback) const {
  return has(key) ? one_of(key, choices) : std::move(fallback);
}

Reader Reader::table(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) {
    missing(key, "a table");
    return Reader(root_, nullptr, file_, path_of(key), errors_);
  }
  if (!node->is_table()) {
    type_error(key, "a table", *node);
    return Reader(root_, nullptr, file_, path_of(key), errors_);
  }
  return Reader(root_, node->as_table(), file_, path_of(key), errors_);
}

std::optional<Reader> Reader::optional_table(std::string_view key) const {
  if (!has(key)) {
    return std::nullopt;
  }
  return table(key);
}

std::vector<Reader> Reader::tables(std::string_view key) const {
  std::vector<Reader> out;
  const toml::node* node = find(key);
  if (node == nullptr) {
    return out;
  }
  const auto* array = node->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    type_error(key, "an array of tables ([[" + path_of(key) + "]])", *node);
    return out;
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    out.push_back(
        Reader(root_, array->get(i)->as_table(), file_, path_of(key) + "[" + std::to_string(i) + "]", errors_));
  }
  return out;
}

std::vector<std::string> Reader::keys() const {
  std::vector<std::string> out;
  if (table_ != nullptr) {
    for (const auto& [key, value] : *table_) {
      out.emplace_back(key.str());
    }
  }
  return out;
}

void Reader::reject_unknown_keys(std::initializer_list<std::string_view> known) const {
  for (const std::string& key : keys()) {
    bool found = false;
    for (std::string_view k : known) {
      found = found || key == k;
    }
    if (!found) {
      error(key, "unknown key (expected one of " + choice_list(known) + ")");
    }
  }
}

Loaded load_string(std::string_view text, const std::string& display_name) {
  Loaded loaded;
  try {
    auto table = std::make_shared<const toml::table>(toml::parse(text, display_name));
    loaded.reader.emplace(std::move(table), display_name, std::make_shared<Errors>());
  } catch (const toml::parse_error& e) {
    const toml::source_position& begin = e.source().begin;
    loaded.error = display_name + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) + ": " +
                   std::string(e.description());
  }
  return loaded;
}

Loaded load_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return {std::nullopt, path + ": is a folder, expected a TOML file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return {std::nullopt, path + ": cannot open file"};
  }
  std::ostringstream text;
  text << in.rdbuf();
  return load_string(text.str(), path);
}

}  // namespace arkin::config
