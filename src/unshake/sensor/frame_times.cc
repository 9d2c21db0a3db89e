#include "unshake/sensor/frame_times.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "unshake/sensor/camera.h"
#include "unshake/sensor/text_table.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

constexpr double kMaxExposureS = 10;
// Camera clocks count from boot or from the epoch: up to a few decades in seconds.
constexpr double kMaxTimeS = 4e9;

int Column(const std::vector<std::string>& header, const std::string& prefix) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (ToLower(header[i]).rfind(prefix, 0) == 0) return static_cast<int>(i);
  }
  return -1;
}

// DeepGyro's images.txt: no header, two columns "t_ns exposure_ns" on every row.
bool IsDeepGyroImages(const Table& table) {
  return table.header.empty() && !table.rows.empty() && table.rows.front().values.size() == 2;
}

// The rows as frame times: seconds columns (ours) or nanosecond columns (Android's, DeepGyro's).
std::vector<FrameTime> ToFrameTimes(const std::filesystem::path& path, const Table& table) {
  const auto& h = table.header;
  const int android_start = Column(h, "timestamp[nanosec]");
  const bool android = android_start >= 0, deepgyro = IsDeepGyroImages(table);
  const int frame = android || deepgyro ? -1 : 0;
  const int start = android ? android_start : deepgyro ? 0 : 1;
  const int exposure = android ? Column(h, "exposure time[nanosec]") : deepgyro ? 1 : 2;
  const int readout = android ? Column(h, "frame readout time[nanosec]") : -1;
  if (android && exposure < 0)
    throw ParseError(path.string(), 1, "no \"Exposure time[nanosec]\" column");
  const double unit_s = android || deepgyro ? 1e-9 : 1.0;
  const int needed = std::max({start, exposure, readout, frame}) + 1;
  std::vector<FrameTime> times;
  for (const TableRow& row : table.rows) {
    const auto fail = [&](const std::string& what) {
      throw ParseError(path.string(), row.line, what);
    };
    if (static_cast<int>(row.values.size()) < needed) {
      fail("expected " + std::to_string(needed) + " columns (frame,exposure_start_s,exposure_s)");
    }
    if (frame >= 0 && row.values[frame] != static_cast<double>(times.size())) {
      fail("frame " + std::to_string(times.size()) +
           " expected here (frames count from 0, in order)");
    }
    const double start_s = row.values[start] * unit_s, exposure_s = row.values[exposure] * unit_s;
    if (!(std::fabs(start_s) <= kMaxTimeS))
      fail("exposure start beyond 4e9 s (nanoseconds typed as seconds?)");
    if (!(exposure_s > 0 && exposure_s <= kMaxExposureS)) fail("exposure must be in (0, 10] s");
    FrameTime t;
    t.exposure_start_ns = SecondsToNs(start_s);
    t.exposure_ns = SecondsToNs(exposure_s);
    if (readout >= 0) {
      const double readout_s = row.values[readout] * unit_s;
      if (!(readout_s >= 0 && readout_s <= 1)) fail("readout must be in [0, 1] s");
      t.readout_ns = SecondsToNs(readout_s);
    }
    if (!times.empty() && t.exposure_start_ns <= times.back().exposure_start_ns) {
      fail("exposure starts must increase from frame to frame");
    }
    times.push_back(t);
  }
  if (times.empty()) throw ParseError(path.string(), 0, "no frames");
  return times;
}

}  // namespace

std::vector<FrameTime> ReadFrameTimes(const std::filesystem::path& path) {
  Table table = ReadTable(path);
  // Android's header names hold spaces ("Exposure time[nanosec]"), which ReadTable also splits
  // at: a comma-separated header is split at its commas only.
  if (!table.header.empty()) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
    }
    if (line.find(',') != std::string::npos) {
      table.header.clear();
      std::stringstream fields(line);
      for (std::string field; std::getline(fields, field, ',');) {
        const auto begin = field.find_first_not_of(" \t\r"), end = field.find_last_not_of(" \t\r");
        table.header.push_back(begin == std::string::npos ? ""
                                                          : field.substr(begin, end - begin + 1));
      }
    }
  }
  return ToFrameTimes(path, table);
}

}  // namespace unshake
