#include "slict/odometry/factors.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <utility>
#include <vector>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {

using Eigen::Map;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using lie::exp_quat;
using lie::hat;
using lie::log_quat;
using lie::right_jacobian;
using lie::right_jacobian_inv;

namespace {

using RowJac15x7 = Eigen::Matrix<double, 15, 7, Eigen::RowMajor>;
using RowJac15x9 = Eigen::Matrix<double, 15, 9, Eigen::RowMajor>;

Quaterniond quat(const double* pose7) { return Quaterniond(pose7[6], pose7[3], pose7[4], pose7[5]); }
Vector3d position(const double* pose7) { return Vector3d(pose7[0], pose7[1], pose7[2]); }

}  // namespace

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Quaterniond q = (quat(x) * exp_quat(Vector3d(delta[3], delta[4], delta[5]))).normalized();
  for (int i = 0; i < 3; ++i) x_plus_delta[i] = x[i] + delta[i];
  x_plus_delta[3] = q.x();
  x_plus_delta[4] = q.y();
  x_plus_delta[5] = q.z();
  x_plus_delta[6] = q.w();
  return true;
}

bool PoseManifold::PlusJacobian(const double*, double* jacobian) const {
  Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Vector3d dtheta = log_quat(quat(x).conjugate() * quat(y));
  for (int i = 0; i < 3; ++i) y_minus_x[i] = y[i] - x[i];
  for (int i = 0; i < 3; ++i) y_minus_x[3 + i] = dtheta[i];
  return true;
}

