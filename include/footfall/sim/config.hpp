#pragma once

#include <string>

#include "footfall/core/config.hpp"

namespace footfall::sim {

/// Simulated stereo head. Defaults: the Multisense SL's field of view and baseline at half
/// its resolution, so CPUs keep up (DESIGN.md §4).
struct SimCameraConfig {
  int width_px = 512;
  int height_px = 512;
  double hfov_deg = 80.0;
  double vfov_deg = 80.0;
  double baseline_m = 0.07;
  double rate_hz = 10.0;
  int samples_per_pixel = 4;      ///< anti-aliasing: stratified samples per pixel (1, 4, 9, 16, ...)
  bool shadows = true;            ///< shadow rays towards the sun
  bool motion_blur = false;       ///< average samples over the exposure time along the camera's motion
  double exposure_time_s = 0.005; ///< shutter time (only used by motion blur)

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Light and sensor response. Irradiance (sun + ambient) times albedo gives the scene radiance
/// in [0, ~1]; exposure scales it onto the sensor's full well, then photon (Poisson) noise, read
/// noise and 8-bit quantisation with clipping. A large exposure with a strong sun is the badly
/// exposed, high-dynamic-range case (saturated tops, black shadows).
struct SimImageConfig {
  double sun_azimuth_deg = 35.0;    ///< from +x towards +y
  double sun_elevation_deg = 55.0;
  double sun_irradiance = 0.85;
  double ambient_irradiance = 0.30;
  double exposure = 1.0;            ///< 1 = scene radiance 1 maps to about 90% of the full well
  double full_well_e = 6000.0;      ///< electrons at saturation (photon noise sigma = sqrt(e))
  double read_noise_e = 12.0;       ///< electrons, Gaussian
  double texture_contrast_scale = 1.0;  ///< multiplies every material's contrast (0 = textureless)

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Kinematic humanoid: where the pelvis and head camera sit relative to the feet, leg segment
/// sizes for rendering, body sway/bounce and the shake at foot impact.
struct SimRobotModelConfig {
  double pelvis_height_m = 0.86;       ///< pelvis above the mean sole height
  double camera_height_m = 1.65;       ///< head camera above the mean sole height (Atlas ~1.65 m)
  double camera_forward_m = 0.12;      ///< head camera ahead of the pelvis
  /// Downward pitch: at 60 deg the 80 deg field of view reaches from just behind the toes (so the
  /// ground of the first step is in view while standing) to about 4.5 m ahead.
  double camera_pitch_deg = 60.0;
  double hip_width_m = 0.22;           ///< lateral distance between the hip joints
  double thigh_length_m = 0.42;
  double shin_length_m = 0.42;
  double leg_thickness_m = 0.11;
  double sole_height_m = 0.07;         ///< foot box height
  double sway_m = 0.04;                ///< lateral pelvis excursion towards the stance foot
  double bounce_m = 0.01;              ///< vertical pelvis oscillation per step
  double shake_deg = 0.6;              ///< peak head rotation at impact
  double shake_m = 0.004;              ///< peak head displacement at impact
  double shake_duration_s = 0.25;
  double shake_frequency_hz = 9.0;
  bool render_legs = true;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// State-estimator drift (paper Sect. II: about 1 cm per step and 1 deg of yaw over 25 steps).
struct SimEstimatorConfig {
  double translation_drift_per_step_m = 0.01;  ///< expected horizontal drift added per touchdown
  double vertical_drift_per_step_m = 0.002;
  double yaw_drift_per_step_deg = 0.04;        ///< bias (1 deg / 25 steps)
  double yaw_noise_per_step_deg = 0.01;        ///< random walk on top of the bias

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Touchdown safety check against ground truth (DESIGN.md §7).
struct SimSafetyConfig {
  double min_support_fraction = 0.9;  ///< of the contact patch
  double max_height_error_m = 0.02;
  double max_normal_error_deg = 2.0;
  double sample_spacing_m = 0.01;     ///< foot-area sampling for the support fraction

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Spinning planar laser of the Multisense SL (Hokuyo UTM-30LX on a spindle).
struct SimLidarConfig {
  double lines_per_s = 40.0;
  int beams_per_line = 1081;
  double scan_fov_deg = 270.0;
  double spin_rate_deg_s = 30.0;       ///< spindle rate; a sweep is half a revolution
  double range_noise_m = 0.01;         ///< std; UTM-30LX repeatability (its +-3 cm is an accuracy bound)
  double max_range_m = 30.0;
  double heightmap_resolution_m = 0.015;
  int hole_fill_iterations = 3;        ///< local smoothing passes that fill empty cells
  int map_fit_half_width_cells = 1;    ///< walking map: plane fit over (2k+1)^2 cells per cell

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

struct SimConfig {
  std::string course = "uneven-gaps";  ///< preset name or path to a course YAML
  int seed = 1;
  double difficulty = 0.5;             ///< random course: 0 = easy .. 1 = hard
  SimCameraConfig camera;
  SimImageConfig image;
  SimRobotModelConfig robot_model;
  SimEstimatorConfig estimator;
  SimSafetyConfig safety;
  SimLidarConfig lidar;
  int threads = 0;                     ///< render threads (0 = all cores)

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::sim
