#pragma once
// Simulated spinning planar LIDAR of the Multisense SL (a Hokuyo scanner on a spindle): scan
// lines at a fixed rate, each a fan of beams in a plane that contains the spindle axis, the
// plane rotating with the spindle. A sweep (half a revolution) accumulates into a point cloud
// and a heightmap with holes filled by local smoothing (the paper's LIDAR reference, Sect. IV-A).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/heightmap.hpp"
#include "footfall/sim/config.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {

/// Scan lines in one sweep (half a spindle revolution).
int lidarLinesPerSweep(const SimLidarConfig& config);

/// Appends the points (world frame) of scan line `line` (spindle angle spin_rate * line /
/// lines_per_s) from a sensor at T_world_sensor to `out`. Deterministic for (seed, line).
void simulateLidarLine(const RayScene& scene, const Eigen::Isometry3d& T_world_sensor, const SimLidarConfig& config,
                       std::int64_t line, int seed, std::vector<Eigen::Vector3f>& out);

/// Points (world frame) of one sweep from a sensor at T_world_sensor whose spindle is the
/// sensor's x axis. Deterministic for the seed.
std::vector<Eigen::Vector3f> simulateLidarSweep(const RayScene& scene, const Eigen::Isometry3d& T_world_sensor,
                                                const SimLidarConfig& config, int seed);

/// Mean height of the points per cell (variance = sample variance, observations = count), then
/// `hole_fill_iterations` passes that fill empty cells with >= 3 known neighbours by their mean.
Heightmap lidarHeightmap(const std::vector<Eigen::Vector3f>& points, const GridGeometry& geometry, int hole_fill_iterations);

}  // namespace footfall::sim
