#include "slict/odometry/odometry_component.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>

#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/publish_queue.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/msgs/cloud_decode.hpp"
#include "slict/odometry/odometry_epochs.hpp"
#include "clock_steps.hpp"
#include "publication_order.hpp"
#include "resend_policy.hpp"
#include "sensor_merge.hpp"

namespace slict::odometry {
namespace {

/// The IMU measurement in the body frame (rotation only, as slict_offline: the body should be the IMU frame).
ImuSample imu_in_body(const ImuSample& s, const Pose& T_body_imu) {
  ImuSample b = s;
  b.gyro = T_body_imu.q * s.gyro;
  b.accel = T_body_imu.q * s.accel;
  return b;
}

/// The acknowledgers (bits 1 << dds::Acknowledger) a keyframe waits for under delivery.acknowledged_by.
uint8_t owed_acks(AcknowledgedBy by) {
  constexpr uint8_t kMap = 1u << static_cast<unsigned>(dds::Acknowledger::kMapServer);
  constexpr uint8_t kLoop = 1u << static_cast<unsigned>(dds::Acknowledger::kLoopServer);
  switch (by) {
    case AcknowledgedBy::kMapServer:
      return kMap;
    case AcknowledgedBy::kLoopServer:
      return kLoop;
    case AcknowledgedBy::kBoth:
      return kMap | kLoop;
  }
  return kMap;
}

/// Collects the tagged keyframes OdometryEpochs forwards while Estimator::process() runs.
class KeyframeCollector final : public KeyframeSink {
 public:
  void on_keyframe(const Keyframe& keyframe) override { pending.push_back(keyframe); }
  std::vector<Keyframe> pending;
};

}  // namespace

struct OdometryComponent::Impl {
  OdometryComponentOptions options;
  std::shared_ptr<dds::Participant> participant;
  std::optional<Synchronizer> sync;
  std::unique_ptr<Estimator> estimator;
  OdometryEpochs epochs;
  KeyframeCollector collector;

  std::vector<dds::Reader<dds::PointCloud2Dds>> lidars;
  dds::Reader<dds::ImuDds> imu;
  std::vector<std::pair<std::string, uint32_t>> sensor_publishers;  // topic, matched publishers last reported
  dds::Reader<dds::CorrectionDds> corrections;
  dds::Writer<dds::OdometryDds> odometry_writer;
  dds::Writer<dds::TFMessageDds> tf_writer;
  dds::Writer<dds::PathDds> path_writer;
  std::shared_ptr<dds::Writer<dds::KeyframeDds>> keyframe_writer;
  std::unique_ptr<dds::PublishQueue> keyframe_queue;
  dds::Reader<dds::KeyframeAckDds> acks;

  /// A keyframe published and not yet acknowledged (delivery.keep_until_acknowledged).
  struct Unacknowledged {
    std::shared_ptr<dds::KeyframeView> view;
    std::shared_ptr<std::atomic<bool>> queued;  // a publication of it waits in keyframe_queue
    detail::Publications pub;                    // when it was sent; acknowledgers still owed (owed_acks bits)
    size_t bytes = 0;                            // its cloud's
  };
  std::map<uint64_t, Unacknowledged> waiting;  // by keyframe id; executor thread (and finish())
  detail::AckOrder ack_order;                  // resend_policy.hpp
  uint32_t readers_matched = 0;                // the keyframe writer's matches (total) at the last resend()
  size_t waiting_bytes = 0;                    // of the waiting keyframes' clouds
  std::optional<TrajectoryStream> trajectory;  // options.trajectory_path

  std::unique_ptr<detail::SensorMerge> merge;
  std::unique_ptr<detail::ClockSteps<detail::SensorEvent>> clock;  // ahead of the merge: clock steps taken out
  std::unique_ptr<detail::PublicationOrder<detail::SensorEvent>> taken_order;  // one take_all()'s samples
  dds::Executor* executor = nullptr;
  Eigen::Vector3d last_gyro_body = Eigen::Vector3d::Zero();
  std::vector<std::optional<Time>> fed_scan;  // per lidar: the newest scan stamp passed to the synchroniser
  std::optional<Time> fed_first_imu, fed_imu;  // the first and the newest IMU stamp passed to the synchroniser
  uint64_t imu_clock_steps = 0;                // the IMU's clock steps taken so far
  std::vector<uint64_t> imu_steps_at_scan;     // per lidar: imu_clock_steps when its newest scan was fed
  bool finished = false;

  mutable std::mutex mutex;  // stats (read from other threads)
  OdometryComponentStats stats;

  explicit Impl(OdometryComponentOptions o)
      : options(std::move(o)), epochs(options.robot_id, options.correction) {}

