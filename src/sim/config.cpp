#include "footfall/sim/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::sim {
namespace {
void requirePositive(double value, const char* key) {
  if (!(value > 0) || !std::isfinite(value)) fail(ErrorCategory::Config, "sim.{} must be positive, got {}", key, value);
}
void requireNonNegative(double value, const char* key) {
  if (!(value >= 0) || !std::isfinite(value)) fail(ErrorCategory::Config, "sim.{} must be >= 0, got {}", key, value);
}
}  // namespace

void SimCameraConfig::visitFields(ConfigVisitor& v) {
  v.field("width_px", width_px, "rendered image width");
  v.field("height_px", height_px, "rendered image height");
  v.field("hfov_deg", hfov_deg, "horizontal field of view");
  v.field("vfov_deg", vfov_deg, "vertical field of view");
  v.field("baseline_m", baseline_m, "stereo baseline");
  v.field("rate_hz", rate_hz, "frame rate");
  v.field("samples_per_pixel", samples_per_pixel, "anti-aliasing samples per pixel (a square number)");
  v.field("shadows", shadows, "cast shadow rays towards the sun");
  v.field("motion_blur", motion_blur, "blur along the camera's motion during the exposure");
  v.field("exposure_time_s", exposure_time_s, "shutter time for motion blur");
}

void SimCameraConfig::validate() const {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192)
    fail(ErrorCategory::Config, "sim.camera size must be within 16..8192 px, got {}x{}", width_px, height_px);
  if (!(hfov_deg > 1 && hfov_deg < 170) || !(vfov_deg > 1 && vfov_deg < 170))
    fail(ErrorCategory::Config, "sim.camera field of view must be within (1, 170) deg, got {} x {}", hfov_deg, vfov_deg);
  if (!(baseline_m > 0)) fail(ErrorCategory::Config, "sim.camera.baseline_m must be positive, got {}", baseline_m);
  if (!(rate_hz > 0)) fail(ErrorCategory::Config, "sim.camera.rate_hz must be positive, got {}", rate_hz);
  const int root = static_cast<int>(std::lround(std::sqrt(std::max(samples_per_pixel, 0))));
  if (samples_per_pixel < 1 || samples_per_pixel > 64 || root * root != samples_per_pixel)
    fail(ErrorCategory::Config, "sim.camera.samples_per_pixel must be a square number 1..64, got {}", samples_per_pixel);
  requireNonNegative(exposure_time_s, "camera.exposure_time_s");
}

void SimImageConfig::visitFields(ConfigVisitor& v) {
  v.field("sun_azimuth_deg", sun_azimuth_deg, "sun direction, from +x towards +y");
  v.field("sun_elevation_deg", sun_elevation_deg, "sun elevation above the horizon");
  v.field("sun_irradiance", sun_irradiance, "direct sun light");
  v.field("ambient_irradiance", ambient_irradiance, "sky / ambient light");
  v.field("exposure", exposure, "sensor exposure (1 = radiance 1 near full well; large = overexposed)");
  v.field("full_well_e", full_well_e, "electrons at saturation (photon noise)");
  v.field("read_noise_e", read_noise_e, "read noise in electrons");
  v.field("texture_contrast_scale", texture_contrast_scale, "scales all material contrasts (0 = textureless)");
}

void SimImageConfig::validate() const {
  if (!(sun_elevation_deg > 0 && sun_elevation_deg <= 90))
    fail(ErrorCategory::Config, "sim.image.sun_elevation_deg must be within (0, 90], got {}", sun_elevation_deg);
  if (!std::isfinite(sun_azimuth_deg)) fail(ErrorCategory::Config, "sim.image.sun_azimuth_deg must be finite");
  requireNonNegative(sun_irradiance, "image.sun_irradiance");
  requireNonNegative(ambient_irradiance, "image.ambient_irradiance");
  requirePositive(exposure, "image.exposure");
  requirePositive(full_well_e, "image.full_well_e");
  requireNonNegative(read_noise_e, "image.read_noise_e");
  requireNonNegative(texture_contrast_scale, "image.texture_contrast_scale");
}

