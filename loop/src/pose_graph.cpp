// The SE(3) pose graph on Ceres: each node is an Eigen quaternion (EigenQuaternionManifold) and a
// translation; each edge an autodiff cost of the residual in pose_graph.hpp, whitened by the square root
// of its information; loop edges wrapped in the configured robust loss.
#include "slict/loop/pose_graph.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <omp.h>
#include <suitesparse/cholmod.h>

#include <Eigen/Eigenvalues>
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include "slict/loop/robust_kernel.hpp"

namespace slict::loop {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// S with S^T S = Omega for a symmetric positive semi-definite Omega (eigen decomposition, so a rank-
/// deficient information, e.g. of a degenerate registration, is fine).
Matrix6d sqrt_information(const Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (information + information.transpose()));
  const Vector6d d = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return d.asDiagonal() * eig.eigenvectors().transpose();
}

template <class T>
Eigen::Matrix<T, 6, 1> edge_residual(const Eigen::Quaterniond& q_meas, const Eigen::Vector3d& p_meas,
                                     const Eigen::Quaternion<T>& q_from, const Eigen::Matrix<T, 3, 1>& p_from,
                                     const Eigen::Quaternion<T>& q_to, const Eigen::Matrix<T, 3, 1>& p_to) {
  const Eigen::Quaternion<T> q_from_to = q_from.conjugate() * q_to;
  const Eigen::Matrix<T, 3, 1> p_from_to = q_from.conjugate() * (p_to - p_from);
  const Eigen::Quaternion<T> q_meas_inv = q_meas.conjugate().cast<T>();
  const Eigen::Quaternion<T> q_err = q_meas_inv * q_from_to;
  const Eigen::Matrix<T, 3, 1> t_err = q_meas_inv * (p_from_to - p_meas.cast<T>());
  const T wxyz[4] = {q_err.w(), q_err.x(), q_err.y(), q_err.z()};
  T phi[3];
  ceres::QuaternionToAngleAxis(wxyz, phi);
  Eigen::Matrix<T, 6, 1> r;
  r << phi[0], phi[1], phi[2], t_err;
  return r;
}

struct EdgeCost {
  EdgeCost(const PoseGraphEdge& edge) : q_meas(edge.T_from_to.q), p_meas(edge.T_from_to.p),
                                        sqrt_info(sqrt_information(edge.information)) {}

  template <class T>
  bool operator()(const T* q_from, const T* p_from, const T* q_to, const T* p_to, T* out) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qa(q_from);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(p_from);
    const Eigen::Map<const Eigen::Quaternion<T>> qb(q_to);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pb(p_to);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(out);
    r = sqrt_info.cast<T>() * edge_residual<T>(q_meas, p_meas, qa, pa, qb, pb);
    return true;
  }

  Eigen::Quaterniond q_meas;
  Eigen::Vector3d p_meas;
  Matrix6d sqrt_info;
};

/// Geman-McClure in Ceres' convention (cost = 1/2 rho(s), s = squared whitened norm):
/// rho(s) = s a^2 / (a^2 + s), rho' = a^4 / (a^2 + s)^2, rho'' = -2 a^4 / (a^2 + s)^3.
class GemanMcClureLoss final : public ceres::LossFunction {
 public:
  explicit GemanMcClureLoss(double a) : a2_(a * a) {}
  void Evaluate(double s, double rho[3]) const override {
    const double d = a2_ + s;
    rho[0] = s * a2_ / d;
    rho[1] = a2_ * a2_ / (d * d);
    rho[2] = -2.0 * a2_ * a2_ / (d * d * d);
  }

 private:
  double a2_;
};

ceres::LossFunction* make_loss(RobustKernel kernel, double scale) {
  switch (kernel) {
    case RobustKernel::kNone:
      return nullptr;
    case RobustKernel::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustKernel::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustKernel::kGemanMcClure:
      return new GemanMcClureLoss(scale);
  }
  return nullptr;
}

/// The optimisation variables: one quaternion (x, y, z, w as Eigen stores it) and translation per node.
struct NodeBlocks {
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Vector3d> p;
};

