#include "footfall/sim/course.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"

namespace footfall::sim {

void Material::validate(const std::string& name) const {
  static const std::set<std::string> kTextures{"concrete", "carpet", "brick", "gravel", "plain"};
  if (!kTextures.count(texture))
    fail(ErrorCategory::Input, "material '{}': unknown texture '{}' (concrete, carpet, brick, gravel, plain)", name, texture);
  if (!(contrast >= 0 && contrast <= 1)) fail(ErrorCategory::Input, "material '{}': contrast must be within [0, 1], got {}", name, contrast);
  if (!((color.array() >= 0).all() && (color.array() <= 1).all()))
    fail(ErrorCategory::Input, "material '{}': color components must be within [0, 1]", name);
  if (!(scale_m > 1e-4 && scale_m < 10)) fail(ErrorCategory::Input, "material '{}': scale_m must be within (0.0001, 10), got {}", name, scale_m);
}

Eigen::Isometry3d Box::pose() const {
  return poseFromXYZRPY(center.x(), center.y(), center.z(), roll_rad, pitch_rad, yaw_rad);
}

Eigen::Vector3d MovingObject::positionAt(double t_s) const {
  if (path.empty()) return Eigen::Vector3d::Zero();
  if (path.size() == 1) return path.front().position;
  const double t0 = path.front().t_s, t1 = path.back().t_s;
  double t = t_s;
  if (loop && t1 > t0) t = t0 + std::fmod(std::max(0.0, t - t0), t1 - t0);
  if (t <= t0) return path.front().position;
  if (t >= t1) return path.back().position;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (t <= path[i].t_s) {
      const double a = (t - path[i - 1].t_s) / std::max(1e-12, path[i].t_s - path[i - 1].t_s);
      return (1 - a) * path[i - 1].position + a * path[i].position;
    }
  }
  return path.back().position;
}

std::vector<Box> MovingObject::boxesAt(double t_s) const {
  const Eigen::Vector3d c = positionAt(t_s);
  std::vector<Box> out;
  auto add = [&](const Eigen::Vector3d& local, const Eigen::Vector3d& sz) {
    Box b;
    b.center = c + Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * local;
    b.size = sz;
    b.yaw_rad = yaw_rad;
    b.roll_rad = b.pitch_rad = 0;
    b.material = material;
    out.push_back(b);
  };
  if (kind == "person") {
    // A standing figure of total height size.z with its feet at c.z - size.z / 2.
    const double w = size.x(), d = size.y(), h = size.z();
    const double leg_h = 0.47 * h, torso_h = 0.35 * h, head_h = 0.13 * h;
    const double base = -h / 2;
    add({0, 0.22 * w, base + leg_h / 2}, {d * 0.8, 0.3 * w, leg_h});
    add({0, -0.22 * w, base + leg_h / 2}, {d * 0.8, 0.3 * w, leg_h});
    add({0, 0, base + leg_h + torso_h / 2}, {d, w, torso_h});
    add({0, 0, base + leg_h + torso_h + 0.05 * h / 2}, {0.5 * d, 0.3 * w, 0.05 * h});  // neck
    add({0, 0, base + leg_h + torso_h + 0.05 * h + head_h / 2}, {0.9 * d, 0.45 * w, head_h});
  } else {
    add(Eigen::Vector3d::Zero(), size);
  }
  return out;
}

const Material& Course::material(const std::string& name) const {
  const auto it = materials.find(name);
  if (it == materials.end()) fail(ErrorCategory::Input, "course '{}': unknown material '{}'", this->name, name);
  return it->second;
}

