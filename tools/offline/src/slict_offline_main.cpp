// slict_offline: runs the odometry and the surfel map on a recorded dataset.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "slict/offline/pipeline.hpp"

namespace {

constexpr const char* kUsage =
    "usage: slict_offline --config FILE --input DATASET --out DIR [--gt FILE] [--set key=value ...]\n"
    "                     [--max-scans N] [--no-map] [--no-loop] [--quiet]\n"
    "  DATASET: a ROS 1 bag, a ROS 2 bag (.db3 or MCAP, file or folder), a KITTI raw folder, or slict_sim output.\n"
    "  --gt FILE: ground truth (TUM) of the body frame: ATE and RPE go to DIR/eval.json with a plot.\n"
    "  --no-loop: no loop closure in this run (the same as --set loop.enabled=false).\n";

int fail(const std::string& msg) {
  std::fprintf(stderr, "slict_offline: %s\n", msg.c_str());
  return 1;
}

void print_loop(const slict::offline::LoopSummary& l) {
  if (!l.enabled) return;
  std::printf("loop closure: %zu keyframes searched, loops found at %zu (%zu registrations), %zu accepted, %zu rejected\n",
              l.searched, l.found, l.registrations, l.accepted, l.rejected);
  for (const auto& [reason, n] : l.rejection_reasons) std::printf("  rejected %zu x: %s\n", n, reason.c_str());
  if (l.corrections) {
    std::printf("corrections: %zu applied, %zu keyframe moves, largest %.3f m / %.3f deg; pose graph %.3f s, map update "
                "%.3f s, window shift %.4f s, loop search %.3f s in total\n",
                l.corrections, l.keyframes_moved, l.max_correction_m, l.max_correction_deg, l.pose_graph_s,
                l.map_update_s, l.window_shift_s, l.search_s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  slict::offline::OfflineRequest req;
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&](std::string& into) {
      if (i + 1 >= args.size()) return false;
      into = args[++i];
      return true;
    };
    std::string value;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--config" && next(req.config_path)) {
    } else if (a == "--input" && next(req.input)) {
    } else if (a == "--out" && next(req.out_dir)) {
    } else if (a == "--gt" && next(req.ground_truth)) {
    } else if (a == "--set" && next(value)) {
      auto o = slict::OptionOverride::parse(value);
      if (!o.ok()) return fail(o.error().message);
      req.overrides.push_back(*o);
    } else if (a == "--max-scans" && next(value)) {
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || n <= 0) return fail("--max-scans needs a positive integer, got '" + value + "'");
      req.max_scans = static_cast<size_t>(n);
    } else if (a == "--no-loop") {
      req.overrides.push_back(*slict::OptionOverride::parse("loop.enabled=false"));
    } else if (a == "--no-map") {
      req.write_map = false;
    } else if (a == "--quiet") {
      req.progress = false;
    } else {
      std::fprintf(stderr, "slict_offline: unknown or incomplete argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (req.config_path.empty() || req.input.empty() || req.out_dir.empty()) {
    std::fprintf(stderr, "slict_offline: --config, --input and --out are required\n%s", kUsage);
    return 2;
  }
  auto summary = slict::offline::run_offline(req);
  if (!summary.ok()) return fail(summary.error().to_string());
  const auto& s = *summary;
  std::printf("scans %zu, keyframes %zu, data %.1f s, processing %.1f s, real-time factor %.3f (CPU %.1f s, %.3f)\n",
              s.scans, s.keyframes, s.data_duration_s, s.processing_s, s.real_time_factor, s.processing_cpu_s,
              s.cpu_real_time_factor);
  if (s.initialized) {
    std::printf("%s start, initialised from %.2f s of IMU\n", s.static_start ? "static" : "moving", s.init_span_s);
  } else {
    std::printf("not initialised: no scan had IMU data\n");
  }
  if (s.degenerate_scans) {
    std::printf("degenerate geometry in %zu scans (%s)\n", s.degenerate_scans,
                s.degeneracy_handled ? "the IMU carried those directions" : "reported only: odometry.degeneracy_remap is off");
  }
  print_loop(s.loop);
  if (s.evaluated) {
    std::printf("ATE %.4f m (SE(3) aligned), %.4f m (Sim(3)); per-frame RPE %.4f m%s\n", s.ate_rmse_m,
                s.ate_rmse_sim3_m, s.rpe_frame_m, s.loop.enabled ? " (loop-corrected trajectory)" : "");
  }
  if (!s.eval_error.empty()) std::printf("evaluation failed: %s\n", s.eval_error.c_str());
  std::printf("report: %s\n", s.report_path.c_str());
  return 0;
}