  std::string topic(const std::string& name) const { return dds::ros_topic(options.ns + "/" + name); }

  void count(uint64_t OdometryComponentStats::*field, const std::string& error = "") {
    std::lock_guard<std::mutex> lock(mutex);
    ++(stats.*field);
    if (!error.empty()) {
      if (stats.first_error.empty()) stats.first_error = error;
      stats.last_error = error;
    }
  }

  void on_cloud(size_t index, const dds::PointCloud2Dds& m, int64_t source_ns) {
    count(&OdometryComponentStats::clouds);
    const LidarOptions& lo = options.sensors.lidars[index];
    auto decoded = msgs::decode_cloud(dds::layout_of(m), dds::cloud_bytes(m), lo, static_cast<uint8_t>(index));
    if (!decoded.ok()) {
      count(&OdometryComponentStats::bad_clouds, lo.topic + ": " + decoded.error().message);
      return;
    }
    const Time stamp = decoded->cloud.stamp;
    detail::SensorEvent e;
    e.delivery = stamp + (decoded->cloud.empty() ? Duration() : decoded->stats.time_max);
    e.priority = 1 + static_cast<int>(index);
    e.lidar = index;
    e.data = std::move(decoded->cloud);
    taken_order->add(1 + index, std::move(e), stamp, source_ns);
  }

  void on_imu(const dds::ImuDds& m, int64_t source_ns) {
    count(&OdometryComponentStats::imu);
    auto sample = msgs::decode_imu_sample(dds::from_dds(m), options.sensors.imu);
    if (!sample.ok()) {
      count(&OdometryComponentStats::bad_imu, options.sensors.imu.topic + ": " + sample.error().message);
      return;
    }
    detail::SensorEvent e;
    e.delivery = sample->stamp;
    e.priority = 0;
    e.data = imu_in_body(*sample, options.sensors.imu.T_body_imu);
    taken_order->add(0, std::move(e), sample->stamp, source_ns);
  }

  const std::string& topic_of(size_t stream) const {
    return stream == 0 ? options.sensors.imu.topic : options.sensors.lidars[stream - 1].topic;
  }

  /// Through ClockSteps (the stream's clock steps taken out: its stamps on the stream's internal timeline),
  /// then into the merge; each step counted (a clock step) or named (a gap, counted where gaps are).
  void step_clock(detail::SensorEvent e, Time stamp) {
    const auto stream = static_cast<size_t>(e.priority);
    clock->add(stream, std::move(e), stamp, restamp, [this](detail::SensorEvent ev) { pass_on(std::move(ev)); },
               [this](const ClockStep& st) { report_step(st); });
  }
  using ClockStep = detail::ClockSteps<detail::SensorEvent>::Step;
  static void restamp(detail::SensorEvent& ev, Time internal) {
    if (auto* cloud = std::get_if<PointCloud>(&ev.data)) {
      ev.delivery = ev.delivery + (internal - cloud->stamp);
      cloud->stamp = internal;
    } else {
      std::get<ImuSample>(ev.data).stamp = internal;
      ev.delivery = internal;
    }
  }
  void pass_on(detail::SensorEvent ev) {
    const auto s = static_cast<size_t>(ev.priority);
    const Time own = s == 0 ? std::get<ImuSample>(ev.data).stamp : std::get<PointCloud>(ev.data).stamp;
    admit(std::move(ev), own, topic_of(s),
          s == 0 ? &OdometryComponentStats::out_of_order_imu : &OdometryComponentStats::out_of_order_clouds);
  }
  /// options.on_sensor_publishers for every sensor reader whose matched publishers changed (the lidars', then
  /// the IMU's: the order of sensor_publishers).
  void check_sensor_publishers() {
    for (size_t i = 0; i < sensor_publishers.size(); ++i) {
      const uint32_t now = i < lidars.size() ? lidars[i].matched() : imu.matched();
      if (now == sensor_publishers[i].second) continue;
      sensor_publishers[i].second = now;
      options.on_sensor_publishers(sensor_publishers[i].first, now);
    }
  }

