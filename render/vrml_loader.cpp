#include "render/vrml_loader.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "base/printable.hpp"
#include "render/polygon_triangulation.hpp"
#include "render/primitives.hpp"

namespace arkin::render {
namespace {

// ---------------------------------------------------------------------------------------------- lexing

struct SourcePos {
  int line = 1;
  int column = 1;
};

enum class TokenKind { kEnd, kLBrace, kRBrace, kLBracket, kRBracket, kString, kNumber, kWord };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;  // word or raw number text (strings: unescaped copy in `value`)
  std::string value;
  double number = 0.0;
  SourcePos pos;
  std::size_t offset = 0;  // into the lexed text
};

// Control characters other than whitespace (a NUL byte, binary junk) are shown as \0 or \xNN in messages.
bool is_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u < 0x20 && c != ' ' && c != '\t' && c != '\r' && c != '\n') || u == 0x7f;
}

std::string printable(std::string_view text) {
  return arkin::printable(text, text.size());
}

// Words that strtod would read as numbers but VRML does not have.
bool is_non_number_word(std::string_view w) {
  std::string lower;
  for (const char c : w.substr(0, 16)) {
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return lower == "nan" || lower == "inf" || lower == "infinity" || lower == "-nan" || lower == "+nan";
}

// Absurd magnitudes are refused while lexing so later float arithmetic stays finite.
constexpr double kMaxAbsNumber = 1e12;

class Lexer {
 public:
  // `start`: where `text` begins in its file (a PROTO body is lexed again at each instance).
  explicit Lexer(std::string_view text, SourcePos start = {}) : text_(text), pos_(start) {}

  // On a lexical error returns false and sets `error` ("line:column: problem").
  bool next(Token& token, std::string& error) {
    skip_space_and_comments();
    token = Token{};
    token.pos = pos_;
    token.offset = at_;
    if (at_ >= text_.size()) {
      token.kind = TokenKind::kEnd;
      return true;
    }
    const char c = text_[at_];
    switch (c) {
      case '{':
        token.kind = TokenKind::kLBrace;
        advance();
        return true;
      case '}':
        token.kind = TokenKind::kRBrace;
        advance();
        return true;
      case '[':
        token.kind = TokenKind::kLBracket;
        advance();
        return true;
      case ']':
        token.kind = TokenKind::kRBracket;
        advance();
        return true;
      case '"': return lex_string(token, error);
      default: break;
    }
    if (is_control(c)) {
      error = where(token.pos) + "unexpected control character " + printable(std::string_view(&c, 1)) +
              " (binary data in a text file?)";
      return false;
    }
    const std::size_t start = at_;
    while (at_ < text_.size() && !is_separator(text_[at_])) {
      advance();
    }
    token.text = text_.substr(start, at_ - start);
    const bool numeric = std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
    if (!numeric) {
      token.kind = TokenKind::kWord;
      return true;
    }
    char buffer[64];
    if (token.text.size() >= sizeof(buffer)) {
      error = where(token.pos) + "number too long: '" + std::string(token.text.substr(0, 32)) + "...'";
      return false;
    }
    std::memcpy(buffer, token.text.data(), token.text.size());
    buffer[token.text.size()] = '\0';
    char* end = nullptr;
    const double value = std::strtod(buffer, &end);
    if (end != buffer + token.text.size()) {
      error = where(token.pos) + "malformed number '" + printable(token.text) + "'";
      return false;
    }
    if (std::isnan(value)) {
      error = where(token.pos) + "not a number: " + printable(token.text);
      return false;
    }
    if (!std::isfinite(value) || std::abs(value) > kMaxAbsNumber) {
      error = where(token.pos) + "number out of range: " + std::string(token.text);
      return false;
    }
    token.kind = TokenKind::kNumber;
    token.number = value;
    return true;
  }

  static std::string where(SourcePos p) { return std::to_string(p.line) + ":" + std::to_string(p.column) + ": "; }
  [[nodiscard]] SourcePos pos() const { return pos_; }

 private:
  static bool is_separator(char c) {
    return is_control(c) || c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == '{' || c == '}' ||
           c == '[' || c == ']' || c == '"' || c == '#';
  }
  void advance() {
    if (text_[at_] == '\n') {
      ++pos_.line;
      pos_.column = 1;
    } else {
      ++pos_.column;
    }
    ++at_;
  }
  void skip_space_and_comments() {
    while (at_ < text_.size()) {
      const char c = text_[at_];
      if (c == '#') {
        while (at_ < text_.size() && text_[at_] != '\n') {
          advance();
        }
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',') {
        advance();
      } else {
        return;
      }
    }
  }
  bool lex_string(Token& token, std::string& error) {
    advance();  // opening quote
    while (at_ < text_.size() && text_[at_] != '"') {
      if (text_[at_] == '\\' && at_ + 1 < text_.size()) {
        advance();
      }
      token.value.push_back(text_[at_]);
      advance();
    }
    if (at_ >= text_.size()) {
      error = where(token.pos) + "unterminated string (unexpected end of file)";
      return false;
    }
    advance();  // closing quote
    token.kind = TokenKind::kString;
    return true;
  }

  std::string_view text_;
  std::size_t at_ = 0;
  SourcePos pos_;
};

// ---------------------------------------------------------------------------------------------- syntax tree

struct Node;
using NodePtr = std::shared_ptr<const Node>;

struct FieldValue {
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<NodePtr> nodes;  // a null entry is NULL or a USE of a skipped node
  bool has_boolean = false;
  bool boolean = false;
  SourcePos pos;
};

struct Node {
  std::string type;
  std::string proto;  // the PROTO this node is the expansion of (empty: a built-in node)
  std::string def_name;
  SourcePos pos;
  std::map<std::string, FieldValue, std::less<>> fields;
  // A PROTO instance: its interface values (the instance's, else the defaults), e.g. OpenHRP Joint.jointAxis.
  std::map<std::string, FieldValue, std::less<>> proto_fields;

  [[nodiscard]] const FieldValue* field(std::string_view name) const {
    auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  }
  [[nodiscard]] const FieldValue* proto_field(std::string_view name) const {
    auto it = proto_fields.find(name);
    return it == proto_fields.end() ? nullptr : &it->second;
  }
};

// Nodes whose fields we read; everything else is skipped by brace matching.
const std::set<std::string, std::less<>>& parsed_node_types() {
  static const std::set<std::string, std::less<>> types = {
      "Transform", "Group",  "Shape",     "Appearance", "Material",       "IndexedFaceSet", "Coordinate", "Normal",
      "Color",     "Box",    "Cylinder",  "Cone",       "Sphere",         "Inline",         "Switch",     "Collision",
      "LOD",       "Anchor", "Billboard", "Extrusion",  "IndexedLineSet", "PointSet"};
  return types;
}

bool read_whole_file(const std::string& path, std::string& text) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return false;  // opens, but reads as an empty "file"
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  text = buffer.str();
  return true;
}

