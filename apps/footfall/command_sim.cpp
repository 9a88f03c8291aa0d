// footfall sim {render, heightmap, lidar, preview, courses} and footfall bench render.

#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "cli.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/stereo_sequence.hpp"
#include "footfall/sim/lidar.hpp"
#include "footfall/sim/reference_path.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/sim/simulation.hpp"

namespace footfall::cli {
namespace {

namespace fs = std::filesystem;

struct CourseArgs {
  ConfigSources sources;
  std::string course;
  std::optional<int> seed;
  std::optional<double> difficulty;
  std::string out;
};

void addCourseOptions(CLI::App& cmd, CourseArgs& a, bool need_out) {
  cmd.add_option("--course", a.course, "course preset (configs/courses/<name>.yaml) or course YAML path; default sim.course");
  cmd.add_option("--seed", a.seed, "random seed (sim.seed): textures/noise/drift and the random course");
  cmd.add_option("--difficulty", a.difficulty, "random course difficulty 0..1 (sim.difficulty)");
  auto* out = cmd.add_option("--out", a.out, "output folder");
  if (need_out) out->required();
  addConfigOptions(cmd, a.sources);
}

Config loadWithCourse(const CourseArgs& a) {
  ConfigSources sources = a.sources;
  if (!a.course.empty()) sources.overrides.push_back("sim.course=" + a.course);
  if (a.seed) sources.overrides.push_back(fmt::format("sim.seed={}", *a.seed));
  if (a.difficulty) sources.overrides.push_back(fmt::format("sim.difficulty={}", *a.difficulty));
  return loadConfig(sources);
}

sim::Course loadCourse(const Config& cfg) {
  return sim::loadCourse(cfg.sim.course, configDirectory() / "courses", cfg.sim.seed, cfg.sim.difficulty, cfg.robot);
}

void prepareOutput(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) fail(ErrorCategory::Io, "output '{}' exists and is not a folder", dir.string());
  fs::create_directories(dir, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", dir.string(), ec.message());
}

void registerRender(CLI::App& group, Context& context) {
  struct Args : CourseArgs {
    int frames = 0;
    std::string walk;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("render", "render a stereo data set (footfall stereo sequence) of a course");
  addCourseOptions(*cmd, *a, true);
  cmd->add_option("--frames", a->frames, "number of frames (standing still unless --walk; with --walk: at most this many)");
  cmd->add_option("--walk", a->walk, "walk the course's ground-truth reference footstep path")->check(CLI::IsMember({"straight"}));
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadWithCourse(*a);
      if (a->frames < 0) fail(ErrorCategory::Input, "--frames must be >= 0, got {}", a->frames);
      if (a->walk.empty() && a->frames == 0) fail(ErrorCategory::Input, "give --frames N or --walk straight");
      const sim::World world(loadCourse(cfg));
      sim::Simulation simulation(world, cfg.robot, cfg.sim);
      std::size_t planned = 0;
      if (!a->walk.empty()) {
        const auto path = sim::referenceFootstepPath(world, cfg.robot);
        if (!path) fail(ErrorCategory::Input, "course '{}' has no ground-truth footstep path for robot '{}'", world.course().name, cfg.robot.name);
        simulation.humanoid().setPlan(*path);
        planned = path->size();
        log().info("walking {} reference footsteps", planned);
      }
      const fs::path out = a->out;
      io::StereoSequenceInfo info;
      info.rig = simulation.renderer().rig();
      info.frame_rate_hz = cfg.sim.camera.rate_hz;
      info.course = world.course().name;
      info.has_depth_gt = true;
      info.has_self_mask = true;
      io::StereoSequenceWriter writer(out, info);
      writeTextFileAtomic(out / "course.yaml", sim::courseToYaml(world.course()));
      const int max_frames = a->frames > 0 ? a->frames : 100000;
      double standing_since = -1;
      int written = 0;
      for (int i = 0; i < max_frames; ++i) {
        sim::SimFrame f = simulation.next();
        io::StereoSequenceFrame sf;
        sf.timestamp_s = f.time_s;
        sf.left = f.stereo.left;
        sf.right = f.stereo.right;
        sf.depth_gt_m = f.stereo.depth_gt;
        sf.self_mask = f.stereo.self_mask;
        sf.T_world_left_gt = f.stereo.T_world_left;
        sf.T_world_left_estimate = f.T_world_left_estimate;
        writer.write(sf);
        ++written;
        if (!a->walk.empty()) {
          // Stop half a second after the last planned step has landed.
          const bool idle = simulation.humanoid().queue().empty() && simulation.humanoid().phase() == sim::GaitPhase::Standing;
          if (idle && standing_since < 0) standing_since = f.time_s;
          if (idle && f.time_s - standing_since >= 0.5) break;
        }
        if ((i + 1) % 20 == 0) log().info("rendered {} frames", i + 1);
      }
      writer.finish();
      int unsafe = 0;
      for (const auto& e : simulation.touchdowns()) unsafe += e.safety.safe ? 0 : 1;
      std::cout << fmt::format("wrote {} frames of course '{}' to {}", written, world.course().name, out.string());
      if (!a->walk.empty()) std::cout << fmt::format(" ({} of {} steps taken, {} unsafe)", simulation.touchdowns().size(), planned, unsafe);
      std::cout << "\n";
      return 0;
    };
  });
}

