#include "footfall/sim/humanoid.hpp"

#include <algorithm>
#include <cmath>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"

namespace footfall::sim {
namespace {

double smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

/// Box spanning the segment a-b with a square cross-section, its x axis as close to `forward`
/// as the segment allows.
Box segmentBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double thickness, const Eigen::Vector3d& forward) {
  Box box;
  const Eigen::Vector3d axis = b - a;
  const double len = std::max(axis.norm(), 1e-6);
  const Eigen::Vector3d z = axis / len;
  Eigen::Vector3d x = forward - forward.dot(z) * z;
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  const XYZRPY p = toXYZRPY(T);
  box.center = (a + b) / 2;
  box.size = {thickness, thickness, len};
  box.roll_rad = p.roll;
  box.pitch_rad = p.pitch;
  box.yaw_rad = p.yaw;
  box.material = "robot";
  return box;
}

Box poseBox(const Eigen::Isometry3d& T, const Eigen::Vector3d& size) {
  Box box;
  const XYZRPY p = toXYZRPY(T);
  box.center = T.translation();
  box.size = size;
  box.roll_rad = p.roll;
  box.pitch_rad = p.pitch;
  box.yaw_rad = p.yaw;
  box.material = "robot";
  return box;
}

}  // namespace

StepSafety checkStepSafety(const RayScene& terrain, const Footstep& commanded, const FootConfig& foot, const SimSafetyConfig& config) {
  StepSafety s;
  const FootSupport support = footSupport(terrain, commanded.position.head<2>(), commanded.yaw_rad, foot.contact_length_m,
                                          foot.contact_width_m, config.sample_spacing_m);
  if (!support.valid) {
    s.safe = false;
    s.reason = "nothing under the foot";
    s.height_error_m = std::numeric_limits<double>::infinity();
    s.normal_error_rad = kPi;
    s.landed_position = commanded.position;
    return s;
  }
  s.supported_fraction = support.supported_fraction;
  s.landed_position = {commanded.position.x(), commanded.position.y(), support.center_height_m};
  s.landed_normal = support.plane.normal;
  s.height_error_m = std::abs(commanded.position.z() - support.center_height_m);
  const Eigen::Vector3d n = commanded.normal.normalized();
  s.normal_error_rad = std::acos(std::clamp(n.dot(support.plane.normal), -1.0, 1.0));
  std::vector<std::string> reasons;
  if (s.supported_fraction < config.min_support_fraction)
    reasons.push_back(fmt::format("support {:.2f} < {:.2f}", s.supported_fraction, config.min_support_fraction));
  if (s.height_error_m > config.max_height_error_m)
    reasons.push_back(fmt::format("height error {:.3f} m > {:.3f} m", s.height_error_m, config.max_height_error_m));
  if (s.normal_error_rad > degToRad(config.max_normal_error_deg))
    reasons.push_back(fmt::format("normal error {:.2f} deg > {:.2f} deg", radToDeg(s.normal_error_rad), config.max_normal_error_deg));
  s.safe = reasons.empty();
  for (std::size_t i = 0; i < reasons.size(); ++i) s.reason += (i ? "; " : "") + reasons[i];
  return s;
}

std::optional<Footstep> footstepOnTerrain(const RayScene& terrain, Side side, double x, double y, double yaw_rad, const FootConfig& foot) {
  const FootSupport support = footSupport(terrain, {x, y}, yaw_rad, foot.contact_length_m, foot.contact_width_m, 0.02);
  if (!support.valid) return std::nullopt;
  Footstep f;
  f.side = side;
  f.position = {x, y, support.center_height_m};
  f.yaw_rad = yaw_rad;
  f.normal = support.plane.normal;
  return f;
}

// ---------------------------------------------------------------------------------------------

Humanoid::Humanoid(const RobotConfig& robot, const SimConfig& sim, const RayScene& terrain, const Footstep& left, const Footstep& right)
    : robot_(robot), body_(sim.robot_model), safety_(sim.safety), terrain_(terrain), left_(left), right_(right) {
  robot_.validate();
  body_.validate();
  if (left.side != Side::Left || right.side != Side::Right) fail(ErrorCategory::Input, "humanoid needs a left and a right footstep");
  if (!left.position.allFinite() || !right.position.allFinite()) fail(ErrorCategory::Input, "humanoid start feet must be finite");
  startPhase(GaitPhase::Standing, robot_.gait.double_support_duration_s);
}

