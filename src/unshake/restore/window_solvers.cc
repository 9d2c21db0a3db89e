#include "unshake/restore/window_solvers.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <utility>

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
  std::vector<double> sx2(half);
  for (int u = 0; u < half; ++u) sx2[u] = std::pow(std::sin(std::numbers::pi * u / cols), 2);
  for (int v = 0; v < rows; ++v) {
    const double sy = std::sin(std::numbers::pi * v / rows);
    float* row = out.data() + static_cast<std::size_t>(v) * half;
    for (int u = 0; u < half; ++u) row[u] = static_cast<float>(f(sx2[u], sy * sy));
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

const PriorSpectra& PriorSpectra::Get(int rows, int cols) {
  // A photo's hundreds of windows come in a few sizes; the spectra depend on nothing else.
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::unique_ptr<PriorSpectra>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[{rows, cols}];
  if (!slot) {
    slot = std::make_unique<PriorSpectra>();
    slot->gradient = GradientPower(rows, cols);
    slot->curvature = CurvaturePower(rows, cols);
  }
  return *slot;
}

// x(p + e) − x(p) has the transfer function e^{iω} − 1.
static ComplexBuffer ForwardDifference(int rows, int cols, bool along_x) {
  const int half = cols / 2 + 1;
  ComplexBuffer out(static_cast<std::size_t>(rows) * half);
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < half; ++u) {
      const double w = along_x ? 2 * std::numbers::pi * u / cols : 2 * std::numbers::pi * v / rows;
      out[static_cast<std::size_t>(v) * half + u] =
          Complex(static_cast<float>(std::cos(w) - 1), static_cast<float>(std::sin(w)));
    }
  }
  return out;
}

ComplexBuffer ForwardDifferenceX(int rows, int cols) { return ForwardDifference(rows, cols, true); }
ComplexBuffer ForwardDifferenceY(int rows, int cols) {
  return ForwardDifference(rows, cols, false);
}

double HyperLaplacianShrink(double v, double alpha, double beta) {
  const double a = std::fabs(v);
  if (a == 0) return 0;
  if (alpha >= 1) return std::copysign(std::max(a - 1 / beta, 0.0), v);  // soft threshold
  // f(w) = w^α + β/2 (w − a)² on [0, a]; f' = α w^{α−1} + β (w − a) is convex with its
  // minimum at w_c, so the local minimizer is f's root right of w_c, when f'(w_c) < 0.
  const double wc = std::pow(alpha * (1 - alpha) / beta, 1 / (2 - alpha));
  auto df = [&](double w) { return alpha * std::pow(w, alpha - 1) + beta * (w - a); };
  if (wc >= a || df(wc) >= 0) return 0;
  // Right of w_c f' is also convex (its second derivative is positive for α < 1) and it is
  // positive at a, so Newton's method from a descends to the root without overshooting it,
  // quadratically near it: ~6 steps, each one pow, where bisection to 2^-36 of a took 36.
  double w = a;
  for (int i = 0; i < 100; ++i) {
    const double p = std::pow(w, alpha - 2);
    const double step = (alpha * p * w + beta * (w - a)) / (alpha * (alpha - 1) * p + beta);
    w -= step;
    if (!(step > 1e-15 * a)) break;  // converged to rounding
  }
  w = std::max(w, wc);
  const double fw = std::pow(w, alpha) + 0.5 * beta * (w - a) * (w - a);
  return fw < 0.5 * beta * a * a ? std::copysign(w, v) : 0.0;
}

const ShrinkTable& ShrinkTable::Get(double alpha, double beta) {
  static std::mutex mutex;
  static std::map<std::pair<double, double>, std::unique_ptr<ShrinkTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[{alpha, beta}];
  if (!slot) slot = std::make_unique<ShrinkTable>(alpha, beta);
  return *slot;
}

double HlBeta(int step, int steps) {
  return std::pow(2 * std::numbers::sqrt2, 7 - (steps - 1 - step));
}

void ShrinkTable::Prepare(double alpha, int steps) {
  for (int step = 0; step < steps; ++step) Get(alpha, HlBeta(step, steps));
}

