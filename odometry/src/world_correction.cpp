#include "slict/odometry/world_correction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {
namespace {

/// The rotation about world z closest to q in the swing-twist sense: q = swing * twist with the twist
/// about z; identity when q turns z upside down (no twist is defined).
Eigen::Quaterniond twist_about_z(const Eigen::Quaterniond& q) {
  const double n = std::hypot(q.w(), q.z());
  if (n < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(q.w() / n, 0.0, 0.0, q.z() / n);
}

void rotate_columns(Eigen::MatrixXd& J, Eigen::Index col, const Eigen::Matrix3d& R) {
  J.middleCols(col, 3) = (J.middleCols(col, 3) * R.transpose()).eval();
}

bool finite(const Pose& T) { return T.p.allFinite() && T.q.coeffs().allFinite() && T.q.norm() > 0.5; }

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return lie::log_quat(a.conjugate() * b).norm() * 180.0 / M_PI;
}

struct Move {
  size_t index;  // into the keyframe list
  Pose before, after;
};

}  // namespace

Status move_keyframes(const std::vector<KeyframePose>& poses, const CorrectionOptions& options,
                      mapping::SurfelMap& map, std::vector<Keyframe>& keyframes, CorrectionOutcome& outcome,
                      Pose& reference_before, Pose& reference_after) {
  std::unordered_map<uint64_t, size_t> index_of;
  for (size_t i = 0; i < keyframes.size(); ++i) index_of[keyframes[i].id] = i;
  std::unordered_map<uint64_t, bool> seen;
  std::vector<Move> moves;
  for (const KeyframePose& kp : poses) {
    const std::string name = "keyframe " + std::to_string(kp.id);
    const auto it = index_of.find(kp.id);
    if (it == index_of.end()) return make_error(ErrorCode::kNotFound, "correction: " + name + " is unknown");
    if (!seen.emplace(kp.id, true).second) return make_error(ErrorCode::kInvalidArgument, "correction: " + name + " is listed twice");
    if (!finite(kp.T_world_body)) return make_error(ErrorCode::kInvalidArgument, "correction: " + name + " has a non-finite pose");
    const Pose& before = keyframes[it->second].T_world_body;
    const double dt = (kp.T_world_body.p - before.p).norm();
    const double dr = angle_deg(before.q, kp.T_world_body.q);
    if (!(dt > options.min_translation || dr > options.min_rotation_deg)) {
      ++outcome.keyframes_unchanged;
      continue;
    }
    moves.push_back(Move{it->second, before, kp.T_world_body});
  }
  const auto t0 = std::chrono::steady_clock::now();
  // Keyframes that left the map (EstimatorOptions keyframes.max_in_map) have no points in it: their poses
  // alone move.
  std::vector<std::pair<uint64_t, Pose>> targets;
  std::vector<Pose> befores;
  targets.reserve(moves.size());
  for (const Move& m : moves) {
    if (!keyframes[m.index].cloud_body) continue;
    targets.emplace_back(keyframes[m.index].id, m.after);
    befores.push_back(m.before);
  }
  // In batches of kMoveBatch keyframes: a batch's scratch holds every point it moves twice (old and new
  // pose), so one batch for a correction that moves the whole trajectory grows with the map (1.4 GB of 1.9 GB
  // of heap at 423 keyframes, BENCHMARK.md "Soak"). All or nothing: a failed batch is undone, then the ones
  // before it, and the map is as it was.
  constexpr size_t kMoveBatch = 32;
  for (size_t b = 0; b < targets.size(); b += kMoveBatch) {
    const size_t n = std::min(kMoveBatch, targets.size() - b);
    if (Status s = map.move_keyframes(std::span(targets).subspan(b, n)); !s) {
      for (size_t u = b; u > 0;) {
        const size_t m = std::min(kMoveBatch, u);
        u -= m;
        std::vector<std::pair<uint64_t, Pose>> back;
        for (size_t k = u; k < u + m; ++k) back.emplace_back(targets[k].first, befores[k]);
        (void)map.move_keyframes(back);  // to where their points were: in range
      }
      return s.error().wrap("correction");
    }
  }
  outcome.map_update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const Move& m : moves) {
    keyframes[m.index].T_world_body = m.after;
    outcome.max_translation = std::max(outcome.max_translation, (m.after.p - m.before.p).norm());
    outcome.max_rotation_deg = std::max(outcome.max_rotation_deg, angle_deg(m.before.q, m.after.q));
    if (!outcome.reference_id || m.index > index_of.at(*outcome.reference_id)) {
      outcome.reference_id = keyframes[m.index].id;
      reference_before = m.before;
      reference_after = m.after;
    }
  }
  outcome.keyframes_moved = moves.size();
  return ok_status();
}

