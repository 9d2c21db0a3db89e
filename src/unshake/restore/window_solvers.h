// Deconvolution of one periodic FFT window with one kernel: the inner solvers that the
// spatially-variant driver (deconvolve.cc) runs on every window and channel.
#pragma once

#include "unshake/image/fft.h"
#include "unshake/restore/deconvolve.h"

namespace unshake {

// What a solver gets for one window size and kernel; shared by the window's channels.
struct WindowSetup {
  const RealFft2d* fft = nullptr;
  const ComplexBuffer* otf = nullptr;       // kernel transfer function
  const RealBuffer* gradient_power = nullptr;  // |Dx|²+|Dy|² on the half spectrum
  const RealBuffer* curvature_power = nullptr;  // |Dxx|²+|Dyy|²+2|Dxy|²
  DeconvMethod method = DeconvMethod::kWiener;
  double regularization = 0;
  int iterations = 0;
  double hl_alpha = 2.0 / 3.0;
};

// Per-thread scratch, reused across windows so the inner loops do not allocate.
struct WindowScratch {
  RealBuffer real[4];
  ComplexBuffer spectrum[4];
  void Reserve(std::size_t real_size, std::size_t spectrum_size);
};

// Restores `window` (fft->rows() x fft->cols(), row-major, FFT-aligned) in place.
void SolveWindow(const WindowSetup& setup, float* window, WindowScratch& scratch);

// |Dx|²+|Dy|² and |Dxx|²+|Dyy|²+2|Dxy|² on the half spectrum of a rows x cols grid.
RealBuffer GradientPower(int rows, int cols);
RealBuffer CurvaturePower(int rows, int cols);

}  // namespace unshake
