#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/footfall_config.hpp"

using namespace footfall;

namespace {
std::string errorOf(const std::function<void()>& f, ErrorCategory expected) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected footfall::Error";
  return {};
}

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
  const auto dir = test::tempDir("config");
  const auto file = dir / name;
  std::ofstream(file) << text;
  return file;
}
}  // namespace

TEST(Config, DefaultsAreThePaperValuesAndValid) {
  const Config c;
  EXPECT_DOUBLE_EQ(c.robot.foot.sole_length_m, 0.25);
  EXPECT_DOUBLE_EQ(c.robot.foot.contact_width_m, 0.11);
  EXPECT_DOUBLE_EQ(c.robot.step.forward_max_m, 0.35);
  EXPECT_DOUBLE_EQ(c.robot.step.width_nominal_m, 0.26);
  EXPECT_DOUBLE_EQ(c.fusion.voxel_size_m, 0.01);
  EXPECT_EQ(c.sim.camera.width_px, 512);
  EXPECT_NO_THROW(c.validate());
}

TEST(Config, AtlasPresetMatchesBuiltInDefaults) {
  ConfigSources s;
  s.robot = "atlas";
  const Config loaded = loadConfig(s);
  EXPECT_EQ(configToYaml(loaded), configToYaml(Config{}));
}

TEST(Config, FileThenOverrideLayering) {
  const auto file = writeFile("run.yaml", "fusion:\n  voxel_size_m: 0.02\n  min_observations: 4\nstereo:\n  matcher: bm\n");
  ConfigSources s;
  s.files = {file};
  s.overrides = {"fusion.voxel_size_m=0.005", "fusion.volume_size_m=[3, 3, 1.5]", "robot.step.max_steps_per_plan=8"};
  const Config c = loadConfig(s);
  EXPECT_DOUBLE_EQ(c.fusion.voxel_size_m, 0.005);  // override wins over the file
  EXPECT_EQ(c.fusion.min_observations, 4);         // file value kept
  EXPECT_EQ(c.stereo.matcher, "bm");
  EXPECT_EQ(c.fusion.volume_size_m, (std::vector<double>{3, 3, 1.5}));
  EXPECT_EQ(c.robot.step.max_steps_per_plan, 8);
  EXPECT_DOUBLE_EQ(c.robot.step.forward_max_m, 0.35);  // untouched default
}

TEST(Config, DataSetConfigFilesLoadAndChangeWhatTheySay) {
  // configs/datasets/*.yaml are documented commands' --config files: they must stay loadable
  // as the keys evolve.
  ConfigSources s;
  s.files = {configDirectory() / "datasets" / "7scenes.yaml"};
  const Config c = loadConfig(s);
  EXPECT_EQ(c.fusion.tracking.mode, "visual");
  EXPECT_TRUE(c.fusion.tracking.icp_depth_sigma_weighting);
  EXPECT_DOUBLE_EQ(c.fusion.voxel_size_m, 0.02);
  EXPECT_NO_THROW(c.validate());
}

TEST(Config, FullResolutionSensorFileLoadsAndChangesWhatItSays) {
  // configs/sensors/multisense-1024.yaml: the documented full-resolution stereo runs.
  ConfigSources s;
  s.files = {configDirectory() / "sensors" / "multisense-1024.yaml"};
  const Config c = loadConfig(s);
  EXPECT_EQ(c.sim.camera.width_px, 1024);
  EXPECT_EQ(c.sim.camera.height_px, 1024);
  EXPECT_EQ(c.stereo.num_disparities_px, 128);
  EXPECT_DOUBLE_EQ(c.fusion.heightmap_max_crossing_step_voxels, 4.0);
  EXPECT_NO_THROW(c.validate());
}

TEST(Config, RealtimeWalkPresetComesBeforeTheUsersFilesAndOverrides) {
  // `footfall walk --realtime` starts from configs/walk/realtime.yaml: the rim band limit and
  // camera tracking in the loop (sparse frames on the wall clock, docs/results/walking.md).
  ConfigSources s;
  s.robot = "atlas";
  const Config rt = loadConfig(realtimeWalkSources(s));
  EXPECT_TRUE(rt.autonomy.realtime);
  EXPECT_DOUBLE_EQ(rt.fusion.rim_behind_factor, 1.0);
  EXPECT_TRUE(rt.fusion.tracking.closed_loop);
  EXPECT_DOUBLE_EQ(rt.robot.step.forward_max_m, 0.35);  // the robot preset still applies
  const Config plain = loadConfig(s);
  EXPECT_FALSE(plain.autonomy.realtime);
  EXPECT_DOUBLE_EQ(plain.fusion.rim_behind_factor, 0.0);
  EXPECT_FALSE(plain.fusion.tracking.closed_loop);

  const auto file = writeFile("mine.yaml", "fusion:\n  rim_behind_factor: 2.0\n");
  s.files = {file};
  s.overrides = {"fusion.tracking.closed_loop=false"};
  const Config mine = loadConfig(realtimeWalkSources(s));
  EXPECT_DOUBLE_EQ(mine.fusion.rim_behind_factor, 2.0);
  EXPECT_FALSE(mine.fusion.tracking.closed_loop);
  EXPECT_TRUE(mine.autonomy.realtime);

  // The perception thread's nice steps are bounded by what the system allows.
  s.files.clear();
  s.overrides = {"autonomy.realtime_perception_nice=25"};
  const std::string msg = errorOf([&] { loadConfig(realtimeWalkSources(s)); }, ErrorCategory::Config);
  EXPECT_NE(msg.find("autonomy.realtime_perception_nice"), std::string::npos) << msg;
  s.overrides = {"autonomy.realtime_perception_nice=0"};
  EXPECT_EQ(loadConfig(realtimeWalkSources(s)).autonomy.realtime_perception_nice, 0);
}

