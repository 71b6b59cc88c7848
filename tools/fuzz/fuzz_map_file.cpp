// libFuzzer target: load_map() (the native map file, mapping/io map_file) on arbitrary bytes, held in a
// memfd and opened by path. The file ends in a CRC-32 that random bytes almost never match, so when the
// first input byte is odd the rest gets its correct CRC appended: the fuzzer then reaches the parser and
// the snapshot checks behind it. A map that loads must then work: its snapshot rebuilds, it saves and
// loads again to the same nodes, it answers queries (the tree query equal to the exhaustive one), and
// every keyframe can be removed or is refused with an error. A broken check traps.
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <tuple>
#include <vector>

#include "fuzz_input.hpp"
#include "slict/mapping/map_file.hpp"

namespace {

using slict::mapping::AssociationOptions;
using slict::mapping::SurfelMap;
using slict::mapping::SurfelMatch;

/// The association options the map's depth allows (they are the caller's, not the file's): D_max is at
/// most the stored depth, read from the header (bytes 20..23) when it is there.
AssociationOptions association_for(const std::vector<uint8_t>& file) {
  AssociationOptions o;
  if (file.size() >= 24) {
    int32_t depth = 0;
    std::memcpy(&depth, file.data() + 20, 4);
    if (depth >= 1 && depth < o.depth_max) o.depth_max = depth;
  }
  return o;
}

size_t node_count(const SurfelMap& map) {
  size_t n = 0;
  for (const auto& level : map.stats().levels) n += level.nodes;
  return n;
}

/// The same surfels, in any order (the tree query and the exhaustive one visit nodes differently).
bool same_matches(std::vector<SurfelMatch> a, std::vector<SurfelMatch> b) {
  const auto by_key = [](const SurfelMatch& m, const SurfelMatch& n) {
    return std::tie(m.voxel.depth, m.voxel.x, m.voxel.y, m.voxel.z) < std::tie(n.voxel.depth, n.voxel.x, n.voxel.y, n.voxel.z);
  };
  std::sort(a.begin(), a.end(), by_key);
  std::sort(b.begin(), b.end(), by_key);
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!(a[i].voxel == b[i].voxel) || a[i].count != b[i].count) return false;
  }
  return true;
}

/// Queries at the centres of the first few nodes, keeping every passing surfel.
void check_queries(const SurfelMap& map, const AssociationOptions& o) {
  std::vector<Eigen::Vector3d> at;
  map.for_each_node([&](const slict::mapping::NodeView& v) {
    if (at.size() < 8) at.push_back(v.centre);
  });
  std::vector<SurfelMatch> tree, all;
  for (const Eigen::Vector3d& p : at) {
    tree.clear();
    all.clear();
    map.associate(p, 1.0, o, tree);
    map.associate_exhaustive(p, 1.0, o, all);
    if (!same_matches(tree, all)) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::vector<uint8_t> file(data + 1, data + size);
  if (data[0] & 1) {
    const auto crc = static_cast<uint32_t>(crc32_z(crc32_z(0, nullptr, 0), file.data(), file.size()));
    const auto* c = reinterpret_cast<const uint8_t*>(&crc);
    file.insert(file.end(), c, c + 4);
  }
  static slict::fuzz::MemFile input("fuzz_map_file");
  const auto path = input.store(file.data(), file.size());
  if (!path) return 0;
  const AssociationOptions o = association_for(file);
  auto map = slict::mapping::load_map(*path, o);
  if (!map.ok()) return 0;

  const size_t nodes = node_count(*map);
  if (!SurfelMap::from_snapshot(map->snapshot(), o).ok()) __builtin_trap();
  static slict::fuzz::MemFile saved("fuzz_map_file_saved");
  if (saved.store(nullptr, 0) && slict::mapping::save_map(*map, saved.path()).ok()) {
    auto again = slict::mapping::load_map(saved.path(), o);
    if (!again.ok() || node_count(*again) != nodes) __builtin_trap();
  }
  check_queries(*map, o);
  for (const uint64_t id : map->keyframe_ids()) (void)map->remove_keyframe(id);
  check_queries(*map, o);
  return 0;
}
