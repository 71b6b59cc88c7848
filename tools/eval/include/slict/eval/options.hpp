#pragma once
// What slict_eval computes and how: association, alignment, relative-error settings. Typed options
// (interfaces/options.hpp), so slict_offline can embed them in its YAML and the CLI maps flags onto them.
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::eval {

enum class AssociationMode { kTime, kIndex };
enum class AlignMode { kNone, kSe3, kSim3 };

struct EvalOptions : Options {
  /// kTime: nearest reference stamp within `tolerance`, each reference used once. kIndex: i <-> i.
  AssociationMode association = AssociationMode::kTime;
  Duration tolerance = Duration::milliseconds(10);
  /// Umeyama alignment of the estimate onto the reference (SE(3) or Sim(3)), or none.
  AlignMode align = AlignMode::kSe3;
  /// Align on the first N associated poses only; 0 = all.
  int align_first_n = 0;
  /// Path lengths (m) of the KITTI-style segment RPE.
  std::vector<double> segment_lengths_m = {10, 20, 30, 40, 50, 60, 70, 80};
  /// A segment starts at every `segment_step`-th associated pose.
  int segment_step = 1;
  /// Per-frame RPE between associated poses i and i + delta_frames.
  int delta_frames = 1;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

const char* to_string(AlignMode mode);
const char* to_string(AssociationMode mode);
Result<AlignMode> parse_align_mode(const std::string& text);

}  // namespace slict::eval
