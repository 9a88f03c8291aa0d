#include "footfall/sim/render.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/sim/texture.hpp"

namespace footfall::sim {
namespace {

std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

/// Counter-based random numbers: the same (seed, frame, camera, pixel) always gives the same
/// values, whichever thread renders the pixel.
struct PixelRng {
  std::uint64_t state;
  PixelRng(std::uint64_t seed, std::uint64_t frame, std::uint64_t camera, std::uint64_t pixel)
      : state(mix64(seed * 0x9E3779B97F4A7C15ULL ^ mix64(frame * 0xD1B54A32D192ED03ULL ^ mix64(camera + 17 * pixel + 1)))) {}
  double uniform() {
    state = mix64(state + 0x9E3779B97F4A7C15ULL);
    return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  }
  double gaussian() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
  }
};

constexpr double kSkyRadiance = 0.95;

}  // namespace

Eigen::Isometry3d cameraPoseLooking(const Eigen::Vector3d& position, double yaw_rad, double pitch_down_rad) {
  const double c = std::cos(pitch_down_rad), s = std::sin(pitch_down_rad);
  // In the head frame (x forward, y left, z up): optical axis forward and down, image x to the
  // right (-y), image y down.
  Eigen::Matrix3d R_head_cam;
  R_head_cam.col(0) = Eigen::Vector3d(0, -1, 0);
  R_head_cam.col(2) = Eigen::Vector3d(c, 0, -s);
  R_head_cam.col(1) = R_head_cam.col(2).cross(R_head_cam.col(0));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_head_cam;
  T.translation() = position;
  return T;
}

StereoRenderer::StereoRenderer(const World& world, const SimConfig& config) : world_(world), config_(config) {
  config_.validate();
  rig_.left = PinholeCamera::fromFov(config.camera.width_px, config.camera.height_px, degToRad(config.camera.hfov_deg),
                                     degToRad(config.camera.vfov_deg));
  rig_.baseline_m = config.camera.baseline_m;
  const double az = degToRad(config.image.sun_azimuth_deg), el = degToRad(config.image.sun_elevation_deg);
  sun_dir_ = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  // Build the texture tiles the course uses now, not inside the render threads.
  for (const auto& m : world.materials()) {
    Shading sh;
    sh.tile = &TextureTile::get(m.texture);
    sh.inv_scale = static_cast<float>(1.0 / m.scale_m);
    sh.grey = static_cast<float>(m.color.mean());
    sh.amplitude = static_cast<float>(0.45 * m.contrast * config.image.texture_contrast_scale);
    shading_.push_back(sh);
  }
}

double StereoRenderer::radiance(const RayScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const auto hit = scene.intersect(origin, direction);
  if (!hit) return kSkyRadiance;
  const Face& f = *hit->face;
  Eigen::Vector3d n = f.plane.normal;
  if (n.dot(direction) > 0) n = -n;
  const Shading& sh = shading_[static_cast<std::size_t>(f.material)];
  const Eigen::Vector3f rel = hit->point.cast<float>() - f.origin;
  const double u = rel.dot(f.u_axis) * sh.inv_scale, v = rel.dot(f.v_axis) * sh.inv_scale;
  const double pattern = sh.tile->sample(u, v);
  const double albedo = std::clamp(sh.grey * (1.0 + sh.amplitude * pattern), 0.01, 1.0);
  const double cos_sun = n.dot(sun_dir_);
  double irradiance = config_.image.ambient_irradiance * (0.75 + 0.25 * n.z());
  if (cos_sun > 0) {
    const bool shadowed = config_.camera.shadows && scene.occluded(hit->point + 1e-4 * n, sun_dir_, 1e-4, 1e3);
    if (!shadowed) irradiance += config_.image.sun_irradiance * cos_sun;
  }
  return albedo * irradiance;
}

