// slict_eval: ATE / RPE of an estimated trajectory against a reference (see cli.hpp).
#include <iostream>
#include <string>
#include <vector>

#include "slict/eval/cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const auto parsed = slict::eval::parse_cli(args);
  if (!parsed.ok()) {
    std::cerr << "slict_eval: " << parsed.error().message << "\n" << slict::eval::cli_usage();
    return 2;
  }
  return slict::eval::run_cli(*parsed, std::cout, std::cerr);
}
