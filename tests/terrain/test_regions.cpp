#include <cmath>
#include <functional>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/terrain/regions.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {
const ConvexPolygon2 kFoot = ConvexPolygon2::rectangle(0.21, 0.11);

bool footInside(const ConvexPolygon2& region, double x, double y, double yaw) {
  const ConvexPolygon2 placed = kFoot.transformed(yaw, {x, y});
  for (const auto& v : placed.vertices())
    if (!region.contains(v, 1e-9)) return false;
  return true;
}

CellMask maskOf(const GridGeometry& g, const std::function<bool(double, double)>& in) {
  std::vector<Eigen::Vector2i> cells;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const auto p = g.cellCenter(r, c);
      if (in(p.x(), p.y())) cells.push_back({r, c});
    }
  return CellMask::fromCells(g, cells);
}
}  // namespace

TEST(FootShrink, ZeroWidthIntervalIsTheExactMinkowskiDifference) {
  const ConvexPolygon2 region = ConvexPolygon2::fromVertices({{0, 0}, {0.6, -0.1}, {0.7, 0.4}, {0.1, 0.5}});
  for (double yaw : {0.0, 0.3, -1.1, 2.5}) {
    const FootHalfspaces h = shrinkForFoot(region, kFoot, yaw, yaw);
    const ConvexPolygon2 got = footCentreSet(h, yaw);
    const ConvexPolygon2 want = region.minkowskiShrink(kFoot.transformed(yaw, Eigen::Vector2d::Zero()));
    ASSERT_FALSE(want.empty());
    EXPECT_NEAR(got.area(), want.area(), 1e-12) << "yaw " << yaw;
    EXPECT_NEAR(got.intersection(want).area(), want.area(), 1e-12);
    EXPECT_TRUE(footCentreSet(h, yaw + 0.01).empty()) << "yaw outside the interval is excluded";
  }
}

TEST(FootShrink, ConservativeForEveryYawOfTheInterval) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int allowed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 8; ++i) pts.push_back({1.2 * u(rng), 0.8 * u(rng)});
    const ConvexPolygon2 region = ConvexPolygon2::fromVertices(pts);
    const double centre = 2.0 * u(rng);
    const FootHalfspaces h = shrinkForFoot(region, kFoot, centre - kPi / 8, centre + kPi / 8);
    for (int n = 0; n < 4000; ++n) {
      const double x = u(rng), y = u(rng), yaw = centre + kPi / 8 * 2 * u(rng);
      if (((h.A * Eigen::Vector3d(x, y, yaw) - h.b).array() > 0).any()) continue;
      ++allowed;
      ASSERT_TRUE(footInside(region, x, y, yaw)) << "trial " << trial << " (" << x << ", " << y << ", " << yaw << ")";
    }
  }
  EXPECT_GT(allowed, 1000) << "the shrunk sets must not be needlessly empty";
}

TEST(FootShrink, ForAllYawSetOfARectangleIsTheSweptFootShrink) {
  // A 0.6 x 0.4 rectangle and heading 0 +- pi/8: by symmetry the for-all-yaw set is the
  // rectangle shrunk by the swept half extents r cos(phi - pi/8) and r sin(phi + pi/8).
  const ConvexPolygon2 region = ConvexPolygon2::rectangle(0.6, 0.4);
  const FootHalfspaces h = shrinkForFoot(region, kFoot, -kPi / 8, kPi / 8);
  const double r = std::hypot(0.105, 0.055), phi = std::atan2(0.055, 0.105);
  const double ex = r * std::cos(phi - kPi / 8), ey = r * std::sin(phi + kPi / 8);
  const Eigen::Vector2d swept = sweptFootExtents(kFoot, 0.0, -kPi / 8, kPi / 8);
  EXPECT_NEAR(swept.x(), ex, 1e-12);
  EXPECT_NEAR(swept.y(), ey, 1e-12);
  const ConvexPolygon2 mid = footCentreSet(h, 0.0);
  EXPECT_NEAR(mid.area(), (0.6 - 2 * ex) * (0.4 - 2 * ey), 1e-9);
}

TEST(InnerRegions, RectangleSegmentGivesTheRectangleExactly) {
  const GridGeometry g = GridGeometry::covering(0, 1, 0, 1, 0.01);
  const CellMask mask = maskOf(g, [](double x, double y) { return x > 0.2 && x < 0.6 && y > 0.3 && y < 0.5; });
  InnerRegionOptions opt;
  opt.foot_half_extents = sweptFootExtents(kFoot, 0.0, -kPi / 8, kPi / 8);
  const auto regions = innerConvexRegions(mask, opt);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_NEAR(regions[0].area(), 0.4 * 0.2, 1e-12);
  EXPECT_NEAR(regions[0].intersection(ConvexPolygon2::fromVertices({{0.2, 0.3}, {0.6, 0.3}, {0.6, 0.5}, {0.2, 0.5}})).area(), 0.08, 1e-12);
  EXPECT_NEAR(dominantDirection(mask, 0.0), 0.0, 1e-12);
}

