// The whole pipeline and the command line, on trajectories with known answers.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "slict/cli/json.hpp"
#include "slict/eval/cli.hpp"
#include "slict/eval/evaluation.hpp"
#include "slict/eval/json_report.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

using test::curve;

std::vector<StampedPose> transformed(const std::vector<StampedPose>& in, const Pose& T, double scale) {
  std::vector<StampedPose> out;
  for (const auto& sp : in) out.push_back({sp.stamp, Pose(T.q * sp.pose.q, scale * (T.q * sp.pose.p) + T.p)});
  return out;
}

const Pose kOffset(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, -0.3, 1).normalized())),
                   Eigen::Vector3d(3, -4, 12));

TEST(Evaluate, IdenticalTrajectoriesScoreZero) {
  const auto ref = curve(200);
  for (const AlignMode mode : {AlignMode::kNone, AlignMode::kSe3, AlignMode::kSim3}) {
    EvalOptions o;
    o.align = mode;
    const auto ev = evaluate(ref, ref, o);
    ASSERT_TRUE(ev.ok()) << ev.error().message;
    EXPECT_EQ(ev->association.pairs.size(), 200u);
    EXPECT_LT(ev->ate.translation_m.max, 1e-12);
    EXPECT_LT(ev->ate.rotation_deg.max, 1e-9);
    EXPECT_LT(ev->rpe_frames.translation_m.max, 1e-12);
    EXPECT_LT(ev->rpe_segments.translation_pct, 1e-9);
    EXPECT_GT(ev->rpe_segments.count, 0u);
  }
}

TEST(Evaluate, PureOffsetVanishesAfterSe3AndIsExactWithout) {
  const auto ref = curve(200);
  const Pose T(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.5, -2.0, 0.5));
  const auto est = transformed(ref, T, 1.0);
  EvalOptions o;
  o.align = AlignMode::kNone;
  const auto raw = evaluate(est, ref, o);
  ASSERT_TRUE(raw.ok());
  const double offset = std::sqrt(1.5 * 1.5 + 2.0 * 2.0 + 0.5 * 0.5);
  EXPECT_NEAR(raw->ate.translation_m.rmse, offset, 1e-12);
  EXPECT_NEAR(raw->ate.translation_m.min, offset, 1e-12);
  EXPECT_NEAR(raw->ate.axis_m[0].mean, -1.5, 1e-12);  // e = p_ref - p_est
  EXPECT_NEAR(raw->ate.axis_m[1].mean, 2.0, 1e-12);
  EXPECT_LT(raw->rpe_frames.translation_m.max, 1e-12);  // relative errors ignore a constant offset
  o.align = AlignMode::kSe3;
  const auto aligned = evaluate(est, ref, o);
  EXPECT_LT(aligned->ate.translation_m.max, 1e-12);
  // A rotation and a translation: SE(3) alignment removes both, including the rotation error.
  const auto rotated = evaluate(transformed(ref, kOffset, 1.0), ref, o);
  EXPECT_LT(rotated->ate.translation_m.max, 1e-10);
  EXPECT_LT(rotated->ate.rotation_deg.max, 1e-8);
  EXPECT_LT((rotated->alignment.S_ref_est.R - kOffset.R().transpose()).norm(), 1e-12);
}

TEST(Evaluate, Sim3RecoversScale) {
  const auto ref = curve(200);
  const auto est = transformed(ref, kOffset, 0.8);  // est = 0.8 * R ref + t, so S_ref_est has scale 1.25
  EvalOptions o;
  o.align = AlignMode::kSim3;
  const auto ev = evaluate(est, ref, o);
  ASSERT_TRUE(ev.ok());
  EXPECT_NEAR(ev->alignment.S_ref_est.scale, 1.25, 1e-12);
  EXPECT_LT(ev->ate.translation_m.max, 1e-10);
  EXPECT_LT(ev->rpe_segments.translation_pct, 1e-8);  // the scale is applied before relative errors
  o.align = AlignMode::kSe3;
  EXPECT_GT(evaluate(est, ref, o)->ate.translation_m.rmse, 0.5);
}

