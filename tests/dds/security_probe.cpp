// security_probe: a DDS participant for tests/dds/test_security.cpp, in its own process (Cyclone keeps one
// configuration per domain and process, so secured and unsecured participants cannot share a test process).
// It listens to rt/slict/odometry and rt/slict/keyframes, asks /slict/get_map_stats every 0.5 s and, with
// --publish, writes fake IMU samples on the sensor topic and fake keyframes of robot 77 (20 and 2 per s;
// its own are not counted).
// It prints "probe stats: N keyframes in the map server" at each new answer, and at SIGINT/SIGTERM one line:
//   probe: K keyframes, O odometry, R stats replies (last: N keyframes), published I imu, F keyframes
// With --needles FILE it writes, per keyframe received, 32 bytes from the middle of its cloud data in hex
// (what a capture of the traffic is searched for).
#include <signal.h>

#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>

#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/executor.hpp"
#include "slict/dds/service.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace {

using namespace slict;

struct Args {
  dds::ParticipantOptions participant;
  std::string imu_topic = "/imu/data", needles;
  bool publish = false;
};

int usage(const std::string& why) {
  std::fprintf(stderr,
               "security_probe: %s\nusage: security_probe --domain N [--security DIR --identity NAME] [--publish] "
               "[--imu-topic /imu/data] [--needles FILE]\n",
               why.c_str());
  return 2;
}

std::string hex(const uint8_t* p, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}

constexpr uint32_t kFakeRobot = 77;

class Probe {
 public:
  Status start(const Args& a) {
    SLICT_ASSIGN_OR_RETURN(participant_, dds::Participant::create(a.participant));
    SLICT_ASSIGN_OR_RETURN(executor_, dds::Executor::create(participant_));
    SLICT_ASSIGN_OR_RETURN(odometry_, dds::Reader<dds::OdometryDds>::create(*participant_, "rt/slict/odometry",
                                                                           dds::QosProfile::kKeyframes));
    SLICT_ASSIGN_OR_RETURN(keyframes_, dds::Reader<dds::KeyframeDds>::create(*participant_, "rt/slict/keyframes",
                                                                            dds::QosProfile::kKeyframes));
    SLICT_ASSIGN_OR_RETURN(imu_out_, dds::Writer<dds::ImuDds>::create(*participant_, dds::ros_topic(a.imu_topic),
                                                                      dds::QosProfile::kPlayback));
    SLICT_ASSIGN_OR_RETURN(keyframes_out_, dds::Writer<dds::KeyframeDds>::create(*participant_, "rt/slict/keyframes",
                                                                                dds::QosProfile::kKeyframes));
    SLICT_ASSIGN_OR_RETURN(stats_, (dds::ServiceClient<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>::create(
                                       *participant_, "/slict/get_map_stats")));
    if (!a.needles.empty()) needles_.open(a.needles);
    SLICT_RETURN_IF_ERROR(executor_->add_reader(odometry_.handle(), [this] {
      odometry_.take([this](const dds::OdometryDds&) { ++odometry_count_; });
    }));
    SLICT_RETURN_IF_ERROR(executor_->add_reader(keyframes_.handle(), [this] {
      keyframes_.take([this](const dds::KeyframeDds& k) { on_keyframe(k); });
    }));
    return executor_->start();
  }
  /// One 50 ms step of the main loop: a fake IMU sample (and every 10th step a fake keyframe) when publishing,
  /// a stats request every 10th step.
  void step(uint64_t i, bool publish) {
    if (publish) {
      ImuSample s;
      s.stamp = Time::from_seconds(1.0 + 0.05 * static_cast<double>(i));
      s.accel = Eigen::Vector3d(0, 0, 50);
      if (imu_out_.write(dds::to_dds(msgs::make_imu_msg(s, "probe"))).ok()) ++imu_published_;
      if (i % 10 == 0 && fake_keyframe(i).ok()) ++keyframes_published_;
    }
    if (i % 10 == 5) {
      dds::GetMapStatsRequestDds req{};
      req.robot_id = 0xFFFFFFFFu;
      const uint64_t before = last_stats_;
      const Status s = stats_->call(req, [&](const dds::GetMapStatsResponseDds& r) { last_stats_ = r.keyframes; },
                                    Duration::milliseconds(400));
      if (s.ok()) ++stats_replies_;
      if (s.ok() && (stats_replies_ == 1 || last_stats_ != before)) {
        std::printf("probe stats: %" PRIu64 " keyframes in the map server\n", last_stats_);
        std::fflush(stdout);
      }
    }
  }
  void stop() { executor_->stop(); }
  void print() const {
    std::printf("probe: %zu keyframes, %zu odometry, %zu stats replies (last: %" PRIu64
                " keyframes), published %zu imu, %zu keyframes\n",
                keyframe_count_.load(), odometry_count_.load(), stats_replies_, last_stats_, imu_published_,
                keyframes_published_);
    std::fflush(stdout);
  }

