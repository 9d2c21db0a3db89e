#include "unshake/restore/window_solvers.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "unshake/util/errors.h"

namespace unshake {

void WindowScratch::Reserve(std::size_t real_size, std::size_t spectrum_size) {
  for (auto& r : real) r.resize(real_size);
  for (auto& s : spectrum) s.resize(spectrum_size);
}

// Half-spectrum frequency grids: sin² of the half angles, which give the transfer functions
// of forward differences (|1 - e^{-iω}|² = 4 sin²(ω/2)).
template <typename F>
static RealBuffer SpectrumMap(int rows, int cols, F f) {
  const int half = cols / 2 + 1;
  RealBuffer out(static_cast<std::size_t>(rows) * half);
  for (int v = 0; v < rows; ++v) {
    const double sy = std::sin(std::numbers::pi * v / rows);
    for (int u = 0; u < half; ++u) {
      const double sx = std::sin(std::numbers::pi * u / cols);
      out[static_cast<std::size_t>(v) * half + u] = static_cast<float>(f(sx * sx, sy * sy));
    }
  }
  return out;
}

RealBuffer GradientPower(int rows, int cols) {
  return SpectrumMap(rows, cols, [](double x, double y) { return 4 * x + 4 * y; });
}

RealBuffer CurvaturePower(int rows, int cols) {
  // |Dxx|² = 16 sin⁴, |Dxy|² = |Dx|²|Dy|² = 16 sin²x sin²y.
  return SpectrumMap(rows, cols,
                     [](double x, double y) { return 16 * x * x + 16 * y * y + 2 * 16 * x * y; });
}

namespace {

// Closed-form Gaussian-prior solve: X = conj(K) Y / (|K|² + λ P), P a prior power spectrum.
void SolveQuadratic(const WindowSetup& s, float* window, WindowScratch& scratch) {
  const RealFft2d& fft = *s.fft;
  ComplexBuffer& Y = scratch.spectrum[0];
  fft.Forward(window, Y.data());
  const Complex* K = s.otf->data();
  const float* G = s.gradient_power->data();
  const float* C = s.curvature_power->data();
  const float lambda = static_cast<float>(s.regularization);
  // Levin's second-order filters weigh 1/4 against the first-order ones.
  const float second = s.method == DeconvMethod::kGauss ? 0.25f : 0.0f;
  const float scale = 1.0f / (static_cast<float>(fft.rows()) * fft.cols());
  const std::size_t n = fft.spectrum_size();
  for (std::size_t i = 0; i < n; ++i) {
    const float power = std::norm(K[i]) + lambda * (G[i] + second * C[i]);
    Y[i] = std::conj(K[i]) * Y[i] * (scale / power);
  }
  fft.Inverse(Y.data(), window);
}

}  // namespace

void SolveWindow(const WindowSetup& setup, float* window, WindowScratch& scratch) {
  switch (setup.method) {
    case DeconvMethod::kWiener:
    case DeconvMethod::kGauss:
      SolveQuadratic(setup, window, scratch);
      return;
    default:
      throw std::invalid_argument("deconvolution method " + MethodName(setup.method) +
                                  " is not implemented yet");
  }
}

}  // namespace unshake
