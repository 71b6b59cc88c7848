#include "slict/mapping/map_server_component.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <sstream>
#include <unordered_map>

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
  /// Map keys of the stored keyframes whose cloud is in memory, most recently used first (with a store and
  /// options.cached_clouds > 0; a keyframe whose commit failed keeps its cloud and is not listed).
  std::list<uint64_t> cached;
  std::unordered_map<uint64_t, std::list<uint64_t>::iterator> cached_at;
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
    trim_clouds(1);  // room for its cloud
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
    count_clouds();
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
    keep_cloud(map_key(kf.robot_id, kf.id));
    trim_clouds(0);
    acknowledge(kf.robot_id, kf.id);
  }

  // ---- keyframe clouds in memory (options.cached_clouds) ----

  bool bounded() const { return store.has_value() && options.cached_clouds > 0; }

  void count_clouds() {
    std::lock_guard<std::mutex> lock(mutex);
    stats.clouds_in_memory = map->clouds_in_memory();
    stats.clouds_in_memory_peak = std::max(stats.clouds_in_memory_peak, stats.clouds_in_memory);
  }

  /// A stored keyframe whose cloud is in memory, as the most recently used.
  void keep_cloud(uint64_t key) {
    if (!bounded()) return;
    if (const auto it = cached_at.find(key); it != cached_at.end()) cached.erase(it->second);
    cached.push_front(key);
    cached_at[key] = cached.begin();
  }

  /// Releases the least recently used clouds until `room` more fit within options.cached_clouds.
  void trim_clouds(size_t room) {
    if (bounded()) {
      while (!cached.empty() && cached.size() + room > options.cached_clouds) {
        (void)map->release_cloud(cached.back());  // in the map: the cache lists only keyframes of the map
        cached_at.erase(cached.back());
        cached.pop_back();
      }
    }
    count_clouds();
  }

  /// Reads the released clouds among keyframes `ids` of `robot` back from the store (one batch); with `bound`,
  /// first releasing others so that the cache keeps its bound when ids.size() <= options.cached_clouds.
  Status load_clouds(uint32_t robot, std::span<const uint64_t> ids, bool bound = true) {
    if (!store) return ok_status();
    std::vector<uint64_t> missing;
    for (const uint64_t id : ids) {
      const Keyframe* kf = map->find_keyframe(map_key(robot, id));
      if (kf == nullptr) return make_error(ErrorCode::kNotFound, "keyframe " + std::to_string(id) + " is not in the map");
      if (kf->cloud_body) {
        if (cached_at.count(map_key(robot, id)) != 0) keep_cloud(map_key(robot, id));
      } else {
        missing.push_back(id);
      }
    }
    if (missing.empty()) return ok_status();
    if (bound) trim_clouds(missing.size());
    SLICT_ASSIGN_OR_RETURN(auto clouds, store->clouds(robot, missing));
    for (size_t k = 0; k < missing.size(); ++k) {
      SLICT_RETURN_IF_ERROR(map->attach_cloud(map_key(robot, missing[k]), std::move(clouds[k])));
      keep_cloud(map_key(robot, missing[k]));
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.clouds_read += missing.size();
      ++stats.cloud_reads;
    }
    count_clouds();
    return ok_status();
  }

  /// fn(id) for each of `ids` of `robot` in order, with its cloud in memory: released clouds are read back in
  /// batches of at most options.cached_clouds, so what is in memory stays within the bound.
  Status with_clouds(uint32_t robot, const std::vector<uint64_t>& ids, const std::function<Status(uint64_t)>& fn) {
    const size_t batch = bounded() ? options.cached_clouds : std::max<size_t>(ids.size(), 1);
    for (size_t b = 0; b < ids.size(); b += batch) {
      const std::span<const uint64_t> part(ids.data() + b, std::min(batch, ids.size() - b));
      SLICT_RETURN_IF_ERROR(load_clouds(robot, part));
      for (const uint64_t id : part) SLICT_RETURN_IF_ERROR(fn(id));
    }
    return ok_status();
  }

  /// Every released cloud back in memory (exports and the query dump write the points), then the bound again.
  Status with_all_clouds(const std::function<Status()>& fn) {
    Status s = ok_status();
    for (const auto& [robot, poses] : in_map) {
      std::vector<uint64_t> ids;
      for (const auto& [id, pose] : poses) ids.push_back(id);
      if (!(s = load_clouds(robot, ids, false)).ok()) break;
    }
    if (s.ok()) s = fn();
    trim_clouds(0);
    return s;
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
      trim_clouds(1);
      if (!insert(k.keyframe, k.T_world_body)) return make_error(ErrorCode::kCorrupt, stats.last_error);
      keep_cloud(map_key(k.keyframe.robot_id, k.keyframe.id));
      trim_clouds(0);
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

  /// Every correction waiting in the reader. Each carries its robot's whole state (interfaces/correction.hpp),
  /// so of several for one robot only the newest is applied and the others are counted superseded: a map server
  /// that fell behind (busy, or starved of CPU) otherwise moved the same keyframes once per correction, which
  /// kept it behind.
  void on_corrections() {
    std::vector<Correction> got;
    corrections.take([&](const dds::CorrectionDds& m) {
      auto c = dds::from_dds(m);
      if (!c.ok()) {
        note(&MapServerStats::corrections_bad, "correction: " + c.error().message);
        return;
      }
      got.push_back(std::move(*c));
    });
    const std::vector<size_t> newest = newest_per_robot(got);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.corrections_superseded += got.size() - newest.size();
    }
    for (size_t i : newest) on_correction(got[i]);
  }

  void on_correction(const Correction& c) {
    CorrectionTracker* t = tracker(c.robot_id);
    if (t == nullptr) {
      note(&MapServerStats::unknown_robot, "correction for unknown robot " + std::to_string(c.robot_id));
      return;
    }
    // All or nothing: the tracker adopts the correction only if every keyframe moves.
    CorrectionTracker before = *t;
    auto accepted = t->accept(c);
    if (!accepted.ok()) {
      note(&MapServerStats::corrections_bad, "correction " + std::to_string(c.sequence) + ": " +
                                                  accepted.error().message);
      return;
    }
    if (!*accepted) {
      note(&MapServerStats::corrections_stale);
      return;
    }
    auto& poses = in_map[c.robot_id];
    std::vector<uint64_t> to_move;
    for (const auto& [id, pose] : poses) {
      if (moves(pose, *t->world_pose(id))) to_move.push_back(id);
    }
    std::vector<std::pair<uint64_t, Pose>> moved;  // id, old pose
    const Status applied = with_clouds(c.robot_id, to_move, [&](uint64_t id) -> Status {
      const Pose target = *t->world_pose(id);
      SLICT_RETURN_IF_ERROR(map->move_keyframe(map_key(c.robot_id, id), target));
      moved.emplace_back(id, poses[id]);
      poses[id] = target;
      return ok_status();
    });
    if (!applied.ok()) {
      std::vector<uint64_t> back;
      for (auto it = moved.rbegin(); it != moved.rend(); ++it) back.push_back(it->first);
      size_t k = moved.size();
      const Status undone = with_clouds(c.robot_id, back, [&](uint64_t id) {
        --k;
        (void)map->move_keyframe(map_key(c.robot_id, id), moved[k].second);
        poses[id] = moved[k].second;
        return ok_status();
      });
      *t = std::move(before);
      note(&MapServerStats::corrections_bad, "correction " + std::to_string(c.sequence) + ": " + applied.error().message +
                                                 (undone.ok() ? "" : "; undoing it: " + undone.error().message));
      return;
    }
    changed = changed || !moved.empty();
    if (!moved.empty()) ++version;
    if (store) {
      std::vector<KeyframePose> now;
      for (const auto& [id, old_pose] : moved) now.push_back({id, poses[id]});
      const Status s = store->update(c.robot_id, now, &c);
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
    Status saved = with_all_clouds([&] { return save_map(*map, path + ".part"); });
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
      const Status written = with_all_clouds([&]() -> Status {
        SLICT_ASSIGN_OR_RETURN(files, write_map_exports(*map, dir, *set));
        return ok_status();
      });
      if (written.ok()) {
        r.success = true;
      } else {
        files.clear();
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
    m.store.emplace(std::move(store));  // first: the rebuild keeps only options.cached_clouds clouds in memory
    const Status restored = m.restore(contents);
    if (!restored.ok()) return restored.error().wrap("map server: rebuilding the map from " + m.options.store_path);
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
  SLICT_RETURN_IF_ERROR(executor.add_reader(m.corrections.handle(), [self] { self->on_corrections(); }));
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
  m.on_corrections();
}

MapServerStats MapServerComponent::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

const SurfelMap& MapServerComponent::map() const { return *impl_->map; }

std::vector<Keyframe> MapServerComponent::keyframes(uint32_t robot, bool with_clouds) const {
  std::vector<Keyframe> out;
  auto it = impl_->in_map.find(robot);
  if (it == impl_->in_map.end()) return out;
  std::vector<uint64_t> released;
  for (const auto& [id, pose] : it->second) {
    const Keyframe* kf = impl_->map->find_keyframe(map_key(robot, id));
    if (kf == nullptr) continue;
    Keyframe k = *kf;
    k.id = id;
    k.T_world_body = pose;
    if (!k.cloud_body) released.push_back(out.size());
    out.push_back(std::move(k));
  }
  if (with_clouds && !released.empty() && impl_->store) {
    std::vector<uint64_t> ids;
    for (const size_t i : released) ids.push_back(out[i].id);
    auto clouds = impl_->store->clouds(robot, ids);
    if (clouds.ok()) {
      for (size_t k = 0; k < released.size(); ++k) out[released[k]].cloud_body = std::move((*clouds)[k]);
    }
  }
  return out;
}

std::string MapServerComponent::summary() const {
  const MapServerStats s = stats();
  std::ostringstream o;
  o << "map server: " << s.keyframes << " keyframes from " << impl_->in_map.size() << " robot(s), "
    << s.corrections_applied << " corrections applied (" << s.keyframes_moved << " keyframe moves, "
    << s.corrections_stale << " stale, " << s.corrections_superseded << " superseded, " << s.corrections_bad << " bad), " << s.stored << " stored (" << s.restored
    << " rebuilt from the store in " << s.restore_s << " s, " << s.acks << " acknowledgements, " << s.store_errors
    << " store errors), " << s.snapshots
    << " snapshots, " << s.requests << " requests (" << s.bad_requests << " bad); " << s.bad_keyframes << " bad keyframes, " << s.duplicate_keyframes
    << " duplicates, " << s.unknown_robot << " of unknown robots; keyframe clouds " << s.cloud_bytes
    << " B as received, " << s.clouds_in_memory << " in memory (at most " << s.clouds_in_memory_peak << ", "
    << s.clouds_read << " read back from the store in " << s.cloud_reads << " batches)";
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
