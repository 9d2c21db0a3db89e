// FFTW's estimated plans against the build's measured ones (image/fft_wisdom_shapes.h), at the
// restoration's window sizes, in the same run: a forward and inverse pair per size, ns per
// pixel, best of --repeats rounds that alternate the two.
//
//   build/bench/fft_plan_bench [--sizes 96x96,104x104,...] [--repeats 5]
#include <fftw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/image/fft.h"

namespace unshake {
namespace {

// ns per pixel of one forward + inverse pair, over about 2·10⁷ pixels.
template <typename Pair>
double NsPerPixel(int rows, int cols, Pair pair) {
  const int runs = std::max(1, 20000000 / (rows * cols));
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < runs; ++i) pair();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return 1e9 * s / runs / (static_cast<double>(rows) * cols);
}

// FFTW's estimated plans for one size, made with the library's wisdom forgotten (estimated
// plans would use it too).
struct EstimatedPlans {
  int rows, cols;
  RealBuffer in, out;
  ComplexBuffer spectrum;
  fftwf_plan forward, inverse;
  EstimatedPlans(int r, int c)
      : rows(r),
        cols(c),
        in(static_cast<std::size_t>(r) * c),
        out(in.size()),
        spectrum(static_cast<std::size_t>(r) * (c / 2 + 1)) {
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<float>(i % 17) / 17.0f;
    auto* s = reinterpret_cast<fftwf_complex*>(spectrum.data());
    forward = fftwf_plan_dft_r2c_2d(rows, cols, in.data(), s, FFTW_ESTIMATE);
    inverse = fftwf_plan_dft_c2r_2d(rows, cols, s, out.data(), FFTW_ESTIMATE);
  }
  ~EstimatedPlans() {
    fftwf_destroy_plan(forward);
    fftwf_destroy_plan(inverse);
  }
};

void Compare(EstimatedPlans& e, const RealFft2d& built, int repeats) {
  const int rows = e.rows, cols = e.cols;
  auto* c = reinterpret_cast<fftwf_complex*>(e.spectrum.data());
  double estimated = 1e9, library = 1e9;
  for (int r = 0; r < repeats; ++r) {
    estimated = std::min(estimated, NsPerPixel(rows, cols, [&] {
                           fftwf_execute_dft_r2c(e.forward, e.in.data(), c);
                           fftwf_execute_dft_c2r(e.inverse, c, e.out.data());
                         }));
    library = std::min(library, NsPerPixel(rows, cols, [&] {
                         built.Forward(e.in.data(), e.spectrum.data());
                         built.Inverse(e.spectrum.data(), e.out.data());
                       }));
  }
  std::printf("%4dx%-4d  estimate %5.2f ns/px  library (%s) %5.2f ns/px  ratio %.2f\n", rows, cols,
              estimated, built.measured() ? "measured" : "estimate", library, library / estimated);
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) {
  std::string sizes = "96x96,100x100,108x120,140x140,160x160,180x168,216x216,256x256,360x360";
  int repeats = 5;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "fft_plan_bench: %s needs a value\n", flag.c_str());
      return 2;
    }
    if (flag == "--sizes") {
      sizes = argv[i + 1];
    } else if (flag == "--repeats") {
      char* end = nullptr;
      const long value = std::strtol(argv[i + 1], &end, 10);
      if (end == argv[i + 1] || *end != '\0' || value < 1 || value > 1000) {
        std::fprintf(stderr, "fft_plan_bench: --repeats must be an integer in [1, 1000]\n");
        return 2;
      }
      repeats = static_cast<int>(value);
    } else {
      std::fprintf(stderr, "fft_plan_bench: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  std::printf("FFTW plans built in: %s\n", unshake::FftWisdomBuilt() ? "yes" : "no");
  // The library's plans first (FFTW initialized and its wisdom imported as in a photo run),
  // then the estimated ones without that wisdom.
  std::vector<std::pair<int, int>> shapes;
  std::stringstream list(sizes);
  for (std::string s; std::getline(list, s, ',');) {
    int rows = 0, cols = 0;
    if (std::sscanf(s.c_str(), "%dx%d", &rows, &cols) != 2 || rows <= 0 || cols <= 0 ||
        rows > 8192 || cols > 8192) {
      std::fprintf(stderr, "fft_plan_bench: bad size %s (ROWSxCOLS, at most 8192)\n", s.c_str());
      return 2;
    }
    shapes.emplace_back(rows, cols);
  }
  std::vector<const unshake::RealFft2d*> built;
  for (const auto& [rows, cols] : shapes) built.push_back(&unshake::RealFft2d::Get(rows, cols));
  fftwf_forget_wisdom();
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    unshake::EstimatedPlans estimated(shapes[i].first, shapes[i].second);
    unshake::Compare(estimated, *built[i], repeats);
  }
  return 0;
}
