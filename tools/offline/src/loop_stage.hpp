#pragma once
// Loop closure inside slict_offline: the estimator's keyframes go to a loop::LoopCloser; an accepted loop's
// corrected keyframe poses go back to the estimator (its surfel map and window,
// Estimator::apply_keyframe_corrections), and the loop closer is told the shift the window took.
//
// The corrected trajectory. The estimator gives out each final state in the odometry frame of the moment
// (frame e after e window shifts). Every state is first brought to the first frame (undoing the shifts),
// then corrected by the keyframe corrections C_k = T_world_k (final, from the pose graph) * T_k^-1
// (the keyframe as the odometry made it, in the first frame): a state at time t between keyframes k and
// k+1 takes C = interpolate(C_k, C_k+1, s), s = (t - t_k) / (t_k+1 - t_k) (geodesic rotation, linear
// translation, lie::interpolate), and becomes C * T. States before the first keyframe take C_0, states
// after the last take C_last. A keyframe's own state becomes exactly its pose-graph pose.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "json_writer.hpp"
#include "slict/loop/loop_closer.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict::offline {

class LoopStage final : public odometry::KeyframeSink {
 public:
  static Result<std::unique_ptr<LoopStage>> create(const loop::LoopOptions& options);

  /// Queues the keyframe (called from inside Estimator::process()).
  void on_keyframe(const Keyframe& keyframe) override;
  /// After every Estimator::process() (and before the next): tags the final states given out since
  /// the last call with the current frame, runs the loop closer on the queued keyframes, and applies an
  /// accepted loop's corrections to the estimator.
  Status after_process(odometry::Estimator& estimator);
  /// After Estimator::finish(): tags the last final states.
  void after_finish(const odometry::Estimator& estimator);

  /// The estimator's final states, corrected as the header comment says.
  std::vector<StampedPose> corrected_trajectory(const std::vector<odometry::NavState>& final_states) const;
  /// The same states without the keyframe corrections, in the first odometry frame.
  std::vector<StampedPose> uncorrected_trajectory(const std::vector<odometry::NavState>& final_states) const;
  /// Every keyframe with its pose-graph pose, in keyframe order.
  std::vector<Keyframe> corrected_keyframes() const;

  const LoopSummary& summary() const { return summary_; }
  /// The "loop_closure" object of report.json: the numbers of `s` (summary() completed with the evaluation)
  /// and every accepted loop, applied correction and rejection.
  void write_json(JsonWriter& j, const LoopSummary& s) const;

 private:
  struct Pending {
    Keyframe keyframe;
    size_t frame = 0;  // how many window shifts had been applied when it was made
  };
  struct Made {
    Keyframe keyframe;  // pose as the odometry made it
    size_t frame = 0;
  };
  struct Rejection {
    uint64_t keyframe_id = 0, candidate_id = 0;
    std::string reason;
  };
  struct Applied {
    uint64_t keyframe_id = 0;  // the newest keyframe when it was applied
    size_t loops = 0;          // loops accepted since the previous correction
    int pose_graph_iterations = 0;
    double pose_graph_s = 0;
    odometry::CorrectionOutcome outcome;
  };

  explicit LoopStage(loop::LoopCloser closer, const loop::ApplyOptions& apply);
  void record(const loop::LoopResult& result);
  Status apply(odometry::Estimator& estimator, size_t loops, const loop::LoopResult& last);
  void tag_final_states(size_t count);

  loop::LoopCloser closer_;
  odometry::CorrectionOptions correction_options_;
  std::deque<Pending> pending_;
  std::vector<Made> made_;
  std::vector<Pose> frame_to_first_{Pose()};  // frame e -> first frame
  std::vector<size_t> state_frame_;           // frame of each final state given out
  std::vector<Rejection> rejections_;
  std::vector<Applied> applied_;
  LoopSummary summary_;
};

}  // namespace slict::offline