void SimRobotModelConfig::visitFields(ConfigVisitor& v) {
  v.field("pelvis_height_m", pelvis_height_m, "pelvis above the mean sole height");
  v.field("camera_height_m", camera_height_m, "head camera above the mean sole height");
  v.field("camera_forward_m", camera_forward_m, "head camera ahead of the pelvis");
  v.field("camera_pitch_deg", camera_pitch_deg, "head camera pitch below the horizon");
  v.field("hip_width_m", hip_width_m, "distance between the hip joints");
  v.field("thigh_length_m", thigh_length_m, "hip to knee");
  v.field("shin_length_m", shin_length_m, "knee to ankle");
  v.field("leg_thickness_m", leg_thickness_m, "rendered leg segment thickness");
  v.field("sole_height_m", sole_height_m, "rendered foot height");
  v.field("sway_m", sway_m, "lateral pelvis sway towards the stance foot");
  v.field("bounce_m", bounce_m, "vertical pelvis bounce per step");
  v.field("shake_deg", shake_deg, "peak head rotation at foot impact");
  v.field("shake_m", shake_m, "peak head displacement at foot impact");
  v.field("shake_duration_s", shake_duration_s, "decay time of the impact shake");
  v.field("shake_frequency_hz", shake_frequency_hz, "oscillation frequency of the impact shake");
  v.field("render_legs", render_legs, "render the legs into the camera images");
}

void SimRobotModelConfig::validate() const {
  requirePositive(pelvis_height_m, "robot_model.pelvis_height_m");
  requirePositive(camera_height_m, "robot_model.camera_height_m");
  if (!(camera_height_m > pelvis_height_m))
    fail(ErrorCategory::Config, "sim.robot_model.camera_height_m ({}) must be above pelvis_height_m ({})", camera_height_m,
         pelvis_height_m);
  if (!(camera_pitch_deg >= -30 && camera_pitch_deg <= 89))
    fail(ErrorCategory::Config, "sim.robot_model.camera_pitch_deg must be within [-30, 89], got {}", camera_pitch_deg);
  if (!std::isfinite(camera_forward_m)) fail(ErrorCategory::Config, "sim.robot_model.camera_forward_m must be finite");
  requirePositive(hip_width_m, "robot_model.hip_width_m");
  requirePositive(thigh_length_m, "robot_model.thigh_length_m");
  requirePositive(shin_length_m, "robot_model.shin_length_m");
  requirePositive(leg_thickness_m, "robot_model.leg_thickness_m");
  requirePositive(sole_height_m, "robot_model.sole_height_m");
  requireNonNegative(sway_m, "robot_model.sway_m");
  requireNonNegative(bounce_m, "robot_model.bounce_m");
  requireNonNegative(shake_deg, "robot_model.shake_deg");
  requireNonNegative(shake_m, "robot_model.shake_m");
  requirePositive(shake_duration_s, "robot_model.shake_duration_s");
  requirePositive(shake_frequency_hz, "robot_model.shake_frequency_hz");
}

void SimEstimatorConfig::visitFields(ConfigVisitor& v) {
  v.field("translation_drift_per_step_m", translation_drift_per_step_m, "expected horizontal drift per step");
  v.field("vertical_drift_per_step_m", vertical_drift_per_step_m, "vertical drift (std) per step");
  v.field("yaw_drift_per_step_deg", yaw_drift_per_step_deg, "yaw drift bias per step");
  v.field("yaw_noise_per_step_deg", yaw_noise_per_step_deg, "yaw random walk (std) per step");
}

void SimEstimatorConfig::validate() const {
  requireNonNegative(translation_drift_per_step_m, "estimator.translation_drift_per_step_m");
  requireNonNegative(vertical_drift_per_step_m, "estimator.vertical_drift_per_step_m");
  if (!std::isfinite(yaw_drift_per_step_deg)) fail(ErrorCategory::Config, "sim.estimator.yaw_drift_per_step_deg must be finite");
  requireNonNegative(yaw_noise_per_step_deg, "estimator.yaw_noise_per_step_deg");
}

void SimSafetyConfig::visitFields(ConfigVisitor& v) {
  v.field("min_support_fraction", min_support_fraction, "unsafe below this supported fraction of the contact patch");
  v.field("max_height_error_m", max_height_error_m, "unsafe above this commanded-vs-true height error");
  v.field("max_normal_error_deg", max_normal_error_deg, "unsafe above this commanded-vs-true normal error");
  v.field("sample_spacing_m", sample_spacing_m, "foot area sampling for the support fraction");
}

