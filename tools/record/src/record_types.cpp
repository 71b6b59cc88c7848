#include "record_types.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "slict/dds/qos.hpp"
#include "slict/dds/types.hpp"
#include "slict/io/msg_encoding.hpp"

namespace slict::record {
namespace {

// The .msg texts of the types slict_record writes schemas for and of their dependencies, in ROS 2's
// field layout (names, types and order as common_interfaces and interfaces/idl/*.idl have them; the
// slict_msgs ones follow interfaces/idl/slict_msgs.idl field for field). Only the fields and the
// constants/defaults a decoder needs are written, not upstream's comments. Types in other packages are
// always written fully qualified. PointCloud2 and Imu as top-level schemas use slict_io's texts instead
// (slict/io/msg_encoding.hpp), the ones slict's MCAP writer already stores.
const std::map<std::string, std::string>& msg_texts() {
  static const std::map<std::string, std::string> kTexts = {
      {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"},
      {"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
      {"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
      {"geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"},
      {"geometry_msgs/PoseStamped", "std_msgs/Header header\ngeometry_msgs/Pose pose\n"},
      {"geometry_msgs/PoseWithCovariance",
       "geometry_msgs/Pose pose\n# row-major 6x6 covariance of (x, y, z, rotation about x, y, z)\nfloat64[36] covariance\n"},
      {"geometry_msgs/Twist", "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"},
      {"geometry_msgs/TwistWithCovariance",
       "geometry_msgs/Twist twist\n# row-major 6x6 covariance of (x, y, z, rotation about x, y, z)\nfloat64[36] covariance\n"},
      {"geometry_msgs/Transform", "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"},
      {"geometry_msgs/TransformStamped",
       "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"},
      {"sensor_msgs/PointField",
       "uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\nuint8 INT32 = 5\nuint8 UINT32 = 6\n"
       "uint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n"},
      {"sensor_msgs/PointCloud2",
       "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\n"
       "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n"},
      {"nav_msgs/Odometry",
       "# pose in header.frame_id, twist in child_frame_id\nstd_msgs/Header header\nstring child_frame_id\n"
       "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"},
      {"nav_msgs/Path", "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n"},
      {"tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"},
      {"slict_msgs/OdometryFrame",
       "# an odometry frame (epoch) and its transform into frame 0\nuint32 epoch\ngeometry_msgs/Pose t_first_epoch\n"},
      {"slict_msgs/Keyframe",
       "# a keyframe of slict's odometry: pose in odometry frame `frame`, deskewed body-frame cloud\n"
       "# (cloud_encoding 0: plain, per-point time in field t; 1: quantised coordinates + zstd in cloud.data)\n"
       "std_msgs/Header header\nuint32 robot_id\nuint64 keyframe_id\nslict_msgs/OdometryFrame frame\n"
       "geometry_msgs/Pose pose\nuint8 cloud_encoding\nsensor_msgs/PointCloud2 cloud\n"},
      {"slict_msgs/KeyframePose", "uint64 keyframe_id\ngeometry_msgs/Pose pose\n"},
      {"slict_msgs/Correction",
       "# a loop correction: frame's new transform into the world, corrected world poses of its keyframes\n"
       "std_msgs/Header header\nuint32 robot_id\nuint64 correction_id\nslict_msgs/OdometryFrame frame\n"
       "geometry_msgs/Pose t_world_epoch\nslict_msgs/KeyframePose[] poses\n"},
  };
  return kTexts;
}

/// "nav_msgs/msg/Odometry" -> "nav_msgs/Odometry" (the .msg names and MSG: lines have no /msg/).
std::string short_name(const std::string& ros2_type) {
  const size_t p = ros2_type.find("/msg/");
  return p == std::string::npos ? ros2_type : ros2_type.substr(0, p) + "/" + ros2_type.substr(p + 5);
}

/// The message types a .msg text refers to (field types with a package), sorted as rosbag2 sorts them.
std::set<std::string> dependencies(const std::string& text) {
  std::set<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line.front() == '#') continue;
    std::string type = line.substr(0, line.find(' '));
    type = type.substr(0, type.find('['));
    if (type.find('/') != std::string::npos) out.insert(type);
  }
  return out;
}

}  // namespace

std::string ros2msg_definition(const std::string& ros2_type) {
  const auto& texts = msg_texts();
  const auto root = texts.find(short_name(ros2_type));
  if (root == texts.end()) return {};
  // rosbag2 (LocalMessageDefinitionSource): the root's text, then depth first each dependency not seen
  // before, in the sorted order of each message's dependency set, after "\n", 80 '=' and "MSG: pkg/Type".
  std::set<std::string> seen;
  std::function<std::string(const std::string&)> append = [&](const std::string& type) {
    const std::string& text = texts.at(type);
    std::string out = text;
    for (const std::string& dep : dependencies(text)) {
      if (!seen.insert(dep).second) continue;
      out += "\n" + std::string(80, '=') + "\nMSG: " + dep + "\n";
      out += append(dep);
    }
    return out;
  };
  return append(root->first);
}

namespace {

const std::vector<RecordType>& types() {
  static const std::vector<RecordType> kTypes = [] {
    std::vector<RecordType> t;
    t.push_back({"sensor_msgs/msg/PointCloud2", &sensor_msgs_msg_dds__PointCloud2__desc,
                 io::pointcloud2_definition_ros2()});
    t.push_back({"sensor_msgs/msg/Imu", &sensor_msgs_msg_dds__Imu__desc, io::imu_definition_ros2()});
    for (const auto& [name, desc] : std::vector<std::pair<std::string, const dds_topic_descriptor_t*>>{
             {"nav_msgs/msg/Odometry", &nav_msgs_msg_dds__Odometry__desc},
             {"nav_msgs/msg/Path", &nav_msgs_msg_dds__Path__desc},
             {"tf2_msgs/msg/TFMessage", &tf2_msgs_msg_dds__TFMessage__desc},
             {"slict_msgs/msg/Keyframe", &slict_msgs_msg_dds__Keyframe__desc},
             {"slict_msgs/msg/Correction", &slict_msgs_msg_dds__Correction__desc}}) {
      t.push_back({name, desc, ros2msg_definition(name)});
    }
    return t;
  }();
  return kTypes;
}

TopicSpec spec(const std::string& name, const std::string& type, dds::QosProfile writer_profile) {
  TopicSpec s;
  s.name = name;
  s.type = find_type(type);
  s.reliable = writer_profile != dds::QosProfile::kSensorData;
  s.transient_local =
      writer_profile == dds::QosProfile::kCorrections || writer_profile == dds::QosProfile::kMapSnapshot;
  return s;
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

const RecordType* find_type(const std::string& ros2_type) {
  for (const RecordType& t : types()) {
    if (t.name == ros2_type) return &t;
  }
  return nullptr;
}

std::vector<std::string> type_names() {
  std::vector<std::string> out;
  for (const RecordType& t : types()) out.push_back(t.name);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<TopicSpec> default_topics() {
  // The writers' profiles (interfaces/dds/README.md, the components' publishers).
  using dds::QosProfile;
  return {spec("/slict/odometry", "nav_msgs/msg/Odometry", QosProfile::kOdometry),
          spec("/tf", "tf2_msgs/msg/TFMessage", QosProfile::kOdometry),
          spec("/slict/path", "nav_msgs/msg/Path", QosProfile::kOdometry),
          spec("/slict/keyframes", "slict_msgs/msg/Keyframe", QosProfile::kKeyframes),
          spec("/slict/corrected_poses", "slict_msgs/msg/Correction", QosProfile::kCorrections),
          spec("/slict/map", "sensor_msgs/msg/PointCloud2", QosProfile::kMapSnapshot)};
}

Result<std::vector<TopicSpec>> parse_topics(const std::vector<std::string>& items) {
  const std::vector<TopicSpec> defaults = default_topics();
  std::vector<std::string> default_names;
  for (const TopicSpec& d : defaults) default_names.push_back(d.name);
  std::vector<TopicSpec> out;
  for (const std::string& item : items) {
    const size_t colon = item.find(':');
    std::string name = item.substr(0, colon);
    if (!name.empty() && name.front() != '/') name = "/" + name;
    if (name.size() < 2) return make_error(ErrorCode::kInvalidArgument, "bad topic '" + item + "': no name");
    const auto d = std::find_if(defaults.begin(), defaults.end(), [&](const TopicSpec& s) { return s.name == name; });
    TopicSpec s;
    if (colon == std::string::npos) {
      if (d == defaults.end()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "unknown topic '" + name + "': give NAME:TYPE (types: " + joined(type_names()) +
                              "), or one of slict's topics: " + joined(default_names));
      }
      s = *d;
    } else {
      const std::string type = item.substr(colon + 1);
      if (find_type(type) == nullptr) {
        return make_error(ErrorCode::kInvalidArgument, "unknown message type '" + type + "' of topic '" + name +
                                                           "' (known: " + joined(type_names()) + ")");
      }
      if (d != defaults.end()) {
        if (d->type->name != type) {
          return make_error(ErrorCode::kInvalidArgument, "topic '" + name + "' is " + d->type->name + ", not " + type);
        }
        s = *d;
      } else {
        s.name = name;
        s.type = find_type(type);  // a sensor topic: best effort, volatile
      }
    }
    if (std::any_of(out.begin(), out.end(), [&](const TopicSpec& o) { return o.name == s.name; })) {
      return make_error(ErrorCode::kInvalidArgument, "topic '" + s.name + "' given twice");
    }
    out.push_back(s);
  }
  return out;
}

dds_qos_t* reader_qos(const TopicSpec& topic) {
  dds_qos_t* qos = dds_create_qos();
  // Reliability and durability are requested/offered: a reliable reader does not match a best-effort
  // writer and a transient-local reader does not match a volatile one, so each is asked for exactly when
  // slict's writer offers it. History is not: keep-all here loses nothing the writer delivers.
  if (topic.reliable) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(qos, topic.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return qos;
}

}  // namespace slict::record
