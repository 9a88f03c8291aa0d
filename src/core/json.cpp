#include "footfall/core/json.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {

Eigen::VectorXd numbers(const Json& j, const std::string& what, int expected_size) {
  if (!j.is_array()) fail(ErrorCategory::Input, "{}: expected an array of numbers", what);
  if (expected_size >= 0 && static_cast<int>(j.size()) != expected_size)
    fail(ErrorCategory::Input, "{}: expected {} numbers, got {}", what, expected_size, j.size());
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) fail(ErrorCategory::Input, "{}[{}]: expected a number", what, i);
    v(static_cast<Eigen::Index>(i)) = j[i].get<double>();
    if (!std::isfinite(v(static_cast<Eigen::Index>(i)))) fail(ErrorCategory::Input, "{}[{}]: not finite", what, i);
  }
  return v;
}

}  // namespace

Json toJson(const Eigen::Vector2d& v) { return Json::array({v.x(), v.y()}); }
Json toJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json toJson(const Eigen::VectorXd& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

Json toJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{"translation", toJson(Eigen::Vector3d(T.translation()))}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

const Json& memberFromJson(const Json& j, const char* key, const std::string& what) {
  if (!j.is_object()) fail(ErrorCategory::Input, "{}: expected an object", what);
  if (!j.contains(key)) fail(ErrorCategory::Input, "{}: missing '{}'", what, key);
  return j[key];
}

double numberFromJson(const Json& j, const std::string& what) {
  if (!j.is_number()) fail(ErrorCategory::Input, "{}: expected a number", what);
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(ErrorCategory::Input, "{}: not finite", what);
  return v;
}

Eigen::Vector2d vector2FromJson(const Json& j, const std::string& what) { return numbers(j, what, 2); }
Eigen::Vector3d vector3FromJson(const Json& j, const std::string& what) { return numbers(j, what, 3); }
Eigen::VectorXd vectorFromJson(const Json& j, const std::string& what) { return numbers(j, what, -1); }

Eigen::Isometry3d poseFromJson(const Json& j, const std::string& what) {
  if (!j.is_object() || !j.contains("translation") || !j.contains("quaternion_wxyz"))
    fail(ErrorCategory::Input, "{}: expected an object with 'translation' and 'quaternion_wxyz'", what);
  const Eigen::Vector3d t = vector3FromJson(j["translation"], what + ".translation");
  const Eigen::VectorXd q = numbers(j["quaternion_wxyz"], what + ".quaternion_wxyz", 4);
  const double n = q.norm();
  if (n < 1e-9) fail(ErrorCategory::Input, "{}.quaternion_wxyz: zero quaternion", what);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q(0) / n, q(1) / n, q(2) / n, q(3) / n).toRotationMatrix();
  T.translation() = t;
  return T;
}

Json readJsonFile(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    fail(ErrorCategory::Input, "JSON file '{}' does not exist or is not a regular file", file.string());
  std::ifstream in(file);
  if (!in) fail(ErrorCategory::Io, "cannot open '{}'", file.string());
  try {
    return Json::parse(in);
  } catch (const Json::parse_error& e) {
    fail(ErrorCategory::Input, "{}: malformed JSON at byte {}: {}", file.string(), e.byte, e.what());
  }
}

void writeTextFileAtomic(const std::filesystem::path& file, const std::string& text) {
  std::error_code ec;
  if (file.has_parent_path()) {
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) fail(ErrorCategory::Io, "cannot create folder '{}': {}", file.parent_path().string(), ec.message());
  }
  const std::filesystem::path tmp = file.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) fail(ErrorCategory::Io, "cannot write '{}'", tmp.string());
    out << text;
    out.flush();
    if (!out) fail(ErrorCategory::Io, "writing '{}' failed", tmp.string());
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail(ErrorCategory::Io, "cannot move output into place at '{}'", file.string());
  }
}

void writeJsonFile(const std::filesystem::path& file, const Json& j) { writeTextFileAtomic(file, j.dump(2) + "\n"); }

}  // namespace footfall
