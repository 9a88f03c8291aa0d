#include "footfall/closedloop/perception.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "footfall/autonomy/navigation.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/fusion/frame.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/speckle.hpp"

namespace footfall::closedloop {
namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr int kGroundTruthObservations = 1000;

GridGeometry courseGrid(const sim::World& world, double resolution_m) {
  const Eigen::Vector4d e = world.course().extent;  // x_min, x_max, y_min, y_max
  return GridGeometry::covering(e[0], e[1], e[2], e[3], resolution_m);
}

int frameAtOrBefore(double t_s, double rate_hz) { return static_cast<int>(std::floor(t_s * rate_hz + 1e-9)); }

// First frame to process when catching up to `last`: on the wall clock only the newest frame
// (a camera driver keeps one; the frames that came while the previous one was processed are
// dropped and counted), on the simulated clock every frame.
// `dropped` is guarded by `mutex`.
int firstFrameToProcess(int next, int last, bool realtime, std::mutex& mutex, int& dropped) {
  if (!realtime || last <= next) return next;
  std::lock_guard lock(mutex);
  dropped += last - next;
  return last;
}

// The walk tracks the camera only when fusion.tracking.closed_loop asks for it.
fusion::FusionConfig walkFusionConfig(fusion::FusionConfig config) {
  if (!config.tracking.closed_loop) config.tracking.mode = "kinematic";
  return config;
}

}  // namespace

Heightmap transformHeightmap(const Heightmap& map, const Eigen::Isometry3d& T_dst_src, const GridGeometry& geometry) {
  Heightmap out = Heightmap::allocate(geometry, map.frame);
  const Eigen::Isometry3d T_src_dst = T_dst_src.inverse();
  const bool has_var = map.variance.size() > 0, has_obs = map.observations.size() > 0;
  const bool has_normals = map.normal_z.size() > 0;
  for (int r = 0; r < geometry.rows; ++r)
    for (int c = 0; c < geometry.cols; ++c) {
      const Eigen::Vector2d p = geometry.cellCenter(r, c);
      // The dst column through p meets the src terrain near the src point below T_src_dst * p.
      const Eigen::Vector3d q = T_src_dst * Eigen::Vector3d(p.x(), p.y(), 0.0);
      const auto cell = map.geometry.cellAt(q.x(), q.y());
      if (!cell || !map.known(cell->x(), cell->y())) continue;
      const int sr = cell->x(), sc = cell->y();
      const Eigen::Vector3d top = T_dst_src * Eigen::Vector3d(q.x(), q.y(), map.height(sr, sc));
      out.height(r, c) = static_cast<float>(top.z());
      if (has_var) out.variance(r, c) = map.variance(sr, sc);
      if (has_obs) out.observations(r, c) = map.observations(sr, sc);
      if (has_normals) {
        const Eigen::Vector3d n = T_dst_src.linear() * Eigen::Vector3d(map.normal_x(sr, sc), map.normal_y(sr, sc), map.normal_z(sr, sc));
        out.normal_x(r, c) = static_cast<float>(n.x());
        out.normal_y(r, c) = static_cast<float>(n.y());
        out.normal_z(r, c) = static_cast<float>(n.z());
      }
    }
  return out;
}

GridGeometry mapWindow(const Eigen::Isometry3d& T_estimate_camera, const fusion::FusionConfig& fusion, double resolution_m) {
  const Eigen::Vector3d camera = T_estimate_camera.translation();
  const Eigen::Vector3d axis = T_estimate_camera.linear().col(2);
  Eigen::Vector2d ahead(axis.x(), axis.y());
  ahead = ahead.norm() > 1e-6 ? ahead.normalized() : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d centre = camera.head<2>() + fusion.window_ahead_m * ahead;
  const double hx = 0.5 * fusion.volume_size_m[0], hy = 0.5 * fusion.volume_size_m[1];
  return GridGeometry::covering(centre.x() - hx, centre.x() + hx, centre.y() - hy, centre.y() + hy, resolution_m);
}

// ---------------------------------------------------------------------------------------------

