#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/fusion/heightmap_extraction.hpp"
#include "footfall/fusion/mesh.hpp"
#include "footfall/fusion/raycast.hpp"
#include "footfall/fusion/tsdf_volume.hpp"
#include "fusion/synthetic_scene.hpp"

namespace footfall::fusion {
namespace {

using test::Box;
using test::lookingDown;
using test::makeFrame;
using test::renderDepth;
using test::SyntheticScene;

FusionConfig smallConfig() {
  FusionConfig c;
  c.volume_size_m = {2.0, 2.0, 0.64};
  c.min_observations = 8;
  return c;
}

PinholeCamera testCamera() { return PinholeCamera::fromFov(160, 120, 80.0 * M_PI / 180, 65.0 * M_PI / 180); }

/// Integrates `frames` views of `scene` from cameras circling slightly around `centre`.
void integrateViews(TsdfVolume& vol, const SyntheticScene& scene, const PinholeCamera& cam, int frames,
                    const Eigen::Vector3d& centre = {0, 0, 1.2}) {
  for (int i = 0; i < frames; ++i) {
    const double a = 2 * M_PI * i / frames;
    const Eigen::Isometry3d T = lookingDown(centre + Eigen::Vector3d(-0.9 + 0.05 * std::cos(a), 0.05 * std::sin(a), 0), 0.0,
                                            50.0 * M_PI / 180);
    const auto depth = renderDepth(scene, cam, T);
    vol.integrate(makeFrame(cam, depth), T);
  }
}

struct HeightErrors {
  double mean = 0, max_abs = 0;
  int count = 0;
};

HeightErrors compare(const Heightmap& map, const SyntheticScene& scene, double edge_margin) {
  HeightErrors e;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      bool near_edge = false;
      for (double dx : {-edge_margin, edge_margin})
        for (double dy : {-edge_margin, edge_margin})
          near_edge = near_edge || scene.heightAt(p.x() + dx, p.y() + dy) != scene.heightAt(p.x(), p.y());
      if (near_edge) continue;
      const double err = map.height(r, c) - scene.heightAt(p.x(), p.y());
      e.mean += err;
      e.max_abs = std::max(e.max_abs, std::abs(err));
      ++e.count;
    }
  if (e.count) e.mean /= e.count;
  return e;
}

TEST(Tsdf, WindowGeometryIsWholeBlocks) {
  FusionConfig c;
  c.volume_size_m = {1.0, 0.5, 0.3};
  TsdfVolume vol(c);
  EXPECT_EQ(vol.dims(), Eigen::Vector3i(104, 56, 32));
  vol.moveTo({13, -20, 5});
  EXPECT_EQ(vol.originVoxel(), Eigen::Vector3i(8, -24, 0));
  EXPECT_TRUE(vol.containsVoxel({8, -24, 0}));
  EXPECT_FALSE(vol.containsVoxel({7, -24, 0}));
  EXPECT_FALSE(vol.containsVoxel({8 + 104, 0, 0}));
  vol.centreOn({0, 0, 0});
  EXPECT_LT((vol.centre() - Eigen::Vector3d::Zero()).norm(), 0.08);
}

TEST(Tsdf, PlaneZeroCrossingIsSubVoxel) {
  SyntheticScene scene;
  scene.ground_z = 0.0437;  // deliberately between voxel centres
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.1});
  integrateViews(vol, scene, testCamera(), 10);
  const Heightmap map = extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg));
  const HeightErrors e = compare(map, scene, 0.0);
  ASSERT_GT(e.count, 5000);
  EXPECT_LT(std::abs(e.mean), 0.0005);
  EXPECT_LT(e.max_abs, 0.002);
  // Normals point up; variance and observations are filled where the height is.
  int checked = 0;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const auto n = map.normalAt(r, c);
      ASSERT_TRUE(n.has_value());
      EXPECT_GT(n->z(), 0.99);
      EXPECT_GE(map.observations(r, c), 8);
      EXPECT_GT(map.variance(r, c), 0.0f);
      ++checked;
    }
  EXPECT_EQ(checked, e.count);
}

