// Relocalisation (relocalizer.hpp): descriptors rank the map keyframes, ICP from the best ones, then the
// acceptance, uniqueness and consistency checks.
#include "slict/loop/relocalizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "slict/interfaces/lie.hpp"
#include "slict/loop/acceptance.hpp"
#include "slict/loop/loop_closer.hpp"

namespace slict::loop {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

bool finite(const Pose& T) { return T.p.allFinite() && T.q.coeffs().allFinite() && T.q.norm() > 0; }

std::string name_of(const RelocalizationHypothesis& h) {
  return "keyframe " + std::to_string(h.keyframe_id) + " of robot " + std::to_string(h.robot_id);
}

bool distinct(const Pose& a, const Pose& b, const RelocalizationOptions& o) {
  const Pose d = a.inverse() * b;
  return d.p.norm() > o.distinct_translation || lie::log_quat(d.q).norm() * kRadToDeg > o.distinct_rotation_deg;
}

/// information^-1, or nothing when the information is not positive definite.
std::optional<Matrix6d> covariance_of(const Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (information + information.transpose()));
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0)) return std::nullopt;
  return eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

Relocalizer::Relocalizer(const RelocalizationOptions& options)
    : options_(options), points_(options.keyframe_voxel_size) {}

Result<Relocalizer> Relocalizer::create(const RelocalizationOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  return Relocalizer(options);
}

PlaceDescriptorParams Relocalizer::descriptor_params() const {
  return {options_.descriptor_rings, options_.descriptor_sectors, options_.descriptor_max_radius,
          options_.descriptor_height_offset};
}

PlaceDescriptor Relocalizer::describe_level(const Points& points_body, const Eigen::Quaterniond& q_world_body) const {
  return make_place_descriptor(transform_points(points_body, Pose(tilt_of(q_world_body), Eigen::Vector3d::Zero())),
                               descriptor_params());
}

Status Relocalizer::add_map_keyframe(const Keyframe& keyframe) {
  const std::string what = "relocalizer: map keyframe " + std::to_string(keyframe.id) + " of robot " +
                           std::to_string(keyframe.robot_id);
  if (index_of_[keyframe.robot_id].count(keyframe.id) != 0) {
    return make_error(ErrorCode::kInvalidArgument, what + " is already in the map");
  }
  if (!finite(keyframe.T_world_body)) return make_error(ErrorCode::kInvalidArgument, what + " has a non-finite pose");
  if (!keyframe.cloud_body) return make_error(ErrorCode::kInvalidArgument, what + " has no cloud");
  MapKeyframe kf;
  kf.robot_id = keyframe.robot_id;
  kf.id = keyframe.id;
  Points points_body = voxel_downsample(to_points(*keyframe.cloud_body), options_.keyframe_voxel_size);
  if (points_body.empty()) return make_error(ErrorCode::kInvalidArgument, what + " has no finite point");
  kf.descriptor = describe_level(points_body, keyframe.T_world_body.q);
  const size_t index = keyframes_.size();
  SLICT_RETURN_IF_ERROR(database_.add(index, keyframe.stamp, keyframe.T_world_body));
  index_of_[keyframe.robot_id][keyframe.id] = index;
  keyframes_.push_back(std::move(kf));
  points_.add(fleet_key(keyframe.robot_id, keyframe.id), std::move(points_body));
  return ok_status();
}

Status Relocalizer::set_map_keyframe_pose(uint32_t robot_id, uint64_t keyframe_id, const Pose& T_map_body) {
  return set_map_keyframe_poses(robot_id, {{keyframe_id, T_map_body}});
}

Status Relocalizer::set_map_keyframe_poses(uint32_t robot_id, const std::vector<std::pair<uint64_t, Pose>>& poses) {
  std::vector<std::pair<uint64_t, Pose>> by_index;
  by_index.reserve(poses.size());
  const auto robot = index_of_.find(robot_id);
  for (const auto& [id, pose] : poses) {
    const std::string what = "relocalizer: map keyframe " + std::to_string(id) + " of robot " + std::to_string(robot_id);
    if (robot == index_of_.end() || robot->second.count(id) == 0) {
      return make_error(ErrorCode::kNotFound, what + " is not in the map");
    }
    if (!finite(pose)) return make_error(ErrorCode::kInvalidArgument, what + ": the new pose is not finite");
    by_index.emplace_back(robot->second.at(id), pose);
  }
  // The points in batches (dropped ones are made again; a batch is what may be in memory at once), then the
  // poses: an error leaves the map as it was.
  constexpr size_t kBatch = 64;
  std::vector<PlaceDescriptor> descriptors;
  descriptors.reserve(by_index.size());
  for (size_t b = 0; b < by_index.size(); b += kBatch) {
    std::vector<size_t> indices;
    for (size_t k = b; k < std::min(by_index.size(), b + kBatch); ++k) indices.push_back(by_index[k].first);
    SLICT_ASSIGN_OR_RETURN(const auto points, points_.get(indices));
    for (size_t k = 0; k < indices.size(); ++k) descriptors.push_back(describe_level(*points[k], by_index[b + k].second.q));
  }
  SLICT_RETURN_IF_ERROR(database_.update_poses(by_index));
  for (size_t k = 0; k < by_index.size(); ++k) keyframes_[by_index[k].first].descriptor = std::move(descriptors[k]);
  return ok_status();
}

