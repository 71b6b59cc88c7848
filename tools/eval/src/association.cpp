#include "slict/eval/association.hpp"

#include <algorithm>
#include <numeric>

namespace slict::eval {
namespace {

struct Candidate {
  int64_t abs_dt_ns;
  size_t est;
  size_t ref;
};

/// Indices of `poses` sorted by stamp (stable: equal stamps keep file order).
std::vector<size_t> order_by_time(const std::vector<StampedPose>& poses) {
  std::vector<size_t> order(poses.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return poses[a].stamp < poses[b].stamp; });
  return order;
}

/// Each estimate with the reference just before and just after it (in time), if within tolerance.
std::vector<Candidate> candidates(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                                  const std::vector<size_t>& ref_order, Duration tolerance) {
  std::vector<Candidate> out;
  for (size_t i = 0; i < est.size(); ++i) {
    const Time t = est[i].stamp;
    const auto it = std::lower_bound(ref_order.begin(), ref_order.end(), t,
                                     [&](size_t r, Time value) { return ref[r].stamp < value; });
    const auto consider = [&](std::vector<size_t>::const_iterator c) {
      const int64_t dt = (ref[*c].stamp - t).ns();
      const int64_t abs_dt = dt < 0 ? -dt : dt;
      if (abs_dt <= tolerance.ns()) out.push_back({abs_dt, i, *c});
    };
    if (it != ref_order.end()) consider(it);
    if (it != ref_order.begin()) consider(std::prev(it));
  }
  return out;
}

}  // namespace

Association associate_by_time(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                              Duration tolerance) {
  std::vector<Candidate> cands = candidates(est, ref, order_by_time(ref), tolerance);
  std::sort(cands.begin(), cands.end(), [&](const Candidate& a, const Candidate& b) {
    if (a.abs_dt_ns != b.abs_dt_ns) return a.abs_dt_ns < b.abs_dt_ns;
    if (est[a.est].stamp != est[b.est].stamp) return est[a.est].stamp < est[b.est].stamp;
    return a.est != b.est ? a.est < b.est : a.ref < b.ref;
  });
  std::vector<bool> est_used(est.size(), false);
  std::vector<bool> ref_used(ref.size(), false);
  Association result;
  for (const Candidate& c : cands) {
    if (est_used[c.est] || ref_used[c.ref]) continue;
    est_used[c.est] = ref_used[c.ref] = true;
    result.pairs.push_back({c.est, c.ref});
    result.max_abs_dt = std::max(result.max_abs_dt, Duration::nanoseconds(c.abs_dt_ns));
  }
  std::sort(result.pairs.begin(), result.pairs.end(), [&](const PosePair& a, const PosePair& b) {
    return est[a.est].stamp != est[b.est].stamp ? est[a.est].stamp < est[b.est].stamp : a.est < b.est;
  });
  result.unmatched_est = est.size() - result.pairs.size();
  result.unmatched_ref = ref.size() - result.pairs.size();
  return result;
}

Association associate_by_index(size_t n_est, size_t n_ref) {
  Association result;
  const size_t n = std::min(n_est, n_ref);
  for (size_t i = 0; i < n; ++i) result.pairs.push_back({i, i});
  result.unmatched_est = n_est - n;
  result.unmatched_ref = n_ref - n;
  return result;
}

}  // namespace slict::eval
