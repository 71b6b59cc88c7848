#pragma once
// Building blocks of decode_cloud() and make_pointcloud2(), for other point readers that must keep their
// rules (tools/io's KITTI scans): typed reads and writes of PointCloud2 field values in either byte
// order, and the drop rule of decode_cloud. Namespace detail: not an API for components.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "slict/interfaces/types.hpp"
#include "slict/msgs/cloud_decode.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::msgs::detail {

inline bool is_integer_type(uint8_t t) { return t >= PointFieldMsg::kInt8 && t <= PointFieldMsg::kUint32; }
inline bool is_float_type(uint8_t t) { return t == PointFieldMsg::kFloat32 || t == PointFieldMsg::kFloat64; }

/// Whether bytes of a message with `is_bigendian` must be reversed on this machine.
inline bool needs_swap(bool is_bigendian) { return is_bigendian != (std::endian::native == std::endian::big); }

template <class T>
T load(const uint8_t* p, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store(uint8_t* p, T v, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (swap) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  std::memcpy(p, b, sizeof(T));
}

/// One field of a point: where it is and how to read its first element.
struct FieldAccess {
  std::string name;
  uint32_t offset = 0;
  uint8_t type = 0;
  bool swap = false;

  double read_double(const uint8_t* point) const {
    const uint8_t* p = point + offset;
    switch (type) {
      case PointFieldMsg::kInt8: return static_cast<double>(load<int8_t>(p, false));
      case PointFieldMsg::kUint8: return static_cast<double>(load<uint8_t>(p, false));
      case PointFieldMsg::kInt16: return static_cast<double>(load<int16_t>(p, swap));
      case PointFieldMsg::kUint16: return static_cast<double>(load<uint16_t>(p, swap));
      case PointFieldMsg::kInt32: return static_cast<double>(load<int32_t>(p, swap));
      case PointFieldMsg::kUint32: return static_cast<double>(load<uint32_t>(p, swap));
      case PointFieldMsg::kFloat32: return static_cast<double>(load<float>(p, swap));
      case PointFieldMsg::kFloat64: return load<double>(p, swap);
      default: return std::numeric_limits<double>::quiet_NaN();
    }
  }
  /// Integer types only (every PointField integer type fits int64 exactly).
  int64_t read_int64(const uint8_t* point) const {
    const uint8_t* p = point + offset;
    switch (type) {
      case PointFieldMsg::kInt8: return load<int8_t>(p, false);
      case PointFieldMsg::kUint8: return load<uint8_t>(p, false);
      case PointFieldMsg::kInt16: return load<int16_t>(p, swap);
      case PointFieldMsg::kUint16: return load<uint16_t>(p, swap);
      case PointFieldMsg::kInt32: return load<int32_t>(p, swap);
      case PointFieldMsg::kUint32: return load<uint32_t>(p, swap);
      default: return 0;
    }
  }
};

/// Why a point is dropped, in the order decode_cloud checks (cloud_decode.hpp).
enum class Verdict { kKeep, kNan, kZero, kRange };

inline Verdict classify_point(double x, double y, double z, double min_range2, double max_range2) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return Verdict::kNan;
  if (x == 0 && y == 0 && z == 0) return Verdict::kZero;
  const double r2 = x * x + y * y + z * z;
  if (r2 < min_range2 || r2 > max_range2) return Verdict::kRange;
  return Verdict::kKeep;
}

/// Fills time_min, time_max and rings of `stats` from the kept points.
void finish_point_stats(const std::vector<Point>& points, CloudDecodeStats& stats);

/// Writes `v` as `type` (integers round to nearest and clamp to the type's range; NaN becomes 0).
void write_value(uint8_t* p, uint8_t type, double v, bool swap);

/// The first field named `name`, or nullptr.
const PointFieldMsg* find_field(const std::vector<PointFieldMsg>& fields, const std::string& name);

}  // namespace slict::msgs::detail
