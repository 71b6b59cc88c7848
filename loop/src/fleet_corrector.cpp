#include "slict/loop/fleet_corrector.hpp"

#include <string>
#include <utility>

#include <Eigen/Cholesky>

#include "slict/loop/loop_corrector.hpp"

namespace slict::loop {
namespace {

bool finite(const Pose& p) { return p.p.allFinite() && p.q.coeffs().allFinite(); }

/// The information of a relocalised pose: the inverse of its covariance (an LDLT, which also takes a
/// semi-definite one), clamped as a loop edge's (PoseGraph::loop_information).
Result<Matrix6d> relocalization_information(const Matrix6d& covariance, const PoseGraphOptions& options) {
  if (!covariance.allFinite()) return make_error(ErrorCode::kInvalidArgument, "non-finite relocalisation covariance");
  const Eigen::LDLT<Matrix6d> ldlt(0.5 * (covariance + covariance.transpose()));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) {
    return make_error(ErrorCode::kInvalidArgument, "relocalisation covariance is not positive definite");
  }
  const Matrix6d information = ldlt.solve(Matrix6d::Identity());
  return PoseGraph::loop_information(information, options);
}

}  // namespace

Result<FleetCorrector> FleetCorrector::create(const LoopOptions& options, uint32_t anchor_robot) {
  SLICT_ASSIGN_OR_RETURN(LoopCloser closer, LoopCloser::create(options));
  SLICT_ASSIGN_OR_RETURN(Relocalizer relocalizer, Relocalizer::create(options.relocalization));
  return FleetCorrector(std::move(closer), std::move(relocalizer), anchor_robot);
}

std::vector<FleetRobotStatus> FleetCorrector::robots() const {
  std::vector<FleetRobotStatus> out;
  for (const auto& [id, r] : robots_) out.push_back(r.status);
  return out;
}

Result<FleetUpdate> FleetCorrector::add_keyframe(const Keyframe& keyframe) {
  const std::string what = "loop closure: keyframe " + std::to_string(keyframe.id) + " of robot " +
                           std::to_string(keyframe.robot_id);
  if (keyframe.cloud_body == nullptr) return make_error(ErrorCode::kInvalidArgument, what + " has no cloud");
  if (!finite(keyframe.T_world_body)) return make_error(ErrorCode::kInvalidArgument, what + " has a non-finite pose");
  const Status frame_ok = validate(keyframe.frame);
  if (!frame_ok.ok()) return frame_ok.error().wrap(what);
  if (keyframe.id >= (uint64_t{1} << kFleetKeyIdBits)) {
    return make_error(ErrorCode::kInvalidArgument, what + ": ids of 2^40 or more do not fit");
  }
  auto [it, inserted] = robots_.try_emplace(keyframe.robot_id);
  Robot& robot = it->second;
  if (inserted) {
    robot.status.robot = keyframe.robot_id;
    if (keyframe.robot_id == anchor_) {
      robot.status.state = RobotState::kLocalised;
      robot.status.reason = "the anchor: its frame is the map frame";
    }
  }
  for (const Keyframe& h : robot.held) {
    if (h.id == keyframe.id) return make_error(ErrorCode::kInvalidArgument, what + " was given before");
  }
  if (keyframe.frame.epoch >= robot.newest.epoch) robot.newest = keyframe.frame;
  FleetUpdate update;
  if (robot.status.state == RobotState::kWaiting) {
    robot.held.push_back(keyframe);
    robot.status.held = robot.held.size();
    SLICT_RETURN_IF_ERROR(relocalize(robot, update));
    return update;
  }
  SLICT_ASSIGN_OR_RETURN(update.result, enter(keyframe, true));
  robot.status.keyframes = closer_.poses(keyframe.robot_id).size();
  if (update.result.accepted) {
    relocalizer_stale_ = true;
    for (auto& [id, r] : robots_) {
      if (!closer_.has_robot(id)) continue;
      r.status.T_map_first = closer_.T_world_odom(id);
      update.corrections.push_back(correction_for(id));
    }
    for (const CandidateCheck& check : update.result.checks) {
      if (!check.in_graph) continue;
      edges_.push_back({fleet_key_robot(check.candidate.id), keyframe.robot_id, fleet_key_id(check.candidate.id),
                              keyframe.id, check.T_candidate_query, false});
    }
  }
  return update;
}

