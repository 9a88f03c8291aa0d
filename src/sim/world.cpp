#include "footfall/sim/world.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include <embree3/rtcore.h>

#include "footfall/core/error.hpp"

namespace footfall::sim {
namespace {

RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) fail(ErrorCategory::Internal, "cannot create the Embree device (error {})", static_cast<int>(rtcGetDeviceError(nullptr)));
    return d;
  }();
  return dev;
}

RTCGeometry triangleGeometry(const TriangleMesh& mesh) {
  RTCGeometry geom = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         mesh.vertices.size()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), mesh.triangles.size()));
  if (!v || !idx) fail(ErrorCategory::Internal, "Embree could not allocate geometry buffers");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = mesh.vertices[i][k];
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  rtcCommitGeometry(geom);
  return geom;
}

/// Faces of a box in the order boxMesh emits them (two triangles each).
void addBoxFaces(const Box& box, SurfaceKind kind, int object, int material, std::vector<Face>& faces, std::vector<int>& tri_face,
                 int face_offset_tri, std::vector<int>* tri_out) {
  (void)face_offset_tri;
  const Eigen::Isometry3d T = box.pose();
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d h = box.size / 2;
  // Outward normals in the order of boxMesh's quads: -z, +z, -y, +y, -x, +x.
  const int axis[6] = {2, 2, 1, 1, 0, 0};
  const double sign[6] = {-1, 1, -1, 1, -1, 1};
  // A per-object texture offset so that blocks do not all show the same patch of texture.
  const float offset_u = static_cast<float>(std::fmod(object * 7.31 + static_cast<int>(kind) * 3.1, 50.0));
  const float offset_v = static_cast<float>(std::fmod(object * 3.77 + 11.0, 50.0));
  for (int f = 0; f < 6; ++f) {
    Face face;
    const Eigen::Vector3d n = sign[f] * R.col(axis[f]);
    const Eigen::Vector3d p = T.translation() + h[axis[f]] * n;
    face.plane = Plane::fromPointNormal(p, n);
    face.kind = kind;
    face.object = object;
    face.material = material;
    const int a1 = (axis[f] + 1) % 3, a2 = (axis[f] + 2) % 3;
    face.u_axis = R.col(a1).cast<float>();
    face.v_axis = R.col(a2).cast<float>();
    face.origin = (T.translation() - h[a1] * R.col(a1) - h[a2] * R.col(a2)).cast<float>() - offset_u * face.u_axis -
                  offset_v * face.v_axis;
    const int id = static_cast<int>(faces.size());
    faces.push_back(face);
    tri_face.push_back(id);
    tri_face.push_back(id);
    if (tri_out) tri_out->push_back(id);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct World::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

struct RayScene::Impl {
  RTCScene scene = nullptr;
  bool owns = false;
  unsigned dynamic_geom = RTC_INVALID_GEOMETRY_ID;
  ~Impl() {
    if (owns && scene) rtcReleaseScene(scene);
  }
};

World::World(Course course) : course_(std::move(course)), impl_(std::make_unique<Impl>()) {
  if (course_.generator) fail(ErrorCategory::Input, "course '{}' is a generator description; generate it first", course_.name);
  course_.validate();
  for (const auto& [name, m] : course_.materials) {
    material_names_.push_back(name);
    materials_.push_back(m);
  }
  if (std::find(material_names_.begin(), material_names_.end(), "robot") == material_names_.end()) {
    material_names_.push_back("robot");
    materials_.push_back(Material{"plain", 0.0, {0.18, 0.18, 0.2}, 0.05});
  }
  // Floor: a large quad well beyond the course so the horizon shows ground, not sky.
  if (course_.floor_height_m) {
    const double z = *course_.floor_height_m;
    const Eigen::Vector4d e = course_.extent;
    const double margin = 30.0;
    TriangleMesh floor;
    floor.vertices = {Eigen::Vector3f(e[0] - margin, e[2] - margin, z), Eigen::Vector3f(e[1] + margin, e[2] - margin, z),
                      Eigen::Vector3f(e[1] + margin, e[3] + margin, z), Eigen::Vector3f(e[0] - margin, e[3] + margin, z)};
    floor.triangles = {{0, 1, 2}, {0, 2, 3}};
    Face face;
    face.plane = Plane::fromPointNormal({0, 0, z}, Eigen::Vector3d::UnitZ());
    face.kind = SurfaceKind::Floor;
    face.object = 0;
    face.material = materialIndex(course_.floor_material);
    face.origin = Eigen::Vector3f(0, 0, static_cast<float>(z));
    faces_.push_back(face);
    tri_face_.insert(tri_face_.end(), {0, 0});
    triangles_.append(floor);
  }
  for (std::size_t i = 0; i < course_.boxes.size(); ++i) {
    const Box& b = course_.boxes[i];
    triangles_.append(boxMesh(b.size, b.pose()));
    addBoxFaces(b, SurfaceKind::Box, static_cast<int>(i), materialIndex(b.material), faces_, tri_face_, 0, nullptr);
  }
  for (std::size_t i = 0; i < course_.meshes.size(); ++i) {
    const auto& m = course_.meshes[i];
    const int material = materialIndex(m.material);
    for (const auto& t : m.mesh.triangles) {
      const Eigen::Vector3d a = m.mesh.vertices[t[0]].cast<double>(), b = m.mesh.vertices[t[1]].cast<double>(),
                            c = m.mesh.vertices[t[2]].cast<double>();
      Eigen::Vector3d n = (b - a).cross(c - a);
      Face face;
      face.kind = SurfaceKind::Mesh;
      face.object = static_cast<int>(i);
      face.material = material;
      if (n.norm() < 1e-12) n = Eigen::Vector3d::UnitZ();
      n.normalize();
      face.plane = Plane::fromPointNormal(a, n);
      // Texture axes: project onto the plane most facing the normal (world-anchored, so
      // neighbouring triangles continue the same pattern).
      const int dominant = n.cwiseAbs().maxCoeff() == std::abs(n.z()) ? 2 : (std::abs(n.x()) > std::abs(n.y()) ? 0 : 1);
      face.u_axis = Eigen::Vector3f::Unit((dominant + 1) % 3);
      face.v_axis = Eigen::Vector3f::Unit((dominant + 2) % 3);
      face.origin = Eigen::Vector3f::Zero();
      tri_face_.push_back(static_cast<int>(faces_.size()));
      faces_.push_back(face);
    }
    triangles_.append(m.mesh);
  }
  impl_->scene = rtcNewScene(device());
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (!triangles_.empty()) {
    RTCGeometry geom = triangleGeometry(triangles_);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  static_scene_.reset(new RayScene(*this, {}));
}

World::~World() = default;

int World::materialIndex(const std::string& name) const {
  for (std::size_t i = 0; i < material_names_.size(); ++i)
    if (material_names_[i] == name) return static_cast<int>(i);
  fail(ErrorCategory::Input, "course '{}': unknown material '{}'", course_.name, name);
}

std::vector<DynamicBox> World::moversAt(double t_s) const {
  std::vector<DynamicBox> out;
  for (std::size_t i = 0; i < course_.movers.size(); ++i)
    for (const Box& b : course_.movers[i].boxesAt(t_s)) out.push_back({b, SurfaceKind::Mover, static_cast<int>(i)});
  return out;
}

std::unique_ptr<RayScene> World::sceneAt(double t_s, const std::vector<DynamicBox>& extra) const {
  std::vector<DynamicBox> boxes = moversAt(t_s);
  boxes.insert(boxes.end(), extra.begin(), extra.end());
  return std::unique_ptr<RayScene>(new RayScene(*this, boxes));
}

TriangleMesh World::mesh() const {
  TriangleMesh out;
  if (course_.floor_height_m) {
    const float z = static_cast<float>(*course_.floor_height_m);
    const Eigen::Vector4d e = course_.extent;
    out.vertices = {Eigen::Vector3f(e[0], e[2], z), Eigen::Vector3f(e[1], e[2], z), Eigen::Vector3f(e[1], e[3], z),
                    Eigen::Vector3f(e[0], e[3], z)};
    out.triangles = {{0, 1, 2}, {0, 2, 3}};
  }
  for (const auto& b : course_.boxes) out.append(boxMesh(b.size, b.pose()));
  for (const auto& m : course_.meshes) out.append(m.mesh);
  return out;
}

// ---------------------------------------------------------------------------------------------

RayScene::RayScene(const World& world, const std::vector<DynamicBox>& boxes) : world_(world), impl_(std::make_unique<Impl>()) {
  if (boxes.empty()) {
    impl_->scene = world.impl_->scene;
    impl_->owns = false;
  } else {
    impl_->scene = rtcNewScene(device());
    impl_->owns = true;
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_LOW);
    RTCGeometry inst = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, world.impl_->scene);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(inst);
    rtcAttachGeometry(impl_->scene, inst);
    rtcReleaseGeometry(inst);
    TriangleMesh dyn;
    const int robot_material = world.materialIndex("robot");
    for (const auto& d : boxes) {
      dyn.append(boxMesh(d.box.size, d.box.pose()));
      const int material = d.kind == SurfaceKind::Robot ? robot_material : world.materialIndex(d.box.material);
      addBoxFaces(d.box, d.kind, d.object, material, dynamic_faces_, dynamic_tri_face_, 0, nullptr);
    }
    RTCGeometry geom = triangleGeometry(dyn);
    impl_->dynamic_geom = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(impl_->scene);
  }
  RTCBounds bounds;
  rtcGetSceneBounds(impl_->scene, &bounds);
  top_z_ = std::isfinite(bounds.upper_z) && bounds.upper_z > -1e30f ? bounds.upper_z : 0.0;
}

RayScene::~RayScene() = default;

std::optional<RayHit> RayScene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(std::min(t_max, 1e30));
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.ray.id = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.t = rh.ray.tfar;
  hit.point = origin + hit.t * direction;
  const bool is_static = !impl_->owns || rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID;
  if (is_static) {
    hit.face = &world_.faces_[static_cast<std::size_t>(world_.tri_face_[rh.hit.primID])];
  } else {
    hit.face = &dynamic_faces_[static_cast<std::size_t>(dynamic_tri_face_[rh.hit.primID])];
  }
  // Refine the hit onto the exact face plane (float ray parameters lose ~1e-7 relative).
  const double denom = hit.face->plane.normal.dot(direction);
  if (std::abs(denom) > 1e-9) {
    const double t = (hit.face->plane.offset - hit.face->plane.normal.dot(origin)) / denom;
    if (std::abs(t - hit.t) < 1e-3 * std::max(1.0, hit.t)) {
      hit.t = t;
      hit.point = origin + t * direction;
    }
  }
  return hit;
}

