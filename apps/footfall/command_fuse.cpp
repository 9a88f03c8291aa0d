// footfall fuse DATASET --out DIR: fuse an RGB-D sequence into the rolling TSDF, track the
// camera, and write the heightmap, mesh, trajectory and metrics.

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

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
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/seven_scenes.hpp"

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

int runFuse(const FuseOptions& opt, const Config& cfg) {
  if (opt.out.empty()) fail(ErrorCategory::Input, "--out is required");
  if (opt.stride < 1) fail(ErrorCategory::Input, "--stride must be >= 1, got {}", opt.stride);
  std::error_code ec;
  if (!fs::exists(opt.dataset, ec)) fail(ErrorCategory::Input, "data set '{}' does not exist", opt.dataset.string());
  bool is_seven = false;
  if (fs::is_directory(opt.dataset, ec))
    for (const auto& e : fs::directory_iterator(opt.dataset, ec))
      if (e.path().filename().string().ends_with(".depth.png")) {
        is_seven = true;
        break;
      }
  if (!is_seven)
    fail(ErrorCategory::Input,
         "'{}' is not a data set 'fuse' can read (supported: 7-Scenes RGB-D folders with frame-NNNNNN.depth.png + pose.txt)",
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
    std::vector<double> err;
    for (std::size_t i = 0; i < poses.size(); ++i) err.push_back(translationDistance(poses[i], gt[i]));
    const Json s = statsJson(err);
    metrics["ate_rmse_m"] = s["rmse"];
    metrics["ate_m"] = s;
    if (poses.size() >= 3) {
      // The TUM RGB-D benchmark's ATE: RMSE after the rigid alignment (Horn / Umeyama) of the
      // whole trajectory to the data set poses; ate_rmse_m above only shares the first pose.
      Eigen::Matrix3Xd est(3, poses.size()), ref(3, poses.size());
      for (std::size_t i = 0; i < poses.size(); ++i) {
        est.col(i) = poses[i].translation();
        ref.col(i) = gt[i].translation();
      }
      const Eigen::Matrix4d A = Eigen::umeyama(est, ref, false);
      double sq = 0;
      for (std::size_t i = 0; i < poses.size(); ++i)
        sq += ((A.topLeftCorner<3, 3>() * est.col(i) + A.topRightCorner<3, 1>()) - ref.col(i)).squaredNorm();
      metrics["ate_aligned_rmse_m"] = std::sqrt(sq / poses.size());
    }
    std::vector<double> rot;
    for (std::size_t i = 0; i < poses.size(); ++i) rot.push_back(rotationDistance(poses[i], gt[i]) * 180 / M_PI);
    metrics["rotation_error_deg"] = statsJson(rot);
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

  const Heightmap map = pipe.heightmap();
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
  auto* fuse = app.add_subcommand("fuse", "fuse an RGB-D sequence (7-Scenes layout) into the rolling TSDF; writes heightmap, mesh, trajectory, metrics");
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
  addConfigOptions(*fuse, *sources);
  fuse->callback([&context, opt, sources] {
    context.action = [opt, sources] {
      const Config cfg = loadConfig(*sources);
      return runFuse(*opt, cfg);
    };
  });
}

}  // namespace footfall::cli
