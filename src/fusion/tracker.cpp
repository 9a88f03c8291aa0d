#include "footfall/fusion/tracker.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"

namespace footfall::fusion {

std::string trackingGateName(const std::string& failure) {
  std::size_t end = failure.find_first_of("0123456789(");
  if (end == std::string::npos) end = failure.size();
  while (end > 0 && failure[end - 1] == ' ') --end;
  return failure.substr(0, end);
}

const char* toString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::Initial: return "initial";
    case TrackingStatus::Tracked: return "tracked";
    case TrackingStatus::Fallback: return "fallback";
    case TrackingStatus::Kinematic: return "kinematic";
  }
  return "unknown";
}

namespace {

constexpr float kMaxBlockSpread = 0.05f;  // depths of one pyramid block must agree (no blending across edges)
const Eigen::Vector3f kNan3 = Eigen::Vector3f::Constant(NAN);

bool finite(float x) { return x == x; }

PinholeCamera halved(const PinholeCamera& c, int factor) {
  PinholeCamera h;
  h.width = c.width / factor;
  h.height = c.height / factor;
  h.fx = c.fx / factor;
  h.fy = c.fy / factor;
  h.cx = (c.cx + 0.5) / factor - 0.5;
  h.cy = (c.cy + 0.5) / factor - 0.5;
  return h;
}

/// Block average of valid depths (a block with an invalid or inconsistent pixel is invalid).
void downsampleDepth(const float* src, int sw, std::ptrdiff_t sstride, int f, int dw, int dh, std::vector<float>& dst) {
  dst.resize(std::size_t(dw) * dh);
  for (int v = 0; v < dh; ++v)
    for (int u = 0; u < dw; ++u) {
      float sum = 0, lo = INFINITY, hi = -INFINITY;
      bool ok = true;
      for (int j = 0; j < f && ok; ++j)
        for (int i = 0; i < f; ++i) {
          const float d = src[(v * f + j) * sstride + u * f + i];
          if (!(d > 0) || !std::isfinite(d)) {
            ok = false;
            break;
          }
          sum += d;
          lo = std::min(lo, d);
          hi = std::max(hi, d);
        }
      dst[std::size_t(v) * dw + u] = ok && hi - lo <= kMaxBlockSpread ? sum / (f * f) : NAN;
    }
  (void)sw;
}

void downsampleImage(const float* src, std::ptrdiff_t sstride, int f, int dw, int dh, std::vector<float>& dst) {
  dst.resize(std::size_t(dw) * dh);
  for (int v = 0; v < dh; ++v)
    for (int u = 0; u < dw; ++u) {
      float sum = 0;
      for (int j = 0; j < f; ++j)
        for (int i = 0; i < f; ++i) sum += src[(v * f + j) * sstride + u * f + i];
      dst[std::size_t(v) * dw + u] = sum / (f * f);
    }
}

void gradients(const std::vector<float>& img, int w, int h, std::vector<float>& gu, std::vector<float>& gv) {
  gu.assign(img.size(), 0.0f);
  gv.assign(img.size(), 0.0f);
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      gu[i] = 0.5f * (img[i + 1] - img[i - 1]);
      gv[i] = 0.5f * (img[i + w] - img[i - w]);
    }
}

