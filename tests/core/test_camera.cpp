#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/camera.hpp"
#include "footfall/core/error.hpp"

using namespace footfall;

TEST(PinholeCamera, FovGivesExpectedFocalLength) {
  const auto cam = PinholeCamera::fromFov(512, 512, degToRad(80), degToRad(80));
  EXPECT_NEAR(cam.fx, 256.0 / std::tan(degToRad(40)), 1e-9);
  EXPECT_DOUBLE_EQ(cam.cx, 255.5);
  // The image edge (pixel boundary at u = -0.5) sits at half the field of view.
  EXPECT_NEAR(std::atan((cam.cx + 0.5) / cam.fx), degToRad(40), 1e-12);
}

TEST(PinholeCamera, ProjectUnprojectRoundTrip) {
  const auto cam = PinholeCamera::fromK((Eigen::Matrix3d() << 600, 0, 310, 0, 605, 245, 0, 0, 1).finished(), 640, 480);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), z(0.3, 8.0);
  for (int i = 0; i < 200; ++i) {
    const double uu = u(rng), vv = v(rng), zz = z(rng);
    const Eigen::Vector3d p = cam.unproject(uu, vv, zz);
    EXPECT_NEAR(p.z(), zz, 1e-12);
    const auto uv = cam.project(p);
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(uv->x(), uu, 1e-9);
    EXPECT_NEAR(uv->y(), vv, 1e-9);
    EXPECT_TRUE(cam.inImage(*uv));
  }
  EXPECT_FALSE(cam.project({0, 0, -1}).has_value());
  EXPECT_FALSE(cam.project({0, 0, 0}).has_value());
  EXPECT_FALSE(cam.inImage({-1.0, 10}));
  EXPECT_TRUE(cam.K().isApprox((Eigen::Matrix3d() << 600, 0, 310, 0, 605, 245, 0, 0, 1).finished()));
}

TEST(PinholeCamera, ScaledKeepsRaysThroughPixelCentres) {
  const auto cam = PinholeCamera::fromFov(640, 480, degToRad(90), degToRad(70));
  const auto half = cam.scaled(0.5);
  EXPECT_EQ(half.width, 320);
  EXPECT_EQ(half.height, 240);
  // Pixel (1,1) at full size and the centre of the 2x2 block (0.5,0.5 -> 0) agree in direction.
  const Eigen::Vector3d r_full = cam.ray(0.5, 0.5), r_half = half.ray(0.0, 0.0);
  EXPECT_NEAR(r_full.x(), r_half.x(), 1e-12);
  EXPECT_NEAR(r_full.y(), r_half.y(), 1e-12);
}

TEST(PinholeCamera, ValidationNamesTheProblem) {
  PinholeCamera c;
  c.width = 10;
  c.height = 10;
  c.fx = 0;
  c.fy = 1;
  try {
    c.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos);
  }
  EXPECT_THROW(PinholeCamera::fromFov(0, 10, 1, 1), Error);
  EXPECT_THROW(PinholeCamera::fromFov(10, 10, 4, 1), Error);
}

TEST(StereoRig, DisparityDepthRoundTripAndErrorModel) {
  StereoRig rig{PinholeCamera::fromFov(1024, 1024, degToRad(80), degToRad(80)), 0.07};
  rig.validate();
  for (double z : {0.5, 1.0, 2.0, 4.0}) {
    const double d = rig.disparityFromDepth(z);
    EXPECT_NEAR(rig.depthFromDisparity(d), z, 1e-12);
  }
  EXPECT_TRUE(std::isnan(rig.depthFromDisparity(0)));
  EXPECT_TRUE(std::isnan(rig.disparityFromDepth(-1)));
  // sigma_z = z^2 sigma_d / (f B): at 2 m with 0.25 px this is about 2.3 cm for the SL head
  // (f = 610 px, B = 0.07 m), the order of the paper's ~4 cm single-frame error.
  const double s = rig.depthSigma(2.0, 0.25);
  EXPECT_NEAR(s, 4.0 * 0.25 / (rig.left.fx * 0.07), 1e-15);
  EXPECT_GT(s, 0.020);
  EXPECT_LT(s, 0.026);
  // The model matches the finite difference of depth over a disparity step.
  const double d2 = rig.disparityFromDepth(2.0);
  EXPECT_NEAR(rig.depthFromDisparity(d2 - 0.25) - 2.0, s, 0.02 * s);
  StereoRig bad{rig.left, 0.0};
  EXPECT_THROW(bad.validate(), Error);
}
