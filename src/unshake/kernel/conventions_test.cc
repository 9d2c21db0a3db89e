// Known-answer kernels from an independent implementation of DESIGN.md
// (../shared/data/conventions): non-identity imu_to_camera, a time offset, rolling shutter.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "unshake/kernel/kernel_field.h"
#include "unshake/kernel/kernel_io.h"
#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

TEST(Conventions, KernelsMatchTheIndependentImplementation) {
  UNSHAKE_REQUIRE_DATA(dir, "conventions");
  const Camera camera = ReadCameraJson(dir / "camera.json");
  std::ifstream exposure_file(dir / "exposure.json");
  const nlohmann::json e = nlohmann::json::parse(exposure_file);
  Exposure exposure;
  exposure.start_ns = SecondsToNs(e["exposure_start_s"].get<double>());
  exposure.duration_ns = SecondsToNs(e["exposure_s"].get<double>());
  exposure.readout_ns = camera.readout_ns;
  const ImuLog log = ReadImuLog(dir / "imu.csv");
  const CameraMotion motion = CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(),
                                                     GyroIntegrationOptions::FromCamera(camera));
  std::ifstream list_file(dir / "kernels.json");
  const nlohmann::json list = nlohmann::json::parse(list_file);
  ASSERT_EQ(list.size(), 5u);
  for (const auto& item : list) {
    const int x = item["x"], y = item["y"];
    SCOPED_TRACE("kernel at " + std::to_string(x) + "," + std::to_string(y));
    const cv::Mat expected =
        ReadKernel(dir / ("kernel_x" + std::to_string(x) + "_y" + std::to_string(y) + ".csv"));
    const cv::Mat ours = RasterizePsf(DenseTrajectory(motion, camera, exposure, {x, y}));
    const Eigen::Vector2d c = KernelCentroid(ours);
    EXPECT_NEAR(c.x(), item["centroid_dx"].get<double>(), 0.25);
    EXPECT_NEAR(c.y(), item["centroid_dy"].get<double>(), 0.25);
    EXPECT_GE(KernelCorrelation(ours, expected), 0.95);
  }
}

}  // namespace
}  // namespace unshake
