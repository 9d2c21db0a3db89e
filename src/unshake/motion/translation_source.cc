#include "unshake/motion/translation_source.h"

#include "unshake/util/errors.h"

namespace unshake {

void TranslationOptions::Validate() const {
  Require(rotation_centre_cam_m.allFinite(), "translation: the rotation centre must be finite");
  Require(accel_window_ns >= 0, "translation: the accelerometer window must not be negative");
}

TranslationOptions::Source TranslationOptions::ParseSource(const std::string& name) {
  if (name == "none") return Source::kNone;
  if (name == "rotation-centre") return Source::kRotationCentre;
  if (name == "accel") return Source::kAccelerometer;
  throw std::invalid_argument("unknown translation source \"" + name +
                              "\" (none, rotation-centre, accel)");
}

std::string TranslationOptions::SourceName(Source source) {
  switch (source) {
    case Source::kNone:
      return "none";
    case Source::kRotationCentre:
      return "rotation-centre";
    case Source::kAccelerometer:
      return "accel";
  }
  return "none";
}

TranslationSummary AddTranslation(CameraMotion& motion, const ImuLog& log, int64_t begin_ns,
                                  int64_t end_ns, const GyroIntegrationOptions& gyro,
                                  const TranslationOptions& options) {
  options.Validate();
  TranslationSummary summary;
  summary.depth = options.depth.Describe();
  if (options.depth.is_far() || options.source == TranslationOptions::Source::kNone) {
    return summary;
  }
  summary.source = TranslationOptions::SourceName(options.source);
  if (options.source == TranslationOptions::Source::kRotationCentre) {
    summary.rotation_centre_cam_m = options.rotation_centre_cam_m;
    motion.SetTranslation(CameraTranslation::AboutPivot(options.rotation_centre_cam_m),
                          options.depth);
    return summary;
  }
  AccelIntegrationOptions accel = AccelIntegrationOptions::FromGyro(gyro);
  accel.window_ns = options.accel_window_ns;
  summary.accel = IntegrateAccelerometer(log, motion, begin_ns, end_ns, accel);
  motion.SetTranslation(summary.accel->translation, options.depth);
  return summary;
}

}  // namespace unshake
