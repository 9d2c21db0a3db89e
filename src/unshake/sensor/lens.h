// A lens's distortion in OpenCV's two models: where a ray through the camera centre lands on
// the normalized image plane, before K. Pinhole (no distortion) unless a camera file says so.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace unshake {

enum class LensModel {
  kPinhole,
  kFisheye,  // OpenCV cv::fisheye (Kannala–Brandt): θd = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸)
  kBrownConrady,  // OpenCV's standard model: radial k1, k2, k3 and tangential p1, p2
};

struct LensDistortion {
  LensModel model = LensModel::kPinhole;
  // Fisheye: k1, k2, k3, k4 (the fifth is 0). Brown–Conrady: k1, k2, p1, p2, k3 (OpenCV's order).
  std::array<double, 5> coeffs{};

  bool is_pinhole() const { return model == LensModel::kPinhole; }
  // The distorted normalized coordinates of a ray (any positive scale; x right, y down, z
  // forward). Fisheye takes rays beyond 90° from the axis; Brown–Conrady gives NaN for z <= 0.
  Eigen::Vector2d Distort(const Eigen::Vector3d& ray) const;
  // The ray (positive scale) that lands at distorted normalized coordinates `distorted`; NaN
  // where the model cannot be inverted there (it folds back before that radius).
  Eigen::Vector3d Undistort(const Eigen::Vector2d& distorted) const;
  // Throws std::invalid_argument unless the coefficients are finite and fit the model.
  void Validate() const;
};

// "pinhole", "fisheye", "brown-conrady".
std::string LensModelName(LensModel model);
// Those names, and OpenCV's and Gyroflow's ("opencv_fisheye", "opencv_standard"); throws
// std::invalid_argument naming the known ones.
LensModel ParseLensModel(const std::string& name);
// How many coefficients the model takes (0, 4, 5).
int LensCoefficientCount(LensModel model);

}  // namespace unshake
