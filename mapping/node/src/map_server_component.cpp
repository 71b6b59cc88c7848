#include "slict/mapping/map_server_component.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/dds/service.hpp"
#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/mapping/map_file.hpp"

#include "map_services.hpp"

namespace slict::mapping {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr uint64_t kMaxKeyframeId = uint64_t{1} << 40;

using StatsServer = dds::ServiceServer<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>;
using ExportServer = dds::ServiceServer<dds::ExportMapRequestDds, dds::ExportMapResponseDds>;

}  // namespace

struct MapServerComponent::Impl {
  MapServerOptions options;
  std::shared_ptr<dds::Participant> participant;
  std::optional<SurfelMap> map;
  std::map<uint32_t, CorrectionTracker> trackers;
  std::map<uint32_t, std::map<uint64_t, Pose>> in_map;  // robot -> keyframe id -> pose it has in the map
  std::optional<KeyframeStore> store;
  std::map<uint32_t, uint64_t> stored_per_robot;
  /// Keyframes of robots not yet in the map frame (no correction yet), with their wire sizes, in arrival order.
  std::map<uint32_t, std::vector<std::pair<Keyframe, size_t>>> held;
  dds::Reader<dds::KeyframeDds> keyframes;
  dds::Writer<dds::KeyframeAckDds> acks;
  dds::Reader<dds::CorrectionDds> corrections;
  dds::Writer<dds::PointCloud2Dds> snapshot;
  std::unique_ptr<StatsServer> stats_server;
  std::unique_ptr<ExportServer> export_server;
  std::unique_ptr<detail::MapServices> services;
  uint64_t version = 0;          // changes made to the map: keyframes inserted, corrections that moved keyframes
  uint64_t dumped_version = UINT64_MAX;
  bool changed = false;
  Time newest_stamp;
  mutable std::mutex mutex;
  MapServerStats stats;

  void note(uint64_t MapServerStats::*field, const std::string& error = "") {
    std::lock_guard<std::mutex> lock(mutex);
    ++(stats.*field);
    if (!error.empty()) stats.last_error = error;
  }

  CorrectionTracker* tracker(uint32_t robot) {
    if (std::find(options.robots.begin(), options.robots.end(), robot) == options.robots.end()) return nullptr;
    return &trackers.try_emplace(robot, robot).first->second;
  }

  void on_keyframe(const dds::KeyframeDds& m) {
    CorrectionTracker* t = tracker(m.robot_id);
    if (t == nullptr) {
      note(&MapServerStats::unknown_robot, "keyframe " + std::to_string(m.keyframe_id) + " of unknown robot " +
                                               std::to_string(m.robot_id));
      return;
    }
    if (m.keyframe_id >= kMaxKeyframeId) {
      note(&MapServerStats::bad_keyframes, "keyframe id " + std::to_string(m.keyframe_id) + " >= 2^40");
      return;
    }
    if (in_map[m.robot_id].count(m.keyframe_id) != 0) {
      note(&MapServerStats::duplicate_keyframes, "");
      if (store) on_copy(m);
      return;
    }
    if (is_held(m.robot_id, m.keyframe_id)) {  // a copy of a keyframe still waiting: not acknowledged yet
      note(&MapServerStats::duplicate_keyframes, "");
      return;
    }
    auto decoded = dds::from_dds(m);
    if (!decoded.ok()) {
      note(&MapServerStats::bad_keyframes, decoded.error().message);
      return;
    }
    const size_t wire_bytes = decoded->wire_bytes;
    Keyframe kf = std::move(decoded->keyframe);
    const Status added = t->add_keyframe(kf.id, kf.frame, kf.T_world_body);
    if (!added.ok()) {
      note(&MapServerStats::bad_keyframes, added.error().message);
      return;
    }
    // A robot other than the anchor has no pose in the map frame until the loop server relocalised it (its
    // first correction): until then its keyframes wait here.
    if (kf.robot_id != options.anchor_robot && !t->has_correction()) {
      held[kf.robot_id].emplace_back(std::move(kf), wire_bytes);
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.held_keyframes;
      return;
    }
    place(*t, kf, wire_bytes);
  }

  bool is_held(uint32_t robot, uint64_t id) const {
    const auto it = held.find(robot);
    if (it == held.end()) return false;
    return std::any_of(it->second.begin(), it->second.end(), [id](const auto& h) { return h.first.id == id; });
  }

