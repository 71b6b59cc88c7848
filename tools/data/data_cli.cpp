// slict_data argument parsing (CLI11, the tools' common style) and dispatch.
#include <ostream>

#include "data_commands.hpp"
#include "slict/cli/cli.hpp"

namespace slict::data {

int run_slict_data(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app{"slict_data: inspect a recorded dataset. DATASET is a ROS 1 bag, an MCAP file, a ROS 2 .db3 file\n"
               "or bag folder, or a KITTI raw folder (root, date or drive folder).",
               "slict_data"};
  cli::configure(app);
  app.require_subcommand(1);
  InfoArgs info;
  DumpArgs dump;
  CLI::App* info_cmd = app.add_subcommand(
      "info", "format, topics, types, message counts, time span, warnings (KITTI: scans, OXTS records, point counts, "
              "calibration)");
  info_cmd->add_option("DATASET", info.dataset, "the dataset")->required();
  info_cmd->add_flag("--json", info.json, "print one JSON object");
  CLI::App* dump_cmd = app.add_subcommand(
      "dump", "one JSON line per message of TOPIC (KITTI: velodyne_points or oxts): PointCloud2 header, layout and "
              "the first K points (decoded as slict points with their decode statistics, or the raw field values "
              "with --raw); Imu: every field");
  dump_cmd->add_option("DATASET", dump.dataset, "the dataset")->required();
  dump_cmd->add_option("--topic", dump.topic, "the topic to dump")->required();
  dump_cmd->add_option("--limit", dump.limit, "stop after N messages (0: all)");
  dump_cmd->add_option("--points", dump.points, "points printed per cloud")->capture_default_str();
  dump_cmd->add_flag("--raw", dump.raw, "raw field values instead of decoded slict points");
  if (const auto rc = cli::parse(app, args, out, err)) return *rc;
  const bool is_info = info_cmd->parsed();
  const Status st = is_info ? run_info(info, out) : run_dump(dump, out);
  if (!st.ok()) {
    out.flush();
    err << "slict_data " << (is_info ? "info" : "dump") << ": error: " << st.error().to_string() << "\n";
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

}  // namespace slict::data
