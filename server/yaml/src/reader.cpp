// The strict configuration reader (reader.hpp).
#include "safewalk/yaml/reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <utility>
#include <vector>

namespace safewalk::yaml {

namespace detail {

// What a document has been asked so far, by mapping.
struct Opened {
  std::string label;               // FileLine name of the mapping
  std::vector<std::string> keys;   // asked, in asking order
};

struct State {
  std::string origin;
  Style style = Style::KeyPath;
  YAML::Node root;
  std::map<std::string, Opened> opened;  // key path of a mapping -> what was asked of it
};

}  // namespace detail

namespace {

using detail::State;

constexpr std::size_t kMaxValueChars = 60;   // a value quoted in a message is cut after this
constexpr std::size_t kMaxMisspelling = 2;   // edits that make a present key a misspelling of a missing one
constexpr std::size_t kLettersPerEdit = 3;   // ... and at most one edit per this many letters of the key
constexpr const char* kTopLabel = "top level";
constexpr const char* kDocumentStart = "---";  // YAML's document start marker (YAML 1.2, 9.1.4)
constexpr const char* kDocumentEnd = "...";    // ... and its document end marker

int line_of(const YAML::Node& n) { return n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string flow(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  std::string s = out.c_str();
  return s.size() > kMaxValueChars ? s.substr(0, kMaxValueChars) + "..." : s;
}

// The value as messages quote it: KeyPath 'text' (or nothing), FileLine bare.
std::string describe(const State& st, const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  const std::string text = n.IsScalar() ? n.Scalar() : flow(n);
  return st.style == Style::KeyPath ? "'" + text + "'" : text;
}

std::string line_suffix(int line) { return line > 0 ? " (line " + std::to_string(line) + ")" : ""; }

std::string file_line(const State& st, int line) {
  return line > 0 ? st.origin + ":" + std::to_string(line) : st.origin;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The expected keys, nearest to `key` first (ties in asking order).
std::string nearest_first(const std::vector<std::string>& expected, const std::string& key) {
  std::vector<std::string> sorted = expected;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const std::string& a, const std::string& b) {
    return edit_distance(key, a) < edit_distance(key, b);
  });
  std::string list;
  for (const auto& k : sorted) list += (list.empty() ? "" : ", ") + k;
  return list.empty() ? "none" : list;
}

[[noreturn]] void unknown_key(const State& st, const std::string& path, const detail::Opened& opened,
                              const YAML::Node& key_node) {
  const std::string key = key_node.Scalar();
  const int line = line_of(key_node);
  const std::string list = nearest_first(opened.keys, key);
  if (st.style == Style::KeyPath)
    throw Error(st.origin + ": unknown key '" + join(path, key) + "' (expected one of: " + list + ")" +
                    line_suffix(line),
                join(path, key), line);
  throw Error(file_line(st, line) + ": " + opened.label + ": unknown field '" + key + "' (expected: " + list + ")",
              join(path, key), line);
}

// Refuses repeated and non-text keys anywhere in the tree.
void check_keys(const State& st, const YAML::Node& node, const std::string& path) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) check_keys(st, node[i], path + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key -> line
  for (const auto& item : node) {
    const int line = line_of(item.first);
    if (!item.first.IsScalar()) {
      const std::string where = path.empty() ? kTopLabel : path;
      if (st.style == Style::KeyPath)
        throw Error(st.origin + ": key '" + flow(item.first) + "' in " + where + ": keys must be plain text" +
                        line_suffix(line),
                    path, line);
      throw Error(file_line(st, line) + ": " + where + ": keys must be plain text (got " + flow(item.first) + ")",
                  path, line);
    }
    const std::string key = item.first.Scalar();
    const auto [it, fresh] = seen.emplace(key, line);
    if (!fresh) {
      const std::string first = std::to_string(it->second);
      if (st.style == Style::KeyPath)
        throw Error(st.origin + ": duplicate key '" + join(path, key) + "' (first at line " + first + ")" +
                        line_suffix(line),
                    join(path, key), line);
      throw Error(file_line(st, line) + ": " + (path.empty() ? kTopLabel : path) + ": duplicate field '" + key +
                      "' (first at line " + first + ")",
                  join(path, key), line);
    }
    check_keys(st, item.second, join(path, key));
  }
}

void finish_node(const State& st, const YAML::Node& node, const std::string& path) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) finish_node(st, node[i], path + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  const auto opened = st.opened.find(path);
  if (opened == st.opened.end()) return;  // never read as a mapping: whoever read it refused it already
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    const auto& keys = opened->second.keys;
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) unknown_key(st, path, opened->second, item.first);
    finish_node(st, item.second, join(path, key));
  }
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// yaml-cpp's conversion of a scalar (YAML::convert<T>, so values parse
// exactly as yaml-cpp reads them); false for a non-scalar or a text it does
// not convert.
template <typename T>
bool scalar_as(const YAML::Node& n, T* out) {
  if (!n.IsScalar()) return false;
  try {
    *out = n.as<T>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

constexpr unsigned char kDelete = 0x7f;
constexpr unsigned char kNextLine = 0x85;  // NEL, printable in YAML (the C1 controls are not)
constexpr unsigned char kNoBreakSpace = 0xa0;

std::string hex_byte(char c) {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto b = static_cast<unsigned char>(c);
  return {kHex[b >> 4], kHex[b & 0xf]};
}

// The offset of the first byte that is not part of a printable UTF-8
// character (tab, line feed and carriage return are printable), if any.
std::optional<std::size_t> first_unprintable(const std::string& text) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char b = byte(i);
    if (b < 0x80) {
      if ((b < 0x20 && b != '\t' && b != '\n' && b != '\r') || b == kDelete) return i;
      ++i;
      continue;
    }
    // A multi-byte sequence: its length from the lead byte, then continuation
    // bytes 10xxxxxx; overlong forms and surrogates are refused.
    const std::size_t length = b >= 0xc2 && b <= 0xdf ? 2 : b >= 0xe0 && b <= 0xef ? 3 : b >= 0xf0 && b <= 0xf4 ? 4 : 0;
    if (length == 0 || i + length > text.size()) return i;
    std::uint32_t code = b & (0xff >> (length + 1));
    for (std::size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xc0) != 0x80) return i;
      code = (code << 6) | (byte(i + k) & 0x3f);
    }
    const std::uint32_t least = length == 2 ? 0x80 : length == 3 ? 0x800 : 0x10000;
    if (code < least || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return i;
    if (code < kNoBreakSpace && code != kNextLine) return i;  // C1 controls
    i += length;
  }
  return std::nullopt;
}

}  // namespace

