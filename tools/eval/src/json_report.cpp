#include "slict/eval/json_report.hpp"

#include <sstream>

#include "slict/cli/json.hpp"

namespace slict::eval {
namespace {

using cli::Json;

Json stats_json(const Stats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

Json input_json(const InputInfo& info, size_t poses) {
  return {{"path", info.path}, {"format", info.format}, {"poses", poses}};
}

Json association_json(const Evaluation& ev) {
  return {{"mode", to_string(ev.options.association)},
          {"tolerance_s", ev.options.tolerance.seconds()},
          {"pairs", ev.association.pairs.size()},
          {"unmatched_estimate", ev.association.unmatched_est},
          {"unmatched_reference", ev.association.unmatched_ref},
          {"max_abs_dt_s", ev.association.max_abs_dt.seconds()},
          {"interpolated", ev.association.interpolated},
          {"max_interpolation_gap_s", ev.options.max_interpolation_gap.seconds()}};
}

Json alignment_json(const Evaluation& ev) {
  const Similarity& S = ev.alignment.S_ref_est;
  Json rotation = Json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({S.R(r, 0), S.R(r, 1), S.R(r, 2)});
  return {{"mode", to_string(ev.options.align)},
          {"pairs_used", ev.options.align == AlignMode::kNone ? size_t{0} : ev.alignment_pairs},
          {"scale", S.scale},
          {"rotation", rotation},
          {"translation_m", {S.t(0), S.t(1), S.t(2)}},
          {"rotation_ambiguous", ev.alignment.rotation_ambiguous}};
}

Json ate_json(const AteResult& ate) {
  Json per_axis = Json::object();
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    per_axis[names[k]] = {{"rmse", ate.axis_m[k].rmse}, {"mean", ate.axis_m[k].mean}, {"max_abs", ate.axis_m[k].max_abs}};
  }
  return {{"translation_m", stats_json(ate.translation_m)},
          {"rotation_deg", stats_json(ate.rotation_deg)},
          {"per_axis_m", per_axis}};
}

Json rpe_frames_json(const Evaluation& ev) {
  return {{"delta", ev.rpe_frames.delta},
          {"translation_m", stats_json(ev.rpe_frames.translation_m)},
          {"rotation_deg", stats_json(ev.rpe_frames.rotation_deg)}};
}

Json rpe_segments_json(const Evaluation& ev) {
  const SegmentRpeResult& seg = ev.rpe_segments;
  Json per_length = Json::array();
  for (const SegmentRpe& s : seg.per_length) {
    per_length.push_back({{"length_m", s.length_m},
                          {"count", s.count},
                          {"translation_pct", s.translation_pct},
                          {"rotation_deg_per_m", s.rotation_deg_per_m}});
  }
  return {{"step", ev.options.segment_step},
          {"lengths", to_string(ev.segment_lengths)},
          {"count", seg.count},
          {"translation_pct", seg.translation_pct},
          {"rotation_deg_per_m", seg.rotation_deg_per_m},
          {"per_length", per_length}};
}

}  // namespace

nlohmann::ordered_json to_json_object(const Evaluation& ev, const InputInfo& estimate, const InputInfo& reference) {
  return {{"schema", "slict_eval/1"},
          {"estimate", input_json(estimate, ev.est_poses)},
          {"reference", input_json(reference, ev.ref_poses)},
          {"association", association_json(ev)},
          {"alignment", alignment_json(ev)},
          {"ate", ate_json(ev.ate)},
          {"rpe_frames", rpe_frames_json(ev)},
          {"rpe_segments", rpe_segments_json(ev)}};
}

std::string to_json(const Evaluation& ev, const InputInfo& estimate, const InputInfo& reference) {
  return cli::json_text(to_json_object(ev, estimate, reference), 2) + "\n";
}

std::string to_text(const Evaluation& ev) {
  std::ostringstream os;
  os.precision(6);
  const Stats& t = ev.ate.translation_m;
  os << "pairs " << ev.association.pairs.size() << " of " << ev.est_poses << " estimate / " << ev.ref_poses
     << " reference poses (max |dt| " << ev.association.max_abs_dt.seconds() << " s)\n";
  os << "alignment " << to_string(ev.options.align) << " on " << ev.alignment_pairs << " pairs, scale "
     << ev.alignment.S_ref_est.scale << (ev.alignment.rotation_ambiguous ? " (rotation ambiguous)" : "") << "\n";
  os << "ATE translation m: rmse " << t.rmse << " mean " << t.mean << " median " << t.median << " std " << t.std
     << " max " << t.max << "\n";
  os << "ATE rotation deg:  rmse " << ev.ate.rotation_deg.rmse << " mean " << ev.ate.rotation_deg.mean << " max "
     << ev.ate.rotation_deg.max << "\n";
  os << "ATE per axis rmse m: x " << ev.ate.axis_m[0].rmse << " y " << ev.ate.axis_m[1].rmse << " z "
     << ev.ate.axis_m[2].rmse << "\n";
  os << "RPE delta " << ev.rpe_frames.delta << " frames: translation rmse " << ev.rpe_frames.translation_m.rmse
     << " m, rotation rmse " << ev.rpe_frames.rotation_deg.rmse << " deg\n";
  os << "RPE segments (" << ev.rpe_segments.count << "): " << ev.rpe_segments.translation_pct << " %, "
     << ev.rpe_segments.rotation_deg_per_m << " deg/m\n";
  for (const SegmentRpe& s : ev.rpe_segments.per_length) {
    if (s.count > 0) {
      os << "  " << s.length_m << " m (" << s.count << "): " << s.translation_pct << " %, " << s.rotation_deg_per_m
         << " deg/m\n";
    }
  }
  return os.str();
}

}  // namespace slict::eval