TEST(Tsdf, StepTopsAndFloorAreExact) {
  SyntheticScene scene;
  scene.ground_z = 0.0;
  scene.boxes.push_back({{0.1, -0.3, 0.0}, {0.5, 0.1, 0.153}});
  scene.boxes.push_back({{0.6, -0.2, 0.0}, {0.9, 0.3, 0.282}});
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0.2, 0, 0.25});
  integrateViews(vol, scene, testCamera(), 12);
  const Heightmap map = extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg));
  const HeightErrors e = compare(map, scene, 0.02);
  ASSERT_GT(e.count, 4000);
  EXPECT_LT(std::abs(e.mean), 0.001);
  EXPECT_LT(e.max_abs, 0.004);
  // Block tops specifically are known (cells > 2 cm from an edge).
  int top_known = 0, top_total = 0;
  for (double x = 0.13; x < 0.47; x += 0.01)
    for (double y = -0.27; y < 0.07; y += 0.01) {
      ++top_total;
      const auto h = map.heightAt(x, y);
      if (h && std::abs(*h - 0.153) < 0.003) ++top_known;
    }
  EXPECT_GT(top_known, 0.95 * top_total);
}

TEST(Tsdf, RingBufferRollMatchesStaticVolume) {
  SyntheticScene scene;
  scene.ground_z = 0.02;
  scene.boxes.push_back({{0.0, -0.2, 0.0}, {0.3, 0.2, 0.12}});
  const PinholeCamera cam = testCamera();
  FusionConfig big_cfg = smallConfig();
  big_cfg.volume_size_m = {4.0, 3.0, 0.64};
  FusionConfig small_cfg = smallConfig();
  TsdfVolume big(big_cfg), rolling(small_cfg);
  big.centreOn({0.5, 0, 0.2});
  rolling.centreOn({0, 0, 0.2});
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 16; ++i) poses.push_back(lookingDown({-0.9 + 0.05 * i, 0.02 * std::sin(i), 1.2}, 0.05 * std::cos(i), 0.9));
  const Eigen::Vector3i first_origin = rolling.originVoxel();
  for (int i = 0; i < 16; ++i) {
    if (i == 8) rolling.centreOn({0.64, 0.16, 0.2});  // roll by whole blocks mid-sequence
    const auto depth = renderDepth(scene, cam, poses[i]);
    big.integrate(makeFrame(cam, depth), poses[i]);
    rolling.integrate(makeFrame(cam, depth), poses[i]);
  }
  ASSERT_NE(rolling.originVoxel(), first_origin);
  // Voxels inside the rolling window's final extent that were inside both windows all along
  // carry exactly the same data as in the static volume; voxels that entered fresh are a
  // subset of the static volume's updates (they saw only the late frames).
  const Eigen::Vector3i o = rolling.originVoxel(), n = rolling.dims();
  std::int64_t compared = 0, mismatched = 0;
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const Eigen::Vector3i g = o + Eigen::Vector3i(x, y, z);
        const Voxel* r = rolling.voxel(g);
        const Voxel* b = big.voxel(g);
        ASSERT_NE(r, nullptr);
        ASSERT_NE(b, nullptr);
        const Eigen::Vector3i rel = g - first_origin;
        const bool always_inside = (rel.array() >= 0).all() && (rel.array() < n.array()).all();
        if (!always_inside) continue;
        ++compared;
        const bool differ = r->weight_q != b->weight_q || r->observations != b->observations || r->sdf_m != b->sdf_m;
        if (differ && mismatched < 5)
          ADD_FAILURE() << "voxel " << g.transpose() << ": rolling (" << r->sdf_m << ", " << r->weight() << ", " << r->observations
                        << ") static (" << b->sdf_m << ", " << b->weight() << ", " << b->observations << ")";
        mismatched += differ;
      }
  EXPECT_GT(compared, 100000);
  EXPECT_EQ(mismatched, 0);
  // Moving the window far away and back clears everything (no stale voxels re-appear).
  rolling.centreOn({20, 20, 0});
  rolling.centreOn({0.64, 0.16, 0.2});
  EXPECT_EQ(rolling.countObserved(), 0);
}

TEST(Tsdf, MinObservationFilterHidesShortLivedSurfaces) {
  SyntheticScene scene;
  FusionConfig cfg = smallConfig();
  cfg.min_observations = 8;
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.1});
  const PinholeCamera cam = testCamera();
  const Eigen::Isometry3d T = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  const auto depth = renderDepth(scene, cam, T);
  RaycastImages rc;
  for (int i = 1; i <= 8; ++i) {
    vol.integrate(makeFrame(cam, depth), T);
    const Heightmap map = extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg));
    raycast(vol, cam, T, RaycastOptions::fromConfig(cfg), rc);
    if (i < 8) {
      EXPECT_EQ(map.coverage(), 0.0) << "after " << i << " frames";
      EXPECT_EQ(rc.validCount(), 0) << "after " << i << " frames";
    } else {
      EXPECT_GT(map.coverage(), 0.1);
      EXPECT_GT(rc.validCount(), cam.width * cam.height / 2);
    }
  }
}

