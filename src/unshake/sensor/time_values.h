// Time values that come from users and files, checked before they become int64 nanoseconds:
// a double beyond ±9.2e9 s (or NaN) has no int64-ns value, and std::llround of it is undefined.
// Exposure times may be written as fractions ("1/50"), as cameras print them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "unshake/sensor/imu_log.h"

namespace unshake {

// The largest |time| in seconds whose nanoseconds fit an int64 (with room for sums).
inline constexpr double kMaxTimeS = 9.0e9;

// Seconds to nanoseconds, rounded; nullopt for NaN, infinities and |s| > kMaxTimeS.
std::optional<int64_t> TrySecondsToNs(double seconds);

// The same, throwing std::invalid_argument "`what` = S s is not a time ..." where it fails.
int64_t CheckedSecondsToNs(double seconds, const std::string& what);

// A duration in seconds written as a decimal ("0.02") or a fraction ("1/50"); NaN if `text` is
// neither.
double ParseDurationText(const std::string& text);

// Throws std::invalid_argument unless the exposure [start_s, end_s] on the camera clock lies
// inside `log` (IMU clock + time_offset_s). The message says what the log covers and, when the
// start divided by 1e9, 1e6 or 1e3 falls inside it, which value was probably meant:
//   "--exposure-start 767767659000 s is outside the log: the log covers 767.723-767.943 s on the
//    camera clock; did you mean 767.767659 (nanoseconds?)"
void RequireExposureInLog(const ImuLog& log, double start_s, double end_s, double time_offset_s,
                          const std::string& what);

}  // namespace unshake
