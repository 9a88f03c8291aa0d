// footfall stereo {match, eval, eval-middlebury, calibrate, rectify} and footfall bench stereo.

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/log.hpp"
#include "footfall/io/stereo_dataset.hpp"
#include "footfall/stereo/benchmark.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/chessboard.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/evaluation.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/speckle.hpp"

namespace footfall::cli {
namespace {

namespace fs = std::filesystem;
using stereo::StereoConfig;

cv::Mat readGray(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail(ErrorCategory::Input, "{} image '{}' does not exist", what, file.string());
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) fail(ErrorCategory::Input, "{} image '{}' is not a readable image", what, file.string());
  return image;
}

void writeImage(const fs::path& file, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(file.string(), image);
  } catch (const cv::Exception& e) {
    fail(ErrorCategory::Io, "cannot write '{}': {}", file.string(), e.what());
  }
  if (!ok) fail(ErrorCategory::Io, "cannot write '{}'", file.string());
}

/// Ground-truth disparity: PFM (inf = unknown) or an 8/16-bit PNG divided by `scale` (0 = unknown).
cv::Mat readGroundTruth(const fs::path& file, double scale) {
  if (!(scale > 0)) fail(ErrorCategory::Input, "--gt-scale must be positive, got {}", scale);
  cv::Mat gt;
  if (file.extension() == ".pfm") {
    gt = io::readPfm(file);
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) fail(ErrorCategory::Input, "ground truth '{}' does not exist", file.string());
    const cv::Mat raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (raw.empty() || raw.channels() != 1)
      fail(ErrorCategory::Input, "ground truth '{}' must be a single-channel PNG or a PFM", file.string());
    raw.convertTo(gt, CV_32F);
    gt.setTo(std::numeric_limits<float>::quiet_NaN(), raw == 0);
  }
  if (scale != 1.0) gt /= scale;
  return gt;
}

cv::Mat readMask(const fs::path& file, cv::Size expected) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail(ErrorCategory::Input, "mask '{}' does not exist", file.string());
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) fail(ErrorCategory::Input, "mask '{}' is not a readable image", file.string());
  if (m.size() != expected)
    fail(ErrorCategory::Input, "mask '{}' is {} x {}, the ground truth {} x {}", file.string(), m.cols, m.rows, expected.width,
         expected.height);
  return m;
}

int roundUp16(int n) { return (n + 15) / 16 * 16; }

/// Matches one rectified pair with the configured matcher (+ speckle filter, sub-pixel refinement).
cv::Mat matchRectified(const StereoConfig& cfg, const cv::Mat& left, const cv::Mat& right, stereo::SpeckleStats* stats = nullptr) {
  cv::Mat d = stereo::makeMatcher(cfg)->compute(left, right);
  if (cfg.speckle_filter) {
    const auto s = stereo::removeSpeckles(d, cfg.speckleMinAreaPx(d.cols, d.rows), cfg.speckle_max_diff_px);
    if (stats) *stats = s;
  }
  if (cfg.subpixel_refinement)
    stereo::refineDisparity(stereo::toGray8(left, "left image"), stereo::toGray8(right, "right image"), d, stereo::subpixelOptions(cfg));
  return d;
}

std::string statsLine(const char* region, const stereo::DisparityErrorStats& s) {
  return fmt::format("{:<7} bad-0.5 {:6.2f}%  bad-1 {:6.2f}%  bad-2 {:6.2f}%  bad-4 {:6.2f}%  invalid {:6.2f}%  total-bad-2 {:6.2f}%  "
                     "avg {:.3f} px  rms {:.3f} px  ({} px)",
                     region, s.bad_0_5, s.bad_1, s.bad_2, s.bad_4, s.invalid, s.total_bad_2, s.avg_err, s.rms_err, s.num_pixels);
}

