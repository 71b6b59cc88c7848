#include "slict/mapping/map_file.hpp"

#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace slict::mapping {

namespace {

constexpr char kMagic[8] = {'S', 'L', 'I', 'C', 'T', 'M', 'A', 'P'};
constexpr uint32_t kVersion = 1;
static_assert(std::endian::native == std::endian::little, "the map file writer assumes a little-endian host");

/// Buffered little-endian writer that keeps the CRC-32 of everything written.
class Writer {
 public:
  explicit Writer(const std::string& path) : out_(path, std::ios::binary | std::ios::trunc) {}
  bool is_open() const { return static_cast<bool>(out_); }

  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes(&v, sizeof(T));
  }
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const char*>(p);
    buf_.append(c, n);
    if (buf_.size() >= (size_t{1} << 20)) flush();
  }
  Status finish(const std::string& path) {
    flush();
    const auto crc = static_cast<uint32_t>(crc_);
    out_.write(reinterpret_cast<const char*>(&crc), sizeof(crc));
    out_.close();
    if (!out_) return make_error(ErrorCode::kIo, path + ": write failed");
    return ok_status();
  }

 private:
  void flush() {
    crc_ = crc32_z(crc_, reinterpret_cast<const Bytef*>(buf_.data()), buf_.size());
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
  }
  std::ofstream out_;
  std::string buf_;
  uLong crc_ = crc32_z(0, nullptr, 0);
};

void put_pose(Writer& w, const Pose& T) {
  for (double v : {T.q.x(), T.q.y(), T.q.z(), T.q.w(), T.p.x(), T.p.y(), T.p.z()}) w.put(v);
}

void put_keyframe(Writer& w, const Keyframe& kf) {
  w.put(kf.id);
  w.put(kf.stamp.ns());
  put_pose(w, kf.T_world_body);
  const PointCloud& c = *kf.cloud_body;
  w.put(c.stamp.ns());
  w.put(static_cast<uint32_t>(c.frame_id.size()));
  w.bytes(c.frame_id.data(), c.frame_id.size());
  w.put(static_cast<uint64_t>(c.points.size()));
  for (const Point& p : c.points) {
    w.put(p.x);
    w.put(p.y);
    w.put(p.z);
    w.put(p.intensity);
    w.put(p.dt_ns);
    w.put(p.ring);
    w.put(p.lidar_id);
  }
}

}  // namespace

