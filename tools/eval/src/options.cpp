#include "slict/eval/options.hpp"

#include <string>

#include "slict/eval/figure.hpp"

namespace slict::eval {

void EvalOptions::describe(FieldVisitor& v) {
  v.choice_enum("association", association, {"time", "index", "interpolate"},
                "time: nearest reference stamp within the tolerance; index: i-th estimate with i-th reference; "
                "interpolate: at the sparser trajectory's stamps, the other interpolated there");
  v.field("tolerance", tolerance, Range::non_negative(), "largest |t_est - t_ref| of an associated pair, s");
  v.field("max_interpolation_gap", max_interpolation_gap, Range::non_negative(),
          "interpolate: largest time between the two poses interpolated between, s");
  v.choice_enum("align", align, {"none", "se3", "sim3"}, "Umeyama alignment of the estimate onto the reference");
  v.field("align_first_n", align_first_n, Range::non_negative(), "align on the first N pairs only; 0 = all");
  v.numbers("segment_lengths", segment_lengths_m, 0,
            "path lengths of the segment RPE, m; empty: KITTI's 100..800 m, scaled down for paths under 800 m");
  v.field("segment_step", segment_step, Range::closed(1, 1e9), "a segment starts at every n-th pair");
  v.field("delta_frames", delta_frames, Range::closed(1, 1e9), "per-frame RPE between pairs i and i + delta");
}

Status EvalOptions::validate() const {
  for (const double L : segment_lengths_m) {
    if (!(L > 0)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "segment_lengths: " + std::to_string(L) + " is not a positive length");
    }
  }
  if (tolerance.ns() < 0) return make_error(ErrorCode::kInvalidArgument, "tolerance: must not be negative");
  if (max_interpolation_gap.ns() < 0) {
    return make_error(ErrorCode::kInvalidArgument, "max_interpolation_gap: must not be negative");
  }
  if (segment_step < 1) return make_error(ErrorCode::kInvalidArgument, "segment_step: must be >= 1");
  if (delta_frames < 1) return make_error(ErrorCode::kInvalidArgument, "delta_frames: must be >= 1");
  if (align_first_n < 0) return make_error(ErrorCode::kInvalidArgument, "align_first_n: must be >= 0");
  return ok_status();
}

const char* to_string(AlignMode mode) {
  switch (mode) {
    case AlignMode::kNone: return "none";
    case AlignMode::kSe3: return "se3";
    case AlignMode::kSim3: return "sim3";
  }
  return "?";
}

SegmentLengthChoice choose_segment_lengths(const std::vector<double>& given, double path_length_m) {
  if (!given.empty()) return {SegmentLengths::kGiven, given};
  constexpr double kKittiLongest = 800;
  SegmentLengthChoice out{SegmentLengths::kKitti, {}};
  double step = 100;
  if (path_length_m > 0 && path_length_m < kKittiLongest) {
    out.source = SegmentLengths::kScaled;
    step = nice_floor(path_length_m / 10);
  }
  for (int k = 1; k <= 8; ++k) out.lengths_m.push_back(k * step);
  return out;
}

const char* to_string(SegmentLengths source) {
  switch (source) {
    case SegmentLengths::kGiven: return "given";
    case SegmentLengths::kKitti: return "kitti";
    case SegmentLengths::kScaled: return "scaled";
  }
  return "?";
}

const char* to_string(AssociationMode mode) {
  switch (mode) {
    case AssociationMode::kTime: return "time";
    case AssociationMode::kIndex: return "index";
    case AssociationMode::kInterpolate: break;
  }
  return "interpolate";
}

Result<AlignMode> parse_align_mode(const std::string& text) {
  if (text == "none") return AlignMode::kNone;
  if (text == "se3") return AlignMode::kSe3;
  if (text == "sim3") return AlignMode::kSim3;
  return make_error(ErrorCode::kInvalidArgument, "unknown alignment '" + text + "' (expected se3, sim3 or none)");
}

}  // namespace slict::eval
