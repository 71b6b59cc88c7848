#pragma once
// The map server's query services (internal to slict_map_server_node): /slict/query_surfels, /slict/associate
// and /slict/get_region in the ROS 2 service layout. Each request is answered with map_query.hpp's functions
// on the executor thread that also inserts keyframes and applies corrections, so every answer is taken from
// the map between two changes (no torn reads, no lock, no copy), and names that state (map version, keyframe
// count). A bad request gets success = false and a message naming the problem.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "slict/dds/executor.hpp"
#include "slict/dds/participant.hpp"
#include "slict/dds/types.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/msgs/ros_msgs.hpp"
#include "slict/mapping/map_query.hpp"

namespace slict::mapping::detail {

/// The map and which state of it this is.
struct MapState {
  const SurfelMap* map = nullptr;
  uint64_t version = 0;
  uint64_t keyframes = 0;
};

/// The layout of rt/slict/map and of get_region: x y z normal_x normal_y normal_z planarity (float32),
/// count (uint32), depth (uint8); frame "map".
msgs::PointCloud2Msg surfel_cloud(std::span<const Surfel> surfels, Time stamp);

/// The answer to one request, from the map state `s`: `reply` gets the response (its sequences and strings
/// live while it runs), success = false with a message naming what is wrong in the request. Every request
/// that decodes gets exactly one reply.
void answer_query(const MapState& s, const dds::QuerySurfelsRequestDds& req,
                  const std::function<void(dds::QuerySurfelsResponseDds&)>& reply);
void answer_associate(const MapState& s, const dds::AssociateRequestDds& req,
                      const std::function<void(dds::AssociateResponseDds&)>& reply);
void answer_region(const MapState& s, const dds::GetRegionRequestDds& req,
                   const std::function<void(dds::GetRegionResponseDds&)>& reply);

class MapServices {
 public:
  /// `state` gives the map as it is now; `answered` is called for each request just before its reply is sent
  /// (the state it was taken from and whether the request was good).
  static Result<std::unique_ptr<MapServices>> create(const dds::Participant& p, dds::Executor& executor,
                                                     const std::string& ns, std::function<MapState()> state,
                                                     std::function<void(const MapState&, bool ok)> answered);
  ~MapServices();

 private:
  struct Impl;
  explicit MapServices(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::mapping::detail
