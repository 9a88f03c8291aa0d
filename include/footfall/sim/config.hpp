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

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

struct SimConfig {
  std::string course = "uneven-gaps";  ///< preset name or path to a course YAML
  int seed = 1;
  SimCameraConfig camera;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::sim
