#include "slict/loop/options.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace slict::loop {
namespace {

Status invalid(const std::string& message) { return make_error(ErrorCode::kInvalidArgument, message); }

/// Walks describe() and remembers the first field outside its range (or the first failing group).
class RangeChecker final : public FieldVisitor {
 public:
  Status status() const { return error_ ? Status(*error_) : ok_status(); }

  void field(std::string_view key, double& value, Range range, std::string_view) override {
    check(key, value, range, "");
  }
  void field(std::string_view key, int& value, Range range, std::string_view) override {
    check(key, static_cast<double>(value), range, "");
  }
  void field(std::string_view, bool&, std::string_view) override {}
  void field(std::string_view, std::string&, std::string_view) override {}
  void field(std::string_view key, Duration& value, Range range, std::string_view) override {
    check(key, value.seconds(), range, " s");
  }
  void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
              std::string_view) override {
    if (index < 0 || static_cast<size_t>(index) >= choices.size()) {
      fail(path(key) + ": choice index " + std::to_string(index) + " is not one of the " +
           std::to_string(choices.size()) + " choices");
    }
  }
  void transform(std::string_view, std::string_view, Pose&, std::string_view) override {}
  void group(std::string_view key, Options& sub, std::string_view) override {
    prefix_ += std::string(key) + ".";
    sub.describe(*this);
    prefix_.resize(prefix_.size() - key.size() - 1);
    if (error_) return;
    const Status s = sub.validate();
    if (!s.ok()) fail(path(key) + "." + s.error().message);
  }
  void numbers(std::string_view key, std::vector<double>& values, size_t size, std::string_view) override {
    if (size > 0 && values.size() != size) {
      fail(path(key) + ": " + std::to_string(size) + " numbers expected, got " + std::to_string(values.size()));
    }
    for (double x : values) {
      if (!std::isfinite(x)) fail(path(key) + ": every number must be finite");
    }
  }

 protected:
  size_t begin_list(std::string_view, size_t current_size, std::string_view) override { return current_size; }
  void begin_item(size_t) override {}
  void end_item(size_t, Options& item) override {
    const Status s = item.validate();
    if (!s.ok()) fail(s.error().message);
  }
  void end_list() override {}

 private:
  std::string path(std::string_view key) const { return prefix_ + std::string(key); }
  void check(std::string_view key, double value, const Range& range, const char* unit) {
    if (std::isfinite(value) && range.contains(value)) return;
    std::ostringstream os;
    os << path(key) << ": value " << value << unit << " is out of range " << range.to_string();
    fail(os.str());
  }
  void fail(std::string message) {
    if (!error_) error_ = make_error(ErrorCode::kInvalidArgument, std::move(message));
  }
  std::string prefix_;
  std::optional<Error> error_;
};

}  // namespace

Status check_fields(Options& options) {
  RangeChecker checker;
  options.describe(checker);
  return checker.status();
}

void CandidateOptions::describe(FieldVisitor& v) {
  v.field("k_nearest", k_nearest, Range::closed(1, 1000), "nearest keyframes (by position) searched for a loop");
  v.field("max_distance", max_distance, Range::positive(), "m; a candidate is at most this far from the new keyframe");
  v.field("min_time_separation", min_time_separation, Range::non_negative(),
          "seconds; a candidate is at least this much older or newer than the new keyframe");
  v.field("min_path_separation", min_path_separation, Range::non_negative(),
          "m of path travelled between a candidate and the new keyframe, at least");
  v.field("max_registrations", max_registrations, Range::closed(1, 100),
          "candidates registered by ICP per keyframe, nearest first");
  v.field("cooldown_keyframes", cooldown_keyframes, Range::closed(0, 100000),
          "keyframes added after an accepted loop before the next search");
  v.field("search_spacing", search_spacing, Range::non_negative(),
          "m of path travelled since the last searched keyframe before a keyframe is searched (0: every one)");
  v.field("candidate_spacing", candidate_spacing, Range::non_negative(),
          "m of path between any two candidates registered for one keyframe, taken nearest first (0: the nearest "
          "ones): spreads one keyframe's registrations over several path separations");
  v.field("max_loops", max_loops, Range::closed(1, 100),
          "accepted registrations of one keyframe that become loop edges (solved together); registration stops "
          "when this many are accepted");
}

Status CandidateOptions::validate() const {
  CandidateOptions copy = *this;
  return check_fields(copy);
}

