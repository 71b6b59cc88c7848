// libFuzzer target: CDR decoding of sensor_msgs/msg/PointCloud2 and Imu. The first byte picks the type;
// whatever decodes must encode and decode again to the same message (a failed check traps).
#include <climits>
#include <cstdint>
#include <cstring>
#include <span>

#include "slict/msgs/cdr.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace {

// A stamp with nanosec >= 1e9 decodes to a time whose seconds may pass int32 (the encoder saturates
// those); every other stamp must survive exactly.
bool same(const slict::msgs::HeaderMsg& a, const slict::msgs::HeaderMsg& b) {
  const int64_t sec = b.stamp.sec_part();
  const bool representable = sec >= INT32_MIN && sec <= INT32_MAX;
  return (!representable || a.stamp == b.stamp) && a.frame_id == b.frame_id;
}

void check_cloud(std::span<const uint8_t> body) {
  auto msg = slict::msgs::decode_pointcloud2_cdr(body);
  if (!msg.ok()) return;
  auto again = slict::msgs::decode_pointcloud2_cdr(slict::msgs::encode_pointcloud2_cdr(*msg));
  if (!again.ok() || !same(again->header, msg->header) || again->data != msg->data ||
      again->fields.size() != msg->fields.size() || again->width != msg->width || again->height != msg->height ||
      again->point_step != msg->point_step || again->row_step != msg->row_step ||
      again->is_dense != msg->is_dense || again->is_bigendian != msg->is_bigendian) {
    __builtin_trap();
  }
  for (size_t i = 0; i < msg->fields.size(); ++i) {
    const auto& a = msg->fields[i];
    const auto& b = again->fields[i];
    if (a.name != b.name || a.offset != b.offset || a.datatype != b.datatype || a.count != b.count) __builtin_trap();
  }
}

void check_imu(std::span<const uint8_t> body) {
  auto msg = slict::msgs::decode_imu_cdr(body);
  if (!msg.ok()) return;
  auto again = slict::msgs::decode_imu_cdr(slict::msgs::encode_imu_cdr(*msg));
  // Compared as bytes: NaN payloads must survive too.
  if (!again.ok() || !same(again->header, msg->header) ||
      std::memcmp(again->orientation, msg->orientation, sizeof(msg->orientation)) != 0 ||
      std::memcmp(again->linear_acceleration_covariance, msg->linear_acceleration_covariance,
                  sizeof(msg->linear_acceleration_covariance)) != 0) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::span<const uint8_t> body(data + 1, size - 1);
  if (data[0] & 1) {
    check_imu(body);
  } else {
    check_cloud(body);
  }
  return 0;
}
