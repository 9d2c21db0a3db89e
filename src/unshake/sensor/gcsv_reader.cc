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
#include "unshake/util/bounded_line.h"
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

// The file read line by line, counting lines for the errors.
struct Lines {
  std::ifstream in;
  std::string file;
  int number = 0;

  // The next line that is not blank or a '#' comment, trimmed; false at the end.
  bool Next(std::string& s) {
    for (std::string raw; ReadBoundedLine(in, raw, file, number + 1);) {
      ++number;
      s = Trim(raw);
      if (number == 1 && s.rfind("\xEF\xBB\xBF", 0) == 0) s = Trim(s.substr(3));  // a BOM
      if (!s.empty() && s[0] != '#') return true;
    }
    return false;
  }
};

void ReadMagic(Lines& lines) {
  std::string s;
  if (!lines.Next(s)) throw ParseError(lines.file, 0, "empty file, expected \"GYROFLOW IMU LOG\"");
  if (s != "GYROFLOW IMU LOG" && s != "CAMERA IMU LOG") {
    throw ParseError(lines.file, lines.number,
                     "not a .gcsv log: expected \"GYROFLOW IMU LOG\", got \"" + s + "\"");
  }
}

// key,value metadata until the column header (its first field "t" or "time"), which it returns.
std::vector<std::string> ReadMeta(Lines& lines, Meta& meta) {
  std::string s;
  while (lines.Next(s)) {
    const std::vector<std::string> fields = SplitCommas(s);
    if (ToLower(fields[0]) == "t" || ToLower(fields[0]) == "time") return fields;
    if (fields.size() < 2 || fields[0].empty()) {
      throw ParseError(lines.file, lines.number,
                       "expected a key,value header line, got \"" + s + "\"");
    }
    // A value may itself contain commas (notes); keep everything after the first one.
    meta[ToLower(fields[0])] = {Trim(s.substr(s.find(',') + 1)), lines.number};
  }
  throw ParseError(lines.file, lines.number, "no \"t,gx,gy,gz,...\" column header");
}

// Where the columns are, found by name so a logger may order them as it likes.
struct Columns {
  int count = 0, t = 0;
  std::array<int, 3> gyro{};
  std::optional<std::array<int, 3>> accel, mag;
};

Columns FindColumns(const std::string& file, int line, const std::vector<std::string>& names) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string name = ToLower(names[i]);
    if (name == "time") name = "t";
    if (index.count(name)) throw ParseError(file, line, "duplicate column \"" + name + "\"");
    index[name] = static_cast<int>(i);
  }
  auto group = [&](const char* a, const char* b,
                   const char* c) -> std::optional<std::array<int, 3>> {
    const int n = static_cast<int>(index.count(a) + index.count(b) + index.count(c));
    if (n == 0) return std::nullopt;
    if (n != 3) {
      throw ParseError(file, line,
                       std::string("columns ") + a + "," + b + "," + c + " must come together");
    }
    return std::array<int, 3>{index[a], index[b], index[c]};
  };
  Columns c;
  c.count = static_cast<int>(names.size());
  c.t = index["t"];
  const auto gyro = group("gx", "gy", "gz");
  if (!gyro) throw ParseError(file, line, "no gx,gy,gz columns");
  c.gyro = *gyro;
  c.accel = group("ax", "ay", "az");
  c.mag = group("mx", "my", "mz");
  return c;
}

AxisMap Orientation(const std::string& file, const Meta& meta) {
  const auto it = meta.find("orientation");
  if (it == meta.end()) return {};
  const auto map = ParseOrientation(it->second.first);
  if (!map) {
    throw ParseError(file, it->second.second,
                     "orientation must be a permutation of X, Y, Z (lowercase = inverted), got \"" +
                         it->second.first + "\"");
  }
  return *map;
}

// One data row's numbers, all finite, as many as the header has names.
std::vector<double> ReadRow(const Lines& lines, const std::string& s, int count) {
  const std::vector<std::string> fields = SplitCommas(s);
  if (static_cast<int>(fields.size()) != count) {
    throw ParseError(
        lines.file, lines.number,
        "expected " + std::to_string(count) + " columns, got " + std::to_string(fields.size()));
  }
  std::vector<double> row(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto v = ParseNumber(fields[i]);
    if (!v) throw ParseError(lines.file, lines.number, "not a number: \"" + fields[i] + "\"");
    if (!std::isfinite(*v)) throw ParseError(lines.file, lines.number, "value is not finite");
    row[i] = *v;
  }
  return row;
}

void Append(SensorSeries& series, int64_t t_ns, const Eigen::Vector3d& value) {
  series.t_ns.push_back(t_ns);
  series.values.push_back(value);
}

}  // namespace

ImuLog ReadGcsv(const std::filesystem::path& path) {
  Lines lines{std::ifstream(path), path.string()};
  const std::string& file = lines.file;
  if (!lines.in) throw IoError(file, "cannot open .gcsv log");
  ReadMagic(lines);
  Meta meta;
  const std::vector<std::string> names = ReadMeta(lines, meta);
  const Columns c = FindColumns(file, lines.number, names);
  const double tscale_s = Scale(file, meta, "tscale", 0.001);
  const double gscale_rad_s = Scale(file, meta, "gscale", 1);
  const double ascale_m_s2 = Scale(file, meta, "ascale", 1) * kGravityM_S2;
  const double mscale_ut = Scale(file, meta, "mscale", 1) * kMicroteslaPerGauss;
  const std::optional<int64_t> readout_ns = FrameReadoutNs(file, meta);
  const AxisMap orientation = Orientation(file, meta);

  SensorSeries gyro, accel, mag;
  for (std::string s; lines.Next(s);) {
    const std::vector<double> row = ReadRow(lines, s, c.count);
    const std::optional<int64_t> t_ns = TrySecondsToNs(row[c.t] * tscale_s);
    if (!t_ns) throw ParseError(file, lines.number, "timestamp out of range (beyond ±9e9 s)");
    if (!gyro.empty() && *t_ns <= gyro.t_ns.back()) {
      throw ParseError(file, lines.number, "timestamps must increase");
    }
    auto vec = [&](const std::array<int, 3>& cols, double k) {
      return orientation.Apply(Eigen::Vector3d(row[cols[0]], row[cols[1]], row[cols[2]]) * k);
    };
    Append(gyro, *t_ns, vec(c.gyro, gscale_rad_s));
    if (c.accel) Append(accel, *t_ns, vec(*c.accel, ascale_m_s2));
    if (c.mag) Append(mag, *t_ns, vec(*c.mag, mscale_ut));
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