bool is_folder(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string_view without_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

std::string nesting_error() {
  return "nesting deeper than " + std::to_string(limits::kMaxVrmlNesting) + " nodes";
}

struct ProtoDef;
using ProtoTable = std::map<std::string, std::shared_ptr<ProtoDef>, std::less<>>;

struct ProtoField {
  std::string name;
  bool has_default = false;  // field / exposedField; eventIn / eventOut have no value
  FieldValue default_value;
};

// A PROTO: its interface and its body's text, lexed again at each instance. An EXTERNPROTO has urls and is
// resolved (to the PROTO of that name in the file) at its first instance.
struct ProtoDef {
  std::string name;
  std::vector<ProtoField> fields;
  std::string_view body;                      // between the braces
  SourcePos body_pos;                         // where `body` starts in `file`
  std::string file;                           // for messages
  std::string base_directory;                 // for EXTERNPROTO urls inside the body
  std::shared_ptr<const std::string> source;  // keeps an EXTERNPROTO file's text alive
  ProtoTable scope;                           // PROTOs declared before this one (a PROTO cannot use itself)
  bool external = false;
  std::vector<std::string> urls;
  SourcePos pos;
  std::shared_ptr<ProtoDef> resolved;  // EXTERNPROTO: the definition found

  [[nodiscard]] const ProtoField* field(std::string_view n) const {
    for (const ProtoField& f : fields) {
      if (f.name == n) {
        return &f;
      }
    }
    return nullptr;
  }
};

// Shared by a file's parser and every PROTO body and EXTERNPROTO file parsed for it: the expansion budget.
struct ParseBudget {
  std::size_t instances = 0;
  std::size_t tokens = 0;  // tokens lexed inside PROTO bodies plus values copied through IS
  int extern_depth = 0;
};

class Parser {
 public:
  // `headerless_ok`: the text may lack the "#VRML V2.0 utf8" line (a part Inlined from a file that has it).
  // EXTERNPROTO urls resolve against `base_directory` (empty: refused, as Inline).
  Parser(std::string_view text, std::string display_name, std::vector<std::string>& warnings, bool headerless_ok,
         std::string base_directory, std::shared_ptr<ParseBudget> budget = std::make_shared<ParseBudget>(),
         SourcePos start = {})
      : lexer_(without_bom(text), start),
        text_(without_bom(text)),
        file_(std::move(display_name)),
        warnings_(warnings),
        headerless_ok_(headerless_ok),
        base_directory_(std::move(base_directory)),
        budget_(std::move(budget)) {}

  // Parses the whole file into root nodes; false with error_ set on failure.
  bool parse(std::vector<NodePtr>& roots) {
    if (!check_header()) {
      return false;
    }
    return parse_statements(roots, 0);
  }

  [[nodiscard]] const ProtoTable& protos() const { return protos_; }

 private:
  // Top-level statements (of a file or a PROTO body): nodes, PROTO / EXTERNPROTO declarations, ROUTEs.
  // `roots` receives every node, null ones (NULL, skipped types) included: a PROTO's type is its first node.
  bool parse_statements(std::vector<NodePtr>& roots, int depth) {
    if (!advance()) {
      return false;
    }
    while (token_.kind != TokenKind::kEnd) {
      if (token_.kind == TokenKind::kWord && token_.text == "ROUTE") {
        // ROUTE a.b TO c.d
        for (int i = 0; i < 3; ++i) {
          if (!advance()) {
            return false;
          }
          if (token_.kind != TokenKind::kWord) {
            return fail(token_.pos, "malformed ROUTE statement");
          }
        }
        if (!advance()) {
          return false;
        }
        continue;
      }
      if (token_.kind == TokenKind::kWord && (token_.text == "PROTO" || token_.text == "EXTERNPROTO")) {
        if (!parse_proto(depth)) {
          return false;
        }
        continue;
      }
      NodePtr node;
      if (!parse_node(node, depth)) {
        return false;
      }
      roots.push_back(node);
    }
    return true;
  }

 public:
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  // "#VRML V2.0 utf8", leniently: a UTF-8 byte order mark and blanks around '#' are tolerated. A file without
  // any header is accepted only when `headerless_ok` (a part Inlined from a file that has one).
  bool check_header() {
    const std::size_t eol = text_.find('\n');
    std::string_view line = text_.substr(0, eol == std::string_view::npos ? text_.size() : eol);
    std::size_t i = 0;
    auto skip_blanks = [&] {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) {
        ++i;
      }
    };
    skip_blanks();
    const bool hash = i < line.size() && line[i] == '#';
    if (hash) {
      ++i;
      skip_blanks();
    }
    if (!hash || line.substr(i, 4) != "VRML") {
      if (headerless_ok_) {
        return true;
      }
      return fail({1, 1}, "missing header '#VRML V2.0 utf8'");
    }
    i += 4;
    skip_blanks();
    const std::string_view version = line.substr(i, 4);
    if (version == "V1.0") {
      return fail({1, static_cast<int>(i) + 1}, "VRML 1.0 is not supported; export VRML97 ('#VRML V2.0 utf8')");
    }
    if (version != "V2.0") {
      return fail({1, static_cast<int>(i) + 1},
                  "unsupported VRML version '" + std::string(line.substr(i, 8)) + "', expected '#VRML V2.0 utf8'");
    }
    return true;
  }

  bool advance() {
    std::string message;
    if (!lexer_.next(token_, message)) {
      error_ = file_ + ":" + message;
      return false;
    }
    if (proto_depth_ > 0 && ++budget_->tokens > limits::kMaxProtoExpansionTokens) {
      return fail(token_.pos, "PROTO expansion exceeds " + std::to_string(limits::kMaxProtoExpansionTokens) +
                                  " tokens (instances multiplying?)");
    }
    return true;
  }

  bool fail(SourcePos pos, const std::string& problem) {
    error_ = file_ + ":" + Lexer::where(pos) + printable(problem);
    return false;
  }

  bool fail_truncated(SourcePos opened, std::string_view what) {
    return fail(token_.pos, "unexpected end of file (truncated?) inside " + std::string(what) + " opened at " +
                                std::to_string(opened.line) + ":" + std::to_string(opened.column));
  }

  void warn_once(const std::string& type, SourcePos pos) {
    if (warned_.insert(type).second) {
      warnings_.push_back(file_ + ":" + Lexer::where(pos) + "skipped unsupported node " + type +
                          " (warned once per file)");
    }
  }

  // Skips a balanced {...} or [...] starting at the current opening token.
  bool skip_balanced(int depth) {
    const SourcePos opened = token_.pos;
    int level = 0;
    do {
      if (token_.kind == TokenKind::kLBrace || token_.kind == TokenKind::kLBracket) {
        ++level;
        if (depth + level > limits::kMaxVrmlNesting) {
          return fail(token_.pos, nesting_error());
        }
      } else if (token_.kind == TokenKind::kRBrace || token_.kind == TokenKind::kRBracket) {
        --level;
        closing_offset_ = token_.offset;
      } else if (token_.kind == TokenKind::kEnd) {
        return fail_truncated(opened, "a skipped block");
      }
      if (!advance()) {
        return false;
      }
    } while (level > 0);
    return true;
  }

  // PROTO Name [ interface ] { body }  |  EXTERNPROTO Name [ interface ] url(s)
  bool parse_proto(int depth) {
    auto def = std::make_shared<ProtoDef>();
    def->pos = token_.pos;
    def->external = token_.text == "EXTERNPROTO";
    def->file = file_;
    def->base_directory = base_directory_;
    def->scope = protos_;
    if (!advance()) {
      return false;
    }
    if (token_.kind != TokenKind::kWord) {
      return fail(token_.pos, "expected a PROTO name");
    }
    def->name = std::string(token_.text);
    if (!advance()) {
      return false;
    }
    if (token_.kind != TokenKind::kLBracket) {
      return fail(token_.pos, "expected '[' (PROTO interface)");
    }
    const SourcePos opened = token_.pos;
    if (!advance()) {
      return false;
    }
    while (token_.kind != TokenKind::kRBracket) {
      if (token_.kind == TokenKind::kEnd) {
        return fail_truncated(opened, "the interface of PROTO " + def->name);
      }
      const bool has_value =
          token_.kind == TokenKind::kWord && (token_.text == "field" || token_.text == "exposedField");
      const bool event = token_.kind == TokenKind::kWord && (token_.text == "eventIn" || token_.text == "eventOut");
      if (!has_value && !event) {
        return fail(token_.pos,
                    "expected field, exposedField, eventIn or eventOut in the interface of PROTO " + def->name);
      }
      if (!advance() || token_.kind != TokenKind::kWord) {
        return error_.empty() ? fail(token_.pos, "expected a field type in PROTO " + def->name) : false;
      }
      if (!advance() || token_.kind != TokenKind::kWord) {
        return error_.empty() ? fail(token_.pos, "expected a field name in PROTO " + def->name) : false;
      }
      if (def->fields.size() >= limits::kMaxProtoFields) {
        return fail(token_.pos,
                    "PROTO " + def->name + " has more than " + std::to_string(limits::kMaxProtoFields) + " fields");
      }
      ProtoField field;
      field.name = std::string(token_.text);
      field.default_value.pos = token_.pos;
      if (!advance()) {
        return false;
      }
      if (has_value && !def->external) {
        field.has_default = true;
        if (!parse_field_value(field.default_value, field.has_default, depth, def->name, field.name)) {
          return false;
        }
      }
      def->fields.push_back(std::move(field));
    }
    if (!advance()) {
      return false;
    }
    if (def->external) {
      if (token_.kind == TokenKind::kString) {
        def->urls.push_back(token_.value);
        if (!advance()) {
          return false;
        }
      } else if (token_.kind == TokenKind::kLBracket) {
        FieldValue urls;
        urls.pos = token_.pos;
        if (!parse_value(urls, depth, "EXTERNPROTO " + def->name, "url")) {
          return false;
        }
        def->urls = urls.strings;
      } else {
        return fail(token_.pos, "expected the EXTERNPROTO url");
      }
    } else {
      if (token_.kind != TokenKind::kLBrace) {
        return fail(token_.pos, "expected '{' (PROTO body)");
      }
      const Token open = token_;
      if (!skip_balanced(depth)) {
        return false;
      }
      // skip_balanced stopped after the closing brace; its offset is just before the current token's.
      const std::size_t close = closing_offset_;
      def->body = text_.substr(open.offset + 1, close - open.offset - 1);
      def->body_pos = {open.pos.line, open.pos.column + 1};
    }
    protos_[def->name] = def;
    return true;
  }

  // EXTERNPROTO: the PROTO named after '#' in the first url that reads (or the file's first PROTO).
  bool resolve(ProtoDef& def, SourcePos used_at) {
    if (!def.external || def.resolved) {
      return true;
    }
    if (def.base_directory.empty()) {
      return fail(used_at, "EXTERNPROTO " + def.name + " is not allowed here (no base directory)");
    }
    if (budget_->extern_depth + 1 > limits::kMaxInlineDepth) {
      return fail(used_at,
                  "EXTERNPROTO files nested deeper than " + std::to_string(limits::kMaxInlineDepth) + " (a cycle?)");
    }
    for (const std::string& u : def.urls) {
      if (u.find("://") != std::string::npos || u.rfind("urn:", 0) == 0) {
        continue;  // network urls are not fetched
      }
      const std::size_t hash = u.find('#');
      const std::string file_part = u.substr(0, hash);
      const std::string wanted = hash == std::string::npos ? std::string() : u.substr(hash + 1);
      const std::string path = file_part.empty()     ? std::string()
                               : file_part[0] == '/' ? file_part
                                                     : def.base_directory + "/" + file_part;
      auto text = std::make_shared<std::string>();
      if (path.empty() || !read_whole_file(path, *text)) {
        continue;
      }
      ++budget_->extern_depth;
      Parser external(*text, path, warnings_, true, directory_of(path), budget_);
      std::vector<NodePtr> ignored;
      const bool parsed = external.parse(ignored);
      --budget_->extern_depth;
      if (!parsed) {
        error_ = external.error_;
        return false;
      }
      std::shared_ptr<ProtoDef> found;
      for (const auto& [name, candidate] : external.protos_) {
        if ((wanted.empty() || name == wanted) && !candidate->external &&
            (found == nullptr || candidate->pos.line < found->pos.line)) {
          found = candidate;
        }
      }
      if (found == nullptr) {
        return fail(used_at, "EXTERNPROTO " + def.name + ": " + path + " has no PROTO " +
                                 (wanted.empty() ? std::string("at all") : wanted));
      }
      found->source = text;
      def.resolved = found;
      return true;
    }
    return fail(used_at,
                "EXTERNPROTO " + def.name + ": no url found" +
                    (def.urls.empty() ? std::string()
                                      : " ('" + def.urls.front() + "' relative to " + def.base_directory + ")"));
  }

  // `Name { field value ... }` of a PROTO: the body parsed again with the instance's values bound to IS.
  bool instantiate(const std::shared_ptr<ProtoDef>& declared, SourcePos type_pos, int depth,
                   const std::string& def_name, NodePtr& out) {
    if (!resolve(*declared, type_pos)) {
      return false;
    }
    const ProtoDef& def = declared->external ? *declared->resolved : *declared;
    const std::string& name = declared->name;
    std::map<std::string, FieldValue, std::less<>> values;
    for (const ProtoField& f : def.fields) {
      if (f.has_default) {
        values[f.name] = f.default_value;
      }
    }
    if (!advance()) {  // '{'
      return false;
    }
    while (token_.kind != TokenKind::kRBrace) {
      if (token_.kind == TokenKind::kEnd) {
        return fail_truncated(type_pos, name);
      }
      if (token_.kind != TokenKind::kWord) {
        return fail(token_.pos, "expected a field name in " + name);
      }
      const std::string field(token_.text);
      if (def.field(field) == nullptr) {
        return fail(token_.pos, "PROTO " + name + " has no field '" + field + "'");
      }
      FieldValue value;
      value.pos = token_.pos;
      if (!advance()) {
        return false;
      }
      bool has_value = true;
      if (!parse_field_value(value, has_value, depth, name, field)) {
        return false;
      }
      if (has_value) {
        values[field] = std::move(value);
      }
    }
    if (!advance()) {  // '}'
      return false;
    }
    if (++budget_->instances > limits::kMaxProtoInstances) {
      return fail(type_pos, "more than " + std::to_string(limits::kMaxProtoInstances) + " PROTO instances");
    }
    if (proto_depth_ + 1 > limits::kMaxProtoDepth) {
      return fail(type_pos, "PROTO instances nested deeper than " + std::to_string(limits::kMaxProtoDepth));
    }
    Parser body(def.body, def.file, warnings_, true, def.base_directory, budget_, def.body_pos);
    body.protos_ = def.scope;
    body.proto_ = &def;
    body.bindings_ = &values;
    body.proto_depth_ = proto_depth_ + 1;
    std::vector<NodePtr> roots;
    if (!body.parse_statements(roots, depth)) {
      error_ = body.error_;
      if (error_.find(" (in PROTO ") == std::string::npos) {
        error_ += " (in PROTO " + name + " used at " + file_ + ":" + std::to_string(type_pos.line) + ":" +
                  std::to_string(type_pos.column) + ")";
      }
      return false;
    }
    if (roots.empty() || roots.front() == nullptr) {
      return true;  // an empty body, or one whose first node is skipped: nothing to draw
    }
    auto node = std::make_shared<Node>(*roots.front());
    node->proto = name;
    node->def_name = def_name;
    node->proto_fields = std::move(values);
    out = node;
    return true;
  }

  // A field's value, or `IS name` inside a PROTO body (`has_value` false: bound to an event or unset field).
  bool parse_field_value(FieldValue& value, bool& has_value, int depth, const std::string& type,
                         const std::string& name) {
    has_value = true;
    if (token_.kind != TokenKind::kWord || token_.text != "IS") {
      return parse_value(value, depth, type, name);
    }
    if (!advance()) {
      return false;
    }
    if (token_.kind != TokenKind::kWord) {
      return fail(token_.pos, "expected a PROTO field name after IS");
    }
    if (proto_ == nullptr) {
      return fail(token_.pos, "IS outside a PROTO body");
    }
    if (proto_->field(token_.text) == nullptr) {
      return fail(token_.pos, "IS " + std::string(token_.text) + ": PROTO " + proto_->name + " has no such field");
    }
    auto it = bindings_->find(token_.text);
    if (it == bindings_->end()) {
      has_value = false;
    } else {
      const SourcePos pos = value.pos;
      value = it->second;
      value.pos = pos;
      budget_->tokens += value.numbers.size() + value.strings.size() + value.nodes.size();
      if (budget_->tokens > limits::kMaxProtoExpansionTokens) {
        return fail(token_.pos, "PROTO expansion exceeds " + std::to_string(limits::kMaxProtoExpansionTokens) +
                                    " tokens (instances multiplying?)");
      }
    }
    return advance();
  }

  // node := [DEF name] Type { fields } | USE name | NULL. `out` is null for NULL and skipped nodes.
  bool parse_node(NodePtr& out, int depth) {
    if (depth > limits::kMaxVrmlNesting) {
      return fail(token_.pos, nesting_error());
    }
    out.reset();
    if (token_.kind == TokenKind::kEnd) {
      return fail(token_.pos, "unexpected end of file (truncated?), expected a node");
    }
    if (token_.kind != TokenKind::kWord) {
      return fail(token_.pos, "expected a node type");
    }
    if (token_.text == "NULL") {
      return advance();
    }
    if (token_.text == "USE") {
      if (!advance()) {
        return false;
      }
      if (token_.kind != TokenKind::kWord) {
        return fail(token_.pos, "expected a name after USE");
      }
      auto it = defs_.find(std::string(token_.text));
      if (it == defs_.end()) {
        return fail(token_.pos, "USE of undefined name '" + std::string(token_.text) + "'");
      }
      out = it->second;
      return advance();
    }
    std::string def_name;
    if (token_.text == "DEF") {
      if (!advance()) {
        return false;
      }
      if (token_.kind != TokenKind::kWord) {
        return fail(token_.pos, "expected a name after DEF");
      }
      def_name = std::string(token_.text);
      if (!advance()) {
        return false;
      }
      if (token_.kind != TokenKind::kWord) {
        return fail(token_.pos, "expected a node type after DEF " + def_name);
      }
    }
    const std::string type(token_.text);
    const SourcePos type_pos = token_.pos;
    if (!advance()) {
      return false;
    }
    if (token_.kind != TokenKind::kLBrace) {
      if (token_.kind == TokenKind::kEnd) {
        return fail_truncated(type_pos, type);
      }
      return fail(token_.pos, "expected '{' after node type " + type);
    }
    if (auto proto = protos_.find(type); proto != protos_.end()) {
      NodePtr instance;
      if (!instantiate(proto->second, type_pos, depth, def_name, instance)) {
        return false;
      }
      out = instance;
      if (!def_name.empty()) {
        defs_[def_name] = out;
      }
      return true;
    }
    if (parsed_node_types().count(type) == 0) {
      warn_once(type, type_pos);
      if (!skip_balanced(depth)) {
        return false;
      }
      if (!def_name.empty()) {
        defs_[def_name] = nullptr;
      }
      return true;
    }
    auto node = std::make_shared<Node>();
    node->type = type;
    node->pos = type_pos;
    if (!advance()) {
      return false;
    }
    while (token_.kind != TokenKind::kRBrace) {
      if (token_.kind == TokenKind::kEnd) {
        return fail_truncated(type_pos, type);
      }
      if (token_.kind != TokenKind::kWord) {
        return fail(token_.pos, "expected a field name in " + type);
      }
      if (token_.text == "ROUTE") {
        for (int i = 0; i < 3; ++i) {
          if (!advance()) {
            return false;
          }
        }
        if (!advance()) {
          return false;
        }
        continue;
      }
      const std::string name(token_.text);
      FieldValue value;
      value.pos = token_.pos;
      if (!advance()) {
        return false;
      }
      bool has_value = true;
      if (!parse_field_value(value, has_value, depth, type, name)) {
        return false;
      }
      if (has_value) {
        node->fields[name] = std::move(value);
      }
    }
    if (!advance()) {  // closing brace
      return false;
    }
    node->def_name = def_name;
    out = node;
    if (!def_name.empty()) {
      defs_[def_name] = out;
    }
    return true;
  }

  static bool starts_node(const Token& t) { return t.kind == TokenKind::kWord; }

  [[nodiscard]] bool is_nan_word() const { return token_.kind == TokenKind::kWord && is_non_number_word(token_.text); }
  bool fail_nan(const std::string& type, const std::string& name) {
    return fail(token_.pos, type + "." + name + ": not a number: '" + std::string(token_.text) + "'");
  }

  bool parse_value(FieldValue& value, int depth, const std::string& type, const std::string& name) {
    switch (token_.kind) {
      case TokenKind::kEnd: return fail_truncated(value.pos, type + "." + name);
      case TokenKind::kNumber:
        while (token_.kind == TokenKind::kNumber) {
          value.numbers.push_back(token_.number);
          if (!advance()) {
            return false;
          }
        }
        return !is_nan_word() || fail_nan(type, name);
      case TokenKind::kString: value.strings.push_back(token_.value); return advance();
      case TokenKind::kLBracket: {
        const SourcePos opened = token_.pos;
        if (!advance()) {
          return false;
        }
        while (token_.kind != TokenKind::kRBracket) {
          if (token_.kind == TokenKind::kEnd) {
            return fail_truncated(opened, type + "." + name + " [");
          }
          if (token_.kind == TokenKind::kNumber) {
            value.numbers.push_back(token_.number);
            if (!advance()) {
              return false;
            }
          } else if (token_.kind == TokenKind::kString) {
            value.strings.push_back(token_.value);
            if (!advance()) {
              return false;
            }
          } else if (token_.kind == TokenKind::kWord && (token_.text == "TRUE" || token_.text == "FALSE")) {
            value.numbers.push_back(token_.text == "TRUE" ? 1.0 : 0.0);
            if (!advance()) {
              return false;
            }
          } else if (is_nan_word()) {
            return fail_nan(type, name);
          } else if (starts_node(token_)) {
            NodePtr child;
            if (!parse_node(child, depth + 1)) {
              return false;
            }
            value.nodes.push_back(child);
          } else {
            return fail(token_.pos, "unexpected token in " + type + "." + name);
          }
        }
        return advance();
      }
      case TokenKind::kWord:
        if (token_.text == "TRUE" || token_.text == "FALSE") {
          value.has_boolean = true;
          value.boolean = token_.text == "TRUE";
          return advance();
        }
        if (is_nan_word()) {
          return fail_nan(type, name);
        }
        {
          NodePtr child;
          if (!parse_node(child, depth + 1)) {
            return false;
          }
          value.nodes.push_back(child);
          return true;
        }
      default: return fail(token_.pos, "expected a value for " + type + "." + name);
    }
  }

  Lexer lexer_;
  std::string_view text_;
  std::string file_;
  std::vector<std::string>& warnings_;
  Token token_;
  std::string error_;
  std::map<std::string, NodePtr> defs_;
  std::set<std::string> warned_;
  bool headerless_ok_ = false;
  std::string base_directory_;
  std::shared_ptr<ParseBudget> budget_;
  ProtoTable protos_;
  const ProtoDef* proto_ = nullptr;  // inside a PROTO body: its definition and the instance's values
  const std::map<std::string, FieldValue, std::less<>>* bindings_ = nullptr;
  int proto_depth_ = 0;
  std::size_t closing_offset_ = 0;
};

