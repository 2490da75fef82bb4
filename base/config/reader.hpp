// Start-up configuration: TOML files read through a validating Reader.
//
// Every accessor checks the type and the domain of one key and, on a problem, records an error that
// names the file, the line and the key, e.g.
//   scene.toml:12: camera.fx: expected a positive number, got "abc"
// Accessors return a fallback after an error so a loader can read on and report every problem at once;
// the loader checks ok() at the end. Start-up only: this allocates freely.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#define TOML_HEADER_ONLY 0
#include <toml++/toml.h>

namespace arkin::config {

class Errors {
 public:
  void add(std::string message) { messages_.push_back(std::move(message)); }
  [[nodiscard]] bool empty() const { return messages_.empty(); }
  [[nodiscard]] const std::vector<std::string>& messages() const { return messages_; }
  // All messages, one per line.
  [[nodiscard]] std::string text() const;

 private:
  std::vector<std::string> messages_;
};

// A view of one TOML table inside a loaded document, with the key path that leads to it.
class Reader {
 public:
  Reader(const std::shared_ptr<const toml::table>& root, std::string file, std::shared_ptr<Errors> errors);

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] bool ok() const { return errors_->empty(); }
  [[nodiscard]] const Errors& errors() const { return *errors_; }
  // Records a custom error at `key` ("expected ..." text is the caller's).
  void error(std::string_view key, std::string_view problem) const;

  [[nodiscard]] bool has(std::string_view key) const;

  // Required values. A missing key is an error.
  [[nodiscard]] double number(std::string_view key) const;
  [[nodiscard]] double number_in(std::string_view key, double min, double max) const;
  [[nodiscard]] double positive_number(std::string_view key) const;
  [[nodiscard]] double non_negative_number(std::string_view key) const;
  [[nodiscard]] std::int64_t integer_in(std::string_view key, std::int64_t min, std::int64_t max) const;
  [[nodiscard]] bool boolean(std::string_view key) const;
  [[nodiscard]] std::string string(std::string_view key) const;
  // One of the listed words; the error lists them.
  [[nodiscard]] std::string one_of(std::string_view key, std::initializer_list<std::string_view> choices) const;
  // An array of exactly `count` numbers (count 0: any length).
  [[nodiscard]] std::vector<double> numbers(std::string_view key, std::size_t count) const;
  // An array of strings (any length).
  [[nodiscard]] std::vector<std::string> strings(std::string_view key) const;

  // Optional values: the fallback when the key is absent, validated as above when present.
  [[nodiscard]] double number_or(std::string_view key, double fallback) const;
  [[nodiscard]] double number_in_or(std::string_view key, double min, double max, double fallback) const;
  [[nodiscard]] double positive_number_or(std::string_view key, double fallback) const;
  [[nodiscard]] std::int64_t integer_in_or(std::string_view key, std::int64_t min, std::int64_t max,
                                           std::int64_t fallback) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback) const;
  [[nodiscard]] std::string one_of_or(std::string_view key, std::initializer_list<std::string_view> choices,
                                      std::string fallback) const;

  // Sub-tables. A missing required table is an error and yields an empty reader.
  [[nodiscard]] Reader table(std::string_view key) const;
  [[nodiscard]] std::optional<Reader> optional_table(std::string_view key) const;
  // [[key]] arrays of tables (absent: empty).
  [[nodiscard]] std::vector<Reader> tables(std::string_view key) const;
  // Keys of this table in file order.
  [[nodiscard]] std::vector<std::string> keys() const;
  // Reports every key of this table not in `known` ("unknown key" errors catch typos).
  void reject_unknown_keys(std::initializer_list<std::string_view> known) const;

  // "camera.fx" for key "fx" of table "camera".
  [[nodiscard]] std::string path_of(std::string_view key) const;
  // "scene.toml:12" for the key's line (or the table's when the key is absent).
  [[nodiscard]] std::string location_of(std::string_view key) const;

 private:
  Reader(std::shared_ptr<const toml::table> root, const toml::table* table, std::string file, std::string prefix,
         std::shared_ptr<Errors> errors);
  const toml::node* find(std::string_view key) const;
  void type_error(std::string_view key, std::string_view expected, const toml::node& got) const;
  void missing(std::string_view key, std::string_view expected) const;

  std::shared_ptr<const toml::table> root_;  // keeps the document alive
  const toml::table* table_;
  std::string file_;
  std::string prefix_;
  std::shared_ptr<Errors> errors_;
};

// Parses `path`; a syntax error is reported as "file:line:column: message". `display_name` (default: the
// path as given) is what messages call the file.
struct Loaded {
  std::optional<Reader> reader;
  std::string error;  // non-empty when reader is empty
};
Loaded load_file(const std::string& path);
Loaded load_string(std::string_view text, const std::string& display_name);

// How a value looks in an error message: "abc" quoted, numbers as written, "a table", "an array".
std::string describe(const toml::node& node);

}  // namespace arkin::config
