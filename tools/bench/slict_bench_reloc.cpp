// slict_bench_reloc: relocalisation in a simulated saved map (BENCHMARK.md "Relocalisation"). The map: the
// scenario's drive, a true keyframe (deskewed with the true trajectory) every --spacing m, added to a Relocalizer
// with the default loop.relocalization options. Then --starts random starts near the path (a keyframe position
// moved by up to --offset m, any yaw, roll and pitch up to 2 deg; a standing body's sweep with another noise seed)
// and --outside starts at least --away m from every keyframe in the world's box; each relocalised once.
// Prints the success rate, the wrong locks (a success farther than 0.1 m or 0.5 deg from the truth, or any
// success from outside), and the wall and CPU time per relocalisation (p50, p99, max).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "slict/interfaces/lie.hpp"
#include "slict/loop/relocalizer.hpp"
#include "slict/sim/keyframes.hpp"
#include "slict/sim/scenario.hpp"

namespace {

using namespace slict;
using Clock = std::chrono::steady_clock;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q * static_cast<double>(v.size())) - 1;
  return v[static_cast<size_t>(std::clamp(rank, 0.0, static_cast<double>(v.size()) - 1))];
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Tally {
  int attempts = 0, successes = 0, wrong = 0;
  std::vector<double> wall_ms, cpu_ms;
  void print(const char* name) const {
    std::printf("%-8s %3d starts: %3d succeeded (%.0f %%), %d wrong locks; wall ms p50 %.0f p99 %.0f max %.0f; "
                "cpu ms p50 %.0f p99 %.0f\n",
                name, attempts, successes, attempts > 0 ? 100.0 * successes / attempts : 0.0, wrong,
                quantile(wall_ms, 0.5), quantile(wall_ms, 0.99), quantile(wall_ms, 1.0), quantile(cpu_ms, 0.5),
                quantile(cpu_ms, 0.99));
  }
};

/// Relocalises a standing body's sweep at each pose; `inside` says whether a success may be right.
int run(const loop::Relocalizer& reloc, const sim::Simulation& sim, const std::vector<Pose>& poses, bool inside,
        uint64_t seed, bool verbose, Tally& tally) {
  const sim::SimLidarOptions& lidar = sim.scenario().sensors.lidars.at(0);
  for (size_t i = 0; i < poses.size(); ++i) {
    Keyframe q;
    q.id = i;
    q.stamp = Time::from_ns(1'000'000'000);
    // The odometry's own frame: the true roll and pitch, an arbitrary yaw and position.
    q.T_world_body = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(1.0 + static_cast<double>(i), Eigen::Vector3d::UnitZ())) *
                              loop::tilt_of(poses[i].q),
                          Eigen::Vector3d::Zero());
    q.cloud_body = std::make_shared<const PointCloud>(sim::standing_scan(sim.world(), lidar, poses[i], q.stamp, seed + i));
    const auto w0 = Clock::now();
    const double c0 = cpu_seconds();
    auto r = reloc.relocalize(q);
    tally.cpu_ms.push_back(1e3 * (cpu_seconds() - c0));
    tally.wall_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - w0).count());
    if (!r.ok()) {
      std::fprintf(stderr, "relocalize: %s\n", r.error().message.c_str());
      return 1;
    }
    ++tally.attempts;
    const Pose d = poses[i].inverse() * r->T_map_body;
    const double t_err = d.p.norm();
    const double r_err = lie::log_quat(d.q).norm() * 180.0 / 3.14159265358979323846;
    if (r->success) {
      ++tally.successes;
      if (!inside || t_err > 0.1 || r_err > 0.5) ++tally.wrong;
    }
    if (verbose) {
      std::printf("%s %3zu %s err %.3f m %.3f deg, %zu tried, %.0f ms: %s\n", inside ? "inside " : "outside", i,
                  r->success ? "ok  " : "fail", t_err, r_err, r->candidates, tally.wall_ms.back(), r->reason.c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"slict_bench_reloc: relocalisation success rate and time in a simulated saved map"};
  std::string scenario = "urban_loop";
  double duration = 52.0, spacing = 2.0, offset = 2.0, away = 45.0;
  int starts = 50, outside = 0, seed = 21;
  bool verbose = false;
  app.add_option("--scenario", scenario, "simulator scenario of the map")->capture_default_str();
  app.add_option("--duration", duration, "seconds of the drive that makes the map")->capture_default_str();
  app.add_option("--spacing", spacing, "m between map keyframes")->capture_default_str();
  app.add_option("--starts", starts, "random starts near the path")->capture_default_str();
  app.add_option("--offset", offset, "m, largest horizontal offset of a start from a keyframe")->capture_default_str();
  app.add_option("--outside", outside, "random starts away from the path")->capture_default_str();
  app.add_option("--away", away, "m from every keyframe, at least, for an outside start")->capture_default_str();
  app.add_option("--seed", seed, "seed of the start poses (the noise seeds follow from it)")->capture_default_str();
  app.add_flag("--verbose", verbose, "one line per start");
  CLI11_PARSE(app, argc, argv);

  auto options = sim::preset_scenario(scenario);
  if (!options.ok()) {
    std::fprintf(stderr, "%s\n", options.error().message.c_str());
    return 1;
  }
  options->duration = Duration::seconds(duration);
  auto sim = sim::Simulation::create(*options);
  if (!sim.ok()) {
    std::fprintf(stderr, "%s\n", sim.error().message.c_str());
    return 1;
  }
  const std::vector<Keyframe> keyframes = sim::true_keyframes(**sim, spacing);
  auto reloc = loop::Relocalizer::create(loop::RelocalizationOptions{});
  if (!reloc.ok()) return 1;
  const auto a0 = Clock::now();
  for (const Keyframe& kf : keyframes) {
    if (const Status s = reloc->add_map_keyframe(kf); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return 1;
    }
  }
  const double add_ms = std::chrono::duration<double, std::milli>(Clock::now() - a0).count();
  std::printf("map: %s, %.0f s, %zu keyframes every %.1f m; adding them took %.0f ms (%.2f ms each)\n",
              scenario.c_str(), duration, keyframes.size(), spacing, add_ms, add_ms / static_cast<double>(keyframes.size()));

  sim::StartPoseOptions near;
  near.count = static_cast<size_t>(starts);
  near.seed = static_cast<uint64_t>(seed);
  Tally inside;
  if (run(*reloc, **sim, sim::starts_near((*sim)->world(), keyframes, offset, near), true,
          10000 + static_cast<uint64_t>(seed) * 1000, verbose, inside) != 0) {
    return 1;
  }
  inside.print("inside");
  if (outside > 0) {
    Eigen::AlignedBox2d region;
    for (const Keyframe& kf : keyframes) region.extend(kf.T_world_body.p.head<2>());
    region.extend(region.min() - Eigen::Vector2d(60, 60));
    region.extend(region.max() + Eigen::Vector2d(60, 60));
    sim::StartPoseOptions far = near;
    far.count = static_cast<size_t>(outside);
    far.seed = static_cast<uint64_t>(seed) + 1;
    const double height = keyframes.empty() ? 1.8 : keyframes.front().T_world_body.p.z();
    Tally out;
    if (run(*reloc, **sim, sim::starts_away((*sim)->world(), keyframes, region, away, height, far), false,
            20000 + static_cast<uint64_t>(seed) * 1000, verbose, out) != 0) {
      return 1;
    }
    out.print("outside");
  }
  return 0;
}
