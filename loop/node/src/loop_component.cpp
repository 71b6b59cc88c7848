#include "slict/loop/loop_component.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <sstream>

#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/mapping/keyframe_store.hpp"

namespace slict::loop {

struct LoopComponent::Impl {
  LoopComponentOptions options;
  std::shared_ptr<dds::Participant> participant;
  dds::Reader<dds::KeyframeDds> keyframes;
  dds::Writer<dds::CorrectionDds> corrections;
  dds::Writer<dds::KeyframeAckDds> acks;
  std::optional<FleetCorrector> fleet;
  std::map<uint32_t, std::set<uint64_t>> seen;  // per robot: every id received (or replayed)
  // Per robot: the ids acknowledged (in the store; without one, in the pose graph), and those in the pose graph
  // whose store commit failed (stored, then acknowledged, when a copy arrives).
  std::map<uint32_t, std::set<uint64_t>> acknowledged, unstored;

  /// A robot's keyframes into the pose graph in the order they were made (ids count up from 0): `next` is the
  /// id due; one with a higher id waits in `early` (empty: it could not be decoded, and only takes its place)
  /// until the ones below it came, or until `next` has been due for options.gap_wait (`due_since`: when it
  /// became due with keyframes waiting). The clock runs for the id that holds the others up, not for each
  /// waiting keyframe: one that waited long while the server caught up on lower ids has not waited for it.
  struct Order {
    uint64_t next = 0;
    std::map<uint64_t, std::optional<Keyframe>> early;
    std::chrono::steady_clock::time_point due_since;
  };
  std::map<uint32_t, Order> order;
  std::optional<mapping::KeyframeStore> store;
  std::map<uint32_t, std::pair<Correction, Time>> last_corrections;  // per robot, of the replay (and its stamp)
  uint64_t id_base = 0;
  mutable std::mutex mutex;
  LoopComponentStats stats;

  void note(uint64_t LoopComponentStats::*field, const std::string& error) {
    std::lock_guard<std::mutex> lock(mutex);
    ++(stats.*field);
    if (!error.empty()) stats.last_error = error;
  }

  bool wanted(uint32_t robot) const {
    return options.robots.empty() || std::find(options.robots.begin(), options.robots.end(), robot) != options.robots.end();
  }

  void on_keyframe(const dds::KeyframeDds& m) {
    if (!wanted(m.robot_id)) {
      note(&LoopComponentStats::other_robots, "");
      return;
    }
    if (!seen[m.robot_id].insert(m.keyframe_id).second) {
      on_copy(m);
      return;
    }
    std::optional<Keyframe> keyframe;
    auto decoded = dds::from_dds(m);
    if (decoded.ok()) {
      keyframe = std::move(decoded->keyframe);
    } else {
      note(&LoopComponentStats::bad_keyframes, decoded.error().message);
    }
    Order& o = order[m.robot_id];
    if (m.keyframe_id < o.next) {  // its place was given up (gap_wait): in now, out of order
      note(&LoopComponentStats::late_keyframes, "keyframe " + std::to_string(m.keyframe_id) + " of robot " +
                                                     std::to_string(m.robot_id) + " arrived after its successors went in");
      take(keyframe);
      return;
    }
    if (m.keyframe_id > o.next && options.gap_wait > Duration()) {
      if (o.early.empty()) o.due_since = std::chrono::steady_clock::now();
      o.early.emplace(m.keyframe_id, std::move(keyframe));
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.waiting;
      return;
    }
    take(keyframe);
    o.next = m.keyframe_id + 1;
    release(o);
  }

  /// After `next` moved: the waiting keyframes that are due now (each one's predecessor went in), in id
  /// order; the id due after them starts its clock.
  void release(Order& o) {
    while (!o.early.empty() && o.early.begin()->first == o.next) {
      take(o.early.begin()->second);
      o.early.erase(o.early.begin());
      ++o.next;
      std::lock_guard<std::mutex> lock(mutex);
      --stats.waiting;
    }
    o.due_since = std::chrono::steady_clock::now();
  }

