// slict_data argument parsing and dispatch.
#include <charconv>
#include <ostream>

#include "data_commands.hpp"

namespace slict::data {
namespace {

constexpr const char* kUsage =
    "usage: slict_data info DATASET [--json]\n"
    "       slict_data dump DATASET --topic TOPIC [--limit N] [--points K] [--raw]\n"
    "\n"
    "DATASET is a ROS 1 bag, an MCAP file, a ROS 2 .db3 file or bag folder, or a KITTI raw folder\n"
    "(root, date or drive folder).\n"
    "  info   format, topics, types, message counts, time span, warnings (KITTI: scans, OXTS records,\n"
    "         point counts, calibration); --json prints one JSON object.\n"
    "  dump   one JSON line per message of TOPIC (KITTI: velodyne_points or oxts): PointCloud2 header,\n"
    "         layout and the first K points (decoded as slict points with their decode statistics, or\n"
    "         the raw field values with --raw); Imu: every field. --limit N stops after N messages.\n";

bool parse_count(const std::string& text, uint64_t& value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

/// Fills `info` or `dump` from args[1..]; returns an error text for bad arguments.
std::string parse(const std::vector<std::string>& args, InfoArgs& info, DumpArgs& dump) {
  const bool is_dump = args[0] == "dump";
  std::string dataset;
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&](std::string& v) {
      if (i + 1 >= args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (!is_dump && a == "--json") {
      info.json = true;
    } else if (is_dump && a == "--raw") {
      dump.raw = true;
    } else if (is_dump && a == "--topic") {
      if (!next(dump.topic)) return "--topic needs a value";
    } else if (is_dump && (a == "--limit" || a == "--points")) {
      if (!next(v) || !parse_count(v, a == "--limit" ? dump.limit : dump.points)) return a + " needs a count";
    } else if (!a.empty() && a[0] == '-') {
      return "unknown option " + a;
    } else if (dataset.empty()) {
      dataset = a;
    } else {
      return "unexpected argument " + a;
    }
  }
  if (dataset.empty()) return "no DATASET given";
  if (is_dump && dump.topic.empty()) return "dump needs --topic";
  info.dataset = dump.dataset = dataset;
  return "";
}

}  // namespace

int run_slict_data(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      out << kUsage;
      return 0;
    }
  }
  if (args.empty() || (args[0] != "info" && args[0] != "dump")) {
    err << "slict_data: " << (args.empty() ? "no command given" : "unknown command " + args[0]) << "\n" << kUsage;
    return 2;
  }
  InfoArgs info;
  DumpArgs dump;
  const std::string bad = parse(args, info, dump);
  if (!bad.empty()) {
    err << "slict_data " << args[0] << ": " << bad << "\n" << kUsage;
    return 2;
  }
  const Status st = args[0] == "info" ? run_info(info, out) : run_dump(dump, out);
  if (!st.ok()) {
    out.flush();
    err << "slict_data " << args[0] << ": error: " << st.error().to_string() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace slict::data