TEST(Tsdf, MovingBoxLeavesNoTrace) {
  // A box walks across the view (a person, the robot's own leg): it is seen at any one place for
  // fewer frames than the observation threshold, so no cell of the map is off once it has left.
  SyntheticScene floor_only;
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.1});
  const PinholeCamera cam = testCamera();
  const Eigen::Isometry3d T = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene = floor_only;
    if (i < 30) {
      const double y = -0.8 + 0.06 * i;
      scene.boxes.push_back({{0.0, y, 0.0}, {0.25, y + 0.15, 0.3}});
    }
    const auto depth = renderDepth(scene, cam, T);
    vol.integrate(makeFrame(cam, depth), T);
  }
  const Heightmap map = extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg));
  const HeightErrors e = compare(map, floor_only, 0.0);
  ASSERT_GT(e.count, 3000);
  EXPECT_LT(e.max_abs, 0.02);
}

// A box on the floor seen from one pose, and the same view once the box has gone.
struct RemovedBoxView {
  SyntheticScene with_box, floor_only;
  PinholeCamera cam = testCamera();
  Eigen::Isometry3d T = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  std::vector<float> depth_box, depth_floor;
  RemovedBoxView() {
    with_box.boxes.push_back({{0.0, -0.2, 0.0}, {0.3, 0.2, 0.25}});
    depth_box = renderDepth(with_box, cam, T);
    depth_floor = renderDepth(floor_only, cam, T);
  }
  /// Centres `vol` on the box and fuses the box `box_frames` times, then the floor without it
  /// `floor_frames` times.
  void fuse(TsdfVolume& vol, int box_frames, int floor_frames) const {
    vol.centreOn({0, 0, 0.1});
    for (int i = 0; i < box_frames; ++i) vol.integrate(makeFrame(cam, depth_box), T);
    for (int i = 0; i < floor_frames; ++i) vol.integrate(makeFrame(cam, depth_floor), T);
  }
};

TEST(Tsdf, FreeSpaceCarvingErasesABoxThatWasRemoved) {
  const RemovedBoxView view;
  const auto& [with_box, floor_only, cam, T, depth_box, depth_floor] = view;
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  view.fuse(vol, 20, 0);
  auto opts = HeightmapExtractionOptions::fromConfig(cfg);
  const Heightmap before = extractHeightmap(vol, Eigen::Isometry3d::Identity(), opts);
  ASSERT_NEAR(before.heightAt(0.15, 0.0).value_or(-1), 0.25, 0.003);
  // The box was static long enough to pass the filter; carving has to remove it.
  int frames = 0;
  for (; frames < 60; ++frames) {
    vol.integrate(makeFrame(cam, depth_floor), T);
    const Heightmap m = extractHeightmap(vol, Eigen::Isometry3d::Identity(), opts);
    if (compare(m, floor_only, 0.0).max_abs < 0.02) break;
  }
  EXPECT_LT(frames, 30) << "carving took too long";
  cfg.carve_free_space = false;
  TsdfVolume no_carve(cfg);
  view.fuse(no_carve, 20, 30);
  const Heightmap stale = extractHeightmap(no_carve, Eigen::Isometry3d::Identity(), opts);
  EXPECT_GT(compare(stale, floor_only, 0.0).max_abs, 0.1) << "without carving the box should remain";
}