  /// A keyframe the tracker has, into the map at its world pose, then committed to the store and acknowledged.
  void place(const CorrectionTracker& t, const Keyframe& kf, size_t wire_bytes) {
    const Pose T_world_body = *t.world_pose(kf.id);
    if (!insert(kf, T_world_body)) return;
    note(&MapServerStats::keyframes);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.cloud_bytes += wire_bytes;
    }
    if (store) store_and_acknowledge(kf, T_world_body);
  }

  /// Into the map at its world pose; false (counted) when the map refuses it.
  bool insert(const Keyframe& kf, const Pose& T_world_body) {
    Keyframe placed = kf;
    placed.id = map_key(kf.robot_id, kf.id);
    placed.T_world_body = T_world_body;
    const Status inserted = map->insert_keyframe(placed);
    if (!inserted.ok()) {
      note(&MapServerStats::bad_keyframes, inserted.error().message);
      return false;
    }
    in_map[kf.robot_id][kf.id] = T_world_body;
    ++version;
    newest_stamp = std::max(newest_stamp, kf.stamp);
    changed = true;
    return true;
  }

  /// The store keeps the keyframe as the odometry made it and its world pose; only once it is committed is it
  /// acknowledged. A failed commit is not acknowledged: the odometry sends it again (on_copy then stores it).
  void store_and_acknowledge(const Keyframe& kf, const Pose& T_world_body) {
    const Status s = store->put(kf, T_world_body);
    if (!s.ok()) {
      note(&MapServerStats::store_errors, "keyframe store: " + s.error().message);
      return;
    }
    note(&MapServerStats::stored);
    ++stored_per_robot[kf.robot_id];
    acknowledge(kf.robot_id, kf.id);
  }

  /// A keyframe the map holds already: stored now if an earlier commit failed, and acknowledged (again).
  void on_copy(const dds::KeyframeDds& m) {
    if (!store->contains(m.robot_id, m.keyframe_id)) {
      auto decoded = dds::from_dds(m);
      if (!decoded.ok()) {
        note(&MapServerStats::bad_keyframes, decoded.error().message);
        return;
      }
      store_and_acknowledge(decoded->keyframe, in_map[m.robot_id][m.keyframe_id]);
      return;
    }
    acknowledge(m.robot_id, m.keyframe_id);
  }

  void acknowledge(uint32_t robot, uint64_t id) {
    const Status s = acks.write(dds::keyframe_ack(robot, id, stored_per_robot[robot], dds::Acknowledger::kMapServer));  // a lost acknowledgement costs a re-send, which is acknowledged again
    if (s.ok()) {
      note(&MapServerStats::acks);
    } else {
      std::lock_guard<std::mutex> lock(mutex);
      stats.last_error = "keyframe acknowledgement: " + s.error().message;
    }
  }

  /// After a robot's correction: its held keyframes join the map at their poses in the map frame.
  void release_held(const CorrectionTracker& t) {
    const auto it = held.find(t.robot_id());
    if (it == held.end()) return;
    auto waiting = std::move(it->second);
    held.erase(it);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.held_keyframes -= waiting.size();
    }
    for (const auto& [kf, bytes] : waiting) place(t, kf, bytes);
  }

  /// Start on an existing store: each robot's tracker gets its keyframes (as the odometry made them) and its
  /// last correction, the map every keyframe at its stored world pose (the pose the map had at the last commit).
  Status restore(const StoreContents& contents) {
    for (const StoredKeyframe& k : contents.keyframes) {
      CorrectionTracker* t = tracker(k.keyframe.robot_id);
      if (t == nullptr) {
        note(&MapServerStats::unknown_robot, "");
        continue;
      }
      SLICT_RETURN_IF_ERROR(t->add_keyframe(k.keyframe.id, k.keyframe.frame, k.keyframe.T_world_body));
    }
    for (const auto& [robot, c] : contents.corrections) {
      CorrectionTracker* t = tracker(robot);
      if (t == nullptr) continue;
      auto accepted = t->accept(c);
      if (!accepted.ok()) return accepted.error().wrap("correction of robot " + std::to_string(robot));
    }
    for (const StoredKeyframe& k : contents.keyframes) {
      if (tracker(k.keyframe.robot_id) == nullptr) continue;
      if (!insert(k.keyframe, k.T_world_body)) return make_error(ErrorCode::kCorrupt, stats.last_error);
      ++stored_per_robot[k.keyframe.robot_id];
      note(&MapServerStats::restored);
    }
    return ok_status();
  }

  bool moves(const Pose& a, const Pose& b) const {
    const double dt = (a.p - b.p).norm();
    const double dr = lie::log_quat(a.q.conjugate() * b.q).norm() * kRadToDeg;
    if (dt == 0 && dr == 0) return false;
    return dt >= options.min_translation || dr >= options.min_rotation_deg;
  }

  void on_correction(const dds::CorrectionDds& m) {
    auto c = dds::from_dds(m);
    if (!c.ok()) {
      note(&MapServerStats::corrections_bad, "correction: " + c.error().message);
      return;
    }
    CorrectionTracker* t = tracker(c->robot_id);
    if (t == nullptr) {
      note(&MapServerStats::unknown_robot, "correction for unknown robot " + std::to_string(c->robot_id));
      return;
    }
    // All or nothing: the tracker adopts the correction only if every keyframe moves.
    CorrectionTracker before = *t;
    auto accepted = t->accept(*c);
    if (!accepted.ok()) {
      note(&MapServerStats::corrections_bad, "correction " + std::to_string(c->sequence) + ": " +
                                                  accepted.error().message);
      return;
    }
    if (!*accepted) {
      note(&MapServerStats::corrections_stale);
      return;
    }
    auto& poses = in_map[c->robot_id];
    std::vector<std::pair<uint64_t, Pose>> moved;  // id, old pose
    for (auto& [id, pose] : poses) {
      const Pose target = *t->world_pose(id);
      if (!moves(pose, target)) continue;
      const Status s = map->move_keyframe(map_key(c->robot_id, id), target);
      if (!s.ok()) {
        for (auto it = moved.rbegin(); it != moved.rend(); ++it) {
          (void)map->move_keyframe(map_key(c->robot_id, it->first), it->second);
          poses[it->first] = it->second;
        }
        *t = std::move(before);
        note(&MapServerStats::corrections_bad, "correction " + std::to_string(c->sequence) + ": " + s.error().message);
        return;
      }
      moved.emplace_back(id, pose);
      pose = target;
    }
    changed = changed || !moved.empty();
    if (!moved.empty()) ++version;
    if (store) {
      std::vector<KeyframePose> now;
      for (const auto& [id, old_pose] : moved) now.push_back({id, poses[id]});
      const Status s = store->update(c->robot_id, now, &*c);
      if (!s.ok()) note(&MapServerStats::store_errors, "keyframe store: " + s.error().message);
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.corrections_applied;
      stats.keyframes_moved += moved.size();
    }
    release_held(*t);
  }

  void publish_snapshot() {
    if (!changed) return;
    changed = false;
    const auto min_points = static_cast<double>(std::max(1, map->options().association.min_points));
    std::vector<Surfel> surfels;
    map->for_each_node([&](const NodeView& node) {
      if (node.moments.n >= min_points) surfels.push_back(node.surfel());
    });
    const msgs::PointCloud2Msg cloud = detail::surfel_cloud(surfels, newest_stamp);
    const dds::PointCloud2View view(cloud);
    const Status s = snapshot.write(view.msg());
    if (s.ok()) {
      note(&MapServerStats::snapshots);
    } else {
      changed = true;
      std::lock_guard<std::mutex> lock(mutex);
      stats.last_error = "map snapshot: " + s.error().message;
    }
  }

  void answer_stats(const dds::GetMapStatsRequestDds& req, const std::function<void(dds::GetMapStatsResponseDds&)>& reply) {
    note(&MapServerStats::requests);
    dds::GetMapStatsResponseDds r{};
    std::string message;
    std::vector<uint64_t> nodes;
    const MapStats ms = map->stats();
    r.success = true;
    if (req.robot_id == 0xFFFFFFFFu) {
      r.keyframes = ms.keyframes;
    } else if (in_map.count(req.robot_id) != 0) {
      r.keyframes = in_map[req.robot_id].size();
    } else {
      r.success = false;
      message = "robot " + std::to_string(req.robot_id) + " has no keyframes here";
    }
    r.points = ms.points;
    r.robots = static_cast<uint32_t>(in_map.size());
    {
      std::lock_guard<std::mutex> lock(mutex);
      r.corrections_applied = stats.corrections_applied;
    }
    for (const LevelStats& l : ms.levels) {
      if (nodes.size() <= static_cast<size_t>(l.depth)) nodes.resize(static_cast<size_t>(l.depth) + 1, 0);
      nodes[static_cast<size_t>(l.depth)] = l.nodes;
    }
    r.memory_bytes = ms.node_bytes + ms.keyframe_bytes;
    r.map_version = version;
    r.message = const_cast<char*>(message.c_str());
    r.nodes_per_depth._length = r.nodes_per_depth._maximum = static_cast<uint32_t>(nodes.size());
    r.nodes_per_depth._buffer = nodes.data();
    r.nodes_per_depth._release = false;
    if (!r.success) note(&MapServerStats::bad_requests);
    reply(r);
  }

  /// The map as it is now; the keyframe count from the bookkeeping (map->stats() visits every node).
  detail::MapState state() const {
    uint64_t in_the_map = 0;
    for (const auto& [robot, poses] : in_map) in_the_map += poses.size();
    return {&*map, version, in_the_map};
  }

  /// After each query: counted; with the test hook, the map state it was answered from is saved once.
  void answered(const detail::MapState& s, bool good) {
    note(&MapServerStats::requests);
    if (!good) note(&MapServerStats::bad_requests);
    if (options.query_dump_dir.empty() || s.version == dumped_version) return;
    const std::string path = options.query_dump_dir + "/map_v" + std::to_string(s.version) + ".slictmap";
    // Written beside and renamed: a reader never sees a half-written file.
    Status saved = save_map(*map, path + ".part");
    std::error_code ec;
    if (saved.ok()) std::filesystem::rename(path + ".part", path, ec);
    if (ec) saved = make_error(ErrorCode::kIo, "cannot rename to '" + path + "': " + ec.message());
    if (saved.ok()) {
      dumped_version = s.version;
    } else {
      std::lock_guard<std::mutex> lock(mutex);
      stats.last_error = "query dump: " + saved.error().message;
    }
  }

  void answer_export(const dds::ExportMapRequestDds& req, const std::function<void(dds::ExportMapResponseDds&)>& reply) {
    note(&MapServerStats::requests);
    dds::ExportMapResponseDds r{};
    std::string message;
    std::vector<std::string> files;
    const std::string dir = req.directory ? req.directory : "";
    auto set = parse_map_export_set(req.formats ? req.formats : "");
    if (dir.empty()) {
      message = "export_map: no directory given";
    } else if (!set.ok()) {
      message = "export_map: " + set.error().message;
    } else {
      auto written = write_map_exports(*map, dir, *set);
      if (written.ok()) {
        files = std::move(*written);
        r.success = true;
      } else {
        message = "export_map: " + written.error().message;
      }
    }
    std::vector<char*> names;
    for (const std::string& f : files) names.push_back(const_cast<char*>(f.c_str()));
    r.message = const_cast<char*>(message.c_str());
    r.files._length = r.files._maximum = static_cast<uint32_t>(names.size());
    r.files._buffer = names.data();
    r.files._release = false;
    if (!r.success) note(&MapServerStats::bad_requests);
    reply(r);
  }
};