// ---------------------------------------------------------------------------------------------- geometry

// A geometry node already stored, by node and the look a mesh record keeps (emissive, transparency): a USE of
// it is drawn as an instance of that mesh. The keys are nodes of the file being built (one map per file).
struct SharedGeometry {
  std::uint32_t mesh = 0;
  Eigen::Affine3d T_root_first_inverse = Eigen::Affine3d::Identity();
  Eigen::Vector3f diffuse{0, 0, 0};
};
using SharedKey = std::tuple<const void*, float, float, float, float>;
using SharedGeometries = std::map<SharedKey, SharedGeometry>;

struct Context {
  std::string file;
  SharedGeometries* shared = nullptr;
  // The innermost LOD level being built (kNoLod: none): what its instances, lines and points are drawn under.
  std::uint16_t lod = kNoLod;
  std::uint16_t lod_level = 0;
  std::string base_directory;
  int inline_depth = 0;
  std::uint16_t body = 0;
  MeshSetBuilder* builder = nullptr;
  std::vector<std::string>* warnings = nullptr;
  std::string error;
  // Shared by Inline children: DEF/USE can expand a small file exponentially, so expansion is budgeted.
  std::shared_ptr<std::size_t> nodes_built = std::make_shared<std::size_t>(0);
};

constexpr std::size_t kMaxExpandedNodes = 1000000;