TEST(Tsdf, OccupancySummaryTellsFreeSpaceFromSurfaces) {
  // A box seen, then removed: carving leaves data with positive SDF where it stood, so some
  // superblocks hold free space only. The summary must agree with the blocks' own minima, and
  // a raycast that crosses those superblocks in one step must still find the floor under them.
  const RemovedBoxView view;
  const auto& [with_box, floor_only, cam, T, depth_box, depth_floor] = view;
  const FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  view.fuse(vol, 20, 30);

  constexpr int kB = TsdfVolume::kBlock, kS = TsdfVolume::kSuper;
  const Eigen::Vector3i blocks = vol.blocksPerAxis(), supers = vol.superblocksPerAxis();
  int free_supers = 0, surface_supers = 0;
  for (int sz = 0; sz < supers.z(); ++sz)
    for (int sy = 0; sy < supers.y(); ++sy)
      for (int sx = 0; sx < supers.x(); ++sx) {
        bool data = false, surface = false;
        for (int bz = sz * kS; bz < std::min(blocks.z(), (sz + 1) * kS); ++bz)
          for (int by = sy * kS; by < std::min(blocks.y(), (sy + 1) * kS); ++by)
            for (int bx = sx * kS; bx < std::min(blocks.x(), (sx + 1) * kS); ++bx) {
              const Eigen::Vector3i g = vol.originVoxel() + Eigen::Vector3i(bx, by, bz) * kB;
              data = data || vol.blockHasData(g);
              surface = surface || (vol.blockHasData(g) && vol.blockMinSdf(g) <= 0);
            }
        const auto expected = !data ? TsdfVolume::kSuperEmpty : surface ? TsdfVolume::kSuperSurface : TsdfVolume::kSuperFree;
        ASSERT_EQ(vol.superblockState(sx, sy, sz), expected) << "superblock " << sx << " " << sy << " " << sz;
        free_supers += expected == TsdfVolume::kSuperFree;
        surface_supers += expected == TsdfVolume::kSuperSurface;
      }
  EXPECT_GT(free_supers, 0);  // 4 of them here, beside 49 with a surface
  EXPECT_GT(surface_supers, 0);

  RaycastImages rc;
  raycast(vol, cam, T, RaycastOptions::fromConfig(cfg), rc);
  int where_the_box_was = 0, found = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = std::size_t(v) * cam.width + u;
      if (!(depth_floor[i] == depth_floor[i])) continue;
      const Eigen::Vector3d p = T * cam.unproject(u, v, depth_floor[i]);
      if (p.x() < 0.03 || p.x() > 0.27 || std::abs(p.y()) > 0.17) continue;
      ++where_the_box_was;
      if (rc.valid(u, v) && std::abs(rc.depth_m[i] - depth_floor[i]) < 0.01) ++found;
    }
  ASSERT_GT(where_the_box_was, 200);
  EXPECT_GT(double(found) / where_the_box_was, 0.9);
}

TEST(Tsdf, UncertaintyWidensBandAndLowersWeight) {
  SyntheticScene scene;
  FusionConfig cfg = smallConfig();
  cfg.min_observations = 1;
  TsdfVolume precise(cfg), noisy(cfg);
  precise.centreOn({0, 0, 0.1});
  noisy.centreOn({0, 0, 0.1});
  const PinholeCamera cam = testCamera();
  const Eigen::Isometry3d T = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  const auto depth = renderDepth(scene, cam, T);
  precise.integrate(makeFrame(cam, depth, 0.005), T);
  noisy.integrate(makeFrame(cam, depth, 0.04), T);  // band = 3 * 4 cm = 12 cm
  const Eigen::Vector3i g = precise.voxelIndexAt({0.0, 0.0, 0.0 - 0.0001});
  const Eigen::Vector3i above = precise.voxelIndexAt({0.0, 0.0, 0.07});
  ASSERT_NE(noisy.voxel(g), nullptr);
  EXPECT_NEAR(precise.voxel(g)->weight(), std::min(4.0, cfg.max_weight), 1e-2);  // (1 cm / 5 mm)^2
  EXPECT_NEAR(noisy.voxel(g)->weight(), 1.0 / 16, 1e-2);                           // (1 cm / 4 cm)^2
  EXPECT_EQ(precise.voxel(above)->observations, 0);  // 7.5 cm above (9.4 cm along the ray): outside the 4 cm band
  EXPECT_EQ(noisy.voxel(above)->observations, 1);    // inside the widened band
}

TEST(Tsdf, WeightIsCapped) {
  SyntheticScene scene;
  FusionConfig cfg = smallConfig();
  cfg.max_weight = 10;
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.1});
  const PinholeCamera cam = testCamera();
  const Eigen::Isometry3d T = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  const auto depth = renderDepth(scene, cam, T);
  for (int i = 0; i < 6; ++i) vol.integrate(makeFrame(cam, depth, 0.005), T);  // 6 * 4 > 10
  const Voxel* v = vol.voxel(vol.voxelIndexAt({0.0, 0.0, -0.0001}));
  ASSERT_NE(v, nullptr);
  EXPECT_FLOAT_EQ(v->weight(), 10.0f);
  EXPECT_EQ(v->observations, 6);
}

