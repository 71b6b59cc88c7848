#pragma once
// Marginalisation of the oldest states into a prior (METHOD.md step 8; the reference code drops them).
// The factors touching the states to remove are linearised at the current estimate, their normal
// equations H dx = -b formed in tangent coordinates, and the removed blocks eliminated with the Schur
// complement: H* = H_kk - H_km H_mm^-1 H_mk, b* = b_k - H_km H_mm^-1 b_m. The prior is the factor
// r = r0 + J (x [-] x0) with J^T J = H* and J^T r0 = b*.
#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <Eigen/Core>

#include "slict/interfaces/status.hpp"

namespace slict::odometry {

enum class BlockKind { kPose, kEuclidean };  // kPose: PoseManifold (7 ambient, 6 tangent)

struct PriorBlock {
  double* block = nullptr;  // the live parameter block (must outlive the prior)
  BlockKind kind = BlockKind::kEuclidean;
  int ambient = 0;
  std::vector<double> x0;  // linearisation point
  int tangent() const { return kind == BlockKind::kPose ? 6 : ambient; }
};

struct Prior {
  std::vector<PriorBlock> blocks;
  Eigen::MatrixXd J;   // rows = rank of H*, cols = sum of tangent sizes
  Eigen::VectorXd r0;
  bool empty() const { return blocks.empty() || J.rows() == 0; }
};

/// r = r0 + J dx, dx = concatenated (x [-] x0) per block; analytic Jacobian through the tangent space.
class PriorFactor final : public ceres::CostFunction {
 public:
  explicit PriorFactor(std::shared_ptr<const Prior> prior);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::shared_ptr<const Prior> prior_;
};

class Marginalizer {
 public:
  /// A factor to linearise (not owned: it must live until marginalize() returns) on `blocks`.
  void add_factor(const ceres::CostFunction* factor, const ceres::LossFunction* loss, std::vector<double*> blocks);
  /// Declares the kind of a parameter block used by the factors.
  void set_block(double* block, BlockKind kind, int ambient);
  /// Eliminates `remove`; the prior covers every other block the factors touch.
  Result<Prior> marginalize(const std::vector<double*>& remove) const;

 private:
  struct Factor {
    const ceres::CostFunction* f;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
  };
  std::vector<Factor> factors_;
  std::vector<PriorBlock> known_;
};

}  // namespace slict::odometry
