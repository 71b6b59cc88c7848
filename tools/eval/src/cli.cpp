#include "slict/eval/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "slict/eval/evaluation.hpp"
#include "slict/eval/json_report.hpp"
#include "slict/eval/plot.hpp"
#include "slict/interfaces/trajectory_io.hpp"

namespace slict::eval {
namespace {

Error bad_value(const std::string& flag, const std::string& value, const std::string& why) {
  return make_error(ErrorCode::kInvalidArgument, flag + " " + value + ": " + why);
}

Result<double> to_double(const std::string& flag, const std::string& s) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return bad_value(flag, s, "not a number");
  return v;
}

Result<int> to_count(const std::string& flag, const std::string& s, int min) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || v < min) {
    return bad_value(flag, s, "expected an integer >= " + std::to_string(min));
  }
  return v;
}

Result<std::vector<double>> to_lengths(const std::string& flag, const std::string& s) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = std::min(s.find(',', start), s.size());
    SLICT_ASSIGN_OR_RETURN(const double v, to_double(flag, s.substr(start, comma - start)));
    if (!(v > 0)) return bad_value(flag, s, "lengths must be positive");
    out.push_back(v);
    start = comma + 1;
  }
  return out;
}

Status check_format_name(const std::string& flag, const std::string& s) {
  if (s == "tum" || s == "kitti" || s == "auto") return ok_status();
  return bad_value(flag, s, "expected tum, kitti or auto");
}

using Setter = std::function<Status(CliArgs&, const std::string&)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"--est", [](CliArgs& a, const std::string& v) { a.est_paths.push_back(v); return ok_status(); }},
      {"--ref", [](CliArgs& a, const std::string& v) { a.ref_path = v; return ok_status(); }},
      {"--format-est", [](CliArgs& a, const std::string& v) { a.est_format = v; return check_format_name("--format-est", v); }},
      {"--format-ref", [](CliArgs& a, const std::string& v) { a.ref_format = v; return check_format_name("--format-ref", v); }},
      {"--kitti-times", [](CliArgs& a, const std::string& v) { a.kitti_times_est = a.kitti_times_ref = v; return ok_status(); }},
      {"--kitti-times-est", [](CliArgs& a, const std::string& v) { a.kitti_times_est = v; return ok_status(); }},
      {"--kitti-times-ref", [](CliArgs& a, const std::string& v) { a.kitti_times_ref = v; return ok_status(); }},
      {"--associate", [](CliArgs& a, const std::string& v) -> Status {
         if (v != "time" && v != "index") return bad_value("--associate", v, "expected time or index");
         a.association = v == "time" ? AssociationMode::kTime : AssociationMode::kIndex;
         return ok_status();
       }},
      {"--tolerance", [](CliArgs& a, const std::string& v) -> Status {
         SLICT_ASSIGN_OR_RETURN(const double s, to_double("--tolerance", v));
         if (s < 0) return bad_value("--tolerance", v, "must not be negative");
         a.options.tolerance = Duration::seconds(s);
         return ok_status();
       }},
      {"--align", [](CliArgs& a, const std::string& v) -> Status {
         auto mode = parse_align_mode(v);
         if (!mode.ok()) return mode.error().wrap("--align");
         a.options.align = *mode;
         return ok_status();
       }},
      {"--align-first", [](CliArgs& a, const std::string& v) -> Status {
         SLICT_ASSIGN_OR_RETURN(a.options.align_first_n, to_count("--align-first", v, 0));
         return ok_status();
       }},
      {"--segments", [](CliArgs& a, const std::string& v) -> Status {
         SLICT_ASSIGN_OR_RETURN(a.options.segment_lengths_m, to_lengths("--segments", v));
         return ok_status();
       }},
      {"--segment-step", [](CliArgs& a, const std::string& v) -> Status {
         SLICT_ASSIGN_OR_RETURN(a.options.segment_step, to_count("--segment-step", v, 1));
         return ok_status();
       }},
      {"--delta", [](CliArgs& a, const std::string& v) -> Status {
         SLICT_ASSIGN_OR_RETURN(a.options.delta_frames, to_count("--delta", v, 1));
         return ok_status();
       }},
      {"--json", [](CliArgs& a, const std::string& v) { a.json_path = v; return ok_status(); }},
      {"--plot", [](CliArgs& a, const std::string& v) { a.plot_paths.push_back(v); return ok_status(); }},
  };
  return table;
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

