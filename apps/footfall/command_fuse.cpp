// footfall fuse DATASET --out DIR: fuse an RGB-D sequence into the rolling TSDF, track the
// camera, and write the heightmap, mesh, trajectory and metrics.

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/core/progress.hpp"
#include "footfall/fusion/bench.hpp"
#include "footfall/fusion/mesh.hpp"
#include "footfall/fusion/pipeline.hpp"
#include "footfall/eval/map_error.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/seven_scenes.hpp"
#include "footfall/io/stereo_dataset.hpp"
#include "footfall/io/stereo_sequence.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/lidar.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/matcher.hpp"

namespace footfall::cli {
namespace {

namespace fs = std::filesystem;

struct FuseOptions {
  fs::path dataset;
  fs::path out;
  int max_frames = 0;
  int stride = 1;
  int consistency_every = 10;
  std::string initial_pose = "ground-truth";
  bool use_gt_prior = false;
  bool no_mesh = false;
  // Stereo sequences (footfall sim render):
  std::string prior = "estimate";  ///< estimate | ground-truth | none
  std::string depth = "stereo";    ///< stereo | ground-truth (the rendered depth, stereo's sigma model)
  bool self_mask = true;
  int eval_every = 5;
  int raw_frame = -1;
  double leg_clear_s = 1.0;
  // EuRoC:
  fs::path ground_truth;  ///< TUM-format body poses; empty = mav0/state_groundtruth_estimate0/data.csv when it has rows
};

/// Binary little-endian PLY, written to a temporary file and renamed.
void writePly(const fs::path& file, const fusion::TriangleMesh& mesh) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) fail(ErrorCategory::Io, "cannot write '{}'", tmp.string());
    out << "ply\nformat binary_little_endian 1.0\ncomment footfall TSDF zero level set (marching tetrahedra)\n"
        << "element vertex " << mesh.vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
        << "element face " << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& v : mesh.vertices) out.write(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
    for (const auto& t : mesh.triangles) {
      const unsigned char n = 3;
      out.write(reinterpret_cast<const char*>(&n), 1);
      out.write(reinterpret_cast<const char*>(t.data()), 3 * sizeof(int));
    }
    if (!out) fail(ErrorCategory::Io, "cannot write '{}'", tmp.string());
  }
  fs::rename(tmp, file);
}

/// Height colourised with a blue-green-yellow-red ramp, unknown cells black; row 0 (min y) at the
/// bottom so the image reads like a map (x right, y up).
cv::Mat colourise(const Heightmap& map) {
  float lo = INFINITY, hi = -INFINITY;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c)
      if (map.known(r, c)) {
        lo = std::min(lo, map.height(r, c));
        hi = std::max(hi, map.height(r, c));
      }
  cv::Mat img(map.geometry.rows, map.geometry.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  if (!(hi >= lo)) return img;
  const float span = std::max(hi - lo, 1e-3f);
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const float t = (map.height(r, c) - lo) / span;
      const float red = std::clamp(2.0f * t - 0.5f, 0.0f, 1.0f), green = 1.0f - std::abs(2.0f * t - 1.0f),
                  blue = std::clamp(1.0f - 2.0f * t, 0.0f, 1.0f);
      img.at<cv::Vec3b>(map.geometry.rows - 1 - r, c) = cv::Vec3b(static_cast<uchar>(255 * blue), static_cast<uchar>(255 * green),
                                                                  static_cast<uchar>(255 * red));
    }
  return img;
}

void writeTrajectory(const fs::path& file, const std::vector<double>& stamps, const std::vector<Eigen::Isometry3d>& poses) {
  std::string text = "# timestamp tx ty tz qx qy qz qw (camera in the tracking frame)\n";
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Quaterniond q(poses[i].linear());
    const Eigen::Vector3d t = poses[i].translation();
    text += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.7f} {:.7f} {:.7f} {:.7f}\n", stamps[i], t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  writeTextFileAtomic(file, text);
}

Json statsJson(std::vector<double> v) {
  Json j;
  j["count"] = v.size();
  if (v.empty()) return j;
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  j["mean"] = sum / v.size();
  j["rmse"] = std::sqrt(sq / v.size());
  j["p50"] = percentile(v, 0.5);
  j["p95"] = percentile(v, 0.95);
  j["max"] = *std::max_element(v.begin(), v.end());
  return j;
}

// ---------------------------------------------------------------------------------------------
// Stereo sequences (docs/formats.md "Stereo sequence", written by `footfall sim render`): SGM
// depth per frame, fusion with the recorded state estimate as prior, and the map judged against
// the course's ground truth in the simulator's world frame.

enum CellLabel : std::uint8_t { kCellOther = 0, kCellFloor = 1, kCellTop = 2 };

/// Ground truth of a course on the heightmap grid, with the cells the acceptance is judged on:
/// floor and block tops more than `edge_m` from any edge of their face.
struct CourseTruth {
  Heightmap height;                 ///< world frame
  std::vector<std::uint8_t> label;  ///< CellLabel per cell (row-major)
};

CourseTruth courseTruth(const sim::World& world, double resolution_m, double edge_m, int threads) {
  const Eigen::Vector4d e = world.course().extent;
  const GridGeometry g = GridGeometry::covering(e[0], e[1], e[2], e[3], resolution_m);
  CourseTruth t;
  t.height = sim::groundTruthHeightmap(world.staticScene(), g, threads);
  t.height.frame = "world";
  std::vector<const sim::Face*> face(std::size_t(g.rows) * g.cols, nullptr);
  sim::parallelFor(g.rows, threads, [&](int r) {
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d xy = g.cellCenter(r, c);
      const auto s = sim::surfaceAt(world.staticScene(), xy.x(), xy.y());
      if (s && s->normal.z() > 0.8) face[std::size_t(r) * g.cols + c] = s->face;
    }
  });
  // A cell is inside its face when every cell centre within edge_m (+ half a cell) lies on the
  // same face: its centre is then more than about edge_m from the face's boundary.
  const int reach = static_cast<int>(std::ceil(edge_m / resolution_m));
  const double r2 = std::pow(edge_m / resolution_m + 0.5, 2);
  t.label.assign(face.size(), kCellOther);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const sim::Face* f = face[std::size_t(r) * g.cols + c];
      if (!f) continue;
      bool interior = true;
      for (int dr = -reach; dr <= reach && interior; ++dr)
        for (int dc = -reach; dc <= reach && interior; ++dc) {
          if (dr * dr + dc * dc > r2) continue;
          interior = g.inside(r + dr, c + dc) && face[std::size_t(r + dr) * g.cols + c + dc] == f;
        }
      if (!interior) continue;
      t.label[std::size_t(r) * g.cols + c] = f->kind == sim::SurfaceKind::Floor ? kCellFloor
                                             : f->kind == sim::SurfaceKind::Box || f->kind == sim::SurfaceKind::Mesh ? kCellTop
                                                                                                                : kCellOther;
    }
  return t;
}