  /// Timer: a robot whose due id has been due for gap_wait while keyframes wait gives up the ids missing below
  /// the lowest waiting one. What the reader holds is taken first: a missing keyframe that arrived while the
  /// server was busy (catching up after an outage, behind re-sent copies) is no gap.
  void give_up_gaps() {
    keyframes.take([this](const dds::KeyframeDds& m) { on_keyframe(m); });
    const auto wait = std::chrono::nanoseconds(options.gap_wait.ns());
    for (auto& [robot, o] : order) {
      if (!o.early.empty() && std::chrono::steady_clock::now() - o.due_since >= wait) {
        const uint64_t first = o.early.begin()->first;
        {
          std::lock_guard<std::mutex> lock(mutex);
          stats.ids_given_up += first - o.next;
          stats.last_error = "robot " + std::to_string(robot) + ": keyframes " + std::to_string(o.next) + " to " +
                             std::to_string(first - 1) + " did not come within delivery.gap_wait (" +
                             std::to_string(options.gap_wait.seconds()) + " s); went on without them";
        }
        o.next = first;
        release(o);
      }
    }
  }

  /// A keyframe into the pose graph, then into the store, then acknowledged; then its corrections published.
  /// Nothing for one that could not be decoded (counted when it arrived).
  void take(const std::optional<Keyframe>& keyframe) {
    if (!keyframe) return;
    // Stored first: a registration may read its cloud back (options.cached_clouds).
    const bool stored = store && put(*keyframe);
    auto made = use(*keyframe);
    if (!made) return;
    if (!store || stored) acknowledge(keyframe->robot_id, keyframe->id);
    for (const Correction& c : *made) publish(c, keyframe->stamp);
  }

  /// Committed to the store; a failed commit is remembered (a copy stores it, then acknowledges it).
  bool put(const Keyframe& keyframe) {
    const Status s = store->put(keyframe, keyframe.T_world_body);
    if (!s.ok()) {
      unstored[keyframe.robot_id].insert(keyframe.id);
      note(&LoopComponentStats::store_errors, "loop store: " + s.error().message);
      return false;
    }
    unstored[keyframe.robot_id].erase(keyframe.id);
    return true;
  }
  void store_and_acknowledge(const Keyframe& keyframe) {
    if (put(keyframe)) acknowledge(keyframe.robot_id, keyframe.id);
  }

  /// A keyframe received before: acknowledged again once it is taken (stored first if its commit failed);
  /// one still waiting for lower ids, or one refused, only counted.
  void on_copy(const dds::KeyframeDds& m) {
    note(&LoopComponentStats::duplicate_keyframes, "");
    if (acknowledged[m.robot_id].count(m.keyframe_id) != 0) {
      acknowledge(m.robot_id, m.keyframe_id);
      return;
    }
    if (!store || unstored[m.robot_id].count(m.keyframe_id) == 0) return;
    auto decoded = dds::from_dds(m);
    if (decoded.ok()) store_and_acknowledge(decoded->keyframe);
  }

  void acknowledge(uint32_t robot, uint64_t id) {
    std::set<uint64_t>& done = acknowledged[robot];
    done.insert(id);
    const Status s = acks.write(dds::keyframe_ack(robot, id, done.size(), dds::Acknowledger::kLoopServer));
    std::lock_guard<std::mutex> lock(mutex);
    if (s.ok()) {
      ++stats.acks;
    } else {  // a lost acknowledgement costs a re-send, which is acknowledged again
      stats.last_error = "keyframe acknowledgement: " + s.error().message;
    }
  }

  /// The keyframe through the fleet's pose graph; the corrections it made, with this server's id base
  /// (nothing: refused, counted).
  std::optional<std::vector<Correction>> use(const Keyframe& keyframe) {
    auto update = fleet->add_keyframe(keyframe);
    if (!update.ok()) {
      note(&LoopComponentStats::bad_keyframes, update.error().message);
      return std::nullopt;
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.keyframes;
      if (update->result.searched) ++stats.searched;
      stats.search_s += update->result.search_seconds;
      if (update->relocalization) {
        ++stats.relocalization_attempts;
        if (update->relocalization->success) ++stats.relocalizations;
      }
      if (update->result.accepted) {
        ++stats.loops;
        for (const CandidateCheck& check : update->result.checks) {
          if (check.in_graph && check.candidate.other_robot) ++stats.inter_robot_loops;
        }
      }
    }
    std::vector<Correction> out;
    for (Correction c : update->corrections) {
      c.sequence += id_base;
      out.push_back(std::move(c));
    }
    return out;
  }

