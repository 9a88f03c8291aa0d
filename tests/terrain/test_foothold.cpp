// Foothold refinement: the plane of the map under one contact patch.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/config_errors.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/terrain/foothold.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

// 1 x 0.6 m at 1 cm: a flat top at 0.15 m for y < 0.3, beside it a top rolled by 6 deg that
// meets it at the seam (a shallow crease, as between cinder blocks of a random course).
Heightmap creaseMap() {
  Heightmap map = Heightmap::allocate(GridGeometry::covering(0.0, 1.0, 0.0, 0.6, 0.01));
  const double slope = std::tan(degToRad(6.0));
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      map.height(r, c) = static_cast<float>(p.y() < 0.3 ? 0.15 : 0.15 + slope * (p.y() - 0.3));
    }
  return map;
}

Footstep step(double x, double y, double z, double yaw, const Eigen::Vector3d& normal) {
  Footstep f;
  f.position = {x, y, z};
  f.yaw_rad = yaw;
  f.normal = normal.normalized();
  return f;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

}  // namespace

TEST(Foothold, TakesThePlaneUnderThePatchNotTheMergedOne) {
  const Heightmap map = creaseMap();
  const FootConfig foot;
  // Planned with a plane averaged over both faces (3 deg of roll, 1 cm high).
  const Eigen::Vector3d merged(0.0, -std::sin(degToRad(3.0)), std::cos(degToRad(3.0)));
  const Footstep flat = refineFoothold(map, step(0.5, 0.15, 0.16, 0.2, merged), foot);
  EXPECT_LT(angleDeg(flat.normal, Eigen::Vector3d::UnitZ()), 0.05);
  EXPECT_NEAR(flat.position.z(), 0.15, 1e-4);
  // On the rolled face the local normal is that face's.
  const Footstep rolled = refineFoothold(map, step(0.5, 0.45, 0.16, 0.0, merged), foot);
  const Eigen::Vector3d face(0.0, -std::sin(degToRad(6.0)), std::cos(degToRad(6.0)));
  EXPECT_LT(angleDeg(rolled.normal, face), 0.05);
  EXPECT_NEAR(rolled.position.z(), 0.15 + std::tan(degToRad(6.0)) * 0.15, 1e-3);
  // x, y, yaw and the region never change.
  Footstep planned = step(0.5, 0.15, 0.16, 0.2, merged);
  planned.region_id = 7;
  planned.side = Side::Right;
  const Footstep r = refineFoothold(map, planned, foot);
  EXPECT_EQ(r.region_id, 7);
  EXPECT_EQ(r.side, Side::Right);
  EXPECT_EQ(r.position.head<2>(), planned.position.head<2>());
  EXPECT_EQ(r.yaw_rad, planned.yaw_rad);
}

TEST(Foothold, KeepsThePlannedStepWhereTheMapCannotSay) {
  Heightmap map = creaseMap();
  const FootConfig foot;
  const Footstep planned = step(0.5, 0.15, 0.151, 0.0, Eigen::Vector3d(0.01, 0.0, 1.0));
  // A patch straddling the crease is not one plane (RMS above the limit).
  const Footstep straddle = step(0.5, 0.31, 0.151, kPi / 2, Eigen::Vector3d(0.0, -0.05, 1.0));
  FootholdFitOptions strict;
  strict.max_residual_m = 0.001;
  EXPECT_FALSE(fitFoothold(map, straddle, foot, strict));
  EXPECT_EQ(refineFoothold(map, straddle, foot, strict).normal, straddle.normal);
  // Mostly unknown under the patch.
  Heightmap holes = map;
  for (int r = 0; r < holes.geometry.rows; ++r)
    for (int c = 0; c < holes.geometry.cols; ++c)
      if ((r + c) % 4 != 0) holes.height(r, c) = std::numeric_limits<float>::quiet_NaN();
  const auto sparse = fitFoothold(holes, planned, foot);
  EXPECT_FALSE(sparse);
  EXPECT_EQ(refineFoothold(holes, planned, foot).position.z(), planned.position.z());
  // Half off the map.
  EXPECT_FALSE(fitFoothold(map, step(0.99, 0.15, 0.15, 0.0, Eigen::Vector3d::UnitZ()), foot));
  // A local plane much further from the planned one than max_tilt_change_deg is not trusted.
  const Footstep steep = step(0.5, 0.15, 0.15, 0.0, Eigen::Vector3d(std::sin(degToRad(10.0)), 0.0, std::cos(degToRad(10.0))));
  EXPECT_TRUE(fitFoothold(map, steep, foot));
  EXPECT_EQ(refineFoothold(map, steep, foot).normal, steep.normal);
  // Nor one far above or below the planned height.
  const Footstep high = step(0.5, 0.15, 0.19, 0.0, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(refineFoothold(map, high, foot).position.z(), 0.19);
  // Non-finite steps and empty maps give no fit, not a crash.
  EXPECT_FALSE(fitFoothold(map, step(std::nan(""), 0.1, 0.1, 0.0, Eigen::Vector3d::UnitZ()), foot));
  EXPECT_FALSE(fitFoothold(Heightmap{}, planned, foot));
}

TEST(Foothold, NoiseOnAFusedTopLeavesTheNormalWithinHalfADegree) {
  // 3 mm of height noise per cell (a fused top seen from a few steps away).
  Heightmap map = creaseMap();
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) map.height(r, c) += noise(rng);
  const auto fit = fitFoothold(map, step(0.5, 0.15, 0.15, 0.3, Eigen::Vector3d::UnitZ()), FootConfig{});
  ASSERT_TRUE(fit);
  EXPECT_LT(angleDeg(fit->plane.normal, Eigen::Vector3d::UnitZ()), 0.5);
  EXPECT_NEAR(fit->height_m, 0.15, 0.002);
  EXPECT_GT(fit->cells, 200);
  EXPECT_NEAR(fit->rms_residual_m, 0.003, 0.001);
}

TEST(Foothold, OptionsOutOfRangeAreConfigErrors) {
  FootholdFitOptions o;
  o.min_known_fraction = 0.0;
  test::expectConfigErrorNaming(o, "min_known_fraction");
  o = {};
  o.max_residual_m = -1.0;
  test::expectConfigErrorNaming(o, "max_residual_m");
  o = {};
  o.max_tilt_change_deg = 95.0;
  test::expectConfigErrorNaming(o, "max_tilt_change_deg");
  o = {};
  o.max_height_change_m = std::nan("");
  test::expectConfigErrorNaming(o, "max_height_change_m");
  TerrainConfig t;
  t.foothold.max_residual_m = 0.0;
  test::expectConfigErrorNaming(t, "terrain.foothold.max_residual_m");
}