/// Height error statistics; coverage = cells with an error among `visible` cells / `visible`.
Json errorJson(const std::vector<double>& errors, std::size_t covered, std::size_t visible) {
  const eval::HeightErrorStats s = eval::summarizeErrors(errors);
  Json j;
  j["mean"] = s.mean_m;
  j["std"] = s.std_m;
  j["p95"] = s.p95_abs_m;
  j["rmse"] = s.rmse_m;
  j["max"] = s.max_abs_m;
  j["cells"] = s.cells;
  j["cells_visible"] = visible;
  j["coverage"] = visible > 0 ? static_cast<double>(covered) / static_cast<double>(visible) : 0.0;
  return j;
}

/// Errors of `map` (any grid, looked up at the truth cell centres) on the cells with `label`;
/// `visible` (may be empty = every labelled cell) is the coverage denominator; cells with an
/// error outside it are counted apart (cells_not_visible, not_visible_squared_error_share).
Json labelledErrors(const Heightmap& map, const CourseTruth& truth, CellLabel label, const std::vector<std::uint8_t>& visible) {
  const GridGeometry& g = truth.height.geometry;
  std::vector<double> err;
  std::size_t covered = 0, n_visible = 0, hidden = 0;
  double sq = 0, sq_hidden = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t i = std::size_t(r) * g.cols + c;
      if (truth.label[i] != label || !truth.height.known(r, c)) continue;
      const bool vis = visible.empty() || visible[i];
      n_visible += vis;
      const Eigen::Vector2d xy = g.cellCenter(r, c);
      const auto h = map.heightAt(xy.x(), xy.y());
      if (!h) continue;
      const double e = *h - truth.height.height(r, c);
      err.push_back(e);
      covered += vis;
      sq += e * e;
      if (!vis) {
        ++hidden;
        sq_hidden += e * e;
      }
    }
  Json j = errorJson(err, covered, n_visible);
  // Heights the map gives to cells no frame saw well enough (occlusion shadows, the far edge of
  // the view), and their part of the error.
  j["cells_not_visible"] = hidden;
  j["not_visible_squared_error_share"] = sq > 0 ? sq_hidden / sq : 0.0;
  return j;
}

/// ATE of `poses` against `ref` (same length): RMSE with the first pose shared, and after a
/// rigid alignment of the whole trajectory (the TUM benchmark's definition).
Json ateJson(const std::vector<Eigen::Isometry3d>& poses, const std::vector<Eigen::Isometry3d>& ref) {
  std::vector<double> err;
  for (std::size_t i = 0; i < poses.size(); ++i) err.push_back(translationDistance(poses[i], ref[i]));
  Json j = statsJson(err);
  if (poses.size() >= 3) {
    Eigen::Matrix3Xd est(3, poses.size()), gt(3, poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      est.col(i) = poses[i].translation();
      gt.col(i) = ref[i].translation();
    }
    const Eigen::Matrix4d A = Eigen::umeyama(est, gt, false);
    double sq = 0;
    for (std::size_t i = 0; i < poses.size(); ++i)
      sq += ((A.topLeftCorner<3, 3>() * est.col(i) + A.topRightCorner<3, 1>()) - gt.col(i)).squaredNorm();
    j["aligned_rmse"] = std::sqrt(sq / poses.size());
  }
  std::vector<double> rot;
  for (std::size_t i = 0; i < poses.size(); ++i) rot.push_back(rotationDistance(poses[i], ref[i]) * 180 / M_PI);
  j["rotation_deg"] = statsJson(rot);
  return j;
}

/// Drops the pixels near depth edges of a stereo frame (fusion.stereo_edge_* settings; f B in
/// pixel-metres converts depth to disparity).
void maskStereoDepthEdges(const fusion::FusionConfig& c, double f_times_baseline, stereo::DepthFrame& depth) {
  if (c.stereo_edge_mask_px <= 0 && c.stereo_edge_mask_background_px <= 0) return;
  CV_Assert(depth.depth_m.isContinuous() && depth.sigma_m.isContinuous());
  fusion::maskDepthEdges(depth.depth_m.ptr<float>(), depth.sigma_m.ptr<float>(), depth.width(), depth.height(), depth.width(),
                         c.stereo_edge_mask_px, c.stereo_edge_jump_px, f_times_baseline, c.stereo_edge_mask_background_px,
                         c.stereo_edge_span_px, c.stereo_edge_span_jump_px);
}

/// A stereo depth frame (and the rectified left image as intensity, may be empty) as the fusion
/// input; views, so `depth` and `intensity` must outlive it.
fusion::FusionFrame fusionFrameOf(const PinholeCamera& K, const stereo::DepthFrame& depth, const cv::Mat& intensity, double t_s) {
  fusion::FusionFrame frame;
  frame.camera = K;
  frame.depth_m = {depth.depth_m.ptr<float>(), depth.width(), depth.height(), static_cast<std::ptrdiff_t>(depth.depth_m.step1())};
  frame.sigma_m = {depth.sigma_m.ptr<float>(), depth.width(), depth.height(), static_cast<std::ptrdiff_t>(depth.sigma_m.step1())};
  if (!intensity.empty())
    frame.intensity = {intensity.ptr<float>(), intensity.cols, intensity.rows, static_cast<std::ptrdiff_t>(intensity.step1())};
  frame.timestamp_s = t_s;
  return frame;
}

/// metrics ate_rmse_m (first pose shared), ate_aligned_rmse_m (TUM), rotation_error_deg, ate_m.
void addAteMetrics(const std::vector<Eigen::Isometry3d>& poses, const std::vector<Eigen::Isometry3d>& ref, Json& metrics) {
  Json ate = ateJson(poses, ref);
  metrics["ate_rmse_m"] = ate["rmse"];
  if (ate.contains("aligned_rmse")) metrics["ate_aligned_rmse_m"] = ate["aligned_rmse"];
  metrics["rotation_error_deg"] = ate["rotation_deg"];
  ate.erase("aligned_rmse");
  ate.erase("rotation_deg");
  metrics["ate_m"] = ate;
}

/// The outputs every data set writes: heightmap.yaml/.tiff/.png, mesh.ply (unless --no-mesh),
/// trajectory.txt and metrics.json (with the heightmap's summary and the stage timings).
Heightmap writeFuseOutputs(const FuseOptions& opt, const Config& cfg, fusion::FusionPipeline& pipe, const std::vector<double>& stamps,
                           const std::vector<Eigen::Isometry3d>& poses, Json& metrics) {
  Heightmap map = pipe.heightmap();
  io::writeHeightmap(opt.out / "heightmap.yaml", map);
  if (!cv::imwrite((opt.out / "heightmap.png").string(), colourise(map))) fail(ErrorCategory::Io, "cannot write heightmap.png");
  metrics["heightmap"] = {{"frame", map.frame}, {"rows", map.geometry.rows}, {"cols", map.geometry.cols}, {"coverage", map.coverage()}};
  if (!opt.no_mesh) {
    ScopedTimer timer(pipe.profiler(), "mesh");
    const fusion::TriangleMesh mesh = fusion::extractMesh(pipe.volume(), cfg.fusion.min_weight, cfg.fusion.min_observations);
    writePly(opt.out / "mesh.ply", mesh);
    metrics["mesh_triangles"] = mesh.triangles.size();
  }
  writeTrajectory(opt.out / "trajectory.txt", stamps, poses);
  metrics["stage_ms"] = pipe.profiler().toJson();
  writeJsonFile(opt.out / "metrics.json", metrics);
  return map;
}

