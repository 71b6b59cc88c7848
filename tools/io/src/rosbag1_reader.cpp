// open_rosbag1: a MessageReader over a ROS 1 bag v2.0. The layout comes from the index (or a scan
// when the index is missing or broken); read() decompresses one chunk at a time, in chunk start-time
// order, and merges messages of chunks that overlap in time so delivery is in log-time order.
#include <algorithm>
#include <map>
#include <queue>
#include <set>
#include <tuple>
#include <unordered_map>

#include "rosbag1_reader_detail.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io {
namespace {

using ros1_detail::BagFile;
using ros1_detail::BagLayout;
using ros1_detail::ChunkRef;
using ros1_detail::FileRecord;

struct BagHeader {
  uint64_t index_pos = 0;
  uint32_t conn_count = 0;
  uint32_t chunk_count = 0;
  uint64_t end = 0;  // where the first record after the bag header starts
};

Status check_magic(const BagFile& file) {
  const std::string_view magic = ros1_detail::kBagMagic;
  std::string head(std::min<uint64_t>(file.size(), magic.size()), '\0');
  SLICT_RETURN_IF_ERROR(file.read_at(0, std::span(reinterpret_cast<uint8_t*>(head.data()), head.size()), "magic"));
  if (head == magic) return ok_status();
  if (head.starts_with("#ROSBAG V")) {
    return make_error(ErrorCode::kUnsupported, "ROS bag version '" + ros1_detail::printable(head.substr(9)) +
                                                   "' at offset 9 (slict reads v2.0)");
  }
  return make_error(ErrorCode::kCorrupt, "not a ROS 1 bag: the file does not start with '#ROSBAG V2.0'");
}

Result<BagHeader> read_bag_header(const BagFile& file) {
  const uint64_t pos = ros1_detail::kBagMagic.size();
  SLICT_ASSIGN_OR_RETURN(const FileRecord record, ros1_detail::read_record_at(file, pos, false));
  if (record.op != ros1_detail::kOpBagHeader) {
    return make_error(ErrorCode::kCorrupt, "record at offset " + std::to_string(pos) + " has op " +
                                               std::to_string(record.op) + ", expected the bag header (3)");
  }
  BagHeader header;
  const auto wrap = [&](const Error& e) { return e.wrap("bag header at offset " + std::to_string(pos)); };
  auto index_pos = record.header.u64("index_pos");
  auto conn_count = record.header.u32("conn_count");
  auto chunk_count = record.header.u32("chunk_count");
  if (!index_pos.ok()) return wrap(index_pos.error());
  if (!conn_count.ok()) return wrap(conn_count.error());
  if (!chunk_count.ok()) return wrap(chunk_count.error());
  header.index_pos = *index_pos;
  header.conn_count = *conn_count;
  header.chunk_count = *chunk_count;
  header.end = record.end();
  return header;
}

/// The index if it is usable, else a scan with a warning saying why.
Result<BagLayout> read_layout(const BagFile& file, const BagHeader& header) {
  std::string why;
  if (header.index_pos == 0) {
    why = "the bag header has no index (index_pos 0: the bag was not closed)";
  } else if (header.index_pos < header.end || header.index_pos >= file.size()) {
    why = "the bag header's index_pos " + std::to_string(header.index_pos) + " lies outside the file (" +
          std::to_string(file.size()) + " bytes)";
  } else {
    auto layout = ros1_detail::read_index(file, header.index_pos, header.conn_count, header.chunk_count);
    if (layout.ok() || layout.error().code == ErrorCode::kUnsupported) return layout;
    why = "its index is unreadable (" + layout.error().message + ")";
  }
  SLICT_ASSIGN_OR_RETURN(BagLayout layout, ros1_detail::scan_records(file, header.end));
  std::vector<std::string> warnings{"read by scanning every record, because " + why};
  for (std::string& w : layout.warnings) warnings.push_back(std::move(w));
  layout.warnings = std::move(warnings);
  return layout;
}

class Rosbag1Reader final : public MessageReader {
 public:
  Rosbag1Reader(BagFile file, BagLayout layout) : file_(std::move(file)), layout_(std::move(layout)) {
    build_topics();
  }

  const std::vector<TopicInfo>& topics() const override { return topics_; }
  Time start_time() const override { return start_; }
  Time end_time() const override { return end_; }
  std::string format_name() const override;
  Status read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) override;
  const std::vector<std::string>& warnings() const override { return layout_.warnings; }

