// slict_config: check a configuration file and print its effective values, or print the reference of
// every key (config/README.md embeds it).
#include <cstdio>
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"

namespace {

constexpr const char* kUsage =
    "usage: slict_config check FILE [--set key=value ...]   load FILE, report problems, print the effective YAML\n"
    "       slict_config reference                           print every key as a markdown table\n";

int check(const std::string& path, const std::vector<std::string>& sets) {
  std::vector<slict::OptionOverride> overrides;
  for (const auto& s : sets) {
    auto o = slict::OptionOverride::parse(s);
    if (!o.ok()) {
      std::fprintf(stderr, "slict_config: %s\n", o.error().message.c_str());
      return 2;
    }
    overrides.push_back(*o);
  }
  slict::app::SystemOptions options;
  const slict::Status s = slict::load_options_from_file(path, options, overrides);
  if (!s.ok()) {
    std::fprintf(stderr, "slict_config: %s\n", s.error().message.c_str());
    return 1;
  }
  std::fputs(slict::options_to_yaml(options).c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "reference" && args.size() == 1) {
    slict::app::SystemOptions options;
    std::fputs(slict::options_reference_markdown(options).c_str(), stdout);
    return 0;
  }
  if (args[0] == "check" && args.size() >= 2) {
    std::vector<std::string> sets;
    for (size_t i = 2; i < args.size(); ++i) {
      if (args[i] == "--set" && i + 1 < args.size()) {
        sets.push_back(args[++i]);
      } else {
        std::fprintf(stderr, "slict_config: unexpected argument '%s'\n%s", args[i].c_str(), kUsage);
        return 2;
      }
    }
    return check(args[1], sets);
  }
  std::fprintf(stderr, "slict_config: unknown command '%s'\n%s", args[0].c_str(), kUsage);
  return 2;
}