int runFuseStereo(const FuseOptions& opt, const Config& cfg) {
  const io::StereoSequenceInfo info = io::readStereoSequenceInfo(opt.dataset);
  if (info.frames == 0) fail(ErrorCategory::Input, "stereo sequence '{}' has no frames", opt.dataset.string());
  if (opt.depth == "ground-truth" && !info.has_depth_gt)
    fail(ErrorCategory::Input, "--depth ground-truth: stereo sequence '{}' has no depth_gt images", opt.dataset.string());
  // The trajectories are whole-data-set inputs: checked once here, so that a per-frame read
  // error below can only be a missing or unreadable image (skipped, logged).
  for (const char* name : {"poses_gt.txt", "poses_estimate.txt"}) {
    const auto poses = io::readTumTrajectory(opt.dataset / name);
    if (static_cast<int>(poses.size()) != info.frames)
      fail(ErrorCategory::Input, "{}: {} poses for {} frames", (opt.dataset / name).string(), poses.size(), info.frames);
  }
  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", opt.out.string(), ec.message());

  std::unique_ptr<sim::World> world;
  std::optional<CourseTruth> truth;
  const fs::path course_file = opt.dataset / "course.yaml";
  if (fs::is_regular_file(course_file, ec)) {
    world = std::make_unique<sim::World>(sim::readCourse(course_file));
    truth = courseTruth(*world, cfg.fusion.heightmap_resolution_m, 0.02, cfg.fusion.threads);
  } else {
    log().warn("fuse: '{}' has no course.yaml: no map errors against ground truth", opt.dataset.string());
  }

  fusion::FusionPipeline pipe(cfg.fusion);
  const auto matcher = stereo::makeMatcher(cfg.stereo);
  const StereoRig& rig = info.rig;  // the sequence holds rectified pairs: no rectification here
  const PinholeCamera& K = rig.left;
  std::size_t n = static_cast<std::size_t>(info.frames);
  if (opt.max_frames > 0) n = std::min<std::size_t>(n, std::size_t(opt.max_frames) * opt.stride);
  const std::size_t fused_total = (n + opt.stride - 1) / opt.stride;
  const std::size_t raw_index = opt.raw_frame >= 0 ? std::size_t(opt.raw_frame) : fused_total / 2;

  const std::size_t cells = truth ? truth->label.size() : 0;
  Heightmap course_map;
  if (truth) course_map = Heightmap::allocate(truth->height.geometry, "world");
  std::vector<int> visible_frames(cells, 0);
  std::vector<float> visible_weight(cells, 0.0f);
  std::vector<std::uint8_t> raw_visible;
  std::vector<double> leg_last_s(cells, -INFINITY);
  Heightmap raw_map;
  std::size_t leg_checked = 0, leg_off = 0;
  double leg_max_m = 0;
  std::vector<std::size_t> labelled;
  for (std::size_t i = 0; i < cells; ++i)
    if (truth->label[i] != kCellOther && std::isfinite(truth->height.height.data()[i])) labelled.push_back(i);

  std::vector<Eigen::Isometry3d> poses, gt, estimate;
  std::vector<double> stamps;
  int tracked = 0, fallback = 0, skipped = 0, missing = 0;
  std::int64_t valid_px = 0, total_px = 0;
  const bool load_intensity = cfg.fusion.tracking.photometric_weight > 0;
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9));
  ProgressBar progress("fuse", fused_total);
  for (std::size_t i = 0; i < n; i += opt.stride) {
    progress.advance();
    io::StereoSequenceFrame f;
    try {
      f = io::readStereoSequenceFrame(opt.dataset, info, static_cast<int>(i));
    } catch (const Error& e) {
      // A missing or corrupt frame leaves the map as it was; the next frame is predicted from
      // the state estimate across the gap.
      log().warn("fuse: frame {} skipped: {}", i, e.what());
      ++missing;
      continue;
    }
    stereo::DepthFrame depth;
    if (opt.depth == "ground-truth") {
      // The rendered depth with the sigma stereo would give it (sigma_z = z^2 sigma_d / (f B)),
      // so that bands and weights are those of a stereo frame: what fusion does with exact depth.
      if (f.depth_gt_m.empty()) fail(ErrorCategory::Input, "--depth ground-truth: frame {} of '{}' has no depth_gt image", i, opt.dataset.string());
      depth.depth_m = f.depth_gt_m.clone();
      depth.sigma_m = cv::Mat(depth.depth_m.size(), CV_32FC1);
      const double k = cfg.stereo.disparity_sigma_px / (K.fx * rig.baseline_m);
      for (int v = 0; v < depth.depth_m.rows; ++v)
        for (int u = 0; u < depth.depth_m.cols; ++u) {
          float& z = depth.depth_m.at<float>(v, u);
          if (!(z >= cfg.stereo.min_depth_m && z <= cfg.stereo.max_depth_m)) z = std::numeric_limits<float>::quiet_NaN();
          depth.sigma_m.at<float>(v, u) = z == z ? static_cast<float>(k * z * z) : std::numeric_limits<float>::quiet_NaN();
        }
    } else {
      ScopedTimer timer(pipe.profiler(), "stereo");
      cv::Mat disparity = matcher->compute(f.left, f.right);
      if (cfg.stereo.speckle_filter)
        stereo::removeSpeckles(disparity, cfg.stereo.speckleMinAreaPx(disparity.cols, disparity.rows), cfg.stereo.speckle_max_diff_px);
      if (cfg.stereo.subpixel_refinement) stereo::refineDisparity(f.left, f.right, disparity, stereo::subpixelOptions(cfg.stereo));
      depth = stereo::depthFromDisparity(disparity, rig, cfg.stereo, f.left, f.timestamp_s);
    }
    cv::Mat grown;
    if (opt.self_mask && !f.self_mask.empty() && cv::countNonZero(f.self_mask) > 0) {
      // The robot's own legs masked from the known body geometry (grown a little: SGM smears
      // disparity across their silhouettes), as the walking loop does.
      cv::dilate(f.self_mask, grown, grow);
      depth.depth_m.setTo(std::numeric_limits<float>::quiet_NaN(), grown);
      depth.sigma_m.setTo(std::numeric_limits<float>::quiet_NaN(), grown);
    }
    if (opt.depth == "stereo") maskStereoDepthEdges(cfg.fusion, K.fx * rig.baseline_m, depth);
    valid_px += cv::countNonZero(depth.depth_m == depth.depth_m);
    total_px += std::int64_t(depth.width()) * depth.height();
    cv::Mat intensity;
    if (load_intensity) f.left.convertTo(intensity, CV_32F, 1.0 / 255.0);
    fusion::FusionFrame frame = fusionFrameOf(K, depth, intensity, f.timestamp_s);
    if (opt.prior == "estimate") frame.T_world_camera_prior = f.T_world_left_estimate;
    else if (opt.prior == "ground-truth") frame.T_world_camera_prior = f.T_world_left_gt;
    if (poses.empty()) pipe.setInitialPose(opt.initial_pose == "ground-truth" ? f.T_world_left_gt : Eigen::Isometry3d::Identity());
    const fusion::FrameResult r = pipe.process(frame);
    tracked += r.tracking.status == fusion::TrackingStatus::Tracked;
    fallback += r.tracking.status == fusion::TrackingStatus::Fallback;
    skipped += !r.integrated;
    poses.push_back(r.tracking.T_world_camera);
    gt.push_back(f.T_world_left_gt);
    estimate.push_back(f.T_world_left_estimate);
    stamps.push_back(f.timestamp_s);
    if (!truth) continue;

    ScopedTimer timer(pipe.profiler(), "evaluation");
    const GridGeometry& g = truth->height.geometry;
    const bool is_raw = poses.size() - 1 == raw_index;
    const Eigen::Isometry3d T_cam_world = f.T_world_left_gt.inverse();
    if (!f.depth_gt_m.empty()) {
      // Visibility of the judged cells: in front of the rendered depth (the legs occlude), in
      // stereo range, and inside the fusion window.
      const Eigen::Isometry3d T_CW_world = r.tracking.T_world_camera * T_cam_world;
      const Eigen::Vector3d lo = pipe.volume().minCorner(), hi = pipe.volume().maxCorner();
      if (is_raw) raw_visible.assign(cells, 0);
      for (const std::size_t idx : labelled) {
        const Eigen::Vector2d xy = g.cellCenter(static_cast<int>(idx / g.cols), static_cast<int>(idx % g.cols));
        const Eigen::Vector3d p_world(xy.x(), xy.y(), truth->height.height.data()[idx]);
        const Eigen::Vector3d p = T_cam_world * p_world;
        if (!(p.z() > std::max(cfg.stereo.min_depth_m, cfg.fusion.min_depth_m)) || p.z() > std::min(cfg.stereo.max_depth_m, cfg.fusion.max_depth_m))
          continue;
        const auto uv = K.project(p);
        if (!uv || !K.inImage(*uv)) continue;
        // Left of min + num disparities the matcher has no right-image pixel to compare with.
        if (uv->x() < cfg.stereo.min_disparity_px + cfg.stereo.num_disparities_px) continue;
        const int u = std::clamp(static_cast<int>(std::lround(uv->x())), 0, K.width - 1);
        const int v = std::clamp(static_cast<int>(std::lround(uv->y())), 0, K.height - 1);
        const float z = f.depth_gt_m.at<float>(v, u);
        if (!(z == z) || p.z() > z + 0.01 + 0.005 * p.z()) continue;
        if (!grown.empty() && grown.at<std::uint8_t>(v, u)) continue;  // masked as the robot
        if (is_raw) raw_visible[idx] = 1;
        const Eigen::Vector3d q = T_CW_world * p_world;
        if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
        ++visible_frames[idx];
        // The weight an exact match would add (inverse variance of sigma_z = z^2 sigma_d / (f B)).
        const double sigma_z = p.z() * p.z() * cfg.stereo.disparity_sigma_px / (K.fx * rig.baseline_m);
        visible_weight[idx] += static_cast<float>(std::pow(cfg.fusion.weight_reference_sigma_m / sigma_z, 2));
      }
      if (!f.self_mask.empty())
        for (int v = 0; v < K.height; v += 2)
          for (int u = 0; u < K.width; u += 2) {
            const float z = f.depth_gt_m.at<float>(v, u);
            if (!f.self_mask.at<std::uint8_t>(v, u) || !(z == z)) continue;
            const Eigen::Vector3d p = f.T_world_left_gt * K.unproject(u, v, z);
            if (const auto cell = g.cellAt(p.x(), p.y())) leg_last_s[std::size_t(cell->x()) * g.cols + cell->y()] = f.timestamp_s;
          }
    }
    if (is_raw) {
      // Single-frame raw stereo (the paper's Fig. 4-5 baseline): mean height of the frame's
      // points per cell, placed with the true camera pose.
      raw_map = Heightmap::allocate(g, "world");
      GridLayer sum = GridLayer::Zero(g.rows, g.cols);
      GridCountLayer count = GridCountLayer::Zero(g.rows, g.cols);
      for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
          const float z = depth.depth_m.at<float>(v, u);
          if (!(z == z)) continue;
          const Eigen::Vector3d p = f.T_world_left_gt * K.unproject(u, v, z);
          if (const auto cell = g.cellAt(p.x(), p.y())) {
            sum(cell->x(), cell->y()) += static_cast<float>(p.z());
            ++count(cell->x(), cell->y());
          }
        }
      for (int rr = 0; rr < g.rows; ++rr)
        for (int cc = 0; cc < g.cols; ++cc)
          if (count(rr, cc) > 0) {
            raw_map.height(rr, cc) = sum(rr, cc) / count(rr, cc);
            raw_map.observations(rr, cc) = count(rr, cc);
          }
    }
    if (poses.size() % std::size_t(opt.eval_every) == 0 || i + opt.stride >= n) {
      // The map around the robot in the world frame: T_world_CW = T_world_cam (true) * T_CW_cam^-1,
      // i.e. judged relative to where the camera is, as a footstep planner uses it.
      const Eigen::Isometry3d T_world_CW = f.T_world_left_gt * r.tracking.T_world_camera.inverse();
      const Heightmap snap = pipe.heightmapIn(T_world_CW, g, "world");
      for (const std::size_t idx : labelled) {
        const int rr = static_cast<int>(idx / g.cols), cc = static_cast<int>(idx % g.cols);
        if (!snap.known(rr, cc)) continue;
        // Dynamic objects: cells a leg stood over, at least leg_clear_s ago.
        if (leg_last_s[idx] > -INFINITY && leg_last_s[idx] <= f.timestamp_s - opt.leg_clear_s) {
          const double e = std::abs(snap.height(rr, cc) - truth->height.height(rr, cc));
          ++leg_checked;
          leg_off += e > 0.02;
          leg_max_m = std::max(leg_max_m, e);
        }
      }
      for (int rr = 0; rr < g.rows; ++rr)
        for (int cc = 0; cc < g.cols; ++cc)
          if (snap.known(rr, cc)) {
            course_map.height(rr, cc) = snap.height(rr, cc);
            course_map.variance(rr, cc) = snap.variance(rr, cc);
            course_map.observations(rr, cc) = snap.observations(rr, cc);
            course_map.normal_x(rr, cc) = snap.normal_x(rr, cc);
            course_map.normal_y(rr, cc) = snap.normal_y(rr, cc);
            course_map.normal_z(rr, cc) = snap.normal_z(rr, cc);
          }
    }
  }
  progress.finish();
  if (poses.empty()) fail(ErrorCategory::Input, "no frame of '{}' could be read", opt.dataset.string());

  Json metrics;
  metrics["dataset"] = opt.dataset.string();
  metrics["format"] = "footfall-stereo-sequence";
  metrics["course"] = info.course;
  metrics["frames"] = poses.size();
  metrics["frames_missing"] = missing;
  metrics["tracking_mode"] = cfg.fusion.tracking.mode;
  metrics["prior"] = opt.prior;
  metrics["self_mask"] = opt.self_mask;
  metrics["frames_tracked"] = tracked;
  metrics["frames_fallback"] = fallback;
  metrics["frames_skipped"] = skipped;
  metrics["voxel_size_m"] = cfg.fusion.voxel_size_m;
  metrics["volume_memory_mb"] = pipe.volume().memoryBytes() / 1e6;
  metrics["stereo_valid_fraction"] = total_px > 0 ? static_cast<double>(valid_px) / static_cast<double>(total_px) : 0.0;
  if (opt.initial_pose == "ground-truth") {
    const Json fused = ateJson(poses, gt), prior = ateJson(estimate, gt);
    metrics["ate_rmse_m"] = fused["rmse"];
    metrics["ate_aligned_rmse_m"] = fused.value("aligned_rmse", 0.0);
    metrics["ate_m"] = fused;
    metrics["prior_ate_rmse_m"] = prior["rmse"];
    metrics["prior_ate_m"] = prior;
    const double p = prior["rmse"].get<double>();
    if (p > 0) metrics["ate_ratio"] = fused["rmse"].get<double>() / p;
  }
  if (truth) {
    // Judged cells: block tops (and floor) more than 2 cm from an edge. Coverage is counted over
    // the visible ones: seen (in both cameras, in range, inside the window, not behind the
    // robot's mask) in at least min_observations frames whose exact stereo measurements would
    // add up to min_weight, i.e. cells whose ideal observations pass the map's own gates.
    std::vector<std::uint8_t> visible(cells, 0);
    for (std::size_t i = 0; i < cells; ++i)
      visible[i] = visible_frames[i] >= cfg.fusion.min_observations && visible_weight[i] >= cfg.fusion.min_weight;
    metrics["height_error_m"] = labelledErrors(course_map, *truth, kCellTop, visible);
    metrics["floor_height_error_m"] = labelledErrors(course_map, *truth, kCellFloor, visible);
    if (raw_map.geometry.rows > 0) {
      Json raw = labelledErrors(raw_map, *truth, kCellTop, raw_visible);
      raw["frame"] = raw_index;
      metrics["raw_stereo_height_error_m"] = raw;
    }
    {
      ScopedTimer timer(pipe.profiler(), "lidar");
      // One sweep of the spinning laser from the first camera position, level with the course
      // heading (as `footfall sim lidar`).
      const Eigen::Vector3d c = gt.front().translation();
      const Eigen::Isometry3d T_world_sensor = poseFromXYYaw(c.x(), c.y(), world->course().start_yaw_rad, c.z());
      const auto points = sim::simulateLidarSweep(world->staticScene(), T_world_sensor, cfg.sim.lidar, cfg.sim.seed);
      const Eigen::Vector4d e = world->course().extent;
      const Heightmap lidar = sim::lidarHeightmap(points, GridGeometry::covering(e[0], e[1], e[2], e[3], cfg.sim.lidar.heightmap_resolution_m),
                                                  cfg.sim.lidar.hole_fill_iterations);
      Json lj = labelledErrors(lidar, *truth, kCellTop, visible);
      lj["resolution_m"] = cfg.sim.lidar.heightmap_resolution_m;
      metrics["lidar_height_error_m"] = lj;
    }
    metrics["legs"] = {{"clear_after_s", opt.leg_clear_s},
                       {"cells_checked", leg_checked},
                       {"cells_off_2cm", leg_off},
                       {"max_abs_error_m", leg_max_m}};
    // Every judged cell of the final course map (floor and tops): cells off by more than 2 cm.
    std::size_t off = 0, judged = 0;
    for (const std::size_t idx : labelled) {
      const int rr = static_cast<int>(idx / course_map.geometry.cols), cc = static_cast<int>(idx % course_map.geometry.cols);
      if (!course_map.known(rr, cc)) continue;
      ++judged;
      off += std::abs(course_map.height(rr, cc) - truth->height.height(rr, cc)) > 0.02;
    }
    metrics["cells_off_2cm"] = {{"cells", judged}, {"off", off}};
    io::writeHeightmap(opt.out / "course_heightmap.yaml", course_map);
    // Error picture of the judged cells (x right, y up): green |e| <= 5 mm, yellow <= 15 mm,
    // red beyond; blue = visible but unknown; dark grey = other known cells.
    const GridGeometry& g = course_map.geometry;
    cv::Mat img(g.rows, g.cols, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int rr = 0; rr < g.rows; ++rr)
      for (int cc = 0; cc < g.cols; ++cc) {
        const std::size_t idx = std::size_t(rr) * g.cols + cc;
        cv::Vec3b& px = img.at<cv::Vec3b>(g.rows - 1 - rr, cc);
        if (truth->label[idx] == kCellOther || !truth->height.known(rr, cc)) {
          if (course_map.known(rr, cc)) px = cv::Vec3b(60, 60, 60);
          continue;
        }
        if (!course_map.known(rr, cc)) {
          if (visible[idx]) px = cv::Vec3b(255, 0, 0);
          continue;
        }
        const double e = std::abs(course_map.height(rr, cc) - truth->height.height(rr, cc));
        px = e <= 0.005 ? cv::Vec3b(0, 200, 0) : e <= 0.015 ? cv::Vec3b(0, 220, 255) : cv::Vec3b(0, 0, 255);
      }
    if (!cv::imwrite((opt.out / "course_error.png").string(), img)) fail(ErrorCategory::Io, "cannot write course_error.png");
  }

  writeFuseOutputs(opt, cfg, pipe, stamps, poses, metrics);
  std::cout << fmt::format("fused {} frames ({} tracked, {} fallback, {} skipped, {} missing)", poses.size(), tracked, fallback, skipped, missing);
  if (metrics.contains("ate_rmse_m"))
    std::cout << fmt::format(", ATE RMSE {:.4f} m (state estimate {:.4f} m)", metrics["ate_rmse_m"].get<double>(),
                             metrics["prior_ate_rmse_m"].get<double>());
  if (metrics.contains("height_error_m")) {
    const Json& h = metrics["height_error_m"];
    std::cout << fmt::format(", block tops: mean {:.4f} std {:.4f} p95 {:.4f} m, coverage {:.1f}%", h["mean"].get<double>(),
                             h["std"].get<double>(), h["p95"].get<double>(), 100 * h["coverage"].get<double>());
  }
  std::cout << "\n";
  return 0;
}

