// Segments whose faces differ in tilt are cut into their faces (segment_split.hpp): random
// courses lay blocks tilted by a couple of degrees edge to edge with flat ones, and on a fused
// map the growth joins them.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/segment_split.hpp"
#include "footfall/terrain/segmentation.hpp"
#include "terrain/terrain_test_util.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

using test::block;

/// A row of 0.4 x 0.2 m tops along y at 0.2 m, the one at `tilted` pitched by `tilt_deg` about
/// its centre (its ends 7 mm above and below its flat neighbours for 2 deg).
BlockField row(int tops, int tilted, double tilt_deg) {
  BlockField field;
  for (int k = 0; k < tops; ++k) field.blocks.push_back(block(0.1, 0.5, 0.1 + 0.2 * k, 0.3 + 0.2 * k, 0.2, k == tilted ? tilt_deg : 0.0));
  return field;
}

/// As a fused map: +-2 mm bumps of 0.2 m wavelength, white noise of 1.5 mm, sigma 5.5 mm in
/// the variance layer (the fusion's figure on such tops).
void fuseLike(Heightmap& map, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.0015);
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      map.height(r, c) += static_cast<float>(0.002 * std::sin(2 * kPi * p.x() / 0.2) * std::sin(2 * kPi * p.y() / 0.2 + 0.7) + noise(rng));
      map.variance(r, c) = 3e-5f;
      map.observations(r, c) = 30;
    }
}

std::vector<Eigen::Vector2i> knownCellsAbove(const Heightmap& map, double z) {
  std::vector<Eigen::Vector2i> cells;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c)
      if (map.known(r, c) && map.height(r, c) > z) cells.emplace_back(r, c);
  return cells;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return radToDeg(std::acos(std::min(1.0, std::abs(a.dot(b))))); }

/// Index of the segment holding the cell at (x, y), or -1.
int segmentAt(const SegmentationResult& seg, const GridGeometry& g, double x, double y) {
  const auto cell = g.cellAt(x, y);
  return cell ? seg.labels(cell->x(), cell->y()) : -1;
}

}  // namespace

TEST(SegmentSplit, ATiltedTopAmongFlatOnesIsCutOutAtItsSeams) {
  // Five tops, the middle one pitched 2 deg: no single cut isolates it, a slab does.
  const BlockField field = row(5, 2, 2.0);
  Heightmap map = field.rasterize(GridGeometry::covering(0, 0.6, 0, 1.2, 0.01));
  fuseLike(map);
  const auto cells = knownCellsAbove(map, 0.1);
  const auto pieces = splitByTilt(map, cells);
  ASSERT_EQ(pieces.size(), 3u);  // flat | tilted | flat
  int found = 0;
  for (const auto& piece : pieces) {
    int on_tilted = 0;
    for (const auto& p : piece) on_tilted += field.blocks[2].contains(map.geometry.cellCenter(p.x(), p.y()).x(), map.geometry.cellCenter(p.x(), p.y()).y());
    if (on_tilted * 2 < static_cast<int>(piece.size())) continue;
    ++found;
    // The tilted top (800 cells) with at most a cell row of its neighbours on either side.
    EXPECT_GE(on_tilted, 780);
    EXPECT_LE(static_cast<int>(piece.size()) - on_tilted, 2 * 40);
  }
  EXPECT_EQ(found, 1);
}

TEST(SegmentSplit, ANoisyFlatTopStaysWhole) {
  BlockField field;
  field.blocks = {block(0.1, 0.7, 0.1, 0.7, 0.2)};
  for (unsigned seed : {3u, 4u, 5u}) {
    Heightmap map = field.rasterize(GridGeometry::covering(0, 0.8, 0, 0.8, 0.01));
    fuseLike(map, seed);
    const auto cells = knownCellsAbove(map, 0.1);
    const auto pieces = splitByTilt(map, cells);
    ASSERT_EQ(pieces.size(), 1u) << "seed " << seed;
    EXPECT_EQ(pieces[0].size(), cells.size());
  }
}

TEST(SegmentSplit, TopsCloserInTiltThanTheThresholdStayTogether) {
  const BlockField field = row(3, 1, 1.0);
  Heightmap map = field.rasterize(GridGeometry::covering(0, 0.6, 0, 0.8, 0.01));
  fuseLike(map);
  EXPECT_EQ(splitByTilt(map, knownCellsAbove(map, 0.1)).size(), 1u);
  // Off: the input, unchanged.
  SegmentSplitOptions off;
  off.min_normal_difference_deg = 0.0;
  const BlockField tilted = row(3, 1, 3.0);
  Heightmap map3 = tilted.rasterize(GridGeometry::covering(0, 0.6, 0, 0.8, 0.01));
  fuseLike(map3);
  const auto cells = knownCellsAbove(map3, 0.1);
  const auto pieces = splitByTilt(map3, cells, off);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0], cells);
  EXPECT_EQ(splitByTilt(map3, cells).size(), 3u);  // on: flat | tilted | flat
}

TEST(SegmentSplit, RegionsOnATiltedTopAmongFlatOnesTakeItsPlane) {
  // The whole pipeline on a fused-like row: the growth joins the 2 deg top to its flat
  // neighbours (within 4 mm + 2 sigma all along); the split gives it its own plane, so a foot
  // there is commanded within 0.5 deg of the top instead of ~1.5-2 deg off.
  const BlockField field = row(5, 2, 2.0);
  Heightmap map = field.rasterize(GridGeometry::covering(0, 0.6, 0, 1.2, 0.01));
  fuseLike(map);
  const Plane truth = field.blocks[2].topPlane();
  const auto before = segmentTerrain(map, TerrainConfig{}, FootConfig{});  // the split is off by default
  const int joined_segment = segmentAt(before, map.geometry, 0.3, 0.6);
  ASSERT_GE(joined_segment, 0);
  EXPECT_EQ(segmentAt(before, map.geometry, 0.3, 0.4), joined_segment) << "the growth no longer joins the tops: the test proves nothing";
  EXPECT_GT(angleDeg(before.segments[static_cast<std::size_t>(joined_segment)].fit.plane.normal, truth.normal), 1.2);

  TerrainConfig split;
  split.split_normal_difference_deg = 1.5;
  const auto after = segmentTerrain(map, split, FootConfig{});
  const int own = segmentAt(after, map.geometry, 0.3, 0.6);
  ASSERT_GE(own, 0);
  EXPECT_NE(segmentAt(after, map.geometry, 0.3, 0.4), own);
  EXPECT_NE(segmentAt(after, map.geometry, 0.3, 0.8), own);
  EXPECT_LT(angleDeg(after.segments[static_cast<std::size_t>(own)].fit.plane.normal, truth.normal), 0.5);
  int on_tilted = 0;
  for (std::size_t k = 0; k < after.regions.regions.size(); ++k) {
    const SafeRegion& r = after.regions.regions[k];
    if (!r.polygon.contains(Eigen::Vector2d(0.3, 0.6), 1e-9)) continue;
    ++on_tilted;
    EXPECT_LT(angleDeg(r.plane.normal, truth.normal), 0.5) << "region " << r.id;
  }
  EXPECT_GE(on_tilted, 1);
  // The flat tops keep planes within 0.5 deg of horizontal.
  for (double y : {0.2, 0.4, 0.8, 1.0}) {
    const int s = segmentAt(after, map.geometry, 0.3, y);
    ASSERT_GE(s, 0) << y;
    EXPECT_LT(radToDeg(after.segments[static_cast<std::size_t>(s)].fit.plane.tiltRad()), 0.5) << y;
  }
}
