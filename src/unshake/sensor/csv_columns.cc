#include "unshake/sensor/csv_columns.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>

#include "unshake/sensor/text_table.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

constexpr double kGravityM_S2 = 9.80665;
constexpr double kRadPerDeg = 3.14159265358979323846 / 180;

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\"");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r\"") - begin + 1);
}

std::vector<std::string> SplitAtCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
    fields.push_back(Trim(line.substr(start, comma - start)));
  }
  fields.push_back(Trim(line.substr(start)));
  return fields;
}

std::string WithoutSpaces(std::string s) {
  std::erase(s, ' ');
  return s;
}

// A column name split into its base ("w_rs_s_x") and its unit ("rad s^-1"), lower case.
struct ColumnName {
  std::string base, unit;
};

ColumnName SplitName(const std::string& raw) {
  std::string name = ToLower(Trim(raw));
  while (!name.empty() && (name[0] == '#' || name[0] == '%')) name.erase(0, 1);
  for (const auto& [open, close] : {std::pair{'[', ']'}, std::pair{'(', ')'}}) {
    const auto a = name.find(open), b = name.rfind(close);
    if (a != std::string::npos && b != std::string::npos && b > a) {
      return {Trim(name.substr(0, a)), Trim(name.substr(a + 1, b - a - 1))};
    }
  }
  return {name, ""};
}

// Seconds per unit, as names write time units; NaN for one it does not know.
double TimeUnitS(const std::string& unit) {
  static const std::map<std::string, double> units = {
      {"ns", 1e-9}, {"nsec", 1e-9}, {"nanosec", 1e-9},      {"nanoseconds", 1e-9},
      {"us", 1e-6}, {"usec", 1e-6}, {"µs", 1e-6},           {"microseconds", 1e-6},
      {"ms", 1e-3}, {"msec", 1e-3}, {"milliseconds", 1e-3}, {"s", 1},
      {"sec", 1},   {"seconds", 1}};
  const auto it = units.find(WithoutSpaces(unit));
  return it == units.end() ? NAN : it->second;
}

double GyroUnitRadS(const std::string& unit) {
  const std::string u = WithoutSpaces(unit);
  if (u.rfind("rad", 0) == 0) return 1;
  if (u.rfind("deg", 0) == 0 || u.rfind("°", 0) == 0 || u == "dps") return kRadPerDeg;
  return NAN;
}

double AccelUnitM_S2(const std::string& unit) {
  const std::string u = WithoutSpaces(unit);
  if (u == "g") return kGravityM_S2;
  if (u == "m/s^2" || u == "ms^-2" || u == "m/s2" || u == "m/s²" || u == "mps2") return 1;
  return NAN;
}

double MagUnitUt(const std::string& unit) {
  const std::string u = WithoutSpaces(unit);
  if (u == "ut" || u == "µt" || u == "microtesla") return 1;
  if (u == "gauss") return 100;
  if (u == "nt") return 1e-3;
  return NAN;
}

// The names of one column's base, as the dialects spell an axis of a sensor.
bool IsAxisName(const std::string& base, char axis, const char* const* prefixes) {
  for (const char* const* p = prefixes; *p; ++p) {
    if (base == std::string(*p) + axis) return true;
  }
  return false;
}

const char* const kGyroPrefixes[] = {"g",
                                     "w",
                                     "gyro_",
                                     "gyr_",
                                     "gyro",
                                     "w_rs_s_",
                                     "field.angular_velocity.",
                                     "angular_velocity_",
                                     "angular_velocity.",
                                     "omega_",
                                     nullptr};
const char* const kAccelPrefixes[] = {"a",
                                      "acc_",
                                      "accel_",
                                      "acc",
                                      "a_rs_s_",
                                      "field.linear_acceleration.",
                                      "linear_acceleration_",
                                      "linear_acceleration.",
                                      "acceleration",
                                      nullptr};
const char* const kMagPrefixes[] = {"m", "mag_", "magn_", "magneticfield", nullptr};
const char* const kBare[] = {"", nullptr};

