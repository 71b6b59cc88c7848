// YAML reading and writing of Options through FieldVisitor (options.hpp).
#include "slict/interfaces/options_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace slict {
namespace {

std::string join_path(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

/// Shortest text that reads back to the same double.
std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string transform_key(std::string_view to, std::string_view from) {
  return "T_" + std::string(to) + "_" + std::string(from);
}

/// Reads a YAML tree into Options, collecting every problem with its key path.
class YamlReader final : public FieldVisitor {
 public:
  explicit YamlReader(const YAML::Node& root) { frames_.push_back(Frame{root, "", {}}); }

  const std::vector<std::string>& errors() const { return errors_; }

  void finish_root(Options& options) { finish_frame(options); }

  void field(std::string_view key, double& value, Range range, std::string_view) override {
    if (auto node = lookup(key)) read_number(key, *node, value, range);
  }
  void field(std::string_view key, int& value, Range range, std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    double x = value;
    if (!read_number(key, *node, x, range)) return;
    if (x != std::floor(x) || std::abs(x) > 2e9) {
      fail(key, "expected an integer, got '" + node->Scalar() + "'");
      return;
    }
    value = static_cast<int>(x);
  }
  void field(std::string_view key, bool& value, std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    if (!node->IsScalar() || !YAML::convert<bool>::decode(*node, value)) {
      fail(key, "expected true or false, got '" + describe_node(*node) + "'");
    }
  }
  void field(std::string_view key, std::string& value, std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    if (!node->IsScalar()) {
      fail(key, "expected a string, got " + describe_node(*node));
      return;
    }
    value = node->Scalar();
  }
  void field(std::string_view key, Duration& value, Range range_seconds, std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    double s = value.seconds();
    if (read_number(key, *node, s, range_seconds)) value = Duration::seconds(s);
  }
  void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
              std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    std::string all;
    int i = 0;
    for (std::string_view c : choices) {
      if (node->IsScalar() && node->Scalar() == c) {
        index = i;
        return;
      }
      all += (all.empty() ? "" : ", ") + std::string(c);
      ++i;
    }
    fail(key, "'" + describe_node(*node) + "' is not one of: " + all);
  }
  void transform(std::string_view to, std::string_view from, Pose& value, std::string_view) override {
    const std::string forward = transform_key(to, from);
    const std::string inverse = transform_key(from, to);
    auto fwd = lookup(forward);
    auto inv = lookup(inverse);
    if (fwd && inv) {
      fail(forward, "both " + forward + " and " + inverse + " are given; give one direction only");
      return;
    }
    if (fwd) read_pose(forward, *fwd, value, false);
    if (inv) read_pose(inverse, *inv, value, true);
  }
  void group(std::string_view key, Options& sub, std::string_view) override {
    auto node = lookup(key);
    YAML::Node content;  // absent group: defaults, still validated
    if (node) {
      if (!node->IsMap() && !node->IsNull()) {
        fail(key, "expected a map of options, got " + describe_node(*node));
        return;
      }
      if (node->IsMap()) content = *node;
    }
    frames_.push_back(Frame{content, join_path(frames_.back().path, key), {}});
    sub.describe(*this);
    finish_frame(sub);
    frames_.pop_back();
  }
  void numbers(std::string_view key, std::vector<double>& values, size_t size, std::string_view) override {
    auto node = lookup(key);
    if (!node) return;
    std::vector<double> out;
    if (!read_numbers(key, *node, out)) return;
    if (size > 0 && out.size() != size) {
      fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(out.size()));
      return;
    }
    values = std::move(out);
  }

