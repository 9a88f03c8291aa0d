#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/regions_json.hpp"

using namespace footfall;

namespace {
Heightmap sampleMap() {
  auto map = Heightmap::allocate(GridGeometry::covering(-0.5, 0.7, 0.1, 0.9, 0.02), "humanoid");
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if ((r + c) % 7 == 0) continue;  // leave some unknown
      map.height(r, c) = 0.01f * r - 0.003f * c;
      map.variance(r, c) = 1e-4f * (r % 5);
      map.observations(r, c) = r * 100 + c;
      map.normal_x(r, c) = 0.1f;
      map.normal_y(r, c) = 0.0f;
      map.normal_z(r, c) = std::sqrt(1.0f - 0.01f);
    }
  return map;
}
}  // namespace

TEST(HeightmapIo, RoundTripKeepsEveryLayerAndNaN) {
  const auto dir = test::tempDir("hm-io");
  const Heightmap map = sampleMap();
  io::writeHeightmap(dir / "map.yaml", map);
  EXPECT_TRUE(std::filesystem::exists(dir / "map.height.tiff"));
  const Heightmap back = io::readHeightmap(dir / "map.yaml");
  EXPECT_EQ(back.geometry, map.geometry);
  EXPECT_EQ(back.frame, "humanoid");
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (std::isnan(map.height(r, c))) {
        EXPECT_TRUE(std::isnan(back.height(r, c)));
        continue;
      }
      EXPECT_EQ(back.height(r, c), map.height(r, c));
      EXPECT_EQ(back.variance(r, c), map.variance(r, c));
      EXPECT_EQ(back.observations(r, c), map.observations(r, c));
      EXPECT_EQ(back.normal_x(r, c), map.normal_x(r, c));
    }
  io::writeHeightmap(dir / "map.yaml", back);  // overwriting our own output is fine
}

TEST(HeightmapIo, ErrorsNameTheProblem) {
  const auto dir = test::tempDir("hm-io-bad");
  EXPECT_THROW(io::readHeightmap(dir / "missing.yaml"), Error);
  std::ofstream(dir / "user.yaml") << "my: notes\n";
  try {
    io::writeHeightmap(dir / "user.yaml", sampleMap());
    FAIL() << "overwrote a user file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("refusing to overwrite"), std::string::npos);
  }
  std::ifstream check(dir / "user.yaml");
  std::string line;
  std::getline(check, line);
  EXPECT_EQ(line, "my: notes");
  EXPECT_THROW(io::readHeightmap(dir / "user.yaml"), Error);

  io::writeHeightmap(dir / "m.yaml", sampleMap());
  std::filesystem::remove(dir / "m.variance.tiff");
  try {
    io::readHeightmap(dir / "m.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.variance.tiff"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "bad.yaml") << "footfall_heightmap: 1\nresolution_m: [\n";
  EXPECT_THROW(io::readHeightmap(dir / "bad.yaml"), Error);
}

TEST(RegionsJson, RoundTripAndErrors) {
  RegionSet set;
  SafeRegion r;
  r.id = 7;
  r.plane = Plane::fromSlope(0.1, 0, 0.2);
  r.polygon = ConvexPolygon2::rectangle(0.4, 0.2, {1.0, 0.0});
  r.A.resize(2, 3);
  r.A << 1, 0, 0.01, 0, 0, 1;
  r.b = Eigen::Vector2d(1.1, 0.39);
  r.yaw_min_rad = -0.39;
  r.yaw_max_rad = 0.39;
  r.area_m2 = r.polygon.area();
  r.mean_observations = 12.5;
  set.regions.push_back(r);
  const auto dir = test::tempDir("regions");
  io::writeRegions(dir / "regions.json", set);
  const RegionSet back = io::readRegions(dir / "regions.json");
  ASSERT_EQ(back.regions.size(), 1u);
  const SafeRegion& b = back.regions[0];
  EXPECT_EQ(b.id, 7);
  EXPECT_TRUE(b.plane.normal.isApprox(r.plane.normal, 1e-12));
  EXPECT_NEAR(b.heightAt(1.3, 0.4), r.heightAt(1.3, 0.4), 1e-12);
  EXPECT_TRUE(b.A.isApprox(r.A));
  EXPECT_TRUE(b.b.isApprox(r.b));
  EXPECT_NEAR(b.polygon.area(), 0.08, 1e-12);
  EXPECT_DOUBLE_EQ(b.mean_observations, 12.5);

  Json j = io::regionsToJson(set);
  j["regions"][0]["b"] = Json::array({1.0});
  try {
    io::regionsFromJson(j, "x.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("regions[0]"), std::string::npos) << e.what();
  }
  j = io::regionsToJson(set);
  j["regions"][0]["plane"]["normal"] = Json::array({0, 0, "up"});
  EXPECT_THROW(io::regionsFromJson(j, "x.json"), Error);
  EXPECT_THROW(io::regionsFromJson(Json::object(), "x.json"), Error);
}