void Course::validate() const {
  if (name.empty()) fail(ErrorCategory::Input, "course has no name");
  for (const auto& [n, m] : materials) m.validate(n);
  if (floor_height_m) {
    if (!std::isfinite(*floor_height_m)) fail(ErrorCategory::Input, "course '{}': floor height is not finite", name);
    material(floor_material);
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    if (!b.center.allFinite() || !std::isfinite(b.yaw_rad + b.roll_rad + b.pitch_rad))
      fail(ErrorCategory::Input, "course '{}': box {} has a non-finite pose", name, i);
    if (!(b.size.array() > 0).all() || !b.size.allFinite())
      fail(ErrorCategory::Input, "course '{}': box {} must have a positive size", name, i);
    material(b.material);
  }
  for (const auto& m : meshes) {
    m.mesh.validate(m.file.string());
    material(m.material);
  }
  for (std::size_t i = 0; i < movers.size(); ++i) {
    const auto& m = movers[i];
    if (m.kind != "box" && m.kind != "person") fail(ErrorCategory::Input, "course '{}': mover {} kind must be box or person", name, i);
    if (m.path.empty()) fail(ErrorCategory::Input, "course '{}': mover {} needs at least one path point", name, i);
    for (std::size_t k = 1; k < m.path.size(); ++k)
      if (!(m.path[k].t_s > m.path[k - 1].t_s)) fail(ErrorCategory::Input, "course '{}': mover {} path times must increase", name, i);
    if (!(m.size.array() > 0).all()) fail(ErrorCategory::Input, "course '{}': mover {} must have a positive size", name, i);
    material(m.material);
  }
  if (!floor_height_m && boxes.empty() && meshes.empty()) fail(ErrorCategory::Input, "course '{}' has no geometry", name);
  if (!start_xy.allFinite() || !std::isfinite(start_yaw_rad) || !std::isfinite(goal_x_m))
    fail(ErrorCategory::Input, "course '{}': start and goal must be finite", name);
}

namespace {

class CourseParser {
 public:
  CourseParser(std::string source, std::filesystem::path base_dir) : source_(std::move(source)), base_(std::move(base_dir)) {}

  [[noreturn]] void error(const YAML::Node& node, const std::string& what) const {
    const YAML::Mark m = node.Mark();
    if (!m.is_null() && m.line >= 0) fail(ErrorCategory::Input, "{}:{}: {}", source_, m.line + 1, what);
    fail(ErrorCategory::Input, "{}: {}", source_, what);
  }

