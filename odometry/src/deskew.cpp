// Deskew (deskew.hpp, paper eq. 6): per-point pose interpolation between propagated poses.
#include "slict/odometry/deskew.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace slict::odometry {
namespace {

enum : uint8_t { kDropped = 0, kInside = 1, kExtrapolated = 2 };

constexpr size_t kGrain = 2048;

// Moves point i of `in` to the world frame (eq. 6), then by T_out_world when given.
uint8_t deskew_point(const PointCloud& in, size_t i, const PoseTrajectory& T_world_body,
                     const std::optional<Pose>& T_out_world, Duration max_extrapolation, Point& out) {
  const Time t = in.point_time(i);
  if (t < T_world_body.start() - max_extrapolation || t > T_world_body.end() + max_extrapolation) return kDropped;
  const Pose T_world_body_t = T_world_body.pose_at(t);
  const Pose T = T_out_world ? *T_out_world * T_world_body_t : T_world_body_t;
  const Eigen::Vector3d f = T * in.points[i].xyz_d();
  out = in.points[i];
  out.x = static_cast<float>(f.x());
  out.y = static_cast<float>(f.y());
  out.z = static_cast<float>(f.z());
  return T_world_body.covers(t) ? kInside : kExtrapolated;
}

DeskewedCloud deskew(const PointCloud& in, const PoseTrajectory& T_world_body, const std::optional<Pose>& T_out_world,
                     const DeskewOptions& options) {
  DeskewedCloud result;
  result.cloud.stamp = in.stamp;
  result.cloud.frame_id = in.frame_id;
  result.cloud.points.resize(in.size());
  std::vector<uint8_t> codes(in.size());
  const auto run = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      codes[i] = deskew_point(in, i, T_world_body, T_out_world, options.max_extrapolation, result.cloud.points[i]);
    }
  };
  if (in.size() >= static_cast<size_t>(options.parallel_min_points)) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, in.size(), kGrain),
                      [&](const tbb::blocked_range<size_t>& r) { run(r.begin(), r.end()); });
  } else {
    run(0, in.size());
  }
  DeskewStatistics& st = result.stats;
  st.input_points = in.size();
  size_t kept = 0;
  for (size_t i = 0; i < codes.size(); ++i) {
    if (codes[i] == kDropped) continue;
    if (codes[i] == kExtrapolated) ++st.extrapolated_points;
    if (kept != i) result.cloud.points[kept] = result.cloud.points[i];
    ++kept;
  }
  result.cloud.points.resize(kept);
  st.output_points = kept;
  st.dropped_points = in.size() - kept;
  return result;
}

Status check_trajectory(const PoseTrajectory& T_world_body) {
  if (T_world_body.empty()) return make_error(ErrorCode::kInvalidArgument, "deskew: the pose trajectory is empty");
  return ok_status();
}

}  // namespace

void DeskewOptions::describe(FieldVisitor& v) {
  v.field("max_extrapolation", max_extrapolation, Range::closed(0.0, 1.0),
          "seconds a point may lie outside the propagated poses' span and still be deskewed by extrapolation");
  v.field("parallel_min_points", parallel_min_points, Range::closed(1, 1e9),
          "clouds with at least this many points are deskewed in parallel");
}

Status DeskewOptions::validate() const {
  if (max_extrapolation.ns() < 0) return make_error(ErrorCode::kInvalidArgument, "max_extrapolation: must not be negative");
  if (parallel_min_points < 1) return make_error(ErrorCode::kInvalidArgument, "parallel_min_points: must be at least 1");
  return ok_status();
}

Result<DeskewedCloud> deskew_to_world(const PointCloud& cloud_body, const PoseTrajectory& T_world_body,
                                      const DeskewOptions& options) {
  SLICT_RETURN_IF_ERROR(check_trajectory(T_world_body));
  DeskewedCloud out = deskew(cloud_body, T_world_body, std::nullopt, options);
  out.cloud.frame_id = "world";
  return out;
}

Result<DeskewedCloud> deskew_to_reference(const PointCloud& cloud_body, const PoseTrajectory& T_world_body, Time t_ref,
                                          const DeskewOptions& options) {
  SLICT_RETURN_IF_ERROR(check_trajectory(T_world_body));
  const int64_t shift_ns = (cloud_body.stamp - t_ref).ns();
  for (size_t i = 0; i < cloud_body.size(); ++i) {
    const int64_t dt_ns = shift_ns + cloud_body.points[i].dt_ns;
    if (dt_ns < std::numeric_limits<int32_t>::min() || dt_ns > std::numeric_limits<int32_t>::max()) {
      return make_error(ErrorCode::kInvalidArgument, "deskew: point " + std::to_string(i) + " at " +
                                                         cloud_body.point_time(i).to_string() +
                                                         " is more than 2.1 s from the reference time " +
                                                         t_ref.to_string());
    }
  }
  DeskewedCloud out = deskew(cloud_body, T_world_body, T_world_body.pose_at(t_ref).inverse(), options);
  out.cloud.stamp = t_ref;
  out.cloud.frame_id = "body";
  for (Point& p : out.cloud.points) p.dt_ns = static_cast<int32_t>(shift_ns + p.dt_ns);
  return out;
}

}  // namespace slict::odometry