void SimSafetyConfig::validate() const {
  if (!(min_support_fraction >= 0 && min_support_fraction <= 1))
    fail(ErrorCategory::Config, "sim.safety.min_support_fraction must be within [0, 1], got {}", min_support_fraction);
  requirePositive(max_height_error_m, "safety.max_height_error_m");
  requirePositive(max_normal_error_deg, "safety.max_normal_error_deg");
  if (!(sample_spacing_m >= 0.001 && sample_spacing_m <= 0.1))
    fail(ErrorCategory::Config, "sim.safety.sample_spacing_m must be within [0.001, 0.1], got {}", sample_spacing_m);
}

void SimLidarConfig::visitFields(ConfigVisitor& v) {
  v.field("lines_per_s", lines_per_s, "scan lines per second");
  v.field("beams_per_line", beams_per_line, "beams per scan line");
  v.field("scan_fov_deg", scan_fov_deg, "angular span of one scan line");
  v.field("spin_rate_deg_s", spin_rate_deg_s, "spindle rotation rate (a sweep is 180 deg)");
  v.field("range_noise_m", range_noise_m, "range noise (std)");
  v.field("max_range_m", max_range_m, "maximum range");
  v.field("heightmap_resolution_m", heightmap_resolution_m, "LIDAR heightmap cell size");
  v.field("hole_fill_iterations", hole_fill_iterations, "smoothing passes that fill empty cells");
  v.field("map_fit_half_width_cells", map_fit_half_width_cells,
          "closed-loop LIDAR map: each cell's height is a plane fit to the returns of (2k+1)^2 cells around it");
}

void SimLidarConfig::validate() const {
  requirePositive(lines_per_s, "lidar.lines_per_s");
  if (beams_per_line < 2 || beams_per_line > 100000)
    fail(ErrorCategory::Config, "sim.lidar.beams_per_line must be within 2..100000, got {}", beams_per_line);
  if (!(scan_fov_deg > 0 && scan_fov_deg <= 360))
    fail(ErrorCategory::Config, "sim.lidar.scan_fov_deg must be within (0, 360], got {}", scan_fov_deg);
  requirePositive(spin_rate_deg_s, "lidar.spin_rate_deg_s");
  requireNonNegative(range_noise_m, "lidar.range_noise_m");
  requirePositive(max_range_m, "lidar.max_range_m");
  requirePositive(heightmap_resolution_m, "lidar.heightmap_resolution_m");
  if (hole_fill_iterations < 0 || hole_fill_iterations > 100)
    fail(ErrorCategory::Config, "sim.lidar.hole_fill_iterations must be within 0..100, got {}", hole_fill_iterations);
  if (map_fit_half_width_cells < 0 || map_fit_half_width_cells > 10)
    fail(ErrorCategory::Config, "sim.lidar.map_fit_half_width_cells must be within 0..10, got {}", map_fit_half_width_cells);
}

void SimConfig::visitFields(ConfigVisitor& v) {
  v.field("course", course, "course preset name or course YAML path");
  v.field("seed", seed, "random seed for textures, noise and drift");
  v.field("difficulty", difficulty, "random course difficulty, 0 (easy) .. 1 (hard)");
  v.section("camera", camera, "simulated stereo head");
  v.section("image", image, "lighting and sensor response");
  v.section("robot_model", robot_model, "kinematic humanoid body and head camera mount");
  v.section("estimator", estimator, "state estimator drift");
  v.section("safety", safety, "touchdown safety check");
  v.section("lidar", lidar, "spinning LIDAR");
  v.field("threads", threads, "render threads (0 = all cores)");
}

void SimConfig::validate() const {
  if (course.empty()) fail(ErrorCategory::Config, "sim.course must not be empty");
  if (!(difficulty >= 0 && difficulty <= 1))
    fail(ErrorCategory::Config, "sim.difficulty must be within [0, 1], got {}", difficulty);
  if (threads < 0 || threads > 256) fail(ErrorCategory::Config, "sim.threads must be within 0..256, got {}", threads);
  camera.validate();
  image.validate();
  robot_model.validate();
  estimator.validate();
  safety.validate();
  lidar.validate();
}

}  // namespace footfall::sim