/// Bilinear sample of an image and its gradients at (u, v); false outside.
bool sampleBilinear(const TrackingLevel& L, float u, float v, float& I, float& gu, float& gv) {
  const int w = L.camera.width, h = L.camera.height;
  if (!(u >= 1 && v >= 1 && u < w - 2 && v < h - 2)) return false;
  const int iu = static_cast<int>(u), iv = static_cast<int>(v);
  const float a = u - iu, b = v - iv;
  const std::size_t i = std::size_t(iv) * w + iu;
  auto bil = [&](const std::vector<float>& m) {
    return (1 - b) * ((1 - a) * m[i] + a * m[i + 1]) + b * ((1 - a) * m[i + w] + a * m[i + w + 1]);
  };
  I = bil(L.intensity);
  gu = bil(L.grad_u);
  gv = bil(L.grad_v);
  return true;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// One chunk's H += w J J^T (upper triangle; the lower one is filled once after accumulation) and
/// b += w r J, in fixed-size local arrays that the compiler keeps in registers and fully unrolls
/// (adding into the accumulator's Eigen matrix stores and reloads it for every pixel). The same
/// additions in the same order, so the sums are those of a direct accumulation.
struct NormalSums {
  double h[21] = {};
  double b[6] = {};
  void add(const Eigen::Matrix<double, 6, 1>& J, double w, double r) {
    int k = 0;
    for (int i = 0; i < 6; ++i) {
      const double wi = w * J[i];
      for (int j = i; j < 6; ++j) h[k++] += wi * J[j];
    }
    const double wr = w * r;
    for (int i = 0; i < 6; ++i) b[i] += J[i] * wr;
  }
  void addTo(Eigen::Matrix<double, 6, 6>& H, Eigen::Matrix<double, 6, 1>& bv) const {
    int k = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) H(i, j) += h[k++];
    for (int i = 0; i < 6; ++i) bv[i] += b[i];
  }
};

/// lround() for pixel coordinates without the library call (ties may differ, never matters here).
inline int roundToInt(float x) {
  const float y = x + 0.5f;
  const int i = static_cast<int>(y);
  return i - (y < static_cast<float>(i));
}

/// Rotation vector of R (log map).
Eigen::Vector3d logRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

void CameraTracker::Accumulator::clear() {
  H.setZero();
  b.setZero();
  r2 = photo_r2 = 0;
  inliers = valid = overlap = photo_n = 0;
}

CameraTracker::CameraTracker(const FusionTrackingConfig& config, int threads) : config_(config) {
  config_.validate();
  factor_ = std::max(1, static_cast<int>(std::lround(1.0 / config_.image_scale)));
  levels_.resize(config_.pyramid_levels);
  pool_ = std::make_unique<WorkerPool>(threads);
  acc_.resize(pool_->threads());
}

PinholeCamera CameraTracker::modelCamera(const PinholeCamera& input) const { return halved(input, factor_); }

void CameraTracker::prepare(const FusionFrame& frame) {
  frame.validate();
  PinholeCamera cam = modelCamera(frame.camera);
  if (cam.width < 8 || cam.height < 8) fail(ErrorCategory::Input, "tracking: image {}x{} is too small for the pyramid", frame.camera.width, frame.camera.height);
  const bool has_intensity = !frame.intensity.empty();
  for (int l = 0; l < config_.pyramid_levels; ++l) {
    TrackingLevel& L = levels_[l];
    if (l == 0) {
      L.camera = cam;
      downsampleDepth(frame.depth_m.data, frame.camera.width, frame.depth_m.rowStride(), factor_, cam.width, cam.height, L.depth_m);
      if (has_intensity) downsampleImage(frame.intensity.data, frame.intensity.rowStride(), factor_, cam.width, cam.height, L.intensity);
      if (config_.icp_depth_sigma_weighting) {
        if (!frame.sigma_m.empty()) downsampleImage(frame.sigma_m.data, frame.sigma_m.rowStride(), factor_, cam.width, cam.height, L.sigma_m);
        else L.sigma_m.assign(std::size_t(cam.width) * cam.height, static_cast<float>(frame.default_sigma_m));
      }
    } else {
      const TrackingLevel& P = levels_[l - 1];
      L.camera = halved(P.camera, 2);
      downsampleDepth(P.depth_m.data(), P.camera.width, P.camera.width, 2, L.camera.width, L.camera.height, L.depth_m);
      if (has_intensity) downsampleImage(P.intensity.data(), P.camera.width, 2, L.camera.width, L.camera.height, L.intensity);
      if (config_.icp_depth_sigma_weighting) downsampleImage(P.sigma_m.data(), P.camera.width, 2, L.camera.width, L.camera.height, L.sigma_m);
    }
    if (config_.icp_depth_sigma_weighting) {
      // As in integration, a pixel without a usable sigma takes the frame's default.
      for (float& s : L.sigma_m)
        if (!(s > 0) || !std::isfinite(s)) s = static_cast<float>(frame.default_sigma_m);
    } else {
      L.sigma_m.clear();
    }
    if (!has_intensity) L.intensity.clear();
    const int w = L.camera.width, h = L.camera.height;
    L.vertex.resize(std::size_t(w) * h);
    L.normal.resize(std::size_t(w) * h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t i = std::size_t(v) * w + u;
        const float d = L.depth_m[i];
        L.vertex[i] = finite(d) ? L.camera.unproject(u, v, d).cast<float>() : kNan3;
      }
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t i = std::size_t(v) * w + u;
        L.normal[i] = kNan3;
        if (u == 0 || v == 0 || u + 1 == w || v + 1 == h || !finite(L.depth_m[i])) continue;
        const Eigen::Vector3f &l = L.vertex[i - 1], &r = L.vertex[i + 1], &t = L.vertex[i - w], &b = L.vertex[i + w];
        if (!finite(l.z()) || !finite(r.z()) || !finite(t.z()) || !finite(b.z())) continue;
        Eigen::Vector3f n = (r - l).cross(b - t);
        const float norm = n.norm();
        if (!(norm > 0)) continue;
        n /= norm;
        if (n.dot(L.vertex[i]) > 0) n = -n;  // towards the camera
        L.normal[i] = n;
      }
    if (has_intensity) gradients(L.intensity, w, h, L.grad_u, L.grad_v);
  }
}

