#include "slict/loop/loop_closer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "slict/loop/acceptance.hpp"

namespace slict::loop {
namespace {

bool pose_changed(const Pose& a, const Pose& b) {
  return (a.p - b.p).norm() > 1e-9 || a.q.angularDistance(b.q) > 1e-9;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Result<LoopCloser> LoopCloser::create(const LoopOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  return LoopCloser(options);
}

Result<LoopResult> LoopCloser::add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body,
                                            const PointCloud& cloud_body) {
  return add_keyframe(id, stamp, T_odom_body, to_points(cloud_body));
}

Result<LoopResult> LoopCloser::add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body,
                                            const Points& points_body) {
  const auto start = std::chrono::steady_clock::now();
  SLICT_RETURN_IF_ERROR(insert(id, stamp, T_odom_body, points_body));
  LoopResult result;
  result.keyframe_id = id;
  const size_t query = database_.size() - 1;
  if (!options_.enabled) {
    result.reason = "loop closure disabled";
    return result;
  }
  if (cooldown_ > 0) {
    --cooldown_;
    result.reason = "cooldown after an accepted loop";
    return result;
  }
  const double path = database_.at(query).path_length;
  if (last_search_path_ >= 0 && path - last_search_path_ < options_.candidates.search_spacing) {
    result.reason = "within search_spacing of the last search";
    return result;
  }
  last_search_path_ = path;
  result.searched = true;
  const std::vector<LoopCandidate> candidates = database_.candidates(query, options_.candidates);
  if (candidates.empty()) {
    result.reason = "no candidate";
    return result;
  }
  result.found = true;
  const size_t n = std::min(candidates.size(), static_cast<size_t>(options_.candidates.max_registrations));
  for (size_t k = 0; k < n; ++k) {
    result.checks.push_back(check_candidate(candidates[k], query));
    if (result.checks.back().accepted) break;
  }
  result.search_seconds = seconds_since(start);
  if (!result.checks.back().accepted) {
    result.reason = "rejected: " + result.checks.front().reason;
    return result;
  }
  SLICT_RETURN_IF_ERROR(close_loop(result.checks.back(), query, result));
  return result;
}

Status LoopCloser::insert(uint64_t id, Time stamp, const Pose& T_odom_body, Points points_body) {
  const Pose T_world_body = T_world_odom_ * T_odom_body;
  SLICT_RETURN_IF_ERROR(database_.add(id, stamp, T_world_body));
  SLICT_RETURN_IF_ERROR(graph_.add_node(id, T_world_body));
  if (database_.size() > 1) {
    const uint64_t previous = database_.at(database_.size() - 2).id;
    const Pose T_prev_this = last_T_odom_body_.inverse() * T_odom_body;
    SLICT_RETURN_IF_ERROR(graph_.add_odometry_edge(previous, id, T_prev_this,
                                                   PoseGraph::odometry_information(T_prev_this, options_.pose_graph)));
  }
  last_T_odom_body_ = T_odom_body;
  clouds_.push_back(voxel_downsample(points_body, options_.submap.keyframe_voxel_size));
  return ok_status();
}

Points LoopCloser::build_submap(size_t candidate_index, size_t query_index) const {
  const auto n = static_cast<size_t>(options_.submap.neighbours);
  const size_t lo = candidate_index >= n ? candidate_index - n : 0;
  const size_t hi = std::min(database_.size() - 1, candidate_index + n);
  const double query_path = database_.at(query_index).path_length;
  Points merged;
  for (size_t i = lo; i <= hi; ++i) {
    const KeyframeEntry& e = database_.at(i);
    // Keyframes near the query along the path would let it register against itself.
    if (std::abs(e.path_length - query_path) < options_.candidates.min_path_separation) continue;
    const Points world = transform_points(clouds_[i], e.T_world_body);
    merged.insert(merged.end(), world.begin(), world.end());
  }
  return voxel_downsample(merged, options_.submap.voxel_size);
}

CandidateCheck LoopCloser::check_candidate(const LoopCandidate& candidate, size_t query_index) const {
  CandidateCheck check;
  check.candidate = candidate;
  auto target = IcpTarget::build(build_submap(candidate.index, query_index), options_.icp);
  if (!target.ok()) {
    check.reason = "submap of keyframe " + std::to_string(candidate.id) + ": " + target.error().message;
    return check;
  }
  const Pose& guess = database_.at(query_index).T_world_body;
  auto icp = register_point_to_plane(clouds_[query_index], *target, guess, options_.icp);
  if (!icp.ok()) {
    check.reason = icp.error().message;
    return check;
  }
  check.icp = *icp;
  check.reason = acceptance_failure(check.icp, guess, candidate.path_separation, options_.acceptance);
  check.accepted = check.reason.empty();
  return check;
}

Status LoopCloser::close_loop(const CandidateCheck& check, size_t query_index, LoopResult& result) {
  const KeyframeEntry& candidate = database_.at(check.candidate.index);
  const uint64_t query_id = database_.at(query_index).id;
  const Pose T_candidate_query = candidate.T_world_body.inverse() * check.icp.T_target_source;
  const Matrix6d information =
      PoseGraph::clamp_information(check.icp.information, options_.pose_graph.loop_sigma_floor);
  SLICT_RETURN_IF_ERROR(graph_.add_loop_edge(candidate.id, query_id, T_candidate_query, information));
  auto solved = graph_.solve(options_.pose_graph);
  if (!solved.ok()) {
    graph_.pop_edge();
    return solved.error();
  }
  result.pose_graph = solved->summary;
  result.loop_edges = solved->loops;
  const LoopEdgeReport& added = solved->loops.back();
  if (added.outlier) {
    graph_.pop_edge();
    char buf[160];
    std::snprintf(buf, sizeof(buf), "rejected: inconsistent with the pose graph (chi2 %.2f > %.2f)", added.chi2,
                  options_.pose_graph.outlier_chi2);
    result.reason = buf;
    result.loop_edges.pop_back();
    return ok_status();
  }
  const auto& before = graph_.estimates();
  for (size_t i = 0; i < before.size(); ++i) {
    const Pose& after = solved->poses[i].second;
    if (pose_changed(before[i].second, after)) {
      result.corrections.keyframes.push_back({before[i].first, before[i].second, after});
    }
  }
  for (const auto& [id, pose] : solved->poses) SLICT_RETURN_IF_ERROR(graph_.set_estimate(id, pose));
  SLICT_RETURN_IF_ERROR(database_.update_poses(solved->poses));
  T_world_odom_ = solved->poses.back().second * last_T_odom_body_.inverse();
  result.corrections.T_world_odom = T_world_odom_;
  result.accepted = true;
  result.matched_id = candidate.id;
  result.reason = "accepted";
  ++loops_accepted_;
  cooldown_ = static_cast<size_t>(options_.candidates.cooldown_keyframes);
  return ok_status();
}

void LoopCloser::acknowledge_odometry_shift(const Pose& T_world_odom_applied) {
  T_world_odom_ = T_world_odom_ * T_world_odom_applied.inverse();
  last_T_odom_body_ = T_world_odom_applied * last_T_odom_body_;
}

std::vector<std::pair<uint64_t, Pose>> LoopCloser::poses() const { return graph_.estimates(); }

}  // namespace slict::loop