TEST(InnerRegions, LShapeIsCoveredByItsTwoArmsAndNeverTheNotch) {
  const GridGeometry g = GridGeometry::covering(-0.1, 0.8, -0.1, 0.8, 0.01);
  auto inL = [](double x, double y) { return x > 0 && y > 0 && ((x < 0.6 && y < 0.25) || (x < 0.25 && y < 0.6)); };
  const CellMask mask = maskOf(g, inL);
  InnerRegionOptions opt;
  opt.foot_half_extents = sweptFootExtents(kFoot, 0.0, -kPi / 8, kPi / 8);
  const auto regions = innerConvexRegions(mask, opt);
  ASSERT_EQ(regions.size(), 2u);
  const ConvexPolygon2 armX = ConvexPolygon2::fromVertices({{0, 0}, {0.6, 0}, {0.6, 0.25}, {0, 0.25}});
  const ConvexPolygon2 armY = ConvexPolygon2::fromVertices({{0, 0}, {0.25, 0}, {0.25, 0.6}, {0, 0.6}});
  const ConvexPolygon2 notch = ConvexPolygon2::fromVertices({{0.25, 0.25}, {0.7, 0.25}, {0.7, 0.7}, {0.25, 0.7}});
  // Each region is one arm exactly (vertex for vertex), so none covers the notch.
  auto sameAs = [](const ConvexPolygon2& p, const ConvexPolygon2& q) {
    if (p.vertices().size() != q.vertices().size() || std::abs(p.area() - q.area()) > 1e-9) return false;
    for (const auto& v : p.vertices()) {
      double best = 1e9;
      for (const auto& w : q.vertices()) best = std::min(best, (v - w).norm());
      if (best > 1e-9) return false;
    }
    return true;
  };
  EXPECT_TRUE((sameAs(regions[0], armX) && sameAs(regions[1], armY)) || (sameAs(regions[0], armY) && sameAs(regions[1], armX)));
  for (const auto& p : regions)
    for (const auto& v : p.vertices()) EXPECT_GE(notch.halfspaces().maxViolation(v), -1e-9) << "vertex in the notch";
  // The convex hull (the paper's region) covers the notch: a foot there hangs in the air.
  EXPECT_TRUE(convexHullRegion(mask).contains({0.4, 0.4}));
  EXPECT_NEAR(convexHullRegion(mask).area(), 0.6 * 0.6 - 0.5 * 0.35 * 0.35, 1e-9);
}

TEST(InnerRegions, RotatedBlockRegionsStayInsideTheCells) {
  const GridGeometry g = GridGeometry::covering(-0.5, 0.5, -0.5, 0.5, 0.01);
  const double yaw = degToRad(20.0);
  auto inBlock = [yaw](double x, double y) {
    const double u = std::cos(yaw) * x + std::sin(yaw) * y, v = -std::sin(yaw) * x + std::cos(yaw) * y;
    return std::abs(u) < 0.3 && std::abs(v) < 0.2;
  };
  const CellMask mask = maskOf(g, inBlock);
  EXPECT_NEAR(dominantDirection(mask, 0.0), yaw, degToRad(2.0));
  InnerRegionOptions opt;
  opt.direction_rad = dominantDirection(mask, 0.0);
  opt.foot_half_extents = sweptFootExtents(kFoot, opt.direction_rad, yaw - kPi / 8, yaw + kPi / 8);
  const auto regions = innerConvexRegions(mask, opt);
  ASSERT_GE(regions.size(), 1u);
  // Inside the cell union: a dense lattice of points in the polygon all fall in mask cells.
  for (const auto& p : regions)
    for (double x = -0.5; x < 0.5; x += 0.0025)
      for (double y = -0.5; y < 0.5; y += 0.0025) {
        if (!p.contains({x, y}, -1e-9)) continue;
        const auto cell = g.cellAt(x, y);
        ASSERT_TRUE(cell);
        ASSERT_TRUE(mask.at(cell->x() - mask.row0, cell->y() - mask.col0)) << x << ", " << y;
      }
  // and the inflation recovers most of the block (0.24 m^2 minus the staircase border)
  EXPECT_GT(regions[0].area(), 0.24 * 0.85);
}

