#include "slict/loop/loop_closer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "slict/loop/acceptance.hpp"

namespace slict::loop {
namespace {

/// The candidates to register, in the given (nearest-first) order: each at least `spacing` m of path from
/// every one taken before it, at most `max` of them.
std::vector<LoopCandidate> spaced(const std::vector<LoopCandidate>& nearest_first, double spacing, size_t max) {
  std::vector<LoopCandidate> out;
  for (const LoopCandidate& c : nearest_first) {
    if (out.size() == max) break;
    const bool near_taken = std::any_of(out.begin(), out.end(), [&](const LoopCandidate& o) {
      return std::abs(o.path_separation - c.path_separation) < spacing;
    });
    if (!near_taken) out.push_back(c);
  }
  return out;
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
                                            const PointCloud& cloud_body, uint32_t robot) {
  return add_keyframe(id, stamp, T_odom_body, to_points(cloud_body), robot);
}

Result<LoopResult> LoopCloser::add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body,
                                            const Points& points_body, uint32_t robot) {
  const auto start = std::chrono::steady_clock::now();
  SLICT_RETURN_IF_ERROR(insert(robot, id, stamp, T_odom_body, points_body));
  LoopResult result;
  result.keyframe_id = fleet_key(robot, id);
  const size_t query = database_.size() - 1;
  if (!options_.enabled) {
    result.reason = "loop closure disabled";
    return result;
  }
  Chain& chain = chains_.at(robot);
  if (chain.cooldown > 0) {
    --chain.cooldown;
    result.reason = "cooldown after an accepted loop";
    return result;
  }
  const double path = database_.at(query).path_length;
  if (chain.last_search_path >= 0 && path - chain.last_search_path < options_.candidates.search_spacing) {
    result.reason = "within search_spacing of the last search";
    return result;
  }
  chain.last_search_path = path;
  result.searched = true;
  const std::vector<LoopCandidate> candidates = database_.candidates(query, options_.candidates);
  if (candidates.empty()) {
    result.reason = "no candidate";
    return result;
  }
  result.found = true;
  const std::vector<LoopCandidate> chosen = spaced(candidates, options_.candidates.candidate_spacing,
                                                   static_cast<size_t>(options_.candidates.max_registrations));
  size_t accepted = 0;
  for (const LoopCandidate& candidate : chosen) {
    result.checks.push_back(check_candidate(candidate, query));
    if (result.checks.back().accepted && ++accepted == static_cast<size_t>(options_.candidates.max_loops)) break;
  }
  result.search_seconds = seconds_since(start);
  if (accepted == 0) {
    result.reason = "rejected: " + result.checks.front().reason;
    return result;
  }
  SLICT_RETURN_IF_ERROR(close_loops(result));
  return result;
}

Status LoopCloser::insert_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const Points& points_body,
                                   uint32_t robot) {
  return insert(robot, id, stamp, T_odom_body, points_body);
}

Status LoopCloser::join(uint32_t robot, const Pose& T_world_odom) {
  const std::string what = "loop closure: robot " + std::to_string(robot);
  if (chains_.count(robot) != 0) return make_error(ErrorCode::kInvalidArgument, what + " is already in the graph");
  if (!T_world_odom.p.allFinite() || !T_world_odom.q.coeffs().allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, what + ": non-finite transform into the world");
  }
  chains_[robot].T_world_odom = T_world_odom;
  if (!first_robot_) first_robot_ = robot;
  return ok_status();
}

Status LoopCloser::add_relocalization_edge(uint64_t from_key, uint64_t to_key, const Pose& T_from_to,
                                           const Matrix6d& information) {
  if (fleet_key_robot(from_key) == fleet_key_robot(to_key)) {
    return make_error(ErrorCode::kInvalidArgument, "loop closure: a relocalisation edge joins two robots' keyframes");
  }
  return graph_.add_loop_edge(from_key, to_key, T_from_to, information);
}

const Pose& LoopCloser::T_world_odom() const {
  static const Pose kIdentity;
  return first_robot_ ? chains_.at(*first_robot_).T_world_odom : kIdentity;
}

const Pose& LoopCloser::T_world_odom(uint32_t robot) const {
  static const Pose kIdentity;
  const auto it = chains_.find(robot);
  return it == chains_.end() ? kIdentity : it->second.T_world_odom;
}

std::vector<uint32_t> LoopCloser::robots() const {
  std::vector<uint32_t> out;
  for (const auto& [robot, chain] : chains_) out.push_back(robot);
  return out;
}

