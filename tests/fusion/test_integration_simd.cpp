// The AVX2 voxel kernel of TsdfVolume::integrate against the portable loop: the same volume,
// bit for bit, on frames that exercise every branch (band, occlusion, carving, holes, image
// borders, per-pixel sigma, the weight cap, the rim limit).
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/fusion/raycast.hpp"
#include "footfall/fusion/tsdf_volume.hpp"
#include "fusion/synthetic_scene.hpp"

namespace footfall::fusion {
namespace simd_test {

using test::lookingDown;
using test::makeFrame;
using test::renderDepth;
using test::SyntheticScene;

struct Run {
  std::vector<IntegrationStats> stats;
  std::int64_t observed = 0;
};

/// Integrates a sequence over a scene whose box moves away half-way (so carving erases it),
/// with noisy depth, holes, and a per-pixel sigma growing with depth.
Run integrateSequence(TsdfVolume& vol) {
  const PinholeCamera cam = PinholeCamera::fromFov(200, 150, 80.0 * M_PI / 180, 65.0 * M_PI / 180);
  Run run;
  for (int i = 0; i < 24; ++i) {
    SyntheticScene scene;
    scene.ground_z = 0.013;
    scene.boxes.push_back({{0.1, -0.3, 0.0}, {0.4, 0.05, 0.153}});
    scene.boxes.push_back({{-0.2, 0.2, 0.0}, {0.05, 0.5, 0.282}});
    if (i < 12) scene.boxes.push_back({{0.5, -0.1, 0.0}, {0.8, 0.3, 0.21}});  // removed later
    const Eigen::Isometry3d T = lookingDown({-0.9 + 0.03 * i, 0.1 * std::sin(0.4 * i), 1.2 + 0.02 * std::cos(i)}, 0.1 * std::sin(0.3 * i),
                                            0.85 + 0.05 * std::sin(0.7 * i));
    std::vector<float> depth = renderDepth(scene, cam, T);
    std::vector<float> sigma(depth.size());
    for (std::size_t k = 0; k < depth.size(); ++k) {
      // deterministic noise of a few mm, holes on a sparse lattice, one NaN sigma
      const double n = std::sin(12.9898 * double(k) + 78.233 * i) * 43758.5453;
      const double noise = 0.004 * (n - std::floor(n) - 0.5);
      if (std::isfinite(depth[k])) depth[k] += static_cast<float>(noise * depth[k]);
      if ((k * 7 + i) % 53 == 0) depth[k] = NAN;
      sigma[k] = std::isfinite(depth[k]) ? 0.002f + 0.004f * depth[k] * depth[k] : 0.01f;
    }
    sigma[17] = NAN;
    FusionFrame frame = makeFrame(cam, depth);
    frame.sigma_m = {sigma.data(), cam.width, cam.height, 0};
    run.stats.push_back(vol.integrate(frame, T));
  }
  run.observed = vol.countObserved();
  return run;
}

void expectSameVolumes(const FusionConfig& base) {
  FusionConfig portable = base, simd = base;
  portable.simd = false;
  simd.simd = true;
  TsdfVolume a(portable), b(simd);
  a.centreOn({0.2, 0, 0.2});
  b.centreOn({0.2, 0, 0.2});
  ASSERT_FALSE(a.usesSimd());
  if (!b.usesSimd()) GTEST_SKIP() << "this CPU has no AVX2: only the portable integration runs here";
  const Run ra = integrateSequence(a), rb = integrateSequence(b);
  ASSERT_GT(ra.observed, 20000);
  EXPECT_EQ(ra.observed, rb.observed);
  std::int64_t carved = 0;
  for (std::size_t i = 0; i < ra.stats.size(); ++i) {
    EXPECT_EQ(ra.stats[i].voxels_updated, rb.stats[i].voxels_updated) << "frame " << i;
    EXPECT_EQ(ra.stats[i].voxels_carved, rb.stats[i].voxels_carved) << "frame " << i;
    carved += ra.stats[i].voxels_carved;
  }
  if (base.carve_free_space) {
    EXPECT_GT(carved, 1000);
  }
  const Eigen::Vector3i o = a.originVoxel(), n = a.dims();
  std::int64_t differing = 0, with_max_weight = 0;
  const auto max_q = static_cast<std::uint16_t>(base.max_weight * Voxel::kWeightScale + 0.5);
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const Eigen::Vector3i g = o + Eigen::Vector3i(x, y, z);
        const Voxel *va = a.voxel(g), *vb = b.voxel(g);
        const bool differ = std::memcmp(va, vb, sizeof(Voxel)) != 0;
        if (differ && differing < 5)
          ADD_FAILURE() << "voxel " << g.transpose() << ": portable (" << va->sdf_m << ", " << va->weight_q << ", " << va->observations
                        << ") simd (" << vb->sdf_m << ", " << vb->weight_q << ", " << vb->observations << ")";
        differing += differ;
        with_max_weight += va->weight_q == max_q;
      }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(with_max_weight, 100);  // the cap was reached
  // The per-block summaries (data, minimum SDF) steer the raycast's empty-space skipping: the
  // same images from both volumes.
  const PinholeCamera cam = PinholeCamera::fromFov(120, 90, 80.0 * M_PI / 180, 65.0 * M_PI / 180);
  const Eigen::Isometry3d T = lookingDown({-0.5, 0.05, 1.2}, 0.05, 0.9);
  RaycastImages ia, ib;
  raycast(a, cam, T, RaycastOptions::fromConfig(base), ia);
  raycast(b, cam, T, RaycastOptions::fromConfig(base), ib);
  int hits = 0, same = 0;
  for (std::size_t k = 0; k < ia.depth_m.size(); ++k) {
    hits += ia.depth_m[k] > 0;
    same += std::memcmp(&ia.depth_m[k], &ib.depth_m[k], sizeof(float)) == 0;
  }
  EXPECT_GT(hits, int(ia.depth_m.size() / 2));
  EXPECT_EQ(same, int(ia.depth_m.size()));
}

TEST(TsdfSimd, SameVolumeAsThePortableLoop) {
  FusionConfig c;
  c.volume_size_m = {2.56, 2.56, 0.64};
  c.max_weight = 20;
  expectSameVolumes(c);
}

TEST(TsdfSimd, SameVolumeWithoutCarvingAndWithTheRimLimit) {
  FusionConfig c;
  c.volume_size_m = {2.56, 2.56, 0.64};
  c.max_weight = 20;
  c.carve_free_space = false;
  expectSameVolumes(c);
  c.carve_free_space = true;
  c.rim_behind_factor = 1.0;
  expectSameVolumes(c);
}

/// The raycast's AVX2 march (eight rays per register) against the scalar march: the same depth,
/// vertex and normal images bit for bit, over a window that has moved (non-zero ring offsets),
/// from views that start inside and outside the window, graze box sides, look up at back faces
/// and run off the window's edge, at sizes that leave partial pixel tiles.
TEST(RaycastSimd, SameImagesAsTheScalarMarch) {
  FusionConfig c;
  c.volume_size_m = {2.56, 2.56, 0.64};
  c.max_weight = 20;
  c.simd = false;
  TsdfVolume vol(c);
  vol.centreOn({0.2, 0, 0.2});
  integrateSequence(vol);
  vol.centreOn({0.55, -0.25, 0.25});  // keeps most of the data, shifts every axis's ring offset
  ASSERT_TRUE((vol.ringOffset().array() != 0).all()) << vol.ringOffset().transpose();
  integrateSequence(vol);
  RaycastOptions base = RaycastOptions::fromConfig(c);
  struct View {
    int width, height;
    Eigen::Isometry3d T;
  };
  const double deg = M_PI / 180;
  std::vector<View> views = {
      {97, 73, lookingDown({-0.5, 0.05, 1.2}, 0.05, 0.9)},   // above the window, looking down
      {160, 120, lookingDown({-0.9, -0.4, 0.45}, 0.4, 0.3)},  // inside the window, grazing
      {128, 96, lookingDown({0.3, 0.1, 0.8}, -2.0, 1.2)},    // steep, other heading
      {101, 77, lookingDown({-1.4, 0.6, 0.35}, -0.5, 0.05)},  // outside, nearly level: box sides, window edge
  };
  // Looking up from below the ground: back faces only.
  Eigen::Isometry3d up = lookingDown({0.0, 0.0, -0.05}, 0.0, 0.0);
  up.linear() = up.linear() * Eigen::AngleAxisd(-60 * deg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  views.push_back({90, 70, up});
  int total_hits = 0;
  for (int variant = 0; variant < 3; ++variant) {
    RaycastOptions o = base;
    if (variant == 1) o.min_observations = 1;
    if (variant == 2) o.min_weight = 3.0, o.unknown_step_m = 0.013;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const PinholeCamera cam = PinholeCamera::fromFov(views[v].width, views[v].height, 80.0 * deg, 65.0 * deg);
      RaycastImages scalar, simd;
      o.simd = false;
      raycast(vol, cam, views[v].T, o, scalar);
      o.simd = true;
      raycast(vol, cam, views[v].T, o, simd);
      int hits = 0, differing = 0;
      for (std::size_t k = 0; k < scalar.depth_m.size(); ++k) {
        hits += scalar.depth_m[k] > 0;
        const bool same = std::memcmp(&scalar.depth_m[k], &simd.depth_m[k], sizeof(float)) == 0 &&
                          std::memcmp(scalar.vertex_world[k].data(), simd.vertex_world[k].data(), 3 * sizeof(float)) == 0 &&
                          std::memcmp(scalar.normal_world[k].data(), simd.normal_world[k].data(), 3 * sizeof(float)) == 0;
        if (!same && differing < 3)
          ADD_FAILURE() << "variant " << variant << " view " << v << " pixel " << k << ": depth " << scalar.depth_m[k] << " vs " << simd.depth_m[k];
        differing += !same;
      }
      EXPECT_EQ(differing, 0) << "variant " << variant << " view " << v;
      if (v < 3) {
        EXPECT_GT(hits, int(scalar.depth_m.size() / 3)) << "variant " << variant << " view " << v;
      }
      total_hits += hits;
    }
  }
  EXPECT_GT(total_hits, 50000);
}

}  // namespace simd_test
}  // namespace footfall::fusion
