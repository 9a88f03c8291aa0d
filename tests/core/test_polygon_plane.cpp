#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/core/polygon.hpp"

using namespace footfall;
using V2 = Eigen::Vector2d;

TEST(Polygon, HullOfSquareWithInteriorAndCollinearPoints) {
  const auto p = ConvexPolygon2::fromVertices({{0, 0}, {2, 0}, {1, 0}, {2, 2}, {0, 2}, {1, 1}, {0, 1}, {2, 2}});
  ASSERT_EQ(p.vertices().size(), 4u);
  EXPECT_DOUBLE_EQ(p.area(), 4.0);  // positive: counter-clockwise
  EXPECT_TRUE(p.centroid().isApprox(V2(1, 1)));
}

TEST(Polygon, ContainmentWithTolerance) {
  const auto tri = ConvexPolygon2::fromVertices({{0, 0}, {1, 0}, {0, 1}});
  EXPECT_TRUE(tri.contains({0.2, 0.2}));
  EXPECT_TRUE(tri.contains({0.5, 0.5}));          // on the hypotenuse
  EXPECT_FALSE(tri.contains({0.5, 0.5 + 1e-6}));
  EXPECT_TRUE(tri.contains({0.5, 0.5 + 1e-6}, 1e-5));
  EXPECT_FALSE(tri.contains({-0.01, 0.5}));
  EXPECT_DOUBLE_EQ(tri.area(), 0.5);
  EXPECT_TRUE(tri.centroid().isApprox(V2(1.0 / 3, 1.0 / 3)));
}

TEST(Polygon, DegenerateInputsAreEmpty) {
  EXPECT_TRUE(ConvexPolygon2::fromVertices({{0, 0}, {1, 1}, {2, 2}}).empty());
  EXPECT_TRUE(ConvexPolygon2::fromVertices({{0, 0}, {0, 0}}).empty());
  const ConvexPolygon2 e;
  EXPECT_FALSE(e.contains({0, 0}));
  EXPECT_EQ(e.area(), 0.0);
  EXPECT_FALSE(e.halfspaces().contains({0, 0}));
  EXPECT_THROW(e.centroid(), Error);
  EXPECT_THROW(ConvexPolygon2::fromVertices({{0, 0}, {NAN, 1}, {1, 0}}), Error);
}

TEST(Polygon, HalfspaceRoundTrip) {
  const auto hex = ConvexPolygon2::fromVertices({{1, 0}, {0.5, 0.8}, {-0.5, 0.8}, {-1, 0}, {-0.5, -0.8}, {0.5, -0.8}});
  const Halfspaces2 h = hex.halfspaces();
  ASSERT_EQ(h.size(), 6);
  for (int i = 0; i < h.size(); ++i) EXPECT_NEAR(h.A.row(i).norm(), 1.0, 1e-12);
  for (const auto& v : hex.vertices()) EXPECT_NEAR(h.maxViolation(v), 0.0, 1e-12);
  EXPECT_LT(h.maxViolation({0, 0}), -0.5);
  const auto back = ConvexPolygon2::fromHalfspaces(h);
  EXPECT_NEAR(back.area(), hex.area(), 1e-9);
  ASSERT_EQ(back.vertices().size(), 6u);
}

TEST(Polygon, ANonFinitePointIsInNoPolygon) {
  const Halfspaces2 h = ConvexPolygon2::rectangle(1.0, 1.0).halfspaces();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(h.contains({nan, 0.0}, 1e9));
  EXPECT_FALSE(h.contains({0.0, nan}, 1e9));
  EXPECT_TRUE(std::isnan(h.maxViolation({nan, nan})));
  EXPECT_TRUE(h.contains({0.0, 0.0}));
  EXPECT_NEAR(h.maxViolation({2.0, 0.0}), 1.5, 1e-12);  // half-size 0.5: 1.5 m past the x edge
}

TEST(Polygon, HalfspacesWithRedundantRowsEmptyAndUnbounded) {
  Halfspaces2 h;
  h.A.resize(5, 2);
  h.b.resize(5);
  h.A << 1, 0, -1, 0, 0, 1, 0, -1, 1, 1;
  h.b << 1, 1, 2, 2, 10;  // last row is redundant
  const auto box = ConvexPolygon2::fromHalfspaces(h);
  EXPECT_NEAR(box.area(), 8.0, 1e-9);
  EXPECT_EQ(box.vertices().size(), 4u);

  h.b << 1, -2, 2, 2, 10;  // x <= 1 and x >= 2
  EXPECT_TRUE(ConvexPolygon2::fromHalfspaces(h).empty());

  Halfspaces2 open;
  open.A.resize(2, 2);
  open.A << 1, 0, 0, 1;
  open.b.resize(2);
  open.b << 1, 1;
  EXPECT_THROW(ConvexPolygon2::fromHalfspaces(open), Error);

  Halfspaces2 bad;
  bad.A.resize(2, 2);
  bad.b.resize(3);
  EXPECT_THROW(ConvexPolygon2::fromHalfspaces(bad), Error);
}