Status LoopCloser::insert(uint32_t robot, uint64_t id, Time stamp, const Pose& T_odom_body, Points points_body) {
  if (id >= (uint64_t{1} << kFleetKeyIdBits)) {
    return make_error(ErrorCode::kInvalidArgument, "loop closure: keyframe id " + std::to_string(id) + " >= 2^40");
  }
  if (chains_.count(robot) == 0 && first_robot_) {
    return make_error(ErrorCode::kInvalidArgument, "loop closure: robot " + std::to_string(robot) +
                                                       " has no transform into the map frame yet (join it first)");
  }
  if (!first_robot_) first_robot_ = robot;
  Chain& chain = chains_[robot];
  const uint64_t key = fleet_key(robot, id);
  const Pose T_world_body = chain.T_world_odom * T_odom_body;
  SLICT_RETURN_IF_ERROR(database_.add(key, stamp, T_world_body, robot));
  SLICT_RETURN_IF_ERROR(graph_.add_node(key, T_world_body));
  if (!chain.indices.empty()) {
    const uint64_t previous = database_.at(chain.indices.back()).id;
    const Pose T_prev_this = chain.last_T_odom_body.inverse() * T_odom_body;
    SLICT_RETURN_IF_ERROR(graph_.add_odometry_edge(previous, key, T_prev_this,
                                                   PoseGraph::odometry_information(T_prev_this, options_.pose_graph)));
  }
  chain.last_T_odom_body = T_odom_body;
  chain_position_.push_back(chain.indices.size());
  chain.indices.push_back(database_.size() - 1);
  clouds_.add(key, voxel_downsample(points_body, options_.submap.keyframe_voxel_size));
  return ok_status();
}

Result<Points> LoopCloser::build_submap(size_t candidate_index, size_t query_index) const {
  // The candidate's neighbours along its own robot's chain.
  const KeyframeEntry& candidate = database_.at(candidate_index);
  const std::vector<size_t>& chain = chains_.at(candidate.robot).indices;
  const size_t at = chain_position_[candidate_index];
  const auto n = static_cast<size_t>(options_.submap.neighbours);
  const size_t lo = at >= n ? at - n : 0;
  const size_t hi = std::min(chain.size() - 1, at + n);
  const KeyframeEntry& query = database_.at(query_index);
  std::vector<size_t> used;
  for (size_t k = lo; k <= hi; ++k) {
    const KeyframeEntry& e = database_.at(chain[k]);
    // Keyframes near the query along its own path would let it register against itself.
    if (e.robot == query.robot && std::abs(e.path_length - query.path_length) < options_.candidates.min_path_separation) {
      continue;
    }
    used.push_back(chain[k]);
  }
  SLICT_ASSIGN_OR_RETURN(const auto clouds, clouds_.get(used));
  Points merged;
  for (size_t k = 0; k < used.size(); ++k) {
    const Points world = transform_points(*clouds[k], database_.at(used[k]).T_world_body);
    merged.insert(merged.end(), world.begin(), world.end());
  }
  return voxel_downsample(merged, options_.submap.voxel_size);
}

CandidateCheck LoopCloser::check_candidate(const LoopCandidate& candidate, size_t query_index) const {
  CandidateCheck check;
  check.candidate = candidate;
  auto submap = build_submap(candidate.index, query_index);
  auto query = clouds_.get(query_index);
  if (!submap.ok() || !query.ok()) {
    check.reason = "points of keyframe " + std::to_string(candidate.id) + "'s submap or of the query: " +
                   (submap.ok() ? query.error().message : submap.error().message);
    return check;
  }
  auto target = IcpTarget::build(std::move(*submap), options_.icp);
  if (!target.ok()) {
    check.reason = "submap of keyframe " + std::to_string(candidate.id) + ": " + target.error().message;
    return check;
  }
  const Pose& guess = database_.at(query_index).T_world_body;
  auto icp = register_point_to_plane(**query, *target, guess, options_.icp);
  if (!icp.ok()) {
    check.reason = icp.error().message;
    return check;
  }
  check.icp = *icp;
  check.reason = acceptance_failure(check.icp, guess, candidate.path_separation, options_.acceptance);
  check.accepted = check.reason.empty();
  return check;
}

Result<PoseGraphResult> LoopCloser::solve_with(LoopResult& result, const std::vector<bool>& skip) {
  size_t added = 0;
  for (size_t k = 0; k < result.checks.size(); ++k) {
    CandidateCheck& check = result.checks[k];
    if (skip[k]) continue;  // not accepted, or dropped as an outlier
    const Matrix6d information = PoseGraph::loop_information(check.icp.information, options_.pose_graph);
    const Status s = graph_.add_loop_edge(check.candidate.id, result.keyframe_id, check.T_candidate_query, information);
    if (!s.ok()) {
      for (; added > 0; --added) graph_.pop_edge();
      return s.error();
    }
    ++added;
  }
  auto solved = graph_.solve(options_.pose_graph);
  if (!solved.ok()) {
    for (; added > 0; --added) graph_.pop_edge();
  }
  return solved;
}

