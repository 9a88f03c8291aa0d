#pragma once
// LIDAR perception of the simulated closed loop: the head's spinning laser (sim/lidar.hpp) scans
// line by line at `sim.lidar.lines_per_s` of simulated time, each line from the head pose of its
// own instant; the points go, through the state estimate of that instant, into an accumulator in
// the state estimator's frame H:W (as a kinematically registered laser map is built on the robot;
// the paper's LIDAR reference, Sect. IV-A). The accumulator keeps the moments of the returns per
// cell; a snapshot cell's height is a least-squares plane fit to the returns of the
// (2k+1) x (2k+1) cells around it (sim.lidar.map_fit_half_width_cells), evaluated at the cell
// centre, because a sweep puts only about one return in a 1.5 cm cell at 2 m. Its variance is
// the fit's residual spread (an edge or a riser in the window shows up there) and its
// observation count the number of returns. The ground the legs hide at the start takes the
// feet's plane (autonomy.start_ground_prior_radius_m), as for stereo.

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "footfall/autonomy/interfaces.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/footfall_config.hpp"

namespace footfall::closedloop {

class LidarPerception : public autonomy::Perception {
 public:
  LidarPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler);
  void advanceTo(double t_s) override;
  double currentTime() const override;
  /// The map on the fusion window around the latest head pose.
  std::shared_ptr<const Heightmap> snapshot() override;
  std::shared_ptr<const Heightmap> snapshotWindow(const autonomy::MapWindow& window) override;
  /// One spindle revolution: the ground near the feet is scanned with the fan pointing down,
  /// half a revolution after the fan pointing up scanned the ground farther ahead.
  double warmupTime() const override { return 360.0 / config_.sim.lidar.spin_rate_deg_s; }
  /// The map of every cell scanned so far (H:W, `sim.lidar.heightmap_resolution_m`).
  Heightmap accumulated() const;
  /// Points accumulated so far.
  std::int64_t pointCount() const;

 private:
  /// The cells `window` of the map on grid `full` (a sub-grid of it). Caller holds mutex_.
  Heightmap build(const GridGeometry& full, const GridGeometry& window) const;
  std::shared_ptr<const Heightmap> snapshotOn(const GridGeometry& full, const GridGeometry& window) const;

  const sim::World& world_;
  const SimRobot& robot_;
  Config config_;
  Profiler& profiler_;
  GridGeometry grid_;  ///< accumulator geometry, H:W
  mutable std::mutex mutex_;
  /// Per cell: n, sx, sy, sz, sxx, sxy, syy, sxz, syz, szz of the returns, x and y relative to
  /// the cell centre.
  std::vector<std::array<double, 10>> moments_;
  std::int64_t points_ = 0;
  std::int64_t next_line_ = 0;
  double time_s_ = -1.0;
  autonomy::Stance start_stance_;  ///< state-estimator frame, for the start ground prior
  Eigen::Isometry3d last_estimate_camera_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> line_points_;  ///< scratch, perception thread only
};

}  // namespace footfall::closedloop
