#pragma once
// Options of the loop-closure library (METHOD.md step 9). Every threshold of the candidate search,
// the registration, the acceptance of a loop and the pose graph lives here, with its unit and range
// in describe(). `LoopOptions` groups them as one configuration block.
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::loop {

/// Which keyframes are loop candidates for a new keyframe: among its K nearest (by position), those
/// far enough in time AND in path length travelled, and close enough in space.
struct CandidateOptions final : Options {
  int k_nearest = 10;                                // K nearest keyframes searched
  double max_distance = 10.0;                        // m, largest candidate distance to the new keyframe
  Duration min_time_separation = Duration::seconds(30.0);  // |t_new - t_candidate| at least this
  double min_path_separation = 25.0;                 // m travelled between candidate and new keyframe
  int max_registrations = 2;                         // candidates registered per keyframe (nearest first)
  int cooldown_keyframes = 5;                        // keyframes without a search after an accepted loop
  double search_spacing = 0.0;                       // m of path from the last searched keyframe before the
                                                     // next search (0: every keyframe is searched)
  double candidate_spacing = 0.0;                    // m of path between any two candidates registered for one
                                                     // keyframe (0: the nearest ones)
  int max_loops = 1;                                 // accepted registrations of one keyframe kept as loop edges

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

enum class RobustKernel { kNone = 0, kHuber = 1, kCauchy = 2, kGemanMcClure = 3 };

/// Point-to-plane ICP: source voxel downsampling, a coarse-to-fine schedule of maximum correspondence
/// distances, IRLS with a robust kernel, normals of the target from local PCA.
struct IcpOptions final : Options {
  double source_voxel_size = 0.25;                   // m; 0 keeps every source point
  std::vector<double> correspondence_distances{2.0, 1.0, 0.5, 0.25};  // m, one stage each, decreasing
  int max_iterations = 30;                           // Gauss-Newton iterations per stage
  double convergence_translation = 1e-4;             // m; a smaller step ends a stage
  double convergence_rotation = 1e-5;                // rad; a smaller step ends a stage
  RobustKernel kernel = RobustKernel::kCauchy;
  double kernel_scale_ratio = 0.5;                   // kernel width = ratio x the stage's distance
  int normal_neighbours = 20;                        // k of the target's local PCA
  double max_surface_variation = 0.1;                // lambda0 / (lambda0+lambda1+lambda2) of a usable normal
  double min_planarity = 0.3;                        // 2 (lambda1-lambda0) / (lambda0+lambda1+lambda2): not a line
  int min_correspondences = 30;                      // fewer is a failure
  double residual_sigma_floor = 0.01;                // m; information = H / max(fitness, floor)^2

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// When a registered candidate becomes a loop constraint. False loops are worse than missed ones: all
/// checks must pass.
struct AcceptanceOptions final : Options {
  double max_fitness = 0.10;                         // m, RMSE of the inliers' point-to-plane residuals
  double min_inlier_ratio = 0.4;                     // inliers / source points after downsampling
  double max_correction_translation = 1.0;           // m, |ICP - odometry guess| allowed at 0 m travelled
  double max_correction_translation_per_m = 0.03;    // m per m travelled between the two keyframes
  double max_correction_rotation_deg = 3.0;          // deg at 0 m travelled
  double max_correction_rotation_deg_per_m = 0.05;   // deg per m travelled
  double min_translation_observability = 0.1;        // lambda_min / lambda_max of the ICP Hessian's
                                                     // translation block (0 = degenerate, e.g. a corridor)

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// The SE(3) pose graph: odometry edges between consecutive keyframes, loop edges from ICP.
struct PoseGraphOptions final : Options {
  double odometry_sigma_translation = 0.02;          // m per edge
  double odometry_sigma_translation_per_m = 0.01;    // m per m of the edge's length
  double odometry_sigma_rotation_deg = 0.1;          // deg per edge
  double odometry_sigma_rotation_deg_per_m = 0.05;   // deg per m of the edge's length
  double loop_sigma_floor = 0.03;                    // m (and rad): loop information clamped to 1/floor^2
  double loop_rotation_sigma_floor_deg = 0.0;        // deg: the rotation's own floor (0: loop_sigma_floor in rad)
  RobustKernel loop_kernel = RobustKernel::kCauchy;
  double loop_kernel_scale = 3.0;                    // in whitened units (sqrt of chi^2)
  double outlier_chi2 = 16.8;                        // loop edge chi^2 after the solve above this: outlier
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  int num_threads = 1;                               // 1: bitwise reproducible (options.cpp)

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// The target of a loop registration: the candidate keyframe and its neighbours, in the world frame.
struct SubmapOptions final : Options {
  int neighbours = 5;                                // keyframes before and after the candidate
  double voxel_size = 0.15;                          // m, downsampling of the merged submap
  double keyframe_voxel_size = 0.1;                  // m, downsampling of each stored keyframe cloud

  void describe(FieldVisitor& v) override;
};

/// How an accepted correction reaches the odometry (its surfel map and window): the tool that runs both
/// turns this into odometry::CorrectionOptions (odometry/world_correction.hpp).
struct ApplyOptions final : Options {
  bool window_yaw_only = true;      // shift the odometry's window by the yaw and translation of the newest
                                    // keyframe's correction (gravity stays down); false: the whole correction
  double min_translation = 0.002;   // m; a keyframe corrected by less (and by less than min_rotation_deg)
  double min_rotation_deg = 0.01;   // deg  is not moved now: a later correction moves it

  void describe(FieldVisitor& v) override;
};

/// Relocalisation in a saved map (relocalizer.hpp): place descriptors rank the map's keyframes, ICP from the
/// best ones with several yaw seeds, then acceptance, uniqueness and consistency checks. A wrong lock is the
/// worst outcome: every check must pass.
struct RelocalizationOptions final : Options {
  // Place descriptor (Scan Context style: rings x sectors of the levelled cloud, max height per cell).
  int descriptor_rings = 20;                         // radial bins over [0, descriptor_max_radius]
  int descriptor_sectors = 60;                       // azimuth bins (yaw resolution 360 / sectors deg)
  double descriptor_max_radius = 50.0;               // m; points farther (horizontally) are left out
  double descriptor_height_offset = 3.0;             // m added to the height above the body before the max
  int ring_key_candidates = 50;                      // keyframes kept by the rotation-invariant ring key
  double max_descriptor_distance = 0.5;              // cosine distance in [0, 1]; worse keyframes are not tried
  // Hypotheses.
  int max_candidates = 10;                           // keyframes registered, best descriptor distance first
  int yaw_seeds = 2;                                 // best descriptor yaws per candidate used as ICP seeds
  double yaw_seed_separation_deg = 30.0;             // deg between two seeds of one candidate, at least
  double keyframe_voxel_size = 0.2;                  // m, downsampling of each map keyframe cloud kept
  int submap_keyframes = 20;                         // nearest keyframes merged into a candidate's target
  double submap_radius = 40.0;                       // m from the candidate, at most
  double submap_voxel_size = 0.2;                    // m, downsampling of the merged target
  IcpOptions icp = default_icp();
  // Acceptance of one registration (the loop closer's checks, acceptance.hpp, with the seed as the guess).
  double max_fitness = 0.1;                          // m, RMSE of the inliers' point-to-plane residuals
  double min_inlier_ratio = 0.8;                     // inliers / query points after downsampling
  double max_seed_translation = 6.0;                 // m ICP may move from its descriptor seed
  double max_seed_rotation_deg = 20.0;               // deg ICP may turn from its seed
  double min_translation_observability = 0.1;        // lambda_min / lambda_max of the translation information
  // Uniqueness and consistency.
  double uniqueness_margin = 0.1;                    // inlier ratio by which the best beats the second distinct
  double distinct_translation = 1.0;                 // m; hypotheses farther apart are distinct
  double distinct_rotation_deg = 5.0;                // deg; hypotheses turned further apart are distinct
  int min_support = 1;                               // candidate keyframes whose hypotheses reach the best pose
  double max_tilt_change_deg = 1.0;                  // deg between the found roll/pitch and the query's (IMU)
  double max_keyframe_distance = 15.0;               // m from the found pose to the nearest map keyframe
  // When to try (FleetCorrector: a waiting robot's held keyframes).
  double retry_distance = 2.0;                       // m the robot moves between two attempts, at least (0: every keyframe)

  void describe(FieldVisitor& v) override;
  Status validate() const override;

  static IcpOptions default_icp();
  /// The fields above as the loop closer's acceptance options (no growth with path length).
  AcceptanceOptions acceptance() const;
};

struct LoopOptions final : Options {
  bool enabled = true;
  CandidateOptions candidates;
  SubmapOptions submap;
  IcpOptions icp;
  AcceptanceOptions acceptance;
  PoseGraphOptions pose_graph;
  ApplyOptions apply;
  RelocalizationOptions relocalization;

  void describe(FieldVisitor& v) override;
  /// Checks every field's range (as describe() states it) and every group's validate().
  Status validate() const override;
};

/// Range-checks every field of `options` against the ranges describe() states, and runs validate() of
/// each nested group, naming the key at fault: what the YAML loader checks, for options built in code.
/// Values are not changed (describe() takes a non-const reference only to visit them).
Status check_fields(Options& options);

}  // namespace slict::loop
