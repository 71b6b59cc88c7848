#pragma once
// YAML front-end of options.hpp. Only tools and components include this.
#include <string>
#include <vector>

#include "slict/interfaces/options.hpp"

namespace slict {

/// One `--set key=value` override: a dotted path into the YAML tree (list items by index:
/// `sensors.lidars.0.topic=/os_cloud`), value in YAML syntax.
struct OptionOverride {
  std::string path;
  std::string value;
  /// Parses "a.b.c=value"; a list element is "a.b[2].c" or "a.b.2.c". Errors name the text when there is
  /// no '=', the key is empty or an index is not a number.
  static Result<OptionOverride> parse(const std::string& text);
};

/// Loads `options` from YAML text (defaults stay where a key is absent), after applying `overrides`.
/// Rejects unknown keys, wrong types and out-of-range values with the full key path in the message,
/// then runs validate() of every group. `source` names the text in messages (e.g. the file path).
Status load_options_from_string(const std::string& yaml, Options& options, const std::string& source,
                                const std::vector<OptionOverride>& overrides = {});
Status load_options_from_file(const std::string& path, Options& options,
                              const std::vector<OptionOverride>& overrides = {});
/// The effective configuration as YAML (every key, with defaults), loadable again.
std::string options_to_yaml(Options& options);

}  // namespace slict
