#include "slict/offline/pipeline.hpp"

#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>

#include "loop_report.hpp"
#include "mcap_output.hpp"
#include "outputs.hpp"
#include "progress.hpp"
#include "slict/io/read_ahead.hpp"
#include "slict/io/sensor_source.hpp"
#include "slict/loop/loop_corrector.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/odometry/odometry_epochs.hpp"
#include "slict/odometry/sync.hpp"

namespace slict::offline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The IMU measurement in the body frame (rotation only: a lever arm between IMU and body is not modelled,
/// so the body should be the IMU frame, the default).
ImuSample to_body(const ImuSample& s, const Pose& T_body_imu) {
  ImuSample b = s;
  b.gyro = T_body_imu.q * s.gyro;
  b.accel = T_body_imu.q * s.accel;
  return b;
}

size_t primary_scan_count(const io::SourceInfo& info, int primary) {
  for (const auto& s : info.streams) {
    if (s.kind == io::StreamKind::kLidar && s.lidar_index == primary) return s.message_count;
  }
  return 0;
}

/// A run into the folder of an earlier one replaces its outputs; the keyframe store is the one output that
/// is appended to, so the old one is removed first (checked up front, not after the whole run). Only a store an
/// earlier slict_offline wrote (its kOfflineStoreMark), intact and not open in another process, is removed; any
/// other file of that name (a map server's store, a damaged one, not a store) is left alone and reported.
Status clear_previous_keyframes(const fs::path& path) {
  const Status removed = mapping::remove_keyframe_store(path.string(), kOfflineStoreMark);
  if (!removed.ok()) return removed.error().wrap("choose another --out folder");
  return ok_status();
}

odometry::CorrectionOptions correction_options(const loop::ApplyOptions& apply) {
  odometry::CorrectionOptions o;
  o.shift = apply.window_yaw_only ? odometry::WindowShift::kYawTranslation : odometry::WindowShift::kFull;
  o.min_translation = apply.min_translation;
  o.min_rotation_deg = apply.min_rotation_deg;
  return o;
}

/// Loop closure in lock step with the odometry: the keyframes made inside Estimator::process() wait here;
/// after it returns they go to the loop closer, and its newest correction goes straight back to the odometry.
class LoopClosure final : public odometry::KeyframeSink {
 public:
  explicit LoopClosure(loop::LoopCorrector corrector) : corrector_(std::move(corrector)) {}

  void on_keyframe(const Keyframe& keyframe) override { pending_.push_back(keyframe); }

  /// After every Estimator::process() and after finish().
  Status after_process(odometry::OdometryEpochs& epochs, odometry::Estimator& estimator) {
    size_t loops = 0;
    loop::LoopResult last;
    std::optional<Correction> correction;
    while (!pending_.empty()) {
      const Keyframe keyframe = std::move(pending_.front());
      pending_.pop_front();
      SLICT_ASSIGN_OR_RETURN(loop::LoopUpdate update, corrector_.add_keyframe(keyframe));
      report_.record(update.result, corrector_.closer());
      if (!update.correction) continue;
      ++loops;
      last = std::move(update.result);
      correction = std::move(update.correction);  // carries every pose: the newest supersedes the others
    }
    if (!correction) return ok_status();
    auto applied = epochs.apply(*correction, estimator);
    if (!applied.ok()) return applied.error().wrap("loop closure: applying the correction");
    if (*applied) report_.record_applied(last, loops, **applied);
    return ok_status();
  }

  LoopReport& report() { return report_; }

 private:
  loop::LoopCorrector corrector_;
  std::deque<Keyframe> pending_;
  LoopReport report_;
};

}  // namespace

