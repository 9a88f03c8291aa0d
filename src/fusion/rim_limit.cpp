#include "footfall/fusion/rim_limit.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace footfall::fusion {

void rimBehindLimits(const FusionFrame& frame, const RimLimitParams& params, std::vector<float>& limit,
                     std::vector<float>& dist) {
  const float dmin = params.min_depth_m, dmax = params.max_depth_m;
  const float trunc = params.truncation_m, sigma_scale = params.sigma_scale, default_sigma = params.default_sigma_m;
  const float factor = params.factor, min_limit = params.min_limit_m;
  const int max_gap = params.max_gap_px;
  const int W = frame.camera.width, H = frame.camera.height;
  constexpr float kCap = 64.0f;  // pixels: far past any band at any depth in range
  limit.assign(std::size_t(W) * H, INFINITY);
  dist.assign(std::size_t(W) * H, kCap);
  auto depthAt = [&](int u, int v) { return frame.depth_m.row(v)[u]; };
  auto valid = [&](float d) { return d >= dmin && d <= dmax; };
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float z = depthAt(u, v);
      if (!valid(z)) continue;
      float sigma = frame.sigma_m.empty() ? default_sigma : frame.sigma_m(u, v);
      if (!(sigma > 0) || !std::isfinite(sigma)) sigma = default_sigma;
      const float band = std::max(trunc, sigma_scale * sigma);
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        // The far side is the first valid pixel past at most max_gap invalid ones (stereo
        // depth has its edges masked); both sides must persist (see the header).
        const int ub = u - du[k], vb = v - dv[k];
        if (ub < 0 || vb < 0 || ub >= W || vb >= H) continue;
        const float zb = depthAt(ub, vb);
        if (!valid(zb) || !(std::abs(zb - z) <= band)) continue;
        int step = 1;
        for (; step <= max_gap + 1; ++step) {
          const int uu = u + step * du[k], vv = v + step * dv[k];
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) {
            step = max_gap + 2;
            break;
          }
          if (valid(depthAt(uu, vv))) break;
        }
        if (step > max_gap + 1) continue;
        const int u1 = u + step * du[k], v1 = v + step * dv[k], u2 = u1 + du[k], v2 = v1 + dv[k];
        if (u2 < 0 || v2 < 0 || u2 >= W || v2 >= H) continue;
        const float z1 = depthAt(u1, v1), z2 = depthAt(u2, v2);
        if (!(z1 - z > band) || !valid(z2) || !(std::abs(z2 - z1) <= band)) continue;
        dist[std::size_t(v) * W + u] = 0.0f;
        break;
      }
    }
  // Two-pass chamfer distance (1, sqrt 2).
  constexpr float kDiag = 1.41421356f;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      float& d = dist[std::size_t(v) * W + u];
      if (u > 0) d = std::min(d, dist[std::size_t(v) * W + u - 1] + 1.0f);
      if (v > 0) {
        d = std::min(d, dist[std::size_t(v - 1) * W + u] + 1.0f);
        if (u > 0) d = std::min(d, dist[std::size_t(v - 1) * W + u - 1] + kDiag);
        if (u + 1 < W) d = std::min(d, dist[std::size_t(v - 1) * W + u + 1] + kDiag);
      }
    }
  for (int v = H - 1; v >= 0; --v)
    for (int u = W - 1; u >= 0; --u) {
      float& d = dist[std::size_t(v) * W + u];
      if (u + 1 < W) d = std::min(d, dist[std::size_t(v) * W + u + 1] + 1.0f);
      if (v + 1 < H) {
        d = std::min(d, dist[std::size_t(v + 1) * W + u] + 1.0f);
        if (u + 1 < W) d = std::min(d, dist[std::size_t(v + 1) * W + u + 1] + kDiag);
        if (u > 0) d = std::min(d, dist[std::size_t(v + 1) * W + u - 1] + kDiag);
      }
    }
  const float inv_f = 1.0f / static_cast<float>(std::min(frame.camera.fx, frame.camera.fy));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float d = dist[std::size_t(v) * W + u];
      const float z = depthAt(u, v);
      if (d < kCap && valid(z)) limit[std::size_t(v) * W + u] = std::max(min_limit, factor * (d + 0.5f) * z * inv_f);
    }
}

}  // namespace footfall::fusion