TEST(Evaluate, AlignOnFirstPosesOnly) {
  // The estimate drifts after pose 50; aligning on the first 50 keeps their error at zero and shows the
  // drift in full (a 1 m step in z on the later poses).
  const auto ref = curve(100);
  auto est = transformed(ref, kOffset, 1.0);
  for (size_t i = 50; i < est.size(); ++i) est[i].pose.p += kOffset.q * Eigen::Vector3d(0, 0, 1);
  EvalOptions o;
  o.align_first_n = 50;
  const auto ev = evaluate(est, ref, o);
  ASSERT_TRUE(ev.ok());
  EXPECT_EQ(ev->alignment_pairs, 50u);
  EXPECT_LT(ev->ate.translation_errors_m[49], 1e-10);
  EXPECT_NEAR(ev->ate.translation_errors_m[50], 1.0, 1e-10);
  EXPECT_NEAR(ev->ate.translation_m.median, 0.5, 1e-10);
}

TEST(Evaluate, ErrorsAreReported) {
  const auto ref = curve(20);
  EvalOptions o;
  EXPECT_FALSE(evaluate({}, ref, o).ok());
  auto late = ref;
  for (auto& sp : late) sp.stamp += Duration::seconds(1000);
  const auto none = evaluate(late, ref, o);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no estimate pose"), std::string::npos);
  o.segment_lengths_m = {10, -1};
  EXPECT_FALSE(evaluate(ref, ref, o).ok());
}

TEST(Evaluate, JsonHasTheSchemaAndTheNumbers) {
  const auto ref = curve(50);
  EvalOptions o;
  o.align = AlignMode::kNone;
  const auto ev = evaluate(transformed(ref, Pose(Eigen::Quaterniond::Identity(), {0, 0, 2}), 1.0), ref, o);
  const std::string json = to_json(*ev, {"est.tum", "tum"}, {"ref \"q\".tum", "tum"});
  EXPECT_EQ(json.rfind("{\n  \"schema\": \"slict_eval/1\",", 0), 0u) << json.substr(0, 80);
  EXPECT_NE(json.find("\"path\": \"ref \\\"q\\\".tum\""), std::string::npos);
  const std::string ate_key = "\"ate\": {\n    \"translation_m\": {\n      \"count\": 50,\n      \"rmse\": ";
  const size_t at = json.find(ate_key);
  ASSERT_NE(at, std::string::npos) << json;
  EXPECT_NEAR(std::stod(json.substr(at + ate_key.size(), 30)), 2.0, 1e-12);
  EXPECT_NE(json.find("\"mode\": \"none\""), std::string::npos);
}

// --- command line ---

std::string write_tum(const std::string& name, const std::vector<StampedPose>& poses) {
  const std::string path = test::tmp_path(name);
  EXPECT_TRUE(write_trajectory(path, poses, TrajectoryFormat::kTum).ok());
  return path;
}

TEST(Cli, ParsesFlagsAndRejectsBadValues) {
  const auto a = parse_cli({"--est", "e", "--ref", "r", "--align", "sim3", "--segments", "1,2,5", "--delta", "3",
                            "--tolerance", "0.02", "--align-first", "10", "--plot", "a.svg", "--plot", "b.png"});
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->options.align, AlignMode::kSim3);
  EXPECT_EQ(a->options.segment_lengths_m, (std::vector<double>{1, 2, 5}));
  EXPECT_EQ(a->options.delta_frames, 3);
  EXPECT_EQ(a->options.tolerance, Duration::milliseconds(20));
  EXPECT_EQ(a->options.align_first_n, 10);
  EXPECT_EQ(a->plot_paths.size(), 2u);
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--align", "affine"}, {"--segments", "1,,2"}, {"--segments", "1,-2"},
        {"--delta", "0"}, {"--tolerance", "x"}, {"--bogus", "1"}, {"--est"}, {"--format-est", "csv"},
        {"--ref", "a", "--ref", "b"}}) {
    // With the required flags there (but for the case that is about them), the bad one is named.
    std::vector<std::string> args = bad;
    if (bad[0] != "--est") args.insert(args.begin(), {"--est", "e"});
    if (bad[0] != "--est" && bad[0] != "--ref") args.insert(args.begin(), {"--ref", "r"});
    const auto r = parse_cli(args);
    ASSERT_FALSE(r.ok()) << bad[0];
    EXPECT_NE(r.error().message.find(bad[0]), std::string::npos) << r.error().message;
  }
}