struct Names {
  std::vector<ColumnName> columns;
  std::string dialect;
};

std::string DialectOf(const std::vector<ColumnName>& columns) {
  for (const ColumnName& c : columns) {
    if (c.base.rfind("field.", 0) == 0) return "rostopic echo -p";
    if (c.base.rfind("w_rs_s_", 0) == 0) return "EuRoC/Kalibr";
    if (c.base == "seconds_elapsed") return "Sensor Logger";
  }
  return "named columns";
}

// The time column and its unit. rostopic: the message's header stamp, else the receipt %time
// (both ns); Sensor Logger: "time" (ns since the epoch).
int FindTime(const Names& n, double& unit_s, const std::filesystem::path& path) {
  const bool ns_default = n.dialect == "rostopic echo -p" || n.dialect == "Sensor Logger";
  int found = -1;
  for (const char* wanted :
       {"field.header.stamp", "timestamp", "time", "t", "stamp", "samplingtime"}) {
    for (std::size_t i = 0; i < n.columns.size() && found < 0; ++i) {
      const ColumnName& c = n.columns[i];
      for (const char* suffix : {"", "_ns", "_us", "_ms", "_s"}) {
        if (c.base != std::string(wanted) + suffix) continue;
        found = static_cast<int>(i);
        const std::string unit = !c.unit.empty() ? c.unit : *suffix ? suffix + 1 : "";
        unit_s = !unit.empty() ? TimeUnitS(unit) : ns_default ? 1e-9 : 1;
        if (std::isnan(unit_s)) {
          throw ParseError(path.string(), 1, "unknown time unit \"" + unit + "\" (ns, us, ms, s)");
        }
      }
    }
    if (found >= 0) return found;
  }
  return -1;
}

// The three columns of one sensor, or nullopt; `unit` is read from the first and must be known.
std::optional<std::array<int, 3>> FindAxes(const Names& n, const char* const* prefixes,
                                           double (*unit_of)(const std::string&), double fallback,
                                           double& unit, const char* sensor,
                                           const std::filesystem::path& path) {
  std::array<int, 3> axes{-1, -1, -1};
  int found = 0;
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < n.columns.size() && axes[a] < 0; ++i) {
      if (IsAxisName(n.columns[i].base, static_cast<char>('x' + a), prefixes)) {
        axes[a] = static_cast<int>(i);
        ++found;
      }
    }
  }
  if (found == 0) return std::nullopt;
  if (found != 3) {
    throw ParseError(path.string(), 1, std::string("the ") + sensor + " needs x, y and z columns");
  }
  const std::string& u = n.columns[axes[0]].unit;
  unit = u.empty() ? fallback : unit_of(u);
  if (std::isnan(unit)) {
    throw ParseError(path.string(), 1, std::string("unknown ") + sensor + " unit \"" + u + "\"");
  }
  return axes;
}

}  // namespace

std::vector<std::string> ReadCsvHeaderLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open IMU log");
  std::string line;
  for (int number = 1; ReadBoundedLine(in, line, path.string(), number); ++number) {
    if (Trim(line).empty()) continue;
    if (line.find(',') == std::string::npos) return {};
    std::vector<std::string> fields = SplitAtCommas(line);
    double v;
    const std::string& first = fields[0];
    const bool numeric = std::from_chars(first.data(), first.data() + first.size(), v).ptr ==
                         first.data() + first.size();
    return numeric ? std::vector<std::string>{} : fields;
  }
  return {};
}

