#pragma once
// The map the map service targets answer from (fuzz_map_requests, and slict_fuzz_seeds for the replies'
// seeds): a ground plane and a wall, one keyframe, depths 0 to 3, small server limits.
#include <memory>

#include "slict/mapping/surfel_map.hpp"

namespace slict::fuzz {

inline const mapping::SurfelMap& small_map() {
  static const mapping::SurfelMap* map = [] {
    mapping::SurfelMapOptions o;
    o.leaf_size = 0.2;
    o.depth_max = 3;
    o.association.depth_max = 3;
    o.server.max_points = 256;
    o.server.max_surfels = 2000;
    auto m = mapping::SurfelMap::create(o);
    if (!m.ok()) __builtin_trap();
    auto cloud = std::make_shared<PointCloud>();
    for (int i = 0; i < 40; ++i) {
      for (int j = 0; j < 40; ++j) {
        Point ground;
        ground.x = -4.0f + 0.2f * static_cast<float>(i);
        ground.y = -4.0f + 0.2f * static_cast<float>(j);
        ground.z = -1.5f + 0.003f * static_cast<float>((i * 7 + j * 3) % 5);
        cloud->points.push_back(ground);
        Point wall = ground;
        wall.x = 3.0f + 0.002f * static_cast<float>((i + j) % 3);
        wall.z = 0.1f * static_cast<float>(j) - 1.5f;
        cloud->points.push_back(wall);
      }
    }
    Keyframe kf;
    kf.cloud_body = cloud;
    if (!m->insert_keyframe(kf).ok()) __builtin_trap();
    return new mapping::SurfelMap(std::move(*m));
  }();
  return *map;
}

}  // namespace slict::fuzz