std::pair<Footstep, Footstep> Humanoid::standingFeet(const RayScene& terrain, const Eigen::Vector2d& mid_xy, double yaw_rad,
                                                      const RobotConfig& robot) {
  const Eigen::Vector2d lateral(-std::sin(yaw_rad), std::cos(yaw_rad));
  const double half = robot.step.width_nominal_m / 2;
  auto place = [&](Side side, double sign) {
    const Eigen::Vector2d xy = mid_xy + sign * half * lateral;
    auto f = footstepOnTerrain(terrain, side, xy.x(), xy.y(), yaw_rad, robot.foot);
    if (!f) fail(ErrorCategory::Input, "no ground under the {} foot at the start ({:.2f}, {:.2f})", toString(side), xy.x(), xy.y());
    return *f;
  };
  return {place(Side::Left, 1.0), place(Side::Right, -1.0)};
}

void Humanoid::startPhase(GaitPhase phase, double duration_s) {
  weight_start_ = weightAt(time_s_);
  phase_ = phase;
  phase_start_s_ = time_s_;
  phase_duration_s_ = duration_s;
  if (phase == GaitPhase::Standing) weight_target_ = 0.0;
}

double Humanoid::weightAt(double t) const {
  if (phase_ == GaitPhase::Swing) return weight_target_;
  const double s = phase_duration_s_ > 0 ? (t - phase_start_s_) / phase_duration_s_ : 1.0;
  return weight_start_ + (weight_target_ - weight_start_) * smooth(s);
}

void Humanoid::setPlan(const std::vector<Footstep>& steps) {
  for (const auto& s : steps)
    if (!s.position.allFinite() || !std::isfinite(s.yaw_rad) || !s.normal.allFinite() || s.normal.norm() < 1e-9)
      fail(ErrorCategory::Input, "footstep plan contains a non-finite step");
  queue_.assign(steps.begin(), steps.end());
}

std::optional<Footstep> Humanoid::swingTarget() const { return phase_ == GaitPhase::Swing ? swing_target_ : std::nullopt; }

std::vector<StepEvent> Humanoid::advance(double dt_s) {
  if (!(dt_s >= 0) || !std::isfinite(dt_s)) fail(ErrorCategory::Input, "time step must be >= 0, got {}", dt_s);
  std::vector<StepEvent> events;
  const double t_end = time_s_ + dt_s;
  for (int guard = 0; guard < 100000; ++guard) {
    if (phase_ == GaitPhase::Standing) {
      if (!queue_.empty()) {
        startPhase(GaitPhase::DoubleSupport, robot_.gait.double_support_duration_s);
        weight_target_ = queue_.front().side == Side::Left ? -1.0 : 1.0;  // onto the stance foot
        continue;
      }
      if (steps_taken_ > 0) standing_time_s_ += t_end - time_s_;
      time_s_ = t_end;
      break;
    }
    const double phase_end = phase_start_s_ + phase_duration_s_;
    if (phase_end > t_end) {
      time_s_ = t_end;
      break;
    }
    time_s_ = phase_end;
    if (phase_ == GaitPhase::DoubleSupport) {
      if (queue_.empty()) {
        startPhase(GaitPhase::Standing, robot_.gait.double_support_duration_s);
        continue;
      }
      const Footstep target = queue_.front();
      queue_.pop_front();
      // Commit to the stance side of this step (the queue may have started with another side).
      weight_target_ = target.side == Side::Left ? -1.0 : 1.0;
      weight_start_ = weight_target_;
      swing_start_ = foot(target.side);
      swing_target_ = target;
      swing_commanded_ = target;
      const StepSafety landing = checkStepSafety(terrain_, target, robot_.foot, safety_);
      swing_target_->position = landing.landed_position;
      swing_target_->normal = landing.landed_normal;
      // Apex above everything between start and target, so the swing foot never clips an edge.
      const double terrain_max = maxHeightAlong(terrain_, swing_start_.position.head<2>(), target.position.head<2>(),
                                                robot_.foot.sole_width_m / 2);
      swing_apex_m_ = std::max({swing_start_.position.z(), landing.landed_position.z(), std::isfinite(terrain_max) ? terrain_max : -1e9}) +
                      robot_.gait.swing_height_m;
      StepEvent e;
      e.type = StepEvent::Type::Liftoff;
      e.side = target.side;
      e.target = target;
      e.time_s = time_s_;
      e.step_index = steps_taken_;
      e.safety = landing;
      swing_safety_ = landing;
      events.push_back(e);
      phase_ = GaitPhase::Swing;
      phase_start_s_ = time_s_;
      phase_duration_s_ = robot_.gait.swing_duration_s;
    } else {  // Swing ends: touchdown
      StepEvent e;
      e.type = StepEvent::Type::Touchdown;
      e.side = swing_target_->side;
      e.time_s = time_s_;
      e.step_index = steps_taken_;
      e.target = swing_commanded_;
      e.safety = swing_safety_;
      Footstep landed = *swing_target_;
      (swing_target_->side == Side::Left ? left_ : right_) = landed;
      ++steps_taken_;
      last_touchdown_s_ = time_s_;
      events.push_back(e);
      swing_target_.reset();
      if (!queue_.empty()) {
        phase_ = GaitPhase::Standing;  // so that weightAt reads the stance weight as the start
        startPhase(GaitPhase::DoubleSupport, robot_.gait.double_support_duration_s);
        weight_start_ = weight_target_;
        weight_target_ = queue_.front().side == Side::Left ? -1.0 : 1.0;
      } else {
        const double w = weight_target_;
        startPhase(GaitPhase::Standing, robot_.gait.double_support_duration_s);
        weight_start_ = w;
      }
    }
  }
  return events;
}