ShrinkTable::ShrinkTable(double alpha, double beta)
    : alpha_(alpha), beta_(beta), table_(kSteps + 2) {
#pragma omp parallel for schedule(static) if (!omp_in_parallel())
  for (int i = 0; i <= kSteps + 1; ++i) {
    table_[i] = static_cast<float>(HyperLaplacianShrink(i * kRange / kSteps, alpha, beta));
  }
}

void ShrinkTable::Apply(const float* in, float* out, int n) const {
  int i = 0;
#ifdef __SSE2__
  // The compiler cannot vectorize the table lookups without AVX2's gathers, so the arithmetic
  // runs on four lanes and the lookups as scalar loads, in operator()'s order of operations.
  const float* table = table_.data();
  const __m128 scale = _mm_set1_ps(static_cast<float>(kSteps / kRange));
  const __m128 last = _mm_set1_ps(static_cast<float>(kSteps)), sign = _mm_set1_ps(-0.0f);
  alignas(16) int k[4];
  alignas(16) float values[4];
  for (; i + 4 <= n; i += 4) {
    const __m128 v = _mm_loadu_ps(in + i);
    const __m128 steps = _mm_mul_ps(_mm_andnot_ps(sign, v), scale);  // |v| in table steps
    // Beyond the table (and NaN): computed exactly below, from v (in may be out).
    const int beyond = _mm_movemask_ps(_mm_cmpnlt_ps(steps, last));
    const __m128 a = _mm_min_ps(steps, last);
    const __m128i ka = _mm_cvttps_epi32(a);
    _mm_store_si128(reinterpret_cast<__m128i*>(k), ka);
    const __m128 t = _mm_sub_ps(a, _mm_cvtepi32_ps(ka));
    const __m128 lo = _mm_setr_ps(table[k[0]], table[k[1]], table[k[2]], table[k[3]]);
    const __m128 hi =
        _mm_setr_ps(table[k[0] + 1], table[k[1] + 1], table[k[2] + 1], table[k[3] + 1]);
    const __m128 w = _mm_add_ps(lo, _mm_mul_ps(t, _mm_sub_ps(hi, lo)));
    const __m128 negative = _mm_cmplt_ps(v, _mm_setzero_ps());
    _mm_storeu_ps(out + i, _mm_xor_ps(w, _mm_and_ps(negative, sign)));
    if (beyond != 0) {
      _mm_store_ps(values, v);
      for (int l = 0; l < 4; ++l) {
        if ((beyond >> l) & 1) out[i + l] = (*this)(values[l]);
      }
    }
  }
#endif
  for (; i < n; ++i) out[i] = (*this)(in[i]);
}

namespace {
// shrink(∇x) of row r: along x (into gx, periodic) and down (into gy).
void ShrunkGradientRow(const float* x, int rows, int cols, int r, const ShrinkTable& shrink,
                       float* gx, float* gy) {
  const float* xr = x + static_cast<std::size_t>(r) * cols;
  const float* xd = x + static_cast<std::size_t>((r + 1) % rows) * cols;
  for (int c = 0; c + 1 < cols; ++c) gx[c] = xr[c + 1] - xr[c];
  gx[cols - 1] = xr[0] - xr[cols - 1];
  for (int c = 0; c < cols; ++c) gy[c] = xd[c] - xr[c];
  shrink.Apply(gx, gx, cols);
  shrink.Apply(gy, gy, cols);
}
}  // namespace