TEST(Cli, EndToEndWithKittiEstimateAndTimes) {
  const auto ref = curve(120);
  const std::string ref_path = write_tum("cli_ref.tum", ref);
  const auto est = transformed(ref, kOffset, 1.0);
  const std::string est_path = test::tmp_path("cli_est.kitti");
  ASSERT_TRUE(write_trajectory(est_path, est, TrajectoryFormat::kKitti).ok());
  std::ofstream times(test::tmp_path("cli_times.txt"));
  for (const auto& sp : est) times << format_time_seconds(sp.stamp) << "\n";
  times.close();
  const std::string json_path = test::tmp_path("cli.json");
  const auto args = parse_cli({"--est", est_path, "--ref", ref_path, "--kitti-times-est", test::tmp_path("cli_times.txt"),
                               "--json", json_path, "--plot", test::tmp_path("cli.svg")});
  ASSERT_TRUE(args.ok());
  std::ostringstream out, err;
  ASSERT_EQ(run_cli(*args, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("pairs 120 of 120"), std::string::npos) << out.str();
  std::ifstream j(json_path);
  std::stringstream js;
  js << j.rdbuf();
  EXPECT_NE(js.str().find("\"format\": \"kitti\""), std::string::npos);
  EXPECT_NE(js.str().find("\"mode\": \"time\""), std::string::npos);
  // Without times the KITTI file is associated by index, which here gives the same pairs.
  const auto by_index = parse_cli({"--est", est_path, "--ref", ref_path, "--json", "-"});
  std::ostringstream out2;
  ASSERT_EQ(run_cli(*by_index, out2, err), 0) << err.str();
  EXPECT_NE(out2.str().find("\"mode\": \"index\""), std::string::npos);
}

TEST(Cli, FailuresExitNonZeroAndNameTheFile) {
  const std::string bad_path = test::tmp_path("cli_bad.tum");
  std::ofstream(bad_path) << "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0\n";
  const std::string good_path = write_tum("cli_good.tum", curve(10));
  std::ostringstream out, err;
  EXPECT_EQ(run_cli(*parse_cli({"--est", bad_path, "--ref", good_path}), out, err), 1);
  EXPECT_NE(err.str().find("cli_bad.tum:2:"), std::string::npos) << err.str();
  const auto no_ref = parse_cli({"--est", good_path});  // a usage error (exit status 2 in slict_eval)
  ASSERT_FALSE(no_ref.ok());
  EXPECT_NE(no_ref.error().message.find("--ref is required"), std::string::npos) << no_ref.error().message;
  EXPECT_EQ(run_cli(*parse_cli({"--est", good_path, "--ref", good_path, "--plot", test::tmp_path("x.jpg")}), out, err),
            1);
}

TEST(Cli, AlignWithMovesEveryEstimateByTheAnchorsAlignment) {
  // Two robots on one map: the map frame is offset from the world by kOffset, robot 1 drives its own curve.
  const auto ref0 = curve(60);
  auto ref1 = curve(60);
  for (StampedPose& p : ref1) p.pose.p += Eigen::Vector3d(3, -2, 0);
  const std::string ref0_path = write_tum("fleet_ref0.tum", ref0), ref1_path = write_tum("fleet_ref1.tum", ref1);
  const std::string est0_path = write_tum("fleet_est0.tum", transformed(ref0, kOffset, 1.0));
  auto est1 = transformed(ref1, kOffset, 1.0);
  est1[30].pose.p.x() += 0.6;  // one pose off by 0.6 m in the shared frame
  const std::string est1_path = write_tum("fleet_est1.tum", est1);
  std::ostringstream out, err;
  const auto shared = parse_cli({"--est", est1_path, "--ref", ref1_path, "--align-with", est0_path, ref0_path,
                                 "--json", "-"});
  ASSERT_TRUE(shared.ok()) << shared.error().message;
  ASSERT_EQ(run_cli(*shared, out, err), 0) << err.str();
  // Robot 0's alignment undoes kOffset exactly: what is left is the 0.6 m of the one pose.
  const auto json = cli::Json::parse(out.str());
  EXPECT_NEAR(json["ate"]["translation_m"]["max"].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(json["ate"]["translation_m"]["rmse"].get<double>(), 0.6 / std::sqrt(60.0), 1e-9);
  const auto missing = parse_cli({"--est", est1_path, "--ref", ref1_path, "--align-with", est0_path});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("--align-with"), std::string::npos);
}

}  // namespace
}  // namespace slict::eval