Eigen::Isometry3d Humanoid::swingPoseAt(double s) const {
  const Footstep& a = swing_start_;
  const Footstep& b = *swing_target_;
  // Lift vertically, move at the apex, lower vertically (clearance over everything in between).
  const double lift = smooth(s / 0.2), move = smooth((s - 0.2) / 0.6), lower = smooth((s - 0.8) / 0.2);
  Footstep f = b;
  f.position.head<2>() = a.position.head<2>() + move * (b.position.head<2>() - a.position.head<2>());
  if (s < 0.2) f.position.z() = a.position.z() + lift * (swing_apex_m_ - a.position.z());
  else if (s < 0.8) f.position.z() = swing_apex_m_;
  else f.position.z() = swing_apex_m_ + lower * (b.position.z() - swing_apex_m_);
  f.yaw_rad = a.yaw_rad + move * angleDifference(b.yaw_rad, a.yaw_rad);
  f.normal = ((1 - move) * a.normal + move * b.normal).normalized();
  return f.pose();
}

Eigen::Isometry3d Humanoid::footPose(Side side) const {
  if (phase_ == GaitPhase::Swing && swing_target_ && swing_target_->side == side) {
    const double s = std::clamp((time_s_ - phase_start_s_) / phase_duration_s_, 0.0, 1.0);
    return swingPoseAt(s);
  }
  return foot(side).pose();
}

Eigen::Isometry3d Humanoid::pelvisPoseAt(double t) const {
  const Eigen::Isometry3d L = footPose(Side::Left), R = footPose(Side::Right);
  (void)t;
  const Eigen::Vector2d lxy = L.translation().head<2>(), rxy = R.translation().head<2>();
  const Eigen::Vector2d mid = (lxy + rxy) / 2;
  Eigen::Vector2d lateral = lxy - rxy;
  lateral = lateral.norm() > 1e-9 ? Eigen::Vector2d(lateral.normalized()) : Eigen::Vector2d(0, 1);
  const double w = weightAt(time_s_);
  double base_z = (left_.position.z() + right_.position.z()) / 2;
  double bounce = 0.0;
  if (phase_ == GaitPhase::Swing && swing_target_) {
    const double s = std::clamp((time_s_ - phase_start_s_) / phase_duration_s_, 0.0, 1.0);
    const double stance_z = foot(opposite(swing_target_->side)).position.z();
    base_z = (1 - s) * (stance_z + swing_start_.position.z()) / 2 + s * (stance_z + swing_target_->position.z()) / 2;
    bounce = body_.bounce_m * std::sin(kPi * s);
  }
  const double yaw = std::atan2(std::sin(yawOf(L)) + std::sin(yawOf(R)), std::cos(yawOf(L)) + std::cos(yawOf(R)));
  const Eigen::Vector2d xy = mid + w * body_.sway_m * lateral;
  return poseFromXYYaw(xy.x(), xy.y(), yaw, base_z + body_.pelvis_height_m + bounce);
}

Eigen::Isometry3d Humanoid::pelvisPose() const { return pelvisPoseAt(time_s_); }