Error::Error(const std::string& message, std::string key, int line)
    : std::runtime_error(message), key_(std::move(key)), line_(line) {}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::text() const {
  const std::string u = *unit ? std::string(" ") + unit : std::string();
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (!has_min && !has_max) return "a finite number" + u;
  if (!has_max) return (min_open ? "> " : ">= ") + number_text(min) + u;
  if (!has_min) return (max_open ? "< " : "<= ") + number_text(max) + u;
  return std::string("in ") + (min_open ? "(" : "[") + number_text(min) + ", " + number_text(max) +
         (max_open ? ")" : "]") + u;
}

// ---- Map --------------------------------------------------------------------

Map::Map(std::shared_ptr<State> state, YAML::Node node, std::string path, std::string label)
    : state_(std::move(state)), node_(std::move(node)), path_(std::move(path)), label_(std::move(label)) {
  detail::Opened& o = state_->opened[path_];
  o.label = label_;
}

int Map::line() const { return line_of(node_); }

Map Map::labelled(std::string label) const {
  Map m = *this;
  m.label_ = std::move(label);
  state_->opened[path_].label = m.label_;
  return m;
}

YAML::Node Map::get(const char* key) const {
  allow(key);
  const YAML::Node n = node_[key];
  return n;
}

void Map::allow(const char* key) const {
  auto& keys = state_->opened[path_].keys;
  if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.emplace_back(key);
}

bool Map::has(const char* key) const {
  const YAML::Node n = get(key);
  return n.IsDefined() && !n.IsNull();
}

bool Map::is_map(const char* key) const {
  const YAML::Node n = get(key);
  return n.IsDefined() && n.IsMap();
}

void Map::fail(const char* key, const std::string& what) const {
  const State& st = *state_;
  const YAML::Node n = node_[key];
  const int line = line_of(n) > 0 ? line_of(n) : this->line();
  const std::string path = join(path_, key);
  if (st.style == Style::KeyPath)
    throw Error(st.origin + ": key '" + path + "': " + what + ", got " + describe(st, n) + line_suffix(line), path,
                line);
  throw Error(file_line(st, line) + ": " + label_ + ": " + what, path, line);
}

void Map::fail(const std::string& message) const {
  const State& st = *state_;
  if (st.style == Style::KeyPath) throw Error(st.origin + ": " + message + line_suffix(line()), path_, line());
  throw Error(file_line(st, line()) + ": " + label_ + ": " + message, path_, line());
}