void IcpOptions::describe(FieldVisitor& v) {
  v.field("source_voxel_size", source_voxel_size, Range::non_negative(),
          "m; voxel downsampling of the source cloud (0 keeps every point)");
  v.numbers("correspondence_distances", correspondence_distances, 0,
            "m; maximum correspondence distance of each stage, coarse to fine (decreasing)");
  v.field("max_iterations", max_iterations, Range::closed(1, 1000), "Gauss-Newton iterations per stage, at most");
  v.field("convergence_translation", convergence_translation, Range::positive(), "m; a smaller step ends a stage");
  v.field("convergence_rotation", convergence_rotation, Range::positive(), "rad; a smaller step ends a stage");
  v.choice_enum("kernel", kernel, {"none", "huber", "cauchy", "geman_mcclure"},
                "robust kernel on point-to-plane residuals (iteratively reweighted)");
  v.field("kernel_scale_ratio", kernel_scale_ratio, Range::positive(),
          "kernel width as a fraction of the stage's correspondence distance");
  v.field("normal_neighbours", normal_neighbours, Range::closed(3, 100), "k nearest target points of each normal's PCA");
  v.field("max_surface_variation", max_surface_variation, Range::closed(0.0, 1.0 / 3.0),
          "lambda0 / (lambda0 + lambda1 + lambda2) of the PCA above which a target point has no usable normal");
  v.field("min_planarity", min_planarity, Range::closed(0.0, 1.0),
          "planarity 2 (lambda1 - lambda0) / (lambda0 + lambda1 + lambda2) (METHOD.md) below which a target "
          "point has no usable normal: rejects line-like neighbourhoods (a single lidar ring)");
  v.field("min_correspondences", min_correspondences, Range::closed(6, 1e9),
          "fewer correspondences in an iteration is a registration failure");
  v.field("residual_sigma_floor", residual_sigma_floor, Range::positive(),
          "m; the information is H / max(fitness, floor)^2");
}

Status IcpOptions::validate() const {
  IcpOptions copy = *this;
  SLICT_RETURN_IF_ERROR(check_fields(copy));
  if (correspondence_distances.empty()) return invalid("correspondence_distances: at least one stage is needed");
  for (size_t i = 0; i < correspondence_distances.size(); ++i) {
    if (!(correspondence_distances[i] > 0)) {
      return invalid("correspondence_distances[" + std::to_string(i) + "]: must be > 0");
    }
    if (i > 0 && correspondence_distances[i] > correspondence_distances[i - 1]) {
      return invalid("correspondence_distances[" + std::to_string(i) + "]: the stages must not grow (coarse to fine)");
    }
  }
  return ok_status();
}

void AcceptanceOptions::describe(FieldVisitor& v) {
  v.field("max_fitness", max_fitness, Range::positive(), "m; largest RMSE of the inliers' point-to-plane residuals");
  v.field("min_inlier_ratio", min_inlier_ratio, Range::closed(0.0, 1.0),
          "smallest share of the (downsampled) source points with a correspondence at the final stage");
  v.field("max_correction_translation", max_correction_translation, Range::non_negative(),
          "m; largest translation between the ICP result and the odometry guess, at 0 m travelled");
  v.field("max_correction_translation_per_m", max_correction_translation_per_m, Range::non_negative(),
          "m added to the bound per m travelled between the two keyframes");
  v.field("max_correction_rotation_deg", max_correction_rotation_deg, Range::closed(0.0, 180.0),
          "deg; largest rotation between the ICP result and the odometry guess, at 0 m travelled");
  v.field("max_correction_rotation_deg_per_m", max_correction_rotation_deg_per_m, Range::non_negative(),
          "deg added to the bound per m travelled");
  v.field("min_translation_observability", min_translation_observability, Range::closed(0.0, 1.0),
          "smallest lambda_min / lambda_max of the translation block of the ICP Hessian (0: accept degenerate)");
}

Status AcceptanceOptions::validate() const {
  AcceptanceOptions copy = *this;
  return check_fields(copy);
}