Eigen::Isometry3d Humanoid::cameraPoseAt(double t) const {
  const Eigen::Isometry3d P = pelvisPoseAt(t);
  const double yaw = yawOf(P);
  Eigen::Vector3d pos = P * Eigen::Vector3d(body_.camera_forward_m, 0.0, body_.camera_height_m - body_.pelvis_height_m);
  double pitch = degToRad(body_.camera_pitch_deg);
  // Impact shake: a damped oscillation after each touchdown.
  const double since = t - last_touchdown_s_;
  if (since >= 0 && since < body_.shake_duration_s * 2) {
    const double envelope = std::exp(-3.0 * since / body_.shake_duration_s) * std::sin(2 * kPi * body_.shake_frequency_hz * since);
    pitch += degToRad(body_.shake_deg) * envelope;
    pos.z() -= body_.shake_m * envelope;
  }
  return cameraPoseLooking(pos, yaw, pitch);
}

Eigen::Isometry3d Humanoid::cameraPose() const { return cameraPoseAt(time_s_); }

CameraMotion Humanoid::cameraMotion(double dt_s) const {
  Humanoid ahead = *this;
  ahead.advance(dt_s);
  const Eigen::Isometry3d A = cameraPose(), B = ahead.cameraPose();
  CameraMotion m;
  m.linear_mps = (B.translation() - A.translation()) / dt_s;
  const Eigen::AngleAxisd d(B.linear() * A.linear().transpose());
  m.angular_radps = d.axis() * d.angle() / dt_s;
  return m;
}

std::vector<DynamicBox> Humanoid::bodyBoxes() const {
  std::vector<DynamicBox> out;
  const Eigen::Isometry3d P = pelvisPose();
  const Eigen::Vector3d forward = P.linear().col(0);
  int part = 0;
  auto add = [&](const Box& b) { out.push_back({b, SurfaceKind::Robot, part++}); };
  add(poseBox(P * Eigen::Translation3d(0, 0, 0.05), {0.22, body_.hip_width_m + body_.leg_thickness_m, 0.18}));
  for (Side side : {Side::Left, Side::Right}) {
    const double sign = side == Side::Left ? 1.0 : -1.0;
    const Eigen::Vector3d hip = P * Eigen::Vector3d(0, sign * body_.hip_width_m / 2, -0.05);
    const Eigen::Isometry3d F = footPose(side);
    const Eigen::Vector3d ankle = F * Eigen::Vector3d(-0.03, 0, body_.sole_height_m + 0.03);
    // Two-link leg: the knee bends forward in the plane of hip, ankle and the heading.
    const double l1 = body_.thigh_length_m, l2 = body_.shin_length_m;
    Eigen::Vector3d d = ankle - hip;
    double dist = std::clamp(d.norm(), 1e-3, l1 + l2 - 1e-4);
    const Eigen::Vector3d dir = d.normalized();
    const double a = (l1 * l1 - l2 * l2 + dist * dist) / (2 * dist);
    const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
    Eigen::Vector3d bend = forward - forward.dot(dir) * dir;
    bend = bend.norm() > 1e-6 ? Eigen::Vector3d(bend.normalized()) : dir.unitOrthogonal();
    const Eigen::Vector3d knee = hip + a * dir + h * bend;
    const Eigen::Vector3d ankle_reached = hip + dist * dir;
    add(segmentBox(hip, knee, body_.leg_thickness_m * 1.15, forward));
    add(segmentBox(knee, ankle_reached, body_.leg_thickness_m, forward));
    add(poseBox(F * Eigen::Translation3d(0, 0, body_.sole_height_m / 2),
                {robot_.foot.sole_length_m, robot_.foot.sole_width_m, body_.sole_height_m}));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

StateEstimator::StateEstimator(const SimEstimatorConfig& config, int seed)
    : config_(config), rng_(0xA5A5F00DULL ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(seed)) * 0x9E3779B97F4A7C15ULL)) {
  config_.validate();
}

void StateEstimator::onTouchdown(const Eigen::Isometry3d& T_world_pelvis) {
  std::normal_distribution<double> n01(0.0, 1.0);
  // 2-D Gaussian with per-axis sigma s has mean norm s * sqrt(pi / 2).
  const double sigma_xy = config_.translation_drift_per_step_m / std::sqrt(kPi / 2);
  const Eigen::Vector3d delta(sigma_xy * n01(rng_), sigma_xy * n01(rng_), config_.vertical_drift_per_step_m * n01(rng_));
  const double dyaw = degToRad(config_.yaw_drift_per_step_deg + config_.yaw_noise_per_step_deg * n01(rng_));
  const Eigen::Vector3d p = drift_ * T_world_pelvis.translation();
  Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
  rot.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  rot.translation() = p - rot.linear() * p;
  drift_ = Eigen::Translation3d(delta) * rot * drift_;
}

}  // namespace footfall::sim