TEST(Tsdf, BadFramesAreRejectedOrIgnored) {
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  const PinholeCamera cam = testCamera();
  std::vector<float> nan_depth(std::size_t(cam.width) * cam.height, NAN);
  const IntegrationStats s = vol.integrate(makeFrame(cam, nan_depth), lookingDown({0, 0, 1}, 0, 0.9));
  EXPECT_EQ(s.valid_pixels, 0);
  EXPECT_EQ(s.voxels_updated, 0);
  EXPECT_EQ(vol.countObserved(), 0);
  std::vector<float> small(10, 1.0f);
  fusion::FusionFrame wrong = makeFrame(cam, small);
  wrong.depth_m.width = 5;
  wrong.depth_m.height = 2;
  EXPECT_THROW(vol.integrate(wrong, Eigen::Isometry3d::Identity()), Error);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_THROW(vol.integrate(makeFrame(cam, nan_depth), bad), Error);
  FusionFrame no_depth;
  no_depth.camera = cam;
  EXPECT_THROW(vol.integrate(no_depth, Eigen::Isometry3d::Identity()), Error);
}

TEST(Raycast, MatchesAnalyticDepthFromANewPose) {
  SyntheticScene scene;
  scene.ground_z = 0.01;
  scene.boxes.push_back({{0.0, -0.3, 0.0}, {0.4, 0.1, 0.2}});
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.2});
  const PinholeCamera cam = testCamera();
  integrateViews(vol, scene, cam, 12);
  const Eigen::Isometry3d T_new = lookingDown({-0.7, 0.2, 1.0}, -0.2, 0.85);
  const auto truth = renderDepth(scene, cam, T_new);
  RaycastImages rc;
  raycast(vol, cam, T_new, RaycastOptions::fromConfig(cfg), rc);
  std::vector<double> errors;
  int truth_valid = 0, normals_checked = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = std::size_t(v) * cam.width + u;
      if (!(truth[i] == truth[i])) continue;
      const Eigen::Vector3d p = T_new * cam.unproject(u, v, truth[i]);
      if (std::abs(p.x()) > 0.9 || std::abs(p.y()) > 0.9) continue;  // outside the fused footprint
      ++truth_valid;
      if (!rc.valid(u, v)) continue;
      errors.push_back(std::abs(rc.depth_m[i] - truth[i]));
      EXPECT_LT((rc.vertex_world[i].cast<double>() - T_new * cam.unproject(u, v, rc.depth_m[i])).norm(), 1e-4);
      if (std::abs(p.x() - 0.2) > 0.25 && std::abs(p.y() + 0.1) > 0.25) {  // plain floor
        EXPECT_GT(rc.normal_world[i].z(), 0.95);
        ++normals_checked;
      }
    }
  ASSERT_GT(truth_valid, 1000);
  EXPECT_GT(double(errors.size()) / truth_valid, 0.9);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.002);
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.01);
  EXPECT_GT(normals_checked, 200);
}

TEST(Heightmap, EquationOneMovesTheMapIntoTheHumanoidFrame) {
  SyntheticScene scene;
  scene.boxes.push_back({{0.1, -0.2, 0.0}, {0.5, 0.2, 0.2}});
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0.2, 0, 0.2});
  const PinholeCamera cam = testCamera();
  integrateViews(vol, scene, cam, 10);
  // The same camera pose in both frames defines the transform (Eq. 1).
  const Eigen::Isometry3d T_CW_cam = lookingDown({-0.9, 0, 1.2}, 0, 0.9);
  const Eigen::Isometry3d T_HW_CW_true = poseFromXYZRPY(1.0, -0.5, 0.3, 0.0, 0.0, 0.35);
  const Eigen::Isometry3d T_HW_cam = T_HW_CW_true * T_CW_cam;
  const Eigen::Isometry3d T_HW_CW = humanoidFromTracking(T_HW_cam, T_CW_cam);
  EXPECT_LT((T_HW_CW.matrix() - T_HW_CW_true.matrix()).norm(), 1e-12);
  const Heightmap map = extractHeightmap(vol, T_HW_CW, HeightmapExtractionOptions::fromConfig(cfg));
  // Every known cell, mapped back into C:W, must agree with the scene.
  int checked = 0;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const Eigen::Vector2d cell = map.geometry.cellCenter(r, c);
      const Eigen::Vector3d p_cw = T_HW_CW.inverse() * Eigen::Vector3d(cell.x(), cell.y(), map.height(r, c));
      const double h = scene.heightAt(p_cw.x(), p_cw.y());
      bool edge = false;
      for (double d : {-0.02, 0.02}) edge = edge || scene.heightAt(p_cw.x() + d, p_cw.y()) != h || scene.heightAt(p_cw.x(), p_cw.y() + d) != h;
      if (edge) continue;
      EXPECT_NEAR(p_cw.z(), h, 0.004);
      ++checked;
    }
  EXPECT_GT(checked, 3000);
  // A tilted relation (1 deg roll) still yields heights of the tilted surface in H:W.
  const Eigen::Isometry3d T_tilt = poseFromXYZRPY(0, 0, 0, 1.0 * M_PI / 180, 0, 0);
  const Heightmap tilted = extractHeightmap(vol, T_tilt, HeightmapExtractionOptions::fromConfig(cfg));
  const auto h_floor = tilted.heightAt(-0.3, 0.6);
  ASSERT_TRUE(h_floor.has_value());
  EXPECT_NEAR(*h_floor, 0.6 * std::tan(1.0 * M_PI / 180), 0.002);
}

