#include "footfall/sim/reference_path.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/ranges.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/sim/humanoid.hpp"

namespace footfall::sim {
namespace {

struct Node {
  Footstep left, right;
  Side next = Side::Left;
  std::vector<Footstep> steps;
  double score() const { return (left.position.x() + right.position.x()) / 2; }
};

class Steppability {
 public:
  Steppability(const World& world, const RobotConfig& robot, const ReferencePathOptions& o, double yaw)
      : world_(world), robot_(robot), o_(o), yaw_(yaw) {}

  std::optional<Footstep> at(Side side, long ix, long iy) {
    const auto key = std::make_pair(ix, iy);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      const double x = ix * o_.lattice_m, y = iy * o_.lattice_m;
      std::optional<Footstep> f;
      const FootSupport s = footSupport(world_.staticScene(), {x, y}, yaw_, robot_.foot.contact_length_m + 2 * o_.margin_m,
                                        robot_.foot.contact_width_m + 2 * o_.margin_m, 0.02);
      if (s.valid && s.supported_fraction >= 0.999 && s.max_penetration_m <= 0 && s.plane.tiltRad() <= degToRad(o_.max_tilt_deg)) {
        Footstep step;
        step.position = {x, y, s.center_height_m};
        step.yaw_rad = yaw_;
        step.normal = s.plane.normal;
        f = step;
      }
      it = cache_.emplace(key, f).first;
    }
    if (!it->second) return std::nullopt;
    Footstep f = *it->second;
    f.side = side;
    return f;
  }

 private:
  const World& world_;
  const RobotConfig& robot_;
  const ReferencePathOptions& o_;
  double yaw_;
  std::map<std::pair<long, long>, std::optional<Footstep>> cache_;
};

}  // namespace

std::optional<std::vector<Footstep>> referenceFootstepPath(const World& world, const RobotConfig& robot,
                                                           const ReferencePathOptions& o) {
  const Course& course = world.course();
  // Positions along the course heading; the presets and the generator run along +x.
  const double yaw = course.start_yaw_rad;
  if (std::abs(wrapAngle(yaw)) > 1e-9) fail(ErrorCategory::Input, "reference footstep paths need a course along +x (start yaw 0)");
  Steppability steppable(world, robot, o, yaw);
  const auto snap = [&](double v) { return std::lround(v / o.lattice_m); };
  Node start;
  {
    const double half = robot.step.width_nominal_m / 2;
    const long ix = snap(course.start_xy.x());
    auto l = steppable.at(Side::Left, ix, snap(course.start_xy.y() + half));
    auto r = steppable.at(Side::Right, ix, snap(course.start_xy.y() - half));
    if (!l || !r) return std::nullopt;
    start.left = *l;
    start.right = *r;
  }
  const double goal = course.goal_x_m;
  std::vector<Node> beam{start};
  std::set<std::tuple<long, long, long, long, int>> seen;
  const long max_dx = static_cast<long>(std::floor(robot.step.forward_max_m / o.lattice_m + 1e-9));
  const long min_dx = -static_cast<long>(std::floor(std::min(0.05, robot.step.backward_max_m) / o.lattice_m + 1e-9));
  std::vector<long> widths;
  for (double w = robot.step.width_min_m; w <= robot.step.width_max_m + 1e-9; w += 0.05) widths.push_back(snap(w) > 0 ? snap(w) : 1);
  for (int depth = 0; depth < o.max_steps; ++depth) {
    std::vector<Node> children;
    for (const Node& n : beam) {
      if (std::min(n.left.position.x(), n.right.position.x()) > goal) return n.steps;
      const Side s = n.next;
      const Footstep& stance = s == Side::Left ? n.right : n.left;
      const long sx = snap(stance.position.x()), sy = snap(stance.position.y());
      const double sign = s == Side::Left ? 1.0 : -1.0;
      for (long dx = min_dx; dx <= max_dx; ++dx)
        for (long w : widths) {
          const auto f = steppable.at(s, sx + dx, sy + static_cast<long>(sign) * w);
          if (!f) continue;
          const double dz = f->position.z() - stance.position.z();
          if (dz > robot.step.step_up_max_m || -dz > robot.step.step_down_max_m) continue;
          Node c = n;
          (s == Side::Left ? c.left : c.right) = *f;
          c.next = opposite(s);
          const auto key = std::make_tuple(snap(c.left.position.x()), snap(c.left.position.y()), snap(c.right.position.x()),
                                           snap(c.right.position.y()), static_cast<int>(c.next));
          if (!seen.insert(key).second) continue;
          c.steps.push_back(*f);
          children.push_back(std::move(c));
        }
    }
    if (children.empty()) return std::nullopt;
    // Keep the most advanced stances; prefer flatter footholds among equals.
    std::sort(children.begin(), children.end(), [](const Node& a, const Node& b) {
      if (std::abs(a.score() - b.score()) > 1e-9) return a.score() > b.score();
      return a.steps.back().normal.z() > b.steps.back().normal.z();
    });
    if (static_cast<int>(children.size()) > o.beam_width) children.resize(static_cast<std::size_t>(o.beam_width));
    beam = std::move(children);
  }
  return std::nullopt;
}

std::filesystem::path resolveCoursePath(const std::string& name_or_path, const std::filesystem::path& courses_dir) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".yaml")) return name_or_path;
  const std::filesystem::path file = courses_dir / (name_or_path + ".yaml");
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) return file;
  fail(ErrorCategory::Input, "unknown course '{}' (available: {})", name_or_path, fmt::join(coursePresetNames(courses_dir), ", "));
}

Course generateTraversableCourse(const RandomCourseParams& params, const RobotConfig& robot) {
  for (int attempt = 0; attempt < 64; ++attempt) {
    RandomCourseParams p = params;
    p.seed = params.seed + attempt * 1000003;
    Course c = generateRandomCourse(p);
    const World world(c);
    if (referenceFootstepPath(world, robot)) {
      c.description = fmt::format("random cinder-block course, seed {}, difficulty {}{}", params.seed, params.difficulty,
                                  attempt ? fmt::format(" (candidate {})", attempt) : std::string());
      return c;
    }
  }
  fail(ErrorCategory::Numeric, "no traversable random course found for seed {} at difficulty {}", params.seed, params.difficulty);
}

Course loadCourse(const std::string& name_or_path, const std::filesystem::path& courses_dir, int seed, double difficulty,
                  const RobotConfig& robot) {
  Course c = readCourse(resolveCoursePath(name_or_path, courses_dir));
  if (!c.generator) return c;
  RandomCourseParams params = *c.generator;
  params.seed = seed;
  params.difficulty = difficulty;
  Course generated = generateTraversableCourse(params, robot);
  for (const auto& [n, m] : c.materials)
    if (n != "floor" && n != "block") generated.materials.insert_or_assign(n, m);
  return generated;
}

}  // namespace footfall::sim
