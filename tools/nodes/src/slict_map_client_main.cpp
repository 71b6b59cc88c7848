// slict_map_client: query the map server (surfels in a box or sphere, point association, a region as a
// cloud, export, statistics) over DDS.
#include "map_client.hpp"
#include "node_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"slict_map_client: query the map server over DDS (its services in the ROS 2 layout)"};
  slict::nodes::MapClientArgs args;
  slict::nodes::add_map_client_commands(app, args);
  if (auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  return slict::nodes::run_map_client(app, args);
}