// A box 12 cm tall whose far rim hides a strip of floor from 10 views (stereo-like sigma 5 cm:
// a 15 cm band), and what a heightmap of it shows there and on the box.
struct ShadowCells {
  int ghosts = 0;       ///< cells behind the rim more than 2 cm above the floor
  int floor_known = 0;  ///< cells behind the rim on the floor (within 1 cm)
  int top_known = 0;    ///< box-top cells more than 2 cm inside its edges, within 5 mm
};

void integrateShadowViews(TsdfVolume& vol, const SyntheticScene& scene) {
  const PinholeCamera cam = testCamera();
  vol.centreOn({0.4, 0, 0.25});
  for (int i = 0; i < 10; ++i) {
    const Eigen::Isometry3d T = lookingDown({-0.9 + 0.01 * i, 0.02 * std::sin(i), 1.2}, 0.0, 50.0 * M_PI / 180);
    vol.integrate(makeFrame(cam, renderDepth(scene, cam, T), 0.05), T);
  }
}

SyntheticScene shadowScene() {
  SyntheticScene scene;
  scene.ground_z = 0.0;
  scene.boxes.push_back({{0.2, -0.3, 0.0}, {0.5, 0.3, 0.12}});
  return scene;
}

ShadowCells shadowCells(const Heightmap& map) {
  ShadowCells n;
  for (double x = 0.53; x < 0.75; x += 0.01)
    for (double y = -0.25; y < 0.25; y += 0.01) {
      const auto h = map.heightAt(x, y);
      if (!h) continue;
      n.ghosts += *h > 0.02;
      n.floor_known += std::abs(*h) < 0.01;
    }
  for (double x = 0.23; x < 0.47; x += 0.01)
    for (double y = -0.27; y < 0.27; y += 0.01) {
      const auto h = map.heightAt(x, y);
      n.top_known += h && std::abs(*h - 0.12) < 0.005;
    }
  return n;
}

// Behind the rim the voxels are updated only from behind it, and the free space seen over the
// rim sits right above them: the first + to - crossing of a column is then the shadow's edge, a
// ghost slope falling away from the rim. The crossing-step gate leaves those cells unknown.
TEST(Heightmap, OcclusionShadowBehindARimIsNotASurface) {
  FusionConfig cfg = smallConfig();
  cfg.min_weight = 0.05;
  cfg.rim_behind_factor = 0.0;  // the band's own limit at rims (next test) would leave no ghost to gate
  TsdfVolume vol(cfg);
  integrateShadowViews(vol, shadowScene());
  auto cells = [&](double max_step_voxels) {
    cfg.heightmap_max_crossing_step_voxels = max_step_voxels;
    const ShadowCells n = shadowCells(extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg)));
    EXPECT_GT(n.top_known, 0.95 * 24 * 54) << max_step_voxels;  // the box top itself stays
    return n;
  };
  const ShadowCells ungated = cells(0.0);
  ASSERT_GT(ungated.ghosts, 100) << "the scene must produce a shadow ghost without the gate";
  const ShadowCells gated = cells(3.0);
  EXPECT_EQ(gated.ghosts, 0);
  EXPECT_GE(gated.floor_known, ungated.floor_known);  // the floor beyond the shadow is still found
}

// The same shadow from what the frames measured: no view puts a point behind the rim, so with
// fusion.heightmap_min_seen_frames the columns there stay unknown even without the crossing
// gate, while the box top and the floor beyond the shadow (both measured) keep their cells.
TEST(Heightmap, ColumnsNoMeasuredPointFellOnStayUnknown) {
  auto fuse = [](int min_seen) {
    FusionConfig cfg = smallConfig();
    cfg.min_weight = 0.05;
    cfg.heightmap_max_crossing_step_voxels = 0.0;  // no gate: the seen columns alone decide
    cfg.heightmap_min_seen_frames = min_seen;
    TsdfVolume vol(cfg);
    integrateShadowViews(vol, shadowScene());
    return shadowCells(extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg)));
  };
  const ShadowCells all = fuse(0), seen = fuse(2);
  ASSERT_GT(all.ghosts, 100) << "the scene must produce a shadow ghost without the gate";
  EXPECT_EQ(seen.ghosts, 0) << "ghost cells behind the rim";
  EXPECT_GE(seen.floor_known, all.floor_known - 5) << "the floor beyond the shadow";
  EXPECT_GT(seen.floor_known, 100);
  EXPECT_GT(seen.top_known, 0.95 * 24 * 54) << "the box top";
}