  void checkKeys(const YAML::Node& map, const std::string& where, std::initializer_list<const char*> known) const {
    if (!map.IsMap()) error(map, where + " must be a map");
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }))
        error(kv.first, fmt::format("unknown key '{}' in {}", key, where));
    }
  }

  double number(const YAML::Node& n, const std::string& what) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) error(n, what + " must be finite");
      return v;
    } catch (const YAML::Exception&) {
      error(n, what + " must be a number");
    }
  }

  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) error(n, what + " must be a string");
    return n.Scalar();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != N) error(n, fmt::format("{} must be a list of {} numbers", what, N));
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(n[i], what);
    return v;
  }

  Material material(const YAML::Node& n, const std::string& name) const {
    checkKeys(n, "material '" + name + "'", {"texture", "contrast", "color", "scale_m"});
    Material m;
    if (n["texture"]) m.texture = text(n["texture"], "texture");
    if (n["contrast"]) m.contrast = number(n["contrast"], "contrast");
    if (n["color"]) m.color = vec<3>(n["color"], "color");
    if (n["scale_m"]) m.scale_m = number(n["scale_m"], "scale_m");
    try {
      m.validate(name);
    } catch (const Error& e) {
      error(n, e.what());
    }
    return m;
  }

  Course parse(const YAML::Node& root) {
    if (!root.IsMap()) error(root, "a course must be a YAML map");
    checkKeys(root, "the course", {"footfall_course", "name", "description", "floor", "materials", "block_size_m", "boxes",
                                   "meshes", "movers", "start", "goal_x_m", "extent", "generator"});
    if (!root["footfall_course"]) error(root, "missing 'footfall_course: 1' (not a footfall course file?)");
    if (number(root["footfall_course"], "footfall_course") != 1) error(root["footfall_course"], "unsupported footfall_course version");
    Course c;
    c.materials["floor"] = Material{"concrete", 0.5, {0.55, 0.55, 0.52}, 0.05};
    c.materials["block"] = Material{"concrete", 0.6, {0.62, 0.6, 0.57}, 0.03};
    if (root["name"]) c.name = text(root["name"], "name");
    if (root["description"]) c.description = text(root["description"], "description");
    if (const YAML::Node f = root["floor"]) {
      if (f.IsScalar() && f.Scalar() == "none") {
        c.floor_height_m.reset();
      } else {
        checkKeys(f, "floor", {"height_m", "material"});
        if (f["height_m"]) c.floor_height_m = number(f["height_m"], "floor.height_m");
        if (f["material"]) c.floor_material = text(f["material"], "floor.material");
      }
    }
    if (const YAML::Node ms = root["materials"]) {
      if (!ms.IsMap()) error(ms, "materials must be a map of name: {texture, contrast, color, scale_m}");
      for (const auto& kv : ms) c.materials[kv.first.Scalar()] = material(kv.second, kv.first.Scalar());
    }
    Eigen::Vector3d block_size = kCinderBlockSize;
    if (root["block_size_m"]) block_size = vec<3>(root["block_size_m"], "block_size_m");
    if (const YAML::Node bs = root["boxes"]) {
      if (!bs.IsSequence()) error(bs, "boxes must be a list");
      for (std::size_t i = 0; i < bs.size(); ++i) {
        const YAML::Node b = bs[i];
        const std::string where = fmt::format("boxes[{}]", i);
        checkKeys(b, where, {"center", "size", "yaw_deg", "roll_deg", "pitch_deg", "material"});
        if (!b["center"]) error(b, where + " needs a center");
        Box box;
        box.size = block_size;
        box.center = vec<3>(b["center"], where + ".center");
        if (b["size"]) box.size = vec<3>(b["size"], where + ".size");
        if (b["yaw_deg"]) box.yaw_rad = degToRad(number(b["yaw_deg"], where + ".yaw_deg"));
        if (b["roll_deg"]) box.roll_rad = degToRad(number(b["roll_deg"], where + ".roll_deg"));
        if (b["pitch_deg"]) box.pitch_rad = degToRad(number(b["pitch_deg"], where + ".pitch_deg"));
        if (b["material"]) box.material = text(b["material"], where + ".material");
        if (!(box.size.array() > 0).all()) error(b, where + ".size must be positive");
        if (!c.materials.count(box.material)) error(b, fmt::format("{}: unknown material '{}'", where, box.material));
        c.boxes.push_back(box);
      }
    }
    if (const YAML::Node ms = root["meshes"]) {
      if (!ms.IsSequence()) error(ms, "meshes must be a list");
      for (std::size_t i = 0; i < ms.size(); ++i) {
        const YAML::Node m = ms[i];
        const std::string where = fmt::format("meshes[{}]", i);
        checkKeys(m, where, {"file", "material", "xyz", "rpy_deg"});
        if (!m["file"]) error(m, where + " needs a file");
        MeshTerrain mt;
        mt.file = text(m["file"], where + ".file");
        if (m["material"]) mt.material = text(m["material"], where + ".material");
        Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
        if (m["xyz"]) xyz = vec<3>(m["xyz"], where + ".xyz");
        if (m["rpy_deg"]) rpy = vec<3>(m["rpy_deg"], where + ".rpy_deg");
        mt.T_world_mesh = poseFromXYZRPY(xyz.x(), xyz.y(), xyz.z(), degToRad(rpy.x()), degToRad(rpy.y()), degToRad(rpy.z()));
        const std::filesystem::path file = mt.file.is_absolute() ? mt.file : base_ / mt.file;
        mt.mesh = readMesh(file).transformed(mt.T_world_mesh);
        c.meshes.push_back(std::move(mt));
      }
    }
    if (const YAML::Node ms = root["movers"]) {
      if (!ms.IsSequence()) error(ms, "movers must be a list");
      for (std::size_t i = 0; i < ms.size(); ++i) {
        const YAML::Node m = ms[i];
        const std::string where = fmt::format("movers[{}]", i);
        checkKeys(m, where, {"kind", "size", "yaw_deg", "material", "loop", "path"});
        MovingObject mo;
        if (m["kind"]) mo.kind = text(m["kind"], where + ".kind");
        if (mo.kind == "person") mo.size = {0.45, 0.25, 1.75};
        if (m["size"]) mo.size = vec<3>(m["size"], where + ".size");
        if (m["yaw_deg"]) mo.yaw_rad = degToRad(number(m["yaw_deg"], where + ".yaw_deg"));
        if (m["material"]) mo.material = text(m["material"], where + ".material");
        if (m["loop"]) mo.loop = m["loop"].as<bool>();
        const YAML::Node p = m["path"];
        if (!p || !p.IsSequence() || p.size() == 0) error(m, where + ".path must be a list of [t_s, x, y, z]");
        for (std::size_t k = 0; k < p.size(); ++k) {
          const Eigen::Vector4d w = vec<4>(p[k], fmt::format("{}.path[{}]", where, k));
          mo.path.push_back({w[0], w.tail<3>()});
        }
        c.movers.push_back(mo);
      }
    }
    if (const YAML::Node s = root["start"]) {
      checkKeys(s, "start", {"xy", "yaw_deg"});
      if (s["xy"]) c.start_xy = vec<2>(s["xy"], "start.xy");
      if (s["yaw_deg"]) c.start_yaw_rad = degToRad(number(s["yaw_deg"], "start.yaw_deg"));
    }
    if (root["goal_x_m"]) c.goal_x_m = number(root["goal_x_m"], "goal_x_m");
    if (root["extent"]) {
      c.extent = vec<4>(root["extent"], "extent");
      if (!(c.extent[1] > c.extent[0] && c.extent[3] > c.extent[2])) error(root["extent"], "extent must be [x_min, x_max, y_min, y_max] with min < max");
    }
    if (const YAML::Node g = root["generator"]) {
      checkKeys(g, "generator", {"type", "rows"});
      if (!g["type"] || text(g["type"], "generator.type") != "random") error(g, "generator.type must be 'random'");
      RandomCourseParams params;
      if (g["rows"]) params.rows = static_cast<int>(number(g["rows"], "generator.rows"));
      if (params.rows < 1 || params.rows > 200) error(g, "generator.rows must be within 1..200");
      c.generator = params;
    }
    try {
      if (!c.generator) c.validate();
    } catch (const Error& e) {
      fail(ErrorCategory::Input, "{}: {}", source_, e.what());
    }
    return c;
  }

 private:
  std::string source_;
  std::filesystem::path base_;
};

