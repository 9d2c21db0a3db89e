#include "unshake/sensor/lens.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Newton's method converges in a handful of steps on real lenses; past this many the model
// folds (no inverse) or the point lies beyond the calibrated field.
constexpr int kMaxNewtonSteps = 50;

// Kannala–Brandt: θd(θ) and its derivative.
double FisheyeThetaD(const std::array<double, 5>& k, double theta) {
  const double t2 = theta * theta;
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

double FisheyeThetaDSlope(const std::array<double, 5>& k, double theta) {
  const double t2 = theta * theta;
  return 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
}

Eigen::Vector2d FisheyeDistort(const std::array<double, 5>& k, const Eigen::Vector3d& ray) {
  const double rho = std::hypot(ray.x(), ray.y());
  const double theta = std::atan2(rho, ray.z());
  // On the axis θd/ρ tends to 1/z (θ ≈ ρ/z).
  if (rho < 1e-15 * std::fabs(ray.z())) return ray.head<2>() / ray.z();
  return (FisheyeThetaD(k, theta) / rho) * ray.head<2>();
}

Eigen::Vector3d FisheyeUndistort(const std::array<double, 5>& k, const Eigen::Vector2d& d) {
  const double theta_d = d.norm();
  if (theta_d < 1e-15) return {d.x(), d.y(), 1.0};
  // Newton from θ = θd; past the field a lens folds (θd stops growing), and there a point has
  // no ray: the root must lie where the slope is positive, within 180°.
  double theta = theta_d;
  for (int i = 0; i < kMaxNewtonSteps; ++i) {
    const double slope = FisheyeThetaDSlope(k, theta);
    if (!(slope > 0)) break;
    const double step = (FisheyeThetaD(k, theta) - theta_d) / slope;
    theta -= step;
    if (!(theta >= 0)) break;
    if (std::fabs(step) < 1e-15 * (1 + theta)) {
      if (!(theta <= M_PI && FisheyeThetaDSlope(k, theta) > 0)) break;
      const double s = std::sin(theta) / theta_d;
      return {s * d.x(), s * d.y(), std::cos(theta)};
    }
  }
  return {kNaN, kNaN, kNaN};
}

// Brown–Conrady of normalized undistorted (a, b), with its Jacobian when asked.
Eigen::Vector2d BrownConrady(const std::array<double, 5>& c, const Eigen::Vector2d& u,
                             Eigen::Matrix2d* jacobian = nullptr) {
  const double k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3], k3 = c[4];
  const double a = u.x(), b = u.y(), r2 = a * a + b * b;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (jacobian) {
    const double radial_slope = k1 + r2 * (2 * k2 + r2 * 3 * k3);  // d radial / d r²
    *jacobian << radial + 2 * a * a * radial_slope + 2 * p1 * b + 6 * p2 * a,
        2 * a * b * radial_slope + 2 * p1 * a + 2 * p2 * b,
        2 * a * b * radial_slope + 2 * p1 * a + 2 * p2 * b,
        radial + 2 * b * b * radial_slope + 6 * p1 * b + 2 * p2 * a;
  }
  return {a * radial + 2 * p1 * a * b + p2 * (r2 + 2 * a * a),
          b * radial + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b};
}

Eigen::Vector3d BrownConradyUndistort(const std::array<double, 5>& c, const Eigen::Vector2d& d) {
  Eigen::Vector2d u = d;
  for (int i = 0; i < kMaxNewtonSteps; ++i) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = BrownConrady(c, u, &jacobian) - d;
    if (!(jacobian.determinant() > 0)) break;  // folded: the map turns the plane over here
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    u -= step;
    if (step.norm() < 1e-15 * (1 + u.norm())) return {u.x(), u.y(), 1.0};
  }
  return {kNaN, kNaN, kNaN};
}

}  // namespace

Eigen::Vector2d LensDistortion::Distort(const Eigen::Vector3d& ray) const {
  switch (model) {
    case LensModel::kFisheye:
      return FisheyeDistort(coeffs, ray);
    case LensModel::kBrownConrady:
      if (!(ray.z() > 0)) return {kNaN, kNaN};
      return BrownConrady(coeffs, ray.head<2>() / ray.z());
    case LensModel::kPinhole:
      break;
  }
  return ray.head<2>() / ray.z();
}

Eigen::Vector3d LensDistortion::Undistort(const Eigen::Vector2d& distorted) const {
  switch (model) {
    case LensModel::kFisheye:
      return FisheyeUndistort(coeffs, distorted);
    case LensModel::kBrownConrady:
      return BrownConradyUndistort(coeffs, distorted);
    case LensModel::kPinhole:
      break;
  }
  return {distorted.x(), distorted.y(), 1.0};
}

void LensDistortion::Validate() const {
  for (double c : coeffs) Require(std::isfinite(c), "lens: distortion coefficients must be finite");
  if (model == LensModel::kFisheye) {
    Require(coeffs[4] == 0, "lens: the fisheye model takes four coefficients k1..k4");
  }
  if (model == LensModel::kPinhole) {
    for (double c : coeffs)
      Require(c == 0, "lens: a pinhole camera has no distortion coefficients");
  }
}

std::string LensModelName(LensModel model) {
  switch (model) {
    case LensModel::kFisheye:
      return "fisheye";
    case LensModel::kBrownConrady:
      return "brown-conrady";
    case LensModel::kPinhole:
      break;
  }
  return "pinhole";
}

LensModel ParseLensModel(const std::string& name) {
  if (name == "pinhole" || name == "none") return LensModel::kPinhole;
  if (name == "fisheye" || name == "opencv_fisheye" || name == "kannala-brandt") {
    return LensModel::kFisheye;
  }
  if (name == "brown-conrady" || name == "brown_conrady" || name == "opencv_standard" ||
      name == "radtan") {
    return LensModel::kBrownConrady;
  }
  throw std::invalid_argument("unknown lens model \"" + name +
                              "\" (known: pinhole, fisheye or opencv_fisheye, brown-conrady or "
                              "opencv_standard)");
}

int LensCoefficientCount(LensModel model) {
  switch (model) {
    case LensModel::kFisheye:
      return 4;
    case LensModel::kBrownConrady:
      return 5;
    case LensModel::kPinhole:
      break;
  }
  return 0;
}

}  // namespace unshake
