#include "unshake/motion/translation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "unshake/motion/camera_motion.h"
#include "unshake/motion/scene_depth.h"
#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

CameraMotion ConstantRate(const Eigen::Vector3d& rate) {
  return CameraMotion({0, 1000 * kMs}, {rate, rate});
}

// Yaw about a pivot d metres behind the lens: the lens swings on a circle about it. Rigid-body
// geometry, written out: at yaw θ the lens is at (d sin θ, 0, d cos θ - d) in the axes of θ = 0.
TEST(CameraTranslation, APivotBehindTheLensSwingsItOnACircle) {
  const double omega = 0.8, d = 0.25;
  CameraMotion motion = ConstantRate({0, omega, 0});
  motion.SetTranslation(CameraTranslation::AboutPivot({0, 0, -d}), SceneDepth::Constant(1));
  ASSERT_TRUE(motion.has_translation());
  const int64_t ref = 300 * kMs;
  for (int64_t t : {0 * kMs, 250 * kMs, 300 * kMs, 420 * kMs, 900 * kMs}) {
    const double theta = omega * (t - ref) * 1e-9;
    const Eigen::Vector3d expected(d * std::sin(theta), 0, d * std::cos(theta) - d);
    EXPECT_LT((motion.RefDisplacement(ref, t) - expected).norm(), 1e-12) << t;
  }
}

TEST(CameraTranslation, SamplesInterpolateCubicsExactly) {
  // c(t) = a t^3 + b t: a cubic, so Hermite interpolation from two samples is exact.
  const Eigen::Vector3d a(0.4, -1.0, 0.2), b(0.01, 0.02, -0.03);
  auto c = [&](double s) -> Eigen::Vector3d { return a * s * s * s + b * s; };
  auto v = [&](double s) -> Eigen::Vector3d { return 3 * a * s * s + b; };
  const CameraTranslation path =
      CameraTranslation::FromSamples({100 * kMs, 200 * kMs}, {c(0.1), c(0.2)}, {v(0.1), v(0.2)});
  for (double s : {0.1, 0.13, 0.17, 0.2}) {
    EXPECT_LT((path.PositionWorld(SecondsToNs(s)) - c(s)).norm(), 1e-12) << s;
  }
  // Outside: the edge velocity is held.
  EXPECT_LT((path.PositionWorld(SecondsToNs(0.3)) - (c(0.2) + 0.1 * v(0.2))).norm(), 1e-12);
  EXPECT_THROW(CameraTranslation::FromSamples({2, 1}, {b, b}, {b, b}), std::invalid_argument);
}

TEST(CameraTranslation, WorldSamplesAreSeenInTheReferenceCameraAxes) {
  // Turned a quarter turn about y, the camera faces world +x: moving along world +x it moves
  // forward, so half a second earlier it was 5 cm behind, -z in its own axes.
  CameraMotion motion = ConstantRate({0, M_PI / 2, 0});  // a quarter turn by 1 s
  const Eigen::Vector3d v(0.1, 0, 0);
  motion.SetTranslation(CameraTranslation::FromSamples({0, 1000 * kMs}, {0 * v, v}, {v, v}),
                        SceneDepth::Constant(2));
  const Eigen::Vector3d tau = motion.RefDisplacement(1000 * kMs, 500 * kMs);
  EXPECT_LT((tau - Eigen::Vector3d(0, 0, -0.05)).norm(), 1e-9);
}

TEST(CameraTranslation, AFarSceneOrNoTranslationMovesNothing) {
  CameraMotion motion = ConstantRate({0, 1, 0});
  EXPECT_FALSE(motion.has_translation());
  EXPECT_EQ(motion.RefDisplacement(0, 100 * kMs), Eigen::Vector3d::Zero());
  motion.SetTranslation(CameraTranslation::AboutPivot({0, 0, -0.2}), SceneDepth());
  EXPECT_FALSE(motion.has_translation());
  motion.SetTranslation(CameraTranslation(), SceneDepth::Constant(0.5));
  EXPECT_FALSE(motion.has_translation());
}

TEST(SceneDepth, AGridReproducesATiltedPlaneBetweenTileCentres) {
  // A plane's inverse depth is affine in the image: bilinear interpolation between the tile
  // centres must give it exactly.
  const int w = 400, h = 300, cols = 4, rows = 3;
  auto inverse = [](double x, double y) { return 1.0 + 0.002 * x - 0.001 * y; };
  std::vector<double> depth;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      depth.push_back(1.0 / inverse((i + 0.5) * w / cols - 0.5, (j + 0.5) * h / rows - 0.5));
    }
  }
  const SceneDepth grid = SceneDepth::Grid(cols, rows, depth);
  for (double x : {49.5, 120.0, 200.0, 349.5}) {
    for (double y : {49.5, 150.0, 249.5}) {
      EXPECT_NEAR(grid.InverseDepthAt({x, y}, w, h), inverse(x, y), 1e-12) << x << "," << y;
    }
  }
  // Beyond the outer centres it is held.
  EXPECT_NEAR(grid.InverseDepthAt({0, 0}, w, h), inverse(49.5, 49.5), 1e-12);
  EXPECT_NEAR(SceneDepth::Constant(4).InverseDepthAt({7, 9}, w, h), 0.25, 1e-15);
  EXPECT_EQ(SceneDepth().InverseDepthAt({7, 9}, w, h), 0.0);
  EXPECT_THROW(SceneDepth::Constant(0), std::invalid_argument);
  EXPECT_THROW(SceneDepth::Constant(1.000001e6), std::invalid_argument);
  EXPECT_THROW(SceneDepth::Constant(std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(SceneDepth::Constant(kMaxSceneDepthM));
  EXPECT_THROW(SceneDepth::Grid(2, 2, {1, 2, 3}), std::invalid_argument);
}

TEST(SceneDepth, ReadsAGridAndNamesTheBadLine) {
  const std::string dir = "unshake_scene_depth_test";
  const auto good = testing::WriteTestFile(dir, "good.csv", "# metres\n1,2,4\n0.5,1,2\n");
  const SceneDepth d = SceneDepth::ReadGrid(good);
  EXPECT_EQ(d.cols(), 3);
  EXPECT_EQ(d.rows(), 2);
  EXPECT_NEAR(d.MaxInverseDepth(), 2.0, 1e-15);
  EXPECT_EQ(d.Describe(), "grid 3x2, 0.5-4 m");
  auto read = [](const std::filesystem::path& p) { SceneDepth::ReadGrid(p); };
  testing::ExpectParseError(read, testing::WriteTestFile(dir, "ragged.csv", "1,2,4\n0.5,1\n"), 2,
                            "3 values");
  testing::ExpectParseError(read, testing::WriteTestFile(dir, "negative.csv", "1,2\n3,-2\n"), 2,
                            "(0, 1e6] m");
  // 1e300 m used to be read as a depth; beyond 1e6 m a scene is the far default.
  testing::ExpectParseError(read, testing::WriteTestFile(dir, "far.csv", "1,2\n1e300,2\n"), 2,
                            "(0, 1e6] m");
  EXPECT_NO_THROW(read(testing::WriteTestFile(dir, "limit.csv", "1e6\n")));
}

}  // namespace
}  // namespace unshake