void CameraTracker::buildModelPyramid(const RaycastImages& model, const std::vector<float>& model_intensity) {
  for (int l = 0; l < config_.pyramid_levels; ++l) {
    TrackingLevel& L = levels_[l];
    const std::size_t n = std::size_t(L.camera.width) * L.camera.height;
    if (l == 0) {
      L.model_vertex = model.vertex_world;
      L.model_normal = model.normal_world;
      if (model_intensity.size() == n) L.model_intensity = model_intensity;
      else L.model_intensity.clear();
      continue;
    }
    const TrackingLevel& P = levels_[l - 1];
    const int w = L.camera.width, h = L.camera.height, pw = P.camera.width;
    L.model_vertex.resize(n);
    L.model_normal.resize(n);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        Eigen::Vector3f vs = Eigen::Vector3f::Zero(), ns = Eigen::Vector3f::Zero();
        bool ok = true;
        float zlo = INFINITY, zhi = -INFINITY;
        for (int j = 0; j < 2 && ok; ++j)
          for (int i = 0; i < 2; ++i) {
            const std::size_t k = std::size_t(2 * v + j) * pw + 2 * u + i;
            if (!finite(P.model_vertex[k].x()) || !finite(P.model_normal[k].x())) {
              ok = false;
              break;
            }
            vs += P.model_vertex[k];
            ns += P.model_normal[k];
            const float dist = (P.model_vertex[k] - model.T_world_camera.translation().cast<float>()).norm();
            zlo = std::min(zlo, dist);
            zhi = std::max(zhi, dist);
          }
        const std::size_t i = std::size_t(v) * w + u;
        if (ok && zhi - zlo <= kMaxBlockSpread && ns.norm() > 1e-6f) {
          L.model_vertex[i] = vs / 4;
          L.model_normal[i] = ns.normalized();
        } else {
          L.model_vertex[i] = kNan3;
          L.model_normal[i] = kNan3;
        }
      }
    if (!P.model_intensity.empty())
      downsampleImage(P.model_intensity.data(), pw, 2, w, h, L.model_intensity);
    else
      L.model_intensity.clear();
  }
}