// Each frame counts once per column however many of its points land there; the count follows
// the window (a column that leaves and comes back starts from zero) and is only kept when asked.
TEST(Tsdf, SeenColumnsCountFramesAndLeaveWithTheWindow) {
  SyntheticScene scene;
  scene.ground_z = 0.0;
  const PinholeCamera cam = testCamera();
  const Eigen::Isometry3d T = lookingDown({-0.5, 0.0, 1.2}, 0.0, 50.0 * M_PI / 180);
  const auto depth = renderDepth(scene, cam, T);
  FusionConfig cfg = smallConfig();
  cfg.heightmap_min_seen_frames = 1;
  TsdfVolume vol(cfg);
  vol.centreOn({0.4, 0, 0.25});
  for (int i = 0; i < 3; ++i) vol.integrate(makeFrame(cam, depth, 0.01), T);
  // The optical axis meets the floor 1.2 / tan(50 deg) = 1.0 m ahead of the camera.
  const Eigen::Vector3i g = vol.voxelIndexAt({0.5, 0.0, 0.0});
  EXPECT_EQ(vol.columnSeenFrames(g.x(), g.y()), 3u);
  const Eigen::Vector3i behind = vol.voxelIndexAt({-0.45, 0.0, 0.0});  // under the camera: out of view
  EXPECT_EQ(vol.columnSeenFrames(behind.x(), behind.y()), 0u);
  const Eigen::Vector3d centre = vol.centre();
  vol.centreOn(centre + Eigen::Vector3d(8.0, 0, 0));
  EXPECT_EQ(vol.columnSeenFrames(g.x(), g.y()), 0u) << "outside the window";
  vol.centreOn(centre);
  EXPECT_EQ(vol.columnSeenFrames(g.x(), g.y()), 0u) << "a column that left the window starts unseen";
  vol.integrate(makeFrame(cam, depth, 0.01), T);
  EXPECT_EQ(vol.columnSeenFrames(g.x(), g.y()), 1u);

  FusionConfig off = smallConfig();
  TsdfVolume uncounted(off);
  uncounted.centreOn({0.4, 0, 0.25});
  uncounted.integrate(makeFrame(cam, depth, 0.01), T);
  EXPECT_EQ(uncounted.columnSeenFrames(g.x(), g.y()), 0u);
  HeightmapExtractionOptions opts = HeightmapExtractionOptions::fromConfig(off);
  opts.min_seen_frames = 2;
  EXPECT_THROW(extractHeightmap(uncounted, Eigen::Isometry3d::Identity(), opts), Error);
}

// The same shadow, from its cause: near the rim the band behind the box top runs past the rim
// into the shadow, where only the free space seen over the rim answers it. With the band behind
// a pixel limited by its image distance to the depth jump (fusion.rim_behind_factor), no ghost
// forms even without the crossing gate, the top keeps its cells and the floor beyond is found.
TEST(Tsdf, TheBandBehindATopStopsAtItsRim) {
  auto fuse = [](double rim_factor) {
    FusionConfig cfg = smallConfig();
    cfg.min_weight = 0.05;
    cfg.rim_behind_factor = rim_factor;
    cfg.heightmap_max_crossing_step_voxels = 0.0;  // no gate: the band alone decides
    TsdfVolume vol(cfg);
    integrateShadowViews(vol, shadowScene());
    return shadowCells(extractHeightmap(vol, Eigen::Isometry3d::Identity(), HeightmapExtractionOptions::fromConfig(cfg)));
  };
  const ShadowCells unlimited = fuse(0.0), limited = fuse(1.0);
  ASSERT_GT(unlimited.ghosts, 100) << "the scene must produce a shadow ghost with an unlimited band";
  EXPECT_EQ(limited.ghosts, 0) << "ghost cells behind the rim";
  EXPECT_GE(limited.floor_known, unlimited.floor_known) << "the floor beyond the shadow";
  EXPECT_GT(limited.top_known, 0.95 * 24 * 54) << "the box top";
}

