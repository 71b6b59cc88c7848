// slict_offline --mcap: the binary on a simulated sequence writes the run as MCAP; the independent npm
// reader (check_offline_mcap.js: @mcap/core, @foxglove/rosmsg2-serialization) checks its topics, schemas and
// contents against the run's other outputs. A file that cannot be created is an error naming --mcap.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "sim_sequence.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;

struct Output {
  int status = -1;
  std::string text;
};

Output run(const std::string& cmd) {
  Output o;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return o;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), p)) o.text.append(buf, n);
  const int s = pclose(p);
  o.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return o;
}

std::string offline(const std::string& bag, const std::string& out, const std::string& mcap) {
  return std::string(SLICT_OFFLINE_BIN) + " --quiet --config " + SLICT_SOURCE_DIR + "/config/sim.yaml --input " + bag +
         " --out " + out + " --mcap " + mcap;
}

TEST(OfflineMcap, TheRunReadsBackWithTheNpmReader) {
#ifndef SLICT_NODE_EXECUTABLE
  GTEST_SKIP() << "node/npm not found: the @mcap/core cross-check is not built";
#else
  const test::Sequence seq = test::simulate("urban_loop", 8.0, "mcap8");
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "offline" / "mcap8" / "run";
  const std::string mcap = (dir / "run.mcap").string();
  const Output o = run(offline(seq.bag, dir.string(), mcap));
  ASSERT_EQ(o.status, 0) << o.text;
  const Output check = run("NODE_PATH='" + std::string(SLICT_NODE_PATH) + "' '" + SLICT_NODE_EXECUTABLE + "' '" +
                           SLICT_OFFLINE_SCRIPTS + "/check_offline_mcap.js' '" + mcap + "' '" + dir.string() + "'");
  EXPECT_EQ(check.status, 0) << check.text;
  EXPECT_EQ(check.text.rfind("ok: ", 0), 0u) << check.text;
  std::printf("%s", check.text.c_str());
#endif
}

TEST(OfflineMcap, AFileThatCannotBeCreatedIsNamed) {
  const test::Sequence seq = test::simulate("urban_loop", 1.5, "mcap_bad");
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "offline" / "mcap_bad" / "run";
  const Output o = run(offline(seq.bag, dir.string(), "/nonexistent_dir/run.mcap"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(o.text.find("--mcap"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("/nonexistent_dir/run.mcap"), std::string::npos) << o.text;
}

}  // namespace
}  // namespace slict
