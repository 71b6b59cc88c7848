#pragma once
// JSON in the tools, through nlohmann-json: objects keep their keys in insertion order (the documented
// layouts of slict_data's output, slict_eval's report and slict_offline's report.json), non-finite numbers
// are written as null, and text that is not UTF-8 (a frame id read from a bag) is replaced, not thrown on.
#include <string>

#include <nlohmann/json.hpp>

namespace slict::cli {

using Json = nlohmann::ordered_json;

/// A float as the double its shortest decimal text reads back as, so 0.1f is written 0.1 and not
/// 0.10000000149011612 (the float read back from either is the same).
double json_float(float v);

/// `j` as text: compact on one line (indent < 0) or indented by `indent` spaces.
std::string json_text(const Json& j, int indent = -1);

}  // namespace slict::cli
