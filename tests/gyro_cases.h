// Simulated photo cases from real photos and real gyro windows, shared by the end-to-end tests.
#pragma once

#include <string>
#include <vector>

#include "unshake/image/image_io.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"

namespace unshake::testing {

struct GyroCase {
  std::string name;
  cv::Mat sharp, blurred;  // linear; blurred is noisy and 8-bit quantized
  Camera camera;
  Exposure exposure;
};

// Blurs `sharp` with the log's motion over [start, start + exposure] (camera = IMU clock here).
inline GyroCase MakeGyroCase(const std::string& name, const cv::Mat& sharp, const ImuLog& log,
                             int64_t start_ns, double exposure_s, double fx, double readout_s,
                             double noise_sigma, uint64_t seed) {
  GyroCase g;
  g.name = name;
  g.sharp = sharp;
  g.camera = CentredCamera(sharp.cols, sharp.rows, fx, readout_s);
  g.exposure.start_ns = start_ns;
  g.exposure.duration_ns = SecondsToNs(exposure_s);
  g.exposure.readout_ns = g.camera.readout_ns;
  const CameraMotion motion = CameraMotion::FromGyro(log, start_ns, g.exposure.end_ns(), {});
  SimulateOptions o;
  o.noise_sigma = noise_sigma;
  o.seed = seed;
  g.blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, g.camera, g.exposure, o));
  return g;
}

}  // namespace unshake::testing