GridGeometry courseGrid(const sim::Course& c, double resolution_m) {
  return GridGeometry::covering(c.extent[0], c.extent[1], c.extent[2], c.extent[3], resolution_m);
}

void registerHeightmap(CLI::App& group, Context& context) {
  struct Args : CourseArgs {
    double resolution_m = 0.01;
    double time_s = 0.0;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("heightmap", "write the ground-truth heightmap, course.yaml and the ground-truth mesh (PLY)");
  addCourseOptions(*cmd, *a, true);
  cmd->add_option("--resolution", a->resolution_m, "cell size in metres")->default_str("0.01");
  cmd->add_option("--time", a->time_s, "time at which moving objects are included")->default_str("0");
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadWithCourse(*a);
      if (!(a->resolution_m >= 0.001 && a->resolution_m <= 1.0))
        fail(ErrorCategory::Input, "--resolution must be within [0.001, 1] m, got {}", a->resolution_m);
      const sim::World world(loadCourse(cfg));
      const fs::path out = a->out;
      prepareOutput(out);
      const auto scene = world.sceneAt(a->time_s);
      const Heightmap map = sim::groundTruthHeightmap(*scene, courseGrid(world.course(), a->resolution_m), cfg.sim.threads);
      io::writeHeightmap(out / "heightmap.yaml", map);
      writeTextFileAtomic(out / "course.yaml", sim::courseToYaml(world.course()));
      sim::writePly(out / "mesh.ply", world.mesh());
      std::cout << fmt::format("wrote {} x {} heightmap ({:.3f} m cells, {:.1f}% known) of course '{}' to {}\n", map.geometry.cols,
                               map.geometry.rows, a->resolution_m, 100.0 * map.coverage(), world.course().name, out.string());
      return 0;
    };
  });
}

void registerLidar(CLI::App& group, Context& context) {
  auto a = std::make_shared<CourseArgs>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("lidar", "simulate one LIDAR sweep from the start pose: cloud (PLY) and heightmap");
  addCourseOptions(*cmd, *a, true);
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadWithCourse(*a);
      const sim::World world(loadCourse(cfg));
      sim::Simulation simulation(world, cfg.robot, cfg.sim);
      const Eigen::Isometry3d cam = simulation.humanoid().cameraPose();
      // The laser spins about the head's forward axis, level with the course heading.
      const Eigen::Isometry3d T_world_sensor = poseFromXYYaw(cam.translation().x(), cam.translation().y(),
                                                             world.course().start_yaw_rad, cam.translation().z());
      const auto points = sim::simulateLidarSweep(world.staticScene(), T_world_sensor, cfg.sim.lidar, cfg.sim.seed);
      const fs::path out = a->out;
      prepareOutput(out);
      sim::writePointCloudPly(out / "lidar.ply", points);
      const Heightmap map = sim::lidarHeightmap(points, courseGrid(world.course(), cfg.sim.lidar.heightmap_resolution_m),
                                                cfg.sim.lidar.hole_fill_iterations);
      io::writeHeightmap(out / "lidar_heightmap.yaml", map);
      writeTextFileAtomic(out / "course.yaml", sim::courseToYaml(world.course()));
      std::cout << fmt::format("wrote {} LIDAR points and a {} x {} heightmap ({:.1f}% known) to {}\n", points.size(), map.geometry.cols,
                               map.geometry.rows, 100.0 * map.coverage(), out.string());
      return 0;
    };
  });
}

