// The synchroniser (sync.hpp): per-lidar body-frame point streams and an IMU buffer, cut into bundles
// [t_k - Delta, t_k) driven by the primary lidar (paper Sec. III-A).
#include "slict/odometry/sync.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace slict::odometry {
namespace {

constexpr size_t kRecentStamps = 256;  // per lidar, for duplicate detection after a chunk is consumed

bool finite(const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

bool finite(const ImuSample& s) { return s.gyro.allFinite() && s.accel.allFinite(); }

// Stamps within +-2^62 ns (+-146 years around the epoch) leave room for every offset and window sum.
bool sane_stamp(int64_t t_ns) {
  constexpr int64_t kLimit = int64_t{1} << 62;
  return t_ns > -kLimit && t_ns < kLimit;
}

}  // namespace

bool ScanBundle::complete() const {
  if (!imu_covers_window || imu_gap) return false;
  return std::all_of(lidars.begin(), lidars.end(), [](const LidarContribution& c) { return c.complete; });
}

std::string SyncStatistics::to_string() const {
  std::ostringstream out;
  out << "bundles " << bundles_emitted << " (imu gap " << bundles_imu_gap << ", imu uncovered "
      << bundles_imu_uncovered << ", incomplete " << bundles_incomplete << ")\n";
  for (size_t i = 0; i < lidars.size(); ++i) {
    const LidarSyncStatistics& l = lidars[i];
    out << "lidar " << i << ": scans " << l.scans_received << " accepted " << l.scans_accepted << " duplicate "
        << l.scans_duplicate << " out-of-order " << l.scans_out_of_order << " late " << l.scans_late << " early "
        << l.scans_early << " invalid " << l.scans_invalid << "; points " << l.points_received << " emitted "
        << l.points_emitted << " rejected " << l.points_rejected << " late " << l.points_late << " between windows "
        << l.points_between_windows << " expired " << l.points_expired << " invalid " << l.points_invalid
        << "; bundles missed " << l.bundles_missed << "\n";
  }
  out << "imu: samples " << imu.received << " accepted " << imu.accepted << " duplicate " << imu.duplicate
      << " out-of-order " << imu.out_of_order << " late " << imu.late << " early " << imu.early << " invalid "
      << imu.invalid << " expired " << imu.expired << "; gaps " << imu.gaps << " longest "
      << imu.longest_gap.seconds() << " s\n";
  return out.str();
}

Result<Synchronizer> Synchronizer::create(SyncOptions options) {
  const Status valid = options.validate();
  if (!valid.ok()) return valid.error().wrap("sync options");
  return Synchronizer(std::move(options));
}

Synchronizer::Synchronizer(SyncOptions options) : options_(std::move(options)) {
  lidars_.resize(options_.lidars.size());
  stats_.lidars.resize(options_.lidars.size());
}

size_t Synchronizer::buffered_points() const {
  size_t n = 0;
  for (const LidarStream& stream : lidars_) {
    for (const auto& [stamp, chunk] : stream.chunks) n += chunk.points.size() - chunk.next;
  }
  return n;
}

// Early: more than max_lead ahead of the newest stamp of every stream, unless the previous rejected message
// of the same stream was within max_lead of this one (the stream really jumped).
bool Synchronizer::is_early(std::optional<int64_t>& rejected_early_ns, int64_t t_ns) const {
  const int64_t lead = options_.max_lead.ns();
  if (!newest_ns_ || t_ns <= *newest_ns_ + lead) {
    rejected_early_ns.reset();
    return false;
  }
  if (rejected_early_ns && std::abs(t_ns - *rejected_early_ns) <= lead) {
    rejected_early_ns.reset();
    return false;
  }
  rejected_early_ns = t_ns;
  return true;
}

void Synchronizer::note_stamp(int64_t t_ns) { newest_ns_ = newest_ns_ ? std::max(*newest_ns_, t_ns) : t_ns; }

bool Synchronizer::is_duplicate(const LidarStream& stream, int64_t stamp_ns) const {
  if (stream.chunks.contains(stamp_ns)) return true;
  return std::find(stream.recent_stamps.begin(), stream.recent_stamps.end(), stamp_ns) != stream.recent_stamps.end();
}

Synchronizer::Chunk Synchronizer::make_chunk(size_t lidar_index, const PointCloud& cloud, int64_t stamp_ns) {
  LidarSyncStatistics& st = stats_.lidars[lidar_index];
  const Eigen::Matrix3d R_body_lidar = options_.lidars[lidar_index].T_body_lidar.R();
  const Eigen::Vector3d p_body_lidar = options_.lidars[lidar_index].T_body_lidar.p;
  const auto lidar_id = static_cast<uint8_t>(lidar_index);
  // Elevation raised by delta about the horizontal axis across each ray: r_xy' = r_xy cos - z sin,
  // z' = z cos + r_xy sin, the azimuth kept.
  const double delta = options_.lidars[lidar_index].elevation_correction_deg * M_PI / 180.0;
  const double cos_d = std::cos(delta), sin_d = std::sin(delta);
  Chunk chunk;
  chunk.points.reserve(cloud.size());
  bool any_late = false;
  for (const Point& p : cloud.points) {
    if (!finite(p)) {
      ++st.points_invalid;
      continue;
    }
    const int64_t t_ns = stamp_ns + p.dt_ns;
    if (emitted_end_ns_ && t_ns < *emitted_end_ns_) {
      ++st.points_late;
      any_late = true;
      continue;
    }
    Eigen::Vector3d p_lidar = p.xyz_d();
    if (delta != 0) {
      const double r_xy = p_lidar.head<2>().norm();
      if (r_xy > 0) {
        const double z = p_lidar.z();
        p_lidar.head<2>() *= (r_xy * cos_d - z * sin_d) / r_xy;
        p_lidar.z() = z * cos_d + r_xy * sin_d;
      }
    }
    const Eigen::Vector3d p_body = R_body_lidar * p_lidar + p_body_lidar;
    Point q = p;
    q.x = static_cast<float>(p_body.x());
    q.y = static_cast<float>(p_body.y());
    q.z = static_cast<float>(p_body.z());
    q.lidar_id = lidar_id;
    chunk.points.push_back(TimedPoint{t_ns, q});
  }
  if (any_late) ++st.scans_late;
  const auto by_time = [](const TimedPoint& a, const TimedPoint& b) { return a.t_ns < b.t_ns; };
  if (!std::is_sorted(chunk.points.begin(), chunk.points.end(), by_time)) {
    std::stable_sort(chunk.points.begin(), chunk.points.end(), by_time);
  }
  return chunk;
}

Status Synchronizer::add_lidar(size_t lidar_index, const PointCloud& cloud_lidar) {
  if (lidar_index >= lidars_.size()) {
    return make_error(ErrorCode::kInvalidArgument, "sync: lidar index " + std::to_string(lidar_index) +
                                                       " is not configured (" + std::to_string(lidars_.size()) +
                                                       " lidars)");
  }
  LidarSyncStatistics& st = stats_.lidars[lidar_index];
  LidarStream& stream = lidars_[lidar_index];
  ++st.scans_received;
  st.points_received += cloud_lidar.size();
  if (!sane_stamp(cloud_lidar.stamp.ns())) {
    ++st.scans_invalid;
    st.points_rejected += cloud_lidar.size();
    return ok_status();
  }
  const int64_t stamp_ns = (cloud_lidar.stamp + options_.lidars[lidar_index].time_offset).ns();
  if (is_duplicate(stream, stamp_ns)) {
    ++st.scans_duplicate;
    st.points_rejected += cloud_lidar.size();
    return ok_status();
  }
  if (is_early(stream.rejected_early_ns, stamp_ns)) {
    ++st.scans_early;
    st.points_rejected += cloud_lidar.size();
    return ok_status();
  }
  stream.recent_stamps.push_back(stamp_ns);
  if (stream.recent_stamps.size() > kRecentStamps) stream.recent_stamps.pop_front();

  const bool primary = lidar_index == static_cast<size_t>(options_.primary_lidar);
  const int64_t window_end_ns = stamp_ns + options_.window_period.ns();
  if (primary && emitted_end_ns_ && window_end_ns <= *emitted_end_ns_) {
    ++st.scans_late;
    st.points_late += cloud_lidar.size();
    return ok_status();
  }

  Chunk chunk = make_chunk(lidar_index, cloud_lidar, stamp_ns);
  ++st.scans_accepted;
  if (stream.newest_stamp_ns && stamp_ns < *stream.newest_stamp_ns) ++st.scans_out_of_order;
  stream.newest_stamp_ns = stream.newest_stamp_ns ? std::max(*stream.newest_stamp_ns, stamp_ns) : stamp_ns;
  int64_t covered_start_ns = stamp_ns;
  int64_t covered_end_ns = stamp_ns + options_.lidars[lidar_index].sweep_period.ns();
  if (!chunk.points.empty()) {
    covered_start_ns = std::min(covered_start_ns, chunk.points.front().t_ns);
    covered_end_ns = std::max(covered_end_ns, chunk.points.back().t_ns + 1);
    stream.silent = false;
    stream.chunks.emplace(stamp_ns, std::move(chunk));
  }
  add_coverage(stream, covered_start_ns, covered_end_ns);
  stream.newest_end_ns = stream.newest_end_ns ? std::max(*stream.newest_end_ns, covered_end_ns) : covered_end_ns;
  note_stamp(stamp_ns);
  if (primary) {
    pending_ends_ns_.insert(window_end_ns);
    primary_newest_end_ns_ =
        primary_newest_end_ns_ ? std::max(*primary_newest_end_ns_, window_end_ns) : window_end_ns;
  }
  expire_lidar(stream, st);
  return ok_status();
}

void Synchronizer::add_imu(const ImuSample& sample) {
  ImuSyncStatistics& st = stats_.imu;
  ++st.received;
  if (!finite(sample) || !sane_stamp(sample.stamp.ns())) {
    ++st.invalid;
    return;
  }
  const int64_t t_ns = sample.stamp.ns();
  const auto at = std::lower_bound(imu_.begin(), imu_.end(), sample.stamp,
                                   [](const ImuSample& s, Time t) { return s.stamp < t; });
  if (at != imu_.end() && at->stamp == sample.stamp) {
    ++st.duplicate;
    return;
  }
  if (is_early(imu_rejected_early_ns_, t_ns)) {
    ++st.early;
    return;
  }
  if (emitted_end_ns_ && t_ns < *emitted_end_ns_) {
    ++st.late;
    return;
  }
  insert_imu(sample);
  ++st.accepted;
  imu_newest_ns_ = imu_newest_ns_ ? std::max(*imu_newest_ns_, t_ns) : t_ns;
  imu_silent_ = false;
  note_stamp(t_ns);
  expire_imu();
}

void Synchronizer::insert_imu(const ImuSample& sample) {
  ImuSyncStatistics& st = stats_.imu;
  if (imu_.empty() || sample.stamp > imu_.back().stamp) {
    if (!imu_.empty()) {
      const Duration step = sample.stamp - imu_.back().stamp;
      if (step > options_.imu_max_gap) ++st.gaps;
      st.longest_gap = std::max(st.longest_gap, step);
    }
    imu_.push_back(sample);
    return;
  }
  ++st.out_of_order;
  const auto at = std::upper_bound(imu_.begin(), imu_.end(), sample.stamp,
                                   [](Time t, const ImuSample& s) { return t < s.stamp; });
  imu_.insert(at, sample);
}

void Synchronizer::expire_lidar(LidarStream& stream, LidarSyncStatistics& stats) {
  if (!stream.newest_stamp_ns) return;
  const int64_t cutoff_ns = *stream.newest_stamp_ns - options_.buffer_duration.ns();
  for (auto it = stream.chunks.begin(); it != stream.chunks.end();) {
    const Chunk& chunk = it->second;
    if (chunk.points.back().t_ns < cutoff_ns) {
      stats.points_expired += chunk.points.size() - chunk.next;
      it = stream.chunks.erase(it);
    } else {
      ++it;
    }
  }
}

void Synchronizer::expire_imu() {
  const Time cutoff = Time::from_ns(*imu_newest_ns_) - options_.buffer_duration;
  while (imu_.size() > 1 && imu_.front().stamp < cutoff) {
    imu_.pop_front();
    ++stats_.imu.expired;
  }
}

void Synchronizer::finish() { finished_ = true; }

// Inserts [start, end) and merges it with every interval within scan_gap_tolerance of it.
void Synchronizer::add_coverage(LidarStream& stream, int64_t start_ns, int64_t end_ns) const {
  const int64_t tol = options_.scan_gap_tolerance.ns();
  auto it = stream.coverage.upper_bound(start_ns - tol);
  if (it != stream.coverage.begin() && std::prev(it)->second + tol >= start_ns) --it;
  while (it != stream.coverage.end() && it->first <= end_ns + tol) {
    start_ns = std::min(start_ns, it->first);
    end_ns = std::max(end_ns, it->second);
    it = stream.coverage.erase(it);
  }
  stream.coverage.emplace(start_ns, end_ns);
}

bool Synchronizer::covers(const LidarStream& stream, int64_t start_ns, int64_t end_ns) const {
  const int64_t tol = options_.scan_gap_tolerance.ns();
  auto it = stream.coverage.upper_bound(start_ns + tol);
  if (it == stream.coverage.begin()) return false;
  return std::prev(it)->second + tol >= end_ns;
}

int64_t Synchronizer::window_start(int64_t t_end_ns) const {
  const int64_t start_ns = t_end_ns - options_.window_period.ns();
  return emitted_end_ns_ ? std::max(start_ns, *emitted_end_ns_) : start_ns;
}

bool Synchronizer::ready(int64_t t_end_ns) const {
  if (finished_) return true;
  if (primary_newest_end_ns_ && *primary_newest_end_ns_ - t_end_ns > options_.max_latency.ns()) return true;
  if (!imu_silent_ && (!imu_newest_ns_ || *imu_newest_ns_ < t_end_ns)) return false;
  const int64_t t_start_ns = window_start(t_end_ns);
  for (size_t j = 0; j < lidars_.size(); ++j) {
    if (j == static_cast<size_t>(options_.primary_lidar) || lidars_[j].silent) continue;
    if (!covers(lidars_[j], t_start_ns, t_end_ns)) return false;
  }
  return true;
}

std::optional<ScanBundle> Synchronizer::next_bundle() {
  if (pending_ends_ns_.empty()) return std::nullopt;
  const int64_t t_end_ns = *pending_ends_ns_.begin();
  if (!ready(t_end_ns)) return std::nullopt;
  return emit(t_end_ns);
}

ScanBundle Synchronizer::emit(int64_t t_end_ns) {
  const int64_t t_start_ns = window_start(t_end_ns);
  ScanBundle bundle;
  bundle.index = next_index_++;
  bundle.t_start = Time::from_ns(t_start_ns);
  bundle.t_end = Time::from_ns(t_end_ns);
  bundle.lidars.resize(lidars_.size());
  for (size_t j = 0; j < lidars_.size(); ++j) {
    if (j == static_cast<size_t>(options_.primary_lidar)) continue;
    LidarStream& stream = lidars_[j];
    bundle.lidars[j].complete = covers(stream, t_start_ns, t_end_ns);
    if (!bundle.lidars[j].complete) {
      ++stats_.lidars[j].bundles_missed;
      // Not even reaching the end: the lidar stopped (a hole from a lost message is not silence).
      if (!stream.newest_end_ns || *stream.newest_end_ns < t_end_ns) stream.silent = true;
    }
    // Coverage wholly before this bundle's end is no longer needed.
    const int64_t tol = options_.scan_gap_tolerance.ns();
    while (!stream.coverage.empty() && stream.coverage.begin()->second + tol < t_end_ns) {
      stream.coverage.erase(stream.coverage.begin());
    }
  }
  if (!imu_newest_ns_ || *imu_newest_ns_ < t_end_ns) imu_silent_ = true;
  collect_points(t_start_ns, t_end_ns, bundle);
  // The IMU from the previous bundle's end, where the estimator's last state is: after a pause of the primary
  // lidar (t_start later than that end) the samples of the pause carry the motion across it.
  collect_imu(emitted_end_ns_ ? std::min(t_start_ns, *emitted_end_ns_) : t_start_ns, t_end_ns, bundle);
  emitted_end_ns_ = t_end_ns;
  pending_ends_ns_.erase(pending_ends_ns_.begin());
  ++stats_.bundles_emitted;
  if (bundle.imu_gap) ++stats_.bundles_imu_gap;
  if (!bundle.imu_covers_window) ++stats_.bundles_imu_uncovered;
  if (std::any_of(bundle.lidars.begin(), bundle.lidars.end(), [](const LidarContribution& c) { return !c.complete; })) {
    ++stats_.bundles_incomplete;
  }
  return bundle;
}

// Moves every buffered point with t in [t_start, t_end) into the bundle (sorted by time); points before
// t_start lie between two windows and are dropped.
void Synchronizer::collect_points(int64_t t_start_ns, int64_t t_end_ns, ScanBundle& bundle) {
  struct Run {
    const TimedPoint* begin;
    const TimedPoint* end;
  };
  const auto before = [](const TimedPoint& p, int64_t t) { return p.t_ns < t; };
  std::vector<Run> runs;
  size_t total = 0;
  for (size_t j = 0; j < lidars_.size(); ++j) {
    LidarSyncStatistics& st = stats_.lidars[j];
    size_t n = 0;
    for (auto& [stamp, chunk] : lidars_[j].chunks) {
      const auto first = chunk.points.begin() + static_cast<std::ptrdiff_t>(chunk.next);
      const auto from = std::lower_bound(first, chunk.points.end(), t_start_ns, before);
      const auto to = std::lower_bound(from, chunk.points.end(), t_end_ns, before);
      st.points_between_windows += static_cast<uint64_t>(from - first);
      if (to != from) runs.push_back(Run{&*from, &*from + (to - from)});
      n += static_cast<size_t>(to - from);
      chunk.next = static_cast<size_t>(to - chunk.points.begin());
    }
    bundle.lidars[j].points = n;
    st.points_emitted += n;
    total += n;
  }
  PointCloud& cloud = bundle.points_body;
  cloud.stamp = bundle.t_start;
  cloud.frame_id = "body";
  cloud.points.reserve(total);
  std::vector<size_t> run_starts;
  for (const Run& run : runs) {
    run_starts.push_back(cloud.points.size());
    for (const TimedPoint* tp = run.begin; tp != run.end; ++tp) {
      cloud.points.push_back(tp->p_body);
      cloud.points.back().dt_ns = static_cast<int32_t>(tp->t_ns - t_start_ns);  // < window_period <= 2 s
    }
  }
  // Each run is sorted; merge them in order.
  const auto by_time = [](const Point& a, const Point& b) { return a.dt_ns < b.dt_ns; };
  for (size_t r = 1; r < run_starts.size(); ++r) {
    const auto mid = cloud.points.begin() + static_cast<std::ptrdiff_t>(run_starts[r]);
    const auto end = r + 1 < run_starts.size() ? cloud.points.begin() + static_cast<std::ptrdiff_t>(run_starts[r + 1])
                                               : cloud.points.end();
    std::inplace_merge(cloud.points.begin(), mid, end, by_time);
  }
  for (auto& stream : lidars_) {
    std::erase_if(stream.chunks, [](const auto& entry) { return entry.second.next == entry.second.points.size(); });
  }
}

// The samples from the last one at or before t_start to the first one at or after t_end; then drops the
// samples no later bundle needs (all before the last one at or before t_end).
void Synchronizer::collect_imu(int64_t t_start_ns, int64_t t_end_ns, ScanBundle& bundle) {
  const Time t_start = Time::from_ns(t_start_ns);
  const Time t_end = Time::from_ns(t_end_ns);
  if (imu_.empty()) {
    bundle.imu_covers_window = false;
    bundle.imu_longest_gap = t_end - t_start;
    bundle.imu_gap = bundle.imu_longest_gap > options_.imu_max_gap;
    return;
  }
  const auto after = [](Time t, const ImuSample& s) { return t < s.stamp; };
  const auto before = [](const ImuSample& s, Time t) { return s.stamp < t; };
  auto first = std::upper_bound(imu_.begin(), imu_.end(), t_start, after);  // first > t_start
  if (first != imu_.begin()) --first;                                        // last <= t_start
  auto last = std::lower_bound(imu_.begin(), imu_.end(), t_end, before);     // first >= t_end
  if (last == imu_.end()) --last;
  if (last < first) last = first;
  bundle.imu.assign(first, last + 1);

  const std::vector<ImuSample>& s = bundle.imu;
  bundle.imu_covers_window = s.front().stamp <= t_start && s.back().stamp >= t_end;
  Duration longest = std::max(s.front().stamp - t_start, t_end - s.back().stamp);
  for (size_t i = 1; i < s.size(); ++i) longest = std::max(longest, s[i].stamp - s[i - 1].stamp);
  bundle.imu_longest_gap = std::max(longest, Duration());
  bundle.imu_gap = bundle.imu_longest_gap > options_.imu_max_gap;

  auto keep = std::upper_bound(imu_.begin(), imu_.end(), t_end, after);  // first > t_end
  if (keep != imu_.begin()) --keep;                                       // last <= t_end
  imu_.erase(imu_.begin(), keep);
}

}  // namespace slict::odometry