MapServerComponent::MapServerComponent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MapServerComponent::~MapServerComponent() = default;

Result<std::unique_ptr<MapServerComponent>> MapServerComponent::create(std::shared_ptr<dds::Participant> participant,
                                                                       dds::Executor& executor,
                                                                       MapServerOptions options) {
  if (!participant) return make_error(ErrorCode::kInvalidArgument, "map server: no participant");
  if (options.robots.empty()) return make_error(ErrorCode::kInvalidArgument, "map server: no robots configured");
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.options = std::move(options);
  m.participant = participant;
  SLICT_ASSIGN_OR_RETURN(auto map, SurfelMap::create(m.options.map));
  m.map.emplace(std::move(map));
  if (!m.options.store_path.empty()) {
    const auto start = std::chrono::steady_clock::now();
    SLICT_ASSIGN_OR_RETURN(auto store, KeyframeStore::open(m.options.store_path, m.options.store_sync));
    SLICT_ASSIGN_OR_RETURN(const StoreContents contents, store.load());
    const Status restored = m.restore(contents);
    if (!restored.ok()) return restored.error().wrap("map server: rebuilding the map from " + m.options.store_path);
    m.store.emplace(std::move(store));
    m.stats.restore_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const dds::Participant& p = *participant;
  const std::string ns = m.options.ns;
  SLICT_ASSIGN_OR_RETURN(m.keyframes, dds::Reader<dds::KeyframeDds>::create(p, dds::ros_topic(ns + "/keyframes"),
                                                                            dds::QosProfile::kKeyframes));
  SLICT_ASSIGN_OR_RETURN(m.corrections, dds::Reader<dds::CorrectionDds>::create(p, dds::ros_topic(ns + "/corrected_poses"),
                                                                                dds::QosProfile::kCorrections));
  SLICT_ASSIGN_OR_RETURN(m.acks, dds::Writer<dds::KeyframeAckDds>::create(p, dds::ros_topic(ns + "/keyframe_acks"),
                                                                           dds::QosProfile::kKeyframes));
  SLICT_ASSIGN_OR_RETURN(m.snapshot, dds::Writer<dds::PointCloud2Dds>::create(p, dds::ros_topic(ns + "/map"),
                                                                              dds::QosProfile::kMapSnapshot));
  Impl* self = impl.get();
  SLICT_RETURN_IF_ERROR(executor.add_reader(m.keyframes.handle(), [self] {
    self->keyframes.take([self](const dds::KeyframeDds& k) { self->on_keyframe(k); }, 1);
  }));
  SLICT_RETURN_IF_ERROR(executor.add_reader(m.corrections.handle(), [self] {
    self->corrections.take([self](const dds::CorrectionDds& c) { self->on_correction(c); }, 1);
  }));
  SLICT_ASSIGN_OR_RETURN(m.stats_server,
                         StatsServer::create(p, executor, ns + "/get_map_stats",
                                             [self](const auto& req, const auto& reply) { self->answer_stats(req, reply); }));
  SLICT_ASSIGN_OR_RETURN(m.export_server,
                         ExportServer::create(p, executor, ns + "/export_map",
                                              [self](const auto& req, const auto& reply) { self->answer_export(req, reply); }));
  SLICT_ASSIGN_OR_RETURN(m.services, detail::MapServices::create(
                                         p, executor, ns, [self] { return self->state(); },
                                         [self](const detail::MapState& st, bool good) { self->answered(st, good); }));
  if (m.options.snapshot_period.ns() > 0) {
    executor.add_timer(m.options.snapshot_period, [self] { self->publish_snapshot(); });
  }
  return std::unique_ptr<MapServerComponent>(new MapServerComponent(std::move(impl)));
}

void MapServerComponent::finish() {
  Impl& m = *impl_;
  // Keyframes first: a correction naming one of them then finds it.
  m.keyframes.take([&m](const dds::KeyframeDds& k) { m.on_keyframe(k); });
  m.corrections.take([&m](const dds::CorrectionDds& c) { m.on_correction(c); });
}

MapServerStats MapServerComponent::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

const SurfelMap& MapServerComponent::map() const { return *impl_->map; }

std::vector<Keyframe> MapServerComponent::keyframes(uint32_t robot) const {
  std::vector<Keyframe> out;
  auto it = impl_->in_map.find(robot);
  if (it == impl_->in_map.end()) return out;
  for (const auto& [id, pose] : it->second) {
    const Keyframe* kf = impl_->map->find_keyframe(map_key(robot, id));
    if (kf == nullptr) continue;
    Keyframe k = *kf;
    k.id = id;
    k.T_world_body = pose;
    out.push_back(std::move(k));
  }
  return out;
}

std::string MapServerComponent::summary() const {
  const MapServerStats s = stats();
  std::ostringstream o;
  o << "map server: " << s.keyframes << " keyframes from " << impl_->in_map.size() << " robot(s), "
    << s.corrections_applied << " corrections applied (" << s.keyframes_moved << " keyframe moves, "
    << s.corrections_stale << " stale, " << s.corrections_bad << " bad), " << s.stored << " stored (" << s.restored
    << " rebuilt from the store in " << s.restore_s << " s, " << s.acks << " acknowledgements, " << s.store_errors
    << " store errors), " << s.snapshots
    << " snapshots, " << s.requests << " requests (" << s.bad_requests << " bad); " << s.bad_keyframes << " bad keyframes, " << s.duplicate_keyframes
    << " duplicates, " << s.unknown_robot << " of unknown robots; keyframe clouds " << s.cloud_bytes << " B as received";
  for (const auto& [robot, t] : impl_->trackers) {
    o << "; robot " << robot;
    if (robot == impl_->options.anchor_robot) {
      o << " the anchor (its frame is the map frame)";
    } else if (t.has_correction()) {
      o << " in the map frame";
    } else {
      const auto h = impl_->held.find(robot);
      o << " waiting for relocalisation (" << (h == impl_->held.end() ? 0 : h->second.size()) << " keyframes held)";
    }
  }
  if (!s.last_error.empty()) o << "; last problem: " << s.last_error;
  return o.str();
}

}  // namespace slict::mapping
