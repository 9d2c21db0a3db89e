// The physical ranges of a camera's fields (issue 16, "Limits before work"): a value outside is
// a typo, a unit mix-up or a forged file, and every later step (kernel sizes, lens inversion,
// clock arithmetic) would turn it into a crash, a hang or a huge allocation.
#pragma once

#include <string>

#include "unshake/sensor/camera.h"

namespace unshake {

// A side of up to 65536 px: the largest sensors are ~14000 px wide; a panorama may be wider.
constexpr int kMaxCameraSidePx = 65536;
// fx, fy as multiples of the larger side: 0.01 is a field of view past 179°, beyond any fisheye's
// pinhole-equivalent focal length; 1000 is under 0.06°, a 2000 mm lens on a phone sensor.
constexpr double kMinFocalPerSide = 0.01, kMaxFocalPerSide = 1000;
// The principal point within one frame of the frame (crops and shifted sensors move it, but
// never off the lens's image).
constexpr double kPrincipalPointMarginSides = 1.0;
// Rolling-shutter readout up to 1 s (phones read out in 5-40 ms; slow scientific sensors ~0.3 s).
constexpr double kMaxReadoutS = 1.0;
// Clock offset up to 9e9 s: int64 nanoseconds hold ±9.22e9 s (an epoch time is ~1.7e9 s).
constexpr double kMaxTimeOffsetS = 9e9;
// Distortion coefficients: radial terms (Brown–Conrady k1 k2 k3, fisheye k1..k4) up to 100 in
// magnitude, tangential p1 p2 up to 1 (a decentring of a whole normalized unit). Real lenses fit
// with |k| < 10 and |p| < 0.01; the fold check (Camera::Validate) bounds the rest.
constexpr double kMaxRadialCoefficient = 100, kMaxTangentialCoefficient = 1;

// Throws std::invalid_argument naming the field, its value and its range, e.g.
// "camera: fx = 1e+12 px is outside [19.2, 1.92e+06] px (0.01 to 1000 times the larger side)".
void RequireCameraInRange(const Camera& camera);

// The same for one number of a camera file before it is converted (a width of 1e300 cannot be
// cast to int): throws ParseError naming `file`, the field, the value and the range.
void RequireFieldInRange(const std::string& file, const std::string& field, double value,
                         double min, double max, const std::string& unit);

}  // namespace unshake
