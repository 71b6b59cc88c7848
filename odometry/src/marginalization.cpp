#include "slict/odometry/marginalization.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Eigenvalues>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {
namespace {

/// x [-] x0 in the tangent space, and its Jacobian w.r.t. a tangent perturbation of x.
void tangent_difference(const PriorBlock& b, const double* x, Eigen::Ref<Eigen::VectorXd> dx,
                        Eigen::Ref<Eigen::MatrixXd> J) {
  J.setIdentity();
  if (b.kind == BlockKind::kPose) {
    for (int i = 0; i < 3; ++i) dx[i] = x[i] - b.x0[static_cast<size_t>(i)];
    const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
    const Eigen::Quaterniond q0(b.x0[6], b.x0[3], b.x0[4], b.x0[5]);
    const Eigen::Vector3d phi = lie::log_quat(q0.conjugate() * q);
    dx.segment<3>(3) = phi;
    J.block<3, 3>(3, 3) = lie::right_jacobian_inv(phi);
  } else {
    for (int i = 0; i < b.ambient; ++i) dx[i] = x[i] - b.x0[static_cast<size_t>(i)];
  }
}

}  // namespace

PriorFactor::PriorFactor(std::shared_ptr<const Prior> prior) : prior_(std::move(prior)) {
  set_num_residuals(static_cast<int>(prior_->J.rows()));
  for (const auto& b : prior_->blocks) mutable_parameter_block_sizes()->push_back(b.ambient);
}

bool PriorFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Prior& p = *prior_;
  const auto rows = p.J.rows();
  Eigen::VectorXd dx(p.J.cols());
  std::vector<Eigen::MatrixXd> Jt(p.blocks.size());
  Eigen::Index col = 0;
  for (size_t i = 0; i < p.blocks.size(); ++i) {
    const int t = p.blocks[i].tangent();
    Jt[i].resize(t, t);
    tangent_difference(p.blocks[i], parameters[i], dx.segment(col, t), Jt[i]);
    col += t;
  }
  Eigen::Map<Eigen::VectorXd>(residuals, rows) = p.r0 + p.J * dx;
  if (jacobians == nullptr) return true;
  col = 0;
  for (size_t i = 0; i < p.blocks.size(); ++i) {
    const int t = p.blocks[i].tangent();
    if (jacobians[i]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[i], rows,
                                                                                            p.blocks[i].ambient);
      J.setZero();
      J.leftCols(t) = p.J.middleCols(col, t) * Jt[i];
    }
    col += t;
  }
  return true;
}

void Marginalizer::add_factor(const ceres::CostFunction* factor, const ceres::LossFunction* loss,
                              std::vector<double*> blocks) {
  factors_.push_back(Factor{factor, loss, std::move(blocks)});
}

void Marginalizer::set_block(double* block, BlockKind kind, int ambient) {
  for (auto& b : known_) {
    if (b.block == block) return;
  }
  PriorBlock b;
  b.block = block;
  b.kind = kind;
  b.ambient = ambient;
  b.x0.assign(block, block + ambient);
  known_.push_back(std::move(b));
}

Result<Prior> Marginalizer::marginalize(const std::vector<double*>& remove) const {
  // Order: removed blocks first, then kept blocks; offsets in tangent coordinates.
  std::vector<const PriorBlock*> order;
  for (double* r : remove) {
    auto it = std::find_if(known_.begin(), known_.end(), [&](const PriorBlock& b) { return b.block == r; });
    if (it == known_.end()) return make_error(ErrorCode::kInvalidArgument, "marginalize: a removed block is unknown");
    order.push_back(&*it);
  }
  int m = 0;
  for (const auto* b : order) m += b->tangent();
  for (const auto& b : known_) {
    if (std::find(remove.begin(), remove.end(), b.block) == remove.end()) order.push_back(&b);
  }
  std::map<const double*, std::pair<int, const PriorBlock*>> offset;
  int n = 0;
  for (const auto* b : order) {
    offset[b->block] = {n, b};
    n += b->tangent();
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const Factor& f : factors_) {
    const int nr = f.f->num_residuals();
    std::vector<const double*> params(f.blocks.begin(), f.blocks.end());
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(f.blocks.size());
    std::vector<double*> jptr;
    for (size_t i = 0; i < f.blocks.size(); ++i) {
      jac[i].resize(nr, f.f->parameter_block_sizes()[i]);
      jptr.push_back(jac[i].data());
    }
    Eigen::VectorXd r(nr);
    if (!f.f->Evaluate(params.data(), r.data(), jptr.data())) {
      return make_error(ErrorCode::kFailed, "marginalize: a factor failed to evaluate");
    }
    double w = 1.0;
    if (f.loss) {
      double rho[3];
      f.loss->Evaluate(r.squaredNorm(), rho);
      w = std::sqrt(std::max(rho[1], 0.0));
    }
    r *= w;
    for (size_t i = 0; i < f.blocks.size(); ++i) {
      const auto [oi, bi] = offset.at(f.blocks[i]);
      const Eigen::MatrixXd Ji = w * jac[i].leftCols(bi->tangent());
      g.segment(oi, bi->tangent()) += Ji.transpose() * r;
      for (size_t j = 0; j < f.blocks.size(); ++j) {
        const auto [oj, bj] = offset.at(f.blocks[j]);
        H.block(oi, oj, bi->tangent(), bj->tangent()) += Ji.transpose() * (w * jac[j].leftCols(bj->tangent()));
      }
    }
  }
  const int k = n - m;
  Prior prior;
  if (k == 0) return prior;
  // Schur complement with a pseudo-inverse of H_mm (eigenvalues below eps dropped).
  const Eigen::MatrixXd Hmm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hmm);
  const double eps = 1e-8;
  const Eigen::VectorXd inv = (es.eigenvalues().array() > eps).select(es.eigenvalues().array().inverse(), 0.0);
  const Eigen::MatrixXd Hmm_inv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  const Eigen::MatrixXd Hkm = H.bottomLeftCorner(k, m);
  const Eigen::MatrixXd Hs = H.bottomRightCorner(k, k) - Hkm * Hmm_inv * Hkm.transpose();
  const Eigen::VectorXd gs = g.tail(k) - Hkm * Hmm_inv * g.head(m);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es2(0.5 * (Hs + Hs.transpose()));
  const Eigen::VectorXd S = es2.eigenvalues();
  std::vector<int> keep;
  for (int i = 0; i < k; ++i) {
    if (S[i] > eps) keep.push_back(i);
  }
  prior.J.resize(static_cast<Eigen::Index>(keep.size()), k);
  prior.r0.resize(static_cast<Eigen::Index>(keep.size()));
  for (size_t row = 0; row < keep.size(); ++row) {
    const int i = keep[row];
    const double s = std::sqrt(S[i]);
    const Eigen::Index ri = static_cast<Eigen::Index>(row);
    prior.J.row(ri) = s * es2.eigenvectors().col(i).transpose();
    prior.r0[ri] = es2.eigenvectors().col(i).dot(gs) / s;
  }
  for (size_t i = remove.size(); i < order.size(); ++i) prior.blocks.push_back(*order[i]);
  return prior;
}

}  // namespace slict::odometry