/// Calibration from --calib: any stereo::readCalibration source, or a Middlebury calib.txt.
stereo::StereoCalibration loadCalibration(const std::string& source, const std::string& format) {
  if (format == "middlebury" || (format == "auto" && fs::path(source).filename() == "calib.txt")) {
    const io::MiddleburyCalib m = io::readMiddleburyCalib(source);
    stereo::StereoCalibration c;
    c.left.width = c.right.width = m.width;
    c.left.height = c.right.height = m.height;
    c.left.K = m.cam0;
    c.right.K = m.cam1;
    c.T_right_left.translation() = Eigen::Vector3d(-m.baseline_mm / 1000.0, 0, 0);
    return c;
  }
  return stereo::readCalibration(source, stereo::calibrationFormatFromName(format));
}

void registerMatch(CLI::App& group, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string left, right, calib, out, calib_format = "auto";
    bool fit_plane = false;
    double plane_rows_from = 0.0;
    double timestamp_s = 0;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("match", "rectify and match one stereo pair: disparity, depth and a colour rendering");
  cmd->add_option("--left", a->left, "left image")->required();
  cmd->add_option("--right", a->right, "right image")->required();
  cmd->add_option("--calib", a->calib, "calibration: OpenCV/Kalibr/dataset YAML, left.yaml,right.yaml (ROS), EuRoC mav0 folder, Middlebury calib.txt")
      ->required();
  cmd->add_option("--calib-format", a->calib_format, "auto, opencv, ros, kalibr, dataset, euroc, middlebury")->default_str("auto");
  cmd->add_option("--out", a->out, "output folder (disparity.png = 16*d, depth.tiff, disparity_color.png)")->required();
  cmd->add_flag("--fit-plane", a->fit_plane, "fit the dominant plane to the depth and print its residual");
  cmd->add_option("--plane-rows-from", a->plane_rows_from, "fit the plane only below this fraction of the image height (0-1)")
      ->default_str("0");
  cmd->add_option("--timestamp", a->timestamp_s, "timestamp of the pair in seconds");
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadConfig(a->sources);
      const auto calib = loadCalibration(a->calib, a->calib_format);
      const cv::Mat left = readGray(a->left, "left"), right = readGray(a->right, "right");
      stereo::StereoPipeline pipeline(cfg.stereo, calib);
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = pipeline.process(left, right, a->timestamp_s);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const fs::path out = a->out;
      std::error_code ec;
      fs::create_directories(out, ec);
      if (ec) fail(ErrorCategory::Io, "cannot create '{}': {}", out.string(), ec.message());
      writeImage(out / "disparity.png", stereo::disparityToFixed16(r.disparity));
      writeImage(out / "depth.tiff", r.depth.depth_m);
      writeImage(out / "disparity_color.png",
                 stereo::colorizeDisparity(r.disparity, cfg.stereo.min_disparity_px + cfg.stereo.num_disparities_px));
      const auto& rig = pipeline.rig();
      const double n = static_cast<double>(r.disparity.total());
      std::cout << fmt::format("rig: {} x {}  fx {:.3f}  cx {:.2f}  cy {:.2f}  baseline {:.4f} m{}\n", rig.left.width, rig.left.height,
                               rig.left.fx, rig.left.cx, rig.left.cy, rig.baseline_m,
                               pipeline.rectifier().isIdentity() ? " (already rectified)" : " (rectified)");
      std::cout << fmt::format("matcher {}: {:.1f} ms; speckle filter removed {} components ({} px, {:.2f}% of the image)\n",
                               cfg.stereo.matcher == "bm" ? "bm" : "sgbm/" + cfg.stereo.sgbm_mode, ms, r.speckle.removed_components,
                               r.speckle.removed_pixels, 100.0 * static_cast<double>(r.speckle.removed_pixels) / n);
      std::cout << fmt::format("valid depth: {:.2f}% of pixels in [{}, {}] m\n", 100.0 * static_cast<double>(r.depth.validCount()) / n,
                               cfg.stereo.min_depth_m, cfg.stereo.max_depth_m);
      if (a->fit_plane) {
        if (!(a->plane_rows_from >= 0 && a->plane_rows_from < 1)) fail(ErrorCategory::Input, "--plane-rows-from must be in [0, 1)");
        const int row0 = static_cast<int>(a->plane_rows_from * r.depth.height());
        const auto p = stereo::fitDepthPlane(r.depth, cv::Rect(0, row0, r.depth.width(), r.depth.height() - row0));
        std::cout << fmt::format("plane: normal ({:.4f}, {:.4f}, {:.4f})  distance {:.4f} m  rms residual {:.4f} m  inliers {:.1f}%\n",
                                 p.fit.plane.normal.x(), p.fit.plane.normal.y(), p.fit.plane.normal.z(), p.fit.plane.offset,
                                 p.fit.rms_residual_m, 100.0 * p.inlier_fraction);
      }
      return 0;
    };
  });
}

