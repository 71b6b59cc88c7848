// JSON values -> idlc samples and slict's message structs, for the CDR equality test. Every reader checks
// the kind and range of its value and that an object holds exactly its type's fields; errors name the path
// ("case 'imu' (sensor_msgs/msg/Imu).header.stamp.sec: ...").
#include "cdr_cases.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "slict_idl/builtin_interfaces.h"
#include "slict_idl/geometry_msgs.h"
#include "slict_idl/nav_msgs.h"
#include "slict_idl/sensor_msgs.h"
#include "slict_idl/slict_msgs.h"
#include "slict_idl/std_msgs.h"
#include "slict_idl/tf2_msgs.h"

namespace slict::interop {
namespace {

using nlohmann::json;

/// A JSON value and where it sits in the case.
class In {
 public:
  In(const json& j, std::string path) : j_(j), path_(std::move(path)) {}
  const json& j() const { return j_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(path_ + ": " + what); }

 private:
  const json& j_;
  std::string path_;
};

/// An object whose fields are read once each; end() rejects the ones nobody read.
class Obj {
 public:
  explicit Obj(const In& in) : in_(in) {
    if (!in.j().is_object()) in.fail("expected an object");
  }
  In at(const char* key) {
    const auto it = in_.j().find(key);
    if (it == in_.j().end()) In(in_.j(), in_.path() + "." + key).fail("missing");
    used_.insert(key);
    return In(*it, in_.path() + "." + key);
  }
  void end() const {
    for (const auto& item : in_.j().items()) {
      if (!used_.count(item.key())) In(item.value(), in_.path() + "." + item.key()).fail("no such field");
    }
  }

