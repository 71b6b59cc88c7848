// slict_play: publishes a recorded dataset on DDS, as a ROS 2 `ros2 bag play` would: every PointCloud2 and Imu
// topic of a ROS 1 bag, a ROS 2 bag (.db3 or MCAP) or slict_sim output under its own name (rt/<topic>), with
// the messages' own header stamps and fields (nothing is decoded into points on the way); a KITTI raw folder
// through the dataset reader, on the topics its configuration names. Paced by the recording's clock times
// --rate (0: as fast as reliable delivery allows); with --max-lead never more than that many seconds of data
// ahead of what the pipeline has worked off (the stamps on --lead-topic), so that a slow subscriber's backlog
// stays bounded.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "slict/app/system_options.hpp"
#include "slict/cli/cli.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/io/sensor_source.hpp"
#include "slict/msgs/cloud_decode.hpp"
#include "faults.hpp"

namespace {

using namespace slict;
using Clock = std::chrono::steady_clock;

struct PlayArgs {
  std::string dataset, config, dds_config, qos = "playback";
  std::string ns;  // prefixed to every topic (one robot of several on a domain)
  dds::SecurityOptions security;
  std::vector<OptionOverride> overrides;  // --set into --config
  std::vector<std::string> faults;        // --fault SPEC (faults.hpp)
  uint32_t domain = 0;
  double rate = 1.0;
  double max_lead = 0;  // s of data; 0: no bound
  std::string lead_topic = "/slict/odometry";
  uint32_t wait_for = 0;
  double wait_timeout = 30.0;
  bool quiet = false;
};

int fail(const std::string& m) { return cli::fail("slict_play", m); }

/// SIGINT or SIGTERM once the playback started: it stops before the next message (what was written is delivered,
/// as at the end); before (waiting for subscribers), the signal ends the process as it would without a handler.
std::atomic<bool> g_stop{false}, g_playing{false};
void on_stop_signal(int sig) {
  if (!g_playing) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop = true;
}
const char* const kStopped = "stopped by a signal";

/// The pace of the playback: message time `t` is due at start + (t - t0) / rate; with --max-lead it also waits
/// until the newest stamp on the lead topic is at most max_lead s of data behind `t` (the first message's time
/// stands in until one arrives), and the schedule then moves by the time it waited (no burst to catch up).
class Pacer {
 public:
  Pacer(const PlayArgs& a, const dds::Participant& p) : a_(a) {
    if (a.max_lead <= 0) return;
    auto r = dds::Reader<dds::OdometryDds>::create(p, dds::ros_topic(a.lead_topic), dds::QosProfile::kOdometry);
    if (r.ok()) {
      lead_.emplace(std::move(*r));
    } else {
      error_ = r.error().message;
    }
  }
  const std::string& error() const { return error_; }

  Status wait(Time t) {
    if (!t0_) {
      t0_ = t;
      start_ = Clock::now();
      g_playing = true;
    }
    if (a_.rate > 0) {
      const auto due = start_ + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>((t - *t0_).ns()) / a_.rate));
      while (!g_stop && Clock::now() < due) std::this_thread::sleep_for(std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(50)));
    }
    if (g_stop) return make_error(ErrorCode::kFailed, kStopped);
    played_ = t - *t0_;
    if (!lead_) return ok_status();
    const auto began = Clock::now();
    auto progress = began;
    for (;;) {
      const size_t got = lead_->take([this](const dds::OdometryDds& m) {
        if (auto pose = dds::odometry_pose(m); pose.ok()) newest_ = std::max(newest_.value_or(pose->stamp), pose->stamp);
      });
      if (got > 0) progress = Clock::now();
      const double lead = (t - std::max(newest_.value_or(*t0_), *t0_)).seconds();
      max_lead_seen_ = std::max(max_lead_seen_, std::min(lead, a_.max_lead));
      if (lead <= a_.max_lead) break;
      if (g_stop) return make_error(ErrorCode::kFailed, kStopped);
      if (Clock::now() - progress > std::chrono::duration<double>(a_.wait_timeout)) {
        return make_error(ErrorCode::kFailed, "--max-lead: nothing new on " + a_.lead_topic + " for " +
                                                  std::to_string(a_.wait_timeout) + " s while the playback was " +
                                                  std::to_string(lead) + " s of data ahead of it");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const auto waited = Clock::now() - began;
    if (waited > std::chrono::milliseconds(1)) {
      ++waits_;
      waited_s_ += std::chrono::duration<double>(waited).count();
      start_ += waited;
    }
    return ok_status();
  }

  double played_s() const { return played_.seconds(); }
  std::string summary() const {
    if (!lead_) return "";
    char line[200];
    std::snprintf(line, sizeof(line), "slict_play: held back %llu times for %.1f s in all, to stay within %.1f s of data "
                  "ahead of %s (the most: %.2f s)", static_cast<unsigned long long>(waits_), waited_s_, a_.max_lead,
                  a_.lead_topic.c_str(), max_lead_seen_);
    return line;
  }

 private:
  const PlayArgs& a_;
  std::optional<dds::Reader<dds::OdometryDds>> lead_;
  std::string error_;
  std::optional<Time> t0_, newest_;
  Duration played_;
  Clock::time_point start_;
  uint64_t waits_ = 0;
  double waited_s_ = 0, max_lead_seen_ = 0;
};

