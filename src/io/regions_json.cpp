#include "footfall/io/regions_json.hpp"

#include "footfall/core/error.hpp"

namespace footfall::io {
namespace {

constexpr const char* kFormat = "footfall-regions";
constexpr int kRegionsVersion = 1;

}  // namespace

Json regionsToJson(const RegionSet& set) {
  Json regions = Json::array();
  for (const auto& r : set.regions) {
    Json A = Json::array();
    for (Eigen::Index i = 0; i < r.A.rows(); ++i) A.push_back({r.A(i, 0), r.A(i, 1), r.A(i, 2)});
    Json polygon = Json::array();
    for (const auto& v : r.polygon.vertices()) polygon.push_back(toJson(v));
    Eigen::Vector3d point = r.plane.normal * r.plane.offset;
    if (!r.polygon.empty()) {
      const Eigen::Vector2d c = r.polygon.centroid();
      if (auto z = r.plane.heightAt(c.x(), c.y())) point = Eigen::Vector3d(c.x(), c.y(), *z);
    }
    regions.push_back({{"id", r.id},
                       {"plane", {{"normal", toJson(r.plane.normal)}, {"point", toJson(point)}}},
                       {"polygon", polygon},
                       {"A", A},
                       {"b", toJson(r.b)},
                       {"yaw_range_rad", {r.yaw_min_rad, r.yaw_max_rad}},
                       {"area_m2", r.area_m2},
                       {"mean_observations", r.mean_observations}});
  }
  return {{"format", kFormat}, {"version", kRegionsVersion}, {"frame", set.frame}, {"regions", regions}};
}

RegionSet regionsFromJson(const Json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kFormat)
    fail(ErrorCategory::Input, "{}: not a footfall regions file (expected \"format\": \"{}\")", source, kFormat);
  if (j.value("version", 0) != kRegionsVersion)
    fail(ErrorCategory::Input, "{}: regions format version {} is not supported", source, j.value("version", 0));
  RegionSet set;
  set.frame = j.value("frame", "humanoid");
  const Json& regions = memberFromJson(j, "regions", source);
  if (!regions.is_array()) fail(ErrorCategory::Input, "{}: 'regions' must be an array", source);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const std::string where = fmt::format("{}: regions[{}]", source, i);
    const Json& rj = regions[i];
    SafeRegion r;
    const Json& id = memberFromJson(rj, "id", where);
    if (!id.is_number_integer()) fail(ErrorCategory::Input, "{}.id: expected an integer", where);
    r.id = id.get<int>();
    const Json& plane = memberFromJson(rj, "plane", where);
    const Eigen::Vector3d n = vector3FromJson(memberFromJson(plane, "normal", where + ".plane"), where + ".plane.normal");
    const Eigen::Vector3d p = vector3FromJson(memberFromJson(plane, "point", where + ".plane"), where + ".plane.point");
    if (n.norm() < 1e-9) fail(ErrorCategory::Input, "{}.plane.normal: zero vector", where);
    r.plane = Plane::fromPointNormal(p, n);
    std::vector<Eigen::Vector2d> verts;
    if (rj.contains("polygon")) {
      const Json& poly = rj["polygon"];
      if (!poly.is_array()) fail(ErrorCategory::Input, "{}.polygon: expected an array", where);
      for (std::size_t k = 0; k < poly.size(); ++k) verts.push_back(vector2FromJson(poly[k], fmt::format("{}.polygon[{}]", where, k)));
      r.polygon = ConvexPolygon2::fromVertices(verts);
    }
    const Json& A = memberFromJson(rj, "A", where);
    if (!A.is_array()) fail(ErrorCategory::Input, "{}.A: expected an array of [a_x, a_y, a_yaw] rows", where);
    r.A.resize(static_cast<Eigen::Index>(A.size()), 3);
    for (std::size_t k = 0; k < A.size(); ++k)
      r.A.row(static_cast<Eigen::Index>(k)) = vector3FromJson(A[k], fmt::format("{}.A[{}]", where, k)).transpose();
    r.b = vectorFromJson(memberFromJson(rj, "b", where), where + ".b");
    if (rj.contains("yaw_range_rad")) {
      const Eigen::Vector2d yaw = vector2FromJson(rj["yaw_range_rad"], where + ".yaw_range_rad");
      r.yaw_min_rad = yaw.x();
      r.yaw_max_rad = yaw.y();
    }
    r.area_m2 = rj.contains("area_m2") ? numberFromJson(rj["area_m2"], where + ".area_m2") : r.polygon.area();
    r.mean_observations = rj.contains("mean_observations") ? numberFromJson(rj["mean_observations"], where + ".mean_observations") : 0.0;
    try {
      r.validate();
    } catch (const Error& e) {
      fail(ErrorCategory::Input, "{}: {}", where, e.what());
    }
    set.regions.push_back(std::move(r));
  }
  try {
    set.validate();
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}: {}", source, e.what());
  }
  return set;
}

void writeRegions(const std::filesystem::path& file, const RegionSet& regions) { writeJsonFile(file, regionsToJson(regions)); }

RegionSet readRegions(const std::filesystem::path& file) { return regionsFromJson(readJsonFile(file), file.string()); }

}  // namespace footfall::io
