#include "slict/cli/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace slict::cli {

double json_float(float v) {
  if (!std::isfinite(v)) return static_cast<double>(v);
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf) - 1, v);  // the shortest text that reads back as v
  if (ec != std::errc()) return static_cast<double>(v);
  *end = '\0';
  return std::strtod(buf, nullptr);
}

std::string json_text(const Json& j, int indent) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace slict::cli
