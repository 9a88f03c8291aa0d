#include <cmath>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/footstep.hpp"
#include "footfall/core/heightmap.hpp"
#include "footfall/core/region.hpp"

using namespace footfall;

TEST(Heightmap, GeometryCellsAndCentres) {
  const auto g = GridGeometry::covering(-1.0, 1.0, 0.0, 0.5, 0.1);
  EXPECT_EQ(g.cols, 20);
  EXPECT_EQ(g.rows, 5);
  EXPECT_TRUE(g.cellCenter(0, 0).isApprox(Eigen::Vector2d(-0.95, 0.05)));
  const auto cell = g.cellAt(0.05, 0.42);
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->x(), 4);   // row (y)
  EXPECT_EQ(cell->y(), 10);  // col (x)
  EXPECT_FALSE(g.cellAt(1.01, 0.2));
  EXPECT_FALSE(g.cellAt(NAN, 0.2));
  EXPECT_THROW(GridGeometry::covering(0, 1, 0, 1, 0), Error);
  EXPECT_THROW(GridGeometry::covering(1, 0, 0, 1, 0.1), Error);
}

TEST(Heightmap, LookupInterpolationCoverageAndValidation) {
  auto map = Heightmap::allocate(GridGeometry::covering(0, 1, 0, 1, 0.25));
  EXPECT_DOUBLE_EQ(map.coverage(), 0.0);
  EXPECT_FALSE(map.heightAt(0.1, 0.1));
  // Plane z = 0.1 x + 0.2 y, sampled at cell centres: bilinear interpolation is exact on it.
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const auto p = map.geometry.cellCenter(r, c);
      map.height(r, c) = static_cast<float>(0.1 * p.x() + 0.2 * p.y());
    }
  EXPECT_DOUBLE_EQ(map.coverage(), 1.0);
  EXPECT_NEAR(*map.interpolatedHeightAt(0.4, 0.6), 0.1 * 0.4 + 0.2 * 0.6, 1e-6);
  EXPECT_NEAR(*map.heightAt(0.4, 0.6), 0.1 * 0.375 + 0.2 * 0.625, 1e-6);
  map.height(1, 1) = NAN;
  EXPECT_FALSE(map.interpolatedHeightAt(0.4, 0.4));
  EXPECT_NEAR(map.coverage(), 15.0 / 16.0, 1e-12);
  EXPECT_FALSE(map.normalAt(0, 0));
  map.normal_x(0, 0) = 0;
  map.normal_y(0, 0) = 0;
  map.normal_z(0, 0) = 1;
  EXPECT_TRUE(map.normalAt(0, 0)->isApprox(Eigen::Vector3d::UnitZ()));
  map.variance.resize(2, 2);
  EXPECT_THROW(map.validate(), Error);
}

TEST(Region, FootContainmentAndValidation) {
  SafeRegion r;
  r.id = 3;
  r.plane = Plane::fromSlope(0, 0, 0.15);
  r.A.resize(6, 3);
  r.b.resize(6);
  // 0 <= x <= 0.2, 0 <= y <= 0.1, -0.4 <= yaw <= 0.4
  r.A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  r.b << 0.2, 0, 0.1, 0, 0.4, 0.4;
  r.yaw_min_rad = -0.4;
  r.yaw_max_rad = 0.4;
  EXPECT_NO_THROW(r.validate());
  EXPECT_TRUE(r.containsFoot(0.1, 0.05, 0.0));
  EXPECT_FALSE(r.containsFoot(0.1, 0.05, 0.5));
  EXPECT_FALSE(r.containsFoot(0.25, 0.05, 0.0));
  EXPECT_DOUBLE_EQ(r.heightAt(3, 4), 0.15);
  RegionSet set;
  set.regions = {r, r};
  EXPECT_THROW(set.validate(), Error);  // duplicate id
  set.regions[1].id = 4;
  EXPECT_NO_THROW(set.validate());
  EXPECT_EQ(set.find(4)->id, 4);
  EXPECT_EQ(set.find(5), nullptr);
  r.b.resize(5);
  EXPECT_THROW(r.validate(), Error);
}

TEST(Footstep, PoseFollowsSurfaceAndSides) {
  Footstep f;
  f.position = {1, 2, 0.3};
  f.yaw_rad = kPi / 2;
  f.normal = Eigen::Vector3d(std::sin(degToRad(15)), 0, std::cos(degToRad(15)));  // tilted about y
  const Eigen::Isometry3d T = f.pose();
  EXPECT_TRUE(T.linear().col(2).isApprox(f.normal, 1e-12));
  EXPECT_NEAR(T.linear().col(0).dot(f.normal), 0.0, 1e-12);
  EXPECT_NEAR((T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_GT(T.linear().col(0).y(), 0.99);  // still heading along +y
  EXPECT_EQ(opposite(Side::Left), Side::Right);
  EXPECT_EQ(sideFromString("right"), Side::Right);
  EXPECT_THROW(sideFromString("middle"), Error);
}
