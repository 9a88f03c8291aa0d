#include "footfall/fusion/frame.hpp"

#include <cstdint>
#include <cmath>
#include <limits>
#include <vector>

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

int maskDepthEdges(float* depth_m, float* sigma_m, int width, int height, std::ptrdiff_t stride, int radius_px, double jump_px,
                   double focal_baseline_px_m) {
  if (radius_px <= 0 || width <= 0 || height <= 0) return 0;
  if (!(focal_baseline_px_m > 0)) fail(ErrorCategory::Input, "maskDepthEdges: focal length x baseline must be positive");
  if (stride < width) fail(ErrorCategory::Input, "maskDepthEdges: stride {} below width {}", stride, width);
  auto at = [&](int u, int v) { return depth_m[v * stride + u]; };
  std::vector<std::uint8_t> edge(std::size_t(width) * height, 0);
  const float jump_inv_z = static_cast<float>(jump_px / focal_baseline_px_m);  // |1/z1 - 1/z2| threshold
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const float z = at(u, v);
      if (!(z > 0) || !std::isfinite(z)) continue;
      bool e = false;
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4 && !e; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) continue;
        const float zn = at(uu, vv);
        e = !(zn > 0) || !std::isfinite(zn) || std::abs(1.0f / zn - 1.0f / z) > jump_inv_z;
      }
      edge[std::size_t(v) * width + u] = e;
    }
  // Disk dilation of the edge pixels; the dropped set is marked first so that dropping does not
  // create new edges.
  std::vector<std::uint8_t> drop(edge.size(), 0);
  const int r2 = radius_px * radius_px;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      if (!edge[std::size_t(v) * width + u]) continue;
      for (int dv = -radius_px; dv <= radius_px; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= height) continue;
        for (int du = -radius_px; du <= radius_px; ++du) {
          const int uu = u + du;
          if (uu >= 0 && uu < width && du * du + dv * dv <= r2) drop[std::size_t(vv) * width + uu] = 1;
        }
      }
    }
  int dropped = 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      if (!drop[std::size_t(v) * width + u]) continue;
      float& z = depth_m[v * stride + u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      z = nan;
      if (sigma_m) sigma_m[v * stride + u] = nan;
      ++dropped;
    }
  return dropped;
}

}  // namespace footfall::fusion
