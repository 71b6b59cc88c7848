// Snapshot and rebuild: the same nodes and answers; inconsistent snapshots are rejected by name.
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {
namespace {

SurfelMap sample_map() {
  std::mt19937 rng(30);
  SurfelMapOptions o;
  o.keep_leaves = true;
  auto m = SurfelMap::create(o);
  EXPECT_TRUE(m.ok());
  SurfelMap map = std::move(m).value();
  for (uint64_t id = 0; id < 2; ++id) {
    const Pose T(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3 * double(id), 0, 0));
    EXPECT_TRUE(map.insert_keyframe(test::keyframe(id, T, test::cloud_of(test::plane_points(rng, 3000, 3, 2.0, 0.01)))).ok());
  }
  return map;
}

TEST(Snapshot, RebuildsTheSameMap) {
  const SurfelMap map = sample_map();
  const MapSnapshot snap = map.snapshot();
  EXPECT_EQ(snap.keyframes.size(), 2u);
  auto rebuilt = SurfelMap::from_snapshot(snap);
  ASSERT_TRUE(rebuilt.ok()) << rebuilt.error().to_string();
  const auto a = test::nodes_of(map), b = test::nodes_of(*rebuilt);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, v] : a) {
    const auto it = b.find(key);
    ASSERT_NE(it, b.end());
    EXPECT_EQ(it->second.moments.n, v.moments.n);
    EXPECT_EQ(it->second.moments.s, v.moments.s);
    EXPECT_EQ(it->second.moments.c, v.moments.c);
  }
  // The keyframe bookkeeping continues: removing both keyframes empties the rebuilt map.
  ASSERT_TRUE(rebuilt->remove_keyframe(0).ok());
  ASSERT_TRUE(rebuilt->remove_keyframe(1).ok());
  EXPECT_TRUE(test::nodes_of(*rebuilt).empty());
}

TEST(Snapshot, RejectsInconsistentSnapshots) {
  const MapSnapshot good = sample_map().snapshot();
  const auto expect_error = [](const MapSnapshot& s, const std::string& needle) {
    auto r = SurfelMap::from_snapshot(s);
    ASSERT_FALSE(r.ok()) << "accepted: " << needle;
    EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  };
  MapSnapshot s = good;
  s.nodes.push_back(s.nodes.back());
  expect_error(s, "appears twice");
  s = good;
  s.nodes.erase(s.nodes.begin());  // the first node is a coarsest one: its children lose their parent
  expect_error(s, "has no parent");
  s = good;
  s.nodes.back().moments.n += 1;  // a finest node: its parent's count no longer adds up
  expect_error(s, "children hold");
  s = good;
  s.nodes[3].moments.c(0, 0) = std::nan("");
  expect_error(s, "non-finite");
  s = good;
  s.nodes[2].key.depth = 9;
  expect_error(s, "depth outside");
  s = good;
  s.keyframes.pop_back();
  expect_error(s, "finite points");
  s = good;
  s.depth_max = 0;
  EXPECT_FALSE(SurfelMap::from_snapshot(s).ok());
}

}  // namespace
}  // namespace slict::mapping
