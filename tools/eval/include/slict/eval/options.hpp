#pragma once
// What slict_eval computes and how: association, alignment, relative-error settings. Typed options
// (interfaces/options.hpp), so slict_offline can embed them in its YAML and the CLI maps flags onto them.
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::eval {

enum class AssociationMode { kTime, kIndex, kInterpolate };
enum class AlignMode { kNone, kSe3, kSim3 };

struct EvalOptions : Options {
  /// kTime: nearest reference stamp within `tolerance`, each reference used once. kIndex: i <-> i.
  /// kInterpolate: at the stamps of the sparser trajectory, the other interpolated between its poses around
  /// each when they are at most `max_interpolation_gap` apart, else its nearest within `tolerance`
  /// (associate_interpolated).
  AssociationMode association = AssociationMode::kTime;
  Duration tolerance = Duration::milliseconds(10);
  Duration max_interpolation_gap = Duration::milliseconds(200);
  /// Umeyama alignment of the estimate onto the reference (SE(3) or Sim(3)), or none.
  AlignMode align = AlignMode::kSe3;
  /// Align on the first N associated poses only; 0 = all.
  int align_first_n = 0;
  /// Path lengths (m) of the KITTI-style segment RPE. Empty: KITTI's 100, 200, ..., 800 m when the reference
  /// path is at least 800 m long, else 8 lengths scaled to it (see choose_segment_lengths).
  std::vector<double> segment_lengths_m;
  /// A segment starts at every `segment_step`-th associated pose.
  int segment_step = 1;
  /// Per-frame RPE between associated poses i and i + delta_frames.
  int delta_frames = 1;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// Where the segment lengths of an evaluation came from.
enum class SegmentLengths { kGiven, kKitti, kScaled };
struct SegmentLengthChoice {
  SegmentLengths source = SegmentLengths::kGiven;
  std::vector<double> lengths_m;
};
/// `given` when not empty; else KITTI's 100..800 m for a path of at least 800 m; else k * step, k = 1..8,
/// step the largest 1, 2 or 5 times a power of ten not above path_length_m / 10 (so the longest is at most
/// 0.8 of the path). A path of zero length gets KITTI's lengths (no segment fits).
SegmentLengthChoice choose_segment_lengths(const std::vector<double>& given, double path_length_m);

const char* to_string(AlignMode mode);
const char* to_string(SegmentLengths source);
const char* to_string(AssociationMode mode);
Result<AlignMode> parse_align_mode(const std::string& text);

}  // namespace slict::eval