GroundTruthPerception::GroundTruthPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler)
    : world_(world), robot_(robot), config_(config), profiler_(profiler), renderer_(world, config.sim) {
  truth_ = sim::groundTruthHeightmap(world.staticScene(), courseGrid(world, config.fusion.heightmap_resolution_m), config.sim.threads);
  seen_ = GridCountLayer::Zero(truth_.geometry.rows, truth_.geometry.cols);
}

void GroundTruthPerception::advanceTo(double t_s) {
  const double rate = config_.sim.camera.rate_hz;
  const double max_range = config_.stereo.max_depth_m;
  const int last = frameAtOrBefore(t_s, rate);
  const int first = firstFrameToProcess(next_frame_, last, config_.autonomy.realtime, mutex_, dropped_frames_);
  for (int k = first; k <= last; ++k) {
    ScopedTimer timer(profiler_, "perception_frame");
    const double tk = k / rate;
    const CameraSample cam = robot_.cameraAt(tk);
    const cv::Mat depth = renderer_.renderDepth(world_.staticScene(), cam.T_world_camera);
    const PinholeCamera& K = renderer_.rig().left;
    // A cell is seen when its true top surface projects into the image in front of the depth
    // buffer (z-test), so every visible cell counts, however far away.
    const Eigen::Isometry3d T_camera_world = cam.T_world_camera.inverse();
    GridCountLayer hits = GridCountLayer::Zero(seen_.rows(), seen_.cols());
    for (int r = 0; r < truth_.geometry.rows; ++r)
      for (int c = 0; c < truth_.geometry.cols; ++c) {
        if (!truth_.known(r, c)) continue;
        const Eigen::Vector2d xy = truth_.geometry.cellCenter(r, c);
        const Eigen::Vector3d p = T_camera_world * Eigen::Vector3d(xy.x(), xy.y(), truth_.height(r, c));
        if (!(p.z() > 0) || p.z() > max_range) continue;
        const auto uv = K.project(p);
        if (!uv || !K.inImage(*uv)) continue;
        const float z = depth.at<float>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x())));
        if (std::isfinite(z) && p.z() <= z + 0.02 + 0.01 * p.z()) hits(r, c) = 1;
      }
    std::lock_guard lock(mutex_);
    seen_ += hits;
    T_estimate_world_ = cam.T_estimate_camera * cam.T_world_camera.inverse();
    last_camera_world_ = cam.T_world_camera;
    next_frame_ = k + 1;
  }
  std::lock_guard lock(mutex_);
  time_s_ = std::max(time_s_, t_s);
}

int GroundTruthPerception::droppedFrames() const {
  std::lock_guard lock(mutex_);
  return dropped_frames_;
}

double GroundTruthPerception::currentTime() const {
  std::lock_guard lock(mutex_);
  return time_s_;
}

std::shared_ptr<const Heightmap> GroundTruthPerception::snapshot() {
  std::lock_guard lock(mutex_);
  if (next_frame_ == 0) return nullptr;
  return build(mapWindow(T_estimate_world_ * last_camera_world_, config_.fusion, truth_.geometry.resolution_m));
}

std::shared_ptr<const Heightmap> GroundTruthPerception::snapshotWindow(const autonomy::MapWindow& window) {
  std::lock_guard lock(mutex_);
  if (next_frame_ == 0) return nullptr;
  return build(windowCells(mapWindow(T_estimate_world_ * last_camera_world_, config_.fusion, truth_.geometry.resolution_m), window));
}

