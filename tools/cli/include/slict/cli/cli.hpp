#pragma once
// The command line every slict executable shares (CLI11): `--help`, `--version`, `--config FILE` with
// `--set key=value` where a tool takes a configuration, errors that name the flag at fault, and one rule for
// exit statuses (tools/README.md):
//   0  the run (or --help / --version) succeeded
//   1  the run failed: bad data, a file that cannot be read or written, a configuration key out of range
//   2  bad command line: an unknown flag, a missing or malformed value, a missing required flag
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "slict/interfaces/options_yaml.hpp"

namespace slict::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// "slict <project version>", what every executable's --version prints.
std::string version();

/// Gives `app` slict's conventions: --version, and a footer with the exit statuses.
void configure(CLI::App& app);

/// Parses argv; returns the exit status when main should return at once: kExitOk after --help or
/// --version (printed on stdout), kExitUsage after a bad command line ("<name>: <message>" on stderr).
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);
/// The same over `args` (argv[1..]) with the text written to `out` / `err` (for tests and sub-commands).
std::optional<int> parse(CLI::App& app, const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// Parses `args` into an error naming the flag at fault (what parse() prints), or ok; --help and --version
/// are not special here.
Status parse_or_error(CLI::App& app, const std::vector<std::string>& args);

/// `--set KEY=VALUE` (repeatable) into `overrides`, each checked as it is parsed (the error names --set).
CLI::Option* add_set(CLI::App& app, std::vector<OptionOverride>& overrides, const std::string& what);

/// Prints "<program>: <message>" on stderr; returns kExitFailure.
int fail(const std::string& program, const std::string& message);

}  // namespace slict::cli
