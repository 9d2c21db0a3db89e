#include "unshake/sensor/camera_limits.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// "fx = 1e+12 px is outside [19.2, 1.92e+06] px"; empty where `value` is inside.
std::string OutOfRange(const std::string& field, double value, double min, double max,
                       const std::string& unit) {
  if (std::isfinite(value) && value >= min && value <= max) return "";
  const std::string u = unit.empty() ? "" : " " + unit;
  return field + " = " + Number(value) + u + " is outside [" + Number(min) + ", " + Number(max) +
         "]" + u;
}

void Check(const std::string& field, double value, double min, double max, const std::string& unit,
           const std::string& why) {
  const std::string what = OutOfRange(field, value, min, max, unit);
  if (!what.empty())
    throw std::invalid_argument("camera: " + what + (why.empty() ? "" : " (" + why + ")"));
}

}  // namespace

void RequireFieldInRange(const std::string& file, const std::string& field, double value,
                         double min, double max, const std::string& unit) {
  const std::string what = OutOfRange("\"" + field + "\"", value, min, max, unit);
  if (!what.empty()) throw ParseError(file, 0, what);
}

void RequireCameraInRange(const Camera& c) {
  Check("width", c.width, 1, kMaxCameraSidePx, "px", "");
  Check("height", c.height, 1, kMaxCameraSidePx, "px", "");
  const double side = std::max(c.width, c.height);
  const std::string focal_why = Number(kMinFocalPerSide) + " to " + Number(kMaxFocalPerSide) +
                                " times the larger side, " + Number(side) + " px";
  Check("fx", c.fx, kMinFocalPerSide * side, kMaxFocalPerSide * side, "px", focal_why);
  Check("fy", c.fy, kMinFocalPerSide * side, kMaxFocalPerSide * side, "px", focal_why);
  const double margin = kPrincipalPointMarginSides * side;
  Check("cx", c.cx, -margin, c.width - 1 + margin, "px", "within one frame of the frame");
  Check("cy", c.cy, -margin, c.height - 1 + margin, "px", "within one frame of the frame");
  Check("readout_s", c.readout_ns * 1e-9, 0, kMaxReadoutS, "s", "");
  Check("time_offset_s", c.time_offset_ns * 1e-9, -kMaxTimeOffsetS, kMaxTimeOffsetS, "s", "");
  const bool brown = c.lens.model == LensModel::kBrownConrady;
  static const char* const kBrownNames[] = {"k1", "k2", "p1", "p2", "k3"};  // OpenCV's order
  static const char* const kFisheyeNames[] = {"k1", "k2", "k3", "k4", "k5"};
  for (int i = 0; i < LensCoefficientCount(c.lens.model); ++i) {
    const bool tangential = brown && (i == 2 || i == 3);
    const double limit = tangential ? kMaxTangentialCoefficient : kMaxRadialCoefficient;
    const std::string name = (brown ? kBrownNames : kFisheyeNames)[i];
    Check("distortion coefficient " + name, c.lens.coeffs[i], -limit, limit, "", "");
  }
}

}  // namespace unshake
