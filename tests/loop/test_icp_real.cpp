// ICP on the real Velodyne HDL-32E pair of ../shared/data/registration (same scans as PLY and PCD)
// against both reference transforms (small_gicp and fast_gicp): within 5 cm and 1 deg of each, from an
// identity initial guess (the scans are ~0.49 m apart). Registered only when SLICT_DATA_DIR is set.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "registration_data.hpp"
#include "sim_scene.hpp"
#include "slict/loop/icp.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::loop {
namespace {

const std::string kDir = std::string(SLICT_DATA_DIR) + "/registration/";

Result<Points> read_points(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const PointCloud cloud, mapping::read_point_cloud(path));
  return to_points(cloud);
}

void register_and_compare(const Points& source, const Points& target, const char* label) {
  auto ref_small = test::read_matrix4(kDir + "small_gicp/T_target_source.txt");
  auto ref_fast = test::read_matrix4(kDir + "fast_gicp/relative.txt");
  ASSERT_TRUE(ref_small.ok() && ref_fast.ok());
  const IcpOptions options;
  auto built = IcpTarget::build(voxel_downsample(target, 0.1), options);
  ASSERT_TRUE(built.ok()) << built.error().message;
  auto result = register_point_to_plane(source, *built, Pose(), options);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_TRUE(result->converged) << result->message;
  for (const auto& [name, ref] : {std::pair{"small_gicp", *ref_small}, std::pair{"fast_gicp", *ref_fast}}) {
    const double dt = test::translation_error(result->T_target_source, ref);
    const double dr = test::rotation_error_deg(result->T_target_source, ref);
    std::printf("%s pair vs %s reference: %.4f m, %.4f deg (iterations %d, inliers %.3f, fitness %.4f m)\n", label,
                name, dt, dr, result->iterations, result->inlier_ratio, result->fitness);
    EXPECT_LT(dt, 0.05) << name;
    EXPECT_LT(dr, 1.0) << name;
  }
}

TEST(IcpReal, PlyPairMatchesBothReferences) {
  auto source = read_points(kDir + "small_gicp/source.ply");
  auto target = read_points(kDir + "small_gicp/target.ply");
  ASSERT_TRUE(source.ok()) << source.error().message;
  ASSERT_TRUE(target.ok()) << target.error().message;
  EXPECT_EQ(source->size(), 69792u);
  EXPECT_EQ(target->size(), 69088u);
  register_and_compare(*source, *target, "PLY");
}

TEST(IcpReal, PcdPairMatchesBothReferences) {
  auto source = read_points(kDir + "fast_gicp/251371071.pcd");
  auto target = read_points(kDir + "fast_gicp/251370668.pcd");
  ASSERT_TRUE(source.ok()) << source.error().message;
  ASSERT_TRUE(target.ok()) << target.error().message;
  EXPECT_EQ(source->size(), 69792u);
  EXPECT_EQ(target->size(), 69088u);
  register_and_compare(*source, *target, "PCD");
}

}  // namespace
}  // namespace slict::loop