bool RayScene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min, double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = static_cast<float>(origin.x());
  ray.org_y = static_cast<float>(origin.y());
  ray.org_z = static_cast<float>(origin.z());
  ray.dir_x = static_cast<float>(direction.x());
  ray.dir_y = static_cast<float>(direction.y());
  ray.dir_z = static_cast<float>(direction.z());
  ray.tnear = static_cast<float>(t_min);
  ray.tfar = static_cast<float>(std::min(t_max, 1e30));
  ray.mask = 0xFFFFFFFFu;
  ray.flags = 0;
  ray.time = 0.0f;
  ray.id = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0;
}

void RayScene::intersect8(RayPacket8& p, bool coherent) const {
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rh;
  for (int i = 0; i < 8; ++i) {
    const bool on = i < p.count;
    valid[i] = on ? -1 : 0;
    rh.ray.org_x[i] = on ? p.ox[i] : 0.0f;
    rh.ray.org_y[i] = on ? p.oy[i] : 0.0f;
    rh.ray.org_z[i] = on ? p.oz[i] : 0.0f;
    rh.ray.dir_x[i] = on ? p.dx[i] : 0.0f;
    rh.ray.dir_y[i] = on ? p.dy[i] : 0.0f;
    rh.ray.dir_z[i] = on ? p.dz[i] : 1.0f;
    rh.ray.tnear[i] = on ? p.t_near[i] : 0.0f;
    rh.ray.tfar[i] = on ? p.t_far[i] : 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.flags[i] = 0;
    rh.ray.time[i] = 0.0f;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect8(valid, impl_->scene, &context, &rh);
  for (int i = 0; i < p.count; ++i) {
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      p.face[i] = nullptr;
      continue;
    }
    p.t_far[i] = rh.ray.tfar[i];
    const bool is_static = !impl_->owns || rh.hit.instID[0][i] != RTC_INVALID_GEOMETRY_ID;
    p.face[i] = is_static ? &world_.faces_[static_cast<std::size_t>(world_.tri_face_[rh.hit.primID[i]])]
                          : &dynamic_faces_[static_cast<std::size_t>(dynamic_tri_face_[rh.hit.primID[i]])];
  }
}

