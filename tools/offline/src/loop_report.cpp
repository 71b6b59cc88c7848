#include "loop_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <regex>

#include "slict/cli/json.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/loop/acceptance.hpp"

namespace slict::offline {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double angle_deg(const Eigen::Quaterniond& q) { return lie::log_quat(q).norm() * kRadToDeg; }

const std::regex& number_pattern() {
  static const std::regex number(R"(-?\d+(\.\d+)?([eE][-+]?\d+)?)");
  return number;
}

/// The numbers of one slot of a group: the smallest and the largest, as they were written.
struct Slot {
  double lo = 0, hi = 0;
  std::string lo_text, hi_text;
  void add(double v, const std::string& text) {
    if (lo_text.empty() || v < lo) lo = v, lo_text = text;
    if (hi_text.empty() || v > hi) hi = v, hi_text = text;
  }
  std::string str() const {
    if (lo == hi) return lo_text;
    return lo_text + (lo < 0 ? " to " : "-") + hi_text;
  }
};

struct Group {
  std::vector<std::string> pieces;  // the text around the numbers (one more than slots)
  std::vector<Slot> slots;
  size_t count = 0;
};

/// Splits `reason` into the text around its numbers and the numbers.
std::pair<std::vector<std::string>, std::vector<std::string>> split_numbers(const std::string& reason) {
  std::vector<std::string> pieces, numbers;
  size_t at = 0;
  for (auto it = std::sregex_iterator(reason.begin(), reason.end(), number_pattern()); it != std::sregex_iterator();
       ++it) {
    pieces.push_back(reason.substr(at, static_cast<size_t>(it->position()) - at));
    numbers.push_back(it->str());
    at = static_cast<size_t>(it->position() + it->length());
  }
  pieces.push_back(reason.substr(at));
  return {pieces, numbers};
}

}  // namespace