void CameraTracker::accumulate(int level, const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_ref, bool photometric) {
  const TrackingLevel& L = levels_[level];
  const int w = L.camera.width, h = L.camera.height;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const Eigen::Isometry3f T_ref_inv = T_ref.inverse().cast<float>();
  const Eigen::Isometry3f T_inv = T.inverse().cast<float>();
  const float fx = L.camera.fx, fy = L.camera.fy, cx = L.camera.cx, cy = L.camera.cy;
  const float max_dist = static_cast<float>(config_.max_correspondence_m);
  const float cos_max = static_cast<float>(std::cos(config_.max_normal_angle_deg * M_PI / 180));
  const double sigma = config_.icp_sigma_m, huber = 2 * sigma;
  const double inv_s2 = 1.0 / (sigma * sigma);
  const bool depth_sigma = !L.sigma_m.empty();
  const double ps = config_.photometric_sigma, p_huber = 2 * ps;
  const double p_weight = config_.photometric_weight / (ps * ps);
  const int rows_total = photometric ? 2 * h : h;
  // Sums per fixed chunk of rows, added in chunk order: the same floating-point result whichever
  // worker takes which chunk (a walk on the simulated clock must be reproducible).
  constexpr int kChunkRows = 16;
  const int chunks = (rows_total + kChunkRows - 1) / kChunkRows;
  if (static_cast<int>(acc_.size()) < chunks) acc_.resize(static_cast<std::size_t>(chunks));  // first frames only
  std::atomic<int> next_chunk{0};

  auto work = [&](int) {
    for (;;) {
      const int chunk = next_chunk.fetch_add(1, std::memory_order_relaxed);
      if (chunk >= chunks) break;
      Accumulator& A = acc_[static_cast<std::size_t>(chunk)];
      A.clear();
      NormalSums S;
      const int row_end = std::min(rows_total, (chunk + 1) * kChunkRows);
      for (int row = chunk * kChunkRows; row < row_end; ++row) {
        if (row < h) {
          // Point-to-plane ICP: current point -> model surface seen from the reference pose.
          const int v = row;
          for (int u = 0; u < w; ++u) {
            const std::size_t i = std::size_t(v) * w + u;
            const Eigen::Vector3f& pc = L.vertex[i];
            if (!finite(pc.z()) || !finite(L.normal[i].x())) continue;
            ++A.valid;
            const Eigen::Vector3f pw = R * pc + t;
            const Eigen::Vector3f pr = T_ref_inv * pw;
            if (pr.z() <= 0) continue;
            const int mu = roundToInt(fx * pr.x() / pr.z() + cx);
            const int mv = roundToInt(fy * pr.y() / pr.z() + cy);
            if (mu < 0 || mv < 0 || mu >= w || mv >= h) continue;
            const std::size_t m = std::size_t(mv) * w + mu;
            const Eigen::Vector3f& vm = L.model_vertex[m];
            const Eigen::Vector3f& nm = L.model_normal[m];
            if (!finite(vm.x()) || !finite(nm.x())) continue;
            ++A.overlap;
            const Eigen::Vector3f diff = pw - vm;
            if (diff.norm() > max_dist) continue;
            if ((R * L.normal[i]).dot(nm) < cos_max) continue;
            const double r = nm.dot(diff);
            const Eigen::Vector3d pwd = pw.cast<double>(), nmd = nm.cast<double>();
            Eigen::Matrix<double, 6, 1> J;
            J.head<3>() = nmd;
            J.tail<3>() = pwd.cross(nmd);
            double wgt;
            if (depth_sigma) {
              // A depth error dz moves the point along its ray by dz p / z: along the normal by
              // dz |n . p| / z.
              const double sr = L.sigma_m[i] * std::abs(L.normal[i].dot(pc)) / pc.z();
              const double s2 = sigma * sigma + sr * sr, hub = 2 * std::sqrt(s2);
              wgt = (std::abs(r) <= hub ? 1.0 : hub / std::abs(r)) / s2;
            } else {
              wgt = (std::abs(r) <= huber ? 1.0 : huber / std::abs(r)) * inv_s2;
            }
            S.add(J, wgt, r);
            A.r2 += r * r;
            ++A.inliers;
          }
        } else {
          // Photometric: reference pixel with model depth, re-projected into the current image.
          const int v = row - h;
          for (int u = 0; u < w; ++u) {
            const std::size_t i = std::size_t(v) * w + u;
            const Eigen::Vector3f& vm = L.model_vertex[i];
            if (!finite(vm.x())) continue;
            const Eigen::Vector3f pc = T_inv * vm;
            if (pc.z() <= 0.05f) continue;
            const float iz = 1.0f / pc.z();
            const float cu = fx * pc.x() * iz + cx, cv = fy * pc.y() * iz + cy;
            float I, gu, gv;
            if (!sampleBilinear(L, cu, cv, I, gu, gv)) continue;
            const double r = I - L.model_intensity[i];
            // d pixel / d p_c, then d p_c / d xi for T <- exp(xi) T: dp_c = -R^T drho + R^T [p_w]x dphi.
            const Eigen::RowVector3d g(gu * fx * iz, gv * fy * iz, -(gu * fx * pc.x() + gv * fy * pc.y()) * iz * iz);
            const Eigen::RowVector3d gRt = g * T.linear().transpose();
            Eigen::Matrix<double, 6, 1> J;
            J.head<3>() = -gRt.transpose();
            J.tail<3>() = (gRt * skew(vm.cast<double>())).transpose();
            const double wgt = (std::abs(r) <= p_huber ? 1.0 : p_huber / std::abs(r)) * p_weight;
            S.add(J, wgt, r);
            A.photo_r2 += r * r;
            ++A.photo_n;
          }
        }
      }
      S.addTo(A.H, A.b);
    }
  };
  pool_->forEachWorker(work);
  if (chunks == 0) acc_[0].clear();
  for (std::size_t k = 1; k < static_cast<std::size_t>(chunks); ++k) {
    acc_[0].H += acc_[k].H;
    acc_[0].b += acc_[k].b;
    acc_[0].r2 += acc_[k].r2;
    acc_[0].photo_r2 += acc_[k].photo_r2;
    acc_[0].inliers += acc_[k].inliers;
    acc_[0].valid += acc_[k].valid;
    acc_[0].overlap += acc_[k].overlap;
    acc_[0].photo_n += acc_[k].photo_n;
  }
  acc_[0].H = acc_[0].H.selfadjointView<Eigen::Upper>();
}

