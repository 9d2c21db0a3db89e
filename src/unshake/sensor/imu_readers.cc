#include "unshake/sensor/imu_readers.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "unshake/sensor/csv_columns.h"
#include "unshake/sensor/gcsv_reader.h"
#include "unshake/sensor/gpmf_reader.h"
#include "unshake/sensor/orientation_log.h"
#include "unshake/sensor/text_table.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

constexpr char kKnownFormats[] =
    "known: CSV (t,gx,gy,gz,... or named columns: EuRoC/Kalibr, rostopic echo -p, Sensor Logger), "
    "Android imu.txt, t_ns TSV, Lai gyro.txt, Gyroflow .gcsv, GoPro MP4/MOV/LRV or raw GPMF";

// A time in `unit_s` seconds as int64 ns; a ParseError naming the line where it has none.
int64_t RowTimeNs(const std::filesystem::path& path, const TableRow& row, double value,
                  double unit_s) {
  const std::optional<int64_t> t_ns = TrySecondsToNs(value * unit_s);
  if (!t_ns) throw ParseError(path.string(), row.line, "timestamp out of range (beyond ±9e9 s)");
  return *t_ns;
}

// Builds the log, turning validation failures into a ParseError naming the row's line.
ImuLog MakeLog(const std::filesystem::path& path, SensorSeries gyro, SensorSeries accel,
               SensorSeries mag, const std::vector<int>& gyro_lines) {
  for (std::size_t i = 1; i < gyro.size(); ++i) {
    if (gyro.t_ns[i] <= gyro.t_ns[i - 1]) {
      throw ParseError(path.string(), gyro_lines[i], "timestamps must increase");
    }
  }
  if (gyro.size() < 2) throw ParseError(path.string(), 0, "needs at least two gyro samples");
  try {
    return ImuLog(std::move(gyro), std::move(accel), std::move(mag), path.string());
  } catch (const std::invalid_argument& e) {
    throw ParseError(path.string(), 0, e.what());
  }
}

void RequireColumns(const std::filesystem::path& path, const TableRow& row,
                    std::initializer_list<std::size_t> allowed, const char* layout) {
  if (std::find(allowed.begin(), allowed.end(), row.values.size()) == allowed.end()) {
    throw ParseError(path.string(), row.line,
                     "expected " + std::string(layout) + ", got " +
                         std::to_string(row.values.size()) + " columns");
  }
}

ImuLog ReadCsv(const std::filesystem::path& path) {
  // Named columns first (their units are in the names); else DESIGN.md's positions.
  if (const auto layout = LayoutFromHeader(path, ReadCsvHeaderLine(path))) {
    return ReadNamedCsv(path, *layout);
  }
  const Table table = ReadTable(path);
  const bool ns =
      !table.header.empty() && (ToLower(table.header[0]).find("nanosec") != std::string::npos ||
                                ToLower(table.header[0]).find("[ns]") != std::string::npos ||
                                ToLower(table.header[0]) == "t_ns");
  SensorSeries gyro, accel, mag;
  std::vector<int> lines;
  for (const TableRow& row : table.rows) {
    RequireColumns(path, row, {4, 7, 10}, "t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]");
    const int64_t t = RowTimeNs(path, row, row.values[0], ns ? 1e-9 : 1.0);
    const auto& v = row.values;
    gyro.t_ns.push_back(t);
    gyro.values.emplace_back(v[1], v[2], v[3]);
    lines.push_back(row.line);
    if (v.size() >= 7) {
      accel.t_ns.push_back(t);
      accel.values.emplace_back(v[4], v[5], v[6]);
    }
    if (v.size() == 10) {
      mag.t_ns.push_back(t);
      mag.values.emplace_back(v[7], v[8], v[9]);
    }
  }
  return MakeLog(path, std::move(gyro), std::move(accel), std::move(mag), lines);
}