 private:
  const In& in_;
  std::set<std::string> used_;
};

void read(const In& in, double& v) {
  if (!in.j().is_number()) in.fail("expected a number");
  v = in.j().get<double>();
}
void read(const In& in, float& v) {
  if (!in.j().is_number()) in.fail("expected a number");
  const double d = in.j().get<double>();
  if (!(std::abs(d) <= static_cast<double>(std::numeric_limits<float>::max()))) in.fail(std::to_string(d) + " is outside float32");
  v = static_cast<float>(d);
}
void read(const In& in, bool& v) {
  if (!in.j().is_boolean()) in.fail("expected true or false");
  v = in.j().get<bool>();
}
void read(const In& in, char*& v) {
  if (!in.j().is_string()) in.fail("expected a string");
  v = dds_string_dup(in.j().get_ref<const std::string&>().c_str());
}
void read(const In& in, std::string& v) {
  if (!in.j().is_string()) in.fail("expected a string");
  v = in.j().get<std::string>();
}

/// Integers: JSON numbers, or (64-bit types) decimal strings, which is how the case file writes values
/// beyond 2^53 that JavaScript's numbers cannot hold.
template <class T>
std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>> read(const In& in, T& v) {
  const std::string kind = std::string(std::is_signed_v<T> ? "int" : "uint") + std::to_string(8 * sizeof(T));
  const json& j = in.j();
  if (j.is_number_unsigned()) {
    const uint64_t u = j.get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<T>::max())) in.fail(std::to_string(u) + " is outside " + kind);
    v = static_cast<T>(u);
  } else if (j.is_number_integer()) {
    const int64_t s = j.get<int64_t>();
    if (!std::is_signed_v<T> || s < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
        s > static_cast<int64_t>(std::numeric_limits<T>::max())) {
      in.fail(std::to_string(s) + " is outside " + kind);
    }
    v = static_cast<T>(s);
  } else if (j.is_string() && sizeof(T) == 8) {
    const std::string& text = j.get_ref<const std::string&>();
    size_t used = 0;
    try {
      v = std::is_signed_v<T> ? static_cast<T>(std::stoll(text, &used)) : static_cast<T>(std::stoull(text, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || (!std::is_signed_v<T> && text[0] == '-')) {
      in.fail("'" + text + "' is not a decimal " + kind);
    }
  } else {
    in.fail("expected an integer (" + kind + ")");
  }
}

template <class T, size_t N>
void read(const In& in, T (&a)[N]) {
  if (!in.j().is_array() || in.j().size() != N) in.fail("expected an array of " + std::to_string(N));
  for (size_t i = 0; i < N; ++i) read(In(in.j()[i], in.path() + "[" + std::to_string(i) + "]"), a[i]);
}

// The structs, declared before the sequence reader that calls them.
void read(const In& in, builtin_interfaces_msg_dds__Time_& out);
void read(const In& in, std_msgs_msg_dds__Header_& out);
void read(const In& in, geometry_msgs_msg_dds__Point_& out);
void read(const In& in, geometry_msgs_msg_dds__Vector3_& out);
void read(const In& in, geometry_msgs_msg_dds__Quaternion_& out);
void read(const In& in, geometry_msgs_msg_dds__Pose_& out);
void read(const In& in, geometry_msgs_msg_dds__PoseStamped_& out);
void read(const In& in, geometry_msgs_msg_dds__PoseWithCovariance_& out);
void read(const In& in, geometry_msgs_msg_dds__Twist_& out);
void read(const In& in, geometry_msgs_msg_dds__TwistWithCovariance_& out);
void read(const In& in, geometry_msgs_msg_dds__Transform_& out);
void read(const In& in, geometry_msgs_msg_dds__TransformStamped_& out);
void read(const In& in, sensor_msgs_msg_dds__PointField_& out);
void read(const In& in, sensor_msgs_msg_dds__PointCloud2_& out);
void read(const In& in, sensor_msgs_msg_dds__Imu_& out);
void read(const In& in, nav_msgs_msg_dds__Odometry_& out);
void read(const In& in, nav_msgs_msg_dds__Path_& out);
void read(const In& in, tf2_msgs_msg_dds__TFMessage_& out);
void read(const In& in, slict_msgs_msg_dds__OdometryFrame_& out);
void read(const In& in, slict_msgs_msg_dds__Keyframe_& out);
void read(const In& in, slict_msgs_msg_dds__KeyframePose_& out);
void read(const In& in, slict_msgs_msg_dds__Correction_& out);
void read(const In& in, slict_msgs_msg_dds__KeyframeAck_& out);
void read(const In& in, slict_msgs_msg_dds__Surfel_& out);
void read(const In& in, slict_msgs_msg_dds__SurfelAssociation_& out);
void read(const In& in, slict_msgs_srv_dds__GetMapStats_Request_& out);
void read(const In& in, slict_msgs_srv_dds__GetMapStats_Response_& out);
void read(const In& in, slict_msgs_srv_dds__ExportMap_Request_& out);
void read(const In& in, slict_msgs_srv_dds__ExportMap_Response_& out);
void read(const In& in, slict_msgs_srv_dds__QuerySurfels_Request_& out);
void read(const In& in, slict_msgs_srv_dds__QuerySurfels_Response_& out);
void read(const In& in, slict_msgs_srv_dds__Associate_Request_& out);
void read(const In& in, slict_msgs_srv_dds__Associate_Response_& out);
void read(const In& in, slict_msgs_srv_dds__GetRegion_Request_& out);
void read(const In& in, slict_msgs_srv_dds__GetRegion_Response_& out);

/// An idlc sequence (dds_sequence_*: _maximum, _length, _buffer, _release): its buffer is dds_alloc'ed
/// (zeroed) and released with the sample.
template <class S>
auto read(const In& in, S& s) -> decltype(s._buffer, s._release, void()) {
  using Elem = std::remove_pointer_t<decltype(s._buffer)>;
  if (!in.j().is_array()) in.fail("expected an array");
  const auto n = static_cast<uint32_t>(in.j().size());
  s._maximum = s._length = n;
  s._buffer = n == 0 ? nullptr : static_cast<Elem*>(dds_alloc(n * sizeof(Elem)));
  s._release = true;
  for (uint32_t i = 0; i < n; ++i) read(In(in.j()[i], in.path() + "[" + std::to_string(i) + "]"), s._buffer[i]);
}

// One line per member, in the IDL's order; `o` is the object, `out` the struct.
#define SLICT_READ(member) read(o.at(#member), out.member)

void read(const In& in, builtin_interfaces_msg_dds__Time_& out) {
  Obj o(in);
  SLICT_READ(sec);
  SLICT_READ(nanosec);
  o.end();
}
void read(const In& in, std_msgs_msg_dds__Header_& out) {
  Obj o(in);
  SLICT_READ(stamp);
  SLICT_READ(frame_id);
  o.end();
}
template <class V>
void read_xyz(const In& in, V& out) {
  Obj o(in);
  SLICT_READ(x);
  SLICT_READ(y);
  SLICT_READ(z);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__Point_& out) { read_xyz(in, out); }
void read(const In& in, geometry_msgs_msg_dds__Vector3_& out) { read_xyz(in, out); }
void read(const In& in, geometry_msgs_msg_dds__Quaternion_& out) {
  Obj o(in);
  SLICT_READ(x);
  SLICT_READ(y);
  SLICT_READ(z);
  SLICT_READ(w);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__Pose_& out) {
  Obj o(in);
  SLICT_READ(position);
  SLICT_READ(orientation);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__PoseStamped_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(pose);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__PoseWithCovariance_& out) {
  Obj o(in);
  SLICT_READ(pose);
  SLICT_READ(covariance);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__Twist_& out) {
  Obj o(in);
  SLICT_READ(linear);
  SLICT_READ(angular);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__TwistWithCovariance_& out) {
  Obj o(in);
  SLICT_READ(twist);
  SLICT_READ(covariance);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__Transform_& out) {
  Obj o(in);
  SLICT_READ(translation);
  SLICT_READ(rotation);
  o.end();
}
void read(const In& in, geometry_msgs_msg_dds__TransformStamped_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(child_frame_id);
  SLICT_READ(transform);
  o.end();
}
void read(const In& in, sensor_msgs_msg_dds__PointField_& out) {
  Obj o(in);
  SLICT_READ(name);
  SLICT_READ(offset);
  SLICT_READ(datatype);
  SLICT_READ(count);
  o.end();
}
void read(const In& in, sensor_msgs_msg_dds__PointCloud2_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(height);
  SLICT_READ(width);
  SLICT_READ(fields);
  SLICT_READ(is_bigendian);
  SLICT_READ(point_step);
  SLICT_READ(row_step);
  SLICT_READ(data);
  SLICT_READ(is_dense);
  o.end();
}
void read(const In& in, sensor_msgs_msg_dds__Imu_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(orientation);
  SLICT_READ(orientation_covariance);
  SLICT_READ(angular_velocity);
  SLICT_READ(angular_velocity_covariance);
  SLICT_READ(linear_acceleration);
  SLICT_READ(linear_acceleration_covariance);
  o.end();
}
void read(const In& in, nav_msgs_msg_dds__Odometry_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(child_frame_id);
  SLICT_READ(pose);
  SLICT_READ(twist);
  o.end();
}
void read(const In& in, nav_msgs_msg_dds__Path_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(poses);
  o.end();
}
void read(const In& in, tf2_msgs_msg_dds__TFMessage_& out) {
  Obj o(in);
  SLICT_READ(transforms);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__OdometryFrame_& out) {
  Obj o(in);
  SLICT_READ(epoch);
  SLICT_READ(t_first_epoch);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__Keyframe_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(robot_id);
  SLICT_READ(keyframe_id);
  SLICT_READ(frame);
  SLICT_READ(pose);
  SLICT_READ(cloud_encoding);
  SLICT_READ(cloud);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__KeyframePose_& out) {
  Obj o(in);
  SLICT_READ(keyframe_id);
  SLICT_READ(pose);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__KeyframeAck_& out) {
  Obj o(in);
  SLICT_READ(robot_id);
  SLICT_READ(keyframe_id);
  SLICT_READ(stored);
  SLICT_READ(acknowledger);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__Correction_& out) {
  Obj o(in);
  SLICT_READ(header);
  SLICT_READ(robot_id);
  SLICT_READ(correction_id);
  SLICT_READ(frame);
  SLICT_READ(t_world_epoch);
  SLICT_READ(poses);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__Surfel_& out) {
  Obj o(in);
  SLICT_READ(mean);
  SLICT_READ(normal);
  SLICT_READ(planarity);
  SLICT_READ(count);
  SLICT_READ(depth);
  o.end();
}
void read(const In& in, slict_msgs_msg_dds__SurfelAssociation_& out) {
  Obj o(in);
  SLICT_READ(matches);
  SLICT_READ(surfel);
  SLICT_READ(residual);
  SLICT_READ(score);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__GetMapStats_Request_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(robot_id);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__GetMapStats_Response_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(success);
  SLICT_READ(message);
  SLICT_READ(keyframes);
  SLICT_READ(points);
  SLICT_READ(robots);
  SLICT_READ(corrections_applied);
  SLICT_READ(nodes_per_depth);
  SLICT_READ(memory_bytes);
  SLICT_READ(map_version);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__ExportMap_Request_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(directory);
  SLICT_READ(formats);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__ExportMap_Response_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(success);
  SLICT_READ(message);
  SLICT_READ(files);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__QuerySurfels_Request_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(shape);
  SLICT_READ(min);
  SLICT_READ(max);
  SLICT_READ(centre);
  SLICT_READ(radius);
  SLICT_READ(depth);
  SLICT_READ(min_points);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__QuerySurfels_Response_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(success);
  SLICT_READ(message);
  SLICT_READ(map_version);
  SLICT_READ(keyframes);
  SLICT_READ(surfels);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__Associate_Request_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(points);
  SLICT_READ(ranges);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__Associate_Response_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(success);
  SLICT_READ(message);
  SLICT_READ(map_version);
  SLICT_READ(keyframes);
  SLICT_READ(associations);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__GetRegion_Request_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(min);
  SLICT_READ(max);
  SLICT_READ(depth);
  SLICT_READ(min_points);
  o.end();
}
void read(const In& in, slict_msgs_srv_dds__GetRegion_Response_& out) {
  Obj o(in);
  SLICT_READ(client_guid);
  SLICT_READ(sequence_number);
  SLICT_READ(success);
  SLICT_READ(message);
  SLICT_READ(map_version);
  SLICT_READ(keyframes);
  SLICT_READ(cloud);
  o.end();
}

// slict's own structs (interfaces/msgs), read from the same values.
void read(const In& in, msgs::HeaderMsg& out) {
  Obj o(in);
  builtin_interfaces_msg_dds__Time_ stamp{};
  read(o.at("stamp"), stamp);
  out.stamp = Time::from_sec_nsec(stamp.sec, stamp.nanosec);
  SLICT_READ(frame_id);
  o.end();
}
void read(const In& in, msgs::PointFieldMsg& out) {
  Obj o(in);
  SLICT_READ(name);
  SLICT_READ(offset);
  SLICT_READ(datatype);
  SLICT_READ(count);
  o.end();
}
template <class T>
void read(const In& in, std::vector<T>& v) {
  if (!in.j().is_array()) in.fail("expected an array");
  v.resize(in.j().size());
  for (size_t i = 0; i < v.size(); ++i) read(In(in.j()[i], in.path() + "[" + std::to_string(i) + "]"), v[i]);
}
void read_xyz(const In& in, double (&v)[3]) {
  Obj o(in);
  read(o.at("x"), v[0]);
  read(o.at("y"), v[1]);
  read(o.at("z"), v[2]);
  o.end();
}
void read_xyzw(const In& in, double (&v)[4]) {
  Obj o(in);
  read(o.at("x"), v[0]);
  read(o.at("y"), v[1]);
  read(o.at("z"), v[2]);
  read(o.at("w"), v[3]);
  o.end();
}

#undef SLICT_READ

template <class T>
void fill_as(const json& value, const std::string& path, void* sample) {
  read(In(value, path), *static_cast<T*>(sample));
}

template <class T>
IdlType entry(const dds_topic_descriptor_t& d) {
  return IdlType{&d, &fill_as<T>};
}

std::string where(const CdrCase& c) { return "case '" + c.name + "' (" + c.type + ")"; }

/// Runs `f(In)` on the case's value; an exception becomes an error naming the case and the field.
template <class F>
Status guarded(const CdrCase& c, F&& f) {
  try {
    f(In(c.value, where(c)));
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInvalidArgument, e.what());
  }
  return ok_status();
}

}  // namespace