std::vector<Relocalizer::Candidate> Relocalizer::rank_candidates(const PlaceDescriptor& query) const {
  // The ring key first (cheap, yaw-free), ties by index; then every yaw shift of the full descriptor.
  std::vector<std::pair<double, size_t>> by_ring(keyframes_.size());
  for (size_t i = 0; i < keyframes_.size(); ++i) by_ring[i] = {ring_key_distance(query, keyframes_[i].descriptor), i};
  const size_t keep = std::min(by_ring.size(), static_cast<size_t>(options_.ring_key_candidates));
  std::partial_sort(by_ring.begin(), by_ring.begin() + static_cast<std::ptrdiff_t>(keep), by_ring.end());
  const auto separation = static_cast<int>(
      std::ceil(options_.yaw_seed_separation_deg / (360.0 / options_.descriptor_sectors) - 1e-9));
  std::vector<Candidate> ranked;
  for (size_t r = 0; r < keep; ++r) {
    const size_t i = by_ring[r].second;
    Candidate c{i, best_alignments(query, keyframes_[i].descriptor, options_.yaw_seeds, separation)};
    if (!c.alignments.empty()) ranked.push_back(std::move(c));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Candidate& a, const Candidate& b) {
    return a.alignments.front().distance < b.alignments.front().distance ||
           (a.alignments.front().distance == b.alignments.front().distance && a.index < b.index);
  });
  return ranked;
}

Result<Points> Relocalizer::build_submap(size_t index) const {
  const Eigen::Vector3d& center = pose_of(index).p;
  std::vector<size_t> used;
  for (size_t i : database_.k_nearest(center, static_cast<size_t>(options_.submap_keyframes))) {
    if ((pose_of(i).p - center).norm() <= options_.submap_radius) used.push_back(i);
  }
  SLICT_ASSIGN_OR_RETURN(const auto points, points_.get(used));
  Points merged;
  for (size_t k = 0; k < used.size(); ++k) {
    const Points world = transform_points(*points[k], pose_of(used[k]));
    merged.insert(merged.end(), world.begin(), world.end());
  }
  return voxel_downsample(merged, options_.submap_voxel_size);
}

Result<RelocalizationResult> Relocalizer::relocalize(const Keyframe& query) const {
  const std::string what = "relocalizer: query keyframe " + std::to_string(query.id);
  if (!finite(query.T_world_body)) return make_error(ErrorCode::kInvalidArgument, what + " has a non-finite pose");
  if (!query.cloud_body) return make_error(ErrorCode::kInvalidArgument, what + " has no cloud");
  const Points points = voxel_downsample(to_points(*query.cloud_body), options_.keyframe_voxel_size);
  if (points.empty()) return make_error(ErrorCode::kInvalidArgument, what + " has no finite point");

  RelocalizationResult result;
  if (keyframes_.empty()) {
    result.reason = "the map has no keyframes";
    return result;
  }
  const Eigen::Quaterniond tilt = tilt_of(query.T_world_body.q);
  const AcceptanceOptions acceptance = options_.acceptance();
  const std::vector<Candidate> ranked = rank_candidates(describe_level(points, query.T_world_body.q));
  size_t tried = 0;
  for (const Candidate& c : ranked) {
    if (tried++ == static_cast<size_t>(options_.max_candidates)) break;
    if (c.alignments.front().distance > options_.max_descriptor_distance) break;
    SLICT_ASSIGN_OR_RETURN(Points submap, build_submap(c.index));
    auto target = IcpTarget::build(std::move(submap), options_.icp);
    for (const DescriptorMatch& m : c.alignments) {
      if (m.distance > options_.max_descriptor_distance) continue;
      RelocalizationHypothesis h;
      h.robot_id = keyframes_[c.index].robot_id;
      h.keyframe_id = keyframes_[c.index].id;
      h.descriptor_distance = m.distance;
      h.seed_yaw = m.yaw;
      const double yaw = yaw_of(pose_of(c.index).q) + m.yaw;
      h.T_map_body_seed = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * tilt,
                               pose_of(c.index).p);
      if (!target.ok()) {
        h.rejection = "submap: " + target.error().message;
      } else {
        auto icp = register_point_to_plane(points, *target, h.T_map_body_seed, options_.icp);
        if (!icp.ok()) return icp.error();
        h.icp = *icp;
        h.rejection = acceptance_failure(h.icp, h.T_map_body_seed, 0.0, acceptance);
      }
      result.hypotheses.push_back(std::move(h));
    }
  }
  result.candidates = result.hypotheses.size();
  if (result.hypotheses.empty()) {
    result.reason = "no map keyframe's descriptor is within max_descriptor_distance " +
                    num(options_.max_descriptor_distance) + " of the query's (the best is " +
                    num(ranked.empty() ? 1.0 : ranked.front().alignments.front().distance) + ")";
    return result;
  }
  decide(query.T_world_body.q, result);
  return result;
}