cv::Mat StereoRenderer::renderImage(const RayScene& scene, const Eigen::Isometry3d& T_world_camera, int frame_index, int camera_id,
                                    const CameraMotion& motion) const {
  const PinholeCamera& cam = rig_.left;
  cv::Mat image(cam.height, cam.width, CV_8UC1);
  const int k = static_cast<int>(std::lround(std::sqrt(config_.camera.samples_per_pixel)));
  const int spp = k * k;
  const double full_well = config_.image.full_well_e;
  const double gain = 0.9 * config_.image.exposure * full_well;  // electrons per unit radiance
  const bool blur = config_.camera.motion_blur && config_.camera.exposure_time_s > 0 &&
                    (motion.linear_mps.squaredNorm() > 0 || motion.angular_radps.squaredNorm() > 0);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d o = T_world_camera.translation();
  const auto seed = static_cast<std::uint64_t>(static_cast<std::uint32_t>(config_.seed));
  const float sun_x = static_cast<float>(sun_dir_.x()), sun_y = static_cast<float>(sun_dir_.y()), sun_z = static_cast<float>(sun_dir_.z());
  const double ambient = config_.image.ambient_irradiance, sun = config_.image.sun_irradiance;
  const bool shadows = config_.camera.shadows;
  parallelFor(cam.height, config_.threads, [&](int row) {
    auto* out = image.ptr<std::uint8_t>(row);
    std::vector<PixelRng> rngs;
    rngs.reserve(static_cast<std::size_t>(cam.width));
    std::vector<double> sums(static_cast<std::size_t>(cam.width), 0.0);
    RayPacket8 primary, shadow;
    int lane_col[8];
    int shadow_col[8];
    float shadow_value[8];
    auto flush = [&] {
      if (primary.count == 0) return;
      scene.intersect8(primary);
      shadow.count = 0;
      for (int i = 0; i < primary.count; ++i) {
        const Face* f = primary.face[i];
        if (!f) {
          sums[static_cast<std::size_t>(lane_col[i])] += kSkyRadiance;
          continue;
        }
        const float t = primary.t_far[i];
        const Eigen::Vector3f dir(primary.dx[i], primary.dy[i], primary.dz[i]);
        const Eigen::Vector3f p = Eigen::Vector3f(primary.ox[i], primary.oy[i], primary.oz[i]) + t * dir;
        Eigen::Vector3f n = f->plane.normal.cast<float>();
        if (n.dot(dir) > 0) n = -n;
        const Shading& sh = shading_[static_cast<std::size_t>(f->material)];
        const Eigen::Vector3f rel = p - f->origin;
        const float pattern = sh.tile->sample(rel.dot(f->u_axis) * sh.inv_scale, rel.dot(f->v_axis) * sh.inv_scale);
        const double albedo = std::clamp(sh.grey * (1.0 + sh.amplitude * pattern), 0.01, 1.0);
        sums[static_cast<std::size_t>(lane_col[i])] += albedo * ambient * (0.75 + 0.25 * n.z());
        const float cos_sun = n.x() * sun_x + n.y() * sun_y + n.z() * sun_z;
        if (cos_sun <= 0) continue;
        const double direct = albedo * sun * cos_sun;
        if (!shadows) {
          sums[static_cast<std::size_t>(lane_col[i])] += direct;
          continue;
        }
        const int j = shadow.count++;
        const Eigen::Vector3f q = p + 1e-4f * n;
        shadow.ox[j] = q.x(), shadow.oy[j] = q.y(), shadow.oz[j] = q.z();
        shadow.dx[j] = sun_x, shadow.dy[j] = sun_y, shadow.dz[j] = sun_z;
        shadow.t_near[j] = 1e-4f;
        shadow.t_far[j] = 1e3f;
        shadow_col[j] = lane_col[i];
        shadow_value[j] = static_cast<float>(direct);
      }
      if (shadow.count > 0) {
        scene.occluded8(shadow);
        for (int j = 0; j < shadow.count; ++j)
          if (!shadow.occluded[j]) sums[static_cast<std::size_t>(shadow_col[j])] += shadow_value[j];
      }
      primary.count = 0;
    };
    for (int col = 0; col < cam.width; ++col) {
      rngs.emplace_back(seed, static_cast<std::uint64_t>(frame_index), static_cast<std::uint64_t>(camera_id),
                        static_cast<std::uint64_t>(row) * static_cast<std::uint64_t>(cam.width) + static_cast<std::uint64_t>(col));
      PixelRng& rng = rngs.back();
      for (int sy = 0; sy < k; ++sy)
        for (int sx = 0; sx < k; ++sx) {
          // Stratified jittered sample inside the pixel (pixel centres at integer coordinates).
          const double px = col - 0.5 + (sx + rng.uniform()) / k, py = row - 0.5 + (sy + rng.uniform()) / k;
          const Eigen::Vector3d d_cam((px - cam.cx) / cam.fx, (py - cam.cy) / cam.fy, 1.0);
          Eigen::Vector3d origin = o, dir = R * d_cam;
          if (blur) {
            const double tau = ((sy * k + sx + rng.uniform()) / spp - 0.5) * config_.camera.exposure_time_s;
            const Eigen::Vector3d w = motion.angular_radps * tau;
            if (w.norm() > 0) dir = Eigen::AngleAxisd(w.norm(), w.normalized()) * dir;
            origin += motion.linear_mps * tau;
          }
          const int i = primary.count++;
          primary.ox[i] = static_cast<float>(origin.x()), primary.oy[i] = static_cast<float>(origin.y()),
          primary.oz[i] = static_cast<float>(origin.z());
          primary.dx[i] = static_cast<float>(dir.x()), primary.dy[i] = static_cast<float>(dir.y()), primary.dz[i] = static_cast<float>(dir.z());
          primary.t_near[i] = 0.0f;
          primary.t_far[i] = 1e30f;
          lane_col[i] = col;
          if (primary.count == 8) flush();
        }
    }
    flush();
    for (int col = 0; col < cam.width; ++col) {
      PixelRng& rng = rngs[static_cast<std::size_t>(col)];
      const double electrons = gain * sums[static_cast<std::size_t>(col)] / spp;
      // Photon (shot) noise ~ Poisson(e), approximated as Gaussian; then read noise.
      const double noisy = electrons + std::sqrt(std::max(electrons, 0.0)) * rng.gaussian() + config_.image.read_noise_e * rng.gaussian();
      const double dn = std::round(255.0 * noisy / full_well);
      out[col] = static_cast<std::uint8_t>(std::clamp(dn, 0.0, 255.0));
    }
  });
  return image;
}