void RayScene::occluded8(RayPacket8& p) const {
  alignas(32) int valid[8];
  alignas(32) RTCRay8 ray;
  for (int i = 0; i < 8; ++i) {
    const bool on = i < p.count;
    valid[i] = on ? -1 : 0;
    ray.org_x[i] = on ? p.ox[i] : 0.0f;
    ray.org_y[i] = on ? p.oy[i] : 0.0f;
    ray.org_z[i] = on ? p.oz[i] : 0.0f;
    ray.dir_x[i] = on ? p.dx[i] : 0.0f;
    ray.dir_y[i] = on ? p.dy[i] : 0.0f;
    ray.dir_z[i] = on ? p.dz[i] : 1.0f;
    ray.tnear[i] = on ? p.t_near[i] : 0.0f;
    ray.tfar[i] = on ? p.t_far[i] : 0.0f;
    ray.mask[i] = 0xFFFFFFFFu;
    ray.flags[i] = 0;
    ray.time[i] = 0.0f;
    ray.id[i] = static_cast<unsigned>(i);
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcOccluded8(valid, impl_->scene, &context, &ray);
  for (int i = 0; i < p.count; ++i) p.occluded[i] = ray.tfar[i] < 0;
}

// ---------------------------------------------------------------------------------------------

void parallelFor(int n, int threads, const std::function<void(int)>& f) {
  if (n <= 0) return;
  int count = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  count = std::min(count, n);
  if (count == 1) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      for (int i = next++; i < n; i = next++) f(i);
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < count; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

namespace {

// A vertical ray exactly on the shared edge of two abutting boxes can slip between their
// (separate, single-precision) top triangles and report the floor below. Faces are treated as
// closed sets instead: the highest hit of the ray and four rays 10 um around it wins, which
// changes nothing away from edges and gives the top that the edge belongs to on them.
std::optional<RayHit> topHitAt(const RayScene& scene, double x, double y) {
  constexpr double kEdgeOffset_m = 1e-5;
  static constexpr std::array<std::array<double, 2>, 5> kOffsets{{{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
  const double z0 = scene.topZ() + 1.0;
  std::optional<RayHit> best;
  for (const auto& o : kOffsets) {
    auto hit = scene.intersect({x + o[0] * kEdgeOffset_m, y + o[1] * kEdgeOffset_m, z0}, -Eigen::Vector3d::UnitZ());
    if (!hit) continue;
    if (!best || hit->point.z() > best->point.z() + 1e-9) {
      best = hit;
    }
  }
  if (best) {
    // Report the queried column itself, on the plane of the face that was hit.
    best->point.x() = x;
    best->point.y() = y;
    if (const auto z = best->face->plane.heightAt(x, y)) best->point.z() = *z;
  }
  return best;
}

}  // namespace

std::optional<SurfacePoint> surfaceAt(const RayScene& scene, double x, double y) {
  const auto hit = topHitAt(scene, x, y);
  if (!hit) return std::nullopt;
  SurfacePoint s;
  s.height_m = hit->point.z();
  s.normal = hit->face->plane.normal.z() >= 0 ? hit->face->plane.normal : -hit->face->plane.normal;
  s.face = hit->face;
  return s;
}

FootSupport footSupport(const RayScene& scene, const Eigen::Vector2d& center_xy, double yaw_rad, double length_m, double width_m,
                        double spacing_m, double tolerance_m) {
  if (!(length_m > 0) || !(width_m > 0) || !(spacing_m > 0))
    fail(ErrorCategory::Input, "foot rectangle and sample spacing must be positive, got {} x {} every {}", length_m, width_m, spacing_m);
  const int nx = std::max(2, static_cast<int>(std::ceil(length_m / spacing_m)) + 1);
  const int ny = std::max(2, static_cast<int>(std::ceil(width_m / spacing_m)) + 1);
  const Eigen::Vector2d ax(std::cos(yaw_rad), std::sin(yaw_rad)), ay(-std::sin(yaw_rad), std::cos(yaw_rad));
  struct Sample {
    Eigen::Vector2d xy;
    double z = std::numeric_limits<double>::quiet_NaN();
    const Face* face = nullptr;
  };
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(nx * ny));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      // Samples at the centres of nx x ny equal cells, so each stands for the same area.
      const double u = (i + 0.5) / nx - 0.5, v = (j + 0.5) / ny - 0.5;
      Sample s;
      s.xy = center_xy + u * length_m * ax + v * width_m * ay;
      if (const auto hit = topHitAt(scene, s.xy.x(), s.xy.y())) {
        s.z = hit->point.z();
        s.face = hit->face;
      }
      samples.push_back(s);
    }
  FootSupport best;
  int best_supported = -1, best_penetrating = std::numeric_limits<int>::max();
  std::vector<const Face*> tried;
  for (const Sample& candidate : samples) {
    if (!candidate.face || std::abs(candidate.face->plane.normal.z()) < 0.5) continue;
    if (std::find(tried.begin(), tried.end(), candidate.face) != tried.end()) continue;
    tried.push_back(candidate.face);
    const Plane plane = candidate.face->plane.orientedUp();
    if (plane.normal.z() < 0.5) continue;  // walls and steep faces cannot support a foot
    int supported = 0, penetrating = 0;
    double max_pen = 0.0;
    for (const Sample& s : samples) {
      if (!s.face) continue;
      const double d = s.z - *plane.heightAt(s.xy.x(), s.xy.y());
      if (std::abs(d) <= tolerance_m) ++supported;
      if (d > tolerance_m) {
        ++penetrating;
        max_pen = std::max(max_pen, d);
      }
    }
    // Prefer planes nothing sticks through (the foot can rest there), then the most support.
    const bool better = penetrating < best_penetrating || (penetrating == best_penetrating && supported > best_supported);
    if (better) {
      best_penetrating = penetrating;
      best_supported = supported;
      best.valid = true;
      best.plane = plane;
      best.face = candidate.face;
      best.supported_fraction = static_cast<double>(supported) / static_cast<double>(samples.size());
      best.center_height_m = *plane.heightAt(center_xy.x(), center_xy.y());
      best.max_penetration_m = max_pen;
    }
  }
  return best;
}

Heightmap groundTruthHeightmap(const RayScene& scene, const GridGeometry& geometry, int threads) {
  Heightmap map = Heightmap::allocate(geometry, "world");
  parallelFor(geometry.rows, threads, [&](int r) {
    for (int c = 0; c < geometry.cols; ++c) {
      const Eigen::Vector2d xy = geometry.cellCenter(r, c);
      if (const auto s = surfaceAt(scene, xy.x(), xy.y())) {
        map.height(r, c) = static_cast<float>(s->height_m);
        map.variance(r, c) = 0.0f;
        map.observations(r, c) = 1;
        map.normal_x(r, c) = static_cast<float>(s->normal.x());
        map.normal_y(r, c) = static_cast<float>(s->normal.y());
        map.normal_z(r, c) = static_cast<float>(s->normal.z());
      }
    }
  });
  return map;
}

double maxHeightAlong(const RayScene& scene, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_m) {
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  const Eigen::Vector2d side = len > 1e-9 ? Eigen::Vector2d(Eigen::Vector2d(-d.y(), d.x()) / len) : Eigen::Vector2d(Eigen::Vector2d::UnitY());
  const int n = std::max(2, static_cast<int>(std::ceil(len / 0.02)) + 1);
  const int m = std::max(1, static_cast<int>(std::ceil(radius_m / 0.02)));
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = a + d * (static_cast<double>(i) / (n - 1));
    for (int j = -m; j <= m; ++j) {
      const Eigen::Vector2d q = p + side * (radius_m * j / m);
      if (const auto s = surfaceAt(scene, q.x(), q.y())) best = std::max(best, s->height_m);
    }
  }
  return best;
}

}  // namespace footfall::sim