ImuLog ReadAndroid(const std::filesystem::path& path) {
  const Table table = ReadTable(path);
  SensorSeries gyro, accel, mag;
  std::vector<int> lines;
  for (const TableRow& row : table.rows) {
    RequireColumns(path, row, {5}, "type t_ns x y z");
    const auto& v = row.values;
    const double type = v[0];  // (compared as read: a cast of 6.7e46 to int is undefined)
    const int64_t t = RowTimeNs(path, row, v[1], 1e-9);
    const Eigen::Vector3d value(v[2], v[3], v[4]);
    SensorSeries* series = type == 4 ? &gyro : type == 1 ? &accel : type == 2 ? &mag : nullptr;
    if (series == nullptr) continue;  // other Android sensors
    if (!series->empty() && t <= series->t_ns.back()) {
      throw ParseError(path.string(), row.line, "timestamps must increase");
    }
    series->t_ns.push_back(t);
    series->values.push_back(value);
    if (type == 4) lines.push_back(row.line);
  }
  return MakeLog(path, std::move(gyro), std::move(accel), std::move(mag), lines);
}

ImuLog ReadNsTsv(const std::filesystem::path& path) {
  const Table table = ReadTable(path);
  SensorSeries gyro;
  std::vector<int> lines;
  for (const TableRow& row : table.rows) {
    RequireColumns(path, row, {4}, "t_ns wx wy wz");
    gyro.t_ns.push_back(RowTimeNs(path, row, row.values[0], 1e-9));
    gyro.values.emplace_back(row.values[1], row.values[2], row.values[3]);
    lines.push_back(row.line);
  }
  return MakeLog(path, std::move(gyro), {}, {}, lines);
}

ImuLog ReadLai(const std::filesystem::path& path) {
  constexpr double kGravity = 9.80665;
  const Table table = ReadTable(path);
  SensorSeries gyro, accel;
  std::vector<int> lines;
  for (const TableRow& row : table.rows) {
    RequireColumns(path, row, {7}, "ax ay az wx wy wz t");
    const auto& v = row.values;
    const int64_t t = RowTimeNs(path, row, v[6], 1.0);
    gyro.t_ns.push_back(t);
    gyro.values.emplace_back(v[3], v[4], v[5]);
    accel.t_ns.push_back(t);
    accel.values.emplace_back(v[0] * kGravity, v[1] * kGravity, v[2] * kGravity);
    lines.push_back(row.line);
  }
  return MakeLog(path, std::move(gyro), std::move(accel), {}, lines);
}

// The format the first bytes show, for binary files; nullopt for text. Throws ParseError for
// containers unshake cannot read (naming the conversion) and for unknown binary files.
std::optional<ImuFormat> BinaryFormat(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), "cannot open IMU log");
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::string box = head.size() >= 8 ? head.substr(4, 4) : "";
  // ISO base media (MP4, MOV, GoPro's LRV): a box size, then its type.
  for (const char* type : {"ftyp", "moov", "mdat", "free", "wide", "skip"}) {
    if (box == type) return ImuFormat::kGpmf;
  }
  if (head.rfind("DEVC", 0) == 0) return ImuFormat::kGpmf;  // a raw GPMF payload
  if (head.rfind("#ROSBAG", 0) == 0) {
    throw ParseError(path.string(), 0,
                     "a ROS 1 bag is not read; convert its IMU topic to CSV: "
                     "rostopic echo -b FILE.bag -p /imu > imu.csv");
  }
  if (head.rfind("\x89MCAP", 0) == 0 || head.rfind("SQLite format 3", 0) == 0) {
    throw ParseError(path.string(), 0,
                     "a ROS 2 bag (MCAP/SQLite) is not read; convert its IMU topic to CSV, e.g. "
                     "with rosbags-convert to a ROS 1 bag, then rostopic echo -b FILE.bag -p /imu");
  }
  if (head.find('\0') != std::string::npos) {
    throw ParseError(path.string(), 0,
                     std::string("not an IMU log format unshake knows (") + kKnownFormats + ")");
  }
  return std::nullopt;
}