std::string IdlType::ros_type() const {
  // "pkg::msg::dds_::Name_" -> "pkg/msg/Name"
  std::string name = descriptor->m_typename;
  const std::string dds = "::dds_::";
  const size_t at = name.find(dds);
  if (at != std::string::npos) name.erase(at, dds.size() - 2);
  if (!name.empty() && name.back() == '_') name.pop_back();
  for (size_t p = name.find("::"); p != std::string::npos; p = name.find("::")) name.replace(p, 2, "/");
  return name;
}

const std::vector<IdlType>& idl_types() {
  static const std::vector<IdlType> types = {
      entry<builtin_interfaces_msg_dds__Time_>(builtin_interfaces_msg_dds__Time__desc),
      entry<std_msgs_msg_dds__Header_>(std_msgs_msg_dds__Header__desc),
      entry<geometry_msgs_msg_dds__Point_>(geometry_msgs_msg_dds__Point__desc),
      entry<geometry_msgs_msg_dds__Vector3_>(geometry_msgs_msg_dds__Vector3__desc),
      entry<geometry_msgs_msg_dds__Quaternion_>(geometry_msgs_msg_dds__Quaternion__desc),
      entry<geometry_msgs_msg_dds__Pose_>(geometry_msgs_msg_dds__Pose__desc),
      entry<geometry_msgs_msg_dds__PoseStamped_>(geometry_msgs_msg_dds__PoseStamped__desc),
      entry<geometry_msgs_msg_dds__PoseWithCovariance_>(geometry_msgs_msg_dds__PoseWithCovariance__desc),
      entry<geometry_msgs_msg_dds__Twist_>(geometry_msgs_msg_dds__Twist__desc),
      entry<geometry_msgs_msg_dds__TwistWithCovariance_>(geometry_msgs_msg_dds__TwistWithCovariance__desc),
      entry<geometry_msgs_msg_dds__Transform_>(geometry_msgs_msg_dds__Transform__desc),
      entry<geometry_msgs_msg_dds__TransformStamped_>(geometry_msgs_msg_dds__TransformStamped__desc),
      entry<sensor_msgs_msg_dds__PointField_>(sensor_msgs_msg_dds__PointField__desc),
      entry<sensor_msgs_msg_dds__PointCloud2_>(sensor_msgs_msg_dds__PointCloud2__desc),
      entry<sensor_msgs_msg_dds__Imu_>(sensor_msgs_msg_dds__Imu__desc),
      entry<nav_msgs_msg_dds__Odometry_>(nav_msgs_msg_dds__Odometry__desc),
      entry<nav_msgs_msg_dds__Path_>(nav_msgs_msg_dds__Path__desc),
      entry<tf2_msgs_msg_dds__TFMessage_>(tf2_msgs_msg_dds__TFMessage__desc),
      entry<slict_msgs_msg_dds__OdometryFrame_>(slict_msgs_msg_dds__OdometryFrame__desc),
      entry<slict_msgs_msg_dds__Keyframe_>(slict_msgs_msg_dds__Keyframe__desc),
      entry<slict_msgs_msg_dds__KeyframePose_>(slict_msgs_msg_dds__KeyframePose__desc),
      entry<slict_msgs_msg_dds__Correction_>(slict_msgs_msg_dds__Correction__desc),
      entry<slict_msgs_msg_dds__KeyframeAck_>(slict_msgs_msg_dds__KeyframeAck__desc),
      entry<slict_msgs_msg_dds__Surfel_>(slict_msgs_msg_dds__Surfel__desc),
      entry<slict_msgs_msg_dds__SurfelAssociation_>(slict_msgs_msg_dds__SurfelAssociation__desc),
      entry<slict_msgs_srv_dds__GetMapStats_Request_>(slict_msgs_srv_dds__GetMapStats_Request__desc),
      entry<slict_msgs_srv_dds__GetMapStats_Response_>(slict_msgs_srv_dds__GetMapStats_Response__desc),
      entry<slict_msgs_srv_dds__ExportMap_Request_>(slict_msgs_srv_dds__ExportMap_Request__desc),
      entry<slict_msgs_srv_dds__ExportMap_Response_>(slict_msgs_srv_dds__ExportMap_Response__desc),
      entry<slict_msgs_srv_dds__QuerySurfels_Request_>(slict_msgs_srv_dds__QuerySurfels_Request__desc),
      entry<slict_msgs_srv_dds__QuerySurfels_Response_>(slict_msgs_srv_dds__QuerySurfels_Response__desc),
      entry<slict_msgs_srv_dds__Associate_Request_>(slict_msgs_srv_dds__Associate_Request__desc),
      entry<slict_msgs_srv_dds__Associate_Response_>(slict_msgs_srv_dds__Associate_Response__desc),
      entry<slict_msgs_srv_dds__GetRegion_Request_>(slict_msgs_srv_dds__GetRegion_Request__desc),
      entry<slict_msgs_srv_dds__GetRegion_Response_>(slict_msgs_srv_dds__GetRegion_Response__desc),
  };
  return types;
}

