// The scenes of bench/region_check_bench and bench/ghost_bench (docs/guard.md): the DeepGyro
// Shield tablet's frame 3 as docs/photo.md restores it, and kodak photos whose left quarter is
// near while the lens swings behind the centre of rotation (the parallax one depth misses).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>

#include "unshake/image/image_io.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"

namespace unshake {

inline std::string ShieldDir() {
  return std::string(UNSHAKE_DATA_DIR) + "/deepgyro/raw_shield_tablet";
}
inline cv::Mat ReadShieldFrame3() { return ReadImage(ShieldDir() + "/images/0003.jpg"); }
inline ImuLog ReadShieldLog() { return ReadImuLog(ShieldDir() + "/imu/imu.txt"); }

// docs/photo.md's command for frame 3 (calibration.txt's numbers; the noise as given there).
inline PhotoOptions ShieldFrame3Options() {
  PhotoOptions o;
  Camera& c = o.camera;
  c.width = 1920, c.height = 1080, c.fx = c.fy = 1558.6899, c.cx = 939.6533, c.cy = 518.4131;
  c.readout_ns = SecondsToNs(0.0244944), c.time_offset_ns = SecondsToNs(0.017552017);
  c.cam_from_imu << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  o.exposure = Exposure{SecondsToNs(767.767659), SecondsToNs(0.02), c.readout_ns};
  o.translation.source = TranslationOptions::Source::kRotationCentre;
  o.translation.rotation_centre_cam_m = Eigen::Vector3d(0, 0, -0.5);
  o.translation.depth = SceneDepth::Constant(2.32);
  o.deconv.noise_sigma = 0.01;
  return o;
}

// The k-th photo of a run (`sharp`'s size, fx 600, 20 ms readout, a window of the phone log
// starting at `log_start_s`): the lens `swing_m` behind the centre of rotation, the left
// quarter at `near_depth_m` and the rest at `far_depth_m`. The log is right, so its check is
// off: the kernels' depths are the question.
inline PhotoOptions NearQuarterOptions(const cv::Mat& sharp, std::size_t k, double log_start_s,
                                       double exposure_s, double swing_m, double near_depth_m,
                                       double far_depth_m) {
  PhotoOptions o;
  Camera& camera = o.camera;
  camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 600;
  camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
  camera.readout_ns = SecondsToNs(0.02);
  const double at = 20 + std::fmod(23.7 * k, 150.0);
  o.exposure = Exposure{SecondsToNs(log_start_s + at), SecondsToNs(exposure_s), camera.readout_ns};
  o.translation.source = TranslationOptions::Source::kRotationCentre;
  o.translation.rotation_centre_cam_m = Eigen::Vector3d(0, 0, -swing_m);
  o.translation.depth =
      SceneDepth::Grid(4, 1, {near_depth_m, far_depth_m, far_depth_m, far_depth_m});
  o.guard.check_log = false;
  return o;
}

}  // namespace unshake
