// Gyroflow lens profiles (github.com/gyroflow/lens_profiles; docs/formats.md) read as a Camera,
// and the distortion coefficients both camera formats share.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "unshake/sensor/camera.h"

namespace unshake {

// Whether a camera file's JSON is a Gyroflow lens profile (it has "calib_dimension" or
// "fisheye_params", or a .gyroflow project's "calibration_data" holding them) rather than
// DESIGN.md's camera JSON.
bool IsGyroflowLensProfile(const nlohmann::json& j);

// The camera of a Gyroflow lens profile, at its calibration size (calib_dimension); the caller
// scales it to the photo (CameraForImage). IMU axes identity, time offset 0, readout from
// frame_readout_time (ms) when it is given. Throws ParseError naming `file` and the field.
Camera CameraFromGyroflowProfile(const nlohmann::json& j, const std::string& file);

// The lens of `model` from a JSON array of coefficients at `key` (fisheye: k1..k4;
// Brown–Conrady: k1, k2, p1, p2[, k3], further terms only if 0). Throws ParseError.
LensDistortion LensFromCoefficients(LensModel model, const nlohmann::json& coeffs,
                                    const std::string& file, const std::string& key);

}  // namespace unshake
