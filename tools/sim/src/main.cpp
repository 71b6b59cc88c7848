// slict_sim: makes a simulated lidar-inertial sequence (see --help).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "slict/sim/cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const auto cli = slict::sim::parse_cli(args);
  if (!cli.ok()) {
    std::cerr << "slict_sim: " << cli.error().message << "\n(see slict_sim --help)\n";
    return 2;
  }
  if (cli->help) {
    std::cout << slict::sim::usage();
    return 0;
  }
  std::unique_ptr<tbb::global_control> threads;
  if (cli->threads > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(cli->threads));
  }
  const slict::Status s = slict::sim::run_cli(*cli, std::cout);
  if (!s.ok()) {
    std::cerr << "slict_sim: " << s.error().to_string() << "\n";
    return 1;
  }
  return 0;
}
