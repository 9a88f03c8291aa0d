#pragma once
// JSON helpers: Eigen/pose conversions and file I/O with errors that name the file.

#include <filesystem>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace footfall {

using Json = nlohmann::json;

Json toJson(const Eigen::Vector2d& v);
Json toJson(const Eigen::Vector3d& v);
Json toJson(const Eigen::VectorXd& v);
/// {"translation": [x,y,z], "quaternion_wxyz": [w,x,y,z]}
Json toJson(const Eigen::Isometry3d& T);

/// Readers throw Error(Input) naming `what` (e.g. "regions.json: regions[3].plane.normal")
/// when the value has the wrong shape or non-finite entries.
Eigen::Vector2d vector2FromJson(const Json& j, const std::string& what);
Eigen::Vector3d vector3FromJson(const Json& j, const std::string& what);
Eigen::VectorXd vectorFromJson(const Json& j, const std::string& what);
Eigen::Isometry3d poseFromJson(const Json& j, const std::string& what);
/// j[key], or Error(Input) naming `what` when j is not an object or has no such member.
const Json& memberFromJson(const Json& j, const char* key, const std::string& what);
/// A finite number, or Error(Input) naming `what`.
double numberFromJson(const Json& j, const std::string& what);

/// Parses a JSON file; Error(Input) if missing, Error(Input) with byte position if malformed.
Json readJsonFile(const std::filesystem::path& file);
/// Writes pretty-printed JSON via a temporary file and rename, so readers never see a torn file.
void writeJsonFile(const std::filesystem::path& file, const Json& j);

/// Writes text atomically (temporary file in the same folder, then rename). Creates parents.
void writeTextFileAtomic(const std::filesystem::path& file, const std::string& text);

}  // namespace footfall