// A header with a quaternion's four columns and nothing that names a rate.
bool IsOrientationHeader(const std::vector<std::string>& fields) {
  auto has = [&](const char* name) {
    return std::any_of(fields.begin(), fields.end(),
                       [&](const std::string& f) { return ToLower(f) == name; });
  };
  const bool quaternion = (has("qw") && has("qx") && has("qy") && has("qz")) ||
                          (has("w") && has("x") && has("y") && has("z"));
  const bool rates = has("gx") || has("wx") || has("gyro_x") || has("gyrox");
  return quaternion && !rates;
}

}  // namespace

ImuFormat DetectImuFormat(const std::filesystem::path& path) {
  if (const auto binary = BinaryFormat(path)) return *binary;
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open IMU log");
  std::string line;
  for (int number = 1; ReadBoundedLine(in, line, path.string(), number); ++number) {
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    // Gyroflow's spec allows either magic line.
    if (line.rfind("GYROFLOW", 0) == 0 || line.rfind("CAMERA IMU LOG", 0) == 0) {
      return ImuFormat::kGcsv;
    }
    const bool commas = line.find(',') != std::string::npos;
    const std::vector<std::string> f = SplitFields(line);
    if (commas && IsOrientationHeader(f)) return ImuFormat::kOrientation;
    if (commas) return ImuFormat::kCsv;
    if (f.size() == 5) return ImuFormat::kAndroid;
    if (f.size() == 7) return ImuFormat::kLai;
    if (f.size() == 4) {
      // Nanosecond integers are far larger than any plausible time in seconds.
      return std::fabs(std::atof(f[0].c_str())) > 1e11 ? ImuFormat::kNsTsv : ImuFormat::kCsv;
    }
    return ImuFormat::kCsv;  // the CSV reader reports what is wrong
  }
  throw ParseError(path.string(), 0, "the IMU log has no data rows");
}

ImuFormat ParseImuFormat(const std::string& name) {
  const std::string n = ToLower(name);
  if (n == "auto") return ImuFormat::kAuto;
  if (n == "csv") return ImuFormat::kCsv;
  if (n == "android") return ImuFormat::kAndroid;
  if (n == "tsv") return ImuFormat::kNsTsv;
  if (n == "lai") return ImuFormat::kLai;
  if (n == "gcsv") return ImuFormat::kGcsv;
  if (n == "gpmf") return ImuFormat::kGpmf;
  if (n == "orientation") return ImuFormat::kOrientation;
  throw std::invalid_argument("unknown IMU format \"" + name +
                              "\" (auto, csv, android, tsv, lai, gcsv, gpmf, orientation; " +
                              kKnownFormats + ")");
}

ImuLog ReadImuLog(const std::filesystem::path& path, ImuFormat format) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "no such file");
  RequireRegularFile(path);
  if (format == ImuFormat::kAuto) format = DetectImuFormat(path);
  // (an MP4 is as long as its video; its GPMF reader bounds each box and payload itself)
  if (format != ImuFormat::kGpmf) RequireRegularFileOfAtMost(path, MaxTextTableBytes());
  switch (format) {
    case ImuFormat::kCsv:
      return ReadCsv(path);
    case ImuFormat::kAndroid:
      return ReadAndroid(path);
    case ImuFormat::kNsTsv:
      return ReadNsTsv(path);
    case ImuFormat::kLai:
      return ReadLai(path);
    case ImuFormat::kGcsv:
      return ReadGcsv(path);
    case ImuFormat::kGpmf:
      return ReadGpmf(path);
    case ImuFormat::kOrientation:
      return RatesFromOrientations(ReadOrientationLog(path), path.string());
    case ImuFormat::kAuto:
      break;
  }
  throw std::logic_error("unreachable");
}

}  // namespace unshake