class Publishers {
 public:
  Publishers(const dds::Participant& p, dds::QosProfile qos, std::string ns) : p_(p), qos_(qos), ns_(std::move(ns)) {}
  Status cloud(const std::string& topic, const msgs::PointCloud2Msg& m) {
    SLICT_ASSIGN_OR_RETURN(auto* w, get(clouds_, topic));
    const dds::PointCloud2View view(m);
    return write(*w, view.msg());
  }
  Status imu(const std::string& topic, const msgs::ImuMsg& m) {
    SLICT_ASSIGN_OR_RETURN(auto* w, get(imus_, topic));
    const dds::ImuDds msg = dds::to_dds(m);
    return write(*w, msg);
  }
  /// One message of the fault injector (faults.hpp) onto its topic.
  Status send(const play::PlayMessage& m) {
    if (const auto* imu = std::get_if<msgs::ImuMsg>(&m.msg)) return this->imu(m.topic, *imu);
    return cloud(m.topic, std::get<msgs::PointCloud2Msg>(m.msg));
  }
  /// Creates the writers up front (so subscribers can match before the first message).
  Status declare(const std::string& topic, bool is_cloud) {
    if (is_cloud) {
      SLICT_ASSIGN_OR_RETURN(auto* w, get(clouds_, topic));
      (void)w;
    } else {
      SLICT_ASSIGN_OR_RETURN(auto* w, get(imus_, topic));
      (void)w;
    }
    return ok_status();
  }
  bool wait_for_readers(uint32_t n, Duration timeout) const {
    const auto deadline = Clock::now() + std::chrono::nanoseconds(timeout.ns());
    for (const auto& [t, w] : clouds_) {
      if (!w.wait_for_readers(n, remaining(deadline))) return false;
    }
    for (const auto& [t, w] : imus_) {
      if (!w.wait_for_readers(n, remaining(deadline))) return false;
    }
    return true;
  }
  /// Waits (bounded) until every reliable reader acknowledged everything written.
  void wait_for_acks(Duration timeout) const {
    for (const auto& [t, w] : clouds_) dds_wait_for_acks(w.handle(), timeout.ns());
    for (const auto& [t, w] : imus_) dds_wait_for_acks(w.handle(), timeout.ns());
  }
  uint64_t retries = 0;

 private:
  static Duration remaining(Clock::time_point deadline) {
    return Duration::nanoseconds(
        std::max<int64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now()).count(), 0));
  }
  template <class T>
  Result<dds::Writer<T>*> get(std::map<std::string, dds::Writer<T>>& m, const std::string& topic) {
    auto it = m.find(topic);
    if (it == m.end()) {
      SLICT_ASSIGN_OR_RETURN(auto w, dds::Writer<T>::create(p_, dds::ros_topic(ns_ + topic), qos_));
      it = m.emplace(topic, std::move(w)).first;
    }
    return &it->second;
  }
  /// A reliable write that found no room is retried (the reader is slow, not gone): no sample is dropped.
  template <class T>
  Status write(const dds::Writer<T>& w, const T& msg) {
    for (int attempt = 0;; ++attempt) {
      const Status s = w.write(msg);
      if (s.ok() || qos_ == dds::QosProfile::kSensorData || attempt >= 30) return s;
      ++retries;
    }
  }
  const dds::Participant& p_;
  dds::QosProfile qos_;
  std::string ns_;
  std::map<std::string, dds::Writer<dds::PointCloud2Dds>> clouds_;
  std::map<std::string, dds::Writer<dds::ImuDds>> imus_;
};

play::FaultInjector::Send send_to(Publishers& pub) {
  return [&pub](const play::PlayMessage& m) { return pub.send(m); };
}

struct Progress {
  bool quiet = false;
  uint64_t messages = 0, total = 0;
  Clock::time_point last = Clock::now();
  void tick(double data_s) {
    ++messages;
    if (quiet || Clock::now() - last < std::chrono::seconds(1)) return;
    last = Clock::now();
    std::fprintf(stderr, "slict_play: %llu/%llu messages, %.1f s of data\n", static_cast<unsigned long long>(messages),
                 static_cast<unsigned long long>(total), data_s);
  }
};