Status run(const CliArgs& args, std::ostream& out) {
  if (args.est_paths.empty() || args.ref_path.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "both --est and --ref are required");
  }
  SLICT_ASSIGN_OR_RETURN(const LoadedTrajectory ref, load(args.ref_path, args.ref_format, args.kitti_times_ref));
  std::vector<Evaluation> evaluations;
  std::vector<std::string> jsons;
  for (const std::string& est_path : args.est_paths) {
    SLICT_ASSIGN_OR_RETURN(const LoadedTrajectory est, load(est_path, args.est_format, args.kitti_times_est));
    EvalOptions options = args.options;
    options.association = args.association.value_or(est.has_times && ref.has_times ? AssociationMode::kTime
                                                                                    : AssociationMode::kIndex);
    auto ev = evaluate(est.poses, ref.poses, options);
    if (!ev.ok()) return ev.error().wrap(est_path);
    jsons.push_back(to_json(*ev, {est_path, est.format}, {args.ref_path, ref.format}));
    evaluations.push_back(std::move(*ev));
  }
  std::string json = jsons.front();
  if (jsons.size() > 1) {  // one slict_eval/1 object per estimate, in the order given
    json = "[\n";
    for (size_t i = 0; i < jsons.size(); ++i) {
      json += jsons[i].substr(0, jsons[i].find_last_not_of('\n') + 1) + (i + 1 < jsons.size() ? ",\n" : "\n");
    }
    json += "]\n";
  }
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

std::string cli_usage() {
  return "usage: slict_eval --est FILE [--est FILE ...] --ref FILE [options]\n"
         "  --est FILE                      an estimate; repeat it to compare several against the reference\n"
         "                                  (the plot's legend names the files; --json writes an array of them)\n"
         "  --format-est, --format-ref tum|kitti|auto   trajectory formats (auto: 8 fields TUM, 12 KITTI)\n"
         "  --kitti-times FILE              times (s, one a line) for KITTI inputs; --kitti-times-est/-ref for one\n"
         "  --associate time|index          default: time, or index when a KITTI input has no times\n"
         "  --tolerance S                   largest |t_est - t_ref| of a pair (default 0.01)\n"
         "  --align se3|sim3|none           Umeyama alignment (default se3)\n"
         "  --align-first N                 align on the first N pairs only\n"
         "  --segments L1,L2,...            segment RPE path lengths in m (default KITTI's 100,...,800, scaled\n"
         "                                  to 8 lengths up to 0.8 of the path when it is shorter than 800 m)\n"
         "  --segment-step N                a segment starts every N pairs (default 1)\n"
         "  --delta N                       per-frame RPE over N frames (default 1)\n"
         "  --json FILE|-                   results as JSON (schema slict_eval/1)\n"
         "  --plot FILE.png|.svg|.pdf       top views coloured by ATE, ATE over time, RPE per segment length and\n"
         "                                  per-axis errors (repeatable)\n"
         "  --quiet                         no text summary\n";
}

Result<CliArgs> parse_cli(const std::vector<std::string>& args) {
  CliArgs out;
  std::vector<std::string> seen;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--help" || flag == "-h") {
      out.help = true;
      continue;
    }
    if (flag == "--quiet") {
      out.quiet = true;
      continue;
    }
    const auto it = setters().find(flag);
    if (it == setters().end()) return make_error(ErrorCode::kInvalidArgument, "unknown argument '" + flag + "'");
    if (i + 1 >= args.size()) return make_error(ErrorCode::kInvalidArgument, flag + " needs a value");
    if (flag != "--plot" && flag != "--est" && std::find(seen.begin(), seen.end(), flag) != seen.end()) {
      return make_error(ErrorCode::kInvalidArgument, flag + " given twice");
    }
    seen.push_back(flag);
    SLICT_RETURN_IF_ERROR(it->second(out, args[++i]));
  }
  return out;
}

int run_cli(const CliArgs& args, std::ostream& out, std::ostream& err) {
  if (args.help) {
    out << cli_usage();
    return 0;
  }
  const Status status = run(args, out);
  if (!status.ok()) {
    err << "slict_eval: " << status.error().to_string() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace slict::eval
