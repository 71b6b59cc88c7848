// ROS 2 sqlite3 bags (.db3): tables topics(id, name, type, serialization_format, ...) and
// messages(id, topic_id, timestamp, data); columns are selected by name, since newer distributions add
// columns and a message_definitions table. The file is opened read-only.
#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <unordered_map>

#include "ros2_bag_folder.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io {
namespace {

/// One prepared statement, finalized when it goes out of scope.
class Statement {
 public:
  Statement() = default;
  Statement(Statement&& o) noexcept : stmt_(std::exchange(o.stmt_, nullptr)) {}
  Statement& operator=(Statement&& o) noexcept {
    std::swap(stmt_, o.stmt_);
    return *this;
  }
  ~Statement() { sqlite3_finalize(stmt_); }

  static Result<Statement> prepare(sqlite3* db, const std::string& sql) {
    Statement s;
    if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &s.stmt_, nullptr) != SQLITE_OK) {
      return make_error(ErrorCode::kCorrupt, std::string("sqlite: ") + sqlite3_errmsg(db) + " (in: " + sql + ")");
    }
    return s;
  }
  /// Advances; true while there is a row.
  Result<bool> step(sqlite3* db) {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return make_error(rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB ? ErrorCode::kCorrupt : ErrorCode::kIo,
                      std::string("sqlite: ") + sqlite3_errmsg(db));
  }
  sqlite3_stmt* get() const { return stmt_; }
  std::string text(int column) const {
    const unsigned char* t = sqlite3_column_text(stmt_, column);
    return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

Result<std::set<std::string>> columns_of(sqlite3* db, const std::string& table) {
  SLICT_ASSIGN_OR_RETURN(Statement s, Statement::prepare(db, "PRAGMA table_info(" + table + ")"));
  std::set<std::string> names;
  while (true) {
    SLICT_ASSIGN_OR_RETURN(bool row, s.step(db));
    if (!row) break;
    names.insert(s.text(1));
  }
  return names;
}

Status require_columns(sqlite3* db, const std::string& table, const std::vector<std::string>& wanted) {
  SLICT_ASSIGN_OR_RETURN(std::set<std::string> have, columns_of(db, table));
  if (have.empty()) return make_error(ErrorCode::kCorrupt, "no table \"" + table + "\" (not a ROS 2 bag)");
  for (const std::string& c : wanted) {
    if (have.count(c) == 0) return make_error(ErrorCode::kCorrupt, "table " + table + " has no column \"" + c + "\"");
  }
  return ok_status();
}

uint32_t big_endian(const unsigned char* p, size_t n) {
  uint32_t v = 0;
  for (size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

// The 100-byte SQLite header: the magic, and the database size (page size at 16, page count at 28, valid
// when the version-valid-for number at 92 equals the change counter at 24), so a cut file is named as such.
Status check_sqlite_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(ErrorCode::kIo, path + ": cannot open");
  const auto file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char head[100] = {};
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  if (in.gcount() < 16 || std::memcmp(head, "SQLite format 3", 16) != 0) {
    return make_error(ErrorCode::kCorrupt, path + ": not an SQLite 3 database (no \"SQLite format 3\" header)");
  }
  if (in.gcount() != sizeof(head)) {
    return make_error(ErrorCode::kTruncated, path + ": " + std::to_string(in.gcount()) +
                                                 " bytes, shorter than the SQLite header");
  }
  const uint32_t raw_page_size = big_endian(head + 16, 2);
  const uint64_t page_size = raw_page_size == 1 ? 65536 : raw_page_size;
  const uint64_t pages = big_endian(head + 28, 4);
  if (big_endian(head + 92, 4) == big_endian(head + 24, 4) && pages * page_size > file_size) {
    return make_error(ErrorCode::kTruncated, path + ": " + std::to_string(file_size) + " bytes, but its header says " +
                                                 std::to_string(pages) + " pages of " + std::to_string(page_size) +
                                                 " bytes (truncated)");
  }
  return ok_status();
}

class Db3Reader final : public MessageReader {
 public:
  static Result<std::unique_ptr<MessageReader>> open(const std::string& path) {
    SLICT_RETURN_IF_ERROR(check_sqlite_header(path));
    std::unique_ptr<Db3Reader> reader(new Db3Reader(path));
    const int rc = sqlite3_open_v2(path.c_str(), &reader->db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
    if (rc != SQLITE_OK) {
      return make_error(ErrorCode::kIo, path + ": sqlite cannot open: " +
                                            (reader->db_ != nullptr ? sqlite3_errmsg(reader->db_) : sqlite3_errstr(rc)));
    }
    sqlite3_busy_timeout(reader->db_, 1000);
    const Status status = reader->load();
    if (!status.ok()) return status.error().wrap(path);
    return std::unique_ptr<MessageReader>(std::move(reader));
  }
  ~Db3Reader() override { sqlite3_close_v2(db_); }

  const std::vector<TopicInfo>& topics() const override { return topics_; }
  Time start_time() const override { return start_; }
  Time end_time() const override { return end_; }
  std::string format_name() const override { return "ros2 sqlite3"; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  Status read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) override {
    const Status status = read_messages(topics, fn);
    if (!status.ok()) return status.error().wrap(path_);
    return ok_status();
  }

 private:
  explicit Db3Reader(std::string path) : path_(std::move(path)) {}

  Status load();
  Status load_topics();
  Status load_definitions();
  Status load_counts();
  Status read_messages(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn);

  struct Row {
    int64_t rowid = 0;
    int64_t timestamp = 0;
    const TopicInfo* topic = nullptr;
  };
  Result<std::vector<Row>> ordered_rows(const std::vector<std::string>& topics);

  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<TopicInfo> topics_;
  std::unordered_map<int64_t, size_t> topic_by_id_;
  Time start_;
  Time end_;
  std::vector<std::string> warnings_;
};

Status Db3Reader::load() {
  SLICT_RETURN_IF_ERROR(require_columns(db_, "topics", {"id", "name", "type", "serialization_format"}));
  SLICT_RETURN_IF_ERROR(require_columns(db_, "messages", {"id", "topic_id", "timestamp", "data"}));
  SLICT_RETURN_IF_ERROR(load_topics());
  SLICT_RETURN_IF_ERROR(load_definitions());
  return load_counts();
}

Status Db3Reader::load_topics() {
  SLICT_ASSIGN_OR_RETURN(Statement s,
                         Statement::prepare(db_, "SELECT id, name, type, serialization_format FROM topics ORDER BY id"));
  while (true) {
    SLICT_ASSIGN_OR_RETURN(bool row, s.step(db_));
    if (!row) break;
    TopicInfo topic{s.text(1), s.text(2), "", Encoding::kCdr, 0};
    const std::string format = s.text(3);
    if (format != "cdr") {
      return make_error(ErrorCode::kUnsupported, "topic " + topic.name + " has serialization_format \"" + format +
                                                     "\" (slict reads cdr)");
    }
    topic_by_id_[sqlite3_column_int64(s.get(), 0)] = topics_.size();
    topics_.push_back(std::move(topic));
  }
  return ok_status();
}

// Iron and later store the .msg texts in message_definitions(topic_type, encoding, encoded_message_definition).
Status Db3Reader::load_definitions() {
  SLICT_ASSIGN_OR_RETURN(std::set<std::string> have, columns_of(db_, "message_definitions"));
  if (have.count("topic_type") == 0 || have.count("encoding") == 0 || have.count("encoded_message_definition") == 0) {
    return ok_status();
  }
  SLICT_ASSIGN_OR_RETURN(Statement s, Statement::prepare(db_,
      "SELECT topic_type, encoded_message_definition FROM message_definitions WHERE encoding = 'ros2msg'"));
  while (true) {
    SLICT_ASSIGN_OR_RETURN(bool row, s.step(db_));
    if (!row) break;
    const std::string type = s.text(0);
    for (TopicInfo& t : topics_) {
      if (t.type == type) t.definition = s.text(1);
    }
  }
  return ok_status();
}

Status Db3Reader::load_counts() {
  SLICT_ASSIGN_OR_RETURN(Statement s, Statement::prepare(db_,
      "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id"));
  bool any = false;
  while (true) {
    SLICT_ASSIGN_OR_RETURN(bool row, s.step(db_));
    if (!row) break;
    const int64_t id = sqlite3_column_int64(s.get(), 0);
    const auto topic = topic_by_id_.find(id);
    if (topic == topic_by_id_.end()) {
      warnings_.push_back(std::to_string(sqlite3_column_int64(s.get(), 1)) + " messages of topic id " +
                          std::to_string(id) + ", which the topics table does not list, are skipped");
      continue;
    }
    topics_[topic->second].message_count = static_cast<uint64_t>(sqlite3_column_int64(s.get(), 1));
    const Time first = Time::from_ns(sqlite3_column_int64(s.get(), 2));
    const Time last = Time::from_ns(sqlite3_column_int64(s.get(), 3));
    if (!any || first < start_) start_ = first;
    if (!any || last > end_) end_ = last;
    any = true;
  }
  return ok_status();
}

// First the order alone (row ids by timestamp, then id), so sorting never moves message bodies.
Result<std::vector<Db3Reader::Row>> Db3Reader::ordered_rows(const std::vector<std::string>& topics) {
  std::string filter;
  for (const auto& [id, index] : topic_by_id_) {
    if (topics.empty() || std::find(topics.begin(), topics.end(), topics_[index].name) != topics.end()) {
      if (!filter.empty()) filter += ',';
      filter += std::to_string(id);
    }
  }
  std::vector<Row> rows;
  if (filter.empty()) return rows;
  SLICT_ASSIGN_OR_RETURN(Statement s, Statement::prepare(db_,
      "SELECT rowid, topic_id, timestamp, typeof(timestamp) FROM messages WHERE topic_id IN (" + filter +
      ") ORDER BY timestamp, id"));
  while (true) {
    SLICT_ASSIGN_OR_RETURN(bool row, s.step(db_));
    if (!row) break;
    const int64_t rowid = sqlite3_column_int64(s.get(), 0);
    if (s.text(3) != "integer") {
      return make_error(ErrorCode::kCorrupt, "message row " + std::to_string(rowid) + " has a " + s.text(3) +
                                                 " timestamp, not an integer");
    }
    const auto topic = topic_by_id_.find(sqlite3_column_int64(s.get(), 1));
    rows.push_back(Row{rowid, sqlite3_column_int64(s.get(), 2), &topics_[topic->second]});
  }
  return rows;
}

Status Db3Reader::read_messages(const std::vector<std::string>& topics,
                                const std::function<Status(const Message&)>& fn) {
  SLICT_ASSIGN_OR_RETURN(std::vector<Row> rows, ordered_rows(topics));
  SLICT_ASSIGN_OR_RETURN(Statement s, Statement::prepare(db_, "SELECT data, typeof(data) FROM messages WHERE rowid = ?"));
  for (const Row& row : rows) {
    sqlite3_reset(s.get());
    sqlite3_bind_int64(s.get(), 1, row.rowid);
    SLICT_ASSIGN_OR_RETURN(bool found, s.step(db_));
    if (!found) return make_error(ErrorCode::kFailed, "message row " + std::to_string(row.rowid) + " vanished");
    if (s.text(1) != "blob") {
      return make_error(ErrorCode::kCorrupt, "message row " + std::to_string(row.rowid) + " has " + s.text(1) +
                                                 " data, not a blob");
    }
    const void* blob = sqlite3_column_blob(s.get(), 0);
    const int size = sqlite3_column_bytes(s.get(), 0);
    const std::span<const uint8_t> data(static_cast<const uint8_t*>(blob), static_cast<size_t>(size));
    SLICT_RETURN_IF_ERROR(fn(Message{row.topic, Time::from_ns(row.timestamp), data}));
  }
  return ok_status();
}

}  // namespace

Result<std::unique_ptr<MessageReader>> open_db3(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return detail::open_ros2_bag_folder(path);
  return Db3Reader::open(path);
}

}  // namespace slict::io