void Relocalizer::decide(const Eigen::Quaterniond& query_q, RelocalizationResult& result) const {
  const std::vector<RelocalizationHypothesis>& hs = result.hypotheses;
  // The best accepted hypothesis: highest inlier ratio, then lowest rmse, then the order tried.
  std::optional<size_t> best;
  for (size_t k = 0; k < hs.size(); ++k) {
    if (!hs[k].rejection.empty()) continue;
    if (!best || hs[k].icp.inlier_ratio > hs[*best].icp.inlier_ratio ||
        (hs[k].icp.inlier_ratio == hs[*best].icp.inlier_ratio && hs[k].icp.fitness < hs[*best].icp.fitness)) {
      best = k;
    }
  }
  if (!best) {
    result.reason = "no registration passed the acceptance checks (" + std::to_string(hs.size()) +
                    " tried; the first, " + name_of(hs.front()) + ": " + hs.front().rejection + ")";
    return;
  }
  const RelocalizationHypothesis& b = hs[*best];
  result.matched = std::make_pair(b.robot_id, b.keyframe_id);
  result.T_map_body = b.icp.T_target_source;
  result.inlier_ratio = b.icp.inlier_ratio;
  result.rmse = b.icp.fitness;
  // Uniqueness: the best distinct hypothesis; consistency: the candidate keyframes that reach the best.
  std::vector<std::pair<uint32_t, uint64_t>> supporters;
  const RelocalizationHypothesis* second = nullptr;
  for (const RelocalizationHypothesis& h : hs) {
    if (!h.rejection.empty()) continue;
    if (distinct(h.icp.T_target_source, b.icp.T_target_source, options_)) {
      if (!second || h.icp.inlier_ratio > second->icp.inlier_ratio) second = &h;
    } else if (std::find(supporters.begin(), supporters.end(), std::make_pair(h.robot_id, h.keyframe_id)) ==
               supporters.end()) {
      supporters.emplace_back(h.robot_id, h.keyframe_id);
    }
  }
  result.support = supporters.size();
  result.second_inlier_ratio = second ? second->icp.inlier_ratio : 0.0;
  const std::string best_words = "the best hypothesis (" + name_of(b) + ", inlier ratio " + num(b.icp.inlier_ratio) + ")";
  if (second && b.icp.inlier_ratio - second->icp.inlier_ratio < options_.uniqueness_margin) {
    const Pose d = b.icp.T_target_source.inverse() * second->icp.T_target_source;
    result.reason = "ambiguous: " + best_words + " does not beat a distinct one " + num(d.p.norm()) + " m and " +
                    num(lie::log_quat(d.q).norm() * kRadToDeg) + " deg away (inlier ratio " +
                    num(second->icp.inlier_ratio) + ") by uniqueness_margin " + num(options_.uniqueness_margin);
    return;
  }
  if (result.support < static_cast<size_t>(options_.min_support)) {
    result.reason = "unconfirmed: " + std::to_string(result.support) + " candidate keyframe(s) reach " + best_words +
                    ", min_support is " + std::to_string(options_.min_support);
    return;
  }
  // Gravity: the query's down direction, which the IMU gives, against the one ICP found (ICP is free in roll
  // and pitch; its seed has the query's).
  const Eigen::Vector3d down_query = query_q.conjugate() * -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d down_found = result.T_map_body.q.conjugate() * -Eigen::Vector3d::UnitZ();
  const double tilt_change = std::acos(std::clamp(down_query.dot(down_found), -1.0, 1.0)) * kRadToDeg;
  if (tilt_change > options_.max_tilt_change_deg) {
    result.reason = "inconsistent with gravity: " + best_words + " tilts " + num(tilt_change) +
                    " deg from the query's roll and pitch, beyond max_tilt_change_deg " +
                    num(options_.max_tilt_change_deg);
    return;
  }
  const std::vector<size_t> nearest = database_.k_nearest(result.T_map_body.p, 1);
  const double keyframe_distance = (pose_of(nearest.front()).p - result.T_map_body.p).norm();
  if (keyframe_distance > options_.max_keyframe_distance) {
    result.reason = best_words + " lies " + num(keyframe_distance) + " m from the nearest map keyframe, beyond " +
                    "max_keyframe_distance " + num(options_.max_keyframe_distance) + " m";
    return;
  }
  const std::optional<Matrix6d> covariance = covariance_of(b.icp.information);
  if (!covariance) {
    result.reason = best_words + " has a singular information matrix";
    return;
  }
  result.covariance = *covariance;
  result.success = true;
  result.reason = "matched " + name_of(b) + ": inlier ratio " + num(b.icp.inlier_ratio) + ", rmse " +
                  num(b.icp.fitness) + " m, " + std::to_string(result.support) + " candidate keyframes agree";
}

}  // namespace slict::loop
