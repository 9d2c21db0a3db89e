// Where a photo's camera translation comes from, and the scene depth it is seen against
// (docs/translation.md): a rotation centre, the accelerometer, or nothing.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "unshake/motion/accel_integration.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/motion/scene_depth.h"

namespace unshake {

struct TranslationOptions {
  enum class Source { kNone, kRotationCentre, kAccelerometer };
  Source source = Source::kNone;
  // kRotationCentre: the point the camera turns about, camera axes, metres.
  Eigen::Vector3d rotation_centre_cam_m = Eigen::Vector3d::Zero();
  // kAccelerometer: the window gravity and the initial velocity are estimated over.
  int64_t accel_window_ns = 500000000;
  // Far (the default) makes any translation irrelevant: kernels are exactly rotation-only.
  SceneDepth depth;

  void Validate() const;
  // "none", "rotation-centre", "accel" (std::invalid_argument otherwise).
  static Source ParseSource(const std::string& name);
  static std::string SourceName(Source source);
};

// What AddTranslation did, for reports.
struct TranslationSummary {
  std::string source = "none";
  std::string depth = "far";
  Eigen::Vector3d rotation_centre_cam_m = Eigen::Vector3d::Zero();
  std::optional<AccelIntegrationResult> accel;
};

// Adds the translation of [begin_ns, end_ns] to `motion` (built from the same log with `gyro`).
// Nothing is added when the depth is far or the source is none.
TranslationSummary AddTranslation(CameraMotion& motion, const ImuLog& log, int64_t begin_ns,
                                  int64_t end_ns, const GyroIntegrationOptions& gyro,
                                  const TranslationOptions& options);

}  // namespace unshake