bool PoseManifold::MinusJacobian(const double*, double* jacobian) const {
  Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

void to_blocks(const NavState& x, double* pose7, double* sb9) {
  for (int i = 0; i < 3; ++i) pose7[i] = x.p_world_body[i];
  pose7[3] = x.q_world_body.x();
  pose7[4] = x.q_world_body.y();
  pose7[5] = x.q_world_body.z();
  pose7[6] = x.q_world_body.w();
  for (int i = 0; i < 3; ++i) {
    sb9[i] = x.v_world[i];
    sb9[3 + i] = x.bias_gyro[i];
    sb9[6 + i] = x.bias_accel[i];
  }
}

void from_blocks(const double* pose7, const double* sb9, NavState& x) {
  x.p_world_body = position(pose7);
  x.q_world_body = quat(pose7).normalized();
  x.v_world = Vector3d(sb9[0], sb9[1], sb9[2]);
  x.bias_gyro = Vector3d(sb9[3], sb9[4], sb9[5]);
  x.bias_accel = Vector3d(sb9[6], sb9[7], sb9[8]);
}

namespace {

/// The IMU factor's residual and its Jacobians w.r.t. the two states' blocks, for gravity g_ (world).
bool evaluate_imu(const Preintegration& pre, const Eigen::Matrix<double, 15, 15>& sqrt_info_, const Vector3d& g_,
                  double const* const* parameters, double* residuals, double** jacobians) {
  const Preintegration* pre_ = &pre;
  NavState xi, xj;
  from_blocks(parameters[0], parameters[1], xi);
  from_blocks(parameters[2], parameters[3], xj);
  const Eigen::Matrix<double, 15, 1> r = pre_->residual(xi, xj, g_);
  Map<Eigen::Matrix<double, 15, 1>> res(residuals);
  res = sqrt_info_ * r;
  if (jacobians == nullptr) return true;

  const double dt = pre_->dt();
  const Matrix3d Ri = xi.q_world_body.toRotationMatrix();
  const Matrix3d Rj = xj.q_world_body.toRotationMatrix();
  const Matrix3d RiT = Ri.transpose();
  const Vector3d rR = r.segment<3>(kResR);
  const Matrix3d Jr_inv = right_jacobian_inv(rR);
  const Vector3d dbg = xi.bias_gyro - pre_->bias_gyro();

  if (jacobians[0]) {  // pose_i: (dp_i, dtheta_i)
    Map<RowJac15x7> J(jacobians[0]);
    Eigen::Matrix<double, 15, 6> Jl = Eigen::Matrix<double, 15, 6>::Zero();
    Jl.block<3, 3>(kResR, 3) = -Jr_inv * Rj.transpose() * Ri;
    Jl.block<3, 3>(kResV, 3) = hat(RiT * (xj.v_world - xi.v_world - g_ * dt));
    Jl.block<3, 3>(kResP, 0) = -RiT;
    Jl.block<3, 3>(kResP, 3) =
        hat(RiT * (xj.p_world_body - xi.p_world_body - xi.v_world * dt - 0.5 * g_ * dt * dt));
    J.setZero();
    J.leftCols<6>() = sqrt_info_ * Jl;
  }
  if (jacobians[1]) {  // speed_bias_i: (v_i, bg_i, ba_i)
    Map<RowJac15x9> J(jacobians[1]);
    Eigen::Matrix<double, 15, 9> Jl = Eigen::Matrix<double, 15, 9>::Zero();
    Jl.block<3, 3>(kResR, 3) =
        -Jr_inv * lie::exp_so3(rR).transpose() * right_jacobian(pre_->dR_dbg() * dbg) * pre_->dR_dbg();
    Jl.block<3, 3>(kResV, 0) = -RiT;
    Jl.block<3, 3>(kResV, 3) = -pre_->dv_dbg();
    Jl.block<3, 3>(kResV, 6) = -pre_->dv_dba();
    Jl.block<3, 3>(kResP, 0) = -RiT * dt;
    Jl.block<3, 3>(kResP, 3) = -pre_->dp_dbg();
    Jl.block<3, 3>(kResP, 6) = -pre_->dp_dba();
    Jl.block<3, 3>(kResBg, 3) = -Matrix3d::Identity();
    Jl.block<3, 3>(kResBa, 6) = -Matrix3d::Identity();
    J = sqrt_info_ * Jl;
  }
  if (jacobians[2]) {  // pose_j
    Map<RowJac15x7> J(jacobians[2]);
    Eigen::Matrix<double, 15, 6> Jl = Eigen::Matrix<double, 15, 6>::Zero();
    Jl.block<3, 3>(kResR, 3) = Jr_inv;
    Jl.block<3, 3>(kResP, 0) = RiT;
    J.setZero();
    J.leftCols<6>() = sqrt_info_ * Jl;
  }
  if (jacobians[3]) {  // speed_bias_j
    Map<RowJac15x9> J(jacobians[3]);
    Eigen::Matrix<double, 15, 9> Jl = Eigen::Matrix<double, 15, 9>::Zero();
    Jl.block<3, 3>(kResV, 0) = RiT;
    Jl.block<3, 3>(kResBg, 3) = Matrix3d::Identity();
    Jl.block<3, 3>(kResBa, 6) = Matrix3d::Identity();
    J = sqrt_info_ * Jl;
  }
  return true;
}

}  // namespace

ImuFactor::ImuFactor(std::shared_ptr<const Preintegration> preintegration, const Vector3d& gravity_world)
    : pre_(std::move(preintegration)), g_(gravity_world), sqrt_info_(pre_->sqrt_information()) {}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return evaluate_imu(*pre_, sqrt_info_, g_, parameters, residuals, jacobians);
}

Vector3d gravity_from_tilt(const double* tilt, double gravity) {
  return lie::exp_so3(Vector3d(tilt[0], tilt[1], 0.0)) * Vector3d(0.0, 0.0, -gravity);
}

Eigen::Matrix<double, 3, 2> gravity_tilt_jacobian(const double* tilt, double gravity) {
  // g = Exp(phi) g0, phi = (tx, ty, 0): Exp(phi + d) = Exp(Jl(phi) d) Exp(phi), so dg/dphi = -[g]x Jl(phi).
  const Vector3d phi(tilt[0], tilt[1], 0.0);
  const Matrix3d J = -hat(gravity_from_tilt(tilt, gravity)) * lie::left_jacobian(phi);
  return J.leftCols<2>();
}