void registerEval(CLI::App& group, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string left, right, gt, mask, json;
    int ndisp = 0;
    double gt_scale = 1.0;
    bool compare = false;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("eval", "match a rectified pair and score it against ground-truth disparity (Middlebury style)");
  cmd->add_option("--left", a->left, "left image")->required();
  cmd->add_option("--right", a->right, "right image")->required();
  cmd->add_option("--gt", a->gt, "ground-truth disparity of the left image (.pfm, or 8/16-bit PNG with 0 = unknown)")->required();
  cmd->add_option("--mask", a->mask, "non-occlusion mask (255 = non-occluded, 128 = occluded, 0 = unknown)");
  cmd->add_option("--ndisp", a->ndisp, "disparity range (rounded up to a multiple of 16); default: stereo.num_disparities_px");
  cmd->add_option("--gt-scale", a->gt_scale, "divide PNG ground truth by this (8-bit GT stored scaled)")->default_str("1");
  cmd->add_option("--json", a->json, "write the figures as JSON");
  cmd->add_flag("--compare-opencv-defaults", a->compare, "also score OpenCV's StereoSGBM with its defaults");
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      Config cfg = loadConfig(a->sources);
      if (a->ndisp < 0) fail(ErrorCategory::Input, "--ndisp must be positive, got {}", a->ndisp);
      if (a->ndisp > 0) cfg.stereo.num_disparities_px = roundUp16(a->ndisp);
      const cv::Mat left = readGray(a->left, "left"), right = readGray(a->right, "right");
      const cv::Mat gt = readGroundTruth(a->gt, a->gt_scale);
      if (gt.size() != left.size())
        fail(ErrorCategory::Input, "ground truth is {} x {} but the images are {} x {}", gt.cols, gt.rows, left.cols, left.rows);
      const cv::Mat mask = a->mask.empty() ? cv::Mat() : readMask(a->mask, gt.size());
      const auto eval = stereo::evaluateDisparity(matchRectified(cfg.stereo, left, right), gt, mask);
      Json j = stereo::toJson(eval);
      j["matcher"] = cfg.stereo.matcher == "bm" ? "bm" : "sgbm/" + cfg.stereo.sgbm_mode;
      j["num_disparities"] = cfg.stereo.num_disparities_px;
      std::cout << "matcher " << j["matcher"].get<std::string>() << "\n" << statsLine("all", eval.all) << "\n"
                << statsLine("nonocc", eval.nonocc) << "\n";
      if (a->compare) {
        const auto ref = stereo::evaluateDisparity(stereo::makeOpenCvDefaultSgbm(cfg.stereo.num_disparities_px)->compute(left, right), gt, mask);
        j["opencv_defaults"] = stereo::toJson(ref);
        std::cout << "opencv StereoSGBM defaults\n" << statsLine("all", ref.all) << "\n" << statsLine("nonocc", ref.nonocc) << "\n";
      }
      if (!a->json.empty()) writeJsonFile(a->json, j);
      return 0;
    };
  });
}