 protected:
  size_t begin_list(std::string_view key, size_t current_size, std::string_view) override {
    auto node = lookup(key);
    const std::string path = join_path(frames_.back().path, key);
    lists_.push_back(ListFrame{YAML::Node(), path});
    if (!node) return current_size;
    if (!node->IsSequence()) {
      fail(key, "expected a list, got " + describe_node(*node));
      return current_size;
    }
    lists_.back().node = *node;
    return node->size();
  }
  void begin_item(size_t index) override {
    const ListFrame& list = lists_.back();
    YAML::Node item;
    if (list.node.IsSequence() && index < list.node.size()) item = list.node[index];
    const std::string path = list.path + "." + std::to_string(index);
    if (item.IsDefined() && !item.IsNull() && !item.IsMap()) {
      errors_.push_back(path + ": expected a map of options, got " + describe_node(item));
      item = YAML::Node();
    }
    frames_.push_back(Frame{item, path, {}});
  }
  void end_item(size_t, Options& item) override {
    finish_frame(item);
    frames_.pop_back();
  }
  void end_list() override { lists_.pop_back(); }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::set<std::string> visited;
  };
  struct ListFrame {
    YAML::Node node;
    std::string path;
  };

  static std::string describe_node(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "nothing";
  }

  std::optional<YAML::Node> lookup(std::string_view key) {
    Frame& f = frames_.back();
    f.visited.insert(std::string(key));
    if (!f.node.IsMap()) return std::nullopt;
    YAML::Node n = f.node[std::string(key)];
    if (!n.IsDefined()) return std::nullopt;
    return n;
  }

  void fail(std::string_view key, const std::string& what) {
    errors_.push_back(join_path(frames_.back().path, key) + ": " + what);
  }

  bool parse_double(const YAML::Node& n, double& out) {
    if (!n.IsScalar()) return false;
    const std::string& s = n.Scalar();
    if (s == ".nan" || s == ".NaN" || s == "nan") return false;
    return YAML::convert<double>::decode(n, out) && std::isfinite(out);
  }

  bool read_number(std::string_view key, const YAML::Node& n, double& value, Range range) {
    double x = 0;
    if (!parse_double(n, x)) {
      fail(key, "expected a finite number, got '" + describe_node(n) + "'");
      return false;
    }
    if (!range.contains(x)) {
      fail(key, "value " + n.Scalar() + " is out of range " + range.to_string());
      return false;
    }
    value = x;
    return true;
  }

  bool read_numbers(std::string_view key, const YAML::Node& n, std::vector<double>& out) {
    if (!n.IsSequence()) {
      fail(key, "expected a list of numbers, got " + describe_node(n));
      return false;
    }
    for (size_t i = 0; i < n.size(); ++i) {
      double x = 0;
      if (!parse_double(n[i], x)) {
        fail(key, "element " + std::to_string(i) + " is not a finite number ('" + describe_node(n[i]) + "')");
        return false;
      }
      out.push_back(x);
    }
    return true;
  }

  void read_pose(const std::string& key, const YAML::Node& n, Pose& value, bool invert) {
    if (!n.IsMap()) {
      fail(key, "expected {translation: [x,y,z], rotation: [qx,qy,qz,qw]} or {matrix: [16 numbers]}");
      return;
    }
    const std::string path = join_path(frames_.back().path, key);
    Pose pose;
    std::set<std::string> allowed{"translation", "rotation", "matrix"};
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) errors_.push_back(path + "." + k + ": unknown key (known: matrix, rotation, translation)");
    }
    if (n["matrix"]) {
      if (n["translation"] || n["rotation"]) {
        fail(key, "give either matrix or translation/rotation, not both");
        return;
      }
      std::vector<double> m;
      if (!read_numbers(key + ".matrix", n["matrix"], m)) return;
      if (m.size() != 16 && m.size() != 12) {
        fail(key, "matrix needs 16 (4x4) or 12 (3x4) numbers, row-major; got " + std::to_string(m.size()));
        return;
      }
      Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
      for (size_t r = 0; r < m.size() / 4; ++r)
        for (size_t c = 0; c < 4; ++c) T(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = m[r * 4 + c];
      const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
      if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0) {
        fail(key, "matrix rotation block is not a rotation (R R^T != I or det < 0)");
        return;
      }
      pose = Pose::from_matrix(T);
    } else {
      std::vector<double> t{0, 0, 0}, q{0, 0, 0, 1};
      if (n["translation"]) {
        t.clear();
        if (!read_numbers(key + ".translation", n["translation"], t)) return;
      }
      if (n["rotation"]) {
        q.clear();
        if (!read_numbers(key + ".rotation", n["rotation"], q)) return;
      }
      if (t.size() != 3) {
        fail(key, "translation needs 3 numbers [x, y, z] in metres");
        return;
      }
      if (q.size() != 4) {
        fail(key, "rotation needs a quaternion [qx, qy, qz, qw] (4 numbers)");
        return;
      }
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (std::abs(norm - 1.0) > 1e-3) {
        fail(key, "rotation quaternion [qx, qy, qz, qw] must have unit norm, has " + std::to_string(norm));
        return;
      }
      pose = Pose(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), Eigen::Vector3d(t[0], t[1], t[2]));
    }
    value = invert ? pose.inverse() : pose;
  }

  void finish_frame(Options& options) {
    const Frame& f = frames_.back();
    if (f.node.IsMap()) {
      for (const auto& kv : f.node) {
        const std::string k = kv.first.Scalar();
        if (!f.visited.count(k)) {
          std::string known;
          for (const auto& v : f.visited) known += (known.empty() ? "" : ", ") + v;
          errors_.push_back(join_path(f.path, k) + ": unknown key (known here: " + known + ")");
        }
      }
    }
    const Status s = options.validate();
    if (!s.ok()) errors_.push_back((f.path.empty() ? "" : f.path + ": ") + s.error().message);
  }

  std::vector<Frame> frames_;
  std::vector<ListFrame> lists_;
  std::vector<std::string> errors_;
};

