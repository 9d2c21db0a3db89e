#include "unshake/sensor/orientation_log.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "unshake/sensor/camera.h"
#include "unshake/sensor/text_table.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::optional<std::size_t> Column(const std::vector<std::string>& header,
                                  std::initializer_list<const char*> names) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (const char* n : names) {
      if (ToLower(header[i]) == n) return i;
    }
  }
  return std::nullopt;
}

struct Layout {
  std::size_t time, w, x, y, z;
  double seconds_per_unit;
};

Layout FindColumns(const std::filesystem::path& path, const std::vector<std::string>& header) {
  Layout l{};
  // Sensor Logger's Orientation.csv: `time` in ns beside its `seconds_elapsed`.
  const bool sensor_logger = Column(header, {"seconds_elapsed"}).has_value();
  if (auto t = Column(header, {"t", "time", "t_s", "time_s"})) {
    l.time = *t, l.seconds_per_unit = sensor_logger && header[*t] == "time" ? 1e-9 : 1;
  } else if (auto t = Column(header, {"timestamp", "t_ns", "timestamp [ns]", "timestamp_ns"})) {
    l.time = *t, l.seconds_per_unit = 1e-9;
  } else {
    throw ParseError(path.string(), 1,
                     "no time column (t, time, t_s in seconds; timestamp, t_ns in ns)");
  }
  auto w = Column(header, {"qw", "w"}), x = Column(header, {"qx", "x"}),
       y = Column(header, {"qy", "y"}), z = Column(header, {"qz", "z"});
  if (!w || !x || !y || !z) {
    throw ParseError(path.string(), 1, "no quaternion columns (qw,qx,qy,qz or Android's x,y,z,w)");
  }
  l.w = *w, l.x = *x, l.y = *y, l.z = *z;
  return l;
}

}  // namespace

Eigen::Quaterniond OrientationLog::At(int64_t t) const {
  Require(!t_ns.empty() && t >= t_ns.front() && t <= t_ns.back(),
          "the orientation log covers " + std::to_string(t_ns.empty() ? 0 : t_ns.front() * 1e-9) +
              "–" + std::to_string(t_ns.empty() ? 0 : t_ns.back() * 1e-9) + " s, not " +
              std::to_string(t * 1e-9) + " s");
  const std::size_t i = std::upper_bound(t_ns.begin(), t_ns.end(), t) - t_ns.begin();
  if (i >= t_ns.size()) return world_from_device.back();
  const double a =
      static_cast<double>(t - t_ns[i - 1]) / static_cast<double>(t_ns[i] - t_ns[i - 1]);
  return world_from_device[i - 1].slerp(a, world_from_device[i]).normalized();
}

OrientationLog ReadOrientationLog(const std::filesystem::path& path) {
  const Table table = ReadTable(path);
  const Layout l = FindColumns(path, table.header);
  const std::size_t needed = std::max({l.time, l.w, l.x, l.y, l.z}) + 1;
  OrientationLog log;
  for (const TableRow& row : table.rows) {
    if (row.values.size() < needed) throw ParseError(path.string(), row.line, "too few columns");
    const double t_s = row.values[l.time] * l.seconds_per_unit;
    // Epoch times (1.7e9 s) fit; beyond ±9e9 s no int64 nanosecond holds the time.
    if (!(std::fabs(t_s) < 9e9)) throw ParseError(path.string(), row.line, "time beyond 9e9 s");
    const int64_t t = SecondsToNs(t_s);
    if (!log.t_ns.empty() && t <= log.t_ns.back()) {
      throw ParseError(path.string(), row.line, "times must increase");
    }
    Eigen::Quaterniond q(row.values[l.w], row.values[l.x], row.values[l.y], row.values[l.z]);
    if (std::fabs(q.norm() - 1) > 0.1) {
      throw ParseError(path.string(), row.line,
                       "not a unit quaternion (norm " + std::to_string(q.norm()) + ")");
    }
    // q and −q are one rotation: keep neighbours in one hemisphere so slerp takes the short way.
    if (!log.world_from_device.empty() && q.dot(log.world_from_device.back()) < 0) q.coeffs() *= -1;
    log.t_ns.push_back(t);
    log.world_from_device.push_back(q.normalized());
  }
  if (log.t_ns.size() < 2)
    throw ParseError(path.string(), 0, "an orientation log needs two rows or more");
  return log;
}

ImuLog RatesFromOrientations(const OrientationLog& log, const std::string& source) {
  Require(log.t_ns.size() >= 2 && log.t_ns.size() == log.world_from_device.size(),
          source + ": an orientation log needs two samples or more");
  SensorSeries gyro;
  for (std::size_t i = 0; i + 1 < log.t_ns.size(); ++i) {
    const int64_t dt_ns = log.t_ns[i + 1] - log.t_ns[i];
    Require(dt_ns >= 2, source + ": orientation samples closer than 2 ns");
    const Eigen::AngleAxisd turn(log.world_from_device[i].conjugate() *
                                 log.world_from_device[i + 1]);
    Require(turn.angle() < M_PI - 1e-6, source + ": a half-turn or more between two samples");
    const Eigen::Vector3d rate = turn.axis() * turn.angle() / (dt_ns * 1e-9);
    gyro.t_ns.push_back(log.t_ns[i]);
    gyro.values.push_back(rate);
    gyro.t_ns.push_back(log.t_ns[i + 1] - 1);
    gyro.values.push_back(rate);
  }
  return ImuLog(gyro, {}, {}, source);
}

}  // namespace unshake