Status play_bag(io::MessageReader& reader, Publishers& pub, const PlayArgs& a, Pacer& pacer, Progress& progress,
                play::FaultInjector& faults) {
  std::vector<std::string> topics;
  for (const io::TopicInfo& t : reader.topics()) {
    const bool cloud = msgs::is_pointcloud2_type(t.type), imu = msgs::is_imu_type(t.type);
    if (!cloud && !imu) continue;
    topics.push_back(t.name);
    progress.total += t.message_count;
    SLICT_RETURN_IF_ERROR(pub.declare(t.name, cloud));
  }
  if (topics.empty()) return make_error(ErrorCode::kNotFound, "the dataset has no PointCloud2 or Imu topic");
  if (a.wait_for > 0 && !pub.wait_for_readers(a.wait_for, Duration::seconds(a.wait_timeout))) {
    return make_error(ErrorCode::kFailed, "fewer than " + std::to_string(a.wait_for) + " subscribers on every topic after " +
                                              std::to_string(a.wait_timeout) + " s");
  }
  std::optional<Time> t0;
  return reader.read(topics, [&](const io::Message& m) -> Status {
    if (!t0) t0 = m.log_time;
    SLICT_RETURN_IF_ERROR(pacer.wait(m.log_time));
    play::PlayMessage out{m.topic->name, {}};
    if (msgs::is_pointcloud2_type(m.topic->type)) {
      SLICT_ASSIGN_OR_RETURN(out.msg, io::decode_pointcloud2(m.data, m.topic->encoding));
    } else {
      SLICT_ASSIGN_OR_RETURN(out.msg, io::decode_imu(m.data, m.topic->encoding));
    }
    SLICT_RETURN_IF_ERROR(faults.push((m.log_time - *t0).seconds(), std::move(out), send_to(pub)));
    progress.tick((m.log_time - *t0).seconds());
    return ok_status();
  });
}