/// Writes Options into a YAML tree.
class YamlWriter final : public FieldVisitor {
 public:
  YamlWriter() { stack_.push_back(YAML::Node(YAML::NodeType::Map)); }
  YAML::Node root() const { return stack_.front(); }

  void field(std::string_view key, double& value, Range, std::string_view) override { top()[std::string(key)] = format_double(value); }
  void field(std::string_view key, int& value, Range, std::string_view) override { top()[std::string(key)] = value; }
  void field(std::string_view key, bool& value, std::string_view) override { top()[std::string(key)] = value; }
  void field(std::string_view key, std::string& value, std::string_view) override { top()[std::string(key)] = value; }
  void field(std::string_view key, Duration& value, Range, std::string_view) override {
    top()[std::string(key)] = format_double(value.seconds());
  }
  void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
              std::string_view) override {
    const auto i = static_cast<size_t>(index);
    top()[std::string(key)] = i < choices.size() ? std::string(*(choices.begin() + i)) : std::string("?");
  }
  void transform(std::string_view to, std::string_view from, Pose& value, std::string_view) override {
    YAML::Node n(YAML::NodeType::Map);
    YAML::Node t(YAML::NodeType::Sequence), q(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) t.push_back(format_double(value.p[i]));
    for (double c : {value.q.x(), value.q.y(), value.q.z(), value.q.w()}) q.push_back(format_double(c));
    t.SetStyle(YAML::EmitterStyle::Flow);
    q.SetStyle(YAML::EmitterStyle::Flow);
    n["translation"] = t;
    n["rotation"] = q;
    top()[transform_key(to, from)] = n;
  }
  void group(std::string_view key, Options& sub, std::string_view) override {
    stack_.push_back(YAML::Node(YAML::NodeType::Map));
    sub.describe(*this);
    YAML::Node n = stack_.back();
    stack_.pop_back();
    top()[std::string(key)] = n;
  }
  void numbers(std::string_view key, std::vector<double>& values, size_t, std::string_view) override {
    YAML::Node n(YAML::NodeType::Sequence);
    for (double v : values) n.push_back(format_double(v));
    n.SetStyle(YAML::EmitterStyle::Flow);
    top()[std::string(key)] = n;
  }

 protected:
  size_t begin_list(std::string_view key, size_t current_size, std::string_view) override {
    list_keys_.push_back(std::string(key));
    lists_.push_back(YAML::Node(YAML::NodeType::Sequence));
    return current_size;
  }
  void begin_item(size_t) override { stack_.push_back(YAML::Node(YAML::NodeType::Map)); }
  void end_item(size_t, Options&) override {
    lists_.back().push_back(stack_.back());
    stack_.pop_back();
  }
  void end_list() override {
    top()[list_keys_.back()] = lists_.back();
    lists_.pop_back();
    list_keys_.pop_back();
  }

 private:
  YAML::Node& top() { return stack_.back(); }
  std::vector<YAML::Node> stack_;
  std::vector<YAML::Node> lists_;
  std::vector<std::string> list_keys_;
};

