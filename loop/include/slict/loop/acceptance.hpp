#pragma once
// The acceptance test of a registered loop candidate (false loops are worse than missed ones): the
// registration converged, its fitness and inlier ratio pass, its translation is observable (not a
// corridor), and it agrees with the odometry: the correction T_guess^-1 T_icp stays within a bound that
// grows with the path travelled between the two keyframes.
#include <string>

#include "slict/interfaces/pose.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

/// lambda_min / lambda_max of the translation block of an ICP information matrix (0 when degenerate).
double translation_observability(const Matrix6d& information);

/// Empty when `icp` (registered from T_guess) is accepted; else the first failed check, with numbers.
std::string acceptance_failure(const IcpResult& icp, const Pose& T_guess, double path_separation,
                               const AcceptanceOptions& options);

}  // namespace slict::loop