void PoseGraphOptions::describe(FieldVisitor& v) {
  v.field("odometry_sigma_translation", odometry_sigma_translation, Range::positive(),
          "m; standard deviation of an odometry edge's translation, per edge");
  v.field("odometry_sigma_translation_per_m", odometry_sigma_translation_per_m, Range::non_negative(),
          "m added per m of the edge's length");
  v.field("odometry_sigma_rotation_deg", odometry_sigma_rotation_deg, Range::positive(),
          "deg; standard deviation of an odometry edge's rotation, per edge");
  v.field("odometry_sigma_rotation_deg_per_m", odometry_sigma_rotation_deg_per_m, Range::non_negative(),
          "deg added per m of the edge's length");
  v.field("loop_sigma_floor", loop_sigma_floor, Range::positive(),
          "m and rad; eigenvalues of a loop edge's information are clamped to 1 / floor^2 (see "
          "loop_rotation_sigma_floor_deg)");
  v.field("loop_rotation_sigma_floor_deg", loop_rotation_sigma_floor_deg, Range::closed(0.0, 180.0),
          "deg; the rotation's floor when it differs from the translation's: the information is clamped in units "
          "where both floors are 1, so a loop edge can be as precise in rotation as ICP is (0: loop_sigma_floor "
          "in rad)");
  v.choice_enum("loop_kernel", loop_kernel, {"none", "huber", "cauchy", "geman_mcclure"},
                "robust loss on loop edges");
  v.field("loop_kernel_scale", loop_kernel_scale, Range::positive(),
          "scale of the loop edges' robust loss, in whitened units (sqrt of chi^2)");
  v.field("outlier_chi2", outlier_chi2, Range::positive(),
          "a loop edge whose chi^2 after the solve exceeds this is reported as an outlier");
  v.field("max_iterations", max_iterations, Range::closed(1, 10000), "Levenberg-Marquardt iterations, at most");
  v.field("function_tolerance", function_tolerance, Range::positive(), "relative cost decrease that ends the solve");
  v.field("num_threads", num_threads, Range::closed(1, 256),
          "threads of the Ceres solver; above 1 Ceres sums the cost and gradient per thread in scheduling order, "
          "so runs can differ in the last bits (1: reproducible, and CHOLMOD's OpenMP regions on the same thread)");
}

Status PoseGraphOptions::validate() const {
  PoseGraphOptions copy = *this;
  return check_fields(copy);
}

void SubmapOptions::describe(FieldVisitor& v) {
  v.field("neighbours", neighbours, Range::closed(0, 1000),
          "keyframes before and after the candidate merged into the registration target");
  v.field("voxel_size", voxel_size, Range::non_negative(), "m; voxel downsampling of the merged target (0: none)");
  v.field("keyframe_voxel_size", keyframe_voxel_size, Range::non_negative(),
          "m; voxel downsampling of each keyframe cloud kept by the loop closer (0: none)");
}

void ApplyOptions::describe(FieldVisitor& v) {
  v.field("window_yaw_only", window_yaw_only,
          "shift the odometry's window by the yaw and translation of the newest keyframe's correction, so gravity "
          "stays down (false: by the whole correction)");
  v.field("min_translation", min_translation, Range::non_negative(),
          "m; a keyframe whose correction is smaller (and smaller than min_rotation_deg) keeps its pose in the "
          "odometry's map until a later correction moves it");
  v.field("min_rotation_deg", min_rotation_deg, Range::closed(0.0, 180.0),
          "deg; see min_translation");
}

IcpOptions RelocalizationOptions::default_icp() {
  IcpOptions o;
  o.source_voxel_size = 0.3;
  o.correspondence_distances = {3.0, 1.5, 0.75, 0.3};
  return o;
}

AcceptanceOptions RelocalizationOptions::acceptance() const {
  AcceptanceOptions o;
  o.max_fitness = max_fitness;
  o.min_inlier_ratio = min_inlier_ratio;
  o.max_correction_translation = max_seed_translation;
  o.max_correction_translation_per_m = 0.0;
  o.max_correction_rotation_deg = max_seed_rotation_deg;
  o.max_correction_rotation_deg_per_m = 0.0;
  o.min_translation_observability = min_translation_observability;
  return o;
}