// The walking loop asks for a sub-window of the volume every replan: the extraction must scan
// only the columns that sub-window reaches and give exactly the cells of the full extraction.
TEST(Heightmap, SubWindowEqualsTheFullExtraction) {
  SyntheticScene scene;
  scene.boxes.push_back({{0.1, -0.3, 0.0}, {0.5, 0.1, 0.153}});
  scene.boxes.push_back({{0.6, -0.2, 0.0}, {0.9, 0.3, 0.282}});
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0.2, 0, 0.25});
  integrateViews(vol, scene, testCamera(), 12);
  const HeightmapExtractionOptions full_opts = HeightmapExtractionOptions::fromConfig(cfg);
  // Level with a yaw and offset, and tilted (roll 1 deg, pitch 3 deg) as Eq. 1 can give.
  for (const Eigen::Isometry3d& T_HW_CW :
       {poseFromXYZRPY(0.4, -0.2, 0.1, 0, 0, 0.3), poseFromXYZRPY(0.1, 0.05, -0.05, 1.0 * M_PI / 180, 3.0 * M_PI / 180, 0.1)}) {
    HeightmapExtractor extractor;
    const Heightmap full = extractor.extract(vol, T_HW_CW, full_opts);
    const int full_columns = extractor.scannedColumns();
    ASSERT_GT(full.coverage(), 0.2);
    // A window of 40% x 50% of the full grid (on the full grid's lattice), and one that sticks
    // out of the volume's footprint.
    const int r0s[2] = {full.geometry.rows / 4, -10}, c0s[2] = {full.geometry.cols / 3, full.geometry.cols - 30};
    for (int k = 0; k < 2; ++k) {
      GridGeometry sub = full.geometry;
      sub.rows = full.geometry.rows / 2;
      sub.cols = full.geometry.cols * 2 / 5;
      sub.origin = full.geometry.origin + Eigen::Vector2d(c0s[k], r0s[k]) * full.geometry.resolution_m;
      HeightmapExtractionOptions opts = full_opts;
      opts.geometry = sub;
      const Heightmap part = extractor.extract(vol, T_HW_CW, opts);
      ASSERT_EQ(part.geometry, sub);
      if (k == 0) {
        // In proportion to the sub-window: its C:W bounding box (the yaw of 0.3 rad makes it about
        // 1.6 x the window's area) plus a margin, well below the whole window.
        EXPECT_LT(extractor.scannedColumns(), 1.8 * sub.rows * sub.cols);
        EXPECT_LT(extractor.scannedColumns(), 0.6 * full_columns);
      }
      int compared = 0, known = 0;
      for (int r = 0; r < sub.rows; ++r)
        for (int c = 0; c < sub.cols; ++c) {
          const int fr = r + r0s[k], fc = c + c0s[k];
          if (!full.geometry.inside(fr, fc)) {
            EXPECT_FALSE(part.known(r, c)) << "cell " << r << "," << c << " outside the volume's footprint";
            continue;
          }
          ++compared;
          ASSERT_EQ(part.known(r, c), full.known(fr, fc)) << "cell " << r << "," << c;
          if (!part.known(r, c)) continue;
          ++known;
          EXPECT_NEAR(part.height(r, c), full.height(fr, fc), 1e-6);
          EXPECT_NEAR(part.variance(r, c), full.variance(fr, fc), 1e-9);
          EXPECT_EQ(part.observations(r, c), full.observations(fr, fc));
          if (std::isfinite(full.normal_z(fr, fc))) {
            EXPECT_NEAR(part.normal_x(r, c), full.normal_x(fr, fc), 1e-6);
            EXPECT_NEAR(part.normal_z(r, c), full.normal_z(fr, fc), 1e-6);
          } else {
            EXPECT_FALSE(std::isfinite(part.normal_z(r, c)));
          }
        }
      EXPECT_GT(compared, 1000);
      EXPECT_GT(known, 500);
    }
  }
}

TEST(Mesh, PlaneVerticesLieOnThePlane) {
  SyntheticScene scene;
  scene.ground_z = 0.033;
  FusionConfig cfg = smallConfig();
  TsdfVolume vol(cfg);
  vol.centreOn({0, 0, 0.1});
  integrateViews(vol, scene, testCamera(), 8);
  const TriangleMesh mesh = extractMesh(vol, cfg.min_weight, cfg.min_observations);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  double max_err = 0;
  for (const auto& v : mesh.vertices) max_err = std::max(max_err, std::abs(v.z() - 0.033));
  EXPECT_LT(max_err, 0.003);
  // Triangles face up (towards free space).
  int up = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    up += n.z() > 0;
  }
  EXPECT_GT(up, 0.99 * mesh.triangles.size());
}

}  // namespace
}  // namespace footfall::fusion