  void report_step(const ClockStep& st) {
    using Kind = detail::ClockSteps<detail::SensorEvent>::Kind;
    if (st.kind == Kind::kGap) return;  // the synchroniser counts IMU gaps, note_lidar_gap lidar gaps
    if (st.kind == Kind::kStray) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        (st.stream == 0 ? stats.stray_imu : stats.stray_clouds) += st.dropped - 1;  // count() adds the last one
      }
      count(st.stream == 0 ? &OdometryComponentStats::stray_imu : &OdometryComponentStats::stray_clouds,
            topic_of(st.stream) + ": " + std::to_string(st.dropped) + " sample(s) stamped " +
                std::to_string(st.step.seconds()) +
                " s off the stream's clock, which the other streams' samples showed: dropped (a second publisher on "
                "the topic with its own clock, or a wild stamp)");
      return;
    }
    if (st.stream == 0) ++imu_clock_steps;
    count(&OdometryComponentStats::clock_jumps,
          topic_of(st.stream) + ": stamps jumped " + std::to_string(st.step.seconds()) +
              " s, a clock step: taken out (" + std::to_string(st.offset.seconds()) +
              " s off its stamps from here; what the odometry publishes keeps the stamps as received)");
  }
  /// The stamp as received of an internal stamp of the primary lidar (the scans' timeline): what is published.
  Time received(Time internal) const { return clock->received(1 + static_cast<size_t>(options.sensors.primary_lidar), internal); }

  /// Into the merge (SensorMerge: delivery order across streams), then whatever may go on to the synchroniser.
  void admit(detail::SensorEvent e, Time stamp, const std::string& topic, uint64_t OdometryComponentStats::*out_of_order) {
    switch (merge->add(e, stamp)) {
      case detail::SensorMerge::Admit::kQueued:
        break;
      case detail::SensorMerge::Admit::kDuplicate:
        count(e.priority == 0 ? &OdometryComponentStats::duplicate_imu : &OdometryComponentStats::duplicate_clouds,
              topic + ": a second sample stamped " + stamp.to_string() + " (dropped)");
        return;
      case detail::SensorMerge::Admit::kOutOfOrder:
        count(out_of_order, topic + ": sample stamped " + stamp.to_string() + " arrived after a later one (reordered)");
        break;
      case detail::SensorMerge::Admit::kLate:
        count(out_of_order, topic + ": sample stamped " + stamp.to_string() +
                                " arrived after later data of another stream went on (passed on late)");
        feed(e);
        return;
    }
  }

  /// A lidar's pause: a scan more than 2.5 sweep periods after the previous one of its lidar (two scans or more
  /// missing), in the merge's order, so that a reordered scan is no gap (one released after its successor
  /// leaves a step of two periods).
  void note_lidar_gap(size_t lidar, Time stamp) {
    if (fed_scan.size() <= lidar) fed_scan.resize(lidar + 1);
    std::optional<Time>& last = fed_scan[lidar];
    const LidarOptions& lo = options.sensors.lidars[lidar];
    if (last && stamp - *last > lo.sweep_period * 5 / 2) {
      count(&OdometryComponentStats::lidar_gaps, lo.topic + ": no scan for " + std::to_string((stamp - *last).seconds()) +
                                                     " s before the one stamped " + stamp.to_string());
    }
    if (!last || stamp > *last) last = stamp;
    if (imu_steps_at_scan.size() <= lidar) imu_steps_at_scan.resize(lidar + 1, 0);
    imu_steps_at_scan[lidar] = imu_clock_steps;
  }

  /// A lidar that stopped for good: at the end, the IMU's data went on more than 2.5 sweep periods after the
  /// lidar's last scan (or the lidar gave none at all while the IMU gave that much). No later scan shows such a
  /// pause, so finish() counts it here, once per lidar.
  /// When the IMU's clock stepped after the lidar's last scan, the lidar may have stopped or merely not shown
  /// the step (another publisher on the IMU topic, with its own clock, going on after the data ended looks
  /// like that): not counted.
  void note_lidar_silence_at_end() {
    if (!fed_imu) return;
    const size_t n = options.sensors.lidars.size();
    fed_scan.resize(std::max(fed_scan.size(), n));
    imu_steps_at_scan.resize(std::max(imu_steps_at_scan.size(), n), 0);
    for (size_t l = 0; l < n; ++l) {
      const LidarOptions& lo = options.sensors.lidars[l];
      const std::optional<Time>& last = fed_scan[l];
      if (imu_steps_at_scan[l] != imu_clock_steps) continue;
      if (last && *fed_imu - *last > lo.sweep_period * 5 / 2) {
        count(&OdometryComponentStats::lidar_gaps, lo.topic + ": no scan for " + std::to_string((*fed_imu - *last).seconds()) +
                                                       " s after the one stamped " + last->to_string() +
                                                       " to the end of the IMU data (the lidar stopped)");
      } else if (!last && fed_first_imu && *fed_imu - *fed_first_imu > lo.sweep_period * 5 / 2) {
        count(&OdometryComponentStats::lidar_gaps, lo.topic + ": no scan at all in " +
                                                       std::to_string((*fed_imu - *fed_first_imu).seconds()) + " s of IMU data");
      }
    }
  }

  /// One turn of the sensor handler: everything the sensor readers hold now goes into the merge (so that the
  /// merge's window sees transport lag only, never a backlog left in a reader), then a bounded number of events
  /// go on to the synchroniser; if more may go, the next turn is posted, and the executor can stop in between.
  void sensor_turn() {
    take_all();
    if (release(false, kEventsPerTurn)) executor->post([this] { sensor_turn(); });
  }
  static constexpr size_t kEventsPerTurn = 400;

  /// What the readers hold now, into ClockSteps in the order it was published (publication_order.hpp).
  void take_all() {
    for (size_t i = 0; i < lidars.size(); ++i) {
      lidars[i].take([this, i](const dds::PointCloud2Dds& msg, const dds_sample_info_t& info) {
        on_cloud(i, msg, info.source_timestamp);
      });
    }
    imu.take([this](const dds::ImuDds& msg, const dds_sample_info_t& info) { on_imu(msg, info.source_timestamp); });
    taken_order->release([this](detail::SensorEvent e, Time stamp) { step_clock(std::move(e), stamp); });
  }

  bool release(bool flush, size_t max = SIZE_MAX) {
    return merge->release([this](detail::SensorEvent& ev) { feed(ev); }, flush, max);
  }

  void feed(detail::SensorEvent& e) {
    if (auto* cloud = std::get_if<PointCloud>(&e.data)) {
      note_lidar_gap(e.lidar, cloud->stamp);
      const Status s = sync->add_lidar(e.lidar, *cloud);
      if (!s.ok()) count(&OdometryComponentStats::bad_clouds, options.sensors.lidars[e.lidar].topic + ": " + s.error().message);
    } else {
      const ImuSample& body = std::get<ImuSample>(e.data);
      last_gyro_body = body.gyro;
      if (!fed_first_imu) fed_first_imu = body.stamp;
      if (!fed_imu || body.stamp > *fed_imu) fed_imu = body.stamp;
      sync->add_imu(body);
    }
    drain();
  }

  /// Every correction waiting in the reader, of this robot only the newest (interfaces/correction.hpp: each
  /// carries the whole state; applying each in turn moved the keyframes of the map once per correction). The
  /// others are counted superseded.
  void on_corrections() {
    std::vector<Correction> mine;
    corrections.take([&](const dds::CorrectionDds& m) {
      auto c = dds::from_dds(m);
      if (!c.ok()) {
        count(&OdometryComponentStats::corrections_bad, "correction: " + c.error().message);
      } else if (c->robot_id != options.robot_id) {
        count(&OdometryComponentStats::corrections_other_robot);
      } else {
        mine.push_back(std::move(*c));
      }
    });
    const std::vector<size_t> newest = newest_per_robot(mine);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.corrections_superseded += mine.size() - newest.size();
    }
    for (size_t i : newest) on_correction(mine[i]);
  }

  void on_correction(const Correction& c) {
    auto applied = epochs.apply(c, *estimator);
    if (!applied.ok()) {
      count(&OdometryComponentStats::corrections_bad, "correction " + std::to_string(c.sequence) + ": " +
                                                           applied.error().message);
      return;
    }
    if (!applied->has_value()) {
      count(&OdometryComponentStats::corrections_stale);
      return;
    }
    count(&OdometryComponentStats::corrections_applied);
    publish_path();
  }

  void drain() {
    struct CopyCounts {  // the synchroniser's and the estimator's counts into stats, however drain() returns
      Impl& m;
      ~CopyCounts() {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.stats.sync = m.sync->statistics();
        const EstimatorStatistics& e = m.estimator->statistics();
        m.stats.skipped_scans = e.skipped_scans;
        m.stats.gyro_noise_raised_to = e.gyro_noise_raised ? e.gyro_noise_used : 0.0;
        m.stats.accel_noise_raised_to = e.accel_noise_raised ? e.accel_noise_used : 0.0;
      }
    } copy_counts{*this};
    while (auto bundle = sync->next_bundle()) {
      auto reports = estimator->process(*bundle);
      if (!reports.ok()) {
        std::lock_guard<std::mutex> lock(mutex);
        stats.last_error = "odometry: " + reports.error().message;
        continue;
      }
      publish(*reports);
    }
  }

  void publish(const std::vector<ScanReport>& reports) {
    for (const ScanReport& r : reports) {
      if (r.skipped) continue;  // no state: counted (skipped_scans), nothing to publish
      const Pose T = r.state.T_world_body();
      const Time stamp = received(r.state.stamp);
      const dds::OdometryView odom(stamp, T, r.state.v_world, last_gyro_body - r.state.bias_gyro,
                                   options.odom_frame, options.body_frame);
      (void)odometry_writer.write(odom.msg);  // keep-last: a slow reader gets the newest
      const dds::TransformView tf(stamp, T, options.odom_frame, options.body_frame);
      (void)tf_writer.write(tf.msg);
      Status written = ok_status();
      if (trajectory) written = trajectory->append(StampedPose{stamp, T});
      std::lock_guard<std::mutex> lock(mutex);
      if (!written.ok()) {
        ++stats.trajectory_errors;
        if (stats.trajectory_error.empty()) stats.trajectory_error = written.error().message;
        stats.last_error = written.error().message;
        if (stats.first_error.empty()) stats.first_error = stats.last_error;
      }
      ++stats.scans;
      if (r.degenerate) ++stats.degenerate_scans;
      stats.keyframes_evicted = estimator->statistics().keyframes_evicted;
    }
    estimator->forget_states();  // published (and written): an hour would otherwise keep 72000 states
    if (collector.pending.empty()) return;
    for (const Keyframe& kf : collector.pending) queue_keyframe(kf);
    collector.pending.clear();
    publish_path();
  }

  void queue_keyframe(Keyframe kf) {
    if (const Duration shift = received(kf.stamp) - kf.stamp; shift != Duration()) {  // after a clock step
      kf.stamp = kf.stamp + shift;
      if (kf.cloud_body) {
        auto cloud = std::make_shared<PointCloud>(*kf.cloud_body);
        cloud->stamp = cloud->stamp + shift;
        kf.cloud_body = std::move(cloud);
      }
    }
    auto view = dds::KeyframeView::create(kf, options.odom_frame, options.keyframe_encoding);
    if (!view.ok()) {
      count(&OdometryComponentStats::unpublishable_keyframes, "keyframe: " + view.error().message);
      return;
    }
    count(&OdometryComponentStats::keyframes);
    Unacknowledged u{std::shared_ptr<dds::KeyframeView>(std::move(*view)), std::make_shared<std::atomic<bool>>(false), {}};
    u.pub.owed = owed_acks(options.delivery.acknowledged_by);
    u.bytes = u.view->cloud.data.size();
    send(u);
    u.pub.first_sent = u.pub.sent;
    if (!options.delivery.keep_until_acknowledged) return;
    waiting_bytes += u.bytes;
    waiting.emplace(kf.id, std::move(u));
    std::lock_guard<std::mutex> lock(mutex);
    const size_t max_bytes = static_cast<size_t>(options.delivery.max_unacknowledged_mb) << 20;
    while (waiting.size() > 1 && (waiting.size() > static_cast<size_t>(options.delivery.max_unacknowledged) ||
                                  waiting_bytes > max_bytes)) {
      const auto oldest = waiting.begin();
      stats.last_error = "keyframe " + std::to_string(oldest->first) + " dropped unacknowledged: more than " +
                         (waiting_bytes > max_bytes
                              ? "delivery.max_unacknowledged_mb (" + std::to_string(options.delivery.max_unacknowledged_mb) + " MiB)"
                              : "delivery.max_unacknowledged (" + std::to_string(options.delivery.max_unacknowledged) + ")") +
                         " waited";
      if (stats.first_error.empty()) stats.first_error = stats.last_error;
      waiting_bytes -= oldest->second.bytes;
      waiting.erase(oldest);
      ++stats.keyframes_lost;
    }
    stats.keyframes_unacknowledged = waiting.size();
    stats.max_unacknowledged = std::max<uint64_t>(stats.max_unacknowledged, waiting.size());
  }

  void send(Unacknowledged& u) {
    u.pub.sent = std::chrono::steady_clock::now();
    u.queued->store(true);
    auto writer = keyframe_writer;
    keyframe_queue->push([writer, view = u.view, queued = u.queued]() {
      Status s = writer->write(view->msg);
      if (s.ok()) queued->store(false);
      return s;
    });
  }

  /// An acknowledgement from a server the keyframe waits for; the keyframe is forgotten once every one of
  /// delivery.acknowledged_by has acknowledged it. Others (another robot's, a server not waited for, a copy's
  /// acknowledgement, a dropped keyframe's) change nothing.
  void on_ack(const dds::KeyframeAckDds& a) {
    if (a.robot_id != options.robot_id || a.acknowledger >= 8) return;
    const auto bit = static_cast<uint8_t>(1u << a.acknowledger);
    ack_order.heard_from(a.acknowledger, std::chrono::steady_clock::now());
    const auto it = waiting.find(a.keyframe_id);
    if (it == waiting.end()) return;
    detail::Publications& pub = it->second.pub;
    if ((pub.owed & bit) == 0) return;
    pub.owed = static_cast<uint8_t>(pub.owed & ~bit);
    ack_order.acknowledged(a.acknowledger, pub);
    std::lock_guard<std::mutex> lock(mutex);
    const bool by_map = a.acknowledger == static_cast<uint8_t>(dds::Acknowledger::kMapServer);
    ++(by_map ? stats.acknowledged_by_map_server : stats.acknowledged_by_loop_server);
    if (pub.owed != 0) return;
    waiting_bytes -= it->second.bytes;
    waiting.erase(it);
    ++stats.keyframes_acknowledged;
    stats.keyframes_unacknowledged = waiting.size();
  }

  /// Every waiting keyframe that is due (resend_policy.hpp: a reader matched since the last look, lost, or
  /// silent for its backed-off interval) and not waiting in the queue already (a map server that is away makes
  /// the queue no longer; one in the queue goes to the new reader too) is published again.
  void resend() {
    const auto now = std::chrono::steady_clock::now();
    const auto interval = std::chrono::nanoseconds(options.delivery.resend_interval.ns());
    const uint32_t matches = keyframe_writer->matches_total();
    const bool new_reader = matches != readers_matched;
    readers_matched = matches;
    uint64_t lost = 0, silent = 0, rejoined = 0;
    for (auto& [id, u] : waiting) {
      if (u.queued->load()) continue;
      const detail::Resend why = detail::resend_due(u.pub, ack_order, now, interval, new_reader, ack_order.heard());
      if (why == detail::Resend::kNo) continue;
      send(u);
      if (why == detail::Resend::kLost || why == detail::Resend::kNewReader) {
        u.pub.silent_resends = 0;
        ++(why == detail::Resend::kLost ? lost : rejoined);
      } else {
        ++u.pub.silent_resends;
        ++silent;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    stats.keyframes_resent += lost + silent + rejoined;
    stats.keyframes_resent_lost += lost;
    stats.keyframes_resent_new_reader += rejoined;
  }

  /// A waiting keyframe is owed by a server this odometry heard from.
  bool owed_to_one_heard() const {
    return std::any_of(waiting.begin(), waiting.end(), [heard = ack_order.heard()](const auto& w) { return (w.second.pub.owed & heard) != 0; });
  }

  /// finish(): acknowledgements (and re-sends) until no keyframe waits for a server heard from, or `flush`
  /// passed. One that waits only for servers never heard from (none runs) does not hold the stop up.
  void wait_for_acks(Duration flush) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(flush.ns());
    acks.take([this](const dds::KeyframeAckDds& a) { on_ack(a); });
    while (owed_to_one_heard() && std::chrono::steady_clock::now() < deadline) {
      acks.take([this](const dds::KeyframeAckDds& a) { on_ack(a); });
      resend();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  void publish_path() {
    if (!options.publish_path) return;
    std::vector<StampedPose> poses;
    for (const Keyframe& kf : epochs.corrected_keyframes(estimator->keyframes())) {
      poses.push_back(StampedPose{received(kf.stamp), kf.T_world_body});
    }
    const dds::PathView path(poses, "map");
    (void)path_writer.write(path.msg);
  }
};

OdometryComponent::OdometryComponent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OdometryComponent::~OdometryComponent() {
  if (impl_ && impl_->keyframe_queue) impl_->keyframe_queue->stop(Duration());
}

Result<std::unique_ptr<OdometryComponent>> OdometryComponent::create(std::shared_ptr<dds::Participant> participant,
                                                                     dds::Executor& executor,
                                                                     OdometryComponentOptions options) {
  if (!participant) return make_error(ErrorCode::kInvalidArgument, "odometry component: no participant");
  SLICT_RETURN_IF_ERROR(options.sensors.validate());
  auto impl = std::make_unique<Impl>(std::move(options));
  Impl& m = *impl;
  m.participant = participant;
  const OdometryComponentOptions& o = m.options;
  SLICT_ASSIGN_OR_RETURN(auto sync, Synchronizer::create(o.sync));
  m.sync.emplace(std::move(sync));
  SLICT_ASSIGN_OR_RETURN(m.estimator, Estimator::create(o.estimator, o.map, o.imu_noise, o.gravity));
  if (!o.trajectory_path.empty()) {
    SLICT_ASSIGN_OR_RETURN(auto t, TrajectoryStream::open(o.trajectory_path, TrajectoryFormat::kTum));
    m.trajectory.emplace(std::move(t));
  }
  m.epochs.set_downstream(&m.collector);
  m.estimator->set_keyframe_sink(&m.epochs);
  const dds::Participant& p = *participant;
  m.merge = std::make_unique<detail::SensorMerge>(o.sensors.lidars.size(), o.reorder_window);
  std::vector<Duration> periods{Duration::seconds(1.0 / o.sensors.imu.rate_hz)};
  for (const LidarOptions& lo : o.sensors.lidars) periods.push_back(lo.sweep_period);
  m.clock = std::make_unique<detail::ClockSteps<detail::SensorEvent>>(periods, kClockJumpForward, o.reorder_window);
  m.taken_order = std::make_unique<detail::PublicationOrder<detail::SensorEvent>>(periods.size());
  for (const LidarOptions& lo : o.sensors.lidars) {
    SLICT_ASSIGN_OR_RETURN(auto r, dds::Reader<dds::PointCloud2Dds>::create(p, dds::ros_topic(lo.topic), o.sensor_qos));
    m.lidars.push_back(std::move(r));
  }
  SLICT_ASSIGN_OR_RETURN(m.imu, dds::Reader<dds::ImuDds>::create(p, dds::ros_topic(o.sensors.imu.topic), o.sensor_qos));
  SLICT_ASSIGN_OR_RETURN(m.corrections, dds::Reader<dds::CorrectionDds>::create(p, m.topic("corrected_poses"),
                                                                                 dds::QosProfile::kCorrections));
  SLICT_ASSIGN_OR_RETURN(m.odometry_writer,
                         dds::Writer<dds::OdometryDds>::create(p, m.topic("odometry"), dds::QosProfile::kOdometry));
  SLICT_ASSIGN_OR_RETURN(m.tf_writer, dds::Writer<dds::TFMessageDds>::create(p, "rt/tf", dds::QosProfile::kOdometry));
  SLICT_ASSIGN_OR_RETURN(m.path_writer, dds::Writer<dds::PathDds>::create(p, m.topic("path"), dds::QosProfile::kOdometry));
  SLICT_ASSIGN_OR_RETURN(auto kw, dds::Writer<dds::KeyframeDds>::create(p, m.topic("keyframes"),
                                                                        dds::QosProfile::kKeyframes));
  m.keyframe_writer = std::make_shared<dds::Writer<dds::KeyframeDds>>(std::move(kw));
  m.keyframe_queue = std::make_unique<dds::PublishQueue>("keyframes");
  Impl* self = impl.get();
  if (o.delivery.keep_until_acknowledged) {
    SLICT_RETURN_IF_ERROR(o.delivery.validate());
    SLICT_ASSIGN_OR_RETURN(m.acks, dds::Reader<dds::KeyframeAckDds>::create(p, m.topic("keyframe_acks"),
                                                                             dds::QosProfile::kKeyframes));
    SLICT_RETURN_IF_ERROR(executor.add_reader(m.acks.handle(), [self] {
      self->acks.take([self](const dds::KeyframeAckDds& a) { self->on_ack(a); });
    }));
    const Duration period = Duration::nanoseconds(std::max<int64_t>(o.delivery.resend_interval.ns() / 4, 10000000));
    executor.add_timer(period, [self] { self->resend(); });
  }
  m.executor = &executor;
  for (size_t i = 0; i < m.lidars.size(); ++i) {
    SLICT_RETURN_IF_ERROR(executor.add_reader(m.lidars[i].handle(), [self] { self->sensor_turn(); }));
  }
  SLICT_RETURN_IF_ERROR(executor.add_reader(m.imu.handle(), [self] { self->sensor_turn(); }));
  if (o.on_sensor_publishers) {
    for (const LidarOptions& lo : o.sensors.lidars) m.sensor_publishers.emplace_back(dds::ros_topic(lo.topic), 0);
    m.sensor_publishers.emplace_back(dds::ros_topic(o.sensors.imu.topic), 0);
    executor.add_timer(Duration::milliseconds(100), [self] { self->check_sensor_publishers(); });
  }
  SLICT_RETURN_IF_ERROR(executor.add_reader(m.corrections.handle(), [self] {
    self->on_corrections();
  }));
  return std::unique_ptr<OdometryComponent>(new OdometryComponent(std::move(impl)));
}

Status OdometryComponent::finish(Duration flush) {
  Impl& m = *impl_;
  if (m.finished) return ok_status();
  m.finished = true;
  // What the readers still hold was delivered before the stop: it goes through the pipeline like the rest.
  m.take_all();
  m.clock->flush(Impl::restamp, [&m](detail::SensorEvent ev) { m.pass_on(std::move(ev)); },
                 [&m](const Impl::ClockStep& st) { m.report_step(st); });
  m.release(true);
  m.note_lidar_silence_at_end();
  m.sync->finish();
  m.drain();
  SLICT_ASSIGN_OR_RETURN(auto reports, m.estimator->finish());
  m.publish(reports);
  if (m.options.delivery.keep_until_acknowledged) m.wait_for_acks(flush);
  m.keyframe_queue->stop(flush);
  // What finish() published reaches the subscribers before the process may go (bounded).
  dds_wait_for_acks(m.odometry_writer.handle(), DDS_MSECS(300));
  dds_wait_for_acks(m.path_writer.handle(), DDS_MSECS(100));
  return ok_status();
}

OdometryComponentStats OdometryComponent::stats() const {
  OdometryComponentStats s;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    s = impl_->stats;
  }
  const auto q = impl_->keyframe_queue->stats();
  s.keyframes_published = q.written;
  s.publish_retries = q.retries;
  return s;
}

Time OdometryComponent::received_stamp(Time internal) const { return impl_->received(internal); }

const Estimator& OdometryComponent::estimator() const { return *impl_->estimator; }

std::string OdometryComponent::summary() const {
  const OdometryComponentStats s = stats();
  std::ostringstream o;
  o << "odometry (robot " << impl_->options.robot_id << "): " << s.scans << " scans, " << s.keyframes
    << " keyframes (" << s.keyframes_published << " published, " << s.unpublishable_keyframes << " not encodable, "
    << s.publish_retries << " write retries, " << s.keyframes_evicted << " left the odometry's map";
  if (impl_->options.delivery.keep_until_acknowledged) {
    o << "; " << s.keyframes_acknowledged << " acknowledged (" << s.acknowledged_by_map_server << " by the map server, "
      << s.acknowledged_by_loop_server << " by the loop server), " << s.keyframes_resent << " re-sent ("
      << s.keyframes_resent_lost << " after a later one was acknowledged, " << s.keyframes_resent_new_reader
      << " to a new reader), "
      << s.keyframes_unacknowledged << " unacknowledged, at most " << s.max_unacknowledged << " waiting, "
      << s.keyframes_lost << " lost";
  }
  o << "), "
    << s.corrections_applied << " corrections applied (" << s.corrections_stale << " stale, " << s.corrections_superseded << " superseded, "
    << s.corrections_other_robot << " for other robots, " << s.corrections_bad << " bad); received " << s.clouds
    << " clouds, " << s.imu << " imu; bad " << s.bad_clouds << " clouds, " << s.bad_imu << " imu; out of order "
    << s.out_of_order_clouds << " clouds, " << s.out_of_order_imu << " imu; duplicate " << s.duplicate_clouds
    << " clouds, " << s.duplicate_imu << " imu; " << s.lidar_gaps << " lidar gaps, " << s.sync.imu.gaps
    << " imu gaps (longest " << s.sync.imu.longest_gap.seconds() << " s), " << s.clock_jumps << " clock jumps, stray "
    << s.stray_clouds << " clouds, " << s.stray_imu << " imu; " << s.degenerate_scans << " degenerate scans";
  if (s.trajectory_errors > 0) o << "; " << s.trajectory_errors << " states not written to " << impl_->options.trajectory_path;
  uint64_t scans_late = 0, scans_early = 0, scans_duplicate = 0;
  for (const LidarSyncStatistics& l : s.sync.lidars) {
    scans_late += l.scans_late;
    scans_early += l.scans_early;
    scans_duplicate += l.scans_duplicate;
  }
  o << "; sync: " << s.sync.bundles_emitted << " bundles (" << s.sync.bundles_imu_gap << " with an imu gap, "
    << s.sync.bundles_incomplete << " incomplete), " << s.skipped_scans << " skipped without imu; scans dropped "
    << scans_duplicate << " duplicate, " << scans_early << " early, with late points " << scans_late
    << "; imu dropped " << s.sync.imu.duplicate << " duplicate, " << s.sync.imu.late << " late, " << s.sync.imu.early
    << " early, " << s.sync.imu.expired << " expired";
  if (s.gyro_noise_raised_to > 0 || s.accel_noise_raised_to > 0) {
    o << "; IMU white noise below what the static start measured, the measured used:";
    if (s.gyro_noise_raised_to > 0) o << " gyro " << s.gyro_noise_raised_to << " rad/s/sqrt(Hz)";
    if (s.accel_noise_raised_to > 0) o << " accel " << s.accel_noise_raised_to << " m/s^2/sqrt(Hz)";
  }
  if (!s.first_error.empty()) o << "; first problem: " << s.first_error;
  if (!s.last_error.empty() && s.last_error != s.first_error) o << "; last problem: " << s.last_error;
  return o.str();
}

}  // namespace slict::odometry
