// safewalk::yaml — the strict configuration reader of server.yaml, the
// scenarios (config/scenarios/*.yaml) and the map descriptions
// (config/maps/*.yaml), on yaml-cpp.
//
// A Document parses the text once and refuses a document that is not YAML,
// whose top level is not a mapping, or that repeats a key in a mapping. The
// typed getters of Map read one key each (required, or optional with a
// default; numbers within a Range, integers, booleans, text, names of an enum,
// lists of 2 or 3 numbers, nested maps and lists) and record the key as
// expected; Document::finish() then refuses the first key that nobody asked
// about, listing the expected keys of its mapping, nearest first. Null values
// (`key:` or `key: ~`) count as absent.
//
// Every refusal is a yaml::Error naming the origin (file), the key path
// ("mpc.horizon_samples", "goals[1].t"), the value, the expected range and
// the YAML line, in one of two styles:
//   Style::KeyPath   <origin>: key '<path>': expected <what>, got '<value>' (line <n>)
//                    <origin>: unknown key '<path>' (expected one of: a, b) (line <n>)
//   Style::FileLine  <origin>:<n>: <label>: '<key>' must be <what> (got <value>)
//                    <origin>:<n>: <label>: unknown field '<key>' (expected: a, b)
// where <label> is the map's label (Map::labelled; by default its path).
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace safewalk::yaml {

/// A refused document; what() is the whole one-line message.
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, std::string key, int line);
  const std::string& key() const noexcept { return key_; }  ///< key path; "" for the document
  int line() const noexcept { return line_; }              ///< 1-based; 0 when unknown

 private:
  std::string key_;
  int line_;
};

/// How messages are written (see the header comment).
enum class Style : std::uint8_t { KeyPath, FileLine };

/// An interval of accepted numbers, with its unit for messages:
/// "[0.01, 1] s", "(0, 5) m", "> 0", ">= 0".
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< min itself is refused
  bool max_open = false;  ///< max itself is refused
  const char* unit = "";

  bool contains(double v) const;
  std::string text() const;
};
/// [min, max]
constexpr Range closed(double min, double max, const char* unit = "") { return {min, max, false, false, unit}; }
/// (min, max)
constexpr Range open(double min, double max, const char* unit = "") { return {min, max, true, true, unit}; }
/// (min, max]
constexpr Range open_closed(double min, double max, const char* unit = "") { return {min, max, true, false, unit}; }
/// > min
constexpr Range above(double min, const char* unit = "") {
  return {min, std::numeric_limits<double>::infinity(), true, false, unit};
}
/// >= min
constexpr Range at_least(double min, const char* unit = "") {
  return {min, std::numeric_limits<double>::infinity(), false, false, unit};
}
/// any finite number
constexpr Range finite() { return {}; }

/// One name of an enum, for Map::choice.
template <typename E>
struct Name {
  E value;
  const char* name;
};

namespace detail {
struct State;
}

class List;

/// A mapping of the document at a key path.
class Map {
 public:
  const std::string& path() const { return path_; }  ///< "" for the top level
  int line() const;                                 ///< 1-based line of the mapping
  /// The same mapping, named `label` in FileLine messages ("obstacles[2] (wall)").
  Map labelled(std::string label) const;

  /// True when `key` is present and not null. Records the key as expected.
  bool has(const char* key) const;
  /// True when `key` holds a mapping. Records the key as expected.
  bool is_map(const char* key) const;
  /// Records `key` as expected without reading it.
  void allow(const char* key) const;

