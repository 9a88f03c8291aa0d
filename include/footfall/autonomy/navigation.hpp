#pragma once
// Navigation goal and end-of-course detection (paper Sect. II-A: the goal is placed 1 m beyond
// the farthest region seen, along the direction of travel).

#include <optional>

#include <Eigen/Core>

#include "footfall/autonomy/interfaces.hpp"
#include "footfall/core/robot.hpp"

namespace footfall::autonomy {

/// Farthest extent of any region along `heading_rad` (projection of polygon vertices, or of
/// the half-space polygon when no display polygon is stored); nullopt for an empty set.
std::optional<double> farthestRegionExtent(const RegionSet& regions, double heading_rad);

/// Goal (x, y, yaw): `beyond_m` past the farthest region along the heading, laterally on the
/// line along the heading through `line_origin_xy` (the walk keeps the line through its start, so
/// the lateral drift of the steps does not carry the goal towards the edge of the course);
/// nullopt when there are no regions.
std::optional<Eigen::Vector3d> navigationGoal(const RegionSet& regions, const Eigen::Vector2d& line_origin_xy, double heading_rad,
                                              double beyond_m);

/// True if some region reaches more than `margin_m` past the leading foot along the heading,
/// i.e. there is still terrain ahead to walk onto.
bool regionsAhead(const RegionSet& regions, const Stance& stance, double heading_rad, double margin_m);

/// The regions a plan from `stance` can use: within `reach_m` of the stance midpoint and with a
/// yaw interval that comes within `yaw_window_rad` of the heading; regions under either foot are
/// always kept. Ids are preserved.
RegionSet regionsWithinReach(const RegionSet& regions, const Stance& stance, double heading_rad, double reach_m,
                             double yaw_window_rad);

/// Appends, for each foot of `stance`, a foothold region: the foot's own pose (within
/// `half_size_m` in x and y and `half_yaw_rad` in yaw) on the plane through it along its normal,
/// with ids after the largest in `regions`. Where a foot stands (or a validated step put it) it is
/// supported, even when the map under it has gone (the legs hide it, a region shrank): the
/// planner can then always put a foot back where it was instead of finding no region within one
/// step, and the robot marks time or backs away rather than halting. Feet with a non-finite pose
/// or a normal not pointing up are skipped; a non-positive half size or a negative half yaw is
/// an Error(Input).
void addStanceFootholds(RegionSet& regions, const Stance& stance, double half_size_m = 0.002, double half_yaw_rad = 0.02);

/// A step that puts a foot back onto the spot it stands on takes the plane of that contact: when
/// every corner of the step's contact patch lies within `margin_m` of the patch of `standing`
/// (the same foot's landed pose in the state estimate), the step's normal becomes the landed
/// foot's normal and its height that plane's height under the step's centre. The stance foot's
/// pose is measured by the robot's own kinematics; the map under the legs is what the camera saw
/// before they covered it, and a robot marking time at a dead end would otherwise re-land a foot
/// over and over at a plane the map has a few degrees wrong. Other steps are returned unchanged;
/// so is every step for margin_m <= 0, a different side, or a landed pose that is not finite or
/// whose normal does not point up.
Footstep onStanceContact(const Footstep& step, const Footstep& standing, const FootConfig& foot, double margin_m);

/// The axis-aligned bounding box of the window from `behind_m` behind to `ahead_m` ahead of the
/// stance midpoint along the heading, `half_width_m` to either side: the part of the map one
/// replanning reads.
MapWindow planningWindow(const Stance& stance, double heading_rad, double behind_m, double ahead_m, double half_width_m);

/// The cells of grid `g` inside `window`: same resolution and cell alignment, rows = cols = 0
/// when the window misses the grid.
GridGeometry cropGeometry(const GridGeometry& g, const MapWindow& window);

/// The cells of `map` inside `window` (same resolution and cell alignment; a single unknown cell
/// when the window misses the map).
Heightmap cropToWindow(const Heightmap& map, const MapWindow& window);
Heightmap cropToWindow(const Heightmap& map, const Stance& stance, double heading_rad, double behind_m, double ahead_m,
                       double half_width_m);

/// True when at least `min_fraction` of the cells of `map` that lie more than `margin_m` past the
/// leading foot along the heading are known: there is terrain ahead, steppable or not.
bool knownTerrainAhead(const Heightmap& map, const Stance& stance, double heading_rad, double margin_m, double min_fraction = 0.05);

/// Stance after the swing foot lands on `target` (Algorithm 1's predicted configuration).
Stance predictStance(const Stance& current, const Footstep& target);

}  // namespace footfall::autonomy