Status apply_override(YAML::Node& root, const OptionOverride& o, const std::string& source) {
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kInvalidArgument, source + ": --set " + o.path + ": value '" + o.value +
                                                       "' is not valid YAML: " + e.what());
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;
  std::stringstream ss(o.path);
  std::string seg;
  std::vector<std::string> segs;
  while (std::getline(ss, seg, '.')) segs.push_back(seg);
  for (size_t i = 0; i < segs.size(); ++i) {
    const bool last = i + 1 == segs.size();
    YAML::Node next;
    if (cur.IsSequence()) {
      char* end = nullptr;
      const unsigned long idx = std::strtoul(segs[i].c_str(), &end, 10);
      if (segs[i].empty() || *end != '\0' || idx >= cur.size()) {
        return make_error(ErrorCode::kInvalidArgument, "--set " + o.path + ": '" + segs[i] +
                                                           "' is not an index of the list (size " +
                                                           std::to_string(cur.size()) + ")");
      }
      next.reset(cur[idx]);
    } else {
      if (!cur.IsMap() && !cur.IsNull()) {
        return make_error(ErrorCode::kInvalidArgument, "--set " + o.path + ": '" + segs[i] + "' is inside a scalar");
      }
      if (last) {
        cur[segs[i]] = value;
        return ok_status();
      }
      if (!cur[segs[i]].IsDefined() || cur[segs[i]].IsNull()) cur[segs[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(cur[segs[i]]);
    }
    if (last) {
      next = value;  // sequence element: assign content
      return ok_status();
    }
    cur.reset(next);
  }
  return ok_status();
}

}  // namespace

Result<OptionOverride> OptionOverride::parse(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return make_error(ErrorCode::kInvalidArgument, "--set expects key=value (e.g. sensors.imu.rate_hz=400), got '" + text + "'");
  }
  // A list element may be named as in the key reference, lidars[0].topic, or as lidars.0.topic.
  const std::string key = text.substr(0, eq);
  auto bad = [&](const std::string& why) {
    return make_error(ErrorCode::kInvalidArgument, "--set " + key + ": " + why);
  };
  std::string path;
  for (size_t i = 0; i < key.size(); ++i) {
    if (key[i] == ']') return bad("']' without '['");
    if (key[i] != '[') {
      path += key[i];
      continue;
    }
    if (path.empty() || path.back() == '.') return bad("'[' must follow a name (name[index])");
    const size_t close = key.find(']', i);
    const std::string index = close == std::string::npos ? "" : key.substr(i + 1, close - i - 1);
    if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) {
      return bad("a list element is written name[index] with a number for index");
    }
    if (close + 1 < key.size() && key[close + 1] != '.' && key[close + 1] != '[') {
      return bad("name[index] must be followed by '.', '[' or the end");
    }
    path += "." + index;
    i = close;
  }
  if (path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos) {
    return bad("empty name between dots");
  }
  return OptionOverride{path, text.substr(eq + 1)};
}

Status load_options_from_string(const std::string& yaml, Options& options, const std::string& source,
                                const std::vector<OptionOverride>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kCorrupt, source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap() && !root.IsNull()) {
    return make_error(ErrorCode::kCorrupt, source + ": the top level must be a map of options");
  }
  for (const auto& o : overrides) SLICT_RETURN_IF_ERROR(apply_override(root, o, source));
  YamlReader reader(root);
  options.describe(reader);
  reader.finish_root(options);
  if (!reader.errors().empty()) {
    std::string msg = source + ": ";
    for (size_t i = 0; i < reader.errors().size(); ++i) msg += (i ? "; " : "") + reader.errors()[i];
    return make_error(ErrorCode::kInvalidArgument, msg);
  }
  return ok_status();
}

Status load_options_from_file(const std::string& path, Options& options, const std::vector<OptionOverride>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, "cannot open configuration file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_options_from_string(ss.str(), options, path, overrides);
}

std::string options_to_yaml(Options& options) {
  YamlWriter writer;
  options.describe(writer);
  YAML::Emitter out;
  out << writer.root();
  return std::string(out.c_str()) + "\n";
}

}  // namespace slict
