#pragma once
// The whole evaluation of one estimate against one reference: associate, align, measure.
#include <vector>

#include "slict/eval/alignment.hpp"
#include "slict/eval/association.hpp"
#include "slict/eval/metrics.hpp"
#include "slict/eval/options.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::eval {

struct Evaluation {
  EvalOptions options;
  size_t est_poses = 0;
  size_t ref_poses = 0;
  Association association;
  AlignmentResult alignment;
  size_t alignment_pairs = 0;              // pairs the alignment was computed from
  std::vector<Time> stamps;                // stamp of each pair (the reference's; interpolate: the sparser's)
  std::vector<Pose> ref;                   // reference pose of each pair (interpolate: maybe interpolated)
  std::vector<Pose> est_aligned;           // S_ref_est applied to the estimate pose of each pair
  std::vector<StampedPose> ref_all;        // the whole reference, time order (for plots)
  std::vector<StampedPose> est_all_aligned;  // the whole estimate, aligned, time order
  AteResult ate;
  FrameRpeResult rpe_frames;
  double path_length_m = 0;                // of the associated reference poses
  SegmentLengths segment_lengths = SegmentLengths::kGiven;  // how rpe_segments' lengths were chosen
  SegmentRpeResult rpe_segments;
};

/// Errors: invalid options, empty inputs, no associated pair (naming both time ranges), or a failed
/// alignment.
Result<Evaluation> evaluate(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                            const EvalOptions& options);

}  // namespace slict::eval