const IdlType* find_idl_type(const std::string& ros_type) {
  for (const IdlType& t : idl_types()) {
    if (t.ros_type() == ros_type) return &t;
  }
  return nullptr;
}

Result<std::vector<CdrCase>> load_cases(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kIo, "cannot open '" + path + "'");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    return make_error(ErrorCode::kCorrupt, path + ": " + e.what());
  }
  if (!doc.contains("cases") || !doc["cases"].is_array()) {
    return make_error(ErrorCode::kCorrupt, path + ": expected an array 'cases'");
  }
  std::vector<CdrCase> out;
  for (const json& c : doc["cases"]) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string() || !c.contains("type") ||
        !c["type"].is_string() || !c.contains("value")) {
      return make_error(ErrorCode::kCorrupt, path + ": case " + std::to_string(out.size()) +
                                                 " needs a string 'name', a string 'type' and a 'value'");
    }
    out.push_back({c["name"].get<std::string>(), c["type"].get<std::string>(), c["value"]});
  }
  return out;
}

Result<Sample> Sample::from_json(const IdlType& type, const CdrCase& c) {
  Sample s(type.descriptor);
  SLICT_RETURN_IF_ERROR(guarded(c, [&](const In& in) { type.fill(in.j(), in.path(), s.data_.get()); }));
  return s;
}