/// CHOLMOD's supernodal factorisation runs short loops (zeroing and scattering into each supernode) in OpenMP
/// teams of a size fixed when it was built (CHOLMOD_OMP_NUM_THREADS, 4 in Debian 12's libcholmod3), whatever the
/// machine has. On a large pose graph waking and parking those threads cost more than the loops: the last solve of
/// the hour's soak graph (3636 nodes) took 0.73-0.75 s of CPU with them and 0.59-0.61 s without (wall time too),
/// and the loop server's replay of the hour needed 17 % less CPU (BENCHMARK.md "The loop server's pose graph").
/// With options.num_threads 1 the solve keeps to the calling thread: OpenMP's max-active-levels, an ICV of the
/// calling thread, is 0 while it runs (every parallel region then has one thread) and restored after. The loops
/// write disjoint entries, so the factor is the same either way.
class SerialOpenMp {
 public:
  explicit SerialOpenMp(bool serial) : previous_(serial ? omp_get_max_active_levels() : -1) {
    if (serial) omp_set_max_active_levels(0);
  }
  ~SerialOpenMp() {
    if (previous_ >= 0) omp_set_max_active_levels(previous_);
  }
  SerialOpenMp(const SerialOpenMp&) = delete;
  SerialOpenMp& operator=(const SerialOpenMp&) = delete;

 private:
  int previous_;
};

/// An elimination order of the nodes for the sparse Cholesky factorisation, or empty to leave Ceres its own AMD
/// order. When AMD's factor is heavy, at least 5 times the nonzeros of the nodes' adjacency pattern (CHOLMOD's own
/// rule for trying METIS), METIS's nested dissection is analysed too and its order kept if it needs fewer flops.
/// That is the case on the graphs of long runs, many laps of the same streets tied by loop edges: 24 % fewer
/// flops for the last solve of the hour's soak (3636 nodes), which took 0.50-0.53 s of CPU instead of 0.59-0.61
/// (BENCHMARK.md "The loop server's pose graph"). A sparse graph (a chain with a few loops) keeps Ceres' order and
/// pays only the AMD analysis of its nodes. METIS's seed is fixed, so the order, and the solve, are the same on
/// every run. Empty too when CHOLMOD fails.
std::vector<size_t> elimination_order(size_t nodes, const std::vector<std::pair<size_t, size_t>>& edges) {
  cholmod_common c;
  cholmod_start(&c);
  c.nmethods = 1;
  c.postorder = 1;
  std::vector<size_t> order;
  // The pattern of the upper triangle: the diagonal and one entry per edge (duplicates are summed away).
  cholmod_triplet* pattern = cholmod_allocate_triplet(nodes, nodes, nodes + edges.size(), 1, CHOLMOD_PATTERN, &c);
  cholmod_sparse* A = nullptr;
  if (pattern != nullptr) {
    auto* rows = static_cast<int*>(pattern->i);
    auto* cols = static_cast<int*>(pattern->j);
    size_t k = 0;
    for (size_t i = 0; i < nodes; ++i, ++k) rows[k] = cols[k] = static_cast<int>(i);
    for (const auto& [a, b] : edges) {
      rows[k] = static_cast<int>(std::min(a, b));
      cols[k++] = static_cast<int>(std::max(a, b));
    }
    pattern->nnz = k;
    A = cholmod_triplet_to_sparse(pattern, k, &c);
  }
  // The flops of one ordering method's factor (< 0 when the analysis failed); its order into `perm`.
  const auto analyse = [&](int method, std::vector<size_t>* perm) {
    c.method[0].ordering = method;
    cholmod_factor* L = cholmod_analyze(A, &c);
    double flops = -1;
    if (L != nullptr && c.status == CHOLMOD_OK) {
      flops = c.fl;
      if (perm) perm->assign(static_cast<const int*>(L->Perm), static_cast<const int*>(L->Perm) + nodes);
    }
    cholmod_free_factor(&L, &c);
    return flops;
  };
  if (A != nullptr) {
    const double amd_flops = analyse(CHOLMOD_AMD, nullptr);
    if (amd_flops >= 0 && c.lnz >= 5.0 * static_cast<double>(cholmod_nnz(A, &c))) {
      std::vector<size_t> metis;
      const double metis_flops = analyse(CHOLMOD_METIS, &metis);
      if (metis_flops >= 0 && metis_flops < amd_flops) order = std::move(metis);
    }
  }
  cholmod_free_sparse(&A, &c);
  cholmod_free_triplet(&pattern, &c);
  cholmod_finish(&c);
  return order;
}

