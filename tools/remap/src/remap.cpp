#include "slict/remap/remap.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::remap {
namespace {

namespace fs = std::filesystem;

/// New pose per stored keyframe: TUM poses by exact stamp, KITTI poses by order.
Result<std::vector<Pose>> match_poses(const std::vector<mapping::StoredKeyframe>& entries, const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const TrajectoryFormat format, detect_trajectory_format(path));
  SLICT_ASSIGN_OR_RETURN(const std::vector<StampedPose> poses, read_trajectory(path, format));
  std::vector<Pose> out;
  if (format == TrajectoryFormat::kKitti) {
    if (poses.size() != entries.size()) {
      return make_error(ErrorCode::kInvalidArgument, path + ": " + std::to_string(poses.size()) + " KITTI poses for " +
                                                         std::to_string(entries.size()) + " keyframes");
    }
    for (const StampedPose& p : poses) out.push_back(p.pose);
    return out;
  }
  std::map<int64_t, Pose> by_stamp;
  for (const StampedPose& p : poses) by_stamp[p.stamp.ns()] = p.pose;
  for (const mapping::StoredKeyframe& e : entries) {
    const auto it = by_stamp.find(e.keyframe.stamp.ns());
    if (it == by_stamp.end()) {
      return make_error(ErrorCode::kNotFound, path + ": no pose at the stamp " + e.keyframe.stamp.to_string() + " of keyframe " +
                                                  std::to_string(e.keyframe.id));
    }
    out.push_back(it->second);
  }
  return out;
}

/// Nodes with at least min_points points (those write_surfels exports with these options).
size_t count_surfels(const mapping::SurfelMap& map, int min_points) {
  size_t n = 0;
  map.for_each_node([&](const mapping::NodeView& node) {
    if (node.moments.n >= static_cast<double>(min_points)) ++n;
  });
  return n;
}

Status write_exports(const mapping::SurfelMap& map, const RemapRequest& request, RemapSummary& summary) {
  const fs::path out(request.out);
  SLICT_RETURN_IF_ERROR(mapping::write_map_points(map, (out / "points.ply").string()));
  mapping::SurfelExportOptions surfel_options;
  surfel_options.min_points = map.options().association.min_points;
  SLICT_RETURN_IF_ERROR(mapping::write_surfels(map, (out / "surfels.ply").string(), surfel_options));
  SLICT_RETURN_IF_ERROR(mapping::write_vdb(map, (out / "map.vdb").string(), request.vdb_depth));
  SLICT_RETURN_IF_ERROR(mapping::save_map(map, (out / "map.slictmap").string()));
  summary.points = map.stats().points;
  summary.surfels = count_surfels(map, surfel_options.min_points);
  return ok_status();
}

bool differs(const Pose& a, const Pose& b) { return (a.p - b.p).norm() > 1e-9 || a.q.angularDistance(b.q) > 1e-9; }

}  // namespace

Result<RemapSummary> remap(const RemapRequest& request) {
  SLICT_ASSIGN_OR_RETURN(const mapping::StoreContents store, mapping::read_keyframe_store(request.keyframes));
  if (!store.problems.empty()) {
    return make_error(ErrorCode::kCorrupt, request.keyframes + ": " + store.problems.front() + " (" +
                                               std::to_string(store.problems.size()) + " problems)");
  }
  const std::vector<mapping::StoredKeyframe>& entries = store.keyframes;
  SLICT_ASSIGN_OR_RETURN(const std::vector<Pose> poses, match_poses(entries, request.poses));
  SLICT_ASSIGN_OR_RETURN(mapping::SurfelMap map, mapping::SurfelMap::create(request.map));
  RemapSummary summary;
  std::vector<KeyframePose> moves;  // keyframes whose new pose differs from the stored one
  std::vector<StampedPose> used;
  for (size_t i = 0; i < entries.size(); ++i) {
    const mapping::StoredKeyframe& e = entries[i];
    // One map id per (robot, keyframe), as the map server's.
    const uint64_t id = (uint64_t{e.keyframe.robot_id} << 40) | e.keyframe.id;
    Keyframe kf{id, e.keyframe.stamp, e.T_world_body, e.keyframe.cloud_body};
    const Status inserted = map.insert_keyframe(kf);
    if (!inserted.ok()) return inserted.error().wrap("keyframe " + std::to_string(e.keyframe.id));
    if (differs(e.T_world_body, poses[i])) moves.push_back({id, poses[i]});
    used.push_back({e.keyframe.stamp, poses[i]});
  }
  // Subtract at the stored pose, add at the new one (SurfelMap::move_keyframe, eq. 4-5), as a loop correction would.
  for (const KeyframePose& m : moves) {
    const Status s = map.move_keyframe(m.id, m.T_world_body);
    if (!s.ok()) return s.error().wrap("moving keyframe " + std::to_string(m.id));
  }
  std::error_code ec;
  fs::create_directories(request.out, ec);
  if (ec) return make_error(ErrorCode::kIo, request.out + ": cannot create: " + ec.message());
  const fs::path out(request.out);
  SLICT_RETURN_IF_ERROR(write_trajectory((out / "poses.tum").string(), used, TrajectoryFormat::kTum));
  SLICT_RETURN_IF_ERROR(write_exports(map, request, summary));
  summary.keyframes = entries.size();
  summary.moved = moves.size();
  return summary;
}

}  // namespace slict::remap
