#include "slict/odometry/odometry_epochs.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {
namespace {

struct StampedCorrection {
  Time stamp;
  Pose C;  // left-multiplied correction
};

/// The correction at time t: interpolated between the keyframes around t, constant beyond the ends.
Pose correction_at(const std::vector<StampedCorrection>& corrections, Time t) {
  if (corrections.empty()) return Pose();
  auto after = std::upper_bound(corrections.begin(), corrections.end(), t,
                                [](Time x, const StampedCorrection& c) { return x < c.stamp; });
  if (after == corrections.begin()) return corrections.front().C;
  if (after == corrections.end()) return corrections.back().C;
  const StampedCorrection& a = *(after - 1);
  const double s = static_cast<double>((t - a.stamp).ns()) / static_cast<double>((after->stamp - a.stamp).ns());
  return lie::interpolate(a.C, after->C, s);
}

}  // namespace

OdometryEpochs::OdometryEpochs(uint32_t robot_id, const CorrectionOptions& options)
    : options_(options), tracker_(robot_id) {}

void OdometryEpochs::on_keyframe(const Keyframe& keyframe) {
  Keyframe tagged = keyframe;
  tagged.robot_id = tracker_.robot_id();
  tagged.frame = frame_;
  const Status added = tracker_.add_keyframe(tagged.id, tagged.frame, tagged.T_world_body);
  if (added.ok()) {
    made_.push_back(Made{tagged.id, tagged.stamp});
  } else if (status_.ok()) {
    status_ = added.error().wrap("odometry keyframe");
  }
  if (downstream_ != nullptr) downstream_->on_keyframe(tagged);
}

Result<std::optional<CorrectionOutcome>> OdometryEpochs::apply(const Correction& correction, Estimator& estimator) {
  if (!status_.ok()) return status_.error();
  // The tracker takes the correction only once the estimator has (all or nothing).
  CorrectionTracker next = tracker_;
  SLICT_ASSIGN_OR_RETURN(const bool accepted, next.accept(correction));
  if (!accepted) return std::optional<CorrectionOutcome>();
  std::vector<KeyframePose> poses;
  poses.reserve(estimator.keyframes().size());
  for (const Keyframe& kf : estimator.keyframes()) {
    const std::optional<Pose> T_world_body = next.world_pose(kf.id);
    if (!T_world_body) {
      return make_error(ErrorCode::kInvalidArgument,
                        "correction " + std::to_string(correction.sequence) + ": estimator keyframe " +
                            std::to_string(kf.id) + " was not given to OdometryEpochs (set it as the keyframe sink)");
    }
    poses.push_back(KeyframePose{kf.id, *T_world_body});
  }
  auto outcome = estimator.apply_keyframe_corrections(poses, options_);
  if (!outcome.ok()) return outcome.error();
  tracker_ = std::move(next);
  if (outcome->reference_id) {
    // The window moved by G = T_new_old: frame e+1 = G (frame e), so T_first_{e+1} = T_first_e * G^-1.
    ++frame_.epoch;
    frame_.T_first_epoch = frame_.T_first_epoch * outcome->T_new_old.inverse();
    epochs_.push_back(Epoch{frame_.T_first_epoch, estimator.final_state_count()});
  }
  return std::optional<CorrectionOutcome>(*outcome);
}

uint32_t OdometryEpochs::state_epoch(size_t index) const {
  const auto after = std::upper_bound(epochs_.begin(), epochs_.end(), index,
                                      [](size_t i, const Epoch& e) { return i < e.first_state; });
  return static_cast<uint32_t>(after - epochs_.begin() - 1);
}

std::vector<StampedPose> OdometryEpochs::uncorrected_trajectory(const std::vector<NavState>& states) const {
  std::vector<StampedPose> out;
  out.reserve(states.size());
  for (size_t i = 0; i < states.size(); ++i) {
    if (!out.empty() && states[i].stamp <= out.back().stamp) continue;
    const uint32_t e = state_epoch(i);
    out.push_back(StampedPose{states[i].stamp, to_first_frame(OdometryFrame{e, epochs_[e].T_first_epoch},
                                                              states[i].T_world_body())});
  }
  return out;
}

std::vector<StampedPose> OdometryEpochs::corrected_trajectory(const std::vector<NavState>& states) const {
  std::vector<StampedPose> out = uncorrected_trajectory(states);
  if (!tracker_.has_correction()) return out;
  std::vector<StampedCorrection> corrections;
  corrections.reserve(made_.size());
  for (const Made& m : made_) {
    const std::optional<Pose> T_world_body = tracker_.world_pose(m.id);
    const std::optional<Pose> T_first_body = tracker_.first_frame_pose(m.id);
    corrections.push_back(StampedCorrection{m.stamp, *T_world_body * T_first_body->inverse()});
  }
  for (StampedPose& p : out) p.pose = correction_at(corrections, p.stamp) * p.pose;
  return out;
}

std::vector<Keyframe> OdometryEpochs::corrected_keyframes(const std::vector<Keyframe>& keyframes) const {
  std::vector<Keyframe> out = keyframes;
  for (Keyframe& kf : out) {
    kf.robot_id = tracker_.robot_id();
    if (const std::optional<Pose> T_world_body = tracker_.world_pose(kf.id)) kf.T_world_body = *T_world_body;
  }
  return out;
}

}  // namespace slict::odometry
