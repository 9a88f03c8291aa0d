#include "footfall/fusion/frame.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::fusion {

namespace {
template <class T>
void checkView(const ImageView<T>& view, const PinholeCamera& camera, const char* name, bool required) {
  if (view.empty()) {
    if (required) fail(ErrorCategory::Input, "fusion frame: the {} image is missing", name);
    return;
  }
  if (view.width != camera.width || view.height != camera.height)
    fail(ErrorCategory::Input, "fusion frame: {} image is {}x{} but the camera is {}x{}", name, view.width, view.height,
         camera.width, camera.height);
  if (view.stride != 0 && view.stride < view.width)
    fail(ErrorCategory::Input, "fusion frame: {} image stride {} is below its width {}", name, view.stride, view.width);
}
}  // namespace

void FusionFrame::validate() const {
  camera.validate();
  checkView(depth_m, camera, "depth", true);
  checkView(sigma_m, camera, "sigma", false);
  checkView(intensity, camera, "intensity", false);
  if (!(default_sigma_m > 0) || !std::isfinite(default_sigma_m))
    fail(ErrorCategory::Input, "fusion frame: default_sigma_m must be positive, got {}", default_sigma_m);
  if (T_world_camera_prior && !T_world_camera_prior->matrix().allFinite())
    fail(ErrorCategory::Input, "fusion frame at t={}: the prior pose is not finite", timestamp_s);
}

int FusionFrame::validDepthCount(double min_depth_m, double max_depth_m) const {
  int n = 0;
  for (int v = 0; v < depth_m.height; ++v) {
    const float* row = depth_m.row(v);
    for (int u = 0; u < depth_m.width; ++u) n += row[u] >= min_depth_m && row[u] <= max_depth_m;
  }
  return n;
}

}  // namespace footfall::fusion