void registerEvalMiddlebury(CLI::App& group, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string root, json;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("eval-middlebury",
                                   "score every MiddEval3 training scene: the configured matcher, without speckle filter, and OpenCV defaults");
  cmd->add_option("--root", a->root, "folder holding MiddEval3/trainingQ and MiddEval3GT/trainingQ")->required();
  cmd->add_option("--json", a->json, "write per-scene and mean figures as JSON");
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadConfig(a->sources);
      const fs::path data = fs::path(a->root) / "MiddEval3" / "trainingQ", gtdir = fs::path(a->root) / "MiddEval3GT" / "trainingQ";
      std::error_code ec;
      if (!fs::is_directory(data, ec) || !fs::is_directory(gtdir, ec))
        fail(ErrorCategory::Input, "'{}' has no MiddEval3/trainingQ and MiddEval3GT/trainingQ", a->root);
      std::vector<fs::path> scenes;
      for (const auto& e : fs::directory_iterator(data))
        if (e.is_directory()) scenes.push_back(e.path());
      std::sort(scenes.begin(), scenes.end());
      if (scenes.empty()) fail(ErrorCategory::Input, "no scenes in '{}'", data.string());
      Json out{{"matcher", cfg.stereo.matcher == "bm" ? "bm" : "sgbm/" + cfg.stereo.sgbm_mode}, {"scenes", Json::array()}};
      const char* variants[] = {"default", "no_speckle", "opencv_defaults"};
      double sum[3][2] = {{0, 0}, {0, 0}, {0, 0}};  // nonocc bad_2 / total_bad_2
      std::cout << fmt::format("{:<12} {:>8} {:>8} {:>8} | {:>8} {:>8} | {:>8} {:>8}\n", "scene", "bad2", "invalid", "tot-bad2",
                               "bad2-nosp", "inv-nosp", "bad2-cv", "inv-cv");
      for (const auto& scene : scenes) {
        const std::string name = scene.filename().string();
        const auto calib = io::readMiddleburyCalib(scene / "calib.txt");
        const cv::Mat left = readGray(scene / "im0.png", "left"), right = readGray(scene / "im1.png", "right");
        const cv::Mat gt = io::readPfm(gtdir / name / "disp0GT.pfm");
        const cv::Mat mask = readMask(gtdir / name / "mask0nocc.png", gt.size());
        StereoConfig c = cfg.stereo;
        c.num_disparities_px = roundUp16(calib.ndisp);
        StereoConfig nosp = c;
        nosp.speckle_filter = false;
        stereo::SpeckleStats sp;
        const stereo::DisparityEvaluation ev[3] = {
            stereo::evaluateDisparity(matchRectified(c, left, right, &sp), gt, mask),
            stereo::evaluateDisparity(matchRectified(nosp, left, right), gt, mask),
            stereo::evaluateDisparity(stereo::makeOpenCvDefaultSgbm(c.num_disparities_px)->compute(left, right), gt, mask)};
        Json js{{"scene", name}, {"ndisp", calib.ndisp}, {"speckle_removed_px", sp.removed_pixels}};
        for (int v = 0; v < 3; ++v) {
          js[variants[v]] = stereo::toJson(ev[v]);
          sum[v][0] += ev[v].nonocc.bad_2;
          sum[v][1] += ev[v].nonocc.total_bad_2;
        }
        std::cout << fmt::format("{:<12} {:8.2f} {:8.2f} {:8.2f} | {:8.2f} {:8.2f} | {:8.2f} {:8.2f}\n", name, ev[0].nonocc.bad_2,
                                 ev[0].nonocc.invalid, ev[0].nonocc.total_bad_2, ev[1].nonocc.bad_2, ev[1].nonocc.invalid,
                                 ev[2].nonocc.bad_2, ev[2].nonocc.invalid);
        out["scenes"].push_back(js);
      }
      const double n = static_cast<double>(scenes.size());
      Json mean;
      for (int v = 0; v < 3; ++v) mean[variants[v]] = Json{{"nonocc_bad_2", sum[v][0] / n}, {"nonocc_total_bad_2", sum[v][1] / n}};
      out["mean"] = mean;
      std::cout << fmt::format("mean nonocc bad-2: default {:.2f}% (total {:.2f}%), no speckle filter {:.2f}% (total {:.2f}%), "
                               "OpenCV defaults {:.2f}% (total {:.2f}%)\n",
                               sum[0][0] / n, sum[0][1] / n, sum[1][0] / n, sum[1][1] / n, sum[2][0] / n, sum[2][1] / n);
      if (!a->json.empty()) writeJsonFile(a->json, out);
      return 0;
    };
  });
}

