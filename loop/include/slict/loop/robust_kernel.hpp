#pragma once
// Robust kernels as IRLS weights w(r) = rho'(r) / r for a residual r and scale k (same unit as r):
//   Huber:          rho = r^2/2 (|r| <= k), k |r| - k^2/2 else;  w = min(1, k / |r|)
//   Cauchy:         rho = k^2/2 log(1 + r^2/k^2);                w = 1 / (1 + r^2/k^2)
//   Geman-McClure:  rho = (r^2/2) k^2 / (k^2 + r^2);             w = k^4 / (k^2 + r^2)^2
#include <cmath>

#include "slict/loop/options.hpp"

namespace slict::loop {

inline double robust_weight(RobustKernel kernel, double r, double k) {
  const double r2 = r * r;
  const double k2 = k * k;
  switch (kernel) {
    case RobustKernel::kNone:
      return 1.0;
    case RobustKernel::kHuber:
      return std::abs(r) <= k ? 1.0 : k / std::abs(r);
    case RobustKernel::kCauchy:
      return 1.0 / (1.0 + r2 / k2);
    case RobustKernel::kGemanMcClure: {
      const double d = k2 + r2;
      return k2 * k2 / (d * d);
    }
  }
  return 1.0;
}

}  // namespace slict::loop
