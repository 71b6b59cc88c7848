#pragma once
// Command line of slict_eval (parsing and running, so tests can drive it without a process).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "slict/cli/cli.hpp"
#include "slict/eval/options.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::eval {

struct CliArgs {
  std::vector<std::string> est_paths;                    // --est, repeatable: each against the one reference
  std::string ref_path;
  std::string est_format = "auto", ref_format = "auto";  // tum | kitti | auto
  std::string kitti_times_est, kitti_times_ref;          // times files for KITTI inputs ("" = none)
  std::optional<AssociationMode> association;            // unset: index when a KITTI input has no times
  EvalOptions options;
  /// --align-with EST REF: every estimate moved by the alignment of EST on REF (of --align's kind) and not
  /// aligned itself: robots on one map, measured in the frame of the anchor robot's alignment.
  std::vector<std::string> align_with;
  std::string json_path;                                 // "-" = stdout
  std::vector<std::string> plot_paths;
  bool quiet = false;
};

/// Adds slict_eval's flags to `app` (the tools' CLI11 style, slict/cli/cli.hpp), filling `args`.
void add_cli_options(CLI::App& app, CliArgs& args);
/// Parses argv[1..] with those flags. Errors name the flag and the bad value.
Result<CliArgs> parse_cli(const std::vector<std::string>& args);
/// Reads, evaluates, writes; returns the process exit status (0 ok, 1 failure) and reports on `out`/`err`.
int run_cli(const CliArgs& args, std::ostream& out, std::ostream& err);

}  // namespace slict::eval
