#include "unshake/sensor/deepgyro_capture.h"

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include "unshake/sensor/text_table.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

std::vector<DeepGyroFrame> ReadDeepGyroFrames(const std::filesystem::path& path) {
  const Table table = ReadTable(path);
  const std::string file = path.string();
  if (!table.header.empty())
    throw ParseError(file, 1, "expected \"timestamp_ns exposure_ns\" rows");
  std::vector<DeepGyroFrame> frames;
  for (const TableRow& row : table.rows) {
    if (row.values.size() != 2) throw ParseError(file, row.line, "expected 2 columns");
    // int64 nanoseconds end at 9.2e18 (llround of more is unspecified); exposures at 10 s.
    if (!(std::fabs(row.values[0]) <= 9e18)) {
      throw ParseError(file, row.line, "the timestamp must be within +-9e18 ns");
    }
    if (!(row.values[1] > 0)) throw ParseError(file, row.line, "the exposure must be positive");
    if (!(row.values[1] <= 10e9)) {
      throw ParseError(file, row.line, "the exposure must be at most 1e10 ns (10 s)");
    }
    const DeepGyroFrame f{std::llround(row.values[0]), std::llround(row.values[1])};
    if (!frames.empty() && f.start_ns <= frames.back().start_ns) {
      throw ParseError(file, row.line, "timestamps must increase");
    }
    frames.push_back(f);
  }
  if (frames.empty()) throw ParseError(file, 0, "no frames");
  return frames;
}

Camera ReadDeepGyroCalibration(const std::filesystem::path& path, int width, int height,
                               int64_t first_frame_ns, int64_t first_gyro_ns) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open calibration file");
  const std::string file = path.string();
  std::map<std::string, std::vector<double>> values;
  std::string line;
  for (int n = 1; ReadBoundedLine(in, line, file, n); ++n) {
    const std::vector<std::string> fields = SplitFields(line);
    if (fields.empty() || fields[0][0] == '#') continue;
    std::vector<double> v;
    for (std::size_t i = 1; i < fields.size(); ++i) {
      try {
        v.push_back(std::stod(fields[i]));
      } catch (const std::exception&) {
        throw ParseError(file, n, "\"" + fields[i] + "\" is not a number");
      }
      if (!std::isfinite(v.back())) throw ParseError(file, n, "not finite");
    }
    values[fields[0]] = v;
  }
  auto get = [&](const std::string& key, std::size_t count) {
    const auto it = values.find(key);
    if (it == values.end()) throw ParseError(file, 0, "missing \"" + key + "\"");
    if (it->second.size() != count) {
      throw ParseError(file, 0, "\"" + key + "\" needs " + std::to_string(count) + " numbers");
    }
    return it->second;
  };
  Eigen::Matrix3d K, Ri;
  for (int r = 0; r < 3; ++r) {
    const auto k = get("K_row" + std::to_string(r), 3), ri = get("Ri_row" + std::to_string(r), 3);
    for (int c = 0; c < 3; ++c) K(r, c) = k[c], Ri(r, c) = ri[c];
  }
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = K(0, 0);
  camera.fy = K(1, 1);
  camera.cx = K(0, 2);
  camera.cy = K(1, 2);
  const double det = Ri.determinant();
  if (std::fabs(std::fabs(det) - 1) > 1e-6 || !(Ri * Ri.transpose()).isIdentity(1e-6)) {
    throw ParseError(file, 0, "Ri is not orthonormal");
  }
  camera.cam_from_imu = (det < 0 ? -1.0 : 1.0) * Ri.transpose();
  const double readout_s = get("tr", 1)[0], td_s = get("td", 1)[0];
  if (readout_s < 0) throw ParseError(file, 0, "\"tr\" must not be negative");
  camera.readout_ns = SecondsToNs(readout_s);
  camera.time_offset_ns = first_frame_ns - first_gyro_ns + SecondsToNs(td_s);
  try {
    camera.Validate();
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
  return camera;
}

}  // namespace unshake
