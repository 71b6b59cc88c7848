// slict_odometry: the odometry: lidar and IMU topics in, odometry, tf, path and keyframes out; applies corrections (a slict component in its own process).
#include "node_common.hpp"

int main(int argc, char** argv) {
  slict::nodes::block_stop_signals();
  CLI::App app{"slict_odometry: the odometry: lidar and IMU topics in, odometry, tf, path and keyframes out; applies corrections"};
  slict::nodes::NodeArgs args;
  slict::nodes::add_common_options(app, args, true, false);
  app.add_option("--sensor-qos", args.sensor_qos, "sensor_data (live drivers, best effort) or playback (slict_play)")
      ->check(CLI::IsMember({"sensor_data", "playback"}));
  app.add_option("--sensor-namespace", args.sensor_namespace,
                 "prefix of the configured lidar and IMU topics, e.g. /robot1 (slict_play --namespace plays a robot's "
                 "bag there); its odometry and tf frames become robot1/odom and robot1/body")
      ->check([](const std::string& v) {
        return v.size() >= 2 && v.front() == '/' && v.back() != '/' ? std::string() : "a namespace like /robot1";
      });
  app.add_flag("--compress-keyframes", args.compress_keyframes, "send keyframe clouds quantised and zstd-compressed");
  if (auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  slict::nodes::ComponentChoice choice;
  choice.odometry = true;
  return slict::nodes::run_components("slict_odometry", args, choice);
}
