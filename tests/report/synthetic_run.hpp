#pragma once
// A short synthetic walking record for the report and browser tests: a course of cinder-block
// rows with a gap, a noisy "stereo" map and a coarser "LIDAR" map of it, one region per block
// top, alternating footsteps and three replannings.

#include <cmath>
#include <random>

#include "footfall/core/polygon.hpp"
#include "footfall/eval/map_error.hpp"
#include "footfall/io/run_record.hpp"

namespace footfall::test {

struct Block {
  double x0, x1, y0, y1, z;
};

inline std::vector<Block> syntheticBlocks() {
  // Rows along x: floor, two block rows, a gap (no block), a higher row, floor again.
  return {{0.0, 0.6, -0.5, 0.5, 0.0},   {0.6, 1.0, -0.5, 0.5, 0.15}, {1.0, 1.4, -0.5, 0.5, 0.30},
          {1.6, 2.0, -0.5, 0.5, 0.20},  {2.0, 2.4, -0.5, 0.5, 0.05}, {2.4, 3.0, -0.5, 0.5, 0.0}};
}

inline Heightmap syntheticTruth(double resolution_m = 0.02) {
  Heightmap map = Heightmap::allocate(GridGeometry::covering(0.0, 3.0, -0.6, 0.6, resolution_m));
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      float h = -0.4f;  // the gap floor and the sides are far below
      for (const auto& b : syntheticBlocks())
        if (p.x() >= b.x0 && p.x() < b.x1 && p.y() >= b.y0 && p.y() < b.y1) h = static_cast<float>(b.z);
      map.height(r, c) = h;
      map.variance(r, c) = 0.0f;
      map.observations(r, c) = 1;
      map.normal_x(r, c) = 0.0f;
      map.normal_y(r, c) = 0.0f;
      map.normal_z(r, c) = 1.0f;
    }
  return map;
}

inline Heightmap noisyCopy(const Heightmap& truth, double bias_m, double sigma_m, double unknown_fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(bias_m, sigma_m);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Heightmap map = truth;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (u(rng) < unknown_fraction) {
        map.height(r, c) = std::nanf("");
        map.observations(r, c) = 0;
        continue;
      }
      map.height(r, c) = static_cast<float>(truth.height(r, c) + noise(rng));
      map.variance(r, c) = static_cast<float>(sigma_m * sigma_m);
      map.observations(r, c) = 10;
    }
  return map;
}

inline SafeRegion blockRegion(int id, const Block& b, double margin_m = 0.02) {
  SafeRegion region;
  region.id = id;
  region.plane = Plane::fromPointNormal(Eigen::Vector3d(b.x0, b.y0, b.z), Eigen::Vector3d::UnitZ());
  region.polygon = ConvexPolygon2::fromVertices({{b.x0 + margin_m, b.y0 + margin_m}, {b.x1 - margin_m, b.y0 + margin_m},
                                                 {b.x1 - margin_m, b.y1 - margin_m}, {b.x0 + margin_m, b.y1 - margin_m}});
  // Foot-centre half-spaces: the polygon shrunk by half the 0.21 x 0.11 contact patch.
  const Halfspaces2 h = region.polygon.minkowskiShrink(ConvexPolygon2::rectangle(0.21, 0.11)).halfspaces();
  region.A.resize(h.size() + 2, 3);
  region.b.resize(h.size() + 2);
  for (int i = 0; i < h.size(); ++i) {
    region.A.row(i) << h.A(i, 0), h.A(i, 1), 0.0;
    region.b(i) = h.b(i);
  }
  region.yaw_min_rad = -0.2;
  region.yaw_max_rad = 0.2;
  region.A.row(h.size()) << 0, 0, 1;
  region.b(h.size()) = region.yaw_max_rad;
  region.A.row(h.size() + 1) << 0, 0, -1;
  region.b(h.size() + 1) = -region.yaw_min_rad;
  region.area_m2 = region.polygon.area();
  region.mean_observations = 10;
  return region;
}

