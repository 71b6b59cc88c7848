#pragma once
// What slict_record records: the message types it knows (ROS 2 name, idlc topic descriptor, ros2msg
// definition text as rosbag2 writes it into an MCAP schema) and the topics it records, with the reader QoS
// that matches their writers.
#include <string>
#include <vector>

#include <dds/dds.h>

#include "slict/interfaces/status.hpp"

namespace slict::record {

struct RecordType {
  std::string name;                           // "nav_msgs/msg/Odometry"
  const dds_topic_descriptor_t* descriptor;   // slict_idl's type of the same layout
  std::string definition;                     // ros2msg: the .msg text, then every dependency's
};

/// The type called `ros2_type` ("pkg/msg/Type"), or nullptr.
const RecordType* find_type(const std::string& ros2_type);
/// Every known type name, sorted, for error messages.
std::vector<std::string> type_names();

/// The ros2msg definition of a type of the table below (empty for an unknown one): its own text, then for
/// each dependency not written yet, depth first in sorted order, a line of 80 '=', "MSG: pkg/Type" and its
/// text (rosbag2's layout).
std::string ros2msg_definition(const std::string& ros2_type);

struct TopicSpec {
  std::string name;  // ROS 2 name, "/slict/odometry" (DDS topic rt/slict/odometry)
  const RecordType* type = nullptr;
  bool reliable = false;         // the writer is reliable: a reliable reader, so nothing is lost
  bool transient_local = false;  // the writer keeps history for late joiners: the reader asks for it
};

/// The topics slict publishes: /slict/odometry, /tf, /slict/path, /slict/keyframes, /slict/corrected_poses,
/// /slict/map.
std::vector<TopicSpec> default_topics();

/// --topics items: a default topic's name, or NAME:TYPE for any other topic (sensor topics: a best-effort
/// reader, which matches best-effort and reliable writers). Errors name the unknown topic or type.
Result<std::vector<TopicSpec>> parse_topics(const std::vector<std::string>& items);

/// The reader QoS of a topic: reliable or best effort as above, transient local when the writer is, and
/// keep-all history (the recorder drains its readers as samples arrive). Delete with dds_delete_qos.
dds_qos_t* reader_qos(const TopicSpec& topic);

}  // namespace slict::record