bool fail_at(Context& ctx, SourcePos pos, const std::string& problem) {
  ctx.error = ctx.file + ":" + Lexer::where(pos) + printable(problem);
  return false;
}

// Reads an SF/MF vector field of `count` numbers (or keeps the default when absent).
bool read_numbers(Context& ctx, const Node& node, std::string_view name, int count, double* out) {
  const FieldValue* f = node.field(name);
  if (f == nullptr) {
    return true;
  }
  if (static_cast<int>(f->numbers.size()) != count) {
    return fail_at(ctx, f->pos,
                   node.type + "." + std::string(name) + ": expected " + std::to_string(count) + " numbers, got " +
                       std::to_string(f->numbers.size()));
  }
  for (int i = 0; i < count; ++i) {
    out[i] = f->numbers[static_cast<std::size_t>(i)];
  }
  return true;
}

bool read_bool(Context& ctx, const Node& node, std::string_view name, bool& out) {
  const FieldValue* f = node.field(name);
  if (f == nullptr) {
    return true;
  }
  if (!f->has_boolean) {
    return fail_at(ctx, f->pos, node.type + "." + std::string(name) + ": expected TRUE or FALSE");
  }
  out = f->boolean;
  return true;
}

const Node* child_node(const Node& node, std::string_view name) {
  const FieldValue* f = node.field(name);
  if (f == nullptr || f->nodes.empty()) {
    return nullptr;
  }
  return f->nodes.front().get();
}

bool read_triples(Context& ctx, const Node* node, std::string_view field, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (node == nullptr) {
    return true;
  }
  const FieldValue* f = node->field(field);
  if (f == nullptr) {
    return true;
  }
  if (f->numbers.size() % 3 != 0) {
    return fail_at(ctx, f->pos,
                   node->type + "." + std::string(field) + ": " + std::to_string(f->numbers.size()) +
                       " numbers, expected a multiple of 3");
  }
  out.reserve(f->numbers.size() / 3);
  for (std::size_t i = 0; i + 2 < f->numbers.size(); i += 3) {
    out.emplace_back(f->numbers[i], f->numbers[i + 1], f->numbers[i + 2]);
  }
  return true;
}

bool read_indices(Context& ctx, const Node& node, std::string_view field, std::vector<int>& out) {
  out.clear();
  const FieldValue* f = node.field(field);
  if (f == nullptr) {
    return true;
  }
  out.reserve(f->numbers.size());
  for (double d : f->numbers) {
    if (d != std::floor(d) || d < -1.0 || d > 2147483647.0) {
      return fail_at(ctx, f->pos,
                     node.type + "." + std::string(field) + ": index " + std::to_string(d) +
                         " is not -1 or a non-negative integer");
    }
    out.push_back(static_cast<int>(d));
  }
  return true;
}

struct ShapeStyle {
  bool has_material = false;
  Eigen::Vector3f diffuse{0.8f, 0.8f, 0.8f};
  Eigen::Vector3f emissive{0, 0, 0};
  float transparency = 0.0f;
};

bool read_style(Context& ctx, const Node* appearance, ShapeStyle& style) {
  if (appearance == nullptr) {
    style.diffuse = Eigen::Vector3f(1, 1, 1);  // VRML97: no Material means unlit white; we keep it lit
    return true;
  }
  const Node* material = child_node(*appearance, "material");
  if (material == nullptr) {
    style.diffuse = Eigen::Vector3f(1, 1, 1);
    return true;
  }
  style.has_material = true;
  double d[3] = {0.8, 0.8, 0.8}, e[3] = {0, 0, 0}, t = 0;
  if (!read_numbers(ctx, *material, "diffuseColor", 3, d) || !read_numbers(ctx, *material, "emissiveColor", 3, e) ||
      !read_numbers(ctx, *material, "transparency", 1, &t)) {
    return false;
  }
  auto clamp01 = [](double v) { return static_cast<float>(v < 0 ? 0 : (v > 1 ? 1 : v)); };
  style.diffuse = Eigen::Vector3f(clamp01(d[0]), clamp01(d[1]), clamp01(d[2]));
  style.emissive = Eigen::Vector3f(clamp01(e[0]), clamp01(e[1]), clamp01(e[2]));
  style.transparency = clamp01(t);
  return true;
}

// Emits soup (in shape-local coordinates) through `T_root_shape` into the builder.
bool emit(Context& ctx, SourcePos pos, const Eigen::Affine3d& T_root_shape, const ShapeStyle& style, bool solid,
          TriangleSoup& soup, bool keep_vertex_colors) {
  const Eigen::Matrix3d linear = T_root_shape.linear();
  const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
  const bool mirrored = linear.determinant() < 0;
  for (MeshVertex& v : soup.vertices) {
    const Eigen::Vector3d p = T_root_shape * Eigen::Vector3d(v.position[0], v.position[1], v.position[2]);
    Eigen::Vector3d n = normal_matrix * Eigen::Vector3d(v.normal[0], v.normal[1], v.normal[2]);
    const double len = n.norm();
    n = len > 0 && std::isfinite(len) ? Eigen::Vector3d(n / len) : Eigen::Vector3d(0, 0, 1);
    for (int a = 0; a < 3; ++a) {
      v.position[a] = static_cast<float>(p[a]);
      v.normal[a] = static_cast<float>(n[a]);
      if (!keep_vertex_colors) {
        v.color[a] = style.diffuse[a];
      }
    }
    if (!std::isfinite(v.position[0]) || !std::isfinite(v.position[1]) || !std::isfinite(v.position[2]) ||
        std::abs(v.position[0]) > 1e9f || std::abs(v.position[1]) > 1e9f || std::abs(v.position[2]) > 1e9f) {
      return fail_at(ctx, pos, "vertex out of range after transforms (absurd scale or translation)");
    }
  }
  if (mirrored) {
    for (MeshTriangle& t : soup.triangles) {
      std::swap(t.v[1], t.v[2]);
    }
  }
  Mesh mesh;
  mesh.body = ctx.body;
  mesh.solid = solid;
  mesh.transparency = style.transparency;
  for (int a = 0; a < 3; ++a) {
    mesh.emissive[a] = style.emissive[a];
  }
  if (!ctx.builder->add_mesh(mesh, soup.vertices, soup.triangles, ctx.lod, ctx.lod_level)) {
    return fail_at(ctx, pos, ctx.builder->error());
  }
  return true;
}

struct VertexKey {
  int coord;
  float n[3];
  float c[3];
  // By their bits, as VertexKeyHash hashes them: -0 and 0 (or two NaNs) are different keys, which costs at most a
  // duplicated vertex and keeps equal keys' hashes equal.
  bool operator==(const VertexKey& o) const {
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    return coord == o.coord && std::memcmp(n, o.n, sizeof n) == 0 && std::memcmp(c, o.c, sizeof c) == 0;
  }
};
struct VertexKeyHash {
  std::size_t operator()(const VertexKey& k) const {
    std::size_t h = std::hash<int>()(k.coord);
    for (float f : k.n) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      h = h * 1000003u ^ bits;
    }
    for (float f : k.c) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      h = h * 1000003u ^ bits;
    }
    return h;
  }
};