void configure_solver(const PoseGraphOptions& options, ceres::Solver::Options& solver) {
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
}

}  // namespace

Status PoseGraph::add_node(uint64_t id, const Pose& T_world_body) {
  if (index_of_id_.count(id) != 0) {
    return make_error(ErrorCode::kInvalidArgument, "pose graph: node " + std::to_string(id) + " already exists");
  }
  index_of_id_.emplace(id, nodes_.size());
  nodes_.emplace_back(id, T_world_body);
  return ok_status();
}

Status PoseGraph::set_estimate(uint64_t id, const Pose& T_world_body) {
  const auto it = index_of_id_.find(id);
  if (it == index_of_id_.end()) return make_error(ErrorCode::kNotFound, "pose graph: no node " + std::to_string(id));
  nodes_[it->second].second = T_world_body;
  return ok_status();
}

Status PoseGraph::add_edge(PoseGraphEdge edge) {
  for (uint64_t id : {edge.from, edge.to}) {
    if (index_of_id_.count(id) == 0) {
      return make_error(ErrorCode::kNotFound, "pose graph: edge " + std::to_string(edge.from) + " -> " +
                                                  std::to_string(edge.to) + " names unknown node " + std::to_string(id));
    }
  }
  if (edge.from == edge.to) {
    return make_error(ErrorCode::kInvalidArgument, "pose graph: edge from node " + std::to_string(edge.from) + " to itself");
  }
  if (!edge.information.allFinite() || !edge.T_from_to.p.allFinite() || !edge.T_from_to.q.coeffs().allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, "pose graph: edge " + std::to_string(edge.from) + " -> " +
                                                       std::to_string(edge.to) + " is not finite");
  }
  edges_.push_back(std::move(edge));
  return ok_status();
}

Status PoseGraph::add_odometry_edge(uint64_t from, uint64_t to, const Pose& T_from_to, const Matrix6d& information) {
  return add_edge(PoseGraphEdge{from, to, T_from_to, information, false});
}

Status PoseGraph::add_loop_edge(uint64_t from, uint64_t to, const Pose& T_from_to, const Matrix6d& information) {
  return add_edge(PoseGraphEdge{from, to, T_from_to, information, true});
}

void PoseGraph::pop_edge() {
  if (!edges_.empty()) edges_.pop_back();
}

Vector6d PoseGraph::residual(const PoseGraphEdge& edge, const Pose& T_world_from, const Pose& T_world_to) {
  return edge_residual<double>(edge.T_from_to.q, edge.T_from_to.p, T_world_from.q, T_world_from.p, T_world_to.q,
                               T_world_to.p);
}

Matrix6d PoseGraph::odometry_information(const Pose& T_from_to, const PoseGraphOptions& options) {
  const double length = T_from_to.p.norm();
  const double sigma_t = options.odometry_sigma_translation + options.odometry_sigma_translation_per_m * length;
  const double sigma_r =
      (options.odometry_sigma_rotation_deg + options.odometry_sigma_rotation_deg_per_m * length) * kDegToRad;
  Vector6d d;
  d << Eigen::Vector3d::Constant(1.0 / (sigma_r * sigma_r)), Eigen::Vector3d::Constant(1.0 / (sigma_t * sigma_t));
  return d.asDiagonal();
}

Matrix6d PoseGraph::clamp_information(const Matrix6d& information, double sigma_floor) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (information + information.transpose()));
  const double max_eigenvalue = 1.0 / (sigma_floor * sigma_floor);
  const Vector6d d = eig.eigenvalues().cwiseMax(0.0).cwiseMin(max_eigenvalue);
  return eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
}

Matrix6d PoseGraph::clamp_information(const Matrix6d& information, double rotation_floor, double translation_floor) {
  Vector6d scale;
  scale << Eigen::Vector3d::Constant(rotation_floor), Eigen::Vector3d::Constant(translation_floor);
  const Matrix6d unit = scale.asDiagonal() * information * scale.asDiagonal();
  const Matrix6d clamped = clamp_information(unit, 1.0);
  const Vector6d inverse = scale.cwiseInverse();
  return inverse.asDiagonal() * clamped * inverse.asDiagonal();
}

