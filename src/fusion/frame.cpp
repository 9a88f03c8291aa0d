#include "footfall/fusion/frame.hpp"

#include <algorithm>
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
                   double focal_baseline_px_m, int background_radius_px, int span_px, double span_jump_px) {
  if (background_radius_px < 0) background_radius_px = radius_px;
  if ((radius_px <= 0 && background_radius_px <= 0) || width <= 0 || height <= 0) return 0;
  if (!(focal_baseline_px_m > 0)) fail(ErrorCategory::Input, "maskDepthEdges: focal length x baseline must be positive");
  if (stride < width) fail(ErrorCategory::Input, "maskDepthEdges: stride {} below width {}", stride, width);
  auto at = [&](int u, int v) { return depth_m[v * stride + u]; };
  // Per pixel: kNear (nearer side of a jump: its disk drops only pixels on its own side or
  // nearer, so the far side is not lost with it), kHole (next to an invalid pixel: the whole
  // disk), kFar (far side: a disk of background_radius_px).
  enum : std::uint8_t { kNone = 0, kFar = 1, kNear = 2, kHole = 4 };
  std::vector<std::uint8_t> edge(std::size_t(width) * height, kNone);
  const float jump_inv_z = static_cast<float>(jump_px / focal_baseline_px_m);  // |1/z1 - 1/z2| threshold
  if (span_px > 1 && !(span_jump_px > 0)) fail(ErrorCategory::Input, "maskDepthEdges: span jump must be positive, got {}", span_jump_px);
  const float span_inv_z = static_cast<float>(span_jump_px / focal_baseline_px_m);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const float z = at(u, v);
      if (!(z > 0) || !std::isfinite(z)) continue;
      std::uint8_t mark = kNone;
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) continue;
        const float zn = at(uu, vv);
        if (!(zn > 0) || !std::isfinite(zn)) {
          mark |= kHole;
        } else {
          const float jump = 1.0f / z - 1.0f / zn;  // > 0: this pixel is the nearer one
          if (jump > jump_inv_z) mark |= kNear;
          else if (jump < -jump_inv_z) mark |= kFar;
        }
      }
      edge[std::size_t(v) * width + u] = mark;
    }
  // Disk dilation of the edge pixels; the dropped set is marked first so that dropping does not
  // create new edges.
  std::vector<std::uint8_t> drop(edge.size(), 0);
  auto dilate = [&](int u, int v, int r, float min_inv_z) {
    if (r <= 0) return;
    const int r2 = r * r;
    for (int dv = -r; dv <= r; ++dv) {
      const int vv = v + dv;
      if (vv < 0 || vv >= height) continue;
      for (int du = -r; du <= r; ++du) {
        const int uu = u + du;
        if (uu < 0 || uu >= width || du * du + dv * dv > r2) continue;
        const float zz = at(uu, vv);
        if (min_inv_z > 0 && !(1.0f / zz >= min_inv_z)) continue;  // across the step (or invalid)
        drop[std::size_t(vv) * width + uu] = 1;
      }
    }
  };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::uint8_t mark = edge[std::size_t(v) * width + u];
      if (mark == kNone) continue;
      if (mark & kHole) dilate(u, v, radius_px, 0.0f);
      else if (mark & kNear) dilate(u, v, radius_px, 1.0f / at(u, v) - jump_inv_z);
      if (mark & kFar) dilate(u, v, background_radius_px, 0.0f);
    }
  // Smeared edges: two valid pixels span_px apart in a row or column whose disparities differ by
  // more than span_jump_px drop every pixel between them (their own steps may all be below
  // jump_px). No disk: the span already covers the ramp, and a disk would eat into the tops.
  if (span_px > 1) {
    auto smeared = [&](int u0, int v0, int u1, int v1) {
      const float z0 = at(u0, v0), z1 = at(u1, v1);
      return z0 > 0 && std::isfinite(z0) && z1 > 0 && std::isfinite(z1) && std::abs(1.0f / z0 - 1.0f / z1) > span_inv_z;
    };
    for (int v = 0; v < height; ++v)
      for (int u = 0; u + span_px < width; ++u)
        if (smeared(u, v, u + span_px, v))
          for (int k = 0; k <= span_px; ++k) drop[std::size_t(v) * width + u + k] = 1;
    for (int v = 0; v + span_px < height; ++v)
      for (int u = 0; u < width; ++u)
        if (smeared(u, v, u, v + span_px))
          for (int k = 0; k <= span_px; ++k) drop[std::size_t(v + k) * width + u] = 1;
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
