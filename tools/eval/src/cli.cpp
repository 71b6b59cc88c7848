#include "slict/eval/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include "slict/cli/json.hpp"
#include "slict/eval/evaluation.hpp"
#include "slict/eval/json_report.hpp"
#include "slict/eval/plot.hpp"
#include "slict/interfaces/trajectory_io.hpp"

namespace slict::eval {
namespace {

/// "L1,L2,...": positive lengths in m.
std::string check_lengths(const std::string& s) {
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = std::min(s.find(',', start), s.size());
    const std::string item = s.substr(start, comma - start);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v)) {
      return s + ": '" + item + "' is not a number";
    }
    if (!(v > 0)) return s + ": lengths must be positive";
    start = comma + 1;
  }
  return {};
}

std::vector<double> to_lengths(const std::string& s) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = std::min(s.find(',', start), s.size());
    out.push_back(std::stod(s.substr(start, comma - start)));
    start = comma + 1;
  }
  return out;
}

void add_options(CLI::App& app, CliArgs& a) {
  app.add_option("--est", a.est_paths,
                 "estimated trajectory; repeat it to compare several against the reference (the plot's legend names "
                 "the files; --json writes an array of them)")
      ->required();
  app.add_option("--ref", a.ref_path, "reference trajectory")->required();
  const auto formats = CLI::IsMember({"tum", "kitti", "auto"});
  app.add_option("--format-est", a.est_format, "trajectory format (auto: 8 fields TUM, 12 KITTI)")->check(formats);
  app.add_option("--format-ref", a.ref_format, "trajectory format (auto: 8 fields TUM, 12 KITTI)")->check(formats);
  app.add_option_function<std::string>(
      "--kitti-times", [&a](const std::string& v) { a.kitti_times_est = a.kitti_times_ref = v; },
      "times (s, one a line) for KITTI inputs; --kitti-times-est/-ref for one");
  app.add_option("--kitti-times-est", a.kitti_times_est, "times of a KITTI estimate");
  app.add_option("--kitti-times-ref", a.kitti_times_ref, "times of a KITTI reference");
  app.add_option_function<std::string>(
         "--associate",
         [&a](const std::string& v) {
           a.association = v == "time"    ? AssociationMode::kTime
                           : v == "index" ? AssociationMode::kIndex
                                          : AssociationMode::kInterpolate;
         },
         "time, index or interpolate (at the sparser trajectory's stamps, the other interpolated there across at "
         "most --max-gap); default: time, or index when a KITTI input has no times")
      ->check(CLI::IsMember({"time", "index", "interpolate"}));
  app.add_option_function<double>(
         "--max-gap", [&a](double s) { a.options.max_interpolation_gap = Duration::seconds(s); },
         "--associate interpolate: largest time between the two poses interpolated between, s (default 0.2)")
      ->check(CLI::NonNegativeNumber);
  app.add_option_function<double>(
         "--tolerance", [&a](double s) { a.options.tolerance = Duration::seconds(s); },
         "largest |t_est - t_ref| of a pair in s (default 0.01)")
      ->check(CLI::NonNegativeNumber);
  app.add_option_function<std::string>(
         "--align", [&a](const std::string& v) { a.options.align = *parse_align_mode(v); },
         "se3, sim3 or none: Umeyama alignment (default se3)")
      ->check(CLI::Validator(
          [](std::string& v) {
            const auto mode = parse_align_mode(v);
            return mode.ok() ? std::string() : mode.error().message;
          },
          "se3|sim3|none"));
  app.add_option("--align-with", a.align_with,
                 "EST REF: move every estimate by the alignment of EST on REF (--align's kind) instead of aligning it "
                 "itself (robots on one map: EST REF of the anchor robot, whose odometry frame is the map frame)")
      ->expected(2)
      ->type_name("EST REF");
  app.add_option("--align-first", a.options.align_first_n, "align on the first N pairs only")->check(CLI::NonNegativeNumber);
  app.add_option_function<std::string>(
         "--segments", [&a](const std::string& v) { a.options.segment_lengths_m = to_lengths(v); },
         "segment RPE path lengths in m (default KITTI's 100,...,800, scaled to 8 lengths up to 0.8 of the path when "
         "it is shorter than 800 m)")
      ->check(CLI::Validator(check_lengths, "L1,L2,..."));
  app.add_option("--segment-step", a.options.segment_step, "a segment starts every N pairs (default 1)")
      ->check(CLI::PositiveNumber);
  app.add_option("--delta", a.options.delta_frames, "per-frame RPE over N frames (default 1)")->check(CLI::PositiveNumber);
  app.add_option("--json", a.json_path, "results as JSON (schema slict_eval/1); - for stdout")->type_name("FILE|-");
  app.add_option("--plot", a.plot_paths,
                 "FILE.png, .svg or .pdf: top views coloured by ATE, ATE over time, RPE per segment length and per-axis "
                 "errors (repeatable)");
  app.add_flag("--quiet", a.quiet, "no text summary");
}

struct LoadedTrajectory {
  std::vector<StampedPose> poses;
  std::string format;
  bool has_times = true;
};

