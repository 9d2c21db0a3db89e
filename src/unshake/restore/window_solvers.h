// Deconvolution of one periodic FFT window with one kernel: the inner solvers that the
// spatially-variant driver (deconvolve.cc) runs on every window and channel.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "unshake/image/fft.h"
#include "unshake/restore/deconvolve.h"

namespace unshake {

// What a solver gets for one window size and kernel; shared by the window's channels.
struct WindowSetup {
  const RealFft2d* fft = nullptr;
  const ComplexBuffer* otf = nullptr;           // kernel transfer function
  const RealBuffer* gradient_power = nullptr;   // |Dx|²+|Dy|² on the half spectrum
  const RealBuffer* curvature_power = nullptr;  // |Dxx|²+|Dyy|²+2|Dxy|²
  const ComplexBuffer* dx = nullptr;  // transfer functions of the forward differences (hl)
  const ComplexBuffer* dy = nullptr;
  DeconvMethod method = DeconvMethod::kWiener;
  double regularization = 0;  // λ of the quadratic priors (and of the masked pre-solve)
  double hl_weight = 0;       // the data weight of the hyper-Laplacian energy (1/λ form)
  int iterations = 0;         // rl iterations, hl continuation steps; 0: the method's default
  double hl_alpha = 2.0 / 3.0;
  // Masked (unknown-boundary) data term: `mask` is window-sized, 1 where the blurred pixel is
  // observed and trustworthy, 0 outside the frame, near the window's rim and at clipped pixels.
  // nullptr: every pixel is observed (the periodic, closed-form model).
  const float* mask = nullptr;
  int cg_iterations = 12;                    // preconditioned CG iterations of the masked solve
  double boundary_regularization_scale = 1;  // λ of the masked border solve, over λ
  bool hl_refill = true;  // hl: refill the unobserved data from the latent every step
  int hl_polish = 0;      // hl: Richardson–Lucy iterations from its result
  bool rl_tv = false;
  double rl_tv_weight = 0.002;
};

// FFT-aligned storage that grows but never shrinks and is never zero-filled: scratch
// reused across windows without allocating or touching pages it does not need.
template <typename T>
class ScratchBuffer {
 public:
  ScratchBuffer() = default;
  ScratchBuffer(const ScratchBuffer&) = delete;
  ScratchBuffer& operator=(const ScratchBuffer&) = delete;
  ~ScratchBuffer() { FftFree(data_); }
  void resize(std::size_t n) {
    if (n > capacity_) {
      FftFree(data_);
      data_ = static_cast<T*>(FftMalloc(n * sizeof(T)));
      capacity_ = n;
    }
    size_ = n;
  }
  T* data() { return data_; }
  std::size_t size() const { return size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

// Per-thread scratch, reused across windows so the inner loops do not allocate.
struct WindowScratch {
  ScratchBuffer<float> real[6];
  ScratchBuffer<Complex> spectrum[6];
  void Reserve(std::size_t real_size, std::size_t spectrum_size);
};

// What one window solve did.
struct WindowStats {
  int cg_iterations = 0;
  double cg_residual = 0;  // final preconditioned residual relative to the initial one
};

// Restores `window` (fft->rows() x fft->cols(), row-major, FFT-aligned) in place.
WindowStats SolveWindow(const WindowSetup& setup, float* window, WindowScratch& scratch);

// |Dx|²+|Dy|² and |Dxx|²+|Dyy|²+2|Dxy|² on the half spectrum of a rows x cols grid.
RealBuffer GradientPower(int rows, int cols);
RealBuffer CurvaturePower(int rows, int cols);
// Both, computed once per window size and kept (thread-safe).
struct PriorSpectra {
  RealBuffer gradient, curvature;
  static const PriorSpectra& Get(int rows, int cols);
};
// The transfer functions of the periodic forward differences x(p + e) − x(p) along x and y.
ComplexBuffer ForwardDifferenceX(int rows, int cols);
ComplexBuffer ForwardDifferenceY(int rows, int cols);

// The hyper-Laplacian shrinkage w* = argmin_w |w|^α + β/2 (w − v)², exact (Newton's method on
// the stationarity condition, then the comparison with w = 0).
double HyperLaplacianShrink(double v, double alpha, double beta);

// The half-quadratic continuation's β at `step` of `steps` (0-based): ×2√2 per step, ending at
// (2√2)⁷ ≈ 1448. The tiled windows and the EFF solve share it, and so their shrink tables.
double HlBeta(int step, int steps);

// A lookup table of HyperLaplacianShrink over v ∈ [−1, 1] (gradients in linear light; beyond
// it the exact shrink), one per (α, β), cached and shared by every window and the EFF solve.
class ShrinkTable {
 public:
  static const ShrinkTable& Get(double alpha, double beta);
  // Builds the tables of the continuation's `steps` β (HlBeta) ahead of a parallel solve, each
  // on all cores, so that no window waits on another's build.
  static void Prepare(double alpha, int steps);
  ShrinkTable(double alpha, double beta);  // on all cores outside a parallel region

  float operator()(float v) const {
    const float a = std::fabs(v) * static_cast<float>(kSteps / kRange);
    if (!(a < kSteps)) return static_cast<float>(HyperLaplacianShrink(v, alpha_, beta_));
    const int i = static_cast<int>(a);
    const float t = a - i;
    const float w = table_[i] + t * (table_[i + 1] - table_[i]);
    return v < 0 ? -w : w;
  }
  // out[i] = (*this)(in[i]) for n values (in may be out), four at a time: the same bits.
  void Apply(const float* in, float* out, int n) const;

 private:
  static constexpr double kRange = 1.0;
  static constexpr int kSteps = 1 << 12;
  double alpha_, beta_;
  std::vector<float> table_;
};

// div = Dxᵀ wx + Dyᵀ wy with w = shrink(∇x): forward differences, periodic, and
// Dᵀ w (p) = w(p − e) − w(p). The half-quadratic step's gradient term, shared by the hl window
// solve and the coded canvas's sparse refinement (linear_sparse.h).
void ShrunkDivergence(const float* x, int rows, int cols, const ShrinkTable& shrink, float* div);

// The hyper-Laplacian energy the hl solver decreases, of a periodic rows x cols image x with
// blurred data y and transfer function otf: weight/2 ‖k⊛x − y‖² + Σ |∇x|^α.
double HyperLaplacianEnergy(const RealFft2d& fft, const ComplexBuffer& otf, const float* x,
                            const float* y, double weight, double alpha);

}  // namespace unshake