TEST(Polygon, RectangleTransformAndIntersection) {
  const auto r = ConvexPolygon2::rectangle(2.0, 1.0, V2(1, 1), kPi / 2);
  EXPECT_NEAR(r.area(), 2.0, 1e-12);
  EXPECT_TRUE(r.contains({1.0, 1.9}));   // long axis now along y
  EXPECT_FALSE(r.contains({1.9, 1.0}));
  const auto a = ConvexPolygon2::rectangle(2, 2);
  const auto b = ConvexPolygon2::rectangle(2, 2, V2(1, 1));
  const auto i = a.intersection(b);
  EXPECT_NEAR(i.area(), 1.0, 1e-12);
  EXPECT_TRUE(i.centroid().isApprox(V2(0.5, 0.5), 1e-12));
  EXPECT_TRUE(a.intersection(ConvexPolygon2::rectangle(1, 1, V2(5, 5))).empty());
  EXPECT_THROW(ConvexPolygon2::rectangle(-1, 1), Error);
}

TEST(Polygon, MinkowskiShrinkByFootRectangle) {
  // A 0.40 x 0.20 block top shrunk by a 0.21 x 0.11 contact patch leaves 0.19 x 0.09.
  const auto block = ConvexPolygon2::rectangle(0.40, 0.20);
  const auto foot = ConvexPolygon2::rectangle(0.21, 0.11);
  const auto safe = block.minkowskiShrink(foot);
  EXPECT_NEAR(safe.area(), 0.19 * 0.09, 1e-12);
  EXPECT_TRUE(safe.contains({0.095, 0.045}, 1e-12));
  EXPECT_FALSE(safe.contains({0.096, 0.0}));
  // Every foot placed with its centre in the safe region stays inside the block.
  for (const auto& c : safe.vertices()) {
    const ConvexPolygon2 placed = foot.transformed(0.0, c);
    for (const auto& corner : placed.vertices()) EXPECT_TRUE(block.contains(corner, 1e-12));
  }

  // Rotated by 90 deg the foot (0.21 long) no longer fits across a 0.20 wide block.
  EXPECT_TRUE(block.minkowskiShrink(foot.transformed(kPi / 2, V2::Zero())).empty());

  // Triangle shrunk by a small square: exact result is a smaller similar triangle.
  const auto tri = ConvexPolygon2::fromVertices({{0, 0}, {4, 0}, {0, 4}});
  const auto sq = ConvexPolygon2::rectangle(0.5, 0.5);
  const auto shrunk = tri.minkowskiShrink(sq);
  // Constraints: x >= 0.25, y >= 0.25, x + y <= 4 - 0.5  -> legs of length 3.0.
  EXPECT_NEAR(shrunk.area(), 0.5 * 3.0 * 3.0, 1e-9);
}

TEST(Plane, ConstructionHeightAndTilt) {
  const Plane p = Plane::fromSlope(std::tan(degToRad(15)), 0.0, 0.3);
  EXPECT_NEAR(*p.heightAt(0, 5), 0.3, 1e-12);
  EXPECT_NEAR(*p.heightAt(1, 0), 0.3 + std::tan(degToRad(15)), 1e-12);
  EXPECT_NEAR(radToDeg(p.tiltRad()), 15.0, 1e-9);
  EXPECT_NEAR(p.signedDistance(Eigen::Vector3d(0, 0, 0.3)), 0.0, 1e-12);
  const Plane wall = Plane::fromPointNormal({1, 0, 0}, {1, 0, 0});
  EXPECT_FALSE(wall.heightAt(0, 0).has_value());
  const Plane down = Plane::fromPointNormal({0, 0, 1}, {0, 0, -2});
  EXPECT_GT(down.orientedUp().normal.z(), 0.99);
  EXPECT_NEAR(*down.orientedUp().heightAt(3, 4), 1.0, 1e-12);
  EXPECT_THROW(Plane::fromPointNormal({0, 0, 0}, {0, 0, 0}), Error);
}

TEST(Plane, FitRecoversTiltedPlaneAndRejectsDegenerate) {
  const Plane truth = Plane::fromSlope(0.1, -0.2, 0.5);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double x = i * 0.05, y = j * 0.05;
      const double noise = ((i * 7 + j * 3) % 5 - 2) * 1e-4;
      pts.emplace_back(x, y, *truth.heightAt(x, y) + noise);
    }
  const PlaneFit fit = fitPlane(pts);
  EXPECT_GT(fit.plane.normal.dot(truth.normal), std::cos(degToRad(0.1)));
  EXPECT_LT(fit.rms_residual_m, 2e-4);
  EXPECT_LT(fit.max_residual_m, 3e-4);
  EXPECT_EQ(fit.num_points, 100u);
  EXPECT_THROW(fitPlane({{0, 0, 0}, {1, 0, 0}}), Error);
  EXPECT_THROW(fitPlane({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}), Error);
}
