#include "unshake/sensor/imu_log.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "unshake/util/errors.h"

namespace unshake {

static std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

static void Validate(const SensorSeries& s, const std::string& what, const std::string& source,
                     std::size_t min_size, double max_value, const std::string& unit) {
  Require(s.t_ns.size() == s.values.size(),
          source + ": " + what + " times and values differ in length");
  Require(s.size() >= min_size, source + ": needs at least " + std::to_string(min_size) + " " +
                                    what + " samples, has " + std::to_string(s.size()));
  // (messages built only for a failing sample: a log has millions)
  const auto sample = [&](std::size_t i) {
    return source + ": " + what + " sample " + std::to_string(i);
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.values[i].allFinite()) throw std::invalid_argument(sample(i) + " is not finite");
    const double largest = s.values[i].cwiseAbs().maxCoeff();
    if (largest > max_value) {
      throw std::invalid_argument(sample(i) + " is " + Number(largest) + " " + unit +
                                  ", outside [-" + Number(max_value) + ", " + Number(max_value) +
                                  "] " + unit + " (wrong units or scale?)");
    }
    if (i > 0 && s.t_ns[i] <= s.t_ns[i - 1]) {
      throw std::invalid_argument(source + ": " + what + " timestamps must increase (sample " +
                                  std::to_string(i) + ")");
    }
  }
}

ImuLog::ImuLog(SensorSeries gyro, SensorSeries accel, SensorSeries mag, std::string source)
    : gyro_(std::move(gyro)),
      accel_(std::move(accel)),
      mag_(std::move(mag)),
      source_(std::move(source)) {
  Validate(gyro_, "gyro", source_, 2, kMaxGyroRadPerS, "rad/s");
  Validate(accel_, "accelerometer", source_, 0, kMaxAccelMPerS2, "m/s^2");
  // Earth's field is ~50 uT; a magnet on the phone saturates the sensor near 5000 uT.
  Validate(mag_, "magnetometer", source_, 0, 1e5, "uT");
  // Once: every exposure's coverage check asks for it (the guard's log check 56 times a photo,
  // each a selection over the whole log).
  std::vector<int64_t> d(gyro_.size() - 1);
  for (std::size_t i = 1; i < gyro_.size(); ++i) d[i - 1] = gyro_.t_ns[i] - gyro_.t_ns[i - 1];
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  median_interval_ns_ = d[d.size() / 2];
}

static std::string Seconds(int64_t t_ns) {
  std::ostringstream s;
  s.precision(6);
  s << std::fixed << t_ns * 1e-9 << " s";
  return s.str();
}

void ImuLog::RequireCoverage(int64_t begin_ns, int64_t end_ns, double max_gap_intervals) const {
  if (begin_ns < this->begin_ns() || end_ns > this->end_ns()) {
    throw std::invalid_argument(source_ + ": the log (IMU clock " + Seconds(this->begin_ns()) +
                                " to " + Seconds(this->end_ns()) +
                                ") does not cover the exposure (" + Seconds(begin_ns) + " to " +
                                Seconds(end_ns) + ")");
  }
  const double limit = max_gap_intervals * median_interval_ns();
  const auto& t = gyro_.t_ns;
  auto first = std::upper_bound(t.begin(), t.end(), begin_ns);
  if (first != t.begin()) --first;
  for (auto it = first; it + 1 != t.end() && *it < end_ns; ++it) {
    if (*(it + 1) - *it > limit) {
      throw std::invalid_argument(source_ + ": gap of " +
                                  std::to_string((*(it + 1) - *it) / 1000000) + " ms at " +
                                  Seconds(*it) + " inside the exposure");
    }
  }
}

std::vector<std::string> ImuLog::Gaps(double max_gap_intervals) const {
  std::vector<std::string> gaps;
  const double limit = max_gap_intervals * median_interval_ns();
  for (std::size_t i = 1; i < gyro_.size(); ++i) {
    const int64_t d = gyro_.t_ns[i] - gyro_.t_ns[i - 1];
    if (d > limit) {
      gaps.push_back(source_ + ": gap of " + std::to_string(d / 1000000) + " ms at " +
                     Seconds(gyro_.t_ns[i - 1]));
    }
  }
  return gaps;
}

}  // namespace unshake
