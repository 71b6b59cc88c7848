#pragma once
// An SE(3) pose graph (METHOD.md step 9): keyframe poses T_world_body as nodes, relative-pose edges
// between consecutive keyframes (odometry) and between revisits (loops), solved with Ceres (quaternion
// manifold + translation, sparse normal Cholesky on SuiteSparse), the first node held fixed.
//
// Edge residual, in the tangent of icp.hpp ([phi; rho], rotation first):
//   E = T_from_to_measured^-1 (T_world_from^-1 T_world_to),  r = [Log(R_E); t_E],
// so that a measurement perturbed as T (+) delta gives r = delta to first order; cost = r^T Omega r.
// Loop edges carry a robust loss on the whitened residual.
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

struct PoseGraphEdge {
  uint64_t from = 0;
  uint64_t to = 0;
  Pose T_from_to;                            // measured T_from_to = T_world_from^-1 T_world_to
  Matrix6d information = Matrix6d::Identity();  // [phi; rho] order
  bool loop = false;                         // loop edges get the robust loss
};

struct LoopEdgeReport {
  size_t edge_index = 0;
  uint64_t from = 0;
  uint64_t to = 0;
  double chi2 = 0;      // r^T Omega r at the solution
  double weight = 1;    // the robust loss's rho'(chi2): 1 for an inlier, -> 0 for a down-weighted edge
  bool outlier = false; // chi2 > options.outlier_chi2
};

struct PoseGraphSummary {
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  double solve_seconds = 0;
  size_t nodes = 0;
  size_t edges = 0;
  std::string message;  // Ceres' termination message
};

struct PoseGraphResult {
  std::vector<std::pair<uint64_t, Pose>> poses;  // every node, in insertion order
  PoseGraphSummary summary;
  std::vector<LoopEdgeReport> loops;             // one per loop edge, in edge order
};

class PoseGraph {
 public:
  /// Adds a node with its initial estimate. The first node added is held fixed by solve().
  Status add_node(uint64_t id, const Pose& T_world_body);
  Status set_estimate(uint64_t id, const Pose& T_world_body);
  Status add_odometry_edge(uint64_t from, uint64_t to, const Pose& T_from_to, const Matrix6d& information);
  Status add_loop_edge(uint64_t from, uint64_t to, const Pose& T_from_to, const Matrix6d& information);
  /// Removes the most recently added edge (e.g. a loop edge found inconsistent).
  void pop_edge();

  size_t node_count() const { return nodes_.size(); }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  const std::vector<std::pair<uint64_t, Pose>>& estimates() const { return nodes_; }

  /// Optimises every node but the first. Does not change the stored estimates (see set_estimate).
  Result<PoseGraphResult> solve(const PoseGraphOptions& options) const;

  /// The residual r (see above) of `edge` for the given endpoint poses.
  static Vector6d residual(const PoseGraphEdge& edge, const Pose& T_world_from, const Pose& T_world_to);
  /// Diagonal information of an odometry edge from the options' sigmas (grow with the edge's length).
  static Matrix6d odometry_information(const Pose& T_from_to, const PoseGraphOptions& options);
  /// Symmetrises `information` and clamps its eigenvalues to [0, 1 / sigma_floor^2].
  static Matrix6d clamp_information(const Matrix6d& information, double sigma_floor);
  /// The same with separate floors for rotation (rad) and translation (m): the eigenvalues are clamped to
  /// [0, 1] in the units where both floors are 1 (S Omega S with S = diag(floor_rot I, floor_trans I)).
  static Matrix6d clamp_information(const Matrix6d& information, double rotation_floor, double translation_floor);
  /// A loop edge's information from ICP's, clamped by options.loop_sigma_floor and
  /// options.loop_rotation_sigma_floor_deg.
  static Matrix6d loop_information(const Matrix6d& icp_information, const PoseGraphOptions& options);

 private:
  Status add_edge(PoseGraphEdge edge);

  std::vector<std::pair<uint64_t, Pose>> nodes_;
  std::unordered_map<uint64_t, size_t> index_of_id_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace slict::loop