void RelocalizationOptions::describe(FieldVisitor& v) {
  v.field("descriptor_rings", descriptor_rings, Range::closed(1, 1000),
          "radial bins of a keyframe's place descriptor over [0, descriptor_max_radius]");
  v.field("descriptor_sectors", descriptor_sectors, Range::closed(4, 3600),
          "azimuth bins of the place descriptor; the descriptor's yaw resolution is 360 / sectors deg");
  v.field("descriptor_max_radius", descriptor_max_radius, Range::positive(),
          "m; points farther from the body (horizontally) are left out of the descriptor");
  v.field("descriptor_height_offset", descriptor_height_offset, Range::non_negative(),
          "m added to a point's height above the body before a cell takes the maximum (cells below stay empty)");
  v.field("ring_key_candidates", ring_key_candidates, Range::closed(1, 1e9),
          "map keyframes kept by the rotation-invariant ring key before the full descriptor comparison");
  v.field("max_descriptor_distance", max_descriptor_distance, Range::closed(0.0, 1.0),
          "cosine distance of the descriptors (0 same, 1 unrelated) above which a keyframe is not registered");
  v.field("max_candidates", max_candidates, Range::closed(1, 1000),
          "map keyframes registered by ICP, best descriptor distance first");
  v.field("yaw_seeds", yaw_seeds, Range::closed(1, 100),
          "ICP seeds per candidate: its best descriptor yaws, each yaw_seed_separation_deg from the others and "
          "within max_descriptor_distance");
  v.field("yaw_seed_separation_deg", yaw_seed_separation_deg, Range::closed(0.0, 180.0),
          "deg between two yaw seeds of one candidate, at least");
  v.field("keyframe_voxel_size", keyframe_voxel_size, Range::non_negative(),
          "m; voxel downsampling of each map keyframe cloud the relocalizer keeps (0: none)");
  v.field("submap_keyframes", submap_keyframes, Range::closed(1, 100000),
          "nearest map keyframes (to the candidate) merged into a candidate's registration target");
  v.field("submap_radius", submap_radius, Range::positive(),
          "m; keyframes farther from the candidate are left out of its registration target");
  v.field("submap_voxel_size", submap_voxel_size, Range::non_negative(),
          "m; voxel downsampling of a candidate's merged target (0: none)");
  v.group("icp", icp, "the registration of the query against a candidate's target");
  v.field("max_fitness", max_fitness, Range::positive(),
          "m; largest RMSE of a hypothesis' inlier point-to-plane residuals");
  v.field("min_inlier_ratio", min_inlier_ratio, Range::closed(0.0, 1.0),
          "smallest share of the (downsampled) query points with a correspondence at ICP's final stage");
  v.field("max_seed_translation", max_seed_translation, Range::non_negative(),
          "m; a registration that moved farther from its descriptor seed is rejected");
  v.field("max_seed_rotation_deg", max_seed_rotation_deg, Range::closed(0.0, 180.0),
          "deg; a registration that turned further from its descriptor seed is rejected");
  v.field("min_translation_observability", min_translation_observability, Range::closed(0.0, 1.0),
          "smallest lambda_min / lambda_max of the translation block of the ICP information (0: accept degenerate)");
  v.field("uniqueness_margin", uniqueness_margin, Range::closed(0.0, 1.0),
          "inlier ratio by which the best hypothesis must beat the best distinct one");
  v.field("distinct_translation", distinct_translation, Range::positive(),
          "m; two hypotheses farther apart are distinct (else they agree)");
  v.field("distinct_rotation_deg", distinct_rotation_deg, Range::closed(0.0, 180.0),
          "deg; two hypotheses turned further apart are distinct (else they agree)");
  v.field("min_support", min_support, Range::closed(1, 1000),
          "candidate keyframes whose registrations agree with the best hypothesis, at least (itself included)");
  v.field("max_tilt_change_deg", max_tilt_change_deg, Range::closed(0.0, 180.0),
          "deg; the found pose's gravity direction (roll and pitch) must agree this well with the query's, which "
          "the IMU gives");
  v.field("max_keyframe_distance", max_keyframe_distance, Range::positive(),
          "m; the found pose must lie this close to a map keyframe");
  v.field("retry_distance", retry_distance, Range::closed(0.0, 1e6),
          "m; a robot waiting to be relocalised is tried again once its held keyframes are this far (in its own "
          "odometry frame) from the one last tried (0: every held keyframe is tried)");
}

Status RelocalizationOptions::validate() const {
  RelocalizationOptions copy = *this;
  SLICT_RETURN_IF_ERROR(check_fields(copy));
  if (yaw_seeds > descriptor_sectors) {
    return invalid("yaw_seeds: " + std::to_string(yaw_seeds) + " is more than descriptor_sectors (" +
                   std::to_string(descriptor_sectors) + ")");
  }
  return ok_status();
}

void LoopOptions::describe(FieldVisitor& v) {
  v.field("enabled", enabled, "run loop closure");
  v.group("candidates", candidates, "which keyframes are loop candidates");
  v.group("submap", submap, "the registration target around a candidate");
  v.group("icp", icp, "point-to-plane ICP");
  v.group("acceptance", acceptance, "when a registration becomes a loop constraint");
  v.group("pose_graph", pose_graph, "the SE(3) pose graph");
  v.group("apply", apply, "how a correction reaches the odometry's map and window");
  v.group("relocalization", relocalization, "finding a robot's pose in a saved map with no prior (relocalizer.hpp)");
}

Status LoopOptions::validate() const {
  LoopOptions copy = *this;
  return check_fields(copy);
}

}  // namespace slict::loop
