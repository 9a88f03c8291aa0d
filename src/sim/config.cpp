#include "footfall/sim/config.hpp"

#include "footfall/core/error.hpp"

namespace footfall::sim {

void SimCameraConfig::visitFields(ConfigVisitor& v) {
  v.field("width_px", width_px, "rendered image width");
  v.field("height_px", height_px, "rendered image height");
  v.field("hfov_deg", hfov_deg, "horizontal field of view");
  v.field("vfov_deg", vfov_deg, "vertical field of view");
  v.field("baseline_m", baseline_m, "stereo baseline");
  v.field("rate_hz", rate_hz, "frame rate");
}

void SimCameraConfig::validate() const {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192)
    fail(ErrorCategory::Config, "sim.camera size must be within 16..8192 px, got {}x{}", width_px, height_px);
  if (!(hfov_deg > 1 && hfov_deg < 170) || !(vfov_deg > 1 && vfov_deg < 170))
    fail(ErrorCategory::Config, "sim.camera field of view must be within (1, 170) deg, got {} x {}", hfov_deg, vfov_deg);
  if (!(baseline_m > 0)) fail(ErrorCategory::Config, "sim.camera.baseline_m must be positive, got {}", baseline_m);
  if (!(rate_hz > 0)) fail(ErrorCategory::Config, "sim.camera.rate_hz must be positive, got {}", rate_hz);
}

void SimConfig::visitFields(ConfigVisitor& v) {
  v.field("course", course, "course preset name or course YAML path");
  v.field("seed", seed, "random seed for textures, noise and drift");
  v.section("camera", camera, "simulated stereo head");
}

void SimConfig::validate() const {
  if (course.empty()) fail(ErrorCategory::Config, "sim.course must not be empty");
  camera.validate();
}

}  // namespace footfall::sim
