// Real 2-D FFTs behind the image stage's own interface (FFTW today; no FFTW type leaks out).
// Plans are created once per size and shared: executing them is thread-safe.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace unshake {

using Complex = std::complex<float>;

// The smallest n' >= n whose prime factors are 2, 3, 5 and 7: FFTs of such sizes are fast.
int FastFftSize(int n);
// The same, even and with at most one factor 7: FFTW's size-7 codelets are slower (7² sizes
// measured ~1.7× slower per pixel than nearby 2·3·5 ones: 1176×2016 vs 1152×2000), and so
// are odd sizes (a 3050×2187 window took 1.5× the time of 3200×2240). From 257 to 640 px, the
// next of fft_wisdom_shapes.h's large sizes, whose plans the build measures.
int EfficientFftSize(int n);

// Whether this build measured FFTW plans for the common sizes (fft_wisdom_shapes.h; CMake's
// UNSHAKE_FFT_WISDOM).
bool FftWisdomBuilt();

// Aligned for SIMD; blocks of several MB are also 2 MB-aligned and advised as transparent
// huge pages, so first touching an FFT window costs a few faults instead of thousands.
void* FftMalloc(std::size_t bytes);
void FftFree(void* p);

// SIMD-aligned storage for FFT inputs and outputs.
template <typename T>
struct FftAllocator {
  using value_type = T;
  FftAllocator() = default;
  template <typename U>
  FftAllocator(const FftAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(FftMalloc(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) { FftFree(p); }
  bool operator==(const FftAllocator&) const { return true; }
};
using RealBuffer = std::vector<float, FftAllocator<float>>;
using ComplexBuffer = std::vector<Complex, FftAllocator<Complex>>;

// Starts loading the build's measured plans (FFTW wisdom: ~20 ms) on a thread of its own, so
// that a command does it while it reads its inputs; the first plan waits for it. Optional: the
// first plan loads them otherwise. The thread is joined at exit.
void LoadFftPlansInBackground();

// Real-to-complex transforms of a rows x cols row-major array; the spectrum is
// rows x (cols / 2 + 1). Inverse is unnormalized (divide by rows * cols).
class RealFft2d {
 public:
  // The cached plan pair for this size, created on first use. `threads` > 1 splits each
  // transform across OpenMP threads: only for a lone large transform, not inside parallel loops.
  static const RealFft2d& Get(int rows, int cols, int threads = 1);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int spectrum_cols() const { return cols_ / 2 + 1; }
  std::size_t spectrum_size() const { return static_cast<std::size_t>(rows_) * spectrum_cols(); }
  // Whether the plans are the build's measured ones (fft_wisdom_shapes.h) rather than
  // FFTW's estimate.
  bool measured() const { return measured_; }

  // `in` and `out` must be FFT-aligned (RealBuffer/ComplexBuffer data).
  void Forward(const float* in, Complex* out) const;
  // Overwrites `in`.
  void Inverse(Complex* in, float* out) const;

  RealFft2d(int rows, int cols, int threads);
  ~RealFft2d();
  RealFft2d(const RealFft2d&) = delete;
  RealFft2d& operator=(const RealFft2d&) = delete;

 private:
  int rows_, cols_;
  void* forward_ = nullptr;
  void* inverse_ = nullptr;
  bool measured_ = false;
};

}  // namespace unshake