bool build_indexed_face_set(Context& ctx, const Node& ifs, const Eigen::Affine3d& T, const ShapeStyle& style) {
  bool ccw = true, solid = true, convex = true, normal_per_vertex = true, color_per_vertex = true;
  double crease = 0.0;
  if (!read_bool(ctx, ifs, "ccw", ccw) || !read_bool(ctx, ifs, "solid", solid) ||
      !read_bool(ctx, ifs, "convex", convex) || !read_bool(ctx, ifs, "normalPerVertex", normal_per_vertex) ||
      !read_bool(ctx, ifs, "colorPerVertex", color_per_vertex) || !read_numbers(ctx, ifs, "creaseAngle", 1, &crease)) {
    return false;
  }
  (void)convex;  // every polygon is ear-clipped: exporters mark non-convex faces convex too often to trust it
  std::vector<Eigen::Vector3d> points, normals, colors;
  if (!read_triples(ctx, child_node(ifs, "coord"), "point", points) ||
      !read_triples(ctx, child_node(ifs, "normal"), "vector", normals) ||
      !read_triples(ctx, child_node(ifs, "color"), "color", colors)) {
    return false;
  }
  std::vector<int> coord_index, normal_index, color_index;
  if (!read_indices(ctx, ifs, "coordIndex", coord_index) || !read_indices(ctx, ifs, "normalIndex", normal_index) ||
      !read_indices(ctx, ifs, "colorIndex", color_index)) {
    return false;
  }
  const FieldValue* coord_field = ifs.field("coordIndex");
  const SourcePos where = coord_field ? coord_field->pos : ifs.pos;
  // Split into polygons: corner ranges [begin, end) into coord_index.
  struct Polygon {
    std::size_t begin, end;
  };
  std::vector<Polygon> polygons;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= coord_index.size(); ++i) {
    if (i == coord_index.size() || coord_index[i] < 0) {
      if (i > start) {
        if (i - start > limits::kMaxPolygonVertices) {
          return fail_at(ctx, where,
                         "polygon with " + std::to_string(i - start) + " vertices, capacity " +
                             std::to_string(limits::kMaxPolygonVertices));
        }
        polygons.push_back({start, i});
      }
      start = i + 1;
    } else if (static_cast<std::size_t>(coord_index[i]) >= points.size()) {
      return fail_at(ctx, where,
                     "coordIndex " + std::to_string(coord_index[i]) + " out of range (" +
                         std::to_string(points.size()) + " points)");
    }
  }
  auto check_index = [&](int index, std::size_t count, const char* what) {
    if (index < 0 || static_cast<std::size_t>(index) >= count) {
      return fail_at(ctx, where,
                     std::string(what) + " index " + std::to_string(index) + " out of range (" + std::to_string(count) +
                         " entries)");
    }
    return true;
  };
  // Face normals (local frame) from Newell's method, for creaseAngle smoothing and flat faces.
  std::vector<Eigen::Vector3d> face_normals(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    const Polygon& poly = polygons[f];
    for (std::size_t i = poly.begin; i < poly.end; ++i) {
      const Eigen::Vector3d& a = points[static_cast<std::size_t>(coord_index[i])];
      const Eigen::Vector3d& b = points[static_cast<std::size_t>(coord_index[i + 1 < poly.end ? i + 1 : poly.begin])];
      n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                           (a.x() - b.x()) * (a.y() + b.y()));
    }
    const double len = n.norm();
    face_normals[f] = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(0, 0, 1);
    if (!ccw) {
      face_normals[f] = -face_normals[f];
    }
  }
  std::vector<std::vector<int>> faces_of_point;
  const bool smooth = normals.empty() && crease > 0.0;
  if (smooth) {
    faces_of_point.resize(points.size());
    for (std::size_t f = 0; f < polygons.size(); ++f) {
      for (std::size_t i = polygons[f].begin; i < polygons[f].end; ++i) {
        faces_of_point[static_cast<std::size_t>(coord_index[i])].push_back(static_cast<int>(f));
      }
    }
  }
  const double cos_crease = std::cos(std::min(crease, 3.14159265358979));

  TriangleSoup soup;
  std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> vertex_of;
  std::vector<std::uint32_t> corner_vertex;
  std::vector<Eigen::Vector3f> corner_position;
  std::vector<std::array<int, 3>> triangles;
  const bool has_colors = !colors.empty();
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const Polygon& poly = polygons[f];
    corner_vertex.clear();
    corner_position.clear();
    for (std::size_t i = poly.begin; i < poly.end; ++i) {
      const int point = coord_index[i];
      Eigen::Vector3d n = face_normals[f];
      if (!normals.empty()) {
        int ni;
        if (normal_per_vertex) {
          ni = normal_index.empty() ? point : (i < normal_index.size() ? normal_index[i] : -2);
        } else {
          ni = normal_index.empty() ? static_cast<int>(f) : (f < normal_index.size() ? normal_index[f] : -2);
        }
        if (!check_index(ni, normals.size(), "normal")) {
          return false;
        }
        n = normals[static_cast<std::size_t>(ni)];
      } else if (smooth) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int g : faces_of_point[static_cast<std::size_t>(point)]) {
          if (face_normals[static_cast<std::size_t>(g)].dot(face_normals[f]) >= cos_crease - 1e-9) {
            sum += face_normals[static_cast<std::size_t>(g)];
          }
        }
        n = sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : face_normals[f];
      }
      Eigen::Vector3d c(style.diffuse.cast<double>());
      if (has_colors) {
        int ci;
        if (color_per_vertex) {
          ci = color_index.empty() ? point : (i < color_index.size() ? color_index[i] : -2);
        } else {
          ci = color_index.empty() ? static_cast<int>(f) : (f < color_index.size() ? color_index[f] : -2);
        }
        if (!check_index(ci, colors.size(), "color")) {
          return false;
        }
        c = colors[static_cast<std::size_t>(ci)].cwiseMax(0.0).cwiseMin(1.0);
      }
      VertexKey key{point,
                    {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
                    {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())}};
      auto [it, inserted] = vertex_of.try_emplace(key, static_cast<std::uint32_t>(soup.vertices.size()));
      if (inserted) {
        MeshVertex v;
        const Eigen::Vector3d& p = points[static_cast<std::size_t>(point)];
        for (int a = 0; a < 3; ++a) {
          v.position[a] = static_cast<float>(p[a]);
          v.normal[a] = key.n[a];
          v.color[a] = key.c[a];
        }
        soup.vertices.push_back(v);
      }
      corner_vertex.push_back(it->second);
      corner_position.push_back(points[static_cast<std::size_t>(point)].cast<float>());
    }
    triangles.clear();
    triangulate_polygon(corner_position, triangles);
    for (const auto& t : triangles) {
      MeshTriangle tri{{corner_vertex[static_cast<std::size_t>(t[0])], corner_vertex[static_cast<std::size_t>(t[1])],
                        corner_vertex[static_cast<std::size_t>(t[2])]}};
      if (!ccw) {
        std::swap(tri.v[1], tri.v[2]);  // stored counter-clockwise from the front
      }
      soup.triangles.push_back(tri);
    }
    if (soup.triangles.size() + ctx.builder->triangle_count() > ctx.builder->capacity().max_triangles) {
      return fail_at(ctx, where,
                     "model too large: " + std::to_string(soup.triangles.size() + ctx.builder->triangle_count()) +
                         "+ triangles, capacity " + std::to_string(ctx.builder->capacity().max_triangles));
    }
  }
  return emit(ctx, ifs.pos, T, style, solid, soup, true);
}

// Extrusion (VRML97 6.18): the cross-section swept along the spine in each spine point's cross-section plane,
// scaled and oriented per point, written as the IndexedFaceSet it is (sides as quads, caps as polygons) so
// ccw, solid, convex and creaseAngle behave as there.
bool build_extrusion(Context& ctx, const Node& ex, const Eigen::Affine3d& T, const ShapeStyle& style) {
  bool begin_cap = true, end_cap = true;
  if (!read_bool(ctx, ex, "beginCap", begin_cap) || !read_bool(ctx, ex, "endCap", end_cap)) {
    return false;
  }
  auto read_list = [&](std::string_view name, std::size_t width, std::vector<double> fallback,
                       std::vector<double>& out) {
    const FieldValue* f = ex.field(name);
    out = f == nullptr ? std::move(fallback) : f->numbers;
    if (out.size() % width != 0 || (f != nullptr && out.empty() && name != "crossSection" && name != "spine")) {
      return fail_at(ctx, f ? f->pos : ex.pos,
                     "Extrusion." + std::string(name) + ": " + std::to_string(out.size()) +
                         " numbers, expected a non-empty multiple of " + std::to_string(width));
    }
    return true;
  };
  std::vector<double> cross, spine, scale, orientation;
  if (!read_list("crossSection", 2, {1, 1, 1, -1, -1, -1, -1, 1, 1, 1}, cross) ||
      !read_list("spine", 3, {0, 0, 0, 0, 1, 0}, spine) || !read_list("scale", 2, {1, 1}, scale) ||
      !read_list("orientation", 4, {0, 0, 1, 0}, orientation)) {
    return false;
  }
  const std::size_t nc = cross.size() / 2, ns = spine.size() / 3;
  if (nc < 2 || ns < 2) {
    return true;  // nothing to sweep
  }
  if (nc * ns > limits::kMaxVertices) {
    return fail_at(
        ctx, ex.pos,
        "Extrusion of " + std::to_string(nc * ns) + " points, capacity " + std::to_string(limits::kMaxVertices));
  }
  auto S = [&](std::size_t i) { return Eigen::Vector3d(spine[3 * i], spine[3 * i + 1], spine[3 * i + 2]); };
  const bool spine_closed = (S(0) - S(ns - 1)).norm() < 1e-12;
  const bool cross_closed =
      std::abs(cross[0] - cross[2 * nc - 2]) < 1e-12 && std::abs(cross[1] - cross[2 * nc - 1]) < 1e-12;
  // Y axis per spine point: the tangent by central differences (ends: one-sided, or wrapped when closed).
  std::vector<Eigen::Vector3d> Y(ns), Z(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    Eigen::Vector3d d;
    if (i == 0) {
      d = spine_closed ? S(1) - S(ns - 2) : S(1) - S(0);
    } else if (i == ns - 1) {
      d = spine_closed ? S(1) - S(ns - 2) : S(ns - 1) - S(ns - 2);
    } else {
      d = S(i + 1) - S(i - 1);
    }
    Y[i] = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d(0, 1, 0);
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    if (i > 0 && i + 1 < ns) {
      z = (S(i + 1) - S(i)).cross(S(i - 1) - S(i));
    } else if (spine_closed && ns > 2) {
      z = (S(1) - S(0)).cross(S(ns - 2) - S(0));
    }
    Z[i] = z;
  }
  // Open ends take their neighbour's Z; collinear points take the previous one; all collinear: the rotation
  // of +Y onto the spine applied to +Z.
  bool any = false;
  for (std::size_t i = 0; i < ns; ++i) {
    any = any || Z[i].norm() > 1e-12;
  }
  if (!any) {
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 1, 0), Y[0]);
    for (auto& z : Z) {
      z = q * Eigen::Vector3d(0, 0, 1);
    }
  } else {
    std::size_t first = 0;
    while (Z[first].norm() <= 1e-12) {
      ++first;
    }
    for (std::size_t i = 0; i < first; ++i) {
      Z[i] = Z[first];
    }
    for (std::size_t i = first + 1; i < ns; ++i) {
      if (Z[i].norm() <= 1e-12) {
        Z[i] = Z[i - 1];
      }
    }
    for (std::size_t i = 0; i < ns; ++i) {
      Z[i].normalize();
      if (i > 0 && Z[i].dot(Z[i - 1]) < 0) {
        Z[i] = -Z[i];
      }
    }
  }
  auto node = std::make_shared<Node>();
  node->type = "IndexedFaceSet";
  node->pos = ex.pos;
  for (const char* name : {"ccw", "solid", "convex", "creaseAngle"}) {
    if (const FieldValue* f = ex.field(name)) {
      node->fields[name] = *f;
    }
  }
  auto coord = std::make_shared<Node>();
  coord->type = "Coordinate";
  FieldValue& points = coord->fields["point"];
  points.numbers.reserve(nc * ns * 3);
  for (std::size_t i = 0; i < ns; ++i) {
    const Eigen::Vector3d X = Y[i].cross(Z[i]);
    Eigen::Matrix3d scp;
    scp << X, Y[i], Z[i];
    const std::size_t oi = std::min(i, orientation.size() / 4 - 1), si = std::min(i, scale.size() / 2 - 1);
    const Eigen::Vector3d axis(orientation[4 * oi], orientation[4 * oi + 1], orientation[4 * oi + 2]);
    const Eigen::Matrix3d R = axis.norm() > 0
                                  ? Eigen::AngleAxisd(orientation[4 * oi + 3], axis.normalized()).toRotationMatrix()
                                  : Eigen::Matrix3d::Identity();
    for (std::size_t j = 0; j < nc; ++j) {
      const Eigen::Vector3d local(scale[2 * si] * cross[2 * j], 0, scale[2 * si + 1] * cross[2 * j + 1]);
      const Eigen::Vector3d p = S(i) + scp * (R * local);
      points.numbers.insert(points.numbers.end(), {p.x(), p.y(), p.z()});
    }
  }
  node->fields["coord"].nodes.push_back(coord);
  FieldValue& index = node->fields["coordIndex"];
  auto at = [&](std::size_t i, std::size_t j) { return static_cast<double>(i * nc + j); };
  for (std::size_t i = 0; i + 1 < ns; ++i) {
    for (std::size_t j = 0; j + 1 < nc; ++j) {
      index.numbers.insert(index.numbers.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j), -1.0});
    }
  }
  const std::size_t cap = cross_closed ? nc - 1 : nc;
  if (begin_cap && cap >= 3) {
    for (std::size_t j = cap; j-- > 0;) {
      index.numbers.push_back(at(0, j));
    }
    index.numbers.push_back(-1.0);
  }
  if (end_cap && cap >= 3) {
    for (std::size_t j = 0; j < cap; ++j) {
      index.numbers.push_back(at(ns - 1, j));
    }
    index.numbers.push_back(-1.0);
  }
  return build_indexed_face_set(ctx, *node, T, style);
}