ImuGravityFactor::ImuGravityFactor(std::shared_ptr<const Preintegration> preintegration, double gravity)
    : pre_(std::move(preintegration)), gravity_(gravity), sqrt_info_(pre_->sqrt_information()) {}

bool ImuGravityFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Vector3d g = gravity_from_tilt(parameters[4], gravity_);
  if (!evaluate_imu(*pre_, sqrt_info_, g, parameters, residuals, jacobians)) return false;
  if (jacobians == nullptr || jacobians[4] == nullptr) return true;
  // The residual depends on g through r_v = R_i^T (v_j - v_i - g dt) and r_p = R_i^T (p_j - p_i - v_i dt - g dt^2 / 2).
  const double dt = pre_->dt();
  Eigen::Quaterniond qi(parameters[0][6], parameters[0][3], parameters[0][4], parameters[0][5]);
  const Matrix3d RiT = qi.normalized().toRotationMatrix().transpose();
  const Eigen::Matrix<double, 3, 2> dg = gravity_tilt_jacobian(parameters[4], gravity_);
  Eigen::Matrix<double, 15, 2> Jl = Eigen::Matrix<double, 15, 2>::Zero();
  Jl.block<3, 2>(kResV, 0) = -RiT * dg * dt;
  Jl.block<3, 2>(kResP, 0) = -0.5 * RiT * dg * dt * dt;
  Map<Eigen::Matrix<double, 15, 2, Eigen::RowMajor>> J(jacobians[4]);
  J = sqrt_info_ * Jl;
  return true;
}

PointToSurfelFactor::PointToSurfelFactor(const Vector3d& f_body, double s, const Vector3d& normal,
                                         const Vector3d& mean, double weight)
    : f_(f_body), n_(normal), mu_(mean), s_(s), w_(weight) {}

namespace {

/// Rodrigues' coefficients of psi = s phi, theta = |psi|: Exp(psi) = I + A [psi]x + B [psi]x^2 and
/// Jr(psi) = I - B [psi]x + C [psi]x^2, with A = sin(t)/t, B = (1 - cos t)/t^2, C = (t - sin t)/t^3.
struct Rodrigues {
  Vector3d psi;
  double A = 1, B = 0.5, C = 1.0 / 6.0;

  Rodrigues() : psi(Vector3d::Zero()) {}  // psi = 0 (the coefficients' limits above)
  explicit Rodrigues(const Vector3d& v) : psi(v) {
    const double t2 = v.squaredNorm();
    if (t2 < kSeriesAngle2) {
      // Series to t^8: the first omitted terms are below 3e-18 for t < 0.1 (the angle a continuous-time
      // segment turns through is a few hundredths of a radian).
      A = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)));
      B = 0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0))));
      C = (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)))) / 6.0;
    } else {
      const double t = std::sqrt(t2), st = std::sin(t), ct = std::cos(t);
      A = st / t;
      B = (1.0 - ct) / t2;
      C = (t - st) / (t2 * t);
    }
  }
  /// Exp(+-psi) x.
  Vector3d rotate(const Vector3d& x) const { return x + A * psi.cross(x) + B * psi.cross(psi.cross(x)); }
  Vector3d rotate_back(const Vector3d& x) const { return x - A * psi.cross(x) + B * psi.cross(psi.cross(x)); }
  /// Jr(psi)^T x = Jr(-psi) x.
  Vector3d jr_transpose(const Vector3d& x) const { return x + B * psi.cross(x) + C * psi.cross(psi.cross(x)); }

  static constexpr double kSeriesAngle2 = 0.1 * 0.1;
};

/// eq. (7) between two pose blocks: the terms shared by every point measured between them. Per point it
/// works on vectors only (Rodrigues' formula for R_a^T R_s = Exp(s phi) applied to a vector): no rotation
/// matrix or Jacobian matrix is formed per point.
class Segment {
 public:
  Segment(const double* pose_a, const double* pose_b, bool with_jacobians)
      : qa_(quat(pose_a).normalized()), pa_(position(pose_a)), pb_(position(pose_b)),
        phi_(log_quat(qa_.conjugate() * quat(pose_b).normalized())), Ra_(qa_.toRotationMatrix()) {
    if (with_jacobians) {
      Jri_neg_ = right_jacobian_inv(-phi_);
      Jri_pos_ = right_jacobian_inv(phi_);
    }
  }

