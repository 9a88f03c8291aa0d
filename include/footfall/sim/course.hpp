#pragma once
// Terrain courses: a floor plane plus boxes (cinder blocks by default), optional triangle meshes
// and moving objects, each surface with a procedural material. Read from / written to YAML
// (format in docs/formats.md, "Course"); presets live in configs/courses/.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/sim/mesh.hpp"

namespace footfall::sim {

/// Procedural surface appearance. Textures are multi-scale noise patterns (concrete, carpet,
/// brick, gravel) or plain; `contrast` is the relative amplitude of the albedo modulation.
struct Material {
  std::string texture = "concrete";  ///< concrete | carpet | brick | gravel | plain
  double contrast = 0.5;             ///< 0 = uniform albedo, 1 = strong pattern
  Eigen::Vector3d color{0.6, 0.6, 0.6};  ///< linear RGB albedo in [0, 1] (rendered as grey)
  double scale_m = 0.04;             ///< characteristic feature size of the pattern

  void validate(const std::string& name) const;
};

/// Standard cinder block (DESIGN.md, issue: 0.40 x 0.20 x 0.15 m).
inline const Eigen::Vector3d kCinderBlockSize{0.40, 0.20, 0.15};

struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< geometric centre of the box
  Eigen::Vector3d size = kCinderBlockSize;           ///< extents along the box's own x, y, z
  double yaw_rad = 0.0, roll_rad = 0.0, pitch_rad = 0.0;  ///< intrinsic Z-Y-X
  std::string material = "block";

  Eigen::Isometry3d pose() const;  ///< T_world_box
};

/// A triangle mesh placed in the world as terrain.
struct MeshTerrain {
  std::filesystem::path file;   ///< as written in the YAML (relative to the course file)
  TriangleMesh mesh;            ///< loaded, in world coordinates (pose applied)
  Eigen::Isometry3d T_world_mesh = Eigen::Isometry3d::Identity();
  std::string material = "floor";
};

/// A box or a simple person figure moving along a piecewise-linear path (positions of its
/// centre at given times), for testing that fusion forgets what moved away.
struct MovingObject {
  struct Waypoint {
    double t_s = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
  };
  std::string kind = "box";     ///< box | person
  Eigen::Vector3d size{0.4, 0.4, 0.4};  ///< box extents; for a person: shoulder width, depth, height
  double yaw_rad = 0.0;
  std::string material = "block";
  std::vector<Waypoint> path;   ///< at least one, increasing times
  bool loop = false;            ///< repeat the path after its last waypoint

  Eigen::Vector3d positionAt(double t_s) const;
  /// The object's boxes at time t (a person is a few boxes: legs, torso, head).
  std::vector<Box> boxesAt(double t_s) const;
};

/// Parameters of the random course generator.
struct RandomCourseParams {
  int seed = 1;
  double difficulty = 0.5;  ///< 0..1: gap width, height variation and tilt grow with it
  int rows = 12;
};

struct Course {
  std::string name = "course";
  std::string description;
  std::optional<double> floor_height_m = 0.0;  ///< nullopt = no floor
  std::string floor_material = "floor";
  std::map<std::string, Material> materials;
  std::vector<Box> boxes;
  std::vector<MeshTerrain> meshes;
  std::vector<MovingObject> movers;
  Eigen::Vector2d start_xy = Eigen::Vector2d::Zero();  ///< where the robot starts (midpoint of the feet)
  double start_yaw_rad = 0.0;
  double goal_x_m = 0.0;       ///< the course is completed once both feet are beyond this x
  /// Area of interest (heightmaps, LIDAR): x_min, x_max, y_min, y_max; computed from the
  /// geometry when not given.
  Eigen::Vector4d extent = Eigen::Vector4d::Zero();
  /// Set for a generated course description (configs/courses/random.yaml): the geometry is
  /// produced by generateRandomCourse (see loadCourse) rather than listed.
  std::optional<RandomCourseParams> generator;

  /// Material by name; throws Error(Input) naming the course when missing.
  const Material& material(const std::string& name) const;
  void validate() const;
};

/// Parses a course from YAML text. `source` names the file in errors; relative mesh paths are
/// resolved against `base_dir`.
Course courseFromYaml(const std::string& yaml, const std::string& source, const std::filesystem::path& base_dir = {});
/// Reads a course YAML file. Errors (Error(Input)) name the file and the problem.
Course readCourse(const std::filesystem::path& file);
/// The course as YAML that courseFromYaml reads back (meshes referenced by file name).
std::string courseToYaml(const Course& course);

/// A random cinder-block course (rows of blocks at random heights and tilts with cracks and
/// gaps). The result is not yet checked for traversability; see generateTraversableCourse.
Course generateRandomCourse(const RandomCourseParams& params);

/// Names of the presets in `courses_dir` (files <name>.yaml), sorted.
std::vector<std::string> coursePresetNames(const std::filesystem::path& courses_dir);

}  // namespace footfall::sim