/// EuRoC MAV (raw VI-Sensor stereo, mav0 layout): each pair rectified and matched by the stereo
/// pipeline, its depth edges masked as for the simulator's pairs, fused with visual tracking (no
/// state estimate). The map is gravity-aligned when the first fused frame has a ground-truth pose
/// (the Vicon/Leica world is z-up); ATE over the frames with one (within 5 ms).
int runFuseEuroc(const FuseOptions& opt, const Config& cfg, const fs::path& mav0) {
  const std::vector<io::EurocStereoFrame> frames = io::readEurocStereoFrames(mav0);
  if (frames.empty()) fail(ErrorCategory::Input, "EuRoC folder '{}' has no stereo pairs (cam0 and cam1 with equal timestamps)", mav0.string());
  const stereo::StereoCalibration calib = stereo::readCalibration(mav0.string(), stereo::CalibrationFormat::Euroc);
  const Eigen::Isometry3d T_body_cam0 = stereo::readEurocBodyFromSensor(mav0 / "cam0" / "sensor.yaml");
  stereo::StereoPipeline stereo_pipe(cfg.stereo, calib);
  const PinholeCamera K = stereo_pipe.rig().left;
  Eigen::Isometry3d T_cam0_rect = Eigen::Isometry3d::Identity();  // x_rect = R_rect_left x_cam0
  T_cam0_rect.linear() = stereo_pipe.rectifier().R_rect_left().transpose();

  std::vector<std::pair<double, Eigen::Isometry3d>> gt_body;
  std::string gt_source;
  if (!opt.ground_truth.empty()) {
    gt_body = io::readTumTrajectory(opt.ground_truth);
    gt_source = opt.ground_truth.string();
  } else if (const fs::path csv = mav0 / "state_groundtruth_estimate0" / "data.csv"; fs::is_regular_file(csv)) {
    gt_body = io::readEurocGroundTruthCsv(csv);
    gt_source = csv.string();
  }
  std::sort(gt_body.begin(), gt_body.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  auto gtAt = [&](double t_s) -> std::optional<Eigen::Isometry3d> {
    auto it = std::lower_bound(gt_body.begin(), gt_body.end(), t_s, [](const auto& p, double t) { return p.first < t; });
    const std::pair<double, Eigen::Isometry3d>* best = nullptr;
    if (it != gt_body.end()) best = &*it;
    if (it != gt_body.begin() && (!best || t_s - std::prev(it)->first < best->first - t_s)) best = &*std::prev(it);
    if (!best || std::abs(best->first - t_s) > 0.005) return std::nullopt;
    return best->second * T_body_cam0 * T_cam0_rect;
  };
  // The first fused frame: the first with a ground-truth pose when the map is to start there.
  std::size_t first = 0;
  if (opt.initial_pose == "ground-truth" && !gt_body.empty()) {
    while (first < frames.size() && !gtAt(static_cast<double>(frames[first].timestamp_ns) * 1e-9)) ++first;
    if (first == frames.size()) fail(ErrorCategory::Input, "ground truth '{}' has no pose within 5 ms of any EuRoC frame", gt_source);
    if (first > 0) log().info("fuse: the ground truth starts at frame {}; the {} frames before it are not fused", first, first);
  } else if (opt.initial_pose == "ground-truth") {
    log().warn("fuse: EuRoC folder '{}' has no ground truth (pass --ground-truth FILE): the map is in the first camera's frame, not gravity-aligned",
               mav0.string());
  }
  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", opt.out.string(), ec.message());

  fusion::FusionPipeline pipe(cfg.fusion);
  std::size_t last = frames.size();
  if (opt.max_frames > 0) last = std::min(last, first + std::size_t(opt.max_frames) * opt.stride);
  std::vector<Eigen::Isometry3d> poses, est_with_gt, gt_matched;
  std::vector<double> stamps;
  int tracked = 0, fallback = 0, skipped = 0, missing = 0;
  std::int64_t valid_px = 0, total_px = 0;
  const double f_times_b = K.fx * stereo_pipe.rig().baseline_m;
  ProgressBar progress("fuse", (last - first + opt.stride - 1) / opt.stride);
  for (std::size_t i = first; i < last; i += opt.stride) {
    progress.advance();
    const io::EurocStereoFrame& fr = frames[i];
    const double t_s = static_cast<double>(fr.timestamp_ns) * 1e-9;
    const cv::Mat left = cv::imread(fr.left.string(), cv::IMREAD_GRAYSCALE), right = cv::imread(fr.right.string(), cv::IMREAD_GRAYSCALE);
    if (left.empty() || right.empty()) {
      log().warn("fuse: frame {} skipped: cannot read '{}'", i, (left.empty() ? fr.left : fr.right).string());
      ++missing;
      continue;
    }
    stereo::StereoPipeline::Result res;
    {
      ScopedTimer timer(pipe.profiler(), "stereo");
      res = stereo_pipe.process(left, right, t_s);
    }
    stereo::DepthFrame& depth = res.depth;
    maskStereoDepthEdges(cfg.fusion, f_times_b, depth);
    valid_px += cv::countNonZero(depth.depth_m == depth.depth_m);
    total_px += std::int64_t(depth.width()) * depth.height();
    cv::Mat intensity;
    if (cfg.fusion.tracking.photometric_weight > 0) res.left_rect.convertTo(intensity, CV_32F, 1.0 / 255.0);
    fusion::FusionFrame frame = fusionFrameOf(K, depth, intensity, t_s);
    const std::optional<Eigen::Isometry3d> gt = gtAt(t_s);
    if (opt.use_gt_prior && gt) frame.T_world_camera_prior = *gt;
    if (poses.empty()) pipe.setInitialPose(opt.initial_pose == "ground-truth" && gt ? *gt : Eigen::Isometry3d::Identity());
    const fusion::FrameResult r = pipe.process(frame);
    tracked += r.tracking.status == fusion::TrackingStatus::Tracked;
    fallback += r.tracking.status == fusion::TrackingStatus::Fallback;
    skipped += !r.integrated;
    poses.push_back(r.tracking.T_world_camera);
    stamps.push_back(t_s);
    if (gt) {
      est_with_gt.push_back(r.tracking.T_world_camera);
      gt_matched.push_back(*gt);
    }
  }
  progress.finish();
  if (poses.empty()) fail(ErrorCategory::Input, "EuRoC folder '{}': no frame could be read", mav0.string());

  Json metrics;
  metrics["dataset"] = opt.dataset.string();
  metrics["format"] = "euroc";
  metrics["frames"] = poses.size();
  metrics["first_frame"] = first;
  metrics["tracking_mode"] = cfg.fusion.tracking.mode;
  metrics["frames_tracked"] = tracked;
  metrics["frames_fallback"] = fallback;
  metrics["frames_skipped"] = skipped;
  metrics["frames_missing"] = missing;
  metrics["valid_depth_fraction"] = total_px > 0 ? static_cast<double>(valid_px) / static_cast<double>(total_px) : 0.0;
  metrics["volume_memory_mb"] = pipe.volume().memoryBytes() / 1e6;
  if (!gt_source.empty()) {
    metrics["ground_truth"] = gt_source;
    metrics["frames_with_ground_truth"] = gt_matched.size();
  }
  if (opt.initial_pose == "ground-truth" && gt_matched.size() >= 2) {
    addAteMetrics(est_with_gt, gt_matched, metrics);  // over the frames with a ground-truth pose
  }
  const Heightmap map = writeFuseOutputs(opt, cfg, pipe, stamps, poses, metrics);
  std::cout << fmt::format("fused {} EuRoC frames from frame {} ({} tracked, {} fallback, {} skipped, {} missing), valid depth {:.0f}%", poses.size(),
                           first, tracked, fallback, skipped, missing, 100.0 * metrics["valid_depth_fraction"].get<double>());
  if (metrics.contains("ate_rmse_m")) std::cout << fmt::format(", ATE RMSE {:.4f} m", metrics["ate_rmse_m"].get<double>());
  std::cout << fmt::format(", heightmap coverage {:.0f}%\n", 100.0 * map.coverage());
  return 0;
}

int runFuse(const FuseOptions& opt, const Config& cfg) {
  if (opt.out.empty()) fail(ErrorCategory::Input, "--out is required");
  if (opt.stride < 1) fail(ErrorCategory::Input, "--stride must be >= 1, got {}", opt.stride);
  std::error_code ec;
  if (!fs::exists(opt.dataset, ec)) fail(ErrorCategory::Input, "data set '{}' does not exist", opt.dataset.string());
  if (fs::is_regular_file(opt.dataset / "dataset.yaml", ec)) return runFuseStereo(opt, cfg);
  if (fs::is_regular_file(opt.dataset / "mav0" / "cam0" / "data.csv", ec)) return runFuseEuroc(opt, cfg, opt.dataset / "mav0");
  if (fs::is_regular_file(opt.dataset / "cam0" / "data.csv", ec)) return runFuseEuroc(opt, cfg, opt.dataset);
  bool is_seven = false;
  if (fs::is_directory(opt.dataset, ec))
    for (const auto& e : fs::directory_iterator(opt.dataset, ec))
      if (e.path().filename().string().ends_with(".depth.png")) {
        is_seven = true;
        break;
      }
  if (!is_seven)
    fail(ErrorCategory::Input,
         "'{}' is not a data set 'fuse' can read (supported: footfall stereo sequences with dataset.yaml, 7-Scenes "
         "RGB-D folders with frame-NNNNNN.depth.png + pose.txt, EuRoC MAV folders with mav0/cam0 and mav0/cam1)",
         opt.dataset.string());
  const io::SevenScenesSequence seq = io::openSevenScenes(opt.dataset);
  fs::create_directories(opt.out, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", opt.out.string(), ec.message());

  fusion::FusionPipeline pipe(cfg.fusion);
  std::size_t n = seq.frame_ids.size();
  if (opt.max_frames > 0) n = std::min<std::size_t>(n, std::size_t(opt.max_frames) * opt.stride);
  std::vector<Eigen::Isometry3d> poses, gt;
  std::vector<double> stamps, consistency_m;
  std::vector<io::SevenScenesFrame> consistency_frames;
  std::vector<Eigen::Isometry3d> consistency_poses;
  int tracked = 0, fallback = 0, skipped = 0, missing_gt = 0;
  const bool load_intensity = cfg.fusion.tracking.photometric_weight > 0;
  ProgressBar progress("fuse", (n + opt.stride - 1) / opt.stride);
  for (std::size_t i = 0; i < n; i += opt.stride) {
    io::SevenScenesFrame f = io::readSevenScenesFrame(seq, i, load_intensity);
    const cv::Mat sigma = io::kinectDepthSigma(f.depth_m);
    fusion::FusionFrame frame;
    frame.camera = seq.camera;
    frame.depth_m = {f.depth_m.ptr<float>(), f.depth_m.cols, f.depth_m.rows, static_cast<std::ptrdiff_t>(f.depth_m.step1())};
    frame.sigma_m = {sigma.ptr<float>(), sigma.cols, sigma.rows, static_cast<std::ptrdiff_t>(sigma.step1())};
    if (!f.intensity.empty())
      frame.intensity = {f.intensity.ptr<float>(), f.intensity.cols, f.intensity.rows, static_cast<std::ptrdiff_t>(f.intensity.step1())};
    frame.timestamp_s = f.timestamp_s;
    if (opt.use_gt_prior && f.has_pose) frame.T_world_camera_prior = f.T_world_camera;
    if (poses.empty()) {
      if (opt.initial_pose == "ground-truth" && f.has_pose) pipe.setInitialPose(f.T_world_camera);
      else pipe.setInitialPose(Eigen::Isometry3d::Identity());
    }
    const fusion::FrameResult r = pipe.process(frame);
    tracked += r.tracking.status == fusion::TrackingStatus::Tracked;
    fallback += r.tracking.status == fusion::TrackingStatus::Fallback;
    skipped += !r.integrated;
    poses.push_back(r.tracking.T_world_camera);
    stamps.push_back(f.timestamp_s);
    if (f.has_pose) gt.push_back(f.T_world_camera);
    else ++missing_gt;
    if (opt.consistency_every > 0 && (poses.size() - 1) % opt.consistency_every == 0) {
      f.intensity.release();
      consistency_frames.push_back(std::move(f));
      consistency_poses.push_back(r.tracking.T_world_camera);
    }
    progress.advance();
  }
  progress.finish();

  Json metrics;
  metrics["dataset"] = opt.dataset.string();
  metrics["format"] = "7scenes";
  metrics["frames"] = poses.size();
  metrics["tracking_mode"] = cfg.fusion.tracking.mode;
  metrics["frames_tracked"] = tracked;
  metrics["frames_fallback"] = fallback;
  metrics["frames_skipped"] = skipped;
  metrics["voxel_size_m"] = cfg.fusion.voxel_size_m;
  metrics["volume_memory_mb"] = pipe.volume().memoryBytes() / 1e6;
  if (missing_gt == 0 && !gt.empty() && opt.initial_pose == "ground-truth") {
    // ate_rmse_m shares the first pose; ate_aligned_rmse_m is the TUM RGB-D benchmark's ATE
    // (RMSE after a rigid alignment of the whole trajectory).
    addAteMetrics(poses, gt, metrics);
  }

  // Surface consistency: distance of each sampled frame's depth points to the fused surface
  // (point-to-plane against the final model raycast from that frame's tracked pose).
  {
    ScopedTimer timer(pipe.profiler(), "consistency");
    fusion::RaycastImages rc;
    for (std::size_t k = 0; k < consistency_frames.size(); ++k) {
      const auto& f = consistency_frames[k];
      pipe.render(seq.camera, consistency_poses[k], rc);
      for (int v = 0; v < seq.camera.height; v += 2)
        for (int u = 0; u < seq.camera.width; u += 2) {
          const float d = f.depth_m.at<float>(v, u);
          const std::size_t i = std::size_t(v) * seq.camera.width + u;
          if (!(d == d) || !rc.valid(u, v)) continue;
          const Eigen::Vector3d p = consistency_poses[k] * seq.camera.unproject(u, v, d);
          const double dist = std::abs(rc.normal_world[i].cast<double>().dot(p - rc.vertex_world[i].cast<double>()));
          if (dist < 0.1) consistency_m.push_back(dist);  // beyond 10 cm: not the same surface
        }
    }
    metrics["surface_distance_m"] = statsJson(consistency_m);
    metrics["surface_distance_frames"] = consistency_frames.size();
  }

  writeFuseOutputs(opt, cfg, pipe, stamps, poses, metrics);
  std::cout << fmt::format("fused {} frames ({} tracked, {} fallback, {} skipped)", poses.size(), tracked, fallback, skipped);
  if (metrics.contains("ate_rmse_m")) std::cout << fmt::format(", ATE RMSE {:.4f} m", metrics["ate_rmse_m"].get<double>());
  if (metrics.contains("ate_aligned_rmse_m")) std::cout << fmt::format(" ({:.4f} m aligned)", metrics["ate_aligned_rmse_m"].get<double>());
  if (!consistency_m.empty()) std::cout << fmt::format(", surface distance mean {:.4f} m", metrics["surface_distance_m"]["mean"].get<double>());
  std::cout << "\n";
  return 0;
}

void registerBenchFusion(CLI::App& app, Context& context) {
  struct Args {
    std::string json;
    int frames = 30, threads = 2;
    bool footfall_only = false;
  };
  auto a = std::make_shared<Args>();
  auto& bench = commandGroup(app, "bench", "benchmarks");
  auto* cmd = bench.add_subcommand("fusion", "TSDF fusion of 512x512 frames at 1 cm: footfall vs Open3D VoxelBlockGrid (time, height error)");
  cmd->add_option("--json", a->json, "write footfall_ms_p50, open3d_ms_p50, speedup, *_height_rmse_m (+ per-stage details)");
  cmd->add_option("--frames", a->frames, "frames of the walking sequence")->default_str("30")->check(CLI::Range(2, 1000));
  cmd->add_option("--threads", a->threads, "worker threads of both pipelines")->default_str("2")->check(CLI::Range(1, 64));
  cmd->add_flag("--footfall-only", a->footfall_only, "skip the Open3D peer even when it is built");
  cmd->callback([&context, a] {
    context.action = [a] {
      const fs::path peer = a->footfall_only ? fs::path{} : peerBenchExecutable("bench_fusion_open3d");
      if (!peer.empty()) {
        // The peer executable runs both pipelines on the same frames (Open3D stays out of the
        // library and the CLI).
        std::vector<std::string> args{"--frames", std::to_string(a->frames), "--threads", std::to_string(a->threads)};
        if (!a->json.empty()) args.insert(args.end(), {"--json", a->json});
        return runPeerBench(peer, args);
      }
      if (!a->footfall_only)
        log().warn("bench fusion: the Open3D peer (bench/bench_fusion_open3d) is not built (libopen3d-dev); footfall only");
      fusion::FusionBenchOptions o;
      o.frames = a->frames;
      o.threads = a->threads;
      const auto scene = fusion::fusionBenchScene(o);
      const auto ours = fusion::benchFootfallFusion(scene, o);
      const Json j = fusion::fusionBenchJson(o, ours);
      if (!a->json.empty()) writeJsonFile(a->json, j);
      std::cout << j.dump(2) << "\n";
      return 0;
    };
  });
}

}  // namespace

void registerFuseCommands(CLI::App& app, Context& context) {
  registerBenchFusion(app, context);
  auto* fuse = app.add_subcommand("fuse", "fuse a stereo sequence (footfall sim render), an RGB-D sequence (7-Scenes layout) or EuRoC MAV stereo into the rolling TSDF; writes heightmap, mesh, trajectory, metrics");
  auto opt = std::make_shared<FuseOptions>();
  auto sources = std::make_shared<ConfigSources>();
  sources->robot = "atlas";
  fuse->add_option("dataset", opt->dataset, "data set folder")->required();
  fuse->add_option("--out", opt->out, "output folder")->required();
  fuse->add_option("--frames", opt->max_frames, "fuse at most this many frames (0 = all)");
  fuse->add_option("--stride", opt->stride, "use every n-th frame");
  fuse->add_option("--consistency-every", opt->consistency_every, "measure surface consistency on every n-th fused frame (0 = off)");
  fuse->add_option("--initial-pose", opt->initial_pose, "first camera pose: ground-truth (from the data set) or identity")
      ->check(CLI::IsMember({"ground-truth", "identity"}));
  fuse->add_flag("--gt-prior", opt->use_gt_prior, "feed the data set poses as the state-estimator prior (tests fused/kinematic modes)");
  fuse->add_flag("--no-mesh", opt->no_mesh, "skip mesh.ply");
  fuse->add_option("--ground-truth", opt->ground_truth,
                   "EuRoC: body poses in TUM format (t x y z qx qy qz qw); default mav0/state_groundtruth_estimate0/data.csv");
  fuse->add_option("--prior", opt->prior, "stereo sequences: the tracking prior: the recorded state estimate, ground truth or none")
      ->check(CLI::IsMember({"estimate", "ground-truth", "none"}));
  fuse->add_option("--depth", opt->depth,
                   "stereo sequences: depth from the stereo pair, or the rendered ground-truth depth with stereo's sigma (separates stereo errors from fusion's)")
      ->check(CLI::IsMember({"stereo", "ground-truth"}));
  fuse->add_flag("--self-mask,!--no-self-mask", opt->self_mask, "stereo sequences: mask the robot's own legs before fusion (default on)");
  fuse->add_option("--eval-every", opt->eval_every, "stereo sequences: judge the map against ground truth every n fused frames")
      ->check(CLI::Range(1, 100000));
  fuse->add_option("--raw-frame", opt->raw_frame, "stereo sequences: fused frame index of the single-frame raw stereo baseline (default: middle)");
  fuse->add_option("--leg-clear", opt->leg_clear_s, "stereo sequences: legs are checked this long after they left a cell (s)");
  addConfigOptions(*fuse, *sources);
  fuse->callback([&context, opt, sources] {
    context.action = [opt, sources] {
      const Config cfg = loadConfig(*sources);
      return runFuse(*opt, cfg);
    };
  });
}

}  // namespace footfall::cli
