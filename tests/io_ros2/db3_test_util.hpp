#pragma once
// Builds ROS 2 .db3 files with the sqlite3 C API, in the table layouts rosbag2's distributions write.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::io::test {

enum class Db3Layout {
  kEloquent,  // topics(id, name, type, serialization_format)
  kHumble,    // + offered_qos_profiles, schema and metadata tables, timestamp index
  kJazzy,     // + topics.type_description_hash and the message_definitions table
  kReordered, // Humble's columns in another order, plus an extra column
};

struct Db3Message {
  int topic_id = 0;  // 1 = /imu, 2 = /points
  Time timestamp;
  std::vector<uint8_t> data;
};

inline Status exec(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    Error e = make_error(ErrorCode::kFailed, std::string(message != nullptr ? message : "?") + " in " + sql);
    sqlite3_free(message);
    return e;
  }
  return ok_status();
}

inline std::string db3_schema(Db3Layout layout, const std::string& format) {
  const std::string imu = "sensor_msgs/msg/Imu";
  const std::string points = "sensor_msgs/msg/PointCloud2";
  switch (layout) {
    case Db3Layout::kEloquent:
      return "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
             "serialization_format TEXT NOT NULL);"
             "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
             "data BLOB NOT NULL);"
             "INSERT INTO topics VALUES(1, '/imu', '" + imu + "', '" + format + "');"
             "INSERT INTO topics VALUES(2, '/points', '" + points + "', '" + format + "');";
    case Db3Layout::kHumble:
      return "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
             "INSERT INTO schema VALUES(3, 'humble');"
             "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);"
             "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
             "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
             "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
             "data BLOB NOT NULL);"
             "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
             "INSERT INTO topics VALUES(1, '/imu', '" + imu + "', '" + format + "', '');"
             "INSERT INTO topics VALUES(2, '/points', '" + points + "', '" + format + "', '');";
    case Db3Layout::kJazzy:
      return "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
             "INSERT INTO schema VALUES(4, 'jazzy');"
             "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
             "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL, "
             "type_description_hash TEXT NOT NULL);"
             "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, "
             "encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL);"
             "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
             "data BLOB NOT NULL);"
             "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
             "INSERT INTO topics VALUES(1, '/imu', '" + imu + "', '" + format + "', '', 'RIHS01_00');"
             "INSERT INTO topics VALUES(2, '/points', '" + points + "', '" + format + "', '', 'RIHS01_01');"
             "INSERT INTO message_definitions VALUES(1, '" + imu + "', 'ros2msg', 'imu text', 'RIHS01_00');"
             "INSERT INTO message_definitions VALUES(2, '" + points + "', 'ros2msg', 'cloud text', 'RIHS01_01');";
    case Db3Layout::kReordered:
      return "CREATE TABLE topics(offered_qos_profiles TEXT, serialization_format TEXT NOT NULL, extra INTEGER, "
             "type TEXT NOT NULL, name TEXT NOT NULL, id INTEGER PRIMARY KEY);"
             "CREATE TABLE messages(data BLOB NOT NULL, timestamp INTEGER NOT NULL, topic_id INTEGER NOT NULL, "
             "id INTEGER PRIMARY KEY, note TEXT);"
             "INSERT INTO topics VALUES('', '" + format + "', 0, '" + imu + "', '/imu', 1);"
             "INSERT INTO topics VALUES('', '" + format + "', 0, '" + points + "', '/points', 2);";
  }
  return "";
}

/// Creates `path` with the two fixture topics and `messages`, inserted in the order given.
inline Status make_db3(const std::string& path, Db3Layout layout, const std::vector<Db3Message>& messages,
                       const std::string& format = "cdr") {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    sqlite3_close(db);
    return make_error(ErrorCode::kIo, "cannot create " + path);
  }
  Status status = exec(db, "BEGIN;" + db3_schema(layout, format));
  sqlite3_stmt* insert = nullptr;
  if (status.ok() &&
      sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)", -1, &insert,
                         nullptr) != SQLITE_OK) {
    status = make_error(ErrorCode::kFailed, sqlite3_errmsg(db));
  }
  for (size_t i = 0; status.ok() && i < messages.size(); ++i) {
    const Db3Message& m = messages[i];
    sqlite3_reset(insert);
    sqlite3_bind_int(insert, 1, m.topic_id);
    sqlite3_bind_int64(insert, 2, m.timestamp.ns());
    sqlite3_bind_blob(insert, 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(insert) != SQLITE_DONE) status = make_error(ErrorCode::kFailed, sqlite3_errmsg(db));
  }
  sqlite3_finalize(insert);
  if (status.ok()) status = exec(db, "COMMIT;");
  sqlite3_close(db);
  return status;
}

}  // namespace slict::io::test
