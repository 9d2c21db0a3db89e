// Photo series of a rotating camera for the intrinsics-and-axes calibration tests: a flat
// "world" picture seen through a camera that turns as a real gyro log says. A planar scene
// seen from a rotating camera is exactly a homography, so the series has a known answer.
#pragma once

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake::testing {

struct RotatedViews {
  std::vector<cv::Mat> photos;  // linear, the camera's size
  double max_angle_deg = 0;     // the largest turn away from the world picture's axis
};

// Views of `world` (linear) at camera times `times_ns` for `camera` (fx, cam_from_imu, time
// offset as given). The world picture sits at focal length `world_fx` on the optical axis of
// the middle photo; rays outside it see black.
inline RotatedViews RenderRotatedViews(const cv::Mat& world, double world_fx, const ImuLog& log,
                                       const Camera& camera, const std::vector<int64_t>& times_ns) {
  GyroIntegrationOptions integration = GyroIntegrationOptions::FromCamera(camera);
  int64_t lo = times_ns.front(), hi = times_ns.front();
  for (int64_t t : times_ns) lo = std::min(lo, t), hi = std::max(hi, t);
  const CameraMotion motion = CameraMotion::FromGyro(log, lo, hi, integration);
  const int64_t t_mid = times_ns[times_ns.size() / 2];
  Eigen::Matrix3d k_world;
  k_world << world_fx, 0, (world.cols - 1) / 2.0, 0, world_fx, (world.rows - 1) / 2.0, 0, 0, 1;
  const Eigen::Matrix3d k_inv = camera.K().inverse();
  RotatedViews out;
  for (int64_t t : times_ns) {
    // Pixel x of this view sees the world ray R(t_mid)^T R(t) K^-1 x.
    const Eigen::Matrix3d r = motion.RefFromCam(t_mid, t);
    const Eigen::AngleAxisd aa(r);
    out.max_angle_deg = std::max(out.max_angle_deg, aa.angle() * 180 / M_PI);
    const Eigen::Matrix3d h = k_world * r * k_inv;  // view pixel -> world pixel
    cv::Mat hm(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) hm.at<double>(i, j) = h(i, j);
    }
    cv::Mat view;
    cv::warpPerspective(world, view, hm, cv::Size(camera.width, camera.height),
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
    out.photos.push_back(view);
  }
  return out;
}

}  // namespace unshake::testing