// A large floor with a notch at one edge (a smear at a block's foot): the region that reaches the
// strip beside the notch is mostly overlap with the first one, yet that strip is where the step
// down lands; with min_new_area_m2 it is kept for the new area it adds.
TEST(InnerRegions, StripBesideANotchOfALargeFloorIsCovered) {
  const GridGeometry g = GridGeometry::covering(-0.1, 2.1, -0.1, 2.1, 0.01);
  auto onFloor = [](double x, double y) {
    const bool notch = x < 0.2 && y > 0.9 && y < 1.1;
    return x > 0 && x < 2 && y > 0 && y < 2 && !notch;
  };
  const CellMask mask = maskOf(g, onFloor);
  InnerRegionOptions opt;
  opt.foot_half_extents = sweptFootExtents(kFoot, 0.0, -kPi / 8, kPi / 8);
  opt.min_new_area_m2 = 0.03;
  const double ex = opt.foot_half_extents.x();
  auto coveredNearTheEdge = [&](const std::vector<ConvexPolygon2>& regions) {
    for (const auto& p : regions)
      if (footInside(p, ex + 0.02, 1.5, kPi / 8) && footInside(p, ex + 0.02, 1.5, -kPi / 8)) return true;
    return false;
  };
  const auto regions = innerConvexRegions(mask, opt);
  EXPECT_GE(regions.size(), 2u);
  EXPECT_TRUE(coveredNearTheEdge(regions)) << "no region holds a foot between the edge and the notch's side";
  const ConvexPolygon2 notch = ConvexPolygon2::fromVertices({{0.0, 0.9}, {0.2, 0.9}, {0.2, 1.1}, {0.0, 1.1}});
  for (const auto& p : regions) EXPECT_LT(p.intersection(notch).area(), 1e-9) << "a region covers the notch";

  // By the fraction alone (the default) that strip is left out.
  opt.min_new_area_m2 = 0.0;
  const auto fraction_only = innerConvexRegions(mask, opt);
  EXPECT_FALSE(coveredNearTheEdge(fraction_only));
  EXPECT_LT(fraction_only.size(), regions.size());
}

TEST(CellMaskOps, CellsInsideAConvexPolygonAreExactlyThoseATestOfEveryCellFinds) {
  // Rotated rectangles, thin slivers and triangles over a mask with holes: the row runs found
  // by bisection must be the cells a containment test of every cell accepts, in row-major order.
  GridGeometry g;
  g.origin = {-0.3, -0.2};
  g.resolution_m = 0.01;
  g.rows = 50;
  g.cols = 70;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const CellMask mask = maskOf(g, [&](double x, double y) { return std::sin(17 * x) * std::cos(23 * y) > -0.8; });
  int polygons = 0, visited_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    const int n = trial % 3 == 0 ? 3 : 6;
    const Eigen::Vector2d c(-0.3 + 0.7 * u(rng), -0.2 + 0.5 * u(rng));
    const double yaw = 2 * kPi * u(rng), a = 0.01 + 0.3 * u(rng), b = trial % 5 == 0 ? 0.004 : 0.01 + 0.2 * u(rng);
    for (int k = 0; k < n; ++k) {
      const double t = 2 * kPi * k / n + 0.3 * u(rng);
      pts.push_back(c + Eigen::Rotation2Dd(yaw) * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)));
    }
    const ConvexPolygon2 poly = ConvexPolygon2::fromVertices(pts);
    if (poly.empty()) continue;
    ++polygons;
    std::vector<std::pair<int, int>> expected, visited;
    const Halfspaces2 h = poly.halfspaces();
    for (int r = 0; r < mask.rows; ++r)
      for (int col = 0; col < mask.cols; ++col)
        if (mask.at(r, col) && h.contains(g.cellCenter(mask.row0 + r, mask.col0 + col), 1e-12))
          expected.emplace_back(mask.row0 + r, mask.col0 + col);
    forEachCellInside(mask, poly, [&](int r, int col) { visited.emplace_back(r, col); });
    EXPECT_EQ(visited, expected) << "polygon " << trial;
    visited_total += static_cast<int>(visited.size());
  }
  EXPECT_GT(polygons, 150);
  EXPECT_GT(visited_total, 10000);  // the polygons do cover cells
}

TEST(CellMaskOps, OpeningKeepsExactlyTheUnionOfTheSquaresThatFit) {
  // By definition: a cell stays when some (2k+1)^2 square holding it lies wholly inside.
  GridGeometry g;
  g.resolution_m = 0.01;
  g.rows = 40;
  g.cols = 55;
  std::mt19937 rng(3);
  std::bernoulli_distribution on(0.85);
  std::vector<Eigen::Vector2i> cells;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (on(rng) || (r > 10 && r < 20)) cells.push_back({r, c});
  const CellMask mask = CellMask::fromCells(g, cells);
  for (int k : {1, 2, 3}) {
    const CellMask o = opened(mask, k);
    auto squareInside = [&](int r, int c) {
      for (int dr = -k; dr <= k; ++dr)
        for (int dc = -k; dc <= k; ++dc)
          if (!mask.at(r + dr, c + dc)) return false;
      return true;
    };
    int kept = 0;
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c) {
        bool expected = false;
        for (int dr = -k; dr <= k && !expected; ++dr)
          for (int dc = -k; dc <= k && !expected; ++dc) expected = squareInside(r + dr, c + dc);
        EXPECT_EQ(o.at(r, c), expected) << "k " << k << " cell " << r << "," << c;
        kept += expected;
      }
    EXPECT_GT(kept, 0) << "k " << k;
    EXPECT_LT(kept, mask.count()) << "k " << k;
  }
}
