#include "slict/eval/association.hpp"

#include <algorithm>
#include <numeric>

#include "slict/interfaces/lie.hpp"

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

namespace {

/// The pose of `poses` (in the time order `order`) at `t`: exact, interpolated across a gap of at most
/// `max_gap`, or the nearest within `tolerance`; with the index of the nearest pose and its |dt|.
struct Sampled {
  bool ok = false;
  bool interpolated = false;
  Pose pose;
  size_t nearest = 0;
  int64_t abs_dt_ns = 0;
};

Sampled sample_at(const std::vector<StampedPose>& poses, const std::vector<size_t>& order, Time t, Duration tolerance,
                  Duration max_gap) {
  Sampled out;
  const auto it = std::lower_bound(order.begin(), order.end(), t,
                                   [&](size_t i, Time value) { return poses[i].stamp < value; });
  const bool after = it != order.end(), before = it != order.begin();
  if (after && poses[*it].stamp == t) {
    out = {true, false, poses[*it].pose, *it, 0};
    return out;
  }
  if (after && before) {
    const StampedPose& a = poses[*std::prev(it)];
    const StampedPose& b = poses[*it];
    const int64_t da = (t - a.stamp).ns(), db = (b.stamp - t).ns();
    out.nearest = da <= db ? *std::prev(it) : *it;
    out.abs_dt_ns = std::min(da, db);
    if ((b.stamp - a.stamp) <= max_gap) {
      out.ok = out.interpolated = true;
      out.pose = lie::interpolate(a.pose, b.pose, static_cast<double>(da) / static_cast<double>(da + db));
      return out;
    }
  } else if (after) {
    out.nearest = *it;
    out.abs_dt_ns = (poses[*it].stamp - t).ns();
  } else if (before) {
    out.nearest = *std::prev(it);
    out.abs_dt_ns = (t - poses[out.nearest].stamp).ns();
  } else {
    return out;
  }
  if (out.abs_dt_ns <= tolerance.ns()) {
    out.ok = true;
    out.pose = poses[out.nearest].pose;
  }
  return out;
}

/// Poses of `poses` within [lo - margin, hi + margin].
size_t count_within(const std::vector<StampedPose>& poses, Time lo, Time hi, Duration margin) {
  return static_cast<size_t>(std::count_if(poses.begin(), poses.end(), [&](const StampedPose& p) {
    return !(p.stamp < lo - margin) && !(hi + margin < p.stamp);
  }));
}

}  // namespace

PairedPoses associate_interpolated(const std::vector<StampedPose>& est, const std::vector<StampedPose>& ref,
                                   Duration tolerance, Duration max_gap) {
  PairedPoses out;
  Association& a = out.association;
  if (est.empty() || ref.empty()) {
    a.unmatched_est = est.size();
    a.unmatched_ref = ref.size();
    return out;
  }
  const std::vector<size_t> est_order = order_by_time(est), ref_order = order_by_time(ref);
  const Time lo = std::max(est[est_order.front()].stamp, ref[ref_order.front()].stamp);
  const Time hi = std::min(est[est_order.back()].stamp, ref[ref_order.back()].stamp);
  a.unmatched_est = est.size() - count_within(est, ref[ref_order.front()].stamp, ref[ref_order.back()].stamp, tolerance);
  a.unmatched_ref = ref.size() - count_within(ref, est[est_order.front()].stamp, est[est_order.back()].stamp, tolerance);
  const bool est_drives = count_within(est, lo, hi, Duration()) <= count_within(ref, lo, hi, Duration());
  const auto& driver = est_drives ? est : ref;
  const auto& driver_order = est_drives ? est_order : ref_order;
  const auto& other = est_drives ? ref : est;
  const auto& other_order = est_drives ? ref_order : est_order;
  for (const size_t d : driver_order) {
    const Time t = driver[d].stamp;
    const Sampled s = sample_at(other, other_order, t, tolerance, max_gap);
    if (!s.ok) continue;
    a.pairs.push_back(est_drives ? PosePair{d, s.nearest} : PosePair{s.nearest, d});
    a.max_abs_dt = std::max(a.max_abs_dt, Duration::nanoseconds(s.abs_dt_ns));
    a.interpolated += s.interpolated ? 1 : 0;
    out.stamps.push_back(t);
    out.est.push_back(est_drives ? driver[d].pose : s.pose);
    out.ref.push_back(est_drives ? s.pose : driver[d].pose);
  }
  return out;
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
