#pragma once
// A small streaming JSON writer for slict_data's --json and dump output (one object per line).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace slict::data {

class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The key of the next value inside an object.
  JsonWriter& key(std::string_view k);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(int64_t v);
  JsonWriter& value(uint64_t v);
  JsonWriter& value(int v) { return value(static_cast<int64_t>(v)); }
  JsonWriter& value(uint32_t v) { return value(static_cast<uint64_t>(v)); }
  /// Non-finite values are written as null; the shortest text that reads back as the same value.
  JsonWriter& value(double v);
  JsonWriter& value(float v);
  JsonWriter& value(bool v);
  JsonWriter& null();
  /// key + value in one call.
  template <class T>
  JsonWriter& field(std::string_view k, const T& v) {
    key(k);
    return value(v);
  }
  JsonWriter& numbers(std::string_view k, const double* v, size_t n);

  const std::string& str() const { return out_; }

 private:
  void separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

/// `s` as a JSON string literal with quotes.
std::string json_quote(std::string_view s);

}  // namespace slict::data
