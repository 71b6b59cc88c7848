// slict_config: check a configuration file and print its effective values, or print the reference of
// every key (config/README.md embeds it).
#include <cstdio>
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/cli/cli.hpp"
#include "slict/interfaces/options_yaml.hpp"

int main(int argc, char** argv) {
  CLI::App app{"slict_config: check a slict configuration, or print the reference of every key", "slict_config"};
  slict::cli::configure(app);
  app.require_subcommand(1);
  std::string path;
  std::vector<slict::OptionOverride> overrides;
  CLI::App* check = app.add_subcommand("check", "load FILE, report problems, print the effective YAML");
  check->add_option("FILE", path, "the configuration")->required();
  slict::cli::add_set(*check, overrides, "override one key: --set odometry.max_iterations=8 (repeatable)");
  app.add_subcommand("reference", "print every key as a markdown table");
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  slict::app::SystemOptions options;
  if (!check->parsed()) {
    std::fputs(slict::options_reference_markdown(options).c_str(), stdout);
    return slict::cli::kExitOk;
  }
  const slict::Status s = slict::load_options_from_file(path, options, overrides);
  if (!s.ok()) return slict::cli::fail("slict_config", s.error().message);
  std::fputs(slict::options_to_yaml(options).c_str(), stdout);
  return slict::cli::kExitOk;
}