void registerPreview(CLI::App& group, Context& context) {
  struct Args : CourseArgs {
    int width_px = 640;
    int height_px = 400;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto* cmd = group.add_subcommand("preview", "render an overview picture (PNG) of a course from above and behind its start");
  addCourseOptions(*cmd, *a, true);
  cmd->add_option("--width", a->width_px, "picture width in pixels")->default_str("640");
  cmd->add_option("--height", a->height_px, "picture height in pixels")->default_str("400");
  cmd->add_flag("--force", a->force, "replace an existing picture");
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadWithCourse(*a);
      const fs::path out = a->out;
      if (out.extension() != ".png") fail(ErrorCategory::Input, "--out must name a .png file, got '{}'", out.string());
      if (fs::exists(out) && !a->force) fail(ErrorCategory::Input, "'{}' exists; pass --force to replace it", out.string());
      const sim::World world(loadCourse(cfg));
      const cv::Mat image = sim::renderOverview(world, cfg.sim, a->width_px, a->height_px);
      if (out.has_parent_path()) prepareOutput(out.parent_path());
      const fs::path staging = out.string() + ".partial.png";
      if (!cv::imwrite(staging.string(), image)) fail(ErrorCategory::Io, "cannot write '{}'", staging.string());
      fs::rename(staging, out);
      std::cout << fmt::format("wrote a {} x {} overview of course '{}' to {}\n", image.cols, image.rows, world.course().name, out.string());
      return 0;
    };
  });
}

void registerCourses(CLI::App& group, Context& context) {
  auto* cmd = group.add_subcommand("courses", "list the course presets");
  cmd->callback([&context] {
    context.action = [] {
      for (const auto& name : sim::coursePresetNames(configDirectory() / "courses")) std::cout << name << "\n";
      return 0;
    };
  });
}

void registerBenchRender(CLI::App& app, Context& context) {
  struct Args : CourseArgs {
    std::string json;
    int pairs = 10;
  };
  auto a = std::make_shared<Args>();
  a->sources.robot = "atlas";
  auto& bench = commandGroup(app, "bench", "benchmarks");
  auto* cmd = bench.add_subcommand("render", "stereo pairs per second of the simulator (sim.camera settings, standing at the course start)");
  addCourseOptions(*cmd, *a, false);
  cmd->add_option("--json", a->json, "write {pairs_per_s, ms_p50, ...} as JSON");
  cmd->add_option("--pairs", a->pairs, "pairs to render")->default_str("10");
  cmd->callback([&context, a] {
    context.action = [a] {
      const Config cfg = loadWithCourse(*a);
      if (a->pairs < 1) fail(ErrorCategory::Input, "--pairs must be >= 1, got {}", a->pairs);
      const sim::World world(loadCourse(cfg));
      sim::Simulation simulation(world, cfg.robot, cfg.sim);
      const auto scene = world.sceneAt(0.0, simulation.humanoid().bodyBoxes());
      const Eigen::Isometry3d T = simulation.humanoid().cameraPose();
      simulation.renderer().render(*scene, T, 0);  // warm-up (textures, caches)
      std::vector<double> ms;
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < a->pairs; ++i) {
        const auto s = std::chrono::steady_clock::now();
        const auto frame_scene = world.sceneAt(0.0, simulation.humanoid().bodyBoxes());
        const sim::StereoFrame f = simulation.renderer().render(*frame_scene, T, i + 1);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count());
      }
      const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = a->pairs / total_s;
      const int threads = cfg.sim.threads > 0 ? cfg.sim.threads : static_cast<int>(std::thread::hardware_concurrency());
      const StageStats st = computeStats(ms);
      std::cout << fmt::format("{:.2f} pairs/s ({}x{}, {} samples/pixel, shadows {}, {} threads; ms per pair p50 {:.1f}, max {:.1f})\n",
                               rate, cfg.sim.camera.width_px, cfg.sim.camera.height_px, cfg.sim.camera.samples_per_pixel,
                               cfg.sim.camera.shadows ? "on" : "off", threads, st.p50_ms, st.max_ms);
      if (!a->json.empty())
        writeJsonFile(a->json, Json{{"pairs_per_s", rate},
                                    {"ms_p50", st.p50_ms},
                                    {"ms_max", st.max_ms},
                                    {"pairs", a->pairs},
                                    {"width", cfg.sim.camera.width_px},
                                    {"height", cfg.sim.camera.height_px},
                                    {"samples_per_pixel", cfg.sim.camera.samples_per_pixel},
                                    {"shadows", cfg.sim.camera.shadows},
                                    {"threads", threads},
                                    {"course", world.course().name}});
      return 0;
    };
  });
}

}  // namespace

void registerSimCommands(CLI::App& app, Context& context) {
  auto& group = commandGroup(app, "sim", "simulator: courses, rendered stereo data sets, ground truth, LIDAR");
  registerRender(group, context);
  registerHeightmap(group, context);
  registerLidar(group, context);
  registerPreview(group, context);
  registerCourses(group, context);
  registerBenchRender(app, context);
}

}  // namespace footfall::cli