// Points placed through T, checked as emit() checks vertices.
bool place_points(Context& ctx, SourcePos pos, const Eigen::Affine3d& T, std::vector<Eigen::Vector3d>& points) {
  for (Eigen::Vector3d& p : points) {
    p = T * p;
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e9) {
      return fail_at(ctx, pos, "vertex out of range after transforms (absurd scale or translation)");
    }
  }
  return true;
}

// VRML97 6.23 / 6.36: lines and points are unlit; their colours are the Color node's, else the Material's
// emissiveColor, else white (no Material).
Eigen::Vector3d unlit_colour(const ShapeStyle& style) {
  return style.has_material ? style.emissive.cast<double>() : Eigen::Vector3d(1, 1, 1);
}

void set_colour(float* out, const Eigen::Vector3d& c) {
  for (int k = 0; k < 3; ++k) {
    out[k] = static_cast<float>(std::clamp(c[k], 0.0, 1.0));
  }
}

// IndexedLineSet (VRML97 6.23): polylines of coordIndex (-1 separated) as segments; colours per vertex (colorIndex,
// else coordIndex) or per polyline (colorIndex, else in order).
bool build_line_set(Context& ctx, const Node& ils, const Eigen::Affine3d& T, const ShapeStyle& style) {
  bool color_per_vertex = true;
  std::vector<Eigen::Vector3d> points, colors;
  std::vector<int> coord_index, color_index;
  if (!read_bool(ctx, ils, "colorPerVertex", color_per_vertex) ||
      !read_triples(ctx, child_node(ils, "coord"), "point", points) ||
      !read_triples(ctx, child_node(ils, "color"), "color", colors) ||
      !read_indices(ctx, ils, "coordIndex", coord_index) || !read_indices(ctx, ils, "colorIndex", color_index) ||
      !place_points(ctx, ils.pos, T, points)) {
    return false;
  }
  const FieldValue* coord_field = ils.field("coordIndex");
  const SourcePos where = coord_field ? coord_field->pos : ils.pos;
  // Colour `i` of the Color node (its range checked), or the unlit colour without one.
  auto colour_at = [&](int i, Eigen::Vector3d& c) {
    if (colors.empty()) {
      c = unlit_colour(style);
      return true;
    }
    if (i < 0 || static_cast<std::size_t>(i) >= colors.size()) {
      return fail_at(ctx, where,
                     "IndexedLineSet colour index " + std::to_string(i) + " out of range (" +
                         std::to_string(colors.size()) + " colours)");
    }
    c = colors[static_cast<std::size_t>(i)];
    return true;
  };
  // colorIndex entry `e`, or `fallback` when colorIndex is empty (or too short: that is an error).
  auto color_entry = [&](std::size_t e, int fallback) {
    return color_index.empty() ? fallback : (e < color_index.size() ? color_index[e] : -1);
  };
  std::size_t polyline = 0;
  for (std::size_t i = 0; i < coord_index.size(); ++i) {
    const int k = coord_index[i];
    if (k < 0) {
      ++polyline;
      continue;
    }
    if (static_cast<std::size_t>(k) >= points.size()) {
      return fail_at(
          ctx, where,
          "coordIndex " + std::to_string(k) + " out of range (" + std::to_string(points.size()) + " points)");
    }
    if (i + 1 >= coord_index.size() || coord_index[i + 1] < 0) {
      continue;  // the polyline's last point
    }
    const int next = coord_index[i + 1];
    if (static_cast<std::size_t>(next) >= points.size()) {
      return fail_at(
          ctx, where,
          "coordIndex " + std::to_string(next) + " out of range (" + std::to_string(points.size()) + " points)");
    }
    Eigen::Vector3d ca, cb;
    if (color_per_vertex) {  // colorIndex parallels coordIndex; without it the colours follow the points
      if (!colour_at(color_entry(i, k), ca) || !colour_at(color_entry(i + 1, next), cb)) {
        return false;
      }
    } else {
      if (!colour_at(color_entry(polyline, static_cast<int>(polyline)), ca)) {
        return false;
      }
      cb = ca;
    }
    MeshLine line;
    line.body = ctx.body;
    line.lod = ctx.lod;
    line.lod_level = ctx.lod_level;
    set_colour(line.color_a, ca);
    set_colour(line.color_b, cb);
    for (int a = 0; a < 3; ++a) {
      line.a[a] = static_cast<float>(points[static_cast<std::size_t>(k)][a]);
      line.b[a] = static_cast<float>(points[static_cast<std::size_t>(next)][a]);
    }
    if (!ctx.builder->add_line(line)) {
      return fail_at(ctx, where, ctx.builder->error());
    }
  }
  return true;
}

// PointSet (VRML97 6.36): each point in its colour (color[i], else the unlit colour).
bool build_point_set(Context& ctx, const Node& ps, const Eigen::Affine3d& T, const ShapeStyle& style) {
  std::vector<Eigen::Vector3d> points, colors;
  if (!read_triples(ctx, child_node(ps, "coord"), "point", points) ||
      !read_triples(ctx, child_node(ps, "color"), "color", colors) || !place_points(ctx, ps.pos, T, points)) {
    return false;
  }
  if (!colors.empty() && colors.size() < points.size()) {
    return fail_at(
        ctx, ps.pos,
        "PointSet: " + std::to_string(colors.size()) + " colours for " + std::to_string(points.size()) + " points");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    MeshPoint point;
    point.body = ctx.body;
    point.lod = ctx.lod;
    point.lod_level = ctx.lod_level;
    set_colour(point.color, colors.empty() ? unlit_colour(style) : colors[i]);
    for (int a = 0; a < 3; ++a) {
      point.p[a] = static_cast<float>(points[i][a]);
    }
    if (!ctx.builder->add_point(point)) {
      return fail_at(ctx, ps.pos, ctx.builder->error());
    }
  }
  return true;
}

bool build_primitive(Context& ctx, const Node& g, const Eigen::Affine3d& T, const ShapeStyle& style) {
  TriangleSoup soup;
  constexpr double kMaxSize = 1e6;  // metres: beyond this a primitive is a unit mistake, not geometry
  auto check = [&](double v, const char* what) {
    if (!(v >= 0.0) || v > kMaxSize) {
      return fail_at(ctx, g.pos, g.type + "." + what + " = " + std::to_string(v) + " outside [0, 1e6]");
    }
    return true;
  };
  const int seg = limits::kPrimitiveSegments;
  if (g.type == "Box") {
    double size[3] = {2, 2, 2};
    if (!read_numbers(ctx, g, "size", 3, size) || !check(size[0], "size") || !check(size[1], "size") ||
        !check(size[2], "size")) {
      return false;
    }
    tessellate_box(static_cast<float>(size[0]), static_cast<float>(size[1]), static_cast<float>(size[2]), soup);
  } else if (g.type == "Cylinder") {
    double radius = 1, height = 2;
    bool bottom = true, side = true, top = true;
    if (!read_numbers(ctx, g, "radius", 1, &radius) || !read_numbers(ctx, g, "height", 1, &height) ||
        !read_bool(ctx, g, "bottom", bottom) || !read_bool(ctx, g, "side", side) || !read_bool(ctx, g, "top", top) ||
        !check(radius, "radius") || !check(height, "height")) {
      return false;
    }
    tessellate_cylinder(static_cast<float>(radius), static_cast<float>(height), bottom, side, top, seg, soup);
  } else if (g.type == "Cone") {
    double radius = 1, height = 2;
    bool bottom = true, side = true;
    if (!read_numbers(ctx, g, "bottomRadius", 1, &radius) || !read_numbers(ctx, g, "height", 1, &height) ||
        !read_bool(ctx, g, "bottom", bottom) || !read_bool(ctx, g, "side", side) || !check(radius, "bottomRadius") ||
        !check(height, "height")) {
      return false;
    }
    tessellate_cone(static_cast<float>(radius), static_cast<float>(height), bottom, side, seg, soup);
  } else {  // Sphere
    double radius = 1;
    if (!read_numbers(ctx, g, "radius", 1, &radius) || !check(radius, "radius")) {
      return false;
    }
    tessellate_sphere(static_cast<float>(radius), seg, limits::kSphereStacks, soup);
  }
  return emit(ctx, g.pos, T, style, true, soup, false);
}

bool build_nodes(Context& ctx, const std::vector<NodePtr>& nodes, const Eigen::Affine3d& T, int depth);
bool load_inline(Context& ctx, const Node& node, const Eigen::Affine3d& T);

