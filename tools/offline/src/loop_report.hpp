#pragma once
// What slict_offline reports of loop closure (report.json's "loop_closure", the printed summary). The loop
// closure itself runs in the libraries: keyframes from odometry::OdometryEpochs go to a loop::LoopCorrector,
// whose Correction goes back through OdometryEpochs::apply (pipeline.cpp); this only keeps count.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "slict/loop/loop_closer.hpp"
#include "slict/odometry/world_correction.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict::offline {

/// Rejection reasons grouped by their text with the numbers taken out, most frequent first (ties: text
/// order). In each group's text every number becomes the range of the values it took, "lo-hi" ("lo to hi"
/// when lo is negative), or the one value when all agree: "inlier ratio 0.12-0.31 below min_inlier_ratio 0.4".
std::vector<std::pair<std::string, size_t>> summarise_rejections(const std::vector<std::string>& reasons);

class LoopReport {
 public:
  LoopReport() { summary_.enabled = true; }

  /// The loop search on one keyframe (`closer` after it).
  void record(const loop::LoopResult& result, const loop::LoopCloser& closer);
  /// A correction applied to the odometry: `loops` accepted since the previous one, `last` the result that
  /// made it.
  void record_applied(const loop::LoopResult& last, size_t loops, const odometry::CorrectionOutcome& outcome);
  /// At the end: groups the rejection reasons.
  void finish();

  const LoopSummary& summary() const { return summary_; }
  /// The "loop_closure" object of report.json: the numbers of `s` (summary() completed with the evaluation)
  /// and every accepted loop, applied correction and rejection.
  nlohmann::ordered_json to_json(const LoopSummary& s) const;

 private:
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

  std::vector<Rejection> rejections_;
  std::vector<Applied> applied_;
  LoopSummary summary_;
};

}  // namespace slict::offline