namespace {

// The value of `key` refused: "expected <expectation>" / "'key' must be <expectation>".
[[noreturn]] void refuse(const Map& m, const State& st, const char* key, const YAML::Node& n,
                         const std::string& expectation) {
  if (st.style == Style::KeyPath) m.fail(key, "expected " + expectation);
  if (!n.IsDefined() || n.IsNull()) m.fail(key, std::string("missing '") + key + "'");
  m.fail(key, std::string("'") + key + "' must be " + expectation + " (got " + describe(st, n) + ")");
}

// A required key is missing. A present key nobody asked about that is a
// misspelling of it is the better message: it is refused as unknown.
[[noreturn]] void missing(const Map& m, const State& st, const YAML::Node& map_node, const char* key,
                          const std::string& expectation) {
  const auto& opened = st.opened.at(m.path());
  for (const auto& item : map_node) {
    const std::string present = item.first.Scalar();
    if (std::find(opened.keys.begin(), opened.keys.end(), present) != opened.keys.end()) continue;
    if (edit_distance(present, key) <= std::min(kMaxMisspelling, std::strlen(key) / kLettersPerEdit))
      unknown_key(st, m.path(), opened, item.first);
  }
  refuse(m, st, key, YAML::Node(), expectation);
}

}  // namespace

double Map::read_number(const YAML::Node& n, const char* key, const Range& range) const {
  const State& st = *state_;
  double v = 0.0;
  const bool ok = scalar_as(n, &v);
  if (!ok) refuse(*this, st, key, n, "a number");
  if (!std::isfinite(v)) refuse(*this, st, key, n, "a finite number");
  if (!range.contains(v))
    refuse(*this, st, key, n, st.style == Style::KeyPath ? "a number " + range.text() : range.text());
  return v;
}

double Map::number(const char* key, const Range& range) const {
  const YAML::Node n = get(key);
  const bool bounded = std::isfinite(range.min) || std::isfinite(range.max);
  if (!n.IsDefined() || n.IsNull())
    missing(*this, *state_, node_, key, bounded ? "a number " + range.text() : std::string("a number"));
  return read_number(n, key, range);
}

double Map::number(const char* key, const Range& range, double fallback) const {
  return has(key) ? number(key, range) : fallback;
}

int Map::integer(const char* key, int min, int max) const {
  const YAML::Node n = get(key);
  const std::string expectation =
      "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, expectation);
  int v = 0;
  const bool ok = scalar_as(n, &v);
  if (!ok || v < min || v > max) refuse(*this, *state_, key, n, expectation);
  return v;
}

int Map::integer(const char* key, int min, int max, int fallback) const {
  return has(key) ? integer(key, min, max) : fallback;
}

std::uint64_t Map::count(const char* key, std::uint64_t max) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, "a non-negative integer");
  std::uint64_t v = 0;
  const bool ok = !n.Scalar().empty() && n.Scalar()[0] != '-' && scalar_as(n, &v);
  if (!ok) refuse(*this, *state_, key, n, "a non-negative integer");
  if (v > max) refuse(*this, *state_, key, n, "at most " + std::to_string(max));
  return v;
}

std::uint64_t Map::count(const char* key, std::uint64_t max, std::uint64_t fallback) const {
  return has(key) ? count(key, max) : fallback;
}

bool Map::boolean(const char* key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, "true or false");
  bool v = false;
  const bool ok = scalar_as(n, &v);
  if (!ok) refuse(*this, *state_, key, n, "true or false");
  return v;
}

bool Map::boolean(const char* key, bool fallback) const { return has(key) ? boolean(key) : fallback; }

std::string Map::text(const char* key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, "a string");
  if (!n.IsScalar()) refuse(*this, *state_, key, n, "a string");
  return n.Scalar();
}

std::string Map::text(const char* key, const std::string& fallback) const {
  return has(key) ? text(key) : fallback;
}

