#pragma once
// The simulated world: a course turned into triangles in an Embree scene, and the ground-truth
// queries everything is judged against (top-surface height and normal, foot support, heightmap
// raster, mesh export).

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/mesh.hpp"

namespace footfall::sim {

enum class SurfaceKind : std::uint8_t { Floor, Box, Mesh, Mover, Robot };

/// One planar face of the world (a box side, the floor, a mesh triangle). Texture coordinates
/// of a point p on it are ((p - origin)·u_axis, (p - origin)·v_axis).
struct Face {
  Plane plane;              ///< outward normal (not reoriented up)
  SurfaceKind kind = SurfaceKind::Floor;
  int object = -1;          ///< box / mesh / mover index within its kind
  int material = 0;         ///< index into World::materials()
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f u_axis = Eigen::Vector3f::UnitX();
  Eigen::Vector3f v_axis = Eigen::Vector3f::UnitY();
};

/// A box that exists only for one frame (a moving object at time t, a robot leg segment).
struct DynamicBox {
  Box box;
  SurfaceKind kind = SurfaceKind::Mover;
  int object = 0;
};

struct RayHit {
  double t = 0.0;                 ///< ray parameter (distance for a unit direction)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  const Face* face = nullptr;
};

class World;

/// Eight rays traced together (Embree ray packets: several times faster than single rays for
/// coherent camera rays). Fill `count` lanes of origin/direction; results per lane.
struct RayPacket8 {
  alignas(32) float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8];
  alignas(32) float t_near[8], t_far[8];
  const Face* face[8];   ///< intersect8: hit face or nullptr; occluded8: unused
  bool occluded[8];      ///< occluded8 only
  int count = 0;
};

/// An Embree scene ready for ray queries: the static course, optionally with dynamic boxes.
/// Safe to query from several threads at once.
class RayScene {
 public:
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  std::optional<RayHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  double t_max = 1e9) const;
  /// True if anything lies on the segment origin + t * direction, t in (t_min, t_max).
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min, double t_max) const;
  /// Packet versions: intersect8 fills t_far (hit parameter) and face for lanes < count;
  /// occluded8 fills occluded for the segments (t_near, t_far).
  void intersect8(RayPacket8& packet, bool coherent = true) const;
  void occluded8(RayPacket8& packet) const;
  /// Highest z of the scene's bounding box.
  double topZ() const { return top_z_; }
  const World& world() const { return world_; }

 private:
  friend class World;
  RayScene(const World& world, const std::vector<DynamicBox>& boxes);
  struct Impl;
  const World& world_;
  std::unique_ptr<Impl> impl_;
  std::vector<Face> dynamic_faces_;
  std::vector<int> dynamic_tri_face_;
  double top_z_ = 0.0;
};

/// What a foot rectangle rests on: the plane of the supporting face and how much of the
/// rectangle it supports (DESIGN.md §7, issue acceptance: "support on a foot half over an edge").
struct FootSupport {
  bool valid = false;               ///< false when nothing at all is under the foot
  Plane plane;                      ///< supporting plane, normal up
  const Face* face = nullptr;       ///< the face under the most supported samples
  double supported_fraction = 0.0;  ///< of the rectangle area, in [0, 1]
  double center_height_m = 0.0;     ///< plane height at the rectangle centre
  double max_penetration_m = 0.0;   ///< terrain above the plane inside the rectangle (0 = rests cleanly)
};

struct SurfacePoint {
  double height_m = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< oriented up
  const Face* face = nullptr;
};

class World {
 public:
  /// Builds the static scene of the course (throws Error(Input) for an invalid course).
  explicit World(Course course);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Course& course() const { return course_; }
  const std::vector<Material>& materials() const { return materials_; }
  int materialIndex(const std::string& name) const;
  const std::vector<Face>& staticFaces() const { return faces_; }

  /// Static terrain only (no moving objects): the ground truth the planner is judged against.
  const RayScene& staticScene() const { return *static_scene_; }
  /// Static terrain plus moving objects at time t plus extra boxes (the robot's legs).
  std::unique_ptr<RayScene> sceneAt(double t_s, const std::vector<DynamicBox>& extra = {}) const;
  /// The moving objects' boxes at time t.
  std::vector<DynamicBox> moversAt(double t_s) const;

  /// The static mesh, for PLY export (floor clipped to the course extent).
  TriangleMesh mesh() const;

 private:
  friend class RayScene;
  Course course_;
  std::vector<Material> materials_;
  std::vector<std::string> material_names_;
  std::vector<Face> faces_;
  std::vector<int> tri_face_;
  TriangleMesh triangles_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<RayScene> static_scene_;
};

/// Highest surface above (x, y) (a vertical ray from above); nullopt where nothing is below.
std::optional<SurfacePoint> surfaceAt(const RayScene& scene, double x, double y);

/// Support of a foot rectangle (length along its heading `yaw`, width across) centred at xy:
/// samples the rectangle every `spacing_m`, finds the up-facing plane the foot rests on (no
/// terrain sticking through it) and the fraction of samples lying on that plane within
/// `tolerance_m`.
FootSupport footSupport(const RayScene& scene, const Eigen::Vector2d& center_xy, double yaw_rad, double length_m,
                        double width_m, double spacing_m = 0.01, double tolerance_m = 0.004);

/// Ground-truth heightmap: height and up-normal of the top surface at every cell centre,
/// variance 0 and one observation where something is below, NaN elsewhere.
Heightmap groundTruthHeightmap(const RayScene& scene, const GridGeometry& geometry, int threads = 0);

/// Highest terrain point within `radius_m` of the segment a-b (xy), sampled every 2 cm.
double maxHeightAlong(const RayScene& scene, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_m);

/// Runs f(i) for i in [0, n) on `threads` threads (0 = hardware concurrency).
void parallelFor(int n, int threads, const std::function<void(int)>& f);

}  // namespace footfall::sim
