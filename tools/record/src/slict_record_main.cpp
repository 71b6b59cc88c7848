// slict_record: records DDS topics into an MCAP file (profile ros2, ros2msg schemas, cdr messages) that
// Foxglove Studio and `ros2 bag` open: slict's own topics by default, or those --topics names (sensor topics
// as NAME:TYPE). Every message is stored as the CDR bytes received, at its receive time. Stops on SIGINT or
// SIGTERM (or after --duration s), finishes the file and prints the messages recorded per topic.
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "recorder.hpp"
#include "slict/cli/cli.hpp"

namespace {

using namespace slict;
using Clock = std::chrono::steady_clock;

int fail(const std::string& m) { return cli::fail("slict_record", m); }

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

/// Waits at most `ms` for SIGINT/SIGTERM (blocked in every thread); its name, or empty on timeout.
std::string wait_for_stop_signal(long ms) {
  const sigset_t set = stop_signals();
  const timespec timeout{ms / 1000, (ms % 1000) * 1000000};
  const int sig = sigtimedwait(&set, nullptr, &timeout);
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  // Blocked before any thread starts (DDS's and the executor's inherit the mask): the signals are only
  // ever taken by sigtimedwait below, so a stop always finishes the file.
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  CLI::App app{"slict_record: records DDS topics into an MCAP file (ros2 profile) for Foxglove Studio or ros2 bag",
               "slict_record"};
  cli::configure(app);
  std::string out, dds_config;
  dds::SecurityOptions security;
  std::vector<std::string> topic_args;
  uint32_t domain = 0;
  double duration = 0;
  app.add_option("--out", out, "the MCAP file to write")->required();
  app.add_option("--topics", topic_args,
                 "topics to record (default: slict's /slict/odometry /tf /slict/path /slict/keyframes "
                 "/slict/corrected_poses /slict/map); others as NAME:TYPE, e.g. /imu/data:sensor_msgs/msg/Imu")
      ->delimiter(',');
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-config", dds_config, "Cyclone DDS XML (default: built-in loopback)")->check(CLI::ExistingFile);
  app.add_option("--security", security.dir, "DDS Security folder made by slict_security init (default: no security)");
  app.add_option("--identity", security.identity, "identity in the --security folder")->default_str("slict_record");
  app.add_option("--duration", duration, "stop after this many seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;

  std::vector<record::TopicSpec> topics = record::default_topics();
  if (!topic_args.empty()) {
    auto parsed = record::parse_topics(topic_args);
    if (!parsed.ok()) return fail(parsed.error().message);
    topics = std::move(parsed).value();
  }
  dds::ParticipantOptions po;
  po.domain = domain;
  po.config_file = dds_config;
  po.name = "slict_record";
  po.security = security;
  if (po.security.enabled() && po.security.identity.empty()) po.security.identity = "slict_record";
  auto participant = dds::Participant::create(po);
  if (!participant.ok()) return fail(participant.error().message);
  auto recorder = record::Recorder::create(*participant, topics, out);
  if (!recorder.ok()) return fail(recorder.error().message);
  record::Recorder& rec = **recorder;
  const auto t_start = Clock::now();
  if (const Status s = rec.start(); !s.ok()) return fail(s.error().message);
  std::printf("slict_record: recording %zu topics to %s (domain %u, %s%s%s)\n", topics.size(), out.c_str(), domain,
              dds_config.empty() ? "loopback" : dds_config.c_str(), po.security.enabled() ? ", secured as " : "",
              po.security.identity.c_str());
  std::fflush(stdout);

  std::string why;
  for (;;) {
    long wait_ms = 100;
    if (duration > 0) {
      const double left = duration - std::chrono::duration<double>(Clock::now() - t_start).count();
      if (left <= 0) {
        why = "--duration";
        break;
      }
      wait_ms = std::min(wait_ms, static_cast<long>(left * 1000.0) + 1);
    }
    why = wait_for_stop_signal(wait_ms);
    if (!why.empty() || !rec.error().ok()) break;
  }
  const Status stopped = rec.stop();
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  uint64_t total = 0;
  std::string per_topic;
  for (const auto& c : rec.counts()) {
    total += c.messages;
    per_topic += (per_topic.empty() ? "" : ", ") + c.name + " " + std::to_string(c.messages);
  }
  std::printf("slict_record: %llu messages in %.1f s to %s (%s)%s%s\n", static_cast<unsigned long long>(total), wall,
              out.c_str(), per_topic.c_str(), why.empty() ? "" : ", stopped by ", why.c_str());
  std::fflush(stdout);
  if (!stopped.ok()) return fail(stopped.error().message);
  return cli::kExitOk;
}
