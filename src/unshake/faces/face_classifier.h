// Full deblurring or the gentle alternative, per face: a logistic model of the probability that
// the gentle restoration is the better one, over standardized FaceFeatures. Its weights were
// trained by `bench/face_bench --train` on faces blurred by real phone-gyro windows
// (docs/faces.md).
#pragma once

#include <array>

#include "unshake/faces/face_features.h"

namespace unshake {

struct FaceClassifier {
  std::array<double, FaceFeatures::kCount> mean{}, scale{}, weights{};
  double bias = 0;

  // P(gentle is better) in [0, 1].
  double GentleProbability(const FaceFeatures& features) const;
  // Whether any face could get a probability above `threshold` (a model with no weights is
  // its prior alone: then no face needs to be found at all).
  bool CanChooseGentle(double threshold) const;
  // The model trained on the project's face cases.
  static const FaceClassifier& Trained();
};

}  // namespace unshake
