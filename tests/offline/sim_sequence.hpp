#pragma once
// Simulated sequences for the offline tests, made by the slict_sim binary as a user makes them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace slict::test {

struct Sequence {
  std::string bag, gt;
};

/// slict_sim --scenario NAME_OR_FILE --duration SECONDS [extra_flags] into SLICT_TEST_TMP_DIR/offline/TAG.
inline Sequence simulate(const std::string& scenario, double seconds, const std::string& tag,
                         const std::string& extra_flags = "") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "offline" / tag;
  fs::create_directories(dir);
  Sequence s{(dir / "seq.bag").string(), (dir / "seq.gt.tum").string()};
  const std::string cmd = std::string(SLICT_SIM_BIN) + " --quiet --scenario " + scenario + " --duration " +
                          std::to_string(seconds) + " --out " + s.bag + " --gt " + s.gt + " " + extra_flags;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return s;
}

}  // namespace slict::test