 private:
  void build_topics();
  std::vector<bool> select_topics(const std::vector<std::string>& names) const;

  BagFile file_;
  BagLayout layout_;
  std::vector<TopicInfo> topics_;
  std::unordered_map<uint32_t, size_t> topic_of_conn_;
  Time start_;
  Time end_;
};

void Rosbag1Reader::build_topics() {
  std::map<std::string, size_t> by_name;
  for (const ros1_detail::Connection& c : layout_.connections) {
    auto [it, added] = by_name.emplace(c.topic, topics_.size());
    if (added) {
      topics_.push_back(TopicInfo{c.topic, c.type, c.definition, Encoding::kRos1, 0});
    } else if (topics_[it->second].type != c.type) {
      layout_.warnings.push_back("topic " + c.topic + " has connections of types " + topics_[it->second].type +
                                 " and " + c.type + "; all are reported as " + topics_[it->second].type);
    }
    topic_of_conn_.emplace(c.id, it->second);
  }
  bool any = false;
  for (const ChunkRef& chunk : layout_.chunks) {
    for (const auto& [conn, count] : chunk.conn_counts) topics_[topic_of_conn_.at(conn)].message_count += count;
    if (chunk.message_count() == 0) continue;
    start_ = any ? std::min(start_, chunk.start) : chunk.start;
    end_ = any ? std::max(end_, chunk.end) : chunk.end;
    any = true;
  }
}

std::string Rosbag1Reader::format_name() const {
  std::set<std::string> kinds;
  for (const ChunkRef& chunk : layout_.chunks) {
    kinds.insert(chunk.compression == Compression::kNone ? "uncompressed"
                                                         : ros1_detail::compression_name(chunk.compression));
  }
  if (kinds.empty()) return "ros1 bag (no messages)";
  std::string joined;
  for (const std::string& kind : kinds) joined += (joined.empty() ? "" : "+") + kind;
  return "ros1 bag (" + joined + " chunks)";
}

std::vector<bool> Rosbag1Reader::select_topics(const std::vector<std::string>& names) const {
  std::vector<bool> selected(topics_.size(), names.empty());
  for (size_t i = 0; i < topics_.size(); ++i) {
    if (std::find(names.begin(), names.end(), topics_[i].name) != names.end()) selected[i] = true;
  }
  return selected;
}

/// A message waiting for delivery; ordered by (time, chunk position in the file, offset in the chunk).
struct Pending {
  int64_t t_ns = 0;
  uint64_t chunk_pos = 0;
  size_t offset = 0;
  size_t slot = 0;
  size_t topic = 0;
  std::span<const uint8_t> data;
};

struct DeliversLater {
  bool operator()(const Pending& a, const Pending& b) const {
    return std::tie(a.t_ns, a.chunk_pos, a.offset) > std::tie(b.t_ns, b.chunk_pos, b.offset);
  }
};

/// Decompressed chunks held while their messages wait. A slot is free again when its last message is
/// delivered; its buffer keeps its memory for the next chunk, so steady reading allocates nothing.
class ChunkSlots {
 public:
  size_t acquire() {
    if (!free_.empty()) {
      const size_t slot = free_.back();
      free_.pop_back();
      pending_[slot] = 0;
      return slot;
    }
    buffers_.emplace_back();
    pending_.push_back(0);
    return buffers_.size() - 1;
  }
  std::vector<uint8_t>& buffer(size_t slot) { return buffers_[slot]; }
  void add_pending(size_t slot) { ++pending_[slot]; }
  void release_one(size_t slot) {
    if (pending_[slot] > 0) --pending_[slot];
    if (pending_[slot] == 0) free_.push_back(slot);
  }

 private:
  std::vector<std::vector<uint8_t>> buffers_;
  std::vector<size_t> pending_;
  std::vector<size_t> free_;
};

/// Delivers the messages of a time-sorted list of chunks in log-time order: a chunk is loaded once
/// the earliest waiting message is not earlier than its start time, so with chunks that do not
/// overlap in time only one or two are in memory at once.
class ChunkMerger {
 public:
  ChunkMerger(const BagFile& file, const std::vector<TopicInfo>& topics,
              const std::unordered_map<uint32_t, size_t>& topic_of_conn, std::vector<bool> selected)
      : file_(file), topics_(topics), topic_of_conn_(topic_of_conn), selected_(std::move(selected)) {}