TrackingResult CameraTracker::track(const FusionFrame& frame, const RaycastImages& model, const std::vector<float>& model_intensity,
                                    const Eigen::Isometry3d& T_predicted, bool use_prior) {
  prepare(frame);
  const PinholeCamera cam0 = levels_[0].camera;
  if (model.camera.width != cam0.width || model.camera.height != cam0.height)
    fail(ErrorCategory::Internal, "tracking: model raycast is {}x{}, expected {}x{}", model.camera.width, model.camera.height, cam0.width, cam0.height);
  buildModelPyramid(model, model_intensity);
  const bool photometric = config_.photometric_weight > 0 && !levels_[0].intensity.empty() && !levels_[0].model_intensity.empty();
  const Eigen::Isometry3d T_ref = model.T_world_camera;

  TrackingResult result;
  Eigen::Isometry3d T = T_predicted;
  const double prior_t = 1.0 / (config_.prior_translation_sigma_m * config_.prior_translation_sigma_m);
  const double rs = config_.prior_rotation_sigma_deg * M_PI / 180;
  const double prior_r = 1.0 / (rs * rs);
  Accumulator last;
  last.clear();
  for (int l = config_.pyramid_levels - 1; l >= 0; --l) {
    const int iters = static_cast<int>(config_.iterations[l]);
    for (int it = 0; it < iters; ++it) {
      accumulate(l, T, T_ref, photometric);
      Accumulator& A = acc_[0];
      if (l == 0) last = A;
      Eigen::Matrix<double, 6, 6> H = A.H;
      Eigen::Matrix<double, 6, 1> b = A.b;
      if (use_prior) {
        // r_prior = [t - t_pred; log(R R_pred^T)], d/d xi = [[I, -[t]x], [0, I]] (left perturbation).
        Eigen::Matrix<double, 6, 1> rp;
        rp.head<3>() = T.translation() - T_predicted.translation();
        rp.tail<3>() = logRotation(T.linear() * T_predicted.linear().transpose());
        Eigen::Matrix<double, 6, 6> Jp = Eigen::Matrix<double, 6, 6>::Identity();
        Jp.topRightCorner<3, 3>() = -skew(T.translation());
        Eigen::Matrix<double, 6, 6> W = Eigen::Matrix<double, 6, 6>::Zero();
        W.diagonal() << prior_t, prior_t, prior_t, prior_r, prior_r, prior_r;
        H += Jp.transpose() * W * Jp;
        b += Jp.transpose() * W * rp;
      }
      if (A.inliers < 12 && !use_prior) break;
      H.diagonal().array() += 1e-9;
      const Eigen::Matrix<double, 6, 1> xi = -H.ldlt().solve(b);
      if (!xi.allFinite()) break;
      const Eigen::Matrix3d dR = Eigen::AngleAxisd(xi.tail<3>().norm(), xi.tail<3>().norm() > 0 ? xi.tail<3>().normalized() : Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Isometry3d Tn = Eigen::Isometry3d::Identity();
      Tn.linear() = dR * T.linear();
      Tn.translation() = dR * T.translation() + xi.head<3>();
      T = orthonormalized(Tn);
      ++result.iterations;
      if (xi.head<3>().norm() < 1e-5 && xi.tail<3>().norm() < 1e-5) break;
    }
  }
  // Final statistics at the finest level, at the final pose.
  accumulate(0, T, T_ref, photometric);
  last = acc_[0];
  result.T_world_camera = T;
  result.inlier_fraction = last.overlap > 0 ? double(last.inliers) / last.overlap : 0.0;
  result.model_overlap_fraction = last.valid > 0 ? double(last.overlap) / last.valid : 0.0;
  result.residual_rms_m = last.inliers > 0 ? std::sqrt(last.r2 / last.inliers) : INFINITY;
  result.photometric_rms = last.photo_n > 0 ? std::sqrt(last.photo_r2 / last.photo_n) : 0.0;
  {
    // Conditioning of the geometric (ICP) problem alone (the system just accumulated, unless it
    // also holds the photometric term).
    if (photometric) accumulate(0, T, T_ref, false);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(acc_[0].H);
    const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
    result.condition = lmax > 0 ? std::max(0.0, lmin) / lmax : 0.0;
  }
  result.status = TrackingStatus::Tracked;
  const double jump_t = translationDistance(T, T_predicted), jump_r = rotationDistance(T, T_predicted) * 180 / M_PI;
  if (result.model_overlap_fraction < config_.min_model_overlap_fraction)
    result.failure = fmt::format("model overlap {:.2f} < {:.2f}", result.model_overlap_fraction, config_.min_model_overlap_fraction);
  else if (result.inlier_fraction < config_.min_inlier_fraction)
    result.failure = fmt::format("inlier fraction {:.2f} < {:.2f} (points on the model: {:.0f}%)", result.inlier_fraction,
                                 config_.min_inlier_fraction, 100.0 * result.model_overlap_fraction);
  else if (result.residual_rms_m > config_.max_residual_rms_m)
    result.failure = fmt::format("residual {:.4f} m > {:.4f} m", result.residual_rms_m, config_.max_residual_rms_m);
  else if (!use_prior && result.condition < config_.min_condition)
    result.failure = fmt::format("ill-conditioned (eigenvalue ratio {:.2e})", result.condition);
  else if (jump_t > config_.max_pose_jump_m || jump_r > config_.max_pose_jump_deg)
    result.failure = fmt::format("pose jump {:.3f} m / {:.2f} deg from the prediction", jump_t, jump_r);
  if (!result.failure.empty()) {
    result.status = TrackingStatus::Fallback;
    result.T_world_camera = T_predicted;
  }
  return result;
}

}  // namespace footfall::fusion
