#include "unshake/faces/face_classifier.h"

#include <cmath>

namespace unshake {

double FaceClassifier::GentleProbability(const FaceFeatures& features) const {
  const std::vector<double> x = features.AsVector();
  double z = bias;
  for (int i = 0; i < FaceFeatures::kCount; ++i) {
    z += weights[i] * (x[i] - mean[i]) / (scale[i] > 0 ? scale[i] : 1.0);
  }
  return 1.0 / (1.0 + std::exp(-z));
}

bool FaceClassifier::CanChooseGentle(double threshold) const {
  for (double w : weights) {
    if (w != 0) return true;
  }
  return 1.0 / (1.0 + std::exp(-bias)) > threshold;
}

const FaceClassifier& FaceClassifier::Trained() {
  // Printed by `bench/face_bench --train` (docs/faces.md has the training set and its scores).
  // What `bench/face_bench --train` gives on its 60 training faces (docs/faces.md): logistic
  // regression on the seven features classified 42 of them right, fewer than the 44 of always
  // choosing full, so no feature carries the choice and the model is its prior alone: gentle
  // was better on 16 of 60 (p = 0.27), and full is chosen. The feature scales stay for a
  // retrained model.
  static const FaceClassifier trained = [] {
    FaceClassifier c;
    c.mean = {1.4498, 0.14343, 0.40014, 0.3551, 0.24588, 5.4112, 0.012078};
    c.scale = {0.94556, 0.037999, 0.1483, 0.1123, 0.14375, 9.9979, 0.0079784};
    c.weights = {0, 0, 0, 0, 0, 0, 0};
    c.bias = std::log(16.0 / 44.0);
    return c;
  }();
  return trained;
}

}  // namespace unshake
