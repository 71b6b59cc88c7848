// slict_sim: makes a simulated lidar-inertial sequence (see --help).
#include <iostream>
#include <memory>

#include <tbb/global_control.h>

#include "slict/sim/cli.hpp"

int main(int argc, char** argv) {
  slict::sim::CliOptions cli;
  CLI::App app{"", "slict_sim"};
  slict::cli::configure(app);
  slict::sim::add_cli_options(app, cli);
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  std::unique_ptr<tbb::global_control> threads;
  if (cli.threads > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(cli.threads));
  }
  const slict::Status s = slict::sim::run_cli(cli, std::cout);
  if (!s.ok()) return slict::cli::fail("slict_sim", s.error().to_string());
  return slict::cli::kExitOk;
}
