#include "outputs.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "loop_report.hpp"
#include "slict/cli/json.hpp"
#include "slict/eval/evaluation.hpp"
#include "slict/eval/json_report.hpp"
#include "slict/eval/plot.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/mapping/map_export.hpp"

namespace slict::offline {
namespace {

namespace fs = std::filesystem;

/// The estimates when each scan was processed (stamps strictly increasing).
std::vector<StampedPose> poses_of(const std::vector<odometry::NavState>& states) {
  std::vector<StampedPose> out;
  out.reserve(states.size());
  for (const auto& x : states) {
    if (!out.empty() && x.stamp <= out.back().stamp) continue;
    out.push_back(StampedPose{x.stamp, x.T_world_body()});
  }
  return out;
}

Status write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return make_error(ErrorCode::kIo, "cannot write '" + path.string() + "'");
  return ok_status();
}

cli::Json times_json(const odometry::StageTimes& t, double scale) {
  return {{"propagate", t.propagate * scale}, {"deskew", t.deskew * scale},
          {"associate", t.associate * scale}, {"solve", t.solve * scale},
          {"marginalize", t.marginalize * scale}, {"map_update", t.map_update * scale},
          {"total", t.total * scale}};
}

struct EvalNumbers {
  bool ok = false;
  double ate_se3 = 0, ate_sim3 = 0, rpe = 0;
  cli::Json json_se3, json_sim3;
};

/// keyframes.db (a store slict_remap reads), and the map: every export of mapping::write_map_exports
/// (map_points.ply, map_surfels.ply, map.vdb, map.slictmap).
Status write_map_outputs(const OfflineRequest& req, const std::vector<Keyframe>& keyframes,
                         const mapping::SurfelMap& map, const fs::path& dir) {
  SLICT_ASSIGN_OR_RETURN(auto store, mapping::KeyframeStore::open((dir / "keyframes.db").string()));
  SLICT_RETURN_IF_ERROR(store.set_meta(kOfflineStoreMark, 1));
  for (const Keyframe& kf : keyframes) SLICT_RETURN_IF_ERROR(store.put(kf, kf.T_world_body));
  if (!req.write_map) return ok_status();
  SLICT_RETURN_IF_ERROR(mapping::write_map_exports(map, dir.string()));
  return ok_status();
}

/// What the run estimated: the final trajectory and keyframes, loop-corrected when loop closure ran.
struct Estimates {
  std::vector<StampedPose> trajectory;
  std::vector<StampedPose> uncorrected;  // with loop closure only
  std::vector<Keyframe> keyframes;
};

/// map_top.png: the keyframes' points in the frame of trajectory.tum (loop-corrected), the trajectory and
/// the accepted loop edges between the keyframes they join.
Status write_map_picture(const Estimates& e, const LoopSummary& loop, const fs::path& path) {
  eval::MapPicture picture;
  std::map<uint64_t, Eigen::Vector3d> keyframe_at;
  for (const Keyframe& kf : e.keyframes) {
    keyframe_at[kf.id] = kf.T_world_body.p;
    if (!kf.cloud_body) continue;
    const Eigen::Matrix3d R = kf.T_world_body.R();
    for (const Point& p : kf.cloud_body->points) picture.points.push_back(R * p.xyz_d() + kf.T_world_body.p);
  }
  for (const StampedPose& sp : e.trajectory) picture.trajectory.push_back(sp.pose.p);
  for (const LoopSummary::Loop& l : loop.loops) {
    const auto a = keyframe_at.find(l.query_id), b = keyframe_at.find(l.match_id);
    if (a != keyframe_at.end() && b != keyframe_at.end()) picture.loop_edges.emplace_back(a->second, b->second);
  }
  picture.title = "Map, top view (" + std::to_string(e.keyframes.size()) + " keyframes)";
  return eval::write_plot(path.string(), eval::make_map_figure(picture));
}

/// The library's answer (OdometryEpochs): the same for every user of the odometry.
Estimates estimates_of(const odometry::Estimator& estimator, const RunRecord& record) {
  const odometry::OdometryEpochs& epochs = *record.epochs;
  Estimates e;
  e.trajectory = epochs.corrected_trajectory(estimator.final_states());
  if (record.loop != nullptr) e.uncorrected = epochs.uncorrected_trajectory(estimator.final_states());
  e.keyframes = epochs.corrected_keyframes(estimator.keyframes());
  return e;
}

Status write_trajectories(const odometry::Estimator& estimator, const Estimates& e, const fs::path& dir) {
  SLICT_RETURN_IF_ERROR(write_trajectory((dir / "trajectory.tum").string(), e.trajectory, TrajectoryFormat::kTum));
  SLICT_RETURN_IF_ERROR(
      write_trajectory((dir / "trajectory.kitti").string(), e.trajectory, TrajectoryFormat::kKitti));
  SLICT_RETURN_IF_ERROR(write_trajectory((dir / "odometry.tum").string(), poses_of(estimator.latest_states()),
                                             TrajectoryFormat::kTum));
  if (!e.uncorrected.empty()) {
    SLICT_RETURN_IF_ERROR(write_trajectory((dir / "trajectory_uncorrected.tum").string(), e.uncorrected,
                                               TrajectoryFormat::kTum));
  }
  std::vector<StampedPose> kf_poses;
  for (const Keyframe& kf : e.keyframes) kf_poses.push_back(StampedPose{kf.stamp, kf.T_world_body});
  return write_trajectory((dir / "keyframes.tum").string(), kf_poses, TrajectoryFormat::kTum);
}

Result<EvalNumbers> evaluate(const OfflineRequest& req, const std::vector<StampedPose>& est, const fs::path& dir) {
  EvalNumbers out;
  SLICT_ASSIGN_OR_RETURN(auto format, detect_trajectory_format(req.ground_truth));
  SLICT_ASSIGN_OR_RETURN(auto ref, read_trajectory(req.ground_truth, format));
  eval::EvalOptions se3;
  se3.align = eval::AlignMode::kSe3;
  // trajectory.tum holds the window's states, which need not fall on the reference's stamps (KITTI: the sweep's
  // start and middle, up to 5 ms from the GPS/INS stamps); between states the motion is slict's own model
  // (linear position, slerp), so the estimate is compared where the reference is.
  se3.association = eval::AssociationMode::kInterpolate;
  se3.tolerance = Duration::milliseconds(20);
  SLICT_ASSIGN_OR_RETURN(auto ev, eval::evaluate(est, ref, se3));
  eval::EvalOptions sim3 = se3;
  sim3.align = eval::AlignMode::kSim3;
  SLICT_ASSIGN_OR_RETURN(auto ev_sim3, eval::evaluate(est, ref, sim3));
  const eval::InputInfo est_info{(dir / "trajectory.tum").string(), "tum"};
  const eval::InputInfo ref_info{req.ground_truth, TrajectoryFormat::kTum == format ? "tum" : "kitti"};
  out.json_se3 = eval::to_json_object(ev, est_info, ref_info);
  out.json_sim3 = eval::to_json_object(ev_sim3, est_info, ref_info);
  SLICT_RETURN_IF_ERROR(write_text(dir / "eval.json", cli::json_text(out.json_se3, 2) + "\n"));
  SLICT_RETURN_IF_ERROR(write_text(dir / "eval_sim3.json", cli::json_text(out.json_sim3, 2) + "\n"));
  const eval::Figure fig = eval::make_figure(ev, "slict (trajectory.tum)");
  SLICT_RETURN_IF_ERROR(eval::write_plot((dir / "eval.png").string(), fig));
  SLICT_RETURN_IF_ERROR(eval::write_plot((dir / "eval.svg").string(), fig));
  out.ok = true;
  out.ate_se3 = ev.ate.translation_m.rmse;
  out.ate_sim3 = ev_sim3.ate.translation_m.rmse;
  out.rpe = ev.rpe_frames.translation_m.rmse;
  return out;
}

std::string report_json(const OfflineRequest& req, const OfflineSummary& summary, const odometry::Estimator& estimator,
                        const RunRecord& record, const EvalNumbers& ev) {
  const auto& stats = estimator.statistics();
  cli::Json j = {{"input", req.input}, {"config", req.config_path}};
  j["scans"] = summary.scans;
  j["keyframes"] = summary.keyframes;
  j["data_duration_s"] = summary.data_duration_s;
  j["processing_s"] = summary.processing_s;
  j["real_time_factor"] = summary.real_time_factor;
  j["processing_cpu_s"] = summary.processing_cpu_s;
  j["cpu_real_time_factor"] = summary.cpu_real_time_factor;
  j["static_start"] = stats.static_start;
  j["init_span_s"] = stats.init_span_s;
  j["imu_noise"] = {{"gyro_at_rest", stats.gyro_noise_at_rest},   {"accel_at_rest", stats.accel_noise_at_rest},
                    {"gyro_used", stats.gyro_noise_used},         {"accel_used", stats.accel_noise_used},
                    {"gyro_raised", stats.gyro_noise_raised},     {"accel_raised", stats.accel_noise_raised}};
  j["degenerate_scans"] = stats.degenerate_scans;
  j["imu_gap_scans"] = stats.imu_gap_scans;
  j["skipped_scans"] = stats.skipped_scans;
  const double per_scan = summary.scans ? 1000.0 / static_cast<double>(summary.scans) : 0.0;
  j["stage_ms_per_scan"] = times_json(stats.total_times, per_scan);
  j["stage_cpu_ms_per_scan"] = times_json(stats.total_cpu_times, per_scan);
  j["associations_per_depth"] = stats.associations_per_depth;
  size_t iterations = 0, factor_points = 0, associated = 0;
  for (const auto& r : record.reports) {
    iterations += static_cast<size_t>(r.solver_iterations);
    factor_points += r.factor_points;
    associated += r.associated;
  }
  const double scans = summary.scans ? static_cast<double>(summary.scans) : 1.0;
  j["solve"] = {{"iterations_per_scan", static_cast<double>(iterations) / scans},
                {"factor_points_per_scan", static_cast<double>(factor_points) / scans},
                {"associated_window_points_per_scan", static_cast<double>(associated) / scans}};
  j["synchronisation"] = record.sync.to_string();
  j["source"] = record.source_stats;
  j["loop_closure_enabled"] = record.loop != nullptr;
  if (record.loop) j["loop_closure"] = record.loop->to_json(summary.loop);
  if (!summary.eval_error.empty()) j["eval_error"] = summary.eval_error;
  if (ev.ok) {
    j["eval_se3"] = ev.json_se3;
    j["eval_sim3"] = ev.json_sim3;
  }
  return cli::json_text(j) + "\n";
}

/// scans.csv: one line per processed scan (state after the solve, solve and degeneracy figures).
Status write_scan_table(const fs::path& path, const std::vector<odometry::ScanReport>& reports) {
  std::ofstream out(path, std::ios::binary);
  out << "index,t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz,factor_points,associated,iterations,"
         "final_cost,degenerate_directions,info0,info1,info2,dx,dy,dz,keyframe\n";
  char line[1024];
  for (const odometry::ScanReport& r : reports) {
    if (r.initialising || r.skipped) continue;
    const odometry::NavState& x = r.state;
    const Eigen::Vector3d& d = r.degenerate_direction;
    const Eigen::Vector3d& info = r.translation_information;
    std::snprintf(line, sizeof line,
                  "%llu,%.6f,%.6f,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f,%.6f,%.6f,%.6f,%.3e,%.3e,%.3e,%.3e,%.3e,%.3e,%zu,%zu,%d,"
                  "%.6g,%d,%.6g,%.6g,%.6g,%.5f,%.5f,%.5f,%d\n",
                  static_cast<unsigned long long>(r.index), x.stamp.seconds(), x.p_world_body.x(), x.p_world_body.y(),
                  x.p_world_body.z(), x.q_world_body.x(), x.q_world_body.y(), x.q_world_body.z(), x.q_world_body.w(),
                  x.v_world.x(), x.v_world.y(), x.v_world.z(), x.bias_gyro.x(), x.bias_gyro.y(), x.bias_gyro.z(),
                  x.bias_accel.x(), x.bias_accel.y(), x.bias_accel.z(), r.factor_points, r.associated,
                  r.solver_iterations, r.final_cost, r.degenerate_directions, info[0], info[1], info[2], d.x(), d.y(),
                  d.z(), r.keyframe ? 1 : 0);
    out << line;
  }
  out.close();
  if (!out) return make_error(ErrorCode::kIo, "cannot write '" + path.string() + "'");
  return ok_status();
}

}  // namespace

