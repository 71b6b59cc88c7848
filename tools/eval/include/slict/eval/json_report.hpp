#pragma once
// The evaluation as JSON, schema "slict_eval/1" (slict_offline embeds this object in its run report):
// {
//   "schema": "slict_eval/1",
//   "estimate":  {"path", "format", "poses"},  "reference": {"path", "format", "poses"},
//   "association": {"mode", "tolerance_s", "pairs", "unmatched_estimate", "unmatched_reference", "max_abs_dt_s",
//                   "interpolated", "max_interpolation_gap_s"},
//   "alignment": {"mode", "pairs_used", "scale", "rotation" (3x3 rows), "translation_m" [3], "rotation_ambiguous"},
//   "ate": {"translation_m": Stats, "rotation_deg": Stats, "per_axis_m": {"x"|"y"|"z": {"rmse", "mean", "max_abs"}}},
//   "rpe_frames": {"delta", "translation_m": Stats, "rotation_deg": Stats},
//   "rpe_segments": {"step", "lengths" ("given" | "kitti" | "scaled", see options.hpp), "count",
//                    "translation_pct", "rotation_deg_per_m",
//                    "per_length": [{"length_m", "count", "translation_pct", "rotation_deg_per_m"}]}
// }
// Stats = {"count", "rmse", "mean", "median", "std", "min", "max"}. Keys appear in this order; numbers are
// the shortest text that reads back to the same double; a non-finite number is written as null.
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "slict/eval/evaluation.hpp"

namespace slict::eval {

struct InputInfo {
  std::string path;
  std::string format;  // "tum" | "kitti"
};

/// The report as a JSON value (slict_offline embeds it in report.json) and as text (indented by 2).
nlohmann::ordered_json to_json_object(const Evaluation& ev, const InputInfo& estimate, const InputInfo& reference);
std::string to_json(const Evaluation& ev, const InputInfo& estimate, const InputInfo& reference);

/// A short human-readable summary (several lines).
std::string to_text(const Evaluation& ev);

}  // namespace slict::eval