  void publish(const Correction& c, Time stamp) {
    const dds::CorrectionView view(c, stamp, "map");
    const Status s = corrections.write(view.msg);
    std::lock_guard<std::mutex> lock(mutex);
    if (s.ok()) {
      ++stats.corrections;
    } else {
      stats.last_error = s.error().message;
    }
  }

  /// The body-frame points of keyframes (fleet keys) from their clouds in the store, one read per robot.
  Result<std::vector<Points>> stored_points(std::span<const uint64_t> keys) const {
    std::map<uint32_t, std::vector<size_t>> by_robot;  // robot -> positions in keys
    for (size_t k = 0; k < keys.size(); ++k) by_robot[fleet_key_robot(keys[k])].push_back(k);
    std::vector<Points> out(keys.size());
    for (const auto& [robot, at] : by_robot) {
      std::vector<uint64_t> ids;
      for (const size_t k : at) ids.push_back(fleet_key_id(keys[k]));
      SLICT_ASSIGN_OR_RETURN(const auto clouds, store->clouds(robot, ids));
      for (size_t j = 0; j < at.size(); ++j) out[at[j]] = to_points(*clouds[j]);
    }
    return out;
  }

  /// Start on a store: the id base it keeps (a new one is stored), then every stored keyframe replayed.
  Status restore() {
    SLICT_ASSIGN_OR_RETURN(auto opened, mapping::KeyframeStore::open(options.store_path, options.store_sync));
    store.emplace(std::move(opened));
    if (options.cached_clouds > 0) {
      fleet->bound_points([this](std::span<const uint64_t> keys) { return stored_points(keys); }, options.cached_clouds);
    }
    SLICT_ASSIGN_OR_RETURN(const mapping::StoreContents contents, store->load());
    const auto base = contents.meta.find("correction_id_base");
    if (base != contents.meta.end() && options.correction_id_base == 0) {
      id_base = static_cast<uint64_t>(base->second);
    } else {
      SLICT_RETURN_IF_ERROR(store->set_meta("correction_id_base", static_cast<int64_t>(id_base)));
    }
    for (const mapping::StoredKeyframe& k : contents.keyframes) {
      if (!wanted(k.keyframe.robot_id)) continue;
      seen[k.keyframe.robot_id].insert(k.keyframe.id);
      acknowledged[k.keyframe.robot_id].insert(k.keyframe.id);
      Order& o = order[k.keyframe.robot_id];
      o.next = std::max(o.next, k.keyframe.id + 1);
      auto made = use(k.keyframe);
      if (made) {
        for (Correction& c : *made) last_corrections[c.robot_id] = {std::move(c), k.keyframe.stamp};
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.restored;
    }
    return ok_status();
  }
};

LoopComponent::LoopComponent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LoopComponent::~LoopComponent() = default;

Result<std::unique_ptr<LoopComponent>> LoopComponent::create(std::shared_ptr<dds::Participant> participant,
                                                             dds::Executor& executor, LoopComponentOptions options) {
  if (!participant) return make_error(ErrorCode::kInvalidArgument, "loop component: no participant");
  SLICT_RETURN_IF_ERROR(options.loop.validate());
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->participant = participant;
  SLICT_ASSIGN_OR_RETURN(auto fleet, FleetCorrector::create(impl->options.loop, impl->options.anchor_robot));
  impl->fleet.emplace(std::move(fleet));
  impl->id_base = impl->options.correction_id_base;
  if (impl->id_base == 0) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
    impl->id_base = static_cast<uint64_t>(ms) << 20;
  }
  if (!impl->options.store_path.empty()) {
    const Status restored = impl->restore();
    if (!restored.ok()) return restored.error().wrap("loop server: restoring from " + impl->options.store_path);
  }
  const std::string ns = impl->options.ns;
  SLICT_ASSIGN_OR_RETURN(impl->keyframes, dds::Reader<dds::KeyframeDds>::create(
                                              *participant, dds::ros_topic(ns + "/keyframes"), dds::QosProfile::kKeyframes));
  SLICT_ASSIGN_OR_RETURN(impl->corrections,
                         dds::Writer<dds::CorrectionDds>::create(*participant, dds::ros_topic(ns + "/corrected_poses"),
                                                                 dds::QosProfile::kCorrections));
  SLICT_ASSIGN_OR_RETURN(impl->acks, dds::Writer<dds::KeyframeAckDds>::create(
                                         *participant, dds::ros_topic(ns + "/keyframe_acks"), dds::QosProfile::kKeyframes));
  // The restored pose graph's correction again (same id: a receiver that has it ignores it), for receivers that
  // started after the previous server stopped.
  for (const auto& [robot, last] : impl->last_corrections) impl->publish(last.first, last.second);
  Impl* self = impl.get();
  SLICT_RETURN_IF_ERROR(executor.add_reader(impl->keyframes.handle(), [self] {
    self->keyframes.take([self](const dds::KeyframeDds& m) { self->on_keyframe(m); }, 1);
  }));
  if (impl->options.gap_wait > Duration()) {
    const int64_t period = std::clamp<int64_t>(impl->options.gap_wait.ns() / 4, 10000000, 1000000000);
    executor.add_timer(Duration::nanoseconds(period), [self] { self->give_up_gaps(); });
  }
  return std::unique_ptr<LoopComponent>(new LoopComponent(std::move(impl)));
}

void LoopComponent::finish() {
  Impl& m = *impl_;
  m.keyframes.take([&m](const dds::KeyframeDds& k) { m.on_keyframe(k); });
}

LoopComponentStats LoopComponent::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

std::map<uint32_t, std::vector<std::pair<uint64_t, Pose>>> LoopComponent::poses() const {
  std::map<uint32_t, std::vector<std::pair<uint64_t, Pose>>> out;
  const LoopCloser& closer = impl_->fleet->closer();
  for (uint32_t robot : closer.robots()) out[robot] = closer.poses(robot);
  return out;
}

const FleetCorrector& LoopComponent::fleet() const { return *impl_->fleet; }

namespace {

/// A robot's state in words, for the summary line.
std::string robot_state(const FleetRobotStatus& r) {
  std::ostringstream o;
  o << "robot " << r.robot;
  if (r.state == RobotState::kWaiting) {
    o << " waiting for relocalisation (" << r.held << " keyframes held, " << r.attempts << " attempts";
    if (!r.reason.empty()) o << ": " << r.reason;
    o << ")";
    return o.str();
  }
  o << " localised, " << r.keyframes << " keyframes";
  if (r.covariance.isZero()) {
    o << " (the anchor)";
  } else {
    const double sigma_t = std::sqrt(std::max(0.0, r.covariance.bottomRightCorner<3, 3>().trace()));
    const double sigma_r = std::sqrt(std::max(0.0, r.covariance.topLeftCorner<3, 3>().trace())) * 180.0 / 3.14159265358979323846;
    o << " (relocalised after " << r.attempts << " attempts, sigma " << sigma_t << " m, " << sigma_r << " deg)";
  }
  return o.str();
}

}  // namespace

std::string LoopComponent::summary() const {
  const LoopComponentStats s = stats();
  std::ostringstream o;
  const auto robots = impl_->fleet->robots();
  o << "loop server: " << s.keyframes << " keyframes from " << robots.size() << " robot(s), " << s.searched
    << " searched, " << s.loops << " loops (" << s.inter_robot_loops << " between robots), " << s.relocalizations
    << " relocalisations (" << s.relocalization_attempts << " attempts), " << s.corrections
    << " corrections published; " << s.bad_keyframes << " bad, " << s.duplicate_keyframes << " duplicate, "
    << s.other_robots << " of other robots; " << s.acks << " acknowledgements, " << s.waiting
    << " waiting for lower ids, " << s.late_keyframes << " late, " << s.ids_given_up << " ids given up; " << s.restored << " replayed from the store, " << s.store_errors
    << " store errors; search "
    << s.search_s << " s; keyframe points in memory: " << impl_->fleet->closer().points().in_memory()
    << " (loop closer), " << impl_->fleet->relocalizer().points().in_memory() << " (relocaliser), "
    << impl_->fleet->closer().points().reloaded() + impl_->fleet->relocalizer().points().reloaded()
    << " made again from the store";
  for (const FleetRobotStatus& r : robots) o << "; " << robot_state(r);
  if (!s.last_error.empty()) o << "; last problem: " << s.last_error;
  return o.str();
}

}  // namespace slict::loop
