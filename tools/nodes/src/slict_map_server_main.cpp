// slict_map_server: the map server: keyframes and corrections in, the global surfel map, its store, snapshots, exports and map services (a slict component in its own process).
#include "node_common.hpp"

int main(int argc, char** argv) {
  slict::nodes::block_stop_signals();
  CLI::App app{"slict_map_server: the map server: keyframes and corrections in, the global surfel map, its store, snapshots, exports and map services"};
  slict::nodes::NodeArgs args;
  slict::nodes::add_common_options(app, args, false, true);
  app.add_option("--snapshot-period", args.snapshot_period, "s between map snapshots on /slict/map (0: none)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--store", args.store,
                 "keyframe store (SQLite) to write and, when it exists, to rebuild the map from at start "
                 "(default with --out: DIR/keyframes.db)")
      ->type_name("FILE");
  app.add_option("--dump-queried-maps", args.query_dump_dir,
                 "test hook: save the map each query was answered from, once per map version, into DIR")
      ->check(CLI::ExistingDirectory);
  if (auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  slict::nodes::ComponentChoice choice;
  choice.map_server = true;
  return slict::nodes::run_components("slict_map_server", args, choice);
}
