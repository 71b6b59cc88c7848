// slict_loop_server: the loop server: keyframes in, loop closure and pose graph, corrections out (a slict component in its own process).
#include "node_common.hpp"

int main(int argc, char** argv) {
  slict::nodes::block_stop_signals();
  CLI::App app{"slict_loop_server: the loop server: keyframes in, loop closure and pose graph, corrections out"};
  slict::nodes::NodeArgs args;
  slict::nodes::add_common_options(app, args, false, true);
  app.add_option("--store", args.store,
                 "keyframe store (SQLite) the loop server keeps its keyframes and correction ids in; when it exists, "
                 "the pose graph is rebuilt from it at start (default: none, a restart starts a new graph)")
      ->type_name("FILE");
  if (auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  slict::nodes::ComponentChoice choice;
  choice.loop_server = true;
  return slict::nodes::run_components("slict_loop_server", args, choice);
}