std::vector<std::pair<std::string, size_t>> summarise_rejections(const std::vector<std::string>& reasons) {
  std::map<std::string, Group> groups;  // by the text with '#' for each number
  for (const std::string& r : reasons) {
    const auto [pieces, numbers] = split_numbers(r);
    std::string key = pieces.front();
    for (size_t i = 1; i < pieces.size(); ++i) key += "#" + pieces[i];
    Group& g = groups[key];
    if (g.count++ == 0) {
      g.pieces = pieces;
      g.slots.resize(numbers.size());
    }
    for (size_t i = 0; i < numbers.size(); ++i) g.slots[i].add(std::strtod(numbers[i].c_str(), nullptr), numbers[i]);
  }
  std::vector<std::pair<std::string, size_t>> out;
  for (const auto& [key, g] : groups) {
    std::string text = g.pieces.front();
    for (size_t i = 0; i < g.slots.size(); ++i) text += g.slots[i].str() + g.pieces[i + 1];
    out.emplace_back(text, g.count);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

void LoopReport::finish() {
  std::vector<std::string> reasons;
  for (const Rejection& r : rejections_) reasons.push_back(r.reason);
  summary_.rejection_reasons = summarise_rejections(reasons);
}

void LoopReport::record(const loop::LoopResult& result, const loop::LoopCloser& closer) {
  ++summary_.keyframes;
  summary_.search_s += result.search_seconds;
  if (result.searched) ++summary_.searched;
  if (!result.found) return;
  ++summary_.found;
  summary_.pose_graph_s += result.pose_graph.solve_seconds;  // 0 when no solve ran
  summary_.registrations += result.checks.size();
  if (!result.accepted) ++summary_.rejected;
  for (const loop::CandidateCheck& c : result.checks) {
    // A registration that failed the checks, or passed them and was found inconsistent with the pose graph.
    if (!c.in_graph) {
      rejections_.push_back(Rejection{result.keyframe_id, c.candidate.id, c.reason});
      continue;
    }
    ++summary_.accepted;
    LoopSummary::Loop l;
    l.query_id = result.keyframe_id;
    l.match_id = c.candidate.id;
    l.query_stamp = closer.database().entries().back().stamp;
    l.match_stamp = closer.database().at(c.candidate.index).stamp;
    l.T_match_query = c.T_candidate_query;
    l.fitness = c.icp.fitness;
    l.inlier_ratio = c.icp.inlier_ratio;
    l.translation_observability = loop::translation_observability(c.icp.information);
    summary_.loops.push_back(l);
  }
}

void LoopReport::record_applied(const loop::LoopResult& last, size_t loops, const odometry::CorrectionOutcome& outcome) {
  Applied a;
  a.keyframe_id = last.keyframe_id;
  a.loops = loops;
  a.pose_graph_iterations = last.pose_graph.iterations;
  a.pose_graph_s = last.pose_graph.solve_seconds;
  a.outcome = outcome;
  applied_.push_back(a);
  ++summary_.corrections;
  summary_.keyframes_moved += outcome.keyframes_moved;
  summary_.max_correction_m = std::max(summary_.max_correction_m, outcome.max_translation);
  summary_.max_correction_deg = std::max(summary_.max_correction_deg, outcome.max_rotation_deg);
  summary_.map_update_s += outcome.map_update_seconds;
  summary_.window_shift_s += outcome.shift_seconds;
}

nlohmann::ordered_json LoopReport::to_json(const LoopSummary& s) const {
  cli::Json reasons = cli::Json::object();
  for (const auto& [reason, n] : s.rejection_reasons) reasons[reason] = n;
  cli::Json loops = cli::Json::array();
  for (const LoopSummary::Loop& l : s.loops) {
    const Pose& T = l.T_match_query;
    loops.push_back({{"keyframe", l.query_id},
                     {"match", l.match_id},
                     {"stamp_ns", l.query_stamp.ns()},
                     {"match_stamp_ns", l.match_stamp.ns()},
                     {"distance_m", T.p.norm()},
                     // x y z qx qy qz qw, as a TUM line
                     {"T_match_query", {T.p.x(), T.p.y(), T.p.z(), T.q.x(), T.q.y(), T.q.z(), T.q.w()}},
                     {"fitness_m", l.fitness},
                     {"inlier_ratio", l.inlier_ratio},
                     {"translation_observability", l.translation_observability}});
  }
  cli::Json applied = cli::Json::array();
  for (const Applied& a : applied_) {
    applied.push_back({{"keyframe", a.keyframe_id},
                       {"loops", a.loops},
                       {"pose_graph_iterations", a.pose_graph_iterations},
                       {"pose_graph_s", a.pose_graph_s},
                       {"keyframes_moved", a.outcome.keyframes_moved},
                       {"keyframes_unchanged", a.outcome.keyframes_unchanged},
                       {"max_correction_m", a.outcome.max_translation},
                       {"max_correction_deg", a.outcome.max_rotation_deg},
                       {"reference_keyframe", a.outcome.reference_id.value_or(0)},
                       {"window_shift_deg", angle_deg(a.outcome.T_new_old.q)},
                       {"map_update_s", a.outcome.map_update_seconds},
                       {"window_shift_s", a.outcome.shift_seconds}});
  }
  cli::Json rejections = cli::Json::array();
  for (const Rejection& r : rejections_) {
    rejections.push_back({{"keyframe", r.keyframe_id}, {"candidate", r.candidate_id}, {"reason", r.reason}});
  }
  return {{"keyframes", s.keyframes},
          {"searched", s.searched},
          {"found", s.found},
          {"registrations", s.registrations},
          {"accepted", s.accepted},
          {"rejected", s.rejected},
          {"rejection_reasons", reasons},
          {"corrections", s.corrections},
          {"keyframes_moved", s.keyframes_moved},
          {"max_correction_m", s.max_correction_m},
          {"max_correction_deg", s.max_correction_deg},
          {"search_s", s.search_s},
          {"pose_graph_s", s.pose_graph_s},
          {"map_update_s", s.map_update_s},
          {"window_shift_s", s.window_shift_s},
          {"loops", loops},
          {"applied", applied},
          {"rejections", rejections}};
}

}  // namespace slict::offline
