// Safety of the regions on the simulator's ground-truth heightmaps of every course preset and of
// random courses seeds 1-20 (issue acceptance): no foot placement a region allows may be left
// unsupported by the true terrain, up to one grid cell (edges and cracks narrower than a cell,
// which a 1 cm heightmap cannot show). Same evaluation as `footfall eval regions`, with coarser
// foot-centre and yaw sampling to keep the run short. Usefulness on every course: coverage of
// the truly steppable block tops >= 0.8, region planes within 1 deg / 5 mm where the foot stands.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "footfall/closedloop/course_truth.hpp"
#include "footfall/footfall_config.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/reference_path.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/terrain/evaluation.hpp"
#include "footfall/terrain/segmentation.hpp"

namespace footfall::terrain {
namespace {

struct CourseCase {
  std::string name;
  int seed = 1;
  bool remove_ground = true;
  bool coverage = true;
};

struct CourseResult {
  std::string label;
  std::size_t regions = 0;
  RegionSetEval eval;
};

CourseResult evaluateCourse(const CourseCase& cc, const Config& base) {
  const sim::World world(sim::loadCourse(cc.name, configDirectory() / "courses", cc.seed, base.sim.difficulty, base.robot));
  const sim::Course& course = world.course();
  const GridGeometry grid = GridGeometry::covering(course.extent[0], course.extent[1], course.extent[2], course.extent[3], 0.01);
  const Heightmap map = sim::groundTruthHeightmap(world.staticScene(), grid, 1);
  TerrainConfig tc = base.terrain;
  tc.remove_ground = cc.remove_ground;
  tc.threads = 1;
  const SegmentationResult seg = segmentTerrain(map, tc, base.robot.foot);
  const GroundTruthQuery truth = closedloop::courseTruth(world);
  RegionEvalOptions opt;
  opt.sample_spacing_m = 0.02;
  opt.yaw_samples = 3;
  opt.edge_tolerance_m = 0.01;
  opt.gap_tolerance_m = 0.01;
  opt.max_slope_deg = tc.max_slope_deg;
  opt.heading_rad = tc.course_heading_rad;
  opt.yaw_half_range_rad = tc.yaw_half_range_rad;
  if (cc.coverage) {
    opt.coverage_box = course.extent;
    opt.coverage_spacing_m = 0.02;  // a foot-centre strip on a 0.2 m block is 2 cm wide: coarser sampling is noise
  }
  CourseResult out;
  out.label = cc.name == "random" ? "random seed " + std::to_string(cc.seed) : cc.name;
  out.regions = seg.regions.regions.size();
  out.eval = evaluateRegions(seg.regions, truth, contactPatch(base.robot.foot), opt);
  return out;
}

void expectSafe(const std::vector<CourseCase>& cases) {
  ConfigSources sources;
  sources.robot = "atlas";
  const Config base = loadConfig(sources);

  std::vector<CourseResult> results(cases.size());
  std::vector<std::string> errors(cases.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < cases.size(); i = next++) {
      try {
        results[i] = evaluateCourse(cases[i], base);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  std::thread helper(work);
  work();
  helper.join();

  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].name + " seed " + std::to_string(cases[i].seed));
    ASSERT_TRUE(errors[i].empty()) << errors[i];
    const RegionSetEval& e = results[i].eval;
    // One foot-centre sample cell (2 cm x 2 cm) of slack over the whole course.
    EXPECT_LE(e.unsupported_area_m2, 0.0004) << results[i].label << ": " << e.unsupported_area_m2 << " m^2 unsupported of "
                                              << e.foot_centre_area_m2;
    if (cases[i].name != "flat") {
      EXPECT_GT(results[i].regions, 0u) << results[i].label;
    }
    if (cases[i].coverage) {
      EXPECT_GE(e.coverage, 0.8) << results[i].label;
    }
    for (const RegionEval& r : e.regions) {
      EXPECT_LE(r.normal_error_deg, 1.0) << results[i].label << " region " << r.region_id;
      EXPECT_LE(r.height_error_m, 0.005) << results[i].label << " region " << r.region_id;
    }
  }
}

TEST(CourseSafety, PresetsAndRandomSeeds1To20HaveNoUnsupportedPlacements) {
  std::vector<CourseCase> cases;
  for (const auto& name : sim::coursePresetNames(configDirectory() / "courses")) {
    if (name == "random") continue;
    // stepping-stones: its platforms lie at floor level, so the floor is kept.
    cases.push_back({name, 1, name != "stepping-stones"});
  }
  // Seeds 6 and 13 have their own test below.
  for (int seed = 1; seed <= 20; ++seed)
    if (seed != 6 && seed != 13) cases.push_back({"random", seed, true});
  ASSERT_GE(cases.size(), 24u);
  expectSafe(cases);
}

// Seeds 6 and 13 allowed 0.0015 and 0.0030 m^2 of unsupported placements while a segment's
// plane band reached two to three cells into a neighbouring face a few degrees off (a 2.1 deg
// crease, a 6.4 deg crease with a height offset); exact cells now join only within
// terrain.exact_plane_distance_m of the plane (docs/results/segmentation.md).
TEST(CourseSafety, RandomSeeds6And13HaveNoUnsupportedPlacements) {
  expectSafe({{"random", 6, true}, {"random", 13, true}});
}

}  // namespace
}  // namespace footfall::terrain
