// OpenVDB export of one depth of the surfel map. OpenVDB stays in this file (ARCHITECTURE.md).
#include <openvdb/openvdb.h>

#include <limits>

#include "slict/mapping/map_export.hpp"

namespace slict::mapping {

namespace {

bool fits_int32(const VoxelKey& k) {
  constexpr int64_t lo = std::numeric_limits<int32_t>::min(), hi = std::numeric_limits<int32_t>::max();
  return k.x >= lo && k.x <= hi && k.y >= lo && k.y <= hi && k.z >= lo && k.z <= hi;
}

template <class GridT>
typename GridT::Ptr make_grid(const char* name, const openvdb::math::Transform::Ptr& xform,
                              openvdb::GridClass cls = openvdb::GRID_UNKNOWN) {
  auto g = GridT::create();
  g->setName(name);
  g->setTransform(xform);
  g->setGridClass(cls);
  return g;
}

}  // namespace

Status write_vdb(const SurfelMap& map, const std::string& path, int depth) {
  const SurfelMapOptions& o = map.options();
  if (depth < o.depth_min() || depth > o.depth_max) {
    return make_error(ErrorCode::kInvalidArgument, "vdb depth " + std::to_string(depth) + " is not a stored depth [" +
                                                       std::to_string(o.depth_min()) + ", " + std::to_string(o.depth_max) + "]");
  }
  openvdb::initialize();
  const double edge = voxel_edge(o.leaf_size, depth);
  // Index (x, y, z) is the node key; VDB puts a voxel's centre at index * size, ours is at (key + 1/2) size.
  auto xform = openvdb::math::Transform::createLinearTransform(edge);
  xform->postTranslate(openvdb::Vec3d(0.5 * edge));
  auto count = make_grid<openvdb::FloatGrid>("count", xform);
  auto density = make_grid<openvdb::FloatGrid>("density", xform, openvdb::GRID_FOG_VOLUME);
  auto planarity = make_grid<openvdb::FloatGrid>("planarity", xform);
  auto normal = make_grid<openvdb::Vec3SGrid>("normal", xform);
  normal->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
  auto mean = make_grid<openvdb::Vec3SGrid>("mean_offset", xform);
  auto ac = count->getAccessor();
  auto ad = density->getAccessor();
  auto ap = planarity->getAccessor();
  auto an = normal->getAccessor();
  auto am = mean->getAccessor();
  const double volume = edge * edge * edge;
  Status status;
  map.for_each_node([&](const NodeView& v) {
    if (v.key.depth != depth || !status) return;
    if (!fits_int32(v.key)) {
      status = make_error(ErrorCode::kUnsupported, "node key (" + std::to_string(v.key.x) + ", " + std::to_string(v.key.y) +
                                                       ", " + std::to_string(v.key.z) + ") does not fit VDB's 32-bit coordinates");
      return;
    }
    const openvdb::Coord c(static_cast<int32_t>(v.key.x), static_cast<int32_t>(v.key.y), static_cast<int32_t>(v.key.z));
    const Surfel s = v.surfel();
    ac.setValue(c, static_cast<float>(v.moments.n));
    ad.setValue(c, static_cast<float>(v.moments.n / volume));
    ap.setValue(c, static_cast<float>(s.planarity));
    an.setValue(c, openvdb::Vec3s(static_cast<float>(s.normal.x()), static_cast<float>(s.normal.y()),
                                  static_cast<float>(s.normal.z())));
    const Eigen::Vector3d off = s.mean - v.centre;
    am.setValue(c, openvdb::Vec3s(static_cast<float>(off.x()), static_cast<float>(off.y()), static_cast<float>(off.z())));
  });
  if (!status) return status;
  openvdb::GridPtrVec grids{count, density, planarity, normal, mean};
  openvdb::MetaMap meta;
  meta.insertMeta("slict_leaf_size", openvdb::DoubleMetadata(o.leaf_size));
  meta.insertMeta("slict_depth", openvdb::Int32Metadata(depth));
  try {
    openvdb::io::File file(path);
    file.write(grids, meta);
    file.close();
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kIo, path + ": " + e.what());
  }
  return ok_status();
}

}  // namespace slict::mapping
