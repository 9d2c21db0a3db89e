#include "unshake/sensor/gcsv_reader.h"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "unshake/sensor/text_table.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

// Splits at commas, trimming each field (a gcsv is plain CSV).
std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(
        Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Parses a whole field as a number; "nan"/"inf" count as numbers so they can be reported as
// non-finite rather than as garbage.
std::optional<double> ParseNumber(const std::string& s) {
  double v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc() && ptr == end && !s.empty()) return v;
  const std::string l = ToLower(s);
  if (l == "nan" || l == "-nan" || l == "+nan") return std::nan("");
  if (l == "inf" || l == "+inf" || l == "infinity") return INFINITY;
  if (l == "-inf" || l == "-infinity") return -INFINITY;
  return std::nullopt;
}

// Gyroflow's IMU orientation string, e.g. "YxZ": output axis i takes the input axis the i-th
// letter names, negated when the letter is lowercase (telemetry-parser's `orient`).
struct AxisMap {
  std::array<int, 3> source{0, 1, 2};
  std::array<double, 3> sign{1, 1, 1};

  Eigen::Vector3d Apply(const Eigen::Vector3d& in) const {
    return {sign[0] * in[source[0]], sign[1] * in[source[1]], sign[2] * in[source[2]]};
  }
};

std::optional<AxisMap> ParseOrientation(const std::string& text) {
  if (text.size() != 3) return std::nullopt;
  AxisMap map;
  std::array<bool, 3> used{false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = text[i];
    const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (upper < 'X' || upper > 'Z') return std::nullopt;
    const int axis = upper - 'X';
    if (used[axis]) return std::nullopt;
    used[axis] = true;
    map.source[i] = axis;
    map.sign[i] = c == upper ? 1.0 : -1.0;
  }
  return map;
}

using Meta = std::map<std::string, std::pair<std::string, int>>;  // key -> (value, line)

constexpr double kGravityM_S2 = 9.80665;  // the spec's accelerometer unit is g
constexpr double kMicroteslaPerGauss = 100;

// A scale factor from the header, or Gyroflow's default where the line is left out
// (telemetry-parser: tscale 0.001, the others 1).
double Scale(const std::string& file, const Meta& meta, const std::string& key, double fallback) {
  const auto it = meta.find(key);
  if (it == meta.end()) return fallback;
  const auto v = ParseNumber(it->second.first);
  if (!v || !std::isfinite(*v) || *v == 0) {
    throw ParseError(
        file, it->second.second,
        "\"" + key + "\" must be a finite non-zero number, got \"" + it->second.first + "\"");
  }
  return *v;
}

// frame_readout_time (milliseconds, spec v1.2) with frame_readout_direction; only top to bottom
// (0, the default) is a readout unshake's rolling-shutter model has.
std::optional<int64_t> FrameReadoutNs(const std::string& file, const Meta& meta) {
  const auto it = meta.find("frame_readout_time");
  if (it == meta.end()) return std::nullopt;
  const auto ms = ParseNumber(it->second.first);
  if (!ms || !(*ms >= 0 && *ms <= 1000)) {
    throw ParseError(
        file, it->second.second,
        "frame_readout_time must be in [0, 1000] ms, got \"" + it->second.first + "\"");
  }
  if (const auto d = meta.find("frame_readout_direction"); d != meta.end()) {
    const std::string direction = ToLower(d->second.first);
    if (direction != "0" && direction != "toptobottom") {
      throw ParseError(file, d->second.second,
                       "frame_readout_direction \"" + d->second.first +
                           "\" is not supported (only 0, top to bottom)");
    }
  }
  return std::llround(*ms * 1e6);
}

}  // namespace

