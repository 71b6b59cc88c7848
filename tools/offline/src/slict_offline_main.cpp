// slict_offline: runs the odometry and the surfel map on a recorded dataset.
#include <cstdio>

#include "slict/cli/cli.hpp"
#include "slict/offline/pipeline.hpp"

namespace {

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
  CLI::App app{"slict_offline: runs the odometry, its surfel map and loop closure on a recorded dataset", "slict_offline"};
  slict::cli::configure(app);
  app.add_option("--config", req.config_path, "slict configuration (YAML; config/README.md lists every key)")
      ->required()
      ->type_name("FILE");
  app.add_option("--input", req.input,
                 "a ROS 1 bag, a ROS 2 bag (.db3 or MCAP, file or folder), a KITTI raw folder, or slict_sim output")
      ->required()
      ->type_name("DATASET");
  app.add_option("--out", req.out_dir, "output folder (tools/offline/README.md lists what it holds)")
      ->required()
      ->type_name("DIR");
  app.add_option("--gt", req.ground_truth,
                 "ground truth (TUM) of the body frame: ATE and RPE go to DIR/eval.json with a plot")
      ->type_name("FILE");
  slict::cli::add_set(app, req.overrides, "override one key: --set odometry.max_iterations=8 (repeatable)");
  app.add_option("--max-scans", req.max_scans, "stop after N scans")->check(CLI::PositiveNumber);
  app.add_option("--mcap", req.mcap,
                 "also write the run as MCAP (ROS 2 messages: odometry, path, tf, deskewed scans, keyframes, loop "
                 "edges, the final surfel map) for Foxglove Studio or ros2 bag")
      ->type_name("FILE");
  bool no_loop = false;
  app.add_flag("--no-loop", no_loop, "no loop closure in this run (the same as --set loop.enabled=false)");
  app.add_flag_callback("--no-map", [&req] { req.write_map = false; }, "no map exports (PLY, VDB, native)");
  app.add_flag_callback("--quiet", [&req] { req.progress = false; }, "no progress bar");
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  if (no_loop) req.overrides.push_back(*slict::OptionOverride::parse("loop.enabled=false"));
  auto summary = slict::offline::run_offline(req);
  if (!summary.ok()) return slict::cli::fail("slict_offline", summary.error().to_string());
  const auto& s = *summary;
  std::printf("scans %zu, keyframes %zu, data %.1f s, processing %.1f s, real-time factor %.3f (CPU %.1f s, %.3f)\n",
              s.scans, s.keyframes, s.data_duration_s, s.processing_s, s.real_time_factor, s.processing_cpu_s,
              s.cpu_real_time_factor);
  if (s.initialized) {
    std::printf("%s start, initialised from %.2f s of IMU\n", s.static_start ? "static" : "moving", s.init_span_s);
    for (const std::string& w : s.noise_warnings) std::printf("warning: %s\n", w.c_str());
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
  return slict::cli::kExitOk;
}