void ShrunkDivergence(const float* x, int rows, int cols, const ShrinkTable& shrink, float* div) {
  // Row by row, from the shrunk gradients of the row and the one above, so that no sum waits
  // on the one before it. The sums keep the order of the scatter this replaced
  // (w(p − ey) + w(p − ex) − (wx + wy), the wrapped neighbours last): the same bits.
  thread_local std::vector<float> buffer;
  buffer.resize(5 * static_cast<std::size_t>(cols));
  // The last row's, first: its shrink(∇y) is row 0's upper neighbour.
  float* last_gx = buffer.data();
  float* last_gy = last_gx + cols;
  float* gx = last_gy + cols;
  float* gy = gx + cols;
  float* spare = gy + cols;
  ShrunkGradientRow(x, rows, cols, rows - 1, shrink, last_gx, last_gy);
  const float* up = last_gy;  // shrink(∇y) of the row above
  for (int r = 0; r < rows; ++r) {
    if (r == rows - 1) {
      gx = last_gx, gy = last_gy;
    } else {
      ShrunkGradientRow(x, rows, cols, r, shrink, gx, gy);
    }
    float* d = div + static_cast<std::size_t>(r) * cols;
    if (r == 0) {  // the row above wraps: its terms come last
      d[0] = ((0.0f - (gx[0] + gy[0])) + gx[cols - 1]) + up[0];
      for (int c = 1; c < cols; ++c) d[c] = (gx[c - 1] - (gx[c] + gy[c])) + up[c];
    } else {
      d[0] = (up[0] - (gx[0] + gy[0])) + gx[cols - 1];
      for (int c = 1; c < cols; ++c) d[c] = (up[c] + gx[c - 1]) - (gx[c] + gy[c]);
    }
    up = gy;
    std::swap(gy, spare);  // the next row's goes where `up` is not
  }
}