void Map::read_numbers(const char* key, const Range& range, double* out, std::size_t n) const {
  const State& st = *state_;
  const YAML::Node node = get(key);
  const std::string count_text = std::to_string(n);
  const std::string expectation =
      st.style == Style::KeyPath ? (n == 2 ? "[x, y] (2 numbers)" : "[x, y, z] (3 numbers)")
                                 : "a list of " + count_text + " numbers";
  if (!node.IsDefined() || node.IsNull()) missing(*this, st, node_, key, expectation);
  if (!node.IsSequence() || node.size() != n) refuse(*this, st, key, node, expectation);
  for (std::size_t i = 0; i < n; ++i) {
    if (st.style == Style::FileLine) {
      // The whole list is quoted: "'to' must be a list of 2 numbers (got [1, a])".
      if (!scalar_as(node[i], &out[i])) refuse(*this, st, key, node, expectation);
      if (!std::isfinite(out[i])) refuse(*this, st, key, node, "finite");
      if (!range.contains(out[i])) refuse(*this, st, key, node, range.text());
    } else {
      const List list(state_, node, join(path_, key), label_, key);
      out[i] = list.number(i, range);
    }
  }
}

std::size_t Map::choose(const char* key, const char* const* names, std::size_t count) const {
  const YAML::Node n = get(key);
  std::string list;
  for (std::size_t i = 0; i < count; ++i)
    list += std::string(i == 0 ? "" : i + 1 == count ? " or " : ", ") + names[i];
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, list);
  if (n.IsScalar())
    for (std::size_t i = 0; i < count; ++i)
      if (n.Scalar() == names[i]) return i;
  refuse(*this, *state_, key, n, list);
}

Map Map::map(const char* key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, "a mapping");
  if (!n.IsMap()) refuse(*this, *state_, key, n, "a mapping");
  const std::string path = join(path_, key);
  return Map(state_, n, path, path);
}

std::optional<Map> Map::optional_map(const char* key) const {
  if (!has(key)) return std::nullopt;
  return map(key);
}

List Map::list(const char* key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) missing(*this, *state_, node_, key, "a list");
  if (!n.IsSequence()) refuse(*this, *state_, key, n, "a list");
  return List(state_, n, join(path_, key), label_, key);
}

std::optional<List> Map::optional_list(const char* key) const {
  if (!has(key)) return std::nullopt;
  return list(key);
}

// ---- List -------------------------------------------------------------------

List::List(std::shared_ptr<State> state, YAML::Node node, std::string path, std::string parent_label,
           std::string key)
    : state_(std::move(state)),
      node_(std::move(node)),
      path_(std::move(path)),
      parent_label_(std::move(parent_label)),
      key_(std::move(key)) {}

int List::line() const { return line_of(node_); }

Map List::map(std::size_t i) const {
  const std::string path = path_ + "[" + std::to_string(i) + "]";
  const YAML::Node n = node_[i];
  if (!n.IsMap()) fail(i, "expected a mapping");
  return Map(state_, n, path, path);
}

double List::number(std::size_t i, const Range& range) const {
  const YAML::Node n = node_[i];
  double v = 0.0;
  const bool ok = scalar_as(n, &v);
  if (!ok) fail(i, "expected a number");
  if (!std::isfinite(v)) fail(i, "expected a finite number");
  if (!range.contains(v)) fail(i, "expected a number " + range.text());
  return v;
}

void List::fail(const std::string& what) const {
  const State& st = *state_;
  if (st.style == Style::KeyPath)
    throw Error(st.origin + ": key '" + path_ + "': " + what + ", got " + describe(st, node_) + line_suffix(line()),
                path_, line());
  throw Error(file_line(st, line()) + ": " + parent_label_ + ": '" + key_ + "': " + what + " (got " +
                  describe(st, node_) + ")",
              path_, line());
}

void List::fail(std::size_t i, const std::string& what) const {
  const State& st = *state_;
  const YAML::Node n = node_[i];
  const std::string path = path_ + "[" + std::to_string(i) + "]";
  const int line = line_of(n) > 0 ? line_of(n) : this->line();
  if (st.style == Style::KeyPath)
    throw Error(st.origin + ": key '" + path + "': " + what + ", got " + describe(st, n) + line_suffix(line), path,
                line);
  throw Error(file_line(st, line) + ": " + path + ": " + what + " (got " + describe(st, n) + ")", path, line);
}

// ---- Document ---------------------------------------------------------------

Document::Document(const std::string& text, std::string origin, Style style) : state_(std::make_shared<State>()) {
  State& st = *state_;
  st.origin = std::move(origin);
  st.style = style;
  const auto invalid = [&](const std::string& why, int line) {
    if (style == Style::KeyPath) throw Error(st.origin + ": not valid YAML: " + why + line_suffix(line), "", line);
    throw Error(file_line(st, line) + ": not valid YAML (" + why + ")", "", line);
  };
  // YAML streams hold printable characters only (YAML 1.2, 5.1), in UTF-8;
  // yaml-cpp accepts others, and a newline flipped into a control character
  // at the end of a comment hides the next line inside the comment.
  if (const auto bad = first_unprintable(text))
    invalid("byte 0x" + hex_byte(text[*bad]) + " is not a printable UTF-8 character",
            static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(*bad), '\n')) + 1);
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    invalid(e.msg, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
  // YAML::Load would return the first document and drop the others without
  // a word: a '---' or '...' line in the middle of a file cuts it short.
  if (documents.size() > 1)
    invalid("a second document (after a '---' or '...' line): one file is one document", line_of(documents[1]));
  if (!documents.empty()) st.root = documents.front();
  check_keys(st, st.root, "");
}