 private:
  void on_keyframe(const dds::KeyframeDds& k) {
    if (k.robot_id == kFakeRobot) return;  // this probe's own, matched locally
    ++keyframe_count_;
    const auto& data = k.cloud.data;
    if (!needles_.is_open() || data._length < 64) return;
    std::lock_guard<std::mutex> lock(mutex_);
    needles_ << hex(data._buffer + data._length / 2, 32) << "\n" << std::flush;
  }
  Status fake_keyframe(uint64_t i) {
    dds::KeyframeDds k{};
    char frame[] = "probe";
    k.header.frame_id = frame;
    k.header.stamp = dds::to_dds(Time::from_seconds(1.0 + 0.05 * static_cast<double>(i)));
    k.robot_id = kFakeRobot;
    k.keyframe_id = i;
    k.cloud.header.frame_id = frame;
    k.pose.orientation.w = 1.0;
    return keyframes_out_.write(k);
  }
  std::shared_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Executor> executor_;
  dds::Reader<dds::OdometryDds> odometry_;
  dds::Reader<dds::KeyframeDds> keyframes_;
  dds::Writer<dds::ImuDds> imu_out_;
  dds::Writer<dds::KeyframeDds> keyframes_out_;
  std::unique_ptr<dds::ServiceClient<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>> stats_;
  std::atomic<size_t> keyframe_count_{0}, odometry_count_{0};
  size_t stats_replies_ = 0, imu_published_ = 0, keyframes_published_ = 0;
  uint64_t last_stats_ = 0;
  std::mutex mutex_;
  std::ofstream needles_;
};

}  // namespace

int main(int argc, char** argv) {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  Args a;
  a.participant.name = "security_probe";
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--publish") {
      a.publish = true;
    } else if (k == "--domain" && has_value) {
      a.participant.domain = static_cast<uint32_t>(std::stoul(argv[++i]));
    } else if (k == "--security" && has_value) {
      a.participant.security.dir = argv[++i];
    } else if (k == "--identity" && has_value) {
      a.participant.security.identity = argv[++i];
    } else if (k == "--imu-topic" && has_value) {
      a.imu_topic = argv[++i];
    } else if (k == "--needles" && has_value) {
      a.needles = argv[++i];
    } else {
      return usage("unknown or incomplete argument '" + k + "'");
    }
  }
  Probe probe;
  if (const Status s = probe.start(a); !s.ok()) {
    std::fprintf(stderr, "security_probe: %s\n", s.error().message.c_str());
    return 1;
  }
  std::printf("probe: running (%s)\n", a.participant.security.enabled() ? a.participant.security.identity.c_str()
                                                                         : "unsecured");
  std::fflush(stdout);
  const timespec tick{0, 50 * 1000 * 1000};
  for (uint64_t i = 0;; ++i) {
    if (sigtimedwait(&stop, nullptr, &tick) > 0) break;
    probe.step(i, a.publish);
  }
  probe.stop();
  probe.print();
  return 0;
}