cv::Mat StereoRenderer::renderDepth(const RayScene& scene, const Eigen::Isometry3d& T_world_camera, cv::Mat* self_mask) const {
  const PinholeCamera& cam = rig_.left;
  cv::Mat depth(cam.height, cam.width, CV_32FC1);
  if (self_mask) *self_mask = cv::Mat::zeros(cam.height, cam.width, CV_8UC1);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d o = T_world_camera.translation();
  parallelFor(cam.height, config_.threads, [&](int row) {
    auto* d = depth.ptr<float>(row);
    std::uint8_t* m = self_mask ? self_mask->ptr<std::uint8_t>(row) : nullptr;
    RayPacket8 p;
    for (int col0 = 0; col0 < cam.width; col0 += 8) {
      p.count = std::min(8, cam.width - col0);
      for (int i = 0; i < p.count; ++i) {
        // Direction (x/z, y/z, 1): the ray parameter is the depth along the optical axis.
        const Eigen::Vector3d dir = R * Eigen::Vector3d((col0 + i - cam.cx) / cam.fx, (row - cam.cy) / cam.fy, 1.0);
        p.ox[i] = static_cast<float>(o.x()), p.oy[i] = static_cast<float>(o.y()), p.oz[i] = static_cast<float>(o.z());
        p.dx[i] = static_cast<float>(dir.x()), p.dy[i] = static_cast<float>(dir.y()), p.dz[i] = static_cast<float>(dir.z());
        p.t_near[i] = 0.0f;
        p.t_far[i] = 1e30f;
      }
      scene.intersect8(p);
      for (int i = 0; i < p.count; ++i) {
        const int col = col0 + i;
        const Face* f = p.face[i];
        if (!f) {
          d[col] = std::numeric_limits<float>::quiet_NaN();
          continue;
        }
        // Exact depth on the face plane (float ray parameters lose ~1e-7 relative).
        const Eigen::Vector3d dir = R * Eigen::Vector3d((col - cam.cx) / cam.fx, (row - cam.cy) / cam.fy, 1.0);
        const double denom = f->plane.normal.dot(dir);
        double t = p.t_far[i];
        if (std::abs(denom) > 1e-12) {
          const double exact = (f->plane.offset - f->plane.normal.dot(o)) / denom;
          if (std::abs(exact - t) < 1e-3 * std::max(1.0, t)) t = exact;
        }
        d[col] = static_cast<float>(t);
        if (m && f->kind == SurfaceKind::Robot) m[col] = 255;
      }
    }
  });
  return depth;
}