namespace {

// A line's text without its comment and surrounding blanks: "" for a blank
// or comment-only line. (A '#' inside a quoted scalar does not matter here:
// only the marker lines '---' and '...' are looked at.)
std::string significant(const std::string& line) {
  std::string s = line.substr(0, line.find('#'));
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

// A file that opens its document with the start marker '---' (its first
// significant line) must close it with the end marker '...' (its last):
// a file cut short anywhere after the start, even exactly at a line end,
// lost its end marker. 0 when the file is so closed or does not open with
// '---'; else the line where the end marker is missing (the last line).
int missing_end_marker(const std::string& bytes) {
  std::vector<std::string> lines;
  std::stringstream in(bytes);
  for (std::string line; std::getline(in, line);) lines.push_back(significant(line));
  const auto first = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return !l.empty(); });
  const std::string start_then_content = std::string(kDocumentStart) + " ";
  if (first == lines.end() || (*first != kDocumentStart && first->rfind(start_then_content, 0) != 0)) return 0;
  const auto last = std::find_if(lines.rbegin(), lines.rend(), [](const std::string& l) { return !l.empty(); });
  if (*last == kDocumentEnd) return 0;
  return static_cast<int>(lines.size());
}

// The key of the file's last significant line when it is a plain key with
// nothing after its ':' ("crowd:", "- people:"): a block opened and never
// filled, what a file cut at the end of that line looks like (an absent
// value at the very end is written "key: ~"). "" otherwise; `line` is set
// to that line.
std::string dangling_last_key(const std::string& bytes, int* line) {
  std::stringstream in(bytes);
  std::string last;
  int n = 0;
  for (std::string l; std::getline(in, l);) {
    ++n;
    if (std::string s = significant(l); !s.empty()) {
      last = std::move(s);
      *line = n;
    }
  }
  if (last.rfind("- ", 0) == 0) last = significant(last.substr(2));
  if (last.size() < 2 || last.back() != ':') return "";
  const std::string key = last.substr(0, last.size() - 1);
  const bool plain = std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  return plain ? key : "";
}

}  // namespace

Document Document::load(const std::string& path, std::string origin, Style style) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(origin + ": cannot open the file", "", 0);
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(origin + ": cannot read the file", "", 0);
  const std::string bytes = text.str();
  const auto truncated = [&](const std::string& why, int line) {
    if (style == Style::KeyPath) throw Error(origin + ": " + why + line_suffix(line), "", line);
    throw Error(origin + ":" + std::to_string(line) + ": " + why, "", line);
  };
  // A text file ends with a newline (every editor writes one); a file cut
  // short by a failed copy or a full disk usually does not, and may still be
  // valid YAML that says less than the whole file did.
  if (!bytes.empty() && bytes.back() != '\n')
    truncated("the last line has no newline: the file may be truncated",
              static_cast<int>(std::count(bytes.begin(), bytes.end(), '\n')) + 1);
  // Cut exactly at a line end: told by the end marker of a file that opens
  // with '---', or by a last key left without its block.
  if (const int line = missing_end_marker(bytes); line > 0)
    truncated(std::string("the document starts with '") + kDocumentStart + "' but does not end with '" +
                  kDocumentEnd + "': the file is truncated",
              line);
  int line = 0;
  if (const std::string key = dangling_last_key(bytes, &line); !key.empty())
    truncated("the last key '" + key + "' has no value: the file may be truncated (an absent value at the end is " +
                  "written '" + key + ": ~')",
              line);
  return Document(bytes, std::move(origin), style);
}

bool Document::is_map() const { return state_->root.IsMap(); }

Map Document::root() const {
  const State& st = *state_;
  if (!st.root.IsMap()) throw Error(st.origin + ": expected a mapping at the top level", "", line_of(st.root));
  return Map(state_, st.root, "", kTopLabel);
}

void Document::finish() const { finish_node(*state_, state_->root, ""); }

}  // namespace safewalk::yaml
