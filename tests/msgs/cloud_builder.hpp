#pragma once
// Builds PointCloud2 messages field by field, in either byte order, independently of make_pointcloud2
// (test fixture for the decoder's known-answer tests).
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "slict/msgs/cloud_decode.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::msgs::testing {

class CloudBuilder {
 public:
  /// Adds a field at `offset` (point_step grows to cover it unless set later).
  CloudBuilder& field(const std::string& name, uint8_t type, uint32_t offset) {
    msg_.fields.push_back(PointFieldMsg{name, offset, type, 1});
    return *this;
  }
  CloudBuilder& point_step(uint32_t step) {
    msg_.point_step = step;
    return *this;
  }
  CloudBuilder& big_endian(bool b = true) {
    msg_.is_bigendian = b;
    return *this;
  }
  CloudBuilder& stamp(Time t) {
    msg_.header.stamp = t;
    return *this;
  }
  /// One point: a value for each field, in the order the fields were added.
  CloudBuilder& point(const std::vector<double>& values) {
    points_.push_back(values);
    return *this;
  }
  /// Organised: `height` rows (the points must fill them).
  CloudBuilder& rows(uint32_t height) {
    height_ = height;
    return *this;
  }

  PointCloud2Msg build() const {
    PointCloud2Msg m = msg_;
    m.header.frame_id = "lidar";
    m.height = height_;
    m.width = static_cast<uint32_t>(points_.size() / height_);
    m.row_step = m.width * m.point_step;
    m.data.assign(size_t{m.row_step} * m.height, 0);
    for (size_t i = 0; i < points_.size(); ++i) {
      for (size_t f = 0; f < m.fields.size() && f < points_[i].size(); ++f) {
        // A field reaching past point_step (a bad layout the decoder must refuse) has no bytes to write.
        if (size_t{m.fields[f].offset} + datatype_size(m.fields[f].datatype) > m.point_step) continue;
        write(m.data.data() + i * m.point_step + m.fields[f].offset, m.fields[f].datatype, points_[i][f], m.is_bigendian);
      }
    }
    return m;
  }

 private:
  template <class T>
  static void put(uint8_t* p, T v, bool big) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) p[i] = big ? b[sizeof(T) - 1 - i] : b[i];  // host is little-endian
  }
  static void write(uint8_t* p, uint8_t type, double v, bool big) {
    switch (type) {
      case PointFieldMsg::kInt8: put(p, static_cast<int8_t>(v), big); break;
      case PointFieldMsg::kUint8: put(p, static_cast<uint8_t>(v), big); break;
      case PointFieldMsg::kInt16: put(p, static_cast<int16_t>(v), big); break;
      case PointFieldMsg::kUint16: put(p, static_cast<uint16_t>(v), big); break;
      case PointFieldMsg::kInt32: put(p, static_cast<int32_t>(v), big); break;
      case PointFieldMsg::kUint32: put(p, static_cast<uint32_t>(v), big); break;
      case PointFieldMsg::kFloat32: put(p, static_cast<float>(v), big); break;
      case PointFieldMsg::kFloat64: put(p, v, big); break;
      default: break;
    }
  }

  PointCloud2Msg msg_;
  std::vector<std::vector<double>> points_;
  uint32_t height_ = 1;
};

/// x y z float32 at 0 4 8 plus the given extra fields; point_step 32.
inline CloudBuilder xyz_builder() {
  CloudBuilder b;
  b.field("x", PointFieldMsg::kFloat32, 0).field("y", PointFieldMsg::kFloat32, 4).field("z", PointFieldMsg::kFloat32, 8);
  b.point_step(32);
  return b;
}

}  // namespace slict::msgs::testing
