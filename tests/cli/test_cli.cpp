// The one command-line style of every slict executable (tools/README.md "Command line"), run as a user runs
// them: --help, --version, an unknown flag, a missing required flag, a failed run, and their exit statuses.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tool_paths.hpp"

namespace {

struct ToolRun {
  int status = -1;  // exit status
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs `path args` with stdout and stderr in files; the exit status.
ToolRun run(const std::string& path, const std::string& args) {
  const std::filesystem::path dir = std::filesystem::path(SLICT_TEST_TMP_DIR) / "cli";
  std::filesystem::create_directories(dir);
  // ctest runs this file's tests in parallel processes, several of them running the same tool: the files
  // carry the process id and a count so that no two runs share one.
  static int count = 0;
  const std::string name = std::filesystem::path(path).filename().string() + "." + std::to_string(getpid()) + "." +
                           std::to_string(count++);
  const std::string out = (dir / (name + ".out")).string(), err = (dir / (name + ".err")).string();
  const int s = std::system((path + " " + args + " > " + out + " 2> " + err + " < /dev/null").c_str());
  ToolRun r;
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class EveryTool : public testing::TestWithParam<ToolPath> {};

TEST_P(EveryTool, HelpExitsZeroAndDescribesTheTool) {
  const ToolRun r = run(GetParam().path, "--help");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "Usage: " + GetParam().name)) << r.out;
  EXPECT_TRUE(has(r.out, "--version")) << r.out;
  EXPECT_TRUE(has(r.out, "Exit status: 0 ok, 1 the run failed, 2 bad command line.")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_P(EveryTool, VersionIsTheProjectVersion) {
  const ToolRun r = run(GetParam().path, "--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, std::string("slict ") + SLICT_PROJECT_VERSION + "\n");
}

TEST_P(EveryTool, AnUnknownFlagIsAUsageErrorNamingIt) {
  const ToolRun r = run(GetParam().path, "--no-such-flag 3");
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, GetParam().name + ": ")) << r.err;
  // Tools with sub-commands or required flags may name those first; the others name the flag.
  static const std::map<std::string, std::string> kFirstComplaint = {
      {"slict_data", "A subcommand is required"}, {"slict_config", "A subcommand is required"},
      {"slict_eval", "--est is required"},         {"slict_map", "--trajectory is required"},
      {"slict_offline", "--config is required"},   {"slict_remap", "--keyframes is required"},
      {"slict_record", "--out is required"},
      {"slict_odometry", "--config is required"},  {"slict_map_server", "--config is required"},
      {"slict_loop_server", "--config is required"}, {"slict_container", "--components is required"}};
  const auto it = kFirstComplaint.find(GetParam().name);
  EXPECT_TRUE(has(r.err, it == kFirstComplaint.end() ? "unknown flag --no-such-flag" : it->second)) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Tools, EveryTool, testing::ValuesIn(tool_paths()),
                         [](const testing::TestParamInfo<ToolPath>& p) { return p.param.name; });

std::string tool(const std::string& name) {
  for (const ToolPath& t : tool_paths()) {
    if (t.name == name) return t.path;
  }
  ADD_FAILURE() << name << " is not built";
  return "false";
}

TEST(Cli, AnUnknownFlagIsNamedOnceTheRequiredOnesAreThere) {
  const std::string tmp = SLICT_TEST_TMP_DIR;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"slict_data", "info x.bag --bogus"},
      {"slict_config", "check x.yaml --bogus"},
      {"slict_eval", "--est a --ref b --bogus"},
      {"slict_map", "--kitti d --trajectory t --bogus"},
      {"slict_offline", "--config c --input i --out o --bogus"},
      {"slict_remap", "--keyframes k --poses p --out o --bogus"},
      {"slict_container", "--config c --components odometry --bogus"},
  };
  for (const auto& [name, args] : cases) {
    const ToolRun r = run(tool(name), args);
    EXPECT_EQ(r.status, 2) << name;
    EXPECT_TRUE(has(r.err, name + ": unknown flag --bogus")) << name << ": " << r.err;
  }
}

TEST(Cli, BadValuesAreUsageErrorsNamingTheFlag) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"slict_sim", "--lidars 5", "--lidars: Value 5 not in range 1 to 2"},
      {"slict_sim", "--format db3", "--format: db3 not in {bag,mcap}"},
      {"slict_sim", "--seed", "--seed: 1 required"},
      {"slict_sim", "stray", "unexpected argument 'stray'"},
      {"slict_offline", "--config c --input i --out o --set nokey", "--set: --set expects key=value"},
      {"slict_offline", "--config c --input i --out o --max-scans 0", "--max-scans"},
      {"slict_eval", "--est a --ref b --align affine", "--align"},
      {"slict_remap", "--keyframes k --poses p --out o --vdb-depth 13", "--vdb-depth"},
      {"slict_map", "--kitti a --scans b --trajectory t", "--kitti excludes --scans"},
      {"slict_container", "--config c --components odometry,planner", "unknown component 'planner'"},
      {"slict_record", "--out x.mcap --domain 300", "--domain"},
  };
  for (const auto& [name, args, message] : cases) {
    const ToolRun r = run(tool(name), args);
    EXPECT_EQ(r.status, 2) << name << " " << args;
    EXPECT_TRUE(has(r.err, name + ": ")) << r.err;
    EXPECT_TRUE(has(r.err, message)) << name << " " << args << ": " << r.err;
  }
}

TEST(Cli, AFailedRunExitsOne) {
  const std::string missing = std::string(SLICT_TEST_TMP_DIR) + "/cli/no_such_file";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"slict_data", "info " + missing + ".bag"},
      {"slict_config", "check " + missing + ".yaml"},
      {"slict_eval", "--est " + missing + ".tum --ref " + missing + ".tum"},
      {"slict_offline", "--config " + std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml --input " + missing +
                            ".bag --out " + std::string(SLICT_TEST_TMP_DIR) + "/cli/offline_out --quiet"},
      {"slict_remap", "--keyframes " + missing + " --poses " + missing + ".tum --out " + missing + "_out"},
      {"slict_sim", "--scenario " + missing + ".yaml --quiet"},
  };
  for (const auto& [name, args] : cases) {
    const ToolRun r = run(tool(name), args);
    EXPECT_EQ(r.status, 1) << name << " " << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind(name, 0), 0u) << r.err;
    EXPECT_TRUE(has(r.err, "no_such_file")) << name << ": " << r.err;
  }
}

TEST(Cli, AnAnchorRobotTheServersDoNotServeIsRefusedBeforeAnyDdsTraffic) {
  const ToolRun r = run(tool("slict_container"), "--config " + std::string(SLICT_SOURCE_DIR) +
                                                     "/config/sim.yaml --components map_server,loop_server "
                                                     "--robots 0,1 --set fleet.anchor_robot=3");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "fleet.anchor_robot: robot 3 is not among the robots served")) << r.err;
}

}  // namespace