// A USE of a stored geometry: an instance of its mesh (stored through T_first) placed by T * T_first^-1, its
// colour the new Material's unless the geometry carries its own Color node.
bool add_shared_instance(Context& ctx, SourcePos pos, const Node& geometry, const SharedGeometry& shared,
                         const Eigen::Affine3d& T, const ShapeStyle& style) {
  const Eigen::Affine3d relative = T * shared.T_root_first_inverse;
  const Eigen::Matrix3d A = relative.linear();
  if (!A.allFinite() || !relative.translation().allFinite() || relative.translation().cwiseAbs().maxCoeff() > 1e9) {
    return fail_at(ctx, pos, "vertex out of range after transforms (absurd scale or translation)");
  }
  MeshInstance inst;
  inst.mesh = shared.mesh;
  inst.body = ctx.body;
  inst.lod = ctx.lod;
  inst.lod_level = ctx.lod_level;
  inst.identity = false;
  inst.rigid = (A.transpose() * A - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
  inst.mirrored = A.determinant() < 0;
  const bool own_colors = geometry.type == "IndexedFaceSet" && child_node(geometry, "color") != nullptr;
  inst.override_color = !own_colors && style.diffuse != shared.diffuse;
  for (int r = 0; r < 3; ++r) {
    inst.color[r] = style.diffuse[r];
    inst.translation[r] = static_cast<float>(relative.translation()[r]);
    for (int c = 0; c < 3; ++c) {
      inst.linear[3 * r + c] = static_cast<float>(A(r, c));
    }
  }
  if (!ctx.builder->add_instance(inst)) {
    return fail_at(ctx, pos, ctx.builder->error());
  }
  return true;
}

// A Transform's matrix. VRML97: P' = T * C * R * SR * S * -SR * -C * P
bool local_transform(Context& ctx, const Node& node, Eigen::Affine3d& local) {
  double t[3] = {0, 0, 0}, r[4] = {0, 0, 1, 0}, s[3] = {1, 1, 1}, c[3] = {0, 0, 0}, so[4] = {0, 0, 1, 0};
  if (!read_numbers(ctx, node, "translation", 3, t) || !read_numbers(ctx, node, "rotation", 4, r) ||
      !read_numbers(ctx, node, "scale", 3, s) || !read_numbers(ctx, node, "center", 3, c) ||
      !read_numbers(ctx, node, "scaleOrientation", 4, so)) {
    return false;
  }
  auto rotation = [](const double* q) -> Eigen::Matrix3d {
    const Eigen::Vector3d axis(q[0], q[1], q[2]);
    if (axis.norm() == 0.0) {
      return Eigen::Matrix3d::Identity();
    }
    return Eigen::AngleAxisd(q[3], axis.normalized()).toRotationMatrix();
  };
  const Eigen::Vector3d center(c[0], c[1], c[2]);
  const Eigen::Matrix3d SR = rotation(so);
  local = Eigen::Affine3d::Identity();
  local.translate(Eigen::Vector3d(t[0], t[1], t[2]) + center);
  local.rotate(rotation(r) * SR);
  local.scale(Eigen::Vector3d(s[0], s[1], s[2]));
  local.rotate(SR.transpose());
  local.translate(-center);
  return true;
}

bool build_node(Context& ctx, const Node& node, const Eigen::Affine3d& T, int depth);

// LOD (VRML97 6.26): every level is stored, under a LOD record the renderer picks a level of per frame by the
// camera's distance to `center` (in the LOD's units) against `range`. Levels beyond range + 1 are ignored (as the
// standard says); with one level, or none drawn, it is a group. An empty `range` draws level 0 (the browser's choice).
bool build_lod(Context& ctx, const Node& node, const Eigen::Affine3d& T, int depth) {
  const FieldValue* level = node.field("level");
  if (level == nullptr || level->nodes.empty()) {
    return true;
  }
  double center[3] = {0, 0, 0};
  if (!read_numbers(ctx, node, "center", 3, center)) {
    return false;
  }
  const FieldValue* range = node.field("range");
  const std::size_t ranges = range == nullptr ? 0 : range->numbers.size();
  const std::size_t levels = std::min(level->nodes.size(), ranges + 1);
  if (levels > limits::kMaxLodLevels) {
    return fail_at(ctx, range->pos,
                   "LOD with " + std::to_string(levels) + " levels, capacity " + std::to_string(limits::kMaxLodLevels));
  }
  if (levels == 1) {
    return level->nodes.front() == nullptr || build_node(ctx, *level->nodes.front(), T, depth + 1);
  }
  MeshLod lod;
  lod.body = ctx.body;
  lod.parent = ctx.lod;
  lod.parent_level = ctx.lod_level;
  lod.level_count = static_cast<std::uint16_t>(levels);
  const Eigen::Vector3d c = T * Eigen::Vector3d(center[0], center[1], center[2]);
  lod.scale = static_cast<float>(std::cbrt(std::abs(T.linear().determinant())));
  if (!c.allFinite() || !(lod.scale > 0.0f) || !std::isfinite(lod.scale)) {
    return fail_at(ctx, node.pos, "LOD center out of range after transforms");
  }
  for (int a = 0; a < 3; ++a) {
    lod.center[a] = static_cast<float>(c[a]);
  }
  for (std::size_t i = 0; i + 1 < levels; ++i) {
    const double r = range->numbers[i];
    if (!(r >= 0.0) || (i > 0 && r < range->numbers[i - 1])) {
      return fail_at(ctx, range->pos, "LOD.range: expected non-negative ascending distances");
    }
    lod.range[i] = static_cast<float>(r);
  }
  const auto index = static_cast<std::uint16_t>(ctx.builder->lod_count());
  if (!ctx.builder->add_lod(lod)) {
    return fail_at(ctx, node.pos, ctx.builder->error());
  }
  const std::uint16_t outer = ctx.lod, outer_level = ctx.lod_level;
  bool ok = true;
  for (std::size_t i = 0; i < levels && ok; ++i) {
    ctx.lod = index;
    ctx.lod_level = static_cast<std::uint16_t>(i);
    ok = level->nodes[i] == nullptr || build_node(ctx, *level->nodes[i], T, depth + 1);
  }
  ctx.lod = outer;
  ctx.lod_level = outer_level;
  return ok;
}

bool build_node(Context& ctx, const Node& node, const Eigen::Affine3d& T, int depth) {
  if (depth > limits::kMaxVrmlNesting) {
    return fail_at(ctx, node.pos, nesting_error());
  }
  if (++*ctx.nodes_built > kMaxExpandedNodes) {
    return fail_at(ctx, node.pos,
                   "scene expands to more than " + std::to_string(kMaxExpandedNodes) + " nodes through DEF/USE");
  }
  if (node.type == "Transform") {
    Eigen::Affine3d local;
    if (!local_transform(ctx, node, local)) {
      return false;
    }
    const FieldValue* children = node.field("children");
    return children == nullptr || build_nodes(ctx, children->nodes, T * local, depth + 1);
  }
  // Grouping nodes drawn as their children: Collision's proxy is never drawn; Anchor's link is not followed;
  // a Billboard is drawn as authored (not turned to the viewer: the loader has no viewer).
  if (node.type == "Group" || node.type == "Collision" || node.type == "Anchor" || node.type == "Billboard") {
    const FieldValue* children = node.field("children");
    return children == nullptr || build_nodes(ctx, children->nodes, T, depth + 1);
  }
  if (node.type == "Switch") {  // only choice[whichChoice]; -1 (the default) or out of range draws nothing
    double which = -1;
    if (!read_numbers(ctx, node, "whichChoice", 1, &which)) {
      return false;
    }
    const FieldValue* choice = node.field("choice");
    if (choice == nullptr || which < 0 || which != std::floor(which) ||
        which >= static_cast<double>(choice->nodes.size())) {
      return true;
    }
    const NodePtr& chosen = choice->nodes[static_cast<std::size_t>(which)];
    return chosen == nullptr || build_node(ctx, *chosen, T, depth + 1);
  }
  if (node.type == "LOD") {
    return build_lod(ctx, node, T, depth);
  }
  if (node.type == "Shape") {
    ShapeStyle style;
    if (!read_style(ctx, child_node(node, "appearance"), style)) {
      return false;
    }
    const Node* geometry = child_node(node, "geometry");
    if (geometry == nullptr) {
      return true;
    }
    if (geometry->type == "IndexedLineSet") {
      return build_line_set(ctx, *geometry, T, style);
    }
    if (geometry->type == "PointSet") {
      return build_point_set(ctx, *geometry, T, style);
    }
    const SharedKey key{geometry, style.emissive[0], style.emissive[1], style.emissive[2], style.transparency};
    if (ctx.shared != nullptr) {
      if (auto it = ctx.shared->find(key); it != ctx.shared->end()) {
        return add_shared_instance(ctx, node.pos, *geometry, it->second, T, style);
      }
    }
    bool built = false;
    if (geometry->type == "IndexedFaceSet") {
      built = build_indexed_face_set(ctx, *geometry, T, style);
    } else if (geometry->type == "Extrusion") {
      built = build_extrusion(ctx, *geometry, T, style);
    } else if (geometry->type == "Box" || geometry->type == "Cylinder" || geometry->type == "Cone" ||
               geometry->type == "Sphere") {
      built = build_primitive(ctx, *geometry, T, style);
    } else {
      return fail_at(ctx, geometry->pos, geometry->type + " is not a geometry node");
    }
    const std::uint32_t mesh = ctx.builder->last_mesh();
    if (built && ctx.shared != nullptr && mesh != MeshSetBuilder::kNotInstanceable &&
        std::abs(T.linear().determinant()) > 1e-300) {
      ctx.shared->emplace(key, SharedGeometry{mesh, T.inverse(), style.diffuse});
    }
    return built;
  }
  if (node.type == "Inline") {
    return load_inline(ctx, node, T);
  }
  // Appearance, Material, Coordinate ... outside their parent: nothing to draw.
  return true;
}

bool build_nodes(Context& ctx, const std::vector<NodePtr>& nodes, const Eigen::Affine3d& T, int depth) {
  for (const NodePtr& n : nodes) {
    if (n && !build_node(ctx, *n, T, depth)) {
      return false;
    }
  }
  return true;
}

bool load_text(Context& ctx, std::string_view text, const Eigen::Affine3d& T) {
  std::vector<NodePtr> roots;
  // Parts Inlined from a file with a header may omit theirs (CAD exporters write parts that way).
  Parser parser(text, ctx.file, *ctx.warnings, ctx.inline_depth > 0, ctx.base_directory);
  if (!parser.parse(roots)) {
    ctx.error = parser.error();
    return false;
  }
  SharedGeometries shared;  // keyed by this file's nodes, which live until the return
  SharedGeometries* outer = ctx.shared;
  ctx.shared = &shared;
  const bool ok = build_nodes(ctx, roots, T, 0);
  ctx.shared = outer;
  return ok;
}

bool load_inline(Context& ctx, const Node& node, const Eigen::Affine3d& T) {
  const FieldValue* url = node.field("url");
  if (url == nullptr || url->strings.empty()) {
    return fail_at(ctx, node.pos, "Inline without url");
  }
  if (ctx.base_directory.empty()) {
    return fail_at(ctx, node.pos, "Inline is not allowed here (no base directory)");
  }
  if (ctx.inline_depth + 1 > limits::kMaxInlineDepth) {
    return fail_at(ctx, node.pos,
                   "Inline nested deeper than " + std::to_string(limits::kMaxInlineDepth) + " files (a cycle?)");
  }
  for (const std::string& u : url->strings) {
    if (u.find("://") != std::string::npos) {
      continue;  // network urls are not fetched
    }
    const std::string path = !u.empty() && u[0] == '/' ? u : ctx.base_directory + "/" + u;
    std::string text;
    if (!read_whole_file(path, text)) {
      continue;
    }
    Context child = ctx;
    child.file = path;
    child.base_directory = directory_of(path);
    child.inline_depth = ctx.inline_depth + 1;
    child.error.clear();
    if (!load_text(child, text, T)) {
      ctx.error = child.error;
      return false;
    }
    return true;
  }
  return fail_at(ctx, url->pos,
                 "Inline url '" + url->strings.front() + "' not found (relative to " + ctx.base_directory + ")");
}

// ---------------------------------------------------------------------------------------------- robots

struct RobotWalk {
  Context* ctx = nullptr;
  std::vector<VrmlJoint>* joints = nullptr;
  MeshSetBuilder* builder = nullptr;  // null: description only
  std::string only_joint;             // not empty: that joint's geometry only, on body 0
};

Pose3 pose_of(const Eigen::Affine3d& T) {
  Pose3 p = Pose3::identity();
  // Joint frames are rigid; a scale in the chain is left in the geometry, not in the joint pose.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    R = -R;
  }
  p.R = R;
  p.t = T.translation();
  return p;
}

