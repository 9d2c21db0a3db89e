// DeepGyro's raw capture folders (jannemus/DeepGyro preprocess/myrawdata: images/images.txt,
// imu/imu.txt, and the calibration, here the numbers of its calibration.py as a key-value
// calibration.txt), read in unshake's conventions. docs/calibration.md, "The real DeepGyro
// capture", says how each value was checked against the images.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "unshake/sensor/camera.h"

namespace unshake {

// One line of images.txt: the exposure start of the first row and the exposure, camera clock.
struct DeepGyroFrame {
  int64_t start_ns = 0;
  int64_t exposure_ns = 0;
};

// images.txt: "timestamp_ns exposure_ns" per frame (ParseError naming file and line).
std::vector<DeepGyroFrame> ReadDeepGyroFrames(const std::filesystem::path& path);

// calibration.txt's K (at `width` x `height`, the saved frames), readout `tr` and offset `td` as a
// Camera. DeepGyro re-bases both clocks to their first samples and adds td to the gyro times,
// so time_offset = first_frame - first_gyro + td. It rotates the gyro as ω·Ri (row vector), so
// cam_from_imu = Riᵀ; its blur fields are sign-free, so a reflection Ri (det -1) stands for its
// negation, which is the proper rotation returned. ParseError for missing or bad keys.
Camera ReadDeepGyroCalibration(const std::filesystem::path& path, int width, int height,
                               int64_t first_frame_ns, int64_t first_gyro_ns);

}  // namespace unshake