void computeExtent(Course& c) {
  if (c.extent[1] > c.extent[0]) return;
  double x0 = c.start_xy.x() - 1, x1 = std::max(c.goal_x_m, c.start_xy.x()) + 1.0;
  double y0 = c.start_xy.y() - 1, y1 = c.start_xy.y() + 1;
  auto grow = [&](const Eigen::Vector3f& v) {
    x0 = std::min<double>(x0, v.x()), x1 = std::max<double>(x1, v.x());
    y0 = std::min<double>(y0, v.y()), y1 = std::max<double>(y1, v.y());
  };
  for (const auto& b : c.boxes)
    for (const auto& v : boxMesh(b.size, b.pose()).vertices) grow(v);
  for (const auto& m : c.meshes)
    for (const auto& v : m.mesh.vertices) grow(v);
  c.extent = {x0, x1, y0, y1};
}

}  // namespace

Course courseFromYaml(const std::string& yaml, const std::string& source, const std::filesystem::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: malformed YAML: {}", source, e.mark.line + 1, e.msg);
  }
  CourseParser parser(source, base_dir);
  Course c = parser.parse(root);
  if (!c.generator) computeExtent(c);
  return c;
}

Course readCourse(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(ErrorCategory::Input, "cannot open course file '{}'", file.string());
  std::stringstream s;
  s << in.rdbuf();
  return courseFromYaml(s.str(), file.string(), file.parent_path());
}

