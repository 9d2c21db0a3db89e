#include "unshake/restore/linear_sparse.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "unshake/restore/window_solvers.h"
#include "unshake/util/errors.h"

namespace unshake {

double SparseCanvasWeight(double noise_sigma) {
  return 1.0 / (30.0 * noise_sigma * noise_sigma + 5e-5);
}

void SparseCanvasRefine(const SparseCanvasSetup& s, const float* y, float* x) {
  Require(
      s.fft != nullptr && s.otf != nullptr && s.gradient_power != nullptr && s.observed != nullptr,
      "sparse canvas: incomplete setup");
  Require(s.data_weight > 0 && s.alpha > 0 && s.alpha <= 1 && s.steps >= 1 &&
              s.iterations_per_step >= 1,
          "sparse canvas: weight > 0, alpha in (0, 1], at least one step and iteration");
  const RealFft2d& fft = *s.fft;
  const int rows = fft.rows(), cols = fft.cols();
  const std::size_t n = fft.spectrum_size(), npix = static_cast<std::size_t>(rows) * cols;
  Require(s.otf->size() == n && s.gradient_power->size() == n, "sparse canvas: spectrum sizes");
  const Complex* K = s.otf->data();
  const float* G = s.gradient_power->data();
  const float* M = s.observed;
  const float weight = static_cast<float>(s.data_weight);
  const float scale = 1.0f / static_cast<float>(npix);
  ComplexBuffer X(n), KtY(n), D(n), tmp(n);
  RealBuffer filled(npix), div(npix);
  fft.Forward(x, X.data());
  double beta = std::pow(2 * std::numbers::sqrt2, 7 - (s.steps - 1));
  for (int step = 0; step < s.steps; ++step, beta *= 2 * std::numbers::sqrt2) {
    const ShrinkTable& shrink = ShrinkTable::Get(s.alpha, beta);
    const float b = static_cast<float>(beta);
    for (int it = 0; it < s.iterations_per_step; ++it) {
      // Refill: y where observed, k⊛x elsewhere (the exact minimizer over the unseen data).
      for (std::size_t i = 0; i < n; ++i) tmp[i] = K[i] * X[i] * scale;
      fft.Inverse(tmp.data(), filled.data());
      for (std::size_t i = 0; i < npix; ++i) filled[i] = M[i] * y[i] + (1 - M[i]) * filled[i];
      fft.Forward(filled.data(), KtY.data());
      ShrunkDivergence(x, rows, cols, shrink, div.data());
      fft.Forward(div.data(), D.data());
      for (std::size_t i = 0; i < n; ++i) {
        X[i] =
            (weight * std::conj(K[i]) * KtY[i] + b * D[i]) / (weight * std::norm(K[i]) + b * G[i]);
        tmp[i] = X[i] * scale;
      }
      fft.Inverse(tmp.data(), x);
    }
  }
}

}  // namespace unshake