  /// r = w n^T (R_s f + p_s - mu), R_s = R_a Exp(s phi); the coefficients go to *rel for jacobian().
  double residual(const PointToSurfelBatchFactor::Item& it, Rodrigues* rel) const {
    *rel = Rodrigues(it.s * phi_);
    const Vector3d ps = (1.0 - it.s) * pa_ + it.s * pb_;
    return it.weight * it.normal.dot(Ra_ * rel->rotate(it.f_body) + ps - it.mean);
  }

  /// scale * dr/d(pose_a), dr/d(pose_b) as ambient rows [J_local | 0] (either pointer may be null):
  /// d(R_s f) = -R_s [f]x dtheta_s, dtheta_s = (Exp(-s phi) - s Jr(s phi) Jr^-1(-phi)) dtheta_a
  ///                                          + s Jr(s phi) Jr^-1(phi) dtheta_b.
  /// With g = Exp(-s phi) R_a^T (scale w n) the row -g^T [f]x is h^T, h = f x g; then
  /// h^T Exp(-s phi) = (Exp(s phi) h)^T and h^T Jr(s phi) = (Jr(s phi)^T h)^T.
  void jacobian(const PointToSurfelBatchFactor::Item& it, const Rodrigues& rel, double scale, double* Ja,
                double* Jb) const {
    using Row7 = Eigen::Matrix<double, 1, 7>;
    const double s = it.s;
    const Vector3d wn = scale * it.weight * it.normal;
    const Vector3d h = it.f_body.cross(rel.rotate_back(Ra_.transpose() * wn));
    const Eigen::RowVector3d hJr = rel.jr_transpose(h).transpose();
    if (Ja != nullptr) {
      Map<Row7> J(Ja);
      J.setZero();
      J.leftCols<3>() = (1.0 - s) * wn.transpose();
      J.block<1, 3>(0, 3) = rel.rotate(h).transpose() - s * (hJr * Jri_neg_);
    }
    if (Jb != nullptr) {
      Map<Row7> J(Jb);
      J.setZero();
      J.leftCols<3>() = s * wn.transpose();
      J.block<1, 3>(0, 3) = s * (hJr * Jri_pos_);
    }
  }

 private:
  Quaterniond qa_;
  Vector3d pa_, pb_, phi_;
  Matrix3d Ra_, Jri_neg_ = Matrix3d::Identity(), Jri_pos_ = Matrix3d::Identity();
};

}  // namespace

bool PointToSurfelFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const bool jac = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  const Segment seg(parameters[0], parameters[1], jac);
  const PointToSurfelBatchFactor::Item it{f_, n_, mu_, s_, w_};
  Rodrigues rel;
  residuals[0] = seg.residual(it, &rel);
  if (jac) seg.jacobian(it, rel, 1.0, jacobians[0], jacobians[1]);
  return true;
}

PointToSurfelBatchFactor::PointToSurfelBatchFactor(std::vector<Item> items, double huber, Rows rows)
    : items_(std::move(items)), huber_(huber),
      compressed_(rows == Rows::kCompressed && items_.size() > static_cast<size_t>(kCompressedRows)) {
  set_num_residuals(compressed_ ? kCompressedRows : static_cast<int>(items_.size()));
  mutable_parameter_block_sizes()->assign({7, 7});
}

namespace {

/// Huber by the square-root reparametrisation (see the header): r' and the Jacobian's scale.
std::pair<double, double> huber_rows(double r, double huber) {
  const double a = std::abs(r);
  if (huber <= 0 || a <= huber) return {r, 1.0};
  const double r_out = std::copysign(std::sqrt(2.0 * huber * a - huber * huber), r);
  return {r_out, huber / std::abs(r_out)};
}

}  // namespace