Result<LoopResult> FleetCorrector::enter(const Keyframe& keyframe, bool search) {
  // Always composed (T_first_0 is the identity), as LoopCorrector does.
  const Pose T_first_body = keyframe.frame.T_first_epoch * keyframe.T_world_body;
  const Points points = to_points(*keyframe.cloud_body);
  LoopResult result;
  if (search) {
    SLICT_ASSIGN_OR_RETURN(result, closer_.add_keyframe(keyframe.id, keyframe.stamp, T_first_body, points,
                                                        keyframe.robot_id));
  } else {
    SLICT_RETURN_IF_ERROR(closer_.insert_keyframe(keyframe.id, keyframe.stamp, T_first_body, points, keyframe.robot_id));
    result.keyframe_id = fleet_key(keyframe.robot_id, keyframe.id);
    result.reason = "held until the robot was relocalised";
  }
  // The relocaliser's map: the keyframe at its pose in the graph now.
  Keyframe in_map = keyframe;
  in_map.T_world_body = closer_.T_world_odom(keyframe.robot_id) * T_first_body;
  SLICT_RETURN_IF_ERROR(relocalizer_.add_map_keyframe(in_map));
  return result;
}

Status FleetCorrector::sync_relocalizer() {
  if (!relocalizer_stale_) return ok_status();
  for (uint32_t robot : closer_.robots()) {
    SLICT_RETURN_IF_ERROR(relocalizer_.set_map_keyframe_poses(robot, closer_.poses(robot)));
  }
  relocalizer_stale_ = false;
  return ok_status();
}

Status FleetCorrector::relocalize(Robot& robot, FleetUpdate& update) {
  FleetRobotStatus& status = robot.status;
  if (relocalizer_.size() == 0) {
    status.reason = "no map keyframe yet (waiting for the anchor robot " + std::to_string(anchor_) + ")";
    return ok_status();
  }
  const Keyframe& query = robot.held.back();
  Keyframe levelled = query;
  levelled.T_world_body = query.frame.T_first_epoch * query.T_world_body;
  // Keyframes a few metres apart see the same place: a search that failed fails again until the robot moved.
  const double spacing = closer_.options().relocalization.retry_distance;
  if (robot.last_tried && (levelled.T_world_body.p - *robot.last_tried).norm() < spacing) return ok_status();
  robot.last_tried = levelled.T_world_body.p;
  SLICT_RETURN_IF_ERROR(sync_relocalizer());
  SLICT_ASSIGN_OR_RETURN(RelocalizationResult found, relocalizer_.relocalize(levelled));
  ++status.attempts;
  status.reason = found.reason;
  const bool usable = found.success && found.matched && closer_.has_robot(found.matched->first);
  if (!usable) {
    if (found.success) status.reason = "matched no keyframe of the graph: " + found.reason;
    update.relocalization = std::move(found);
    return ok_status();
  }
  SLICT_ASSIGN_OR_RETURN(const Matrix6d information, relocalization_information(found.covariance, closer_.options().pose_graph));
  const uint64_t matched_key = fleet_key(found.matched->first, found.matched->second);
  const auto matched_index = closer_.database().index_of(matched_key);
  if (!matched_index) return make_error(ErrorCode::kFailed, "relocalisation matched an unknown keyframe");
  const Pose T_map_first = found.T_map_body * levelled.T_world_body.inverse();
  SLICT_RETURN_IF_ERROR(closer_.join(status.robot, T_map_first));
  for (const Keyframe& k : robot.held) {
    auto entered = enter(k, false);
    if (!entered.ok()) return entered.error();
  }
  const Pose T_matched_query = closer_.database().at(*matched_index).T_world_body.inverse() * found.T_map_body;
  SLICT_RETURN_IF_ERROR(closer_.add_relocalization_edge(matched_key, fleet_key(status.robot, query.id), T_matched_query,
                                                        information));
  edges_.push_back({found.matched->first, status.robot, found.matched->second, query.id, T_matched_query, true});
  robot.held.clear();
  status.held = 0;
  status.state = RobotState::kLocalised;
  status.keyframes = closer_.poses(status.robot).size();
  status.T_map_first = T_map_first;
  status.covariance = found.covariance;
  update.relocalization = std::move(found);
  update.corrections.push_back(correction_for(status.robot));
  return ok_status();
}

Correction FleetCorrector::correction_for(uint32_t robot) {
  return correction_of(closer_, robot, robot, robots_.at(robot).newest, ++sequence_);
}

}  // namespace slict::loop