Pose world_shift(const Pose& T_world_body_old, const Pose& T_world_body_new, WindowShift shift) {
  const Pose full = T_world_body_new * T_world_body_old.inverse();
  if (shift == WindowShift::kFull) return full;
  const Eigen::Quaterniond yaw = twist_about_z(full.q);
  return Pose(yaw, T_world_body_new.p - yaw * T_world_body_old.p);
}

NavState shifted_state(const NavState& x, const Pose& T_new_old) {
  NavState y = x;
  y.q_world_body = (T_new_old.q * x.q_world_body).normalized();
  y.p_world_body = T_new_old * x.p_world_body;
  y.v_world = T_new_old.q * x.v_world;
  return y;
}

void shift_tilt(double* tilt, const Pose& T_new_old) {
  const Eigen::Vector3d phi = T_new_old.R() * Eigen::Vector3d(tilt[0], tilt[1], 0.0);
  tilt[0] = phi.x();
  tilt[1] = phi.y();
}

Status shift_prior(Prior& prior, const Pose& T_new_old) {
  Eigen::Index tangent = 0;
  for (const PriorBlock& b : prior.blocks) {
    tangent += b.tangent();
    const bool pose = b.kind == BlockKind::kPose && b.ambient == 7;
    const bool speed_bias = b.kind == BlockKind::kEuclidean && b.ambient == 9;
    const bool tilt = b.kind == BlockKind::kEuclidean && b.ambient == 2;
    if (!(pose || speed_bias || tilt) || b.x0.size() != static_cast<size_t>(b.ambient)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "shift_prior: a block of ambient size " + std::to_string(b.ambient) +
                            " is neither a pose, a speed_bias nor a gravity tilt block");
    }
  }
  if (prior.J.cols() != tangent) {
    return make_error(ErrorCode::kInvalidArgument, "shift_prior: the Jacobian has " + std::to_string(prior.J.cols()) +
                                                       " columns for blocks of tangent size " + std::to_string(tangent));
  }
  const Eigen::Matrix3d R = T_new_old.R();
  Eigen::Index col = 0;
  for (PriorBlock& b : prior.blocks) {
    double* x0 = b.x0.data();
    if (b.ambient == 2) {
      // Gravity's tilt (factors.hpp): the tilt vector turns with the world; d tilt' = R_xy d tilt.
      shift_tilt(x0, T_new_old);
      const Eigen::Matrix2d R2 = R.topLeftCorner<2, 2>();
      prior.J.middleCols(col, 2) = (prior.J.middleCols(col, 2) * R2.inverse()).eval();
      col += 2;
      continue;
    }
    if (b.kind == BlockKind::kPose) {
      const Eigen::Vector3d p = T_new_old * Eigen::Vector3d(x0[0], x0[1], x0[2]);
      const Eigen::Quaterniond q = (T_new_old.q * Eigen::Quaterniond(x0[6], x0[3], x0[4], x0[5])).normalized();
      for (int i = 0; i < 3; ++i) x0[i] = p[i];
      x0[3] = q.x();
      x0[4] = q.y();
      x0[5] = q.z();
      x0[6] = q.w();
    } else {
      const Eigen::Vector3d v = R * Eigen::Vector3d(x0[0], x0[1], x0[2]);
      for (int i = 0; i < 3; ++i) x0[i] = v[i];
    }
    // Position (pose) and velocity (speed_bias) come first in their block's tangent.
    rotate_columns(prior.J, col, R);
    col += b.tangent();
  }
  return ok_status();
}

}  // namespace slict::odometry
