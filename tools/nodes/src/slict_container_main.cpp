// slict_container: several slict components in one process (one participant, an executor thread each).
#include "node_common.hpp"

int main(int argc, char** argv) {
  slict::nodes::block_stop_signals();
  CLI::App app{"slict_container: several slict components in one process"};
  slict::nodes::NodeArgs args;
  std::string components;
  app.add_option("--components", components, "comma-separated: odometry,map_server,loop_server")
      ->required()
      ->check(CLI::Validator(
          [](const std::string& list) {
            const auto c = slict::nodes::parse_components(list);
            return c.ok() ? std::string() : c.error().message;
          },
          "LIST"));
  slict::nodes::add_common_options(app, args, true, true);
  app.add_option("--sensor-qos", args.sensor_qos, "sensor_data (live drivers, best effort) or playback (slict_play)")
      ->check(CLI::IsMember({"sensor_data", "playback"}));
  app.add_flag("--compress-keyframes", args.compress_keyframes, "send keyframe clouds quantised and zstd-compressed");
  app.add_option("--snapshot-period", args.snapshot_period, "s between map snapshots on /slict/map (0: none)")
      ->check(CLI::Range(0.0, 3600.0));
  if (auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  return slict::nodes::run_components("slict_container", args, *slict::nodes::parse_components(components));
}
