#pragma once
// The message content of the CDR equality test, read from tests/fixtures/ros2_interfaces/cdr_cases.json
// (the one source both serialisers read): each case names a ROS 2 type ("sensor_msgs/msg/Imu",
// "slict_msgs/srv/GetMapStats_Request") and its value. Here a value becomes an idlc-generated sample (C
// struct, Cyclone's serialiser) or, for PointCloud2 and Imu, slict's own message struct (hand CDR). A value
// must hold every field of its type, each of the right kind and range; an error names the case and field.
#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slict/interfaces/status.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::interop {

struct CdrCase {
  std::string name;
  std::string type;  // the ROS 2 name, "pkg/msg/Name" or "pkg/srv/Name_Request"
  nlohmann::json value;
};

Result<std::vector<CdrCase>> load_cases(const std::string& path);

/// One idlc-generated type: its topic descriptor and how a JSON value fills its C struct.
struct IdlType {
  const dds_topic_descriptor_t* descriptor;
  /// Fills `sample` from `value`; throws std::runtime_error naming the field (`path` first) on bad content.
  void (*fill)(const nlohmann::json& value, const std::string& path, void* sample);
  /// The ROS 2 name of the DDS type name: "sensor_msgs::msg::dds_::Imu_" -> "sensor_msgs/msg/Imu".
  std::string ros_type() const;
};

/// Every type of interfaces/idl, one entry each (a new IDL type is one more entry).
const std::vector<IdlType>& idl_types();
const IdlType* find_idl_type(const std::string& ros_type);

/// An idlc sample allocated for its descriptor and freed with it (dds_sample_free, contents included).
class Sample {
 public:
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&&) = default;
  Sample& operator=(Sample&&) = default;
  ~Sample() = default;
  static Result<Sample> from_json(const IdlType& type, const CdrCase& c);
  const void* get() const { return data_.get(); }

 private:
  struct Free {
    const dds_topic_descriptor_t* descriptor;
    void operator()(void* p) const { dds_sample_free(p, descriptor, DDS_FREE_ALL); }
  };
  explicit Sample(const dds_topic_descriptor_t* d) : data_(dds_alloc(d->m_size), Free{d}) {}
  std::unique_ptr<void, Free> data_;
};

/// slict's own structs (interfaces/msgs) from a case of sensor_msgs/msg/PointCloud2 or Imu.
Result<msgs::PointCloud2Msg> pointcloud2_from_json(const CdrCase& c);
Result<msgs::ImuMsg> imu_from_json(const CdrCase& c);

}  // namespace slict::interop