std::shared_ptr<const Heightmap> GroundTruthPerception::build(const GridGeometry& cells) const {
  // Only the course cells that the output grid can reach (plus a margin for the estimate's
  // offset from the truth) are copied and masked.
  const Eigen::Isometry3d T_world_estimate = T_estimate_world_.inverse();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = T_world_estimate * Eigen::Vector3d(k & 1 ? cells.xMax() : cells.xMin(), k & 2 ? cells.yMax() : cells.yMin(), 0.0);
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  const double margin = 2.0 * truth_.geometry.resolution_m;
  Heightmap seen = autonomy::cropToWindow(truth_, {lo.array() - margin, hi.array() + margin});
  const int r0 = static_cast<int>(std::lround((seen.geometry.origin.y() - truth_.geometry.origin.y()) / truth_.geometry.resolution_m));
  const int c0 = static_cast<int>(std::lround((seen.geometry.origin.x() - truth_.geometry.origin.x()) / truth_.geometry.resolution_m));
  for (int r = 0; r < seen.geometry.rows; ++r)
    for (int c = 0; c < seen.geometry.cols; ++c) {
      // Ground truth is exact: one sighting makes a cell fully observed.
      const bool was_seen = truth_.geometry.inside(r0 + r, c0 + c) && seen_(r0 + r, c0 + c) > 0;
      seen.observations(r, c) = was_seen ? kGroundTruthObservations : 0;
      if (!was_seen) {
        seen.height(r, c) = kNaNf;
        seen.variance(r, c) = kNaNf;
      }
    }
  seen.frame = "humanoid";
  return std::make_shared<const Heightmap>(transformHeightmap(seen, T_estimate_world_, cells));
}

GridGeometry windowCells(const GridGeometry& full, const autonomy::MapWindow& window) {
  GridGeometry cells = autonomy::cropGeometry(full, window);
  if (cells.rows == 0) {
    // The window misses the map: one unknown cell (segmentation finds nothing there).
    cells.rows = cells.cols = 1;
  }
  return cells;
}

int fillStartGround(Heightmap& map, const autonomy::Stance& start, double radius_m, int observations, double sigma_m) {
  if (!(radius_m > 0) || map.geometry.rows == 0 || map.geometry.cols == 0) return 0;
  int filled = 0;
  const float variance = static_cast<float>(sigma_m * sigma_m);
  for (const Footstep* foot : {&start.left, &start.right}) {
    const Eigen::Vector3d n = foot->normal.normalized().z() > 0.5 ? Eigen::Vector3d(foot->normal.normalized()) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d p = foot->position;
    const GridGeometry& g = map.geometry;
    const int r0 = std::max(0, static_cast<int>(std::floor((p.y() - radius_m - g.origin.y()) / g.resolution_m)));
    const int r1 = std::min(g.rows - 1, static_cast<int>(std::floor((p.y() + radius_m - g.origin.y()) / g.resolution_m)));
    const int c0 = std::max(0, static_cast<int>(std::floor((p.x() - radius_m - g.origin.x()) / g.resolution_m)));
    const int c1 = std::min(g.cols - 1, static_cast<int>(std::floor((p.x() + radius_m - g.origin.x()) / g.resolution_m)));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        if (std::isfinite(map.height(r, c))) continue;
        const Eigen::Vector2d xy = map.geometry.cellCenter(r, c);
        if ((xy - p.head<2>()).norm() > radius_m) continue;
        // On the foot's plane: n . (q - p) = 0.
        map.height(r, c) = static_cast<float>(p.z() - (n.x() * (xy.x() - p.x()) + n.y() * (xy.y() - p.y())) / n.z());
        map.variance(r, c) = variance;
        map.observations(r, c) = observations;
        map.normal_x(r, c) = static_cast<float>(n.x());
        map.normal_y(r, c) = static_cast<float>(n.y());
        map.normal_z(r, c) = static_cast<float>(n.z());
        ++filled;
      }
  }
  return filled;
}

// ---------------------------------------------------------------------------------------------

StereoPerception::StereoPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler)
    : world_(world),
      robot_(robot),
      config_(config),
      profiler_(profiler),
      renderer_(world, config.sim),
      matcher_(stereo::makeMatcher(config.stereo)),
      pipeline_(walkFusionConfig(config.fusion)),
      start_stance_(robot.stanceEstimate()) {
  // Vertically the window is centred on the soles (the head camera is camera_height_m above
  // them), not at a fixed offset from the camera: its height then spans the ground from half a
  // window below the stance (steps down, seen from a landing or a block top) to half a window
  // above it. Centred 0.8 m below the camera, a floor 15 cm below the feet lay on the window's
  // bottom face and was never mapped.
  const double ahead_m = config.fusion.window_ahead_m, soles_below_m = config.sim.robot_model.camera_height_m;
  pipeline_.setWindowTarget([ahead_m, soles_below_m](const Eigen::Isometry3d& T_world_camera) {
    const Eigen::Vector3d position = T_world_camera.translation();
    const Eigen::Vector3d axis = T_world_camera.linear().col(2);
    Eigen::Vector3d ahead(axis.x(), axis.y(), 0.0);
    if (ahead.norm() < 1e-6) ahead = Eigen::Vector3d::UnitX();
    Eigen::Vector3d target = position + ahead_m * ahead.normalized();
    target.z() = position.z() - soles_below_m;
    return target;
  });
}

