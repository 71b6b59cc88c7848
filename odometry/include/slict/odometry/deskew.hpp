#pragma once
// Deskew, motion compensation (METHOD.md step 3, paper Sec. III-C, eq. 6): each point f measured in the
// body frame at its own time t_s gets the pose T_world_body(t_s) interpolated between the two propagated
// poses around t_s, and is moved to the world frame, f_world = R(t_s) f + p(t_s); for keyframes, further to
// the body frame at a reference time, f_ref = T_world_body(t_ref)^-1 f_world. Parallel over points (TBB)
// for large clouds.
#include <cstddef>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/pose_trajectory.hpp"

namespace slict::odometry {

struct DeskewOptions final : Options {
  /// Points up to this far outside the trajectory's time span are extrapolated along its end segment;
  /// farther ones are dropped (and counted).
  Duration max_extrapolation = Duration::milliseconds(10);
  /// Clouds with at least this many points are processed in parallel.
  int parallel_min_points = 8192;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

struct DeskewStatistics {
  size_t input_points = 0;
  size_t output_points = 0;
  size_t extrapolated_points = 0;  // outside the trajectory's span but within max_extrapolation
  size_t dropped_points = 0;       // farther outside
};

struct DeskewedCloud {
  PointCloud cloud;
  DeskewStatistics stats;
};

/// eq. (6) into the world frame. The output keeps the input's stamp, order, dt_ns and attributes
/// (frame_id "world"). Fails on an empty trajectory.
Result<DeskewedCloud> deskew_to_world(const PointCloud& cloud_body, const PoseTrajectory& T_world_body,
                                      const DeskewOptions& options);

/// eq. (6), then into the body frame at t_ref (frame_id "body"): stamp = t_ref and dt_ns = t_s - t_ref, so
/// each point keeps its measurement time. Fails on an empty trajectory or a dt_ns that does not fit int32.
Result<DeskewedCloud> deskew_to_reference(const PointCloud& cloud_body, const PoseTrajectory& T_world_body,
                                          Time t_ref, const DeskewOptions& options);

}  // namespace slict::odometry