bool PointToSurfelBatchFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (compressed_) return evaluate_compressed(parameters, residuals, jacobians);
  const bool jac = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  const Segment seg(parameters[0], parameters[1], jac);
  for (size_t i = 0; i < items_.size(); ++i) {
    Rodrigues rel;
    const auto [r_out, scale] = huber_rows(seg.residual(items_[i], &rel), huber_);
    residuals[i] = r_out;
    if (jac) {
      seg.jacobian(items_[i], rel, scale, jacobians[0] ? jacobians[0] + 7 * i : nullptr,
                   jacobians[1] ? jacobians[1] + 7 * i : nullptr);
    }
  }
  return true;
}

bool PointToSurfelBatchFactor::evaluate_compressed(double const* const* parameters, double* residuals,
                                                   double** jacobians) const {
  constexpr int n = kCompressedRows;
  using Row7 = Eigen::Matrix<double, 1, 7>;
  using Vector13 = Eigen::Matrix<double, n, 1>;
  using Matrix13 = Eigen::Matrix<double, n, n>;
  const bool jac = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  const Segment seg(parameters[0], parameters[1], jac);
  Map<Vector13> out(residuals);
  out.setZero();
  if (!jac) {
    double sum = 0;
    for (const Item& it : items_) {
      Rodrigues rel;
      const double r = huber_rows(seg.residual(it, &rel), huber_).first;
      sum += r * r;
    }
    out[0] = std::sqrt(sum);
    return true;
  }
  // A^T, A = [J_a | J_b | r] in tangent columns (one column per point), then its Gram matrix in one product.
  thread_local std::vector<double> buffer;
  buffer.resize(static_cast<size_t>(n) * items_.size());
  Map<Eigen::Matrix<double, n, Eigen::Dynamic>> At(buffer.data(), n, static_cast<Eigen::Index>(items_.size()));
  Row7 Ja, Jb;
  for (size_t i = 0; i < items_.size(); ++i) {
    Rodrigues rel;
    const auto [r, scale] = huber_rows(seg.residual(items_[i], &rel), huber_);
    seg.jacobian(items_[i], rel, scale, Ja.data(), Jb.data());
    auto a = At.col(static_cast<Eigen::Index>(i));
    a << Ja.leftCols<6>().transpose(), Jb.leftCols<6>().transpose(), r;
  }
  Matrix13 G;
  G.noalias() = At * At.transpose();
  // The pivoted LDL^T of G: R = D^1/2 L^T with the pivoting undone on its columns has R^T R = G (D >= 0 for a
  // Gram matrix; rounding below 0 is clamped). tests/odometry: the cost, J^T r and J^T J of both forms agree.
  const Eigen::LDLT<Matrix13, Eigen::Lower> ldlt(G);
  const Vector13 d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  const Matrix13 DU = d.asDiagonal() * Matrix13(ldlt.matrixU());
  const Matrix13 R = DU * ldlt.transpositionsP().transpose();
  out = R.col(n - 1);
  using RowJac = Eigen::Matrix<double, n, 7, Eigen::RowMajor>;
  for (int b = 0; b < 2; ++b) {
    if (jacobians[b] == nullptr) continue;
    Map<RowJac> J(jacobians[b]);
    J.leftCols<6>() = R.middleCols<6>(6 * b);
    J.col(6).setZero();
  }
  return true;
}

PointToSurfelFactorSingle::PointToSurfelFactorSingle(const Vector3d& f_body, const Vector3d& normal,
                                                     const Vector3d& mean, double weight)
    : f_(f_body), n_(normal), mu_(mean), w_(weight) {}

bool PointToSurfelFactorSingle::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Quaterniond q = quat(parameters[0]).normalized();
  residuals[0] = w_ * n_.dot(q * f_ + position(parameters[0]) - mu_);
  if (jacobians && jacobians[0]) {
    Map<Eigen::Matrix<double, 1, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.leftCols<3>() = w_ * n_.transpose();
    J.block<1, 3>(0, 3) = -w_ * n_.transpose() * q.toRotationMatrix() * hat(f_);
  }
  return true;
}

}  // namespace slict::odometry
