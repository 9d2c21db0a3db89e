// Per-frame exposure times of a video or an image sequence (DESIGN.md, "Files"): unshake's
// frame-times CSV `frame,exposure_start_s,exposure_s` (camera clock, frame counted from 0),
// Android's movie_metadata.csv (`Timestamp[nanosec]`, `Exposure time[nanosec]`,
// `Frame readout time[nanosec]`, one row per frame in order), and DeepGyro's images.txt (no
// header, `t_ns exposure_ns` per row, one row per frame in order).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace unshake {

struct FrameTime {
  int64_t exposure_start_ns = 0;  // camera clock: the first row's exposure starts
  int64_t exposure_ns = 0;
  int64_t readout_ns = -1;  // < 0: the file does not say
};

// Reads a frame-times file; frame i is element i. Throws IoError for a missing file and
// ParseError naming the file and line for a frame missing or repeated, times that do not
// increase, or an exposure outside (0, 10] s.
std::vector<FrameTime> ReadFrameTimes(const std::filesystem::path& path);

}  // namespace unshake