  Status run(const std::vector<const ChunkRef*>& order, const std::function<Status(const Message&)>& fn) {
    size_t next = 0;
    while (true) {
      while (next < order.size() && (queue_.empty() || order[next]->start.ns() <= queue_.top().t_ns)) {
        SLICT_RETURN_IF_ERROR(load(*order[next]));
        ++next;
      }
      if (queue_.empty()) return ok_status();
      const Pending p = queue_.top();
      queue_.pop();
      SLICT_RETURN_IF_ERROR(fn(Message{&topics_[p.topic], Time::from_ns(p.t_ns), p.data}));
      slots_.release_one(p.slot);
    }
  }

 private:
  /// Decompresses a chunk and queues its selected messages, checking them against the chunk's counts.
  Status load(const ChunkRef& chunk) {
    const size_t slot = slots_.acquire();
    SLICT_RETURN_IF_ERROR(ros1_detail::load_chunk(file_, chunk, compressed_, slots_.buffer(slot)));
    std::unordered_map<uint32_t, int64_t> left;  // messages still to see per connection
    for (const auto& [conn, count] : chunk.conn_counts) left[conn] += count;
    ros1_detail::ChunkVisitor visitor;
    visitor.on_message = [&](uint32_t conn, Time t, size_t offset, std::span<const uint8_t> data) -> Status {
      const auto expected = left.find(conn);
      if (expected == left.end() || --expected->second < 0 || t < chunk.start || chunk.end < t) {
        return make_error(ErrorCode::kCorrupt, "message of connection " + std::to_string(conn) + " at time " +
                                                   t.to_string() + " is not one its chunk info lists");
      }
      const size_t topic = topic_of_conn_.at(conn);
      if (!selected_[topic]) return ok_status();
      slots_.add_pending(slot);
      queue_.push(Pending{t.ns(), chunk.record_pos, offset, slot, topic, data});
      return ok_status();
    };
    SLICT_RETURN_IF_ERROR(ros1_detail::visit_chunk(slots_.buffer(slot), chunk.record_pos, visitor));
    for (const auto& [conn, count] : left) {
      if (count == 0) continue;
      return make_error(ErrorCode::kCorrupt, "chunk at offset " + std::to_string(chunk.record_pos) + " holds " +
                                                 std::to_string(count) + " fewer messages of connection " +
                                                 std::to_string(conn) + " than its chunk info says");
    }
    slots_.add_pending(slot);  // balance: frees the slot now if nothing in it was selected
    slots_.release_one(slot);
    return ok_status();
  }

  const BagFile& file_;
  const std::vector<TopicInfo>& topics_;
  const std::unordered_map<uint32_t, size_t>& topic_of_conn_;
  std::vector<bool> selected_;
  std::priority_queue<Pending, std::vector<Pending>, DeliversLater> queue_;
  ChunkSlots slots_;
  std::vector<uint8_t> compressed_;
};

Status Rosbag1Reader::read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) {
  std::vector<bool> selected = select_topics(topics);
  std::vector<const ChunkRef*> order;
  for (const ChunkRef& chunk : layout_.chunks) {
    const bool wanted = std::any_of(chunk.conn_counts.begin(), chunk.conn_counts.end(), [&](const auto& cc) {
      return cc.second > 0 && selected[topic_of_conn_.at(cc.first)];
    });
    if (wanted) order.push_back(&chunk);
  }
  std::stable_sort(order.begin(), order.end(), [](const ChunkRef* a, const ChunkRef* b) {
    return std::tie(a->start, a->record_pos) < std::tie(b->start, b->record_pos);
  });
  return ChunkMerger(file_, topics_, topic_of_conn_, std::move(selected)).run(order, fn);
}

}  // namespace

Result<std::unique_ptr<MessageReader>> open_rosbag1(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(BagFile file, BagFile::open(path));
  const auto in_file = [&](const Error& e) { return e.wrap(path); };
  Status magic = check_magic(file);
  if (!magic.ok()) return in_file(magic.error());
  auto header = read_bag_header(file);
  if (!header.ok()) return in_file(header.error());
  auto layout = read_layout(file, *header);
  if (!layout.ok()) return in_file(layout.error());
  return std::unique_ptr<MessageReader>(std::make_unique<Rosbag1Reader>(std::move(file), std::move(layout).value()));
}

}  // namespace slict::io