Result<msgs::PointCloud2Msg> pointcloud2_from_json(const CdrCase& c) {
  msgs::PointCloud2Msg m;
  SLICT_RETURN_IF_ERROR(guarded(c, [&](const In& in) {
    Obj o(in);
    read(o.at("header"), m.header);
    read(o.at("height"), m.height);
    read(o.at("width"), m.width);
    read(o.at("fields"), m.fields);
    read(o.at("is_bigendian"), m.is_bigendian);
    read(o.at("point_step"), m.point_step);
    read(o.at("row_step"), m.row_step);
    read(o.at("data"), m.data);
    read(o.at("is_dense"), m.is_dense);
    o.end();
  }));
  return m;
}

Result<msgs::ImuMsg> imu_from_json(const CdrCase& c) {
  msgs::ImuMsg m;
  SLICT_RETURN_IF_ERROR(guarded(c, [&](const In& in) {
    Obj o(in);
    read(o.at("header"), m.header);
    read_xyzw(o.at("orientation"), m.orientation);
    read(o.at("orientation_covariance"), m.orientation_covariance);
    read_xyz(o.at("angular_velocity"), m.angular_velocity);
    read(o.at("angular_velocity_covariance"), m.angular_velocity_covariance);
    read_xyz(o.at("linear_acceleration"), m.linear_acceleration);
    read(o.at("linear_acceleration_covariance"), m.linear_acceleration_covariance);
    o.end();
  }));
  return m;
}

}  // namespace slict::interop
