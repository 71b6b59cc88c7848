// slict_eval: ATE / RPE of an estimated trajectory against a reference (see cli.hpp).
#include <iostream>

#include "slict/eval/cli.hpp"

int main(int argc, char** argv) {
  slict::eval::CliArgs args;
  CLI::App app{"", "slict_eval"};
  slict::cli::configure(app);
  slict::eval::add_cli_options(app, args);
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  return slict::eval::run_cli(args, std::cout, std::cerr);
}
