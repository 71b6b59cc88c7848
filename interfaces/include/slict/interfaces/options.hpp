#pragma once
// Typed options (ARCHITECTURE.md "Contracts", STYLE.md): every options struct derives from Options and
// lists its fields once in describe(). The same description drives YAML loading (unknown keys and
// out-of-range values rejected, naming the key), `--set key=value` overrides, and writing the
// effective configuration back out. This header has no YAML in it: algorithm libraries include it
// freely; the YAML side lives in options_yaml.hpp / interfaces/src.
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict {

class FieldVisitor;

/// Base of every options struct.
struct Options {
  virtual ~Options() = default;
  /// Lists every field with its key, range and meaning.
  virtual void describe(FieldVisitor& v) = 0;
  /// Checks that relate several fields (single-field ranges are checked by the visitor).
  /// Returns an error naming the key(s) at fault.
  virtual Status validate() const { return ok_status(); }
};

/// Closed interval for numeric fields. Use open_lo for "strictly greater than lo".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool open_lo = false;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false}; }
  bool contains(double x) const { return (open_lo ? x > lo : x >= lo) && x <= hi; }
  std::string to_string() const;
};

/// Visits the fields of an Options struct. Implemented by the YAML reader and writer.
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void field(std::string_view key, double& value, Range range, std::string_view doc) = 0;
  virtual void field(std::string_view key, int& value, Range range, std::string_view doc) = 0;
  virtual void field(std::string_view key, bool& value, std::string_view doc) = 0;
  virtual void field(std::string_view key, std::string& value, std::string_view doc) = 0;
  /// A duration written in seconds in YAML.
  virtual void field(std::string_view key, Duration& value, Range range_seconds, std::string_view doc) = 0;
  /// A string that must be one of `choices`; stored as the index into choices.
  virtual void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
                      std::string_view doc) = 0;
  /// A rigid transform T_<to>_<from>. YAML accepts either key `T_<to>_<from>` or the inverse direction
  /// `T_<from>_<to>` (inverted on load), never both, as
  ///   {translation: [x, y, z], rotation: [qx, qy, qz, qw]}  or  {matrix: [16 numbers, row-major]}.
  virtual void transform(std::string_view to, std::string_view from, Pose& value, std::string_view doc) = 0;
  /// A nested group of options under `key`.
  virtual void group(std::string_view key, Options& sub, std::string_view doc) = 0;
  /// A list of groups under `key`.
  template <class T>
  void list(std::string_view key, std::vector<T>& items, std::string_view doc) {
    const size_t n = begin_list(key, items.size(), doc);
    items.resize(n);
    for (size_t i = 0; i < n; ++i) {
      begin_item(i);
      items[i].describe(*this);
      end_item(i, items[i]);
    }
    end_list();
  }
  /// A list of numbers under `key` (fixed size when `size` > 0).
  virtual void numbers(std::string_view key, std::vector<double>& values, size_t size, std::string_view doc) = 0;

  /// An enum stored as a choice.
  template <class E>
  void choice_enum(std::string_view key, E& value, std::initializer_list<std::string_view> choices,
                   std::string_view doc) {
    int index = static_cast<int>(value);
    choice(key, index, choices, doc);
    value = static_cast<E>(index);
  }

 protected:
  virtual size_t begin_list(std::string_view key, size_t current_size, std::string_view doc) = 0;
  virtual void begin_item(size_t index) = 0;
  virtual void end_item(size_t index, Options& item) = 0;
  virtual void end_list() = 0;
};

/// A markdown table of every key (dotted path), its default, its range or choices and its meaning,
/// generated from describe(): config/README.md embeds it and a test keeps the two in step.
std::string options_reference_markdown(Options& options);

}  // namespace slict
