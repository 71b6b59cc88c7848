#include "slict/loop/keyframe_database.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

// GCC 12 reports false -Wmaybe-uninitialized / -Wnull-dereference inside nanoflann's dynamic index
// (its sub-index vectors are copied from a default-constructed prototype whose bounding box is
// filled at build time); they are disabled for this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <nanoflann.hpp>

namespace slict::loop {

struct KeyframeDatabase::Tree {
  struct Adaptor {
    const std::vector<Eigen::Vector3d>* points;
    size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<Eigen::Index>(dim)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  using Index = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3,
                                                           size_t>;

  explicit Tree(const std::vector<Eigen::Vector3d>* points)
      : adaptor{points}, index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(8)) {}

  Adaptor adaptor;
  Index index;  // built over every point present at construction; grown by addPoints
};

KeyframeDatabase::KeyframeDatabase() : tree_(std::make_unique<Tree>(&positions_)) {}
// The tree points at positions_ (the member, not its buffer), so a moved database builds its own tree and
// the moved-from one is left empty and valid.
KeyframeDatabase::KeyframeDatabase(KeyframeDatabase&& o) noexcept
    : entries_(std::move(o.entries_)),
      positions_(std::move(o.positions_)),
      index_of_id_(std::move(o.index_of_id_)),
      last_of_robot_(std::move(o.last_of_robot_)) {
  rebuild_tree();
  o.clear();
}
KeyframeDatabase& KeyframeDatabase::operator=(KeyframeDatabase&& o) noexcept {
  if (this == &o) return *this;
  entries_ = std::move(o.entries_);
  positions_ = std::move(o.positions_);
  index_of_id_ = std::move(o.index_of_id_);
  last_of_robot_ = std::move(o.last_of_robot_);
  rebuild_tree();
  o.clear();
  return *this;
}

void KeyframeDatabase::clear() {
  entries_.clear();
  positions_.clear();
  index_of_id_.clear();
  last_of_robot_.clear();
  rebuild_tree();
}
KeyframeDatabase::~KeyframeDatabase() = default;

void KeyframeDatabase::rebuild_tree() { tree_ = std::make_unique<Tree>(&positions_); }

Status KeyframeDatabase::add(uint64_t id, Time stamp, const Pose& T_world_body, uint32_t robot) {
  if (index_of_id_.count(id) != 0) {
    return make_error(ErrorCode::kInvalidArgument, "keyframe database: id " + std::to_string(id) + " is already present");
  }
  if (!T_world_body.p.allFinite() || !T_world_body.q.coeffs().allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, "keyframe database: keyframe " + std::to_string(id) +
                                                       " has a non-finite pose");
  }
  KeyframeEntry e{id, stamp, T_world_body, 0.0, robot};
  const auto last = last_of_robot_.find(robot);
  if (last != last_of_robot_.end()) {
    const KeyframeEntry& previous = entries_[last->second];
    e.path_length = previous.path_length + (T_world_body.p - previous.T_world_body.p).norm();
  }
  last_of_robot_[robot] = entries_.size();
  index_of_id_.emplace(id, entries_.size());
  entries_.push_back(e);
  positions_.push_back(T_world_body.p);
  tree_->index.addPoints(positions_.size() - 1, positions_.size() - 1);
  return ok_status();
}

std::optional<size_t> KeyframeDatabase::index_of(uint64_t id) const {
  const auto it = index_of_id_.find(id);
  if (it == index_of_id_.end()) return std::nullopt;
  return it->second;
}

std::vector<size_t> KeyframeDatabase::k_nearest(const Eigen::Vector3d& p_world, size_t k) const {
  k = std::min(k, positions_.size());
  if (k == 0) return {};
  std::vector<size_t> idx(k);
  std::vector<double> d2(k);
  nanoflann::KNNResultSet<double, size_t> result(k);
  result.init(idx.data(), d2.data());
  tree_->index.findNeighbors(result, p_world.data(), nanoflann::SearchParams());
  idx.resize(result.size());
  // Ties in distance are ordered by index so that the answer does not depend on the tree's layout.
  std::vector<std::pair<double, size_t>> order;
  order.reserve(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) order.emplace_back((positions_[idx[i]] - p_world).squaredNorm(), idx[i]);
  std::sort(order.begin(), order.end());
  for (size_t i = 0; i < order.size(); ++i) idx[i] = order[i].second;
  return idx;
}

std::vector<LoopCandidate> KeyframeDatabase::candidates(size_t query_index, const CandidateOptions& options) const {
  std::vector<LoopCandidate> out;
  if (query_index >= entries_.size()) return out;
  const KeyframeEntry& q = entries_[query_index];
  // One more than K: the query keyframe is its own nearest neighbour.
  const auto nearest = k_nearest(q.T_world_body.p, static_cast<size_t>(options.k_nearest) + 1);
  for (size_t i : nearest) {
    if (i == query_index) continue;
    const KeyframeEntry& c = entries_[i];
    LoopCandidate cand;
    cand.index = i;
    cand.id = c.id;
    cand.distance = (c.T_world_body.p - q.T_world_body.p).norm();
    cand.time_separation = Duration::nanoseconds(std::llabs((q.stamp - c.stamp).ns()));
    cand.other_robot = c.robot != q.robot;
    cand.path_separation = cand.other_robot ? q.path_length + c.path_length : std::abs(q.path_length - c.path_length);
    if (cand.distance > options.max_distance) continue;
    if (cand.other_robot) {
      out.push_back(cand);
      continue;
    }
    if (cand.time_separation < options.min_time_separation) continue;
    if (cand.path_separation < options.min_path_separation) continue;
    out.push_back(cand);
  }
  return out;
}

Status KeyframeDatabase::update_poses(const std::vector<std::pair<uint64_t, Pose>>& poses) {
  for (const auto& [id, pose] : poses) {
    if (index_of_id_.count(id) == 0) {
      return make_error(ErrorCode::kNotFound, "keyframe database: no keyframe with id " + std::to_string(id));
    }
  }
  for (const auto& [id, pose] : poses) {
    const size_t i = index_of_id_.at(id);
    entries_[i].T_world_body = pose;
    positions_[i] = pose.p;
  }
  rebuild_tree();
  return ok_status();
}

}  // namespace slict::loop

#pragma GCC diagnostic pop