  double number(const char* key, const Range& range) const;
  double number(const char* key, const Range& range, double fallback) const;
  int integer(const char* key, int min, int max) const;
  int integer(const char* key, int min, int max, int fallback) const;
  /// A non-negative integer (no sign) of at most `max`.
  std::uint64_t count(const char* key, std::uint64_t max) const;
  std::uint64_t count(const char* key, std::uint64_t max, std::uint64_t fallback) const;
  bool boolean(const char* key) const;
  bool boolean(const char* key, bool fallback) const;
  std::string text(const char* key) const;
  std::string text(const char* key, const std::string& fallback) const;
  /// A list of exactly N numbers within `range` ([x, y], [x, y, z]).
  template <std::size_t N>
  std::array<double, N> numbers(const char* key, const Range& range = finite()) const {
    std::array<double, N> v{};
    read_numbers(key, range, v.data(), N);
    return v;
  }
  /// One of `names` by name.
  template <typename E, std::size_t N>
  E choice(const char* key, const Name<E> (&names)[N]) const {
    const char* list[N];
    for (std::size_t i = 0; i < N; ++i) list[i] = names[i].name;
    return names[choose(key, list, N)].value;
  }
  template <typename E, std::size_t N>
  E choice(const char* key, const Name<E> (&names)[N], E fallback) const {
    return has(key) ? choice(key, names) : fallback;
  }

  Map map(const char* key) const;                  ///< a required nested mapping
  std::optional<Map> optional_map(const char* key) const;
  List list(const char* key) const;                ///< a required list
  std::optional<List> optional_list(const char* key) const;

  /// Refuses the value of `key` (present or not) with `what`: KeyPath
  /// "<origin>: key '<path>': <what>, got '<value>' (line <n>)", FileLine
  /// "<origin>:<n>: <label>: <what>".
  [[noreturn]] void fail(const char* key, const std::string& what) const;
  /// Refuses the mapping itself with a message of the caller's.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  friend class Document;
  friend class List;
  Map(std::shared_ptr<detail::State> state, YAML::Node node, std::string path, std::string label);
  YAML::Node get(const char* key) const;  // records the key
  double read_number(const YAML::Node& n, const char* key, const Range& range) const;
  void read_numbers(const char* key, const Range& range, double* out, std::size_t n) const;
  std::size_t choose(const char* key, const char* const* names, std::size_t count) const;

  std::shared_ptr<detail::State> state_;
  YAML::Node node_;
  std::string path_;
  std::string label_;
};

/// A list of the document at a key path.
class List {
 public:
  std::size_t size() const { return node_.size(); }
  const std::string& path() const { return path_; }
  int line() const;
  /// Element i as a mapping (path "<list>[i]").
  Map map(std::size_t i) const;
  /// Element i as a number.
  double number(std::size_t i, const Range& range = finite()) const;
  /// Refuses the list (or element i) with `what` ("expected ..."), as Map::fail.
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail(std::size_t i, const std::string& what) const;

 private:
  friend class Map;
  List(std::shared_ptr<detail::State> state, YAML::Node node, std::string path, std::string parent_label,
       std::string key);
  std::shared_ptr<detail::State> state_;
  YAML::Node node_;
  std::string path_;
  std::string parent_label_;  // FileLine messages name the list's key in its parent's label
  std::string key_;
};

/// One parsed document.
class Document {
 public:
  /// Parses `text`; `origin` names it in messages ("config 'server.yaml'",
  /// "corridor.yaml"). Throws Error for invalid YAML or a repeated key.
  Document(const std::string& text, std::string origin, Style style = Style::KeyPath);
  /// Reads and parses the file at `path`; Error "<origin>: cannot open the file".
  /// A file that may be cut short is refused before parsing: its last line
  /// has no newline; its last significant line is a plain key with nothing
  /// after the ':' (a block opened and never filled: write "key: ~" for an
  /// absent value there); or it opens with the document start marker "---"
  /// and does not close with the end marker "..." (so a file so framed is
  /// refused at any cut). A cut between complete keys of an unframed file
  /// cannot be told.
  static Document load(const std::string& path, std::string origin, Style style = Style::KeyPath);

  bool is_map() const;
  /// The top level; Error "<origin>: expected a mapping at the top level" when it is not one.
  Map root() const;
  /// Refuses the first key present that no getter asked about (in document order).
  void finish() const;

 private:
  std::shared_ptr<detail::State> state_;
};

}  // namespace safewalk::yaml
