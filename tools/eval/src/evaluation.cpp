#include "slict/eval/evaluation.hpp"

#include <algorithm>
#include <string>

#include "slict/interfaces/trajectory_io.hpp"

namespace slict::eval {
namespace {

std::string time_range(const std::vector<StampedPose>& poses) {
  const auto [lo, hi] = std::minmax_element(poses.begin(), poses.end(), [](const StampedPose& a, const StampedPose& b) {
    return a.stamp < b.stamp;
  });
  return "[" + format_time_seconds(lo->stamp) + ", " + format_time_seconds(hi->stamp) + "] s";
}

Status check_inputs(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                    const EvalOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  if (est.empty()) return make_error(ErrorCode::kInvalidArgument, "the estimate has no poses");
  if (ref.empty()) return make_error(ErrorCode::kInvalidArgument, "the reference has no poses");
  return ok_status();
}

PairedPoses associate(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                      const EvalOptions& options) {
  if (options.association == AssociationMode::kInterpolate) {
    return associate_interpolated(est, ref, options.tolerance, options.max_interpolation_gap);
  }
  PairedPoses out;
  out.association = options.association == AssociationMode::kIndex ? associate_by_index(est.size(), ref.size())
                                                                   : associate_by_time(est, ref, options.tolerance);
  for (const PosePair& p : out.association.pairs) {
    out.stamps.push_back(ref[p.ref].stamp);
    out.ref.push_back(ref[p.ref].pose);
    out.est.push_back(est[p.est].pose);
  }
  return out;
}

Status align(Evaluation& ev, const std::vector<Pose>& est_pairs, const EvalOptions& options) {
  ev.alignment_pairs = est_pairs.size();
  if (options.align_first_n > 0) {
    ev.alignment_pairs = std::min(ev.alignment_pairs, static_cast<size_t>(options.align_first_n));
  }
  if (options.align == AlignMode::kNone) return ok_status();
  std::vector<Eigen::Vector3d> x, y;
  for (size_t i = 0; i < ev.alignment_pairs; ++i) {
    x.push_back(est_pairs[i].p);
    y.push_back(ev.ref[i].p);
  }
  auto result = umeyama(x, y, options.align == AlignMode::kSim3);
  if (!result.ok()) return result.error().wrap("alignment");
  ev.alignment = *result;
  return ok_status();
}

std::vector<StampedPose> sorted_by_time(std::vector<StampedPose> poses) {
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  return poses;
}

}  // namespace

Result<Evaluation> evaluate(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                            const EvalOptions& options) {
  SLICT_RETURN_IF_ERROR(check_inputs(est, ref, options));
  Evaluation ev;
  ev.options = options;
  ev.est_poses = est.size();
  ev.ref_poses = ref.size();
  PairedPoses paired = associate(est, ref, options);
  ev.association = std::move(paired.association);
  if (ev.association.pairs.empty()) {
    return make_error(ErrorCode::kFailed, "no estimate pose has a reference pose within the tolerance (estimate " +
                                              time_range(est) + ", reference " + time_range(ref) + ")");
  }
  ev.stamps = std::move(paired.stamps);
  ev.ref = std::move(paired.ref);
  const std::vector<Pose> est_pairs = std::move(paired.est);
  SLICT_RETURN_IF_ERROR(align(ev, est_pairs, options));
  const Similarity& S = ev.alignment.S_ref_est;
  for (const Pose& T : est_pairs) ev.est_aligned.push_back(S.apply(T));
  ev.ref_all = sorted_by_time(ref);
  for (const StampedPose& sp : sorted_by_time(est)) ev.est_all_aligned.push_back({sp.stamp, S.apply(sp.pose)});

  ev.ate = compute_ate(ev.ref, ev.est_aligned);
  ev.rpe_frames = compute_frame_rpe(ev.ref, ev.est_aligned, static_cast<size_t>(options.delta_frames));
  for (size_t i = 1; i < ev.ref.size(); ++i) ev.path_length_m += (ev.ref[i].p - ev.ref[i - 1].p).norm();
  const SegmentLengthChoice lengths = choose_segment_lengths(options.segment_lengths_m, ev.path_length_m);
  ev.segment_lengths = lengths.source;
  ev.rpe_segments = compute_segment_rpe(ev.ref, ev.est_aligned, lengths.lengths_m,
                                        static_cast<size_t>(options.segment_step));
  return ev;
}

}  // namespace slict::eval