Result<LoadedTrajectory> load(const std::string& path, const std::string& format_name, const std::string& times_path) {
  TrajectoryFormat format = TrajectoryFormat::kTum;
  if (format_name == "auto") {
    SLICT_ASSIGN_OR_RETURN(format, detect_trajectory_format(path));
  } else {
    SLICT_ASSIGN_OR_RETURN(format, parse_trajectory_format(format_name));
  }
  LoadedTrajectory out;
  out.format = format == TrajectoryFormat::kTum ? "tum" : "kitti";
  std::vector<Time> times;
  if (format == TrajectoryFormat::kKitti) {
    out.has_times = !times_path.empty();
    if (out.has_times) {
      SLICT_ASSIGN_OR_RETURN(times, read_time_list(times_path));
    }
  }
  const bool use_times = format == TrajectoryFormat::kKitti && out.has_times;
  SLICT_ASSIGN_OR_RETURN(out.poses, read_trajectory(path, format, use_times ? &times : nullptr));
  return out;
}

Status write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  f << text;
  f.close();
  if (!f) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

/// The legend names: the files' names, or the paths as given when two files share a name.
std::vector<std::string> estimate_names(const std::vector<std::string>& paths) {
  std::vector<std::string> names;
  for (const std::string& p : paths) names.push_back(std::filesystem::path(p).filename().string());
  for (size_t i = 0; i < names.size(); ++i) {
    if (std::count(names.begin(), names.end(), names[i]) > 1) return paths;
  }
  return names;
}

/// The alignment of --align-with's estimate on its reference (the anchor robot's), with the estimates' options.
Result<Similarity> shared_alignment(const CliArgs& args) {
  SLICT_ASSIGN_OR_RETURN(const LoadedTrajectory est, load(args.align_with[0], args.est_format, args.kitti_times_est));
  SLICT_ASSIGN_OR_RETURN(const LoadedTrajectory ref, load(args.align_with[1], args.ref_format, args.kitti_times_ref));
  EvalOptions options = args.options;
  options.association = args.association.value_or(est.has_times && ref.has_times ? AssociationMode::kTime
                                                                                  : AssociationMode::kIndex);
  auto ev = evaluate(est.poses, ref.poses, options);
  if (!ev.ok()) return ev.error().wrap("--align-with " + args.align_with[0]);
  return ev->alignment.S_ref_est;
}

Status run(const CliArgs& args, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const LoadedTrajectory ref, load(args.ref_path, args.ref_format, args.kitti_times_ref));
  std::optional<Similarity> shared;
  if (args.align_with.size() == 2) {
    SLICT_ASSIGN_OR_RETURN(shared, shared_alignment(args));
  }
  std::vector<Evaluation> evaluations;
  cli::Json results = cli::Json::array();  // one slict_eval/1 object per estimate, in the order given
  for (const std::string& est_path : args.est_paths) {
    SLICT_ASSIGN_OR_RETURN(LoadedTrajectory est, load(est_path, args.est_format, args.kitti_times_est));
    EvalOptions options = args.options;
    if (shared) {
      for (StampedPose& p : est.poses) p.pose = shared->apply(p.pose);
      options.align = AlignMode::kNone;
    }
    options.association = args.association.value_or(est.has_times && ref.has_times ? AssociationMode::kTime
                                                                                    : AssociationMode::kIndex);
    auto ev = evaluate(est.poses, ref.poses, options);
    if (!ev.ok()) return ev.error().wrap(est_path);
    results.push_back(to_json_object(*ev, {est_path, est.format}, {args.ref_path, ref.format}));
    evaluations.push_back(std::move(*ev));
  }
  const std::string json = cli::json_text(results.size() == 1 ? results.front() : results, 2) + "\n";
  if (args.json_path == "-") {
    out << json;
  } else if (!args.json_path.empty()) {
    SLICT_RETURN_IF_ERROR(write_text_file(args.json_path, json));
  }
  const std::vector<std::string> names = estimate_names(args.est_paths);
  if (!args.plot_paths.empty()) {
    std::vector<NamedEvaluation> named;
    for (size_t i = 0; i < evaluations.size(); ++i) named.push_back({names[i], &evaluations[i]});
    const Figure figure = make_figure(named);
    for (const std::string& p : args.plot_paths) SLICT_RETURN_IF_ERROR(write_plot(p, figure));
  }
  if (args.quiet || args.json_path == "-") return ok_status();
  for (size_t i = 0; i < evaluations.size(); ++i) {
    if (evaluations.size() > 1) out << "== " << names[i] << "\n";
    out << to_text(evaluations[i]);
  }
  return ok_status();
}

}  // namespace

void add_cli_options(CLI::App& app, CliArgs& args) {
  app.description("slict_eval: ATE and RPE of an estimated trajectory against a reference (TUM or KITTI)");
  add_options(app, args);
}

Result<CliArgs> parse_cli(const std::vector<std::string>& args) {
  CliArgs out;
  CLI::App app{"", "slict_eval"};
  add_cli_options(app, out);
  SLICT_RETURN_IF_ERROR(cli::parse_or_error(app, args));
  return out;
}

int run_cli(const CliArgs& args, std::ostream& out, std::ostream& err) {
  const Status status = run(args, out);
  if (!status.ok()) {
    err << "slict_eval: " << status.error().to_string() << "\n";
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

}  // namespace slict::eval