namespace {

// ⟨x, y⟩ of two real images from their half spectra (up to the factor 1/N): the columns
// other than 0 and cols/2 stand for their mirror images too.
double SpectralDot(const RealFft2d& fft, const Complex* a, const Complex* b) {
  const int half = fft.spectrum_cols();
  const int last = fft.cols() % 2 == 0 ? half - 1 : -1;
  double total = 0;
  for (int v = 0; v < fft.rows(); ++v) {
    const Complex* pa = a + static_cast<std::size_t>(v) * half;
    const Complex* pb = b + static_cast<std::size_t>(v) * half;
    double row = 0;
    for (int u = 0; u < half; ++u) row += pa[u].real() * pb[u].real() + pa[u].imag() * pb[u].imag();
    double edge = pa[0].real() * pb[0].real() + pa[0].imag() * pb[0].imag();
    if (last > 0) edge += pa[last].real() * pb[last].real() + pa[last].imag() * pb[last].imag();
    total += 2 * row - edge;
  }
  return total;
}

float PriorPower(const WindowSetup& s, std::size_t i) {
  const float second = s.method == DeconvMethod::kGauss ? 0.25f : 0.0f;
  return (*s.gradient_power)[i] + second * (*s.curvature_power)[i];
}

// Σ w |a|² over the half spectrum, as SpectralDot counts it.
double WeightedNorm(const RealFft2d& fft, const Complex* a, const float* w) {
  const int half = fft.spectrum_cols();
  const int last = fft.cols() % 2 == 0 ? half - 1 : -1;
  double total = 0;
  for (int v = 0; v < fft.rows(); ++v) {
    const std::size_t o = static_cast<std::size_t>(v) * half;
    double row = 0;
    for (int u = 0; u < half; ++u) row += w[o + u] * std::norm(a[o + u]);
    double edge = w[o] * std::norm(a[o]);
    if (last > 0) edge += w[o + last] * std::norm(a[o + last]);
    total += 2 * row - edge;
  }
  return total;
}

// The closed-form quadratic-prior solution's spectrum: X = conj(K) Y / (|K|² + λ P); X may be Y.
void ClosedForm(const WindowSetup& s, const Complex* Y, Complex* X) {
  const Complex* K = s.otf->data();
  const float lambda = static_cast<float>(s.regularization);
  const std::size_t n = s.fft->spectrum_size();
  for (std::size_t i = 0; i < n; ++i) {
    X[i] = std::conj(K[i]) * Y[i] / (std::norm(K[i]) + lambda * PriorPower(s, i));
  }
}

// Refines X (a spectrum) towards the minimizer of ‖M(k⊛x − d)‖² + λ‖Dx‖² by conjugate
// gradients preconditioned with the periodic solve (|K|² + λP)⁻¹ (Reeves 2005's idea), and
// leaves in `extended` the spectrum of the data extended by the result, M d + (1 − M) k⊛x.
// E = FFT(M(d − k⊛x)) is carried along the iterations (E −= a·FFT(M k⊛p), from the transform
// each iteration computes anyway), so the extension costs no transform: K X + E.
WindowStats MaskedCg(const WindowSetup& s, const float* data, Complex* X, Complex* extended,
                     WindowScratch& scratch) {
  const RealFft2d& fft = *s.fft;
  const std::size_t n = fft.spectrum_size(),
                    npix = static_cast<std::size_t>(fft.rows()) * fft.cols();
  const Complex* K = s.otf->data();
  const float lambda = static_cast<float>(s.regularization);
  const float scale = 1.0f / static_cast<float>(npix);
  Complex* R = scratch.spectrum[1].data();
  Complex* P = scratch.spectrum[2].data();
  Complex* Q = scratch.spectrum[3].data();
  Complex* F = scratch.spectrum[4].data();
  Complex* E = extended;
  float* real = scratch.real[1].data();
  float* prec = scratch.real[2].data();  // spectrum-sized; fits in a window-sized buffer
  for (std::size_t i = 0; i < n; ++i) {
    prec[i] = 1.0f / (std::norm(K[i]) + lambda * PriorPower(s, i));
  }
  // E = FFT(M (d − k⊛x)); R = Kᵀ E − λ P X, the residual of the normal equations.
  for (std::size_t i = 0; i < n; ++i) F[i] = K[i] * X[i];
  fft.Inverse(F, real);
  for (std::size_t i = 0; i < npix; ++i) real[i] = s.mask[i] * (data[i] - real[i] * scale);
  fft.Forward(real, E);
  for (std::size_t i = 0; i < n; ++i) {
    R[i] = std::conj(K[i]) * E[i] - lambda * PriorPower(s, i) * X[i];
    P[i] = R[i] * prec[i];
  }
  double rz = SpectralDot(fft, R, P);
  const double rz0 = rz;
  WindowStats stats;
  for (int it = 0; it < s.cg_iterations && rz > 1e-12 * rz0 && rz > 0; ++it) {
    // F = FFT(M k⊛p), Q = (Kᵀ M K + λ DᵀD) P.
    for (std::size_t i = 0; i < n; ++i) F[i] = K[i] * P[i];
    fft.Inverse(F, real);
    for (std::size_t i = 0; i < npix; ++i) real[i] *= s.mask[i] * scale;
    fft.Forward(real, F);
    for (std::size_t i = 0; i < n; ++i) {
      Q[i] = std::conj(K[i]) * F[i] + lambda * PriorPower(s, i) * P[i];
    }
    const double pq = SpectralDot(fft, P, Q);
    if (!(pq > 0)) break;
    const float a = static_cast<float>(rz / pq);
    for (std::size_t i = 0; i < n; ++i) {
      X[i] += a * P[i];
      R[i] -= a * Q[i];
      E[i] -= a * F[i];
    }
    const double rz_new = WeightedNorm(fft, R, prec);
    const float b = static_cast<float>(rz_new / rz);
    for (std::size_t i = 0; i < n; ++i) P[i] = R[i] * prec[i] + b * P[i];
    rz = rz_new;
    ++stats.cg_iterations;
  }
  for (std::size_t i = 0; i < n; ++i) E[i] += K[i] * X[i];
  stats.cg_residual = rz0 > 0 ? std::sqrt(std::max(rz, 0.0) / rz0) : 0;
  return stats;
}

// The image of a spectrum (normalized inverse); overwrites `X`.
void ToImage(const RealFft2d& fft, Complex* X, float* out) {
  fft.Inverse(X, out);
  const std::size_t npix = static_cast<std::size_t>(fft.rows()) * fft.cols();
  const float scale = 1.0f / static_cast<float>(npix);
  for (std::size_t i = 0; i < npix; ++i) out[i] *= scale;
}

// The quadratic-prior solve of a window: closed form, refined by masked CG when a mask is set.
// Leaves the solution's spectrum in scratch.spectrum[0] and the data's spectrum (extended by
// the solution where the mask is 0) in scratch.spectrum[5], for the solvers that follow.
WindowStats SolveQuadratic(const WindowSetup& s, const float* window, WindowScratch& scratch) {
  Complex* X = scratch.spectrum[0].data();
  Complex* Y = scratch.spectrum[5].data();
  s.fft->Forward(window, Y);
  ClosedForm(s, Y, X);
  if (s.mask == nullptr) return {};
  return MaskedCg(s, window, X, Y, scratch);
}

// The image of scratch.spectrum[0] (kept) in `out`.
void SolutionImage(const RealFft2d& fft, WindowScratch& scratch, float* out) {
  Complex* tmp = scratch.spectrum[4].data();
  std::copy(scratch.spectrum[0].data(), scratch.spectrum[0].data() + fft.spectrum_size(), tmp);
  ToImage(fft, tmp, out);
}

// Replaces the unobserved pixels of `window` (mask 0) by the blur of the solution whose
// spectrum is X, so the periodic solvers see data consistent with the masked model.
void ExtendData(const WindowSetup& s, const Complex* X, float* window, WindowScratch& scratch) {
  const RealFft2d& fft = *s.fft;
  const std::size_t n = fft.spectrum_size(),
                    npix = static_cast<std::size_t>(fft.rows()) * fft.cols();
  Complex* tmp = scratch.spectrum[4].data();
  float* real = scratch.real[1].data();
  for (std::size_t i = 0; i < n; ++i) tmp[i] = (*s.otf)[i] * X[i];
  ToImage(fft, tmp, real);
  for (std::size_t i = 0; i < npix; ++i)
    window[i] = s.mask[i] * window[i] + (1 - s.mask[i]) * real[i];
}

// Krishnan & Fergus 2009: min weight/2 ‖k⊛x − y‖² + Σ |∇x|^α by half-quadratic splitting,
// β rising by factors of 2√2 to ≈ 1448, one x- and one w-step per β; `x` holds the start and
// `Y` the spectrum of y (y itself is read only to refill the border data).
void SolveHyperLaplacian(const WindowSetup& s, float* y, const Complex* Y, float* x,
                         WindowScratch& scratch) {
  const RealFft2d& fft = *s.fft;
  const int rows = fft.rows(), cols = fft.cols();
  const std::size_t n = fft.spectrum_size(), npix = static_cast<std::size_t>(rows) * cols;
  const Complex* K = s.otf->data();
  const float* G = s.gradient_power->data();
  Complex* KtY = scratch.spectrum[1].data();
  Complex* W = scratch.spectrum[2].data();
  Complex* tmp = scratch.spectrum[3].data();
  Complex* latent = scratch.spectrum[4].data();  // x's spectrum over N, kept for the refill
  float* div = scratch.real[1].data();
  float* blur = scratch.real[2].data();
  const float weight = static_cast<float>(s.hl_weight);
  const float scale = 1.0f / static_cast<float>(npix);
  auto data_spectrum = [&](const Complex* spectrum) {
    for (std::size_t i = 0; i < n; ++i) KtY[i] = weight * std::conj(K[i]) * spectrum[i];
  };
  data_spectrum(Y);
  // The continuation always ends at β = (2√2)⁷ ≈ 1448; fewer steps skip the first, small β
  // (from the gauss start they matter little, docs/restore.md).
  const int steps = s.iterations > 0 ? s.iterations : 8;
  const bool refill = s.mask != nullptr && s.hl_refill;
  for (int step = 0; step < steps; ++step) {
    const double beta = HlBeta(step, steps);
    if (refill && step > 0) {
      // The unobserved data follow the latent: y = M d + (1 − M) k⊛x (an exact u-step of
      // the masked model with the observed pixels held fixed); k⊛x from the spectrum the
      // last x-step made x from.
      for (std::size_t i = 0; i < n; ++i) tmp[i] = latent[i] * K[i];
      fft.Inverse(tmp, blur);
      for (std::size_t i = 0; i < npix; ++i) y[i] = s.mask[i] * y[i] + (1 - s.mask[i]) * blur[i];
      fft.Forward(y, KtY);
      data_spectrum(KtY);
    }
    const ShrinkTable& shrink = ShrinkTable::Get(s.hl_alpha, beta);
    ShrunkDivergence(x, rows, cols, shrink, div);
    fft.Forward(div, W);
    const float b = static_cast<float>(beta);
    // The inverse transform's 1/N goes into the spectrum: one pass over the window fewer.
    for (std::size_t i = 0; i < n; ++i) {
      W[i] = (KtY[i] + b * W[i]) * (scale / (weight * std::norm(K[i]) + b * G[i]));
    }
    // The inverse transform overwrites W; the next step's refill needs it.
    if (refill && step + 1 < steps) std::copy(W, W + n, latent);
    fft.Inverse(W, x);
  }
}

// Richardson–Lucy with Biggs–Andrews vector extrapolation (1997), periodic, on y ≥ 0; `x`
// holds the start. Optional total-variation regularization (Dey et al. 2006).
void SolveRichardsonLucy(const WindowSetup& s, const float* y, float* x, WindowScratch& scratch) {
  const RealFft2d& fft = *s.fft;
  const int rows = fft.rows(), cols = fft.cols();
  const std::size_t n = fft.spectrum_size(), npix = static_cast<std::size_t>(rows) * cols;
  const Complex* K = s.otf->data();
  Complex* S = scratch.spectrum[1].data();
  float* prev = scratch.real[1].data();  // x_{k-1}
  float* g1 = scratch.real[2].data();    // g_{k-1}
  float* g2 = scratch.real[3].data();    // g_{k-2}
  float* ext = scratch.real[4].data();   // the extrapolated point
  float* tmp = scratch.real[5].data();
  const float scale = 1.0f / static_cast<float>(npix);
  for (std::size_t i = 0; i < npix; ++i) x[i] = std::max(x[i], 0.0f);
  std::copy(x, x + npix, prev);
  std::fill(g1, g1 + npix, 0.0f);
  std::fill(g2, g2 + npix, 0.0f);
  const int iterations = s.iterations > 0 ? s.iterations : 20;
  for (int it = 0; it < iterations; ++it) {
    double num = 0, den = 0;
    if (it >= 2) {
      for (std::size_t i = 0; i < npix; ++i) {
        num += static_cast<double>(g1[i]) * g2[i];
        den += static_cast<double>(g2[i]) * g2[i];
      }
    }
    const float a = den > 0 ? static_cast<float>(std::clamp(num / den, 0.0, 0.95)) : 0.0f;
    for (std::size_t i = 0; i < npix; ++i) ext[i] = std::max(x[i] + a * (x[i] - prev[i]), 0.0f);
    // x_{k+1} = ext · Kᵀ(y / K ext).
    fft.Forward(ext, S);
    for (std::size_t i = 0; i < n; ++i) S[i] *= K[i] * scale;
    fft.Inverse(S, tmp);
    for (std::size_t i = 0; i < npix; ++i) tmp[i] = std::max(y[i], 0.0f) / std::max(tmp[i], 1e-6f);
    fft.Forward(tmp, S);
    for (std::size_t i = 0; i < n; ++i) S[i] *= std::conj(K[i]) * scale;
    fft.Inverse(S, tmp);
    std::swap(g1, g2);
    std::copy(x, x + npix, prev);
    const float tv = static_cast<float>(s.rl_tv_weight);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * cols + c;
        float v = ext[i] * tmp[i];
        if (s.rl_tv) {
          // div(∇x/|∇x|) by central differences; the update divides by 1 − λ_TV div.
          auto at = [&](int rr, int cc) {
            return ext[static_cast<std::size_t>((rr + rows) % rows) * cols + (cc + cols) % cols];
          };
          const float gxp = at(r, c + 1) - at(r, c), gxm = at(r, c) - at(r, c - 1);
          const float gyp = at(r + 1, c) - at(r, c), gym = at(r, c) - at(r - 1, c);
          const float e = 1e-3f;
          const float d = gxp / std::sqrt(gxp * gxp + e * e) - gxm / std::sqrt(gxm * gxm + e * e) +
                          gyp / std::sqrt(gyp * gyp + e * e) - gym / std::sqrt(gym * gym + e * e);
          v /= std::max(1 - tv * d, 0.1f);
        }
        g1[i] = v - ext[i];
        x[i] = v;
      }
    }
  }
}

}  // namespace