/// A dataset without bag messages (KITTI raw): the reader's decoded scans and IMU samples, re-encoded.
Status play_source(const std::string& path, Publishers& pub, const PlayArgs& a, Pacer& pacer, Progress& progress,
                   play::FaultInjector& faults) {
  app::SystemOptions options;
  if (a.config.empty()) {
    return make_error(ErrorCode::kInvalidArgument, path + " is not a bag: give --config to name its sensors (config/kitti.yaml)");
  }
  SLICT_RETURN_IF_ERROR(load_options_from_file(a.config, options, a.overrides));
  SLICT_ASSIGN_OR_RETURN(auto source, io::open_sensor_source(path, options.sensors));
  for (const auto& l : options.sensors.lidars) SLICT_RETURN_IF_ERROR(pub.declare(l.topic, true));
  SLICT_RETURN_IF_ERROR(pub.declare(options.sensors.imu.topic, false));
  for (const auto& s : source->info().streams) progress.total += s.message_count;
  if (a.wait_for > 0 && !pub.wait_for_readers(a.wait_for, Duration::seconds(a.wait_timeout))) {
    return make_error(ErrorCode::kFailed, "fewer than " + std::to_string(a.wait_for) + " subscribers after " +
                                              std::to_string(a.wait_timeout) + " s");
  }
  std::optional<Time> t0;
  return source->read([&](io::SensorEvent& e) -> Result<bool> {
    if (!t0) t0 = e.stamp;
    SLICT_RETURN_IF_ERROR(pacer.wait(e.stamp));
    if (e.is_scan()) {
      const auto& lidar = options.sensors.lidars[static_cast<size_t>(e.scan().lidar_index)];
      msgs::CloudLayout layout;
      layout.time = msgs::CloudTimeConvention::kOusterT;
      PointCloud cloud = e.scan().cloud;
      cloud.stamp = cloud.stamp - lidar.time_offset;  // back to the lidar's clock: the subscriber adds it again
      layout.stamp_position = StampPosition::kStart;
      play::PlayMessage out{lidar.topic, {}};
      SLICT_ASSIGN_OR_RETURN(out.msg, msgs::make_pointcloud2(cloud, layout));
      SLICT_RETURN_IF_ERROR(faults.push((e.stamp - *t0).seconds(), std::move(out), send_to(pub)));
    } else {
      ImuSample s = e.imu();
      s.stamp = s.stamp - options.sensors.imu.time_offset;
      play::PlayMessage out{options.sensors.imu.topic, msgs::make_imu_msg(s, "imu")};
      SLICT_RETURN_IF_ERROR(faults.push((e.stamp - *t0).seconds(), std::move(out), send_to(pub)));
    }
    progress.tick((e.stamp - *t0).seconds());
    return true;
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"slict_play: publishes a recorded dataset's lidar and IMU messages on DDS", "slict_play"};
  cli::configure(app);
  PlayArgs a;
  app.add_option("DATASET", a.dataset, "ROS 1 bag, ROS 2 bag (.db3 / MCAP, file or folder), slict_sim output, KITTI raw")
      ->required();
  app.add_option("--rate", a.rate, "play at this multiple of the recording's clock (0: as fast as delivery allows)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--max-lead", a.max_lead,
                 "s of data: never play more than this far ahead of the newest stamp on --lead-topic (what the "
                 "pipeline has worked off), so a slow subscriber's backlog stays bounded; waits count into --wait-timeout "
                 "without progress (0: no bound)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--lead-topic", a.lead_topic, "nav_msgs/Odometry topic that --max-lead follows")
      ->default_str("/slict/odometry");
  app.add_option("--wait-for-subscribers", a.wait_for, "wait until every topic has N subscribers before playing");
  app.add_option("--wait-timeout", a.wait_timeout, "s to wait for the subscribers (then fail)")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--qos", a.qos, "playback (reliable, nothing dropped) or sensor_data (best effort, as live drivers)")
      ->check(CLI::IsMember({"playback", "sensor_data"}));
  app.add_option("--config", a.config, "configuration naming the sensor topics (KITTI raw folders only)")
      ->check(CLI::ExistingFile);
  cli::add_set(app, a.overrides, "override one key of --config: --set sensors.imu.topic=/imu (repeatable)");
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-config", a.dds_config, "Cyclone DDS XML (default: built-in loopback)")->check(CLI::ExistingFile);
  app.add_option("--security", a.security.dir, "DDS Security folder made by slict_security init (default: no security)");
  app.add_option("--identity", a.security.identity, "identity in the --security folder")->default_str("slict_play");
  app.add_option("--namespace", a.ns,
                 "prefix of every topic played, e.g. /robot1 plays /lidar0/points on /robot1/lidar0/points (several "
                 "robots on one domain; slict_odometry --sensor-namespace takes the same)")
      ->check([](const std::string& v) {
        return v.size() >= 2 && v.front() == '/' && v.back() != '/' ? std::string() : "a namespace like /robot1";
      });
  app.add_flag("--quiet", a.quiet, "no progress lines");
  app.add_option("--fault", a.faults,
                 "inject a fault (repeatable): lidar-stop:FROM:TO, imu-gap:FROM:SECONDS, clock-jump:AT:SECONDS, "
                 "duplicate-imu:N, duplicate-cloud:N, swap-imu:N, swap-cloud:N (s of data time; tools/play/README.md)")
      ->check([](const std::string& spec) {
        play::FaultPlan scratch;
        const Status s = play::add_fault(spec, scratch);
        return s.ok() ? std::string() : s.error().message;
      });
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  play::FaultPlan plan;
  for (const std::string& f : a.faults) (void)play::add_fault(f, plan);  // checked while parsing
  play::FaultInjector faults(plan);
  dds::ParticipantOptions po;
  po.domain = a.domain;
  po.config_file = a.dds_config;
  po.name = "slict_play";
  po.security = a.security;
  if (po.security.enabled() && po.security.identity.empty()) po.security.identity = "slict_play";
  auto participant = dds::Participant::create(po);
  if (!participant.ok()) return fail(participant.error().message);
  Publishers pub(**participant, a.qos == "playback" ? dds::QosProfile::kPlayback : dds::QosProfile::kSensorData, a.ns);
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  Pacer pacer(a, **participant);
  if (!pacer.error().empty()) return fail(pacer.error());
  Progress progress;
  progress.quiet = a.quiet;
  const auto t_start = Clock::now();
  Status played = ok_status();
  auto reader = io::open_bag(a.dataset);
  if (reader.ok()) {
    played = play_bag(**reader, pub, a, pacer, progress, faults);
  } else {
    played = play_source(a.dataset, pub, a, pacer, progress, faults);
  }
  const bool stopped = !played.ok() && g_stop;  // the readers wrap the error, so the flag says it
  if (stopped) played = ok_status();
  if (played.ok()) played = faults.flush(send_to(pub));
  if (!played.ok()) return fail(played.error().message);
  pub.wait_for_acks(Duration::seconds(10));
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  std::printf("slict_play: %llu messages published in %.2f s (%llu write retries)\n",
              static_cast<unsigned long long>(progress.messages), wall, static_cast<unsigned long long>(pub.retries));
  if (!plan.empty()) std::printf("slict_play: %s\n", faults.counts().to_string().c_str());
  std::printf("slict_play: %.1f s of data played%s\n", pacer.played_s(), stopped ? " (stopped by a signal)" : "");
  if (const std::string held = pacer.summary(); !held.empty()) std::printf("%s\n", held.c_str());
  return cli::kExitOk;
}