bool add_geometry(RobotWalk& w, const Node& node, const Eigen::Affine3d& T, int joint, int depth) {
  if (w.builder == nullptr || joint < 0 ||
      (!w.only_joint.empty() && (*w.joints)[static_cast<std::size_t>(joint)].name != w.only_joint)) {
    return true;
  }
  const std::size_t before = w.builder->drawn_triangle_count();
  w.ctx->body = w.only_joint.empty() ? static_cast<std::uint16_t>(joint) : std::uint16_t{0};
  if (!build_node(*w.ctx, node, T, depth)) {
    return false;
  }
  (*w.joints)[static_cast<std::size_t>(joint)].triangles += w.builder->drawn_triangle_count() - before;
  return true;
}

bool walk_robot(RobotWalk& w, const Node& node, const Eigen::Affine3d& T, int joint, int depth);

bool walk_children(RobotWalk& w, const Node& node, const Eigen::Affine3d& T, int joint, int depth) {
  const FieldValue* children = node.field("children");
  if (children == nullptr) {
    return true;
  }
  for (const NodePtr& c : children->nodes) {
    if (c && !walk_robot(w, *c, T, joint, depth + 1)) {
      return false;
    }
  }
  return true;
}

bool walk_robot(RobotWalk& w, const Node& node, const Eigen::Affine3d& T, int joint, int depth) {
  Context& ctx = *w.ctx;
  if (depth > limits::kMaxVrmlNesting) {
    return fail_at(ctx, node.pos, nesting_error());
  }
  if (node.proto == "Joint") {
    if (w.joints->size() >= limits::kMaxBodies) {
      return fail_at(ctx, node.pos, "more than " + std::to_string(limits::kMaxBodies) + " Joints (capacity)");
    }
    Eigen::Affine3d local;
    if (!local_transform(ctx, node, local)) {
      return false;
    }
    VrmlJoint j;
    j.parent = joint;
    j.T_parent_joint = pose_of(T * local);
    j.name = node.def_name;
    if (const FieldValue* f = node.proto_field("name"); j.name.empty() && f && !f->strings.empty()) {
      j.name = f->strings.front();
    }
    if (j.name.empty()) {
      j.name = "joint" + std::to_string(w.joints->size());
    }
    if (const FieldValue* f = node.proto_field("jointType"); f && !f->strings.empty()) {
      j.type = f->strings.front();
    }
    if (const FieldValue* f = node.proto_field("jointId"); f && f->numbers.size() == 1) {
      j.id = static_cast<int>(f->numbers.front());
    }
    if (const FieldValue* f = node.proto_field("jointAxis"); f != nullptr) {
      if (f->numbers.size() == 3) {
        const Eigen::Vector3d a(f->numbers[0], f->numbers[1], f->numbers[2]);
        if (!(a.norm() > 0)) {
          return fail_at(ctx, f->pos, "Joint " + j.name + ": jointAxis must not be zero");
        }
        j.axis = a.normalized();
      } else if (f->strings.size() == 1 && (f->strings[0] == "X" || f->strings[0] == "Y" || f->strings[0] == "Z")) {
        j.axis = Eigen::Vector3d::Unit(f->strings[0][0] - 'X');
      } else if (!f->numbers.empty() || !f->strings.empty()) {
        return fail_at(ctx, f->pos, "Joint " + j.name + ": jointAxis must be 3 numbers or \"X\", \"Y\", \"Z\"");
      }
    }
    for (auto [name, out] : {std::pair{"ulimit", &j.ulimit}, std::pair{"llimit", &j.llimit},
                             std::pair{"uvlimit", &j.uvlimit}, std::pair{"lvlimit", &j.lvlimit}}) {
      if (const FieldValue* f = node.proto_field(name)) {
        *out = f->numbers;
      }
    }
    const int index = static_cast<int>(w.joints->size());
    w.joints->push_back(std::move(j));
    return walk_children(w, node, Eigen::Affine3d::Identity(), index, depth);
  }
  if (node.proto == "Segment") {
    if (joint < 0) {
      return fail_at(ctx, node.pos, "Segment outside any Joint");
    }
    VrmlJoint& j = (*w.joints)[static_cast<std::size_t>(joint)];
    double mass = 0, com[3] = {0, 0, 0};
    const FieldValue* m = node.proto_field("mass");
    const FieldValue* c = node.proto_field("centerOfMass");
    const FieldValue* I = node.proto_field("momentsOfInertia");
    if (m && m->numbers.size() == 1) {
      mass = m->numbers[0];
    }
    if (c && c->numbers.size() == 3) {
      for (int a = 0; a < 3; ++a) {
        com[a] = c->numbers[static_cast<std::size_t>(a)];
      }
    }
    if (!(mass >= 0) || (I && I->numbers.size() != 9)) {
      return fail_at(ctx, node.pos, "Segment: mass must be >= 0 and momentsOfInertia 9 numbers");
    }
    // The Segment's own frame is the joint's frame moved by any Transforms between them.
    const Pose3 T_joint_segment = pose_of(T);
    if (j.segments == 0) {
      j.center_of_mass = T_joint_segment.R * Eigen::Vector3d(com[0], com[1], com[2]) + T_joint_segment.t;
      if (I) {
        j.moments_of_inertia = T_joint_segment.R * Eigen::Map<const Eigen::Matrix3d>(I->numbers.data()).transpose() *
                               T_joint_segment.R.transpose();
      }
    }
    j.mass += mass;
    ++j.segments;
    const FieldValue* children = node.field("children");
    if (children != nullptr) {
      for (const NodePtr& child : children->nodes) {
        if (child && !add_geometry(w, *child, T, joint, depth + 1)) {
          return false;
        }
      }
    }
    return true;
  }
  if (node.type == "Transform") {
    Eigen::Affine3d local;
    if (!local_transform(ctx, node, local)) {
      return false;
    }
    return walk_children(w, node, T * local, joint, depth);
  }
  if (node.type == "Group" || node.type == "Collision" || node.type == "Anchor" || node.type == "Billboard") {
    return walk_children(w, node, T, joint, depth);
  }
  return add_geometry(w, node, T, joint, depth);  // a Shape directly under a Joint, or anything else
}

}  // namespace

LoadReport load_vrml_string(std::string_view text, const std::string& display_name, const std::string& base_directory,
                            MeshSetBuilder& builder, std::uint16_t body, const Pose3& T_body_file, double scale) {
  LoadReport report;
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    report.error = display_name + ": scale must be a positive finite number";
    return report;
  }
  Context ctx;
  ctx.file = display_name;
  ctx.base_directory = base_directory;
  ctx.body = body;
  ctx.builder = &builder;
  ctx.warnings = &report.warnings;
  Eigen::Affine3d root = Eigen::Affine3d::Identity();
  root.linear() = T_body_file.R;
  root.translation() = T_body_file.t;
  root.scale(scale);
  report.ok = load_text(ctx, text, root);
  report.error = ctx.error;
  return report;
}

LoadReport load_vrml_file(const std::string& path, MeshSetBuilder& builder, std::uint16_t body,
                          const Pose3& T_body_file, double scale) {
  std::string text;
  if (!read_whole_file(path, text)) {
    LoadReport report;
    report.error = path + (is_folder(path) ? ": is a folder, expected a VRML file" : ": cannot open file");
    return report;
  }
  return load_vrml_string(text, path, directory_of(path), builder, body, T_body_file, scale);
}

VrmlRobot load_vrml_robot(const std::string& path, MeshSetBuilder* builder, const std::string& only_joint) {
  std::string text;
  if (!read_whole_file(path, text)) {
    VrmlRobot robot;
    robot.report.error = path + (is_folder(path) ? ": is a folder, expected a VRML file" : ": cannot open file");
    return robot;
  }
  return load_vrml_robot_string(text, path, directory_of(path), builder, only_joint);
}

VrmlRobot load_vrml_robot_string(std::string_view text, const std::string& display_name,
                                 const std::string& base_directory, MeshSetBuilder* builder,
                                 const std::string& only_joint) {
  VrmlRobot robot;
  const std::string& path = display_name;
  Context ctx;
  ctx.file = path;
  ctx.base_directory = base_directory;
  ctx.builder = builder;
  ctx.warnings = &robot.report.warnings;
  std::vector<NodePtr> roots;
  Parser parser(text, ctx.file, *ctx.warnings, false, ctx.base_directory);
  if (!parser.parse(roots)) {
    robot.report.error = parser.error();
    return robot;
  }
  SharedGeometries shared;
  ctx.shared = &shared;
  RobotWalk walk{&ctx, &robot.joints, builder, only_joint};
  for (const NodePtr& n : roots) {
    if (n && !walk_robot(walk, *n, Eigen::Affine3d::Identity(), -1, 0)) {
      robot.report.error = ctx.error;
      return robot;
    }
  }
  if (robot.joints.empty()) {
    robot.report.error = path + ": no Joint (an OpenHRP/choreonoid model uses the Joint and Segment PROTOs)";
    return robot;
  }
  if (!only_joint.empty()) {
    bool found = false;
    for (const VrmlJoint& j : robot.joints) {
      found = found || j.name == only_joint;
    }
    if (!found) {
      robot.report.error = path + ": no Joint named '" + only_joint + "'";
      return robot;
    }
  }
  robot.report.ok = true;
  return robot;
}

}  // namespace arkin::render