WindowStats SolveWindow(const WindowSetup& setup, float* window, WindowScratch& scratch) {
  float* solution = scratch.real[0].data();
  const std::size_t npix = static_cast<std::size_t>(setup.fft->rows()) * setup.fft->cols();
  switch (setup.method) {
    case DeconvMethod::kWiener:
    case DeconvMethod::kGauss: {
      if (setup.mask == nullptr) {
        SolveQuadratic(setup, window, scratch);
        ToImage(*setup.fft, scratch.spectrum[0].data(), window);
        return {};
      }
      // The border data come from a smoother masked solve (they are blurred values, and a
      // larger λ converges much faster); the closed form then runs on the extended data.
      WindowSetup border = setup;
      border.regularization = setup.regularization * setup.boundary_regularization_scale;
      const WindowStats stats = SolveQuadratic(border, window, scratch);
      WindowSetup plain = setup;
      plain.mask = nullptr;
      ClosedForm(plain, scratch.spectrum[5].data(), scratch.spectrum[0].data());
      ToImage(*setup.fft, scratch.spectrum[0].data(), window);
      return stats;
    }
    case DeconvMethod::kHl:
    case DeconvMethod::kRl: {
      // The Gaussian-prior solve starts both, and with a mask it also fills in the data the
      // periodic iterations need outside the observed pixels.
      WindowSetup quadratic = setup;
      quadratic.method = DeconvMethod::kGauss;
      quadratic.regularization = setup.regularization * setup.boundary_regularization_scale;
      const WindowStats stats = SolveQuadratic(quadratic, window, scratch);
      SolutionImage(*setup.fft, scratch, solution);
      // The periodic iterations read the extended data as an image only to refill it (hl)
      // or at every iteration (rl and the polish); hl alone without refill needs only its
      // spectrum.
      const bool image =
          setup.method == DeconvMethod::kRl || setup.hl_refill || setup.hl_polish > 0;
      if (setup.mask != nullptr && image) {
        ExtendData(setup, scratch.spectrum[0].data(), window, scratch);
      }
      if (setup.method == DeconvMethod::kHl) {
        SolveHyperLaplacian(setup, window, scratch.spectrum[5].data(), solution, scratch);
        if (setup.hl_polish > 0) {
          // The sparse prior flattens low-contrast detail and lets dark areas ring below zero;
          // a multiplicative, non-negative data step restores some of both (measured).
          WindowSetup polish = setup;
          polish.iterations = setup.hl_polish;
          polish.rl_tv = false;
          SolveRichardsonLucy(polish, window, solution, scratch);
        }
      } else {
        std::copy(window, window + npix, solution);  // RL starts from the (extended) data
        SolveRichardsonLucy(setup, window, solution, scratch);
      }
      std::copy(solution, solution + npix, window);
      return stats;
    }
    default:
      throw std::invalid_argument("deconvolution method " + MethodName(setup.method) +
                                  " has no window solver");
  }
}

double HyperLaplacianEnergy(const RealFft2d& fft, const ComplexBuffer& otf, const float* x,
                            const float* y, double weight, double alpha) {
  const int rows = fft.rows(), cols = fft.cols();
  const std::size_t npix = static_cast<std::size_t>(rows) * cols;
  RealBuffer buf(x, x + npix);
  ComplexBuffer S(fft.spectrum_size());
  fft.Forward(buf.data(), S.data());
  for (std::size_t i = 0; i < S.size(); ++i) S[i] *= otf[i] / static_cast<float>(npix);
  fft.Inverse(S.data(), buf.data());
  double data = 0, prior = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      data += (buf[i] - y[i]) * static_cast<double>(buf[i] - y[i]);
      const float gx = x[static_cast<std::size_t>(r) * cols + (c + 1) % cols] - x[i];
      const float gy = x[static_cast<std::size_t>((r + 1) % rows) * cols + c] - x[i];
      prior += std::pow(std::fabs(gx), alpha) + std::pow(std::fabs(gy), alpha);
    }
  }
  return 0.5 * weight * data + prior;
}

}  // namespace unshake
