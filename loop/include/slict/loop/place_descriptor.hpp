#pragma once
// A place descriptor of one keyframe, in the manner of Scan Context (Kim and Kim, IROS 2018): the cloud,
// levelled (gravity along -z, yaw kept), is binned into rings (horizontal distance) x sectors (azimuth), and a
// cell holds the highest point in it (height above the body plus an offset, so that the ground counts; 0 when
// empty). A turn of the body about the vertical shifts the sectors, so comparing two descriptors over every
// column shift gives both their distance and the yaw between them. The ring key (each ring's share of occupied
// cells) does not change with yaw and ranks a large map cheaply before the full comparison.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/loop/cloud_ops.hpp"

namespace slict::loop {

struct PlaceDescriptorParams {
  int rings = 20;
  int sectors = 60;
  double max_radius = 50.0;    // m
  double height_offset = 3.0;  // m
};

struct PlaceDescriptor {
  Eigen::MatrixXd cells;     // rings x sectors
  Eigen::VectorXd ring_key;  // per ring: occupied cells / sectors
};

/// The yaw of R = Rz(yaw) R_tilt, R_tilt having no turn about z: the heading of the body x axis (rad).
double yaw_of(const Eigen::Quaterniond& q);
/// R_tilt = Rz(-yaw_of(q)) R: the roll and pitch part that levels a body-frame cloud.
Eigen::Quaterniond tilt_of(const Eigen::Quaterniond& q);

/// The descriptor of `points_level`, a cloud in a levelled body frame (z up, origin at the body).
PlaceDescriptor make_place_descriptor(const Points& points_level, const PlaceDescriptorParams& params);

/// One alignment of a query descriptor to a map descriptor: query sector j lies over map sector
/// (j + shift) mod sectors, i.e. the query's levelled frame is turned by yaw = shift * 2 pi / sectors
/// (counter-clockwise about z) in the map keyframe's levelled frame.
struct DescriptorMatch {
  double distance = 1.0;  // mean of (1 - cosine similarity) over the columns occupied in both; 1 when none
  int shift = 0;
  double yaw = 0.0;       // rad, in [0, 2 pi)
};

/// Distance of the ring keys (Euclidean, per ring).
double ring_key_distance(const PlaceDescriptor& a, const PlaceDescriptor& b);

/// The `count` best shifts (lowest distance first, ties by smaller shift), each at least `min_separation`
/// sectors (circularly) from those before it.
std::vector<DescriptorMatch> best_alignments(const PlaceDescriptor& query, const PlaceDescriptor& map, int count,
                                             int min_separation);

}  // namespace slict::loop
