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
  Duration max_abs_dt;          // largest |t_est - t_ref| among the pairs (interpolated: to the nearer of
                                // the two poses interpolated between)
  size_t interpolated = 0;      // pairs whose pose on one side is interpolated (associate_interpolated)
};

/// Pairs with their poses: the stamp of each, the estimate's pose and the reference's pose there.
struct PairedPoses {
  Association association;
  std::vector<Time> stamps;
  std::vector<Pose> est, ref;
};

/// Nearest-neighbour association by stamp: every estimate pose is paired with a reference pose at most
/// `tolerance` away, each reference used at most once. Candidate pairs (each estimate with the reference
/// just before and just after it) are accepted greedily by increasing |dt| (ties: earlier estimate), so
/// a reference claimed by two estimates goes to the closer one and the other may take its next neighbour.
/// Neither input needs to be sorted.
Association associate_by_time(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                              Duration tolerance);
/// Pairs at the stamps of whichever trajectory has fewer poses in the two's common time span (the estimate
/// on a tie), with the other trajectory interpolated there between its poses just before and just after
/// (position linearly, rotation by slerp: slict's model of the motion between two states), when those two are
/// at most `max_gap` apart. A stamp without such a bracket takes the other's nearest pose within `tolerance`,
/// or no pair. So a continuous-time estimate whose states do not fall on the reference's stamps is compared
/// where the reference is, not up to `tolerance` away; one pair per pose of the sparser trajectory, so the
/// per-frame RPE stays per frame of it. Pairs' indices name the nearest pose on each side. Poses of either
/// trajectory more than `tolerance` outside the other's time span count as unmatched.
PairedPoses associate_interpolated(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                                   Duration tolerance, Duration max_gap);
/// i <-> i for i < min(sizes).
Association associate_by_index(size_t n_est, size_t n_ref);

}  // namespace slict::eval