Status save_map(const SurfelMap& map, const std::string& path) {
  const MapSnapshot snap = map.snapshot();
  for (const Keyframe& kf : snap.keyframes) {
    if (!kf.cloud_body) {
      return make_error(ErrorCode::kInvalidArgument, path + ": keyframe " + std::to_string(kf.id) +
                                                         " has no cloud in memory (released): attach it first");
    }
  }
  Writer w(path);
  if (!w.is_open()) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  w.bytes(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.put(snap.leaf_size);
  w.put(static_cast<int32_t>(snap.depth_max));
  w.put(static_cast<uint8_t>(snap.keep_leaves ? 1 : 0));
  w.put(static_cast<uint64_t>(snap.nodes.size()));
  for (const NodeRecord& r : snap.nodes) {
    w.put(static_cast<int32_t>(r.key.depth));
    w.put(r.key.x);
    w.put(r.key.y);
    w.put(r.key.z);
    const Moments& m = r.moments;
    for (double v : {m.n, m.s.x(), m.s.y(), m.s.z(), m.c(0, 0), m.c(0, 1), m.c(0, 2), m.c(1, 1), m.c(1, 2), m.c(2, 2)}) {
      w.put(v);
    }
  }
  w.put(static_cast<uint64_t>(snap.keyframes.size()));
  for (const Keyframe& kf : snap.keyframes) put_keyframe(w, kf);
  return w.finish(path);
}

namespace {

/// Bounds-checked little-endian reader; errors name the byte offset.
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : b_(bytes), path_(path) {}
  size_t offset() const { return pos_; }
  size_t remaining() const { return end_ - pos_; }
  void set_end(size_t end) { end_ = end; }

  template <class T>
  Result<T> get(const char* what) {
    if (remaining() < sizeof(T)) return truncated(what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Result<std::string> text(size_t n, const char* what) {
    if (remaining() < n) return truncated(what);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  Error corrupt(const std::string& what) const {
    return make_error(ErrorCode::kCorrupt, path_ + ": byte " + std::to_string(pos_) + ": " + what);
  }

 private:
  Error truncated(const char* what) const {
    return make_error(ErrorCode::kTruncated, path_ + ": file ends at byte " + std::to_string(end_) + " inside " + what +
                                                 " at byte " + std::to_string(pos_));
  }
  const std::string& b_;
  const std::string& path_;
  size_t pos_ = 0;
  size_t end_ = 0;
};

Result<Pose> get_pose(Reader& r) {
  double v[7];
  for (double& x : v) {
    SLICT_ASSIGN_OR_RETURN(x, r.get<double>("a keyframe pose"));
  }
  const Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
  if (!(std::abs(q.norm() - 1.0) < 1e-6)) return r.corrupt("keyframe rotation is not a unit quaternion");
  if (!std::isfinite(v[4]) || !std::isfinite(v[5]) || !std::isfinite(v[6])) {
    return r.corrupt("keyframe translation is not finite");
  }
  return Pose(q, Eigen::Vector3d(v[4], v[5], v[6]));
}

Result<Keyframe> get_keyframe(Reader& r) {
  Keyframe kf;
  SLICT_ASSIGN_OR_RETURN(kf.id, r.get<uint64_t>("a keyframe id"));
  SLICT_ASSIGN_OR_RETURN(const int64_t stamp, r.get<int64_t>("a keyframe stamp"));
  kf.stamp = Time::from_ns(stamp);
  SLICT_ASSIGN_OR_RETURN(kf.T_world_body, get_pose(r));
  auto cloud = std::make_shared<PointCloud>();
  SLICT_ASSIGN_OR_RETURN(const int64_t cloud_stamp, r.get<int64_t>("a cloud stamp"));
  cloud->stamp = Time::from_ns(cloud_stamp);
  SLICT_ASSIGN_OR_RETURN(const uint32_t name_len, r.get<uint32_t>("a frame id length"));
  SLICT_ASSIGN_OR_RETURN(cloud->frame_id, r.text(name_len, "a frame id"));
  SLICT_ASSIGN_OR_RETURN(const uint64_t n, r.get<uint64_t>("a point count"));
  constexpr size_t kPointBytes = 23;
  if (n > r.remaining() / kPointBytes) return r.corrupt("keyframe " + std::to_string(kf.id) + " claims " + std::to_string(n) + " points, more than the file holds");
  cloud->points.resize(n);
  for (Point& p : cloud->points) {
    SLICT_ASSIGN_OR_RETURN(p.x, r.get<float>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.y, r.get<float>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.z, r.get<float>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.intensity, r.get<float>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.dt_ns, r.get<int32_t>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.ring, r.get<uint16_t>("a point"));
    SLICT_ASSIGN_OR_RETURN(p.lidar_id, r.get<uint8_t>("a point"));
  }
  kf.cloud_body = std::move(cloud);
  return kf;
}

Result<MapSnapshot> parse(const std::string& bytes, const std::string& path) {
  Reader r(bytes, path);
  if (bytes.size() < sizeof(kMagic) + 4 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return make_error(ErrorCode::kCorrupt, path + ": not a slict map file (no SLICTMAP magic)");
  }
  uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, bytes.data() + bytes.size() - 4, 4);
  const auto crc = static_cast<uint32_t>(crc32_z(crc32_z(0, nullptr, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size() - 4));
  if (crc != stored_crc) return make_error(ErrorCode::kCorrupt, path + ": CRC mismatch (the file is damaged or truncated)");
  r.set_end(bytes.size() - 4);
  SLICT_ASSIGN_OR_RETURN(const std::string magic, r.text(sizeof(kMagic), "the magic"));
  SLICT_ASSIGN_OR_RETURN(const uint32_t version, r.get<uint32_t>("the version"));
  if (version != kVersion) {
    return make_error(ErrorCode::kUnsupported, path + ": map file version " + std::to_string(version) + " (this build reads " + std::to_string(kVersion) + ")");
  }
  MapSnapshot s;
  SLICT_ASSIGN_OR_RETURN(s.leaf_size, r.get<double>("the leaf size"));
  SLICT_ASSIGN_OR_RETURN(const int32_t depth_max, r.get<int32_t>("the depth"));
  s.depth_max = depth_max;
  SLICT_ASSIGN_OR_RETURN(const uint8_t leaves, r.get<uint8_t>("the leaves flag"));
  if (leaves > 1) return r.corrupt("the leaves flag is " + std::to_string(leaves));
  s.keep_leaves = leaves == 1;
  SLICT_ASSIGN_OR_RETURN(const uint64_t nodes, r.get<uint64_t>("the node count"));
  constexpr size_t kNodeBytes = 4 + 24 + 80;
  if (nodes > r.remaining() / kNodeBytes) return r.corrupt(std::to_string(nodes) + " nodes do not fit in the file");
  s.nodes.resize(nodes);
  for (NodeRecord& n : s.nodes) {
    SLICT_ASSIGN_OR_RETURN(const int32_t depth, r.get<int32_t>("a node"));
    n.key.depth = depth;
    SLICT_ASSIGN_OR_RETURN(n.key.x, r.get<int64_t>("a node"));
    SLICT_ASSIGN_OR_RETURN(n.key.y, r.get<int64_t>("a node"));
    SLICT_ASSIGN_OR_RETURN(n.key.z, r.get<int64_t>("a node"));
    double v[10];
    for (double& x : v) {
      SLICT_ASSIGN_OR_RETURN(x, r.get<double>("a node"));
    }
    n.moments.n = v[0];
    n.moments.s = Eigen::Vector3d(v[1], v[2], v[3]);
    n.moments.c << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
  }
  SLICT_ASSIGN_OR_RETURN(const uint64_t keyframes, r.get<uint64_t>("the keyframe count"));
  if (keyframes > r.remaining() / 64) return r.corrupt(std::to_string(keyframes) + " keyframes do not fit in the file");
  for (uint64_t k = 0; k < keyframes; ++k) {
    SLICT_ASSIGN_OR_RETURN(Keyframe kf, get_keyframe(r));
    s.keyframes.push_back(std::move(kf));
  }
  if (r.remaining() != 0) return r.corrupt(std::to_string(r.remaining()) + " bytes follow the last keyframe");
  return s;
}

}  // namespace

Result<SurfelMap> load_map(const std::string& path, const AssociationOptions& association) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open for reading");
  const std::streamoff size = in.tellg();
  if (size < 0) return make_error(ErrorCode::kIo, path + ": cannot tell its size");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  in.read(bytes.data(), size);
  if (!in) return make_error(ErrorCode::kIo, path + ": read failed");
  SLICT_ASSIGN_OR_RETURN(const MapSnapshot snap, parse(bytes, path));
  auto map = SurfelMap::from_snapshot(snap, association);
  if (!map) return map.error().wrap(path);
  return map;
}

}  // namespace slict::mapping
