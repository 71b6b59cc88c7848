#include "slict/cli/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace slict::cli {
namespace {

constexpr const char* kFooter =
    "Exit status: 0 ok, 1 the run failed, 2 bad command line.";

void allow_extras(CLI::App& app) {
  app.allow_extras();
  for (CLI::App* sub : app.get_subcommands({})) allow_extras(*sub);
}

/// Parses `args` (argv[1..]); what CLI11 did not take is an error naming the first of it: "unknown flag
/// --bogus" or "unexpected argument 'stray'".
void parse_args(CLI::App& app, std::vector<std::string> args) {
  allow_extras(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes them reversed
  app.parse(args);
  const std::vector<std::string> left = app.remaining(true);
  if (left.empty()) return;
  const std::string& first = left.front();
  throw CLI::ExtrasError(first.size() > 1 && first[0] == '-' ? "unknown flag " + first
                                                             : "unexpected argument '" + first + "'",
                         CLI::ExitCodes::ExtrasError);
}

}  // namespace

std::string version() { return std::string("slict ") + SLICT_VERSION; }

void configure(CLI::App& app) {
  app.set_version_flag("--version", version());
  app.footer(kFooter);
}

std::optional<int> parse(CLI::App& app, const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    parse_args(app, args);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion&) {
    out << version() << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    err << app.get_name() << ": " << e.what() << "\n(see " << app.get_name() << " --help)\n";
    return kExitUsage;
  }
  return std::nullopt;
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  if (app.get_name().empty() && argc > 0) app.name(std::filesystem::path(argv[0]).filename().string());
  return parse(app, std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
}

Status parse_or_error(CLI::App& app, const std::vector<std::string>& args) {
  try {
    parse_args(app, args);
  } catch (const CLI::ParseError& e) {
    return make_error(ErrorCode::kInvalidArgument, e.what());
  }
  return ok_status();
}

CLI::Option* add_set(CLI::App& app, std::vector<OptionOverride>& overrides, const std::string& what) {
  const CLI::Validator key_value(
      [](std::string& text) {
        const auto o = OptionOverride::parse(text);
        return o.ok() ? std::string() : o.error().message;
      },
      "");
  return app
      .add_option_function<std::vector<std::string>>(
          "--set",
          [&overrides](const std::vector<std::string>& items) {
            for (const std::string& s : items) overrides.push_back(*OptionOverride::parse(s));
          },
          what)
      ->check(key_value)
      ->type_name("KEY=VALUE");
}

int fail(const std::string& program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program.c_str(), message.c_str());
  return kExitFailure;
}

}  // namespace slict::cli
