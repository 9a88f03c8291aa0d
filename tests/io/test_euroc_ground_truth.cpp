#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/io/stereo_dataset.hpp"

namespace footfall::io {
namespace {

TEST(EurocGroundTruth, ReadsPositionsAndWxyzQuaternionsInSeconds) {
  const auto file = test::tempDir("euroc-gt") / "data.csv";
  std::ofstream(file) << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_x, v_y, v_z\r\n"
                      << "1403715274302142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641,0.01,0.02,0.03\r\n"
                      << "1403715274307143168,0.878610,2.142470,0.947260,0.0,0.0,0.0,1.0,0,0,0\r\n";
  const auto poses = readEurocGroundTruthCsv(file);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses[0].first, 1403715274.302142976, 1e-6);
  EXPECT_TRUE(poses[0].second.translation().isApprox(Eigen::Vector3d(0.878612, 2.142470, 0.947262)));
  const Eigen::Quaterniond q(0.060514, -0.828459, -0.058956, -0.553641);  // w first in EuRoC
  EXPECT_LT((poses[0].second.linear() - q.normalized().toRotationMatrix()).norm(), 1e-9);
  // q = (0, 0, 0, 1): 180 deg about z.
  EXPECT_NEAR(poses[1].second.linear()(0, 0), -1.0, 1e-12);
}

TEST(EurocGroundTruth, AMalformedRowNamesFileAndLine) {
  const auto dir = test::tempDir("euroc-gt-bad");
  std::ofstream(dir / "short.csv") << "#header\n1403715274302142976,0.8,2.1,0.9,1.0,0.0\n";
  std::ofstream(dir / "norm.csv") << "1403715274302142976,0.8,2.1,0.9,2.0,0.0,0.0,0.0\n";
  for (const char* name : {"short.csv", "norm.csv"}) {
    try {
      readEurocGroundTruthCsv(dir / name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::Input);
      EXPECT_NE(std::string(e.what()).find(std::string(name) + ":"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(readEurocGroundTruthCsv(dir / "missing.csv"), Error);
}

}  // namespace
}  // namespace footfall::io