std::optional<CsvLayout> LayoutFromHeader(const std::filesystem::path& path,
                                          const std::vector<std::string>& header) {
  Names n;
  for (const std::string& h : header) n.columns.push_back(SplitName(h));
  n.dialect = DialectOf(n.columns);
  CsvLayout layout;
  layout.dialect = n.dialect;
  layout.time = FindTime(n, layout.time_unit_s, path);
  const auto gyro =
      FindAxes(n, kGyroPrefixes, GyroUnitRadS, 1, layout.gyro_unit_rad_s, "gyro", path);
  const auto bare = n.dialect == "Sensor Logger" && !gyro
                        ? FindAxes(n, kBare, GyroUnitRadS, 1, layout.gyro_unit_rad_s, "gyro", path)
                        : std::nullopt;
  if (layout.time < 0 || !(gyro || bare)) return std::nullopt;
  layout.gyro = gyro ? *gyro : *bare;
  layout.accel =
      FindAxes(n, kAccelPrefixes, AccelUnitM_S2, 1, layout.accel_unit_m_s2, "accelerometer", path);
  layout.mag = FindAxes(n, kMagPrefixes, MagUnitUt, 1, layout.mag_unit_ut, "magnetometer", path);
  return layout;
}

namespace {

// One row's field `column` as a number; ParseError names the line when it is missing or bad.
double Field(const std::vector<std::string>& fields, int column, const std::string& file,
             int line) {
  if (column >= static_cast<int>(fields.size())) {
    throw ParseError(file, line,
                     "expected at least " + std::to_string(column + 1) + " columns, got " +
                         std::to_string(fields.size()));
  }
  const std::string& s = fields[column];
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) {
    throw ParseError(file, line, "not a number: \"" + s + "\"");
  }
  if (!std::isfinite(v)) throw ParseError(file, line, "value is not finite");
  return v;
}

// The time in ns: integer nanoseconds exactly (epoch ns exceed a double's 53 bits), else
// value x unit, checked against int64 overflow.
int64_t TimeNs(const std::vector<std::string>& fields, const CsvLayout& layout,
               const std::string& file, int line) {
  const double value = Field(fields, layout.time, file, line);
  const std::string& s = fields[layout.time];
  int64_t integer = 0;
  if (layout.time_unit_s == 1e-9 &&
      std::from_chars(s.data(), s.data() + s.size(), integer).ptr == s.data() + s.size()) {
    return integer;
  }
  const std::optional<int64_t> ns = TrySecondsToNs(value * layout.time_unit_s);
  if (!ns) throw ParseError(file, line, "timestamp out of range (beyond ±9e9 s)");
  return *ns;
}

Eigen::Vector3d Axes(const std::vector<std::string>& fields, const std::array<int, 3>& columns,
                     double unit, const std::string& file, int line) {
  return Eigen::Vector3d(Field(fields, columns[0], file, line),
                         Field(fields, columns[1], file, line),
                         Field(fields, columns[2], file, line)) *
         unit;
}

}  // namespace

ImuLog ReadNamedCsv(const std::filesystem::path& path, const CsvLayout& layout) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw IoError(file, "cannot open IMU log");
  SensorSeries gyro, accel, mag;
  std::string raw;
  bool header_seen = false;
  for (int line = 1; ReadBoundedLine(in, raw, file, line); ++line) {
    const std::string s = Trim(raw);
    if (s.empty()) continue;
    if (!header_seen) {
      header_seen = true;  // the names ReadCsvHeaderLine read
      continue;
    }
    if (s[0] == '#') continue;
    const std::vector<std::string> fields = SplitAtCommas(s);
    const int64_t t_ns = TimeNs(fields, layout, file, line);
    if (!gyro.empty() && t_ns <= gyro.t_ns.back()) {
      throw ParseError(file, line, "timestamps must increase");
    }
    gyro.t_ns.push_back(t_ns);
    gyro.values.push_back(Axes(fields, layout.gyro, layout.gyro_unit_rad_s, file, line));
    if (layout.accel) {
      accel.t_ns.push_back(t_ns);
      accel.values.push_back(Axes(fields, *layout.accel, layout.accel_unit_m_s2, file, line));
    }
    if (layout.mag) {
      mag.t_ns.push_back(t_ns);
      mag.values.push_back(Axes(fields, *layout.mag, layout.mag_unit_ut, file, line));
    }
  }
  if (gyro.size() < 2) throw ParseError(file, 0, "needs at least two gyro samples");
  try {
    return ImuLog(std::move(gyro), std::move(accel), std::move(mag), file);
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
}

}  // namespace unshake