ImuLog ReadGcsv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw IoError(file, "cannot open .gcsv log");

  std::string raw;
  int line = 0;
  // The magic first line (BOM and blank lines tolerated before it).
  bool magic = false;
  while (std::getline(in, raw)) {
    ++line;
    std::string s = Trim(raw);
    if (line == 1 && s.rfind("\xEF\xBB\xBF", 0) == 0) s = Trim(s.substr(3));
    if (s.empty()) continue;
    if (s != "GYROFLOW IMU LOG" && s != "CAMERA IMU LOG") {
      throw ParseError(file, line,
                       "not a .gcsv log: expected \"GYROFLOW IMU LOG\", got \"" + s + "\"");
    }
    magic = true;
    break;
  }
  if (!magic) throw ParseError(file, 0, "empty file, expected \"GYROFLOW IMU LOG\"");

  // key,value metadata until the column header (its first field is "t").
  Meta meta;
  std::vector<std::string> columns;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s = Trim(raw);
    if (s.empty() || s[0] == '#') continue;
    const std::vector<std::string> fields = SplitCommas(s);
    if (ToLower(fields[0]) == "t" || ToLower(fields[0]) == "time") {
      columns = fields;
      break;
    }
    if (fields.size() < 2 || fields[0].empty()) {
      throw ParseError(file, line, "expected a key,value header line, got \"" + s + "\"");
    }
    // A value may itself contain commas (notes); keep everything after the first one.
    meta[ToLower(fields[0])] = {Trim(s.substr(s.find(',') + 1)), line};
  }
  if (columns.empty()) throw ParseError(file, line, "no \"t,gx,gy,gz,...\" column header");
  const int header_line = line;

  // Columns by name, so a logger may order them as it likes.
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    std::string name = ToLower(columns[i]);
    if (name == "time") name = "t";
    if (index.count(name)) throw ParseError(file, header_line, "duplicate column \"" + name + "\"");
    index[name] = static_cast<int>(i);
  }
  auto group = [&](const char* a, const char* b,
                   const char* c) -> std::optional<std::array<int, 3>> {
    const int n = static_cast<int>(index.count(a) + index.count(b) + index.count(c));
    if (n == 0) return std::nullopt;
    if (n != 3) {
      throw ParseError(file, header_line,
                       std::string("columns ") + a + "," + b + "," + c + " must come together");
    }
    return std::array<int, 3>{index[a], index[b], index[c]};
  };
  const auto gyro_cols = group("gx", "gy", "gz");
  if (!gyro_cols) throw ParseError(file, header_line, "no gx,gy,gz columns");
  const auto accel_cols = group("ax", "ay", "az");
  const auto mag_cols = group("mx", "my", "mz");

  const double tscale_s = Scale(file, meta, "tscale", 0.001);
  const double gscale_rad_s = Scale(file, meta, "gscale", 1);
  const double ascale_m_s2 = Scale(file, meta, "ascale", 1) * kGravityM_S2;
  const double mscale_ut = Scale(file, meta, "mscale", 1) * kMicroteslaPerGauss;
  const std::optional<int64_t> readout_ns = FrameReadoutNs(file, meta);

  AxisMap orientation;
  if (auto it = meta.find("orientation"); it != meta.end()) {
    const auto map = ParseOrientation(it->second.first);
    if (!map) {
      throw ParseError(file, it->second.second,
                       "orientation must be a permutation of X, Y, Z (lowercase = inverted), got "
                       "\"" +
                           it->second.first + "\"");
    }
    orientation = *map;
  }

  SensorSeries gyro, accel, mag;
  std::vector<double> row;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s = Trim(raw);
    if (s.empty() || s[0] == '#') continue;
    const std::vector<std::string> fields = SplitCommas(s);
    if (fields.size() != columns.size()) {
      throw ParseError(file, line,
                       "expected " + std::to_string(columns.size()) + " columns, got " +
                           std::to_string(fields.size()));
    }
    row.resize(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto v = ParseNumber(fields[i]);
      if (!v) throw ParseError(file, line, "not a number: \"" + fields[i] + "\"");
      if (!std::isfinite(*v)) throw ParseError(file, line, "value is not finite");
      row[i] = *v;
    }
    const std::optional<int64_t> t = TrySecondsToNs(row[index["t"]] * tscale_s);
    if (!t) throw ParseError(file, line, "timestamp out of range (beyond ±9e9 s)");
    const int64_t t_ns = *t;
    if (!gyro.empty() && t_ns <= gyro.t_ns.back()) {
      throw ParseError(file, line, "timestamps must increase");
    }
    auto vec = [&](const std::array<int, 3>& c, double k) {
      return orientation.Apply(Eigen::Vector3d(row[c[0]], row[c[1]], row[c[2]]) * k);
    };
    gyro.t_ns.push_back(t_ns);
    gyro.values.push_back(vec(*gyro_cols, gscale_rad_s));
    if (accel_cols) {
      accel.t_ns.push_back(t_ns);
      accel.values.push_back(vec(*accel_cols, ascale_m_s2));
    }
    if (mag_cols) {
      mag.t_ns.push_back(t_ns);
      mag.values.push_back(vec(*mag_cols, mscale_ut));
    }
  }
  if (gyro.size() < 2) {
    throw ParseError(file, 0,
                     "needs at least two gyro samples, has " + std::to_string(gyro.size()));
  }
  try {
    ImuLog log(std::move(gyro), std::move(accel), std::move(mag), file);
    if (readout_ns) log.set_frame_readout_ns(*readout_ns);
    return log;
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
}

}  // namespace unshake
