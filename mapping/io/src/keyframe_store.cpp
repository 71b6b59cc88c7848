// The keyframe store (keyframe_store.hpp): an append-only text index plus one binary cloud per keyframe.
#include "slict/mapping/keyframe_store.hpp"

#include <cstring>
#include <filesystem>
#include <sstream>
#include <unordered_set>

#include "slict/interfaces/trajectory_io.hpp"

namespace slict::mapping {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[4] = {'S', 'L', 'K', 'F'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 4 + 4 + 8 + 8 + 8;
constexpr size_t kPointBytes = 24;

std::string index_path(const std::string& dir) { return (fs::path(dir) / "index.txt").string(); }

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T get(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

std::string encode_cloud(uint64_t id, Time stamp, const PointCloud& cloud) {
  std::string out;
  out.reserve(kHeaderBytes + kPointBytes * cloud.size());
  out.append(kMagic, 4);
  put(out, kVersion);
  put(out, id);
  put(out, stamp.ns());
  put(out, static_cast<uint64_t>(cloud.size()));
  for (const Point& p : cloud.points) {
    put(out, p.x);
    put(out, p.y);
    put(out, p.z);
    put(out, p.intensity);
    put(out, p.dt_ns);
    put(out, p.ring);
    put(out, p.lidar_id);
    put(out, uint8_t{0});
  }
  return out;
}

Status write_file_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return make_error(ErrorCode::kIo, tmp + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return make_error(ErrorCode::kIo, tmp + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return make_error(ErrorCode::kIo, tmp + " -> " + path + ": rename failed: " + ec.message());
  return ok_status();
}

Result<std::string> read_all(std::ifstream& in, const std::string& path) {
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return make_error(ErrorCode::kIo, path + ": cannot determine the size");
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<size_t>(size), '\0');
  if (!in.read(bytes.data(), size)) return make_error(ErrorCode::kIo, path + ": read failed");
  return bytes;
}

/// "<id> <TUM line>" -> entry, using the exact TUM parser for the stamp and pose.
Result<KeyframeStoreEntry> parse_index_line(const std::string& line, const std::string& where) {
  std::istringstream words(line);
  std::string id_text;
  words >> id_text;
  uint64_t id = 0;
  try {
    size_t used = 0;
    id = std::stoull(id_text, &used);
    if (used != id_text.size() || id_text.front() == '-') throw std::invalid_argument("id");
  } catch (const std::exception&) {
    return make_error(ErrorCode::kCorrupt, where + ": '" + id_text + "' is not a keyframe id");
  }
  std::string rest;
  std::getline(words, rest);
  SLICT_ASSIGN_OR_RETURN(auto poses, parse_trajectory(rest, TrajectoryFormat::kTum, where));
  if (poses.size() != 1) return make_error(ErrorCode::kCorrupt, where + ": expected one TUM pose after the id");
  return KeyframeStoreEntry{id, poses[0].stamp, poses[0].pose};
}

}  // namespace

std::string keyframe_cloud_path(const std::string& dir, uint64_t id) {
  return (fs::path(dir) / "clouds" / (std::to_string(id) + ".kf")).string();
}

struct KeyframeStoreWriter::Impl {
  std::string dir;
  std::ofstream index;
  std::unordered_set<uint64_t> ids;
};

KeyframeStoreWriter::KeyframeStoreWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KeyframeStoreWriter::KeyframeStoreWriter(KeyframeStoreWriter&&) noexcept = default;
KeyframeStoreWriter& KeyframeStoreWriter::operator=(KeyframeStoreWriter&&) noexcept = default;
KeyframeStoreWriter::~KeyframeStoreWriter() = default;

Result<KeyframeStoreWriter> KeyframeStoreWriter::open(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "clouds", ec);
  if (ec) return make_error(ErrorCode::kIo, dir + ": cannot create the keyframe store: " + ec.message());
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  if (fs::exists(index_path(dir))) {
    SLICT_ASSIGN_OR_RETURN(KeyframeStoreIndex existing, read_keyframe_store_index(dir));
    for (const auto& e : existing.entries) impl->ids.insert(e.id);
    // A cut-short last line goes: completed by the next append it could parse as a wrong pose.
    if (existing.truncated_tail) {
      fs::resize_file(index_path(dir), existing.valid_bytes, ec);
      if (ec) return make_error(ErrorCode::kIo, index_path(dir) + ": cannot drop the cut-short last line: " + ec.message());
    }
  }
  impl->index.open(index_path(dir), std::ios::app);
  if (!impl->index) return make_error(ErrorCode::kIo, index_path(dir) + ": cannot open for appending");
  if (fs::file_size(index_path(dir), ec) == 0) impl->index << "# id t x y z qx qy qz qw (T_world_body, TUM)\n";
  impl->index.flush();
  return KeyframeStoreWriter(std::move(impl));
}

Status KeyframeStoreWriter::append(const Keyframe& kf) {
  if (!kf.cloud_body) return make_error(ErrorCode::kInvalidArgument, "keyframe " + std::to_string(kf.id) + ": no cloud");
  if (impl_->ids.count(kf.id) != 0) {
    return make_error(ErrorCode::kInvalidArgument, impl_->dir + ": keyframe " + std::to_string(kf.id) + " is already stored");
  }
  SLICT_ASSIGN_OR_RETURN(std::string line, format_trajectory({StampedPose{kf.stamp, kf.T_world_body}}, TrajectoryFormat::kTum));
  SLICT_RETURN_IF_ERROR(write_file_atomically(keyframe_cloud_path(impl_->dir, kf.id), encode_cloud(kf.id, kf.stamp, *kf.cloud_body)));
  impl_->index << kf.id << ' ' << line;
  if (line.empty() || line.back() != '\n') impl_->index << '\n';
  impl_->index.flush();
  if (!impl_->index) return make_error(ErrorCode::kIo, index_path(impl_->dir) + ": write failed");
  impl_->ids.insert(kf.id);
  return ok_status();
}

Result<KeyframeStoreIndex> read_keyframe_store_index(const std::string& dir) {
  const std::string path = index_path(dir);
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open the keyframe store index");
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_all(in, path));
  KeyframeStoreIndex index;
  std::unordered_set<uint64_t> seen;
  size_t start = 0;
  for (size_t line_no = 1; start < text.size(); ++line_no) {
    const size_t end = text.find('\n', start);
    const bool complete = end != std::string::npos;
    const std::string line = text.substr(start, complete ? end - start : std::string::npos);
    start = complete ? end + 1 : text.size();
    if (complete) index.valid_bytes = start;
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    auto entry = parse_index_line(line, where);
    if (!entry.ok() || !complete) {
      // Only the last line may be cut short (a crash while appending); anything else is corruption.
      if (start >= text.size()) {
        index.truncated_tail = true;
        break;
      }
      return entry.ok() ? make_error(ErrorCode::kCorrupt, where + ": line without newline") : entry.error();
    }
    if (!seen.insert(entry->id).second) {
      return make_error(ErrorCode::kCorrupt, where + ": keyframe " + std::to_string(entry->id) + " appears twice");
    }
    if (!fs::exists(keyframe_cloud_path(dir, entry->id))) index.missing_clouds.push_back(entry->id);
    index.entries.push_back(*entry);
  }
  return index;
}

