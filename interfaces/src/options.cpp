#include "slict/interfaces/options.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace slict {

std::string Range::to_string() const {
  std::ostringstream os;
  os << (open_lo ? "(" : "[");
  if (std::isinf(lo)) os << "-inf"; else os << lo;
  os << ", ";
  if (std::isinf(hi)) os << "inf"; else os << hi;
  os << "]";
  return os.str();
}

namespace {

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

/// Lists fields as markdown table rows; lists are documented by their first (default) element as `key[i]`.
class MarkdownWriter final : public FieldVisitor {
 public:
  std::string table() const { return "| key | default | allowed | meaning |\n|---|---|---|---|\n" + rows_; }

  void field(std::string_view key, double& value, Range range, std::string_view doc) override {
    row(key, shortest(value), range.to_string(), doc);
  }
  void field(std::string_view key, int& value, Range range, std::string_view doc) override {
    row(key, std::to_string(value), "integer " + range.to_string(), doc);
  }
  void field(std::string_view key, bool& value, std::string_view doc) override {
    row(key, value ? "true" : "false", "true, false", doc);
  }
  void field(std::string_view key, std::string& value, std::string_view doc) override {
    row(key, value.empty() ? "\"\"" : value, "text", doc);
  }
  void field(std::string_view key, Duration& value, Range range, std::string_view doc) override {
    row(key, shortest(value.seconds()), "seconds " + range.to_string(), doc);
  }
  void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
              std::string_view doc) override {
    std::string all;
    for (auto c : choices) all += (all.empty() ? "" : ", ") + std::string(c);
    const auto i = static_cast<size_t>(index);
    row(key, i < choices.size() ? std::string(*(choices.begin() + i)) : "?", all, doc);
  }
  void transform(std::string_view to, std::string_view from, Pose&, std::string_view doc) override {
    const std::string k = "T_" + std::string(to) + "_" + std::string(from);
    row(k, "identity", "{translation: [x,y,z], rotation: [qx,qy,qz,qw]} or {matrix: [16]}; or T_" +
                           std::string(from) + "_" + std::string(to) + " (inverse)", doc);
  }
  void group(std::string_view key, Options& sub, std::string_view) override {
    prefix_.push_back(std::string(key));
    sub.describe(*this);
    prefix_.pop_back();
  }
  void numbers(std::string_view key, std::vector<double>& values, size_t size, std::string_view doc) override {
    std::string d = "[";
    for (size_t i = 0; i < values.size(); ++i) d += (i ? ", " : "") + shortest(values[i]);
    row(key, d + "]", size ? std::to_string(size) + " numbers" : "list of numbers", doc);
  }

 protected:
  size_t begin_list(std::string_view key, size_t, std::string_view) override {
    prefix_.push_back(std::string(key) + "[i]");
    return 1;
  }
  void begin_item(size_t) override {}
  void end_item(size_t, Options&) override {}
  void end_list() override { prefix_.pop_back(); }

 private:
  void row(std::string_view key, const std::string& def, const std::string& allowed, std::string_view doc) {
    std::string path;
    for (const auto& p : prefix_) path += p + ".";
    rows_ += "| `" + path + std::string(key) + "` | " + def + " | " + allowed + " | " + std::string(doc) + " |\n";
  }
  std::vector<std::string> prefix_;
  std::string rows_;
};

}  // namespace

std::string options_reference_markdown(Options& options) {
  MarkdownWriter w;
  options.describe(w);
  return w.table();
}

}  // namespace slict
