#include "unshake/image/fft.h"

#include <fftw3.h>
#include <omp.h>
#include <sys/mman.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <tuple>

#include "unshake/util/errors.h"

namespace unshake {

int FastFftSize(int n) {
  Require(n > 0, "FFT size must be positive");
  for (int m = n;; ++m) {
    int r = m;
    for (int p : {2, 3, 5, 7}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

int EfficientFftSize(int n) {
  Require(n > 0, "FFT size must be positive");
  for (int m = n + n % 2;; m += 2) {
    int r = m, sevens = 0;
    for (int p : {2, 3, 5, 7}) {
      while (r % p == 0) {
        r /= p;
        sevens += p == 7;
      }
    }
    if (r == 1 && sevens <= 1) return m;
  }
}

void* FftMalloc(std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const bool huge = bytes >= 2 * kHuge;
  void* p = nullptr;
  if (posix_memalign(&p, huge ? kHuge : 64, bytes == 0 ? 1 : bytes) != 0 || p == nullptr) {
    throw std::bad_alloc();
  }
  if (huge) madvise(p, bytes / kHuge * kHuge, MADV_HUGEPAGE);  // advice only
  return p;
}

void FftFree(void* p) { std::free(p); }

namespace {
// FFTW's planner is not thread-safe; execution of an existing plan is.
std::mutex& PlannerMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

RealFft2d::RealFft2d(int rows, int cols, int threads) : rows_(rows), cols_(cols) {
  Require(rows > 0 && cols > 0, "FFT size must be positive");
  static const bool threads_ready = fftwf_init_threads() != 0;
  (void)threads_ready;
  fftwf_plan_with_nthreads(threads);
  RealBuffer in(static_cast<std::size_t>(rows) * cols);
  ComplexBuffer out(spectrum_size());
  auto* c = reinterpret_cast<fftwf_complex*>(out.data());
  // ESTIMATE: planning is instant, and MEASURE gains little for these sizes (docs/benchmarks.md).
  forward_ = fftwf_plan_dft_r2c_2d(rows, cols, in.data(), c, FFTW_ESTIMATE);
  inverse_ = fftwf_plan_dft_c2r_2d(rows, cols, c, in.data(), FFTW_ESTIMATE);
  fftwf_plan_with_nthreads(1);
  if (forward_ == nullptr || inverse_ == nullptr) throw std::runtime_error("FFTW planning failed");
}

RealFft2d::~RealFft2d() {
  fftwf_destroy_plan(static_cast<fftwf_plan>(forward_));
  fftwf_destroy_plan(static_cast<fftwf_plan>(inverse_));
}

const RealFft2d& RealFft2d::Get(int rows, int cols, int threads) {
  static std::map<std::tuple<int, int, int>, std::unique_ptr<RealFft2d>> cache;
  std::lock_guard<std::mutex> lock(PlannerMutex());
  auto& slot = cache[{rows, cols, threads}];
  if (!slot) slot = std::make_unique<RealFft2d>(rows, cols, threads);
  return *slot;
}

void RealFft2d::Forward(const float* in, Complex* out) const {
  fftwf_execute_dft_r2c(static_cast<fftwf_plan>(forward_), const_cast<float*>(in),
                        reinterpret_cast<fftwf_complex*>(out));
}

void RealFft2d::Inverse(Complex* in, float* out) const {
  fftwf_execute_dft_c2r(static_cast<fftwf_plan>(inverse_), reinterpret_cast<fftwf_complex*>(in),
                        out);
}

}  // namespace unshake