Status LoopCloser::close_loops(LoopResult& result) {
  // Every measured relative pose from the poses the submaps were built with (before any solve).
  for (CandidateCheck& check : result.checks) {
    if (check.accepted) {
      check.T_candidate_query = database_.at(check.candidate.index).T_world_body.inverse() * check.icp.T_target_source;
    }
  }
  const size_t edges_before = graph_.edges().size();
  std::vector<bool> skip(result.checks.size(), false);
  for (size_t k = 0; k < skip.size(); ++k) skip[k] = !result.checks[k].accepted;
  // Marks in `bad` (and gives a reason) every loop edge of this keyframe that is inconsistent with the
  // graph (chi2 above outlier_chi2 after the solve); returns the first of them.
  auto first_outlier = [&](const PoseGraphResult& r, std::vector<bool>& bad) -> std::optional<size_t> {
    std::optional<size_t> first;
    size_t edge = r.loops.size() - (graph_.edges().size() - edges_before);
    for (size_t k = 0; k < result.checks.size(); ++k) {
      if (skip[k]) continue;
      const LoopEdgeReport& report = r.loops[edge++];
      if (!report.outlier) continue;
      bad[k] = true;
      if (!first) first = k;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "inconsistent with the pose graph (chi2 %.2f > %.2f)", report.chi2,
                    options_.pose_graph.outlier_chi2);
      result.checks[k].reason = buf;
    }
    return first;
  };
  // An outlier is dropped and the rest solved again; when that still leaves one, none of this keyframe's
  // edges are kept.
  PoseGraphResult solved;
  double solve_seconds = 0;
  for (int round = 0;; ++round) {
    SLICT_ASSIGN_OR_RETURN(solved, solve_with(result, skip));
    solve_seconds += solved.summary.solve_seconds;
    result.pose_graph = solved.summary;
    result.pose_graph.solve_seconds = solve_seconds;  // of every solve this keyframe needed
    std::vector<bool> bad(skip.size(), false);
    const std::optional<size_t> outlier = first_outlier(solved, bad);
    if (!outlier) break;
    while (graph_.edges().size() > edges_before) graph_.pop_edge();
    for (size_t k = 0; k < skip.size(); ++k) skip[k] = skip[k] || bad[k];
    if (round == 1 || std::find(skip.begin(), skip.end(), false) == skip.end()) {
      result.reason = "rejected: " + result.checks[*outlier].reason;
      return ok_status();
    }
  }
  result.loop_edges = solved.loops;
  for (const auto& [id, pose] : solved.poses) SLICT_RETURN_IF_ERROR(graph_.set_estimate(id, pose));
  SLICT_RETURN_IF_ERROR(database_.update_poses(solved.poses));
  // Every robot's frame follows its newest keyframe (database index i is graph node i).
  for (auto& [robot, chain] : chains_) {
    if (chain.indices.empty()) continue;
    chain.T_world_odom = solved.poses[chain.indices.back()].second * chain.last_T_odom_body.inverse();
  }
  result.accepted = true;
  result.reason = "accepted";
  for (size_t k = 0; k < result.checks.size(); ++k) {
    CandidateCheck& check = result.checks[k];
    check.in_graph = check.accepted && !skip[k];
    if (!check.in_graph) continue;
    check.reason.clear();
    if (!result.matched_id) result.matched_id = check.candidate.id;
    ++loops_accepted_;
    if (check.candidate.other_robot) ++inter_robot_loops_;
  }
  chains_.at(fleet_key_robot(result.keyframe_id)).cooldown = static_cast<size_t>(options_.candidates.cooldown_keyframes);
  return ok_status();
}

std::vector<std::pair<uint64_t, Pose>> LoopCloser::poses() const { return graph_.estimates(); }

std::vector<std::pair<uint64_t, Pose>> LoopCloser::poses(uint32_t robot) const {
  std::vector<std::pair<uint64_t, Pose>> out;
  const auto it = chains_.find(robot);
  if (it == chains_.end()) return out;
  const auto& all = graph_.estimates();
  for (size_t i : it->second.indices) out.emplace_back(fleet_key_id(all[i].first), all[i].second);
  return out;
}

}  // namespace slict::loop