Result<PointCloud> read_keyframe_cloud(const std::string& dir, uint64_t id) {
  const std::string path = keyframe_cloud_path(dir, id);
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open");
  SLICT_ASSIGN_OR_RETURN(const std::string bytes, read_all(in, path));
  if (bytes.size() < kHeaderBytes) {
    return make_error(ErrorCode::kTruncated, path + ": " + std::to_string(bytes.size()) + " bytes, the header needs " +
                                                 std::to_string(kHeaderBytes));
  }
  const char* p = bytes.data();
  if (std::memcmp(p, kMagic, 4) != 0) return make_error(ErrorCode::kCorrupt, path + ": not a keyframe cloud (magic)");
  if (get<uint32_t>(p + 4) != kVersion) {
    return make_error(ErrorCode::kUnsupported, path + ": version " + std::to_string(get<uint32_t>(p + 4)));
  }
  if (get<uint64_t>(p + 8) != id) {
    return make_error(ErrorCode::kCorrupt, path + ": holds keyframe " + std::to_string(get<uint64_t>(p + 8)));
  }
  const uint64_t count = get<uint64_t>(p + 24);
  const uint64_t available = (bytes.size() - kHeaderBytes) / kPointBytes;
  if (count > available || bytes.size() != kHeaderBytes + count * kPointBytes) {
    return make_error(count > available ? ErrorCode::kTruncated : ErrorCode::kCorrupt,
                      path + ": header says " + std::to_string(count) + " points (" +
                          std::to_string(kHeaderBytes + count * kPointBytes) + " bytes), the file has " +
                          std::to_string(bytes.size()) + " bytes");
  }
  PointCloud cloud;
  cloud.stamp = Time::from_ns(get<int64_t>(p + 16));
  cloud.frame_id = "body";
  cloud.points.resize(count);
  for (uint64_t i = 0; i < count; ++i) {
    const char* q = p + kHeaderBytes + i * kPointBytes;
    Point& pt = cloud.points[i];
    pt.x = get<float>(q);
    pt.y = get<float>(q + 4);
    pt.z = get<float>(q + 8);
    pt.intensity = get<float>(q + 12);
    pt.dt_ns = get<int32_t>(q + 16);
    pt.ring = get<uint16_t>(q + 20);
    pt.lidar_id = get<uint8_t>(q + 22);
  }
  return cloud;
}

}  // namespace slict::mapping