Matrix6d PoseGraph::loop_information(const Matrix6d& icp_information, const PoseGraphOptions& options) {
  if (options.loop_rotation_sigma_floor_deg <= 0) return clamp_information(icp_information, options.loop_sigma_floor);
  return clamp_information(icp_information, options.loop_rotation_sigma_floor_deg * kDegToRad, options.loop_sigma_floor);
}

Result<PoseGraphResult> PoseGraph::solve(const PoseGraphOptions& options) const {
  SLICT_RETURN_IF_ERROR(options.validate());
  NodeBlocks blocks;
  for (const auto& [id, pose] : nodes_) {
    blocks.q.push_back(pose.q.normalized());
    blocks.p.push_back(pose.p);
  }
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold quaternion_manifold;
  std::vector<std::pair<size_t, size_t>> adjacency;  // each edge's two nodes, for the elimination order
  adjacency.reserve(edges_.size());
  for (const PoseGraphEdge& e : edges_) {
    const size_t a = index_of_id_.at(e.from);
    const size_t b = index_of_id_.at(e.to);
    adjacency.emplace_back(a, b);
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost(e));
    ceres::LossFunction* loss = e.loop ? make_loss(options.loop_kernel, options.loop_kernel_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, blocks.q[a].coeffs().data(), blocks.p[a].data(), blocks.q[b].coeffs().data(),
                             blocks.p[b].data());
  }
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (!problem.HasParameterBlock(blocks.q[i].coeffs().data())) continue;
    problem.SetManifold(blocks.q[i].coeffs().data(), &quaternion_manifold);
    if (i == 0) {
      problem.SetParameterBlockConstant(blocks.q[i].coeffs().data());
      problem.SetParameterBlockConstant(blocks.p[i].data());
    }
  }
  PoseGraphResult result;
  result.summary.nodes = nodes_.size();
  result.summary.edges = edges_.size();
  if (problem.NumResidualBlocks() > 0) {
    ceres::Solver::Options solver_options;
    configure_solver(options, solver_options);
    const std::vector<size_t> order = elimination_order(nodes_.size(), adjacency);
    if (!order.empty()) {
      // One group per node, eliminated in group order (Ceres keeps the groups' order and orders within each).
      auto groups = std::make_shared<ceres::ParameterBlockOrdering>();
      for (size_t k = 0; k < order.size(); ++k) {
        const size_t i = order[k];
        if (!problem.HasParameterBlock(blocks.q[i].coeffs().data())) continue;
        groups->AddElementToGroup(blocks.q[i].coeffs().data(), static_cast<int>(k));
        groups->AddElementToGroup(blocks.p[i].data(), static_cast<int>(k));
      }
      solver_options.linear_solver_ordering = groups;
    }
    ceres::Solver::Summary summary;
    {
      const SerialOpenMp serial(options.num_threads == 1);
      ceres::Solve(solver_options, &problem, &summary);
    }
    if (!summary.IsSolutionUsable()) {
      return make_error(ErrorCode::kFailed, "pose graph: Ceres found no usable solution: " + summary.message);
    }
    result.summary.converged = summary.termination_type == ceres::CONVERGENCE;
    result.summary.iterations = static_cast<int>(summary.iterations.size());
    result.summary.initial_cost = summary.initial_cost;
    result.summary.final_cost = summary.final_cost;
    result.summary.solve_seconds = summary.total_time_in_seconds;
    result.summary.message = summary.message;
  } else {
    result.summary.converged = true;
    result.summary.message = "no edges";
  }
  for (size_t i = 0; i < nodes_.size(); ++i) {
    result.poses.emplace_back(nodes_[i].first, Pose(blocks.q[i], blocks.p[i]));
  }
  for (size_t k = 0; k < edges_.size(); ++k) {
    const PoseGraphEdge& e = edges_[k];
    if (!e.loop) continue;
    const Pose& from = result.poses[index_of_id_.at(e.from)].second;
    const Pose& to = result.poses[index_of_id_.at(e.to)].second;
    const Vector6d r = residual(e, from, to);
    LoopEdgeReport report{k, e.from, e.to, r.dot(e.information * r), 1.0, false};
    report.weight = robust_weight(options.loop_kernel, std::sqrt(report.chi2), options.loop_kernel_scale);
    report.outlier = report.chi2 > options.outlier_chi2;
    result.loops.push_back(report);
  }
  return result;
}

}  // namespace slict::loop
