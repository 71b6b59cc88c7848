#pragma once
// Uniform quintic B-splines: C4 continuous curves, so a trajectory built from them has continuous
// velocity, acceleration, jerk and snap, and the IMU signals (acceleration, angular rate) are smooth.
#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>

namespace slict::sim {

/// Derivative `order` (0..4) of the cardinal quintic B-spline B5 (support [0, 6]) at y, from the
/// truncated-power form B5^(m)(y) = 1/(5-m)! sum_{j=0}^{6} (-1)^j C(6,j) (y - j)_+^(5-m).
inline double cardinal_quintic(double y, int order) {
  static constexpr std::array<double, 7> kBinom = {1, 6, 15, 20, 15, 6, 1};
  static constexpr std::array<double, 5> kInvFactorial = {1.0 / 120, 1.0 / 24, 1.0 / 6, 1.0 / 2, 1.0};
  const int power = 5 - order;
  double sum = 0.0;
  for (int j = 0; j <= 6; ++j) {
    const double d = y - j;
    if (d <= 0.0) break;
    const double term = kBinom[static_cast<size_t>(j)] * std::pow(d, power);
    sum += (j % 2 == 0) ? term : -term;
  }
  return sum * kInvFactorial[static_cast<size_t>(order)];
}

/// value(t) = sum_i c_i B5((t - t_origin) / h - i) with `Channels` channels per control point.
/// Control point i mostly shapes the curve near t_origin + (i + 3) h. Defined on
/// [t_origin + 5 h, t_origin + N h] for N control points (N >= 6); outside it is clamped.
template <int Channels>
class QuinticBSpline {
 public:
  static constexpr int kMaxOrder = 4;
  using Control = Eigen::Matrix<double, Channels, Eigen::Dynamic>;
  /// Column m holds the m-th time derivative (units per s^m).
  using Derivatives = Eigen::Matrix<double, Channels, kMaxOrder + 1>;

  QuinticBSpline() = default;
  QuinticBSpline(double t_origin, double knot_spacing, Control control)
      : t_origin_(t_origin), h_(knot_spacing), control_(std::move(control)) {}

  double begin() const { return t_origin_ + 5.0 * h_; }
  double end() const { return t_origin_ + static_cast<double>(control_.cols()) * h_; }
  double knot_spacing() const { return h_; }
  const Control& control() const { return control_; }
  /// Time the basis of control point i is centred on.
  double control_time(Eigen::Index i) const { return t_origin_ + (static_cast<double>(i) + 3.0) * h_; }

  /// Derivatives 0..max_order (<= 4) at t; higher columns are left zero.
  Derivatives evaluate(double t, int max_order) const {
    Derivatives out = Derivatives::Zero();
    const Eigen::Index n = control_.cols();
    if (n < 6) return out;
    const double u = (t - t_origin_) / h_;
    Eigen::Index first = static_cast<Eigen::Index>(std::floor(u)) - 5;
    first = std::clamp<Eigen::Index>(first, 0, n - 6);
    const double x = std::clamp(u - static_cast<double>(first + 5), 0.0, 1.0);
    double scale = 1.0;
    for (int m = 0; m <= std::min(max_order, kMaxOrder); ++m) {
      for (int k = 0; k < 6; ++k) {
        const double w = cardinal_quintic(5.0 + x - k, m) * scale;
        out.col(m) += w * control_.col(first + k);
      }
      scale /= h_;
    }
    return out;
  }

 private:
  double t_origin_ = 0.0;
  double h_ = 1.0;
  Control control_;
};

}  // namespace slict::sim
