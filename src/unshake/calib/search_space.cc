#include "unshake/calib/search_space.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "unshake/util/errors.h"

namespace unshake {

CalibrationTargets CalibrationTargets::Parse(const std::string& list) {
  CalibrationTargets t;
  if (list.empty()) return t;
  t.time_offset = t.gyro_bias = t.readout = t.rotation_centre = false;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "time-offset")
      t.time_offset = true;
    else if (item == "gyro-bias")
      t.gyro_bias = true;
    else if (item == "readout")
      t.readout = true;
    else if (item == "rotation-centre" || item == "rotation-center")
      t.rotation_centre = true;
    else if (!item.empty()) {
      throw std::invalid_argument("--calibrate: unknown parameter '" + item +
                                  "' (expected time-offset, gyro-bias, readout, rotation-centre)");
    }
  }
  return t;
}

std::string CalibrationTargets::ToString() const {
  std::string s;
  auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ",";
    s += name;
  };
  add(time_offset, "time-offset");
  add(gyro_bias, "gyro-bias");
  add(readout, "readout");
  add(rotation_centre, "rotation-centre");
  return s;
}

void SearchSpaceOptions::Validate() const {
  Require(offset_range_ns >= 0, "offset_range_ns must not be negative");
  Require(coarse_step_ns >= 0, "coarse_step_ns must not be negative");
  Require(max_bias_rad_s > 0 && std::isfinite(max_bias_rad_s), "max_bias_rad_s must be positive");
  Require(bias_prior >= 0 && std::isfinite(bias_prior), "bias_prior must not be negative");
  Require(max_readout_change >= 0 && std::isfinite(max_readout_change),
          "max_readout_change must not be negative");
}

SearchSpace MakeSearchSpace(const Camera& camera, const Exposure& exposure,
                            const Eigen::Vector3d& given_bias_rad_s,
                            const CalibrationTargets& targets, const SearchSpaceOptions& options) {
  SearchSpace s;
  s.given.time_offset_ns = camera.time_offset_ns;
  s.given.gyro_bias_rad_s = given_bias_rad_s;
  s.given.readout_ns = exposure.readout_ns;
  s.given.cam_from_imu = camera.cam_from_imu;
  s.fit_offset = targets.time_offset;
  s.fit_bias = targets.gyro_bias;
  s.fit_readout = targets.readout;
  s.step_ns = options.coarse_step_ns > 0
                  ? options.coarse_step_ns
                  : std::clamp<int64_t>(exposure.duration_ns / 8, 1'000'000, 4'000'000);
  s.offset_range_ns = targets.time_offset ? options.offset_range_ns : 0;
  s.max_bias_rad_s = options.max_bias_rad_s;
  s.bias_prior = options.bias_prior;
  s.readout_reach_ms = options.max_readout_change > 0 && exposure.readout_ns > 0
                           ? options.max_readout_change * exposure.readout_ns * 1e-6
                           : 20.0;
  s.exposure_s = (exposure.duration_ns + exposure.readout_ns) * 1e-9;
  s.fx = camera.fx;
  s.fy = camera.fy;
  s.corner_px = 0.5 * std::hypot(camera.width, camera.height);
  return s;
}

bool SearchSpace::BiasWithinBound(const MotionParameters& p) const {
  return !((p.gyro_bias_rad_s - given.gyro_bias_rad_s).cwiseAbs().maxCoeff() > max_bias_rad_s);
}

bool SearchSpace::OffsetWithinRange(const MotionParameters& p) const {
  return !(std::llabs(p.time_offset_ns - given.time_offset_ns) > offset_range_ns + step_ns);
}

bool SearchSpace::ReadoutWithinReach(const MotionParameters& p) const {
  return !(p.readout_ns < 0 ||
           std::fabs((p.readout_ns - given.readout_ns) * 1e-6) > readout_reach_ms);
}

}  // namespace unshake
