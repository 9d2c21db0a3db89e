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

const FaceClassifier& FaceClassifier::Trained() {
  // Printed by `bench/face_bench --train` (docs/faces.md has the training set and its scores).
  static const FaceClassifier trained = [] {
    FaceClassifier c;
    c.bias = -10;  // placeholder until trained: never gentle
    return c;
  }();
  return trained;
}

}  // namespace unshake