void registerCalibrate(CLI::App& group, Context& context) {
  struct Args {
    std::string pairs, board = "9x6", out, format = "opencv", json;
    double square_m = 0.025;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = group.add_subcommand("calibrate", "stereo calibration from chessboard image pairs (left*/right* in one folder)");
  cmd->add_option("--pairs", a->pairs, "folder with leftNN / rightNN images")->required();
  cmd->add_option("--board", a->board, "inner corners, COLSxROWS")->default_str("9x6");
  cmd->add_option("--square", a->square_m, "square edge in metres")->default_str("0.025");
  cmd->add_option("--out", a->out, "calibration file to write (ROS: left.yaml,right.yaml)")->required();
  cmd->add_option("--format", a->format, "opencv, ros, kalibr, dataset")->default_str("opencv");
  cmd->add_option("--json", a->json, "write the calibration report as JSON");
  cmd->callback([&context, a] {
    context.action = [a] {
      const auto options = stereo::parseBoardSize(a->board, a->square_m);
      const auto format = stereo::calibrationFormatFromName(a->format);
      if (format == stereo::CalibrationFormat::Auto || format == stereo::CalibrationFormat::Euroc)
        fail(ErrorCategory::Input, "--format must be opencv, ros, kalibr or dataset");
      std::vector<stereo::ChessboardPair> pairs;
      for (const auto& [l, r] : stereo::findChessboardPairFiles(a->pairs))
        pairs.push_back({l.filename().string(), readGray(l, "left"), readGray(r, "right")});
      const auto res = stereo::calibrateFromChessboards(pairs, options);
      for (const auto& target : {a->out}) {
        for (const auto& input : pairs)
          if (fs::path(target).filename() == input.name) fail(ErrorCategory::Input, "refusing to overwrite input image '{}'", target);
      }
      stereo::writeCalibration(a->out, res.calibration, format);
      std::cout << fmt::format("pairs used: {} of {}{}\n", res.pairs_used, pairs.size(),
                               res.rejected.empty() ? "" : fmt::format(" (board not found in {})", fmt::join(res.rejected, ", ")));
      std::cout << fmt::format("RMS reprojection error: {:.4f} px (left alone {:.4f}, right alone {:.4f})\n", res.rms_px, res.left_rms_px,
                               res.right_rms_px);
      std::cout << fmt::format("rectified corners: mean vertical disparity {:.4f} px, max {:.4f} px\n", res.mean_vertical_disparity_px,
                               res.max_vertical_disparity_px);
      std::cout << fmt::format("baseline {:.4f} m; wrote {}\n", res.calibration.baselineM(), a->out);
      if (!a->json.empty())
        writeJsonFile(a->json, Json{{"pairs_used", res.pairs_used},
                                    {"rejected", res.rejected},
                                    {"rms_px", res.rms_px},
                                    {"left_rms_px", res.left_rms_px},
                                    {"right_rms_px", res.right_rms_px},
                                    {"mean_vertical_disparity_px", res.mean_vertical_disparity_px},
                                    {"max_vertical_disparity_px", res.max_vertical_disparity_px},
                                    {"baseline_m", res.calibration.baselineM()}});
      return 0;
    };
  });
}

void registerRectify(CLI::App& group, Context& context) {
  struct Args {
    std::string left, right, calib, out, calib_format = "auto";
    int max_disparity = 96;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = group.add_subcommand("rectify", "rectify one pair and measure the vertical offset of matched features");
  cmd->add_option("--left", a->left, "left image")->required();
  cmd->add_option("--right", a->right, "right image")->required();
  cmd->add_option("--calib", a->calib, "calibration (as for 'stereo match')")->required();
  cmd->add_option("--calib-format", a->calib_format, "auto, opencv, ros, kalibr, dataset, euroc, middlebury")->default_str("auto");
  cmd->add_option("--out", a->out, "folder for left_rect.png / right_rect.png");
  cmd->add_option("--max-disparity", a->max_disparity, "feature search range in pixels")->default_str("96");
  cmd->callback([&context, a] {
    context.action = [a] {
      const auto calib = loadCalibration(a->calib, a->calib_format);
      const cv::Mat left = readGray(a->left, "left"), right = readGray(a->right, "right");
      const stereo::Rectifier rect(calib);
      cv::Mat lr, rr;
      rect.apply(left, right, lr, rr);
      if (a->max_disparity < 1 || a->max_disparity >= left.cols) fail(ErrorCategory::Input, "--max-disparity out of range");
      const auto off = stereo::measureVerticalOffset(lr, rr, a->max_disparity);
      if (!a->out.empty()) {
        fs::create_directories(a->out);
        writeImage(fs::path(a->out) / "left_rect.png", lr);
        writeImage(fs::path(a->out) / "right_rect.png", rr);
      }
      const auto& rig = rect.rig();
      std::cout << fmt::format("rectified rig: {} x {}  fx {:.3f}  cx {:.2f}  cy {:.2f}  baseline {:.4f} m\n", rig.left.width,
                               rig.left.height, rig.left.fx, rig.left.cx, rig.left.cy, rig.baseline_m);
      std::cout << fmt::format("vertical offset on {} matched features: mean |dy| {:.3f} px, signed mean {:.3f} px, p95 {:.3f} px\n",
                               off.num_matches, off.mean_abs_px, off.mean_px, off.p95_abs_px);
      return 0;
    };
  });
}

void registerBench(CLI::App& app, Context& context) {
  struct Args {
    ConfigSources sources;
    std::string json;
    int repeats = 5, threads = 2;
    bool small_only = false;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto& bench = commandGroup(app, "bench", "benchmarks");
  auto* cmd = bench.add_subcommand("stereo", "ms per frame for every matcher backend/mode at 512x512/64 and 1024x1024/128, plus the speckle filter");
  cmd->add_option("--json", a->json, "write one entry per backend/mode/size (ms_p50, ...)");
  cmd->add_option("--repeats", a->repeats, "timed runs per entry")->default_str("5");
  cmd->add_option("--threads", a->threads, "OpenCV worker threads")->default_str("2");
  cmd->add_flag("--small-only", a->small_only, "only 512x512 / 64");
  addConfigOptions(*cmd, a->sources);
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadConfig(a->sources);
      stereo::StereoBenchOptions o;
      o.repeats = a->repeats;
      o.threads = a->threads;
      o.include_large = !a->small_only;
      const auto entries = stereo::runStereoBenchmark(cfg.stereo, o);
      std::cout << fmt::format("{:<24} {:<10} {:>11} {:>6} {:>10} {:>10} {:>8}\n", "backend", "mode", "size", "ndisp", "ms_p50", "ms_mean",
                               "bad2%");
      for (const auto& e : entries)
        std::cout << fmt::format("{:<24} {:<10} {:>11} {:>6} {:10.2f} {:10.2f} {:>8}\n", e.backend, e.mode,
                                 fmt::format("{}x{}", e.width, e.height), e.num_disparities, e.ms_p50, e.ms_mean,
                                 e.backend == "sgbm" || e.backend == "bm" ? fmt::format("{:.2f}", e.bad_2) : "-");
      if (!a->json.empty()) writeJsonFile(a->json, stereo::toJson(entries));
      return 0;
    };
  });
}

}  // namespace

void registerStereoCommands(CLI::App& app, Context& context) {
  auto& group = commandGroup(app, "stereo", "stereo calibration, rectification, matching and evaluation");
  registerMatch(group, context);
  registerEval(group, context);
  registerEvalMiddlebury(group, context);
  registerCalibrate(group, context);
  registerRectify(group, context);
  registerBench(app, context);
}

}  // namespace footfall::cli