StereoFrame StereoRenderer::render(const RayScene& scene, const Eigen::Isometry3d& T_world_left, int frame_index,
                                   const CameraMotion& motion) const {
  StereoFrame f;
  f.T_world_left = T_world_left;
  Eigen::Isometry3d T_world_right = T_world_left;
  T_world_right.translation() += T_world_left.linear() * rig_.rightCameraOffset();
  f.left = renderImage(scene, T_world_left, frame_index, 0, motion);
  f.right = renderImage(scene, T_world_right, frame_index, 1, motion);
  f.depth_gt = renderDepth(scene, T_world_left, &f.self_mask);
  return f;
}

Eigen::Isometry3d overviewCameraPose(const Course& course, double hfov_deg, double vfov_deg) {
  const Eigen::Vector2d heading(std::cos(course.start_yaw_rad), std::sin(course.start_yaw_rad));
  const Eigen::Vector2d lateral(-heading.y(), heading.x());
  // Extent of the boxes along and across the heading, measured from the start.
  double a_min = 0.0, a_max = 1.0, l_min = -0.5, l_max = 0.5, top = 0.0;
  for (const Box& b : course.boxes) {
    const double r = 0.5 * b.size.head<2>().norm();
    const Eigen::Vector2d d = b.center.head<2>() - course.start_xy;
    a_min = std::min(a_min, d.dot(heading) - r);
    a_max = std::max(a_max, d.dot(heading) + r);
    l_min = std::min(l_min, d.dot(lateral) - r);
    l_max = std::max(l_max, d.dot(lateral) + r);
    top = std::max(top, b.center.z() + 0.5 * b.size.z());
  }
  const double length = a_max - a_min, width = l_max - l_min;
  // Aim a little short of the middle: the near end is closer and takes more of the view.
  const Eigen::Vector2d mid = course.start_xy + heading * (a_min + 0.36 * length) + lateral * 0.5 * (l_min + l_max);
  const Eigen::Vector3d target(mid.x(), mid.y(), 0.5 * top);
  // Look down at 45 deg from far enough that the longer of the two extents fills the view.
  const double elevation = degToRad(45.0);
  const double half_view = std::min(degToRad(hfov_deg) * width / std::max(width, 1e-6), degToRad(vfov_deg)) * 0.5;
  const double needed = std::max(0.5 * width / std::tan(degToRad(hfov_deg) * 0.5),
                                 0.5 * length * std::sin(elevation) / std::tan(half_view)) + 0.5;
  const Eigen::Vector2d back = -heading * std::cos(elevation) * needed - lateral * 0.15 * needed;
  const Eigen::Vector3d position = target + Eigen::Vector3d(back.x(), back.y(), std::sin(elevation) * needed);
  const Eigen::Vector3d forward = (target - position).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = forward.cross(right);
  T.linear().col(2) = forward;
  T.translation() = position;
  return T;
}

cv::Mat renderOverview(const World& world, SimConfig config, int width_px, int height_px) {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192)
    fail(ErrorCategory::Input, "overview size must be within 16..8192 px, got {} x {}", width_px, height_px);
  config.camera.width_px = width_px;
  config.camera.height_px = height_px;
  config.camera.hfov_deg = 70.0;
  config.camera.vfov_deg = radToDeg(2.0 * std::atan(std::tan(degToRad(35.0)) * height_px / width_px));
  config.image.read_noise_e = 0.0;
  config.image.full_well_e = 1e6;  // photon noise below one grey level
  const StereoRenderer renderer(world, config);
  const auto T_world_camera = overviewCameraPose(world.course(), config.camera.hfov_deg, config.camera.vfov_deg);
  return renderer.renderImage(world.staticScene(), T_world_camera, 0, 0);
}

}  // namespace footfall::sim