Result<OfflineSummary> run_offline(const OfflineRequest& req) {
  app::SystemOptions options;
  SLICT_RETURN_IF_ERROR(load_options_from_file(req.config_path, options, req.overrides));
  std::error_code ec;
  fs::create_directories(req.out_dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create output folder '" + req.out_dir + "': " + ec.message());
  SLICT_RETURN_IF_ERROR(clear_previous_keyframes(fs::path(req.out_dir) / "keyframes.db"));

  SLICT_ASSIGN_OR_RETURN(auto source, io::open_sensor_source(req.input, options.sensors));
  SLICT_ASSIGN_OR_RETURN(auto sync, odometry::Synchronizer::create(options.frontend.sync_options(options.sensors, false)));
  // Every keyframe stays in the odometry's map here (keyframes.max_in_map is for a live run's memory): the
  // outputs, the loop closure and the re-mapping need every cloud.
  options.odometry.keyframes.max_in_map = 0;
  SLICT_ASSIGN_OR_RETURN(auto estimator, odometry::Estimator::create(options.odometry, options.map,
                                                                     app::imu_noise(options.sensors.imu),
                                                                     options.sensors.imu.gravity));
  // Keyframes: estimator -> epochs (tagged with their odometry frame) -> loop closure.
  odometry::OdometryEpochs epochs(0, correction_options(options.loop.apply));
  estimator->set_keyframe_sink(&epochs);
  std::unique_ptr<LoopClosure> loop;
  if (options.loop.enabled) {
    SLICT_ASSIGN_OR_RETURN(auto corrector, loop::LoopCorrector::create(options.loop));
    loop = std::make_unique<LoopClosure>(std::move(corrector));
    epochs.set_downstream(loop.get());
  }
  std::unique_ptr<McapOutput> mcap;
  if (!req.mcap.empty()) {
    SLICT_ASSIGN_OR_RETURN(mcap, McapOutput::create(req.mcap, options.sensors.imu.gravity));
  }
  const size_t total = primary_scan_count(source->info(), options.sensors.primary_lidar);
  ProgressBar bar(req.max_scans ? std::min(total, req.max_scans) : total, req.progress);
  RunRecord record;
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_seconds();
  bool stop = false;
  size_t bundles = 0;  // scans handed to the estimator (some wait in its initialisation buffer)
  Status process_error;
  auto drain = [&]() -> Status {
    while (auto bundle = sync.next_bundle()) {
      if (record.first_time.ns() == 0) record.first_time = bundle->t_start;
      record.last_time = bundle->t_end;
      if (mcap) mcap->add_bundle(*bundle);
      SLICT_ASSIGN_OR_RETURN(auto reports, estimator->process(*bundle));
      if (mcap) SLICT_RETURN_IF_ERROR(mcap->add_reports(reports));
      if (loop && !reports.empty()) SLICT_RETURN_IF_ERROR(loop->after_process(epochs, *estimator));
      for (auto& r : reports) record.reports.push_back(std::move(r));
      ++bundles;
      bar.update(bundles, (record.last_time - record.first_time).seconds());
      if (req.max_scans && bundles >= req.max_scans) {
        stop = true;
        break;
      }
    }
    return ok_status();
  };
  const Pose T_body_imu = options.sensors.imu.T_body_imu;
  // The source is read (files, decompression, point decoding) on its own thread, a few events ahead.
  constexpr size_t kReadAheadEvents = 32;
  const Status read = io::read_ahead(*source, kReadAheadEvents, [&](io::SensorEvent& e) -> Result<bool> {
    if (e.is_scan()) {
      SLICT_RETURN_IF_ERROR(sync.add_lidar(static_cast<size_t>(e.scan().lidar_index), e.scan().cloud));
    } else {
      sync.add_imu(to_body(e.imu(), T_body_imu));
    }
    SLICT_RETURN_IF_ERROR(drain());
    return !stop;
  });
  SLICT_RETURN_IF_ERROR(read);
  if (!stop) {
    sync.finish();
    SLICT_RETURN_IF_ERROR(drain());
  }
  // Scans still waiting for initialisation when the data ended come out of finish().
  SLICT_ASSIGN_OR_RETURN(auto last_reports, estimator->finish());
  if (mcap) SLICT_RETURN_IF_ERROR(mcap->add_reports(last_reports));
  // Their keyframes go to the loop closer like any others (its corrections then only move keyframes).
  if (loop && !last_reports.empty()) SLICT_RETURN_IF_ERROR(loop->after_process(epochs, *estimator));
  for (auto& r : last_reports) record.reports.push_back(std::move(r));
  SLICT_RETURN_IF_ERROR(epochs.status());
  if (loop) loop->report().finish();
  bar.finish();
  record.processing_s = std::chrono::duration<double>(Clock::now() - t0).count();
  record.processing_cpu_s = process_cpu_seconds() - cpu0;
  record.sync = sync.statistics();
  record.source_stats = source->stats().to_string(source->info());
  record.epochs = &epochs;
  record.loop = loop ? &loop->report() : nullptr;
  SLICT_ASSIGN_OR_RETURN(OfflineSummary summary, write_outputs(req, options, *estimator, record));
  if (mcap) {
    SLICT_RETURN_IF_ERROR(mcap->finish(epochs.corrected_trajectory(estimator->final_states()),
                                       epochs.corrected_keyframes(estimator->keyframes()), summary.loop,
                                       estimator->map()));
  }
  return summary;
}

}  // namespace slict::offline
