#pragma once
// slict_map_client: the map server's services from the command line (query, associate, region, export,
// stats), for people (text) and scripts (--json). Exit status: 0 answered, 1 an error reply (its message on
// stderr), 2 bad arguments or input files, 3 no map server or no reply within --timeout.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "slict/dds/security.hpp"
#include "slict/dds/types.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::nodes {

struct MapClientArgs {
  uint32_t domain = 0;
  std::string dds_config;
  dds::SecurityOptions security;  // identity empty: slict_map_client
  std::string ns = "/slict";
  double timeout = 10;  // s, for the service to appear and for each reply
  bool json = false;
  int repeat = 1;       // query / associate: calls made; > 1 also prints the latency p50 / p99 / max
  // query, region
  std::vector<double> box;     // xmin ymin zmin xmax ymax zmax
  std::vector<double> sphere;  // cx cy cz r
  int depth = -1;
  uint32_t min_points = 0;
  std::string out;             // region: PLY or PCD file of the cloud
  // associate
  std::string points_file;     // PLY, PCD (fields x y z) or text (x y z per line)
  std::vector<std::string> points;  // "x,y,z", repeatable
  // export
  std::string directory;
  std::string formats;
  // stats
  int64_t robot = -1;
};

/// A reply as slict_map_client reads it: the verdict, the server's message, and what it prints (--json, text).
struct MapReply {
  bool success = false;
  std::string message;
  nlohmann::json json;
  std::vector<std::string> text;
};
/// What --json prints of a reply.
std::string reply_json_text(const nlohmann::json& j);
MapReply query_reply(const dds::QuerySurfelsResponseDds& r);
MapReply associate_reply(const dds::AssociateResponseDds& r);
/// Also the reply's cloud as a point table (the surfels whose bytes are all there).
MapReply region_reply(const dds::GetRegionResponseDds& r, int depth, mapping::PointTable& table);
MapReply export_reply(const dds::ExportMapResponseDds& r);
MapReply stats_reply(const dds::GetMapStatsResponseDds& r);

/// Adds the subcommands and their options to `app`.
void add_map_client_commands(CLI::App& app, MapClientArgs& args);
/// Runs the subcommand `app` parsed; returns the exit status.
int run_map_client(const CLI::App& app, const MapClientArgs& args);

}  // namespace slict::nodes