Result<OfflineSummary> write_outputs(const OfflineRequest& req, app::SystemOptions& options,
                                     const odometry::Estimator& estimator, const RunRecord& record) {
  const fs::path dir(req.out_dir);
  const Estimates estimates = estimates_of(estimator, record);
  SLICT_RETURN_IF_ERROR(write_trajectories(estimator, estimates, dir));
  SLICT_RETURN_IF_ERROR(write_text(dir / "config_effective.yaml", options_to_yaml(options)));
  SLICT_RETURN_IF_ERROR(write_scan_table(dir / "scans.csv", record.reports));
  SLICT_RETURN_IF_ERROR(write_map_outputs(req, estimates.keyframes, estimator.map(), dir));

  OfflineSummary summary;
  summary.scans = record.reports.size();
  summary.keyframes = estimator.keyframes().size();
  summary.data_duration_s = (record.last_time - record.first_time).seconds();
  summary.processing_s = record.processing_s;
  summary.real_time_factor = summary.data_duration_s > 0 ? summary.processing_s / summary.data_duration_s : 0.0;
  summary.processing_cpu_s = record.processing_cpu_s;
  summary.cpu_real_time_factor = summary.data_duration_s > 0 ? summary.processing_cpu_s / summary.data_duration_s : 0.0;
  summary.degenerate_scans = estimator.statistics().degenerate_scans;
  summary.degeneracy_handled = options.odometry.degeneracy_remap;
  summary.initialized = estimator.statistics().initialized;
  summary.static_start = estimator.statistics().static_start;
  summary.init_span_s = estimator.statistics().init_span_s;
  {
    const auto& st = estimator.statistics();
    const auto raised = [](const char* what, double at_rest, double configured) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%s white noise measured at rest %.3g, above the configured %.3g: the measured is used",
                    what, at_rest, configured);
      return std::string(buf);
    };
    if (st.gyro_noise_raised) summary.noise_warnings.push_back(raised("gyro", st.gyro_noise_at_rest, options.sensors.imu.gyro_noise));
    if (st.accel_noise_raised) summary.noise_warnings.push_back(raised("accelerometer", st.accel_noise_at_rest, options.sensors.imu.accel_noise));
  }
  if (record.loop) summary.loop = record.loop->summary();
  SLICT_RETURN_IF_ERROR(write_map_picture(estimates, summary.loop, dir / "map_top.png"));

  EvalNumbers ev;
  if (!req.ground_truth.empty()) {
    auto evaluated = evaluate(req, estimates.trajectory, dir);
    if (!evaluated.ok()) {
      // The run's outputs are still worth having: the evaluation's failure is reported, not fatal.
      summary.eval_error = evaluated.error().to_string();
    } else {
      ev = *evaluated;
    }
    summary.evaluated = ev.ok;
    summary.ate_rmse_m = ev.ate_se3;
    summary.ate_rmse_sim3_m = ev.ate_sim3;
    summary.rpe_frame_m = ev.rpe;
  }
  summary.report_path = (dir / "report.json").string();
  SLICT_RETURN_IF_ERROR(write_text(summary.report_path, report_json(req, summary, estimator, record, ev)));
  return summary;
}

}  // namespace slict::offline