inline io::RunRecord syntheticRun(double resolution_m = 0.02) {
  io::RunRecord rec;
  const Heightmap truth = syntheticTruth(resolution_m);
  rec.ground_truth = truth;
  rec.heightmap = noisyCopy(truth, 0.004, 0.009, 0.05, 7);
  rec.lidar = noisyCopy(truth, -0.002, 0.02, 0.3, 11);
  const auto blocks = syntheticBlocks();
  for (std::size_t i = 0; i < blocks.size(); ++i) rec.regions.regions.push_back(blockRegion(static_cast<int>(i), blocks[i]));

  // Footsteps: two per block row, alternating sides, one of them (index 5) marked unsafe.
  double t = 0.0;
  int index = 0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const Block& b = blocks[i];
    for (int k = 0; k < 2; ++k) {
      io::ExecutedStep s;
      s.index = index;
      s.time_s = t;
      s.step.side = index % 2 == 0 ? Side::Left : Side::Right;
      const double x = b.x0 + (b.x1 - b.x0) * (k == 0 ? 0.35 : 0.65);
      s.step.position = Eigen::Vector3d(x, s.step.side == Side::Left ? 0.13 : -0.13, b.z);
      s.step.region_id = static_cast<int>(i);
      // As commanded in the (drifted) humanoid frame: 1 cm off the landing.
      s.commanded = s.step;
      s.commanded->position.x() += 0.01;
      s.plan_index = index < 2 ? -1 : std::min(2, (index - 2) / 3);
      s.safety.supported_fraction = 1.0;
      s.safety.height_error_m = 0.004;
      s.safety.normal_error_deg = 0.5;
      if (index == 5) {
        s.safety.supported_fraction = 0.82;
        s.safety.height_error_m = 0.031;
        s.safety.safe = false;
      }
      rec.steps.push_back(s);
      ++index;
      t += 0.8;
    }
  }

  for (int p = 0; p < 3; ++p) {
    io::ReplanRecord r;
    r.index = p;
    r.time_s = 1.6 + 2.4 * p;
    r.swing_side = p % 2 == 0 ? Side::Left : Side::Right;
    r.predicted_stance = {rec.steps[static_cast<std::size_t>(2 + 3 * p)].step, rec.steps[static_cast<std::size_t>(3 + 3 * p)].step};
    for (std::size_t i = static_cast<std::size_t>(p); i < std::min<std::size_t>(blocks.size(), p + 4); ++i)
      r.regions.regions.push_back(blockRegion(static_cast<int>(i), blocks[i]));
    for (std::size_t k = static_cast<std::size_t>(4 + 3 * p); k < std::min<std::size_t>(rec.steps.size(), 4 + 3 * p + 5); ++k)
      r.plan.steps.push_back(rec.steps[k].step);
    r.plan.cost = 10.0 - p;
    r.plan.optimal = true;
    r.plan.solve_time_ms = 12.0 + 3.0 * p;
    r.solver = {"miqp-bnb", "optimal", 40 + 10 * p, 0.0};
    r.goal = Eigen::Vector3d(3.5, 0.0, 0.0);
    r.latency_ms = 20.0 + 7.0 * p;
    r.stage_ms = {{"segmentation", 8.0 + p}, {"planning", 12.0 + 3.0 * p}};
    r.accepted = true;
    r.vantage = p == 1;
    r.used_footholds = p == 2;
    r.T_world_camera = Eigen::Isometry3d::Identity();
    // OpenCV camera axes: x right, y down, z forward; looking along +x, pitched 0.9 rad down.
    const double a = 0.9;
    const Eigen::Vector3d forward(std::cos(a), 0.0, -std::sin(a)), right(0.0, -1.0, 0.0);
    r.T_world_camera->linear().col(0) = right;
    r.T_world_camera->linear().col(1) = forward.cross(right);
    r.T_world_camera->linear().col(2) = forward;
    r.T_world_camera->translation() = Eigen::Vector3d(0.3 + 0.8 * p, 0.0, 1.6);
    rec.replans.push_back(r);
  }

  for (int k = 0; k <= 40; ++k) {
    io::TrajectorySample s;
    s.time_s = 0.25 * k;
    s.T_world_body = Eigen::Isometry3d::Identity();
    s.T_world_body.translation() = Eigen::Vector3d(0.07 * k, 0.01 * std::sin(k), 0.9);
    rec.trajectory.push_back(s);
  }

  io::RunMetrics& m = rec.metrics;
  m.course = "synthetic-blocks";
  m.perception = "stereo";
  m.seed = 1;
  m.completed = true;
  m.steps = static_cast<int>(rec.steps.size());
  m.unsafe_steps = 1;
  m.distance_m = 2.8;
  m.sim_time_s = t;
  m.wall_time_s = 3.0;
  m.mean_speed_mps = m.distance_m / m.sim_time_s;
  m.latency_ms = {27.0, 33.3, 34.0};
  m.stage_ms = {{"segmentation", {9.0, 9.9, 10.0}}, {"planning", {15.0, 17.7, 18.0}}, {"fusion", {30.0, 41.0, 45.0}}};
  const eval::GridMask mask = eval::mapErrorMask(rec.heightmap.geometry, rec.regions);
  auto summary = [&](const Heightmap& map) {
    const auto s = eval::heightErrorStats(map, truth, &mask);
    return io::MapErrorSummary{s.mean_m, s.std_m, s.p95_abs_m, s.coverage, s.cells};
  };
  m.map_error_m = summary(rec.heightmap);
  m.lidar_map_error_m = summary(*rec.lidar);
  m.state_drift_m = 0.012;
  return rec;
}

}  // namespace footfall::test
