#pragma once
// Pairing estimated poses with reference poses.
#include <cstddef>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::eval {

struct PosePair {
  size_t est = 0;  // index into the estimate
  size_t ref = 0;  // index into the reference
};

struct Association {
  std::vector<PosePair> pairs;  // ascending in estimate time
  size_t unmatched_est = 0;
  size_t unmatched_ref = 0;
  Duration max_abs_dt;          // largest |t_est - t_ref| among the pairs
};

/// Nearest-neighbour association by stamp: every estimate pose is paired with a reference pose at most
/// `tolerance` away, each reference used at most once. Candidate pairs (each estimate with the reference
/// just before and just after it) are accepted greedily by increasing |dt| (ties: earlier estimate), so
/// a reference claimed by two estimates goes to the closer one and the other may take its next neighbour.
/// Neither input needs to be sorted.
Association associate_by_time(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                              Duration tolerance);
/// i <-> i for i < min(sizes).
Association associate_by_index(size_t n_est, size_t n_ref);

}  // namespace slict::eval
