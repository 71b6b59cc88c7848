#pragma once
// slict_data: inspect recorded datasets (bags, KITTI raw folders). The commands live here so tests can
// run them in-process; slict_data_main.cpp only forwards argv.
#include <iosfwd>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"

namespace slict::data {

/// Runs `slict_data <args...>`; returns the process exit status (0 ok, 1 error, 2 bad arguments).
int run_slict_data(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

struct InfoArgs {
  std::string dataset;
  bool json = false;
};

struct DumpArgs {
  std::string dataset;
  std::string topic;
  uint64_t limit = 0;     // messages; 0 = all
  uint64_t points = 5;    // points printed per cloud
  bool raw = false;       // raw field values instead of decoded slict points
};

Status run_info(const InfoArgs& args, std::ostream& out);
Status run_dump(const DumpArgs& args, std::ostream& out);

}  // namespace slict::data
