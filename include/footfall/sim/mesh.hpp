#pragma once
// Triangle meshes for terrain: loading (binary/ASCII PLY, OBJ) and PLY export.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace footfall::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
  void append(const TriangleMesh& other);
  TriangleMesh transformed(const Eigen::Isometry3d& T) const;
  /// Throws Error(Input) naming `what` for out-of-range indices or non-finite vertices.
  void validate(const std::string& what) const;
};

/// Closed box mesh (12 triangles) of the given size centred at the origin, then posed.
TriangleMesh boxMesh(const Eigen::Vector3d& size, const Eigen::Isometry3d& T_world_box);

/// Loads a PLY (ascii or binary little/big endian; vertex x y z as float/double, faces as
/// lists of int/uint indices, polygons fan-triangulated) or an OBJ (v and f lines). Errors
/// name the file and the problem.
TriangleMesh readMesh(const std::filesystem::path& file);

/// Writes a binary little-endian PLY (atomically).
void writePly(const std::filesystem::path& file, const TriangleMesh& mesh);

/// Writes a point cloud as binary PLY with x y z float vertices (atomically).
void writePointCloudPly(const std::filesystem::path& file, const std::vector<Eigen::Vector3f>& points);

}  // namespace footfall::sim
