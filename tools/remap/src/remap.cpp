#include "slict/remap/remap.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <vector>

#include "slict/io/keyframe_store.hpp"
#include "slict/io/trajectory_io.hpp"
#include "slict/loop/correction.hpp"
#include "slict/mapping/surfel_map.hpp"
#include "slict/remap/map_correction_sink.hpp"

namespace slict::remap {
namespace {

namespace fs = std::filesystem;

/// New pose per stored keyframe: TUM poses by exact stamp, KITTI poses by order.
Result<std::vector<Pose>> match_poses(const std::vector<io::KeyframeStoreEntry>& entries, const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const io::TrajectoryFormat format, io::detect_trajectory_format(path));
  SLICT_ASSIGN_OR_RETURN(const std::vector<StampedPose> poses, io::read_trajectory(path, format));
  std::vector<Pose> out;
  if (format == io::TrajectoryFormat::kKitti) {
    if (poses.size() != entries.size()) {
      return make_error(ErrorCode::kInvalidArgument, path + ": " + std::to_string(poses.size()) + " KITTI poses for " +
                                                         std::to_string(entries.size()) + " keyframes");
    }
    for (const StampedPose& p : poses) out.push_back(p.pose);
    return out;
  }
  std::map<int64_t, Pose> by_stamp;
  for (const StampedPose& p : poses) by_stamp[p.stamp.ns()] = p.pose;
  for (const io::KeyframeStoreEntry& e : entries) {
    const auto it = by_stamp.find(e.stamp.ns());
    if (it == by_stamp.end()) {
      return make_error(ErrorCode::kNotFound, path + ": no pose at the stamp " + e.stamp.to_string() + " of keyframe " +
                                                  std::to_string(e.id));
    }
    out.push_back(it->second);
  }
  return out;
}

template <class T>
void put(std::ofstream& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.write(bytes, sizeof(T));
}

Status write_points_ply(const std::string& path, const mapping::SurfelMap& map, size_t& count) {
  count = 0;
  for (uint64_t id : map.keyframe_ids()) count += map.find_keyframe(id)->cloud_body->size();
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << count
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n";
  for (uint64_t id : map.keyframe_ids()) {
    const Keyframe* kf = map.find_keyframe(id);
    for (const Point& p : kf->cloud_body->points) {
      const Eigen::Vector3d w = kf->T_world_body * p.xyz_d();
      put(out, static_cast<float>(w.x()));
      put(out, static_cast<float>(w.y()));
      put(out, static_cast<float>(w.z()));
      put(out, p.intensity);
    }
  }
  if (!out) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

Status write_surfels_ply(const std::string& path, const mapping::SurfelMap& map, size_t& count) {
  const mapping::AssociationOptions& assoc = map.options().association;
  std::vector<Surfel> planar;
  map.for_each_node([&](const mapping::NodeView& node) {
    const Surfel s = node.surfel();
    if (s.count >= static_cast<uint32_t>(assoc.min_points) && s.planarity > assoc.planarity_threshold(s.depth)) {
      planar.push_back(s);
    }
  });
  count = planar.size();
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << count
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
         "property float nz\nproperty float planarity\nproperty int depth\nproperty int count\nend_header\n";
  for (const Surfel& s : planar) {
    for (int i = 0; i < 3; ++i) put(out, static_cast<float>(s.mean[i]));
    for (int i = 0; i < 3; ++i) put(out, static_cast<float>(s.normal[i]));
    put(out, static_cast<float>(s.planarity));
    put(out, static_cast<int32_t>(s.depth));
    put(out, static_cast<int32_t>(s.count));
  }
  if (!out) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

bool differs(const Pose& a, const Pose& b) { return (a.p - b.p).norm() > 1e-9 || a.q.angularDistance(b.q) > 1e-9; }

}  // namespace

Result<RemapSummary> remap(const RemapRequest& request) {
  SLICT_ASSIGN_OR_RETURN(const io::KeyframeStoreIndex index, io::read_keyframe_store_index(request.keyframes));
  if (!index.missing_clouds.empty()) {
    return make_error(ErrorCode::kNotFound, request.keyframes + ": keyframe " + std::to_string(index.missing_clouds[0]) +
                                                " has no cloud file (" + std::to_string(index.missing_clouds.size()) +
                                                " missing)");
  }
  SLICT_ASSIGN_OR_RETURN(const std::vector<Pose> poses, match_poses(index.entries, request.poses));
  SLICT_ASSIGN_OR_RETURN(mapping::SurfelMap map, mapping::SurfelMap::create(request.map));
  RemapSummary summary;
  loop::Corrections corrections;
  std::vector<StampedPose> used;
  for (size_t i = 0; i < index.entries.size(); ++i) {
    const io::KeyframeStoreEntry& e = index.entries[i];
    SLICT_ASSIGN_OR_RETURN(PointCloud cloud, io::read_keyframe_cloud(request.keyframes, e.id));
    Keyframe kf{e.id, e.stamp, e.T_world_body, std::make_shared<const PointCloud>(std::move(cloud))};
    const Status inserted = map.insert_keyframe(kf);
    if (!inserted.ok()) return inserted.error().wrap("keyframe " + std::to_string(e.id));
    if (differs(e.T_world_body, poses[i])) corrections.keyframes.push_back({e.id, e.T_world_body, poses[i]});
    used.push_back({e.stamp, poses[i]});
  }
  MapCorrectionSink sink(map);
  SLICT_RETURN_IF_ERROR(sink.apply(corrections));
  std::error_code ec;
  fs::create_directories(request.out, ec);
  if (ec) return make_error(ErrorCode::kIo, request.out + ": cannot create: " + ec.message());
  const fs::path out(request.out);
  SLICT_RETURN_IF_ERROR(io::write_trajectory((out / "poses.tum").string(), used, io::TrajectoryFormat::kTum));
  SLICT_RETURN_IF_ERROR(write_points_ply((out / "points.ply").string(), map, summary.points));
  SLICT_RETURN_IF_ERROR(write_surfels_ply((out / "surfels.ply").string(), map, summary.surfels));
  summary.keyframes = index.entries.size();
  summary.moved = corrections.keyframes.size();
  return summary;
}

}  // namespace slict::remap