StereoPerception::~StereoPerception() = default;

void StereoPerception::processFrame(int k, double tk) {
  const CameraSample cam = robot_.cameraAt(tk);
  sim::StereoFrame pair;
  {
    ScopedTimer timer(profiler_, "render");
    const auto scene = world_.sceneAt(tk, cam.body);
    pair = renderer_.render(*scene, cam.T_world_camera, k, cam.motion);
  }
  const StereoRig& rig = renderer_.rig();
  stereo::DepthFrame depth;
  {
    ScopedTimer timer(profiler_, "stereo");
    cv::Mat disparity = matcher_->compute(pair.left, pair.right);
    if (config_.stereo.speckle_filter)
      stereo::removeSpeckles(disparity, config_.stereo.speckleMinAreaPx(disparity.cols, disparity.rows),
                             config_.stereo.speckle_max_diff_px);
    if (config_.stereo.subpixel_refinement)
      stereo::refineDisparity(pair.left, pair.right, disparity, stereo::subpixelOptions(config_.stereo));
    depth = stereo::depthFromDisparity(disparity, rig, config_.stereo, pair.left, tk);
    // The robot's own legs and feet are masked from the known body geometry before fusion
    // (grown a little: SGM smears disparity across their silhouettes).
    if (!pair.self_mask.empty() && cv::countNonZero(pair.self_mask) > 0) {
      cv::Mat grown;
      cv::dilate(pair.self_mask, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
      depth.depth_m.setTo(std::numeric_limits<float>::quiet_NaN(), grown);
      depth.sigma_m.setTo(std::numeric_limits<float>::quiet_NaN(), grown);
      depth.valid.setTo(0, grown);
    }
    // Depth edges, as `footfall fuse` masks them: SGM fattens the foreground across every
    // occlusion edge (a block's rim, a leg's silhouette), which fuses a ghost surface behind it.
    if (config_.fusion.stereo_edge_mask_px > 0 || config_.fusion.stereo_edge_mask_background_px > 0) {
      CV_Assert(depth.depth_m.isContinuous() && depth.sigma_m.isContinuous());
      fusion::maskDepthEdges(depth.depth_m.ptr<float>(), depth.sigma_m.ptr<float>(), depth.width(), depth.height(), depth.width(),
                             config_.fusion.stereo_edge_mask_px, config_.fusion.stereo_edge_jump_px,
                             rig.left.fx * rig.baseline_m, config_.fusion.stereo_edge_mask_background_px,
                             config_.fusion.stereo_edge_span_px, config_.fusion.stereo_edge_span_jump_px);
      depth.valid.setTo(0, depth.depth_m != depth.depth_m);
    }
  }
  {
    std::lock_guard lock(mutex_);
    valid_pixels_ += depth.validCount();
    total_pixels_ += static_cast<std::int64_t>(depth.width()) * depth.height();
  }

  fusion::FusionFrame frame;
  frame.camera = rig.left;
  frame.depth_m = {depth.depth_m.ptr<float>(), depth.width(), depth.height(), static_cast<std::ptrdiff_t>(depth.depth_m.step1())};
  frame.sigma_m = {depth.sigma_m.ptr<float>(), depth.width(), depth.height(), static_cast<std::ptrdiff_t>(depth.sigma_m.step1())};
  if (pipeline_.config().tracking.mode != "kinematic" && pipeline_.config().tracking.photometric_weight > 0) {
    pair.left.convertTo(intensity_, CV_32F, 1.0 / 255.0);
    frame.intensity = {intensity_.ptr<float>(), intensity_.cols, intensity_.rows, static_cast<std::ptrdiff_t>(intensity_.step1())};
  }
  frame.timestamp_s = tk;
  frame.T_world_camera_prior = cam.T_estimate_camera;

  // With fusion.tracking.closed_loop the camera is tracked against the model with the state
  // estimator's motion as prior (mode fused); otherwise it is placed at the state estimate and
  // Eq. 1 is the identity. The map stays in the tracking frame C:W
  // and snapshots reach the planner in H:W through Eq. 1, so terrain fused several steps ago
  // is placed by where the camera now sees it, not by the estimate of back then (which has
  // drifted since: about 1 cm per step).
  fusion::FrameResult result;
  {
    ScopedTimer timer(profiler_, "fusion");
    result = pipeline_.process(frame);
  }
  // On the wall clock the heightmap is published after each frame, so that a liftoff takes the
  // latest one at once instead of waiting for the integration in progress (which holds the
  // volume for its whole duration).
  std::shared_ptr<const Heightmap> published;
  if (config_.autonomy.realtime && pipeline_.hasMap()) {
    ScopedTimer timer(profiler_, "publish");
    published = build(std::nullopt);
  }
  std::lock_guard lock(mutex_);
  if (published) published_ = std::move(published);
  if (result.tracking.status == fusion::TrackingStatus::Tracked) ++tracked_frames_;
  if (result.tracking.status == fusion::TrackingStatus::Fallback) {
    ++fallback_frames_;
    ++fallback_gates_[fusion::trackingGateName(result.tracking.failure)];
  }
}

void StereoPerception::advanceTo(double t_s) {
  const double rate = config_.sim.camera.rate_hz;
  const int last = frameAtOrBefore(t_s, rate);
  const int first = firstFrameToProcess(next_frame_, last, config_.autonomy.realtime, mutex_, dropped_frames_);
  for (int k = first; k <= last; ++k) {
    ScopedTimer timer(profiler_, "perception_frame");
    processFrame(k, k / rate);
    next_frame_ = k + 1;
  }
  std::lock_guard lock(mutex_);
  time_s_ = std::max(time_s_, t_s);
}

double StereoPerception::currentTime() const {
  std::lock_guard lock(mutex_);
  return time_s_;
}

std::shared_ptr<const Heightmap> StereoPerception::snapshot() {
  if (config_.autonomy.realtime) {
    std::lock_guard lock(mutex_);
    return published_;
  }
  if (!pipeline_.hasMap()) return nullptr;
  return build(std::nullopt);
}

std::shared_ptr<const Heightmap> StereoPerception::snapshotWindow(const autonomy::MapWindow& window) {
  if (config_.autonomy.realtime) {
    const auto whole = snapshot();
    return whole ? std::make_shared<Heightmap>(autonomy::cropToWindow(*whole, window)) : nullptr;
  }
  if (!pipeline_.hasMap()) return nullptr;
  // The window's cells on the lattice of the whole-window map, so that both agree cell for cell.
  const GridGeometry full = pipeline_.heightmapFootprint(config_.fusion.heightmap_resolution_m);
  return build(windowCells(full, window));
}

std::shared_ptr<const Heightmap> StereoPerception::build(const std::optional<GridGeometry>& cells) {
  auto map = std::make_shared<Heightmap>(pipeline_.heightmap(cells));
  // The prior's sigma: the foot's sole plane is known to about the fused map's own accuracy.
  fillStartGround(*map, start_stance_, config_.autonomy.start_ground_prior_radius_m, config_.fusion.min_observations, 0.005);
  return map;
}

double StereoPerception::validDepthFraction() const {
  std::lock_guard lock(mutex_);
  return total_pixels_ == 0 ? 0.0 : static_cast<double>(valid_pixels_) / static_cast<double>(total_pixels_);
}

int StereoPerception::droppedFrames() const {
  std::lock_guard lock(mutex_);
  return dropped_frames_;
}

int StereoPerception::trackedFrames() const {
  std::lock_guard lock(mutex_);
  return tracked_frames_;
}

int StereoPerception::fallbackFrames() const {
  std::lock_guard lock(mutex_);
  return fallback_frames_;
}

std::map<std::string, int> StereoPerception::fallbackGates() const {
  std::lock_guard lock(mutex_);
  return fallback_gates_;
}

}  // namespace footfall::closedloop