TEST(Config, PrintedYamlReadsBackIdentically) {
  Config c;
  c.fusion.voxel_size_m = 0.0075;
  c.terrain.remove_ground = true;
  c.sim.course = "stairs \"quoted\"";
  const std::string yaml = configToYaml(c);
  Config back;
  readConfigString(yaml, "printed", back);
  EXPECT_EQ(configToYaml(back), yaml);
  EXPECT_DOUBLE_EQ(back.fusion.voxel_size_m, 0.0075);
  EXPECT_EQ(back.sim.course, "stairs \"quoted\"");
  EXPECT_NE(yaml.find("voxel_size_m: 0.0075  # TSDF voxel edge length"), std::string::npos) << yaml;
}

TEST(Config, UnknownKeyNamesKeyFileAndLine) {
  const auto file = writeFile("typo.yaml", "fusion:\n  voxel_size_m: 0.02\n  voxl_size: 0.01\n");
  ConfigSources s;
  s.files = {file};
  const std::string msg = errorOf([&] { loadConfig(s); }, ErrorCategory::Config);
  EXPECT_NE(msg.find("fusion.voxl_size"), std::string::npos) << msg;
  EXPECT_NE(msg.find(file.string() + ":3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("voxel_size_m"), std::string::npos) << msg;  // lists the known keys

  const auto top = writeFile("top.yaml", "fuson:\n  voxel_size_m: 0.02\n");
  s.files = {top};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("'fuson'"), std::string::npos);

  s.files = {};
  s.overrides = {"fusion.nope=1"};
  const std::string o = errorOf([&] { loadConfig(s); }, ErrorCategory::Config);
  EXPECT_NE(o.find("--set fusion.nope=1"), std::string::npos) << o;
}

TEST(Config, MalformedYamlNamesFileAndLine) {
  const auto file = writeFile("bad.yaml", "fusion:\n  voxel_size_m: 0.02\n  truncation_m: [0.1\n");
  ConfigSources s;
  s.files = {file};
  const std::string msg = errorOf([&] { loadConfig(s); }, ErrorCategory::Config);
  EXPECT_NE(msg.find(file.string() + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed YAML"), std::string::npos) << msg;
}

TEST(Config, WrongTypesAndInvalidValues) {
  Config c;
  EXPECT_NE(errorOf([&] { readConfigString("fusion:\n  voxel_size_m: fast\n", "x.yaml", c); }, ErrorCategory::Config)
                .find("x.yaml:2: 'fusion.voxel_size_m' must be a number, got 'fast'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readConfigString("fusion:\n  min_observations: 2.5\n", "x.yaml", c); }, ErrorCategory::Config)
                .find("an integer"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readConfigString("fusion: 3\n", "x.yaml", c); }, ErrorCategory::Config).find("a mapping"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readConfigString("- 1\n- 2\n", "x.yaml", c); }, ErrorCategory::Config).find("top level"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readConfigString("stereo:\n  matcher: magic\n", "x.yaml", c); }, ErrorCategory::Config)
                .find("one of [sgbm, bm]"),
            std::string::npos);
  EXPECT_EQ(c.stereo.matcher, "sgbm");  // rejected value not kept
  ConfigSources s;
  s.overrides = {"fusion.voxel_size_m=-1"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("fusion.voxel_size_m"), std::string::npos);
  s.overrides = {"novalue"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("section.key=value"), std::string::npos);
  s.overrides = {"robot.step.width_min_m=0.5"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("width_min_m"), std::string::npos);
  s.overrides = {"autonomy.plan_max_nodes=0"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("autonomy.plan_max_nodes must be >= 1"), std::string::npos);
  s.overrides = {"fusion.tracking.min_model_overlap_fraction=1.5"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("min_model_overlap_fraction"), std::string::npos);
  s.overrides = {"fusion.rim_behind_factor=-1"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("fusion.rim_behind_factor must be >= 0"), std::string::npos);
  s.overrides = {"fusion.rim_jump_gap_px=65"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("fusion.rim_jump_gap_px must be in [0, 64]"), std::string::npos);
  s.overrides = {"terrain.split_normal_difference_deg=-1"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("terrain.split_normal_difference_deg must be in [0, 90)"), std::string::npos);
  s.overrides = {"terrain.split_min_residual_reduction=1.5"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Config).find("terrain.split_min_residual_reduction must be in [0, 1]"), std::string::npos);
  s.overrides = {"terrain.split_normal_difference_deg=1.5"};
  EXPECT_DOUBLE_EQ(loadConfig(s).terrain.split_normal_difference_deg, 1.5);
}

TEST(Config, EmptyFileKeepsDefaultsAndMissingFileIsInputError) {
  const auto file = writeFile("empty.yaml", "# nothing here\n");
  ConfigSources s;
  s.files = {file};
  EXPECT_EQ(configToYaml(loadConfig(s)), configToYaml(Config{}));
  s.files = {"/nonexistent/footfall.yaml"};
  EXPECT_NE(errorOf([&] { loadConfig(s); }, ErrorCategory::Input).find("/nonexistent/footfall.yaml"), std::string::npos);
  ConfigSources r;
  r.robot = "asimo";
  const std::string msg = errorOf([&] { loadConfig(r); }, ErrorCategory::Input);
  EXPECT_NE(msg.find("unknown robot 'asimo'"), std::string::npos);
  EXPECT_NE(msg.find("atlas"), std::string::npos);
}