std::string courseToYaml(const Course& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::BeginMap;
  out << YAML::Key << "footfall_course" << YAML::Value << 1;
  out << YAML::Key << "name" << YAML::Value << c.name;
  if (!c.description.empty()) out << YAML::Key << "description" << YAML::Value << c.description;
  out << YAML::Key << "floor";
  if (c.floor_height_m) {
    out << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "height_m" << YAML::Value << *c.floor_height_m
        << YAML::Key << "material" << YAML::Value << c.floor_material << YAML::EndMap;
  } else {
    out << YAML::Value << "none";
  }
  out << YAML::Key << "materials" << YAML::Value << YAML::BeginMap;
  for (const auto& [n, m] : c.materials) {
    out << YAML::Key << n << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "texture" << YAML::Value << m.texture
        << YAML::Key << "contrast" << YAML::Value << m.contrast << YAML::Key << "color" << YAML::Value << YAML::Flow
        << YAML::BeginSeq << m.color.x() << m.color.y() << m.color.z() << YAML::EndSeq << YAML::Key << "scale_m"
        << YAML::Value << m.scale_m << YAML::EndMap;
  }
  out << YAML::EndMap;
  auto seq3 = [&](const Eigen::Vector3d& v) { out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq; };
  out << YAML::Key << "boxes" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : c.boxes) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "center" << YAML::Value;
    seq3(b.center);
    out << YAML::Key << "size" << YAML::Value;
    seq3(b.size);
    if (b.yaw_rad != 0) out << YAML::Key << "yaw_deg" << YAML::Value << radToDeg(b.yaw_rad);
    if (b.roll_rad != 0) out << YAML::Key << "roll_deg" << YAML::Value << radToDeg(b.roll_rad);
    if (b.pitch_rad != 0) out << YAML::Key << "pitch_deg" << YAML::Value << radToDeg(b.pitch_rad);
    out << YAML::Key << "material" << YAML::Value << b.material << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (!c.meshes.empty()) {
    out << YAML::Key << "meshes" << YAML::Value << YAML::BeginSeq;
    for (const auto& m : c.meshes) {
      const XYZRPY p = toXYZRPY(m.T_world_mesh);
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "file" << YAML::Value << m.file.string() << YAML::Key << "material"
          << YAML::Value << m.material << YAML::Key << "xyz" << YAML::Value;
      seq3({p.x, p.y, p.z});
      out << YAML::Key << "rpy_deg" << YAML::Value;
      seq3({radToDeg(p.roll), radToDeg(p.pitch), radToDeg(p.yaw)});
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!c.movers.empty()) {
    out << YAML::Key << "movers" << YAML::Value << YAML::BeginSeq;
    for (const auto& m : c.movers) {
      out << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << m.kind << YAML::Key << "size" << YAML::Value;
      seq3(m.size);
      out << YAML::Key << "yaw_deg" << YAML::Value << radToDeg(m.yaw_rad) << YAML::Key << "material" << YAML::Value << m.material
          << YAML::Key << "loop" << YAML::Value << m.loop << YAML::Key << "path" << YAML::Value << YAML::BeginSeq;
      for (const auto& w : m.path)
        out << YAML::Flow << YAML::BeginSeq << w.t_s << w.position.x() << w.position.y() << w.position.z() << YAML::EndSeq;
      out << YAML::EndSeq << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "xy" << YAML::Value << YAML::Flow
      << YAML::BeginSeq << c.start_xy.x() << c.start_xy.y() << YAML::EndSeq << YAML::Key << "yaw_deg" << YAML::Value
      << radToDeg(c.start_yaw_rad) << YAML::EndMap;
  out << YAML::Key << "goal_x_m" << YAML::Value << c.goal_x_m;
  out << YAML::Key << "extent" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.extent[0] << c.extent[1] << c.extent[2]
      << c.extent[3] << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Course generateRandomCourse(const RandomCourseParams& params) {
  if (!(params.difficulty >= 0 && params.difficulty <= 1))
    fail(ErrorCategory::Input, "random course difficulty must be within [0, 1], got {}", params.difficulty);
  if (params.rows < 1) fail(ErrorCategory::Input, "random course needs at least one row, got {}", params.rows);
  std::mt19937_64 rng(0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(params.seed) * 0xBF58476D1CE4E5B9ULL);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double d = params.difficulty;
  Course c;
  c.name = "random";
  c.description = fmt::format("random cinder-block course, seed {}, difficulty {}", params.seed, d);
  c.materials["floor"] = Material{"gravel", 0.55, {0.5, 0.48, 0.45}, 0.03};
  c.materials["block"] = Material{"concrete", 0.6, {0.62, 0.6, 0.57}, 0.03};
  c.materials["block_dark"] = Material{"concrete", 0.55, {0.45, 0.44, 0.42}, 0.025};
  const Eigen::Vector3d block = kCinderBlockSize;
  // Rows of blocks with the long side along x (0.40 m), six across (1.2 m); the course starts
  // 0.6 m ahead of the robot. Each row has a base height (a random walk with steps up to
  // 0.15 m, i.e. one block layer), individual blocks may be tilted by up to 15 deg * difficulty,
  // and rows are separated by cracks or gaps of up to 0.12 m * difficulty.
  double x = 0.6;
  int layers = 0;
  for (int r = 0; r < params.rows; ++r) {
    const int delta = u01(rng) < 0.35 + 0.3 * d ? (u01(rng) < 0.5 ? 1 : -1) : 0;
    layers = std::clamp(layers + delta, 0, 2 + static_cast<int>(std::round(d)));
    // The last rows come down one layer per row to a top block on the floor (0.15 m): a robot
    // steps down at most 0.25 m, and a course must end where it can step off.
    layers = std::min(layers, params.rows - 1 - r);
    const double gap = u01(rng) * (0.02 + 0.10 * d);
    x += gap;
    for (int k = 0; k < 6; ++k) {
      const double y = -0.5 + 0.2 * k;
      const double jitter = (u01(rng) - 0.5) * 0.03 * d;
      const double cx = x + block.x() / 2 + jitter;
      int local_layers = layers;
      if (u01(rng) < 0.2 * d && local_layers > 0) local_layers -= 1;
      for (int l = 0; l < local_layers; ++l) {
        Box b;
        b.center = {cx, y, block.z() * (l + 0.5)};
        b.material = (r + k + l) % 3 == 0 ? "block_dark" : "block";
        c.boxes.push_back(b);
      }
      // Top block: flat or tilted. A tilted block rests with one edge on the layer below and
      // is pitched (or rolled) by up to 15 deg * difficulty.
      Box top;
      top.material = (r + k + local_layers) % 3 == 0 ? "block_dark" : "block";
      const double base_z = block.z() * local_layers;
      const double tilt = u01(rng) < 0.5 * d ? (u01(rng) - 0.5) * 2 * degToRad(15.0) * d : 0.0;
      if (u01(rng) < 0.5) {
        top.pitch_rad = tilt;
        // Lowest point of the tilted box on base_z: centre height = base + (h cos + l sin|t|)/2.
        top.center = {cx, y, base_z + (block.z() * std::cos(tilt) + block.x() * std::sin(std::abs(tilt))) / 2};
      } else {
        top.roll_rad = tilt;
        top.center = {cx, y, base_z + (block.z() * std::cos(tilt) + block.y() * std::sin(std::abs(tilt))) / 2};
      }
      c.boxes.push_back(top);
    }
    x += block.x();
  }
  c.start_xy = {0.0, 0.0};
  c.goal_x_m = x + 0.6;
  computeExtent(c);
  return c;
}

std::vector<std::string> coursePresetNames(const std::filesystem::path& courses_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(courses_dir, ec))
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace footfall::sim
