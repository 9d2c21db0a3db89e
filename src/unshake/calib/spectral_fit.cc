#include "unshake/calib/spectral_fit.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "unshake/util/errors.h"

namespace unshake {

SpectralBands::SpectralBands(const std::vector<int>& band, int bands,
                             const std::vector<double>& noise_power) {
  Require(bands >= 1 && band.size() == noise_power.size() && band.size() >= 2,
          "spectral bands: one band and one noise power per frequency, at least 2");
  std::vector<std::size_t> count(bands, 0);
  for (std::size_t i = 1; i < band.size(); ++i) {
    Require(band[i] >= 0 && band[i] < bands, "spectral bands: band out of range");
    ++count[band[i]];
  }
  start.assign(bands + 1, 0);
  for (int b = 0; b < bands; ++b) start[b + 1] = start[b] + count[b];
  order.resize(band.size() - 1);
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  for (std::size_t i = 1; i < band.size(); ++i) order[next[band[i]]++] = static_cast<int>(i);
  noise = Gather(noise_power);
}

std::vector<double> SpectralBands::Gather(const std::vector<double>& values) const {
  std::vector<double> out(order.size());
  for (std::size_t j = 0; j < order.size(); ++j) out[j] = values[order[j]];
  return out;
}

namespace {

// Two lanes of doubles (SSE2 on x86-64): the fit's divisions run two at a time. The lanes sum
// alternate frequencies, so the sums' rounding differs from one running sum in the last bits.
using Double2 = double __attribute__((vector_size(16)));

Double2 Load(const double* p) {
  Double2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
Double2 Splat(double v) { return Double2{v, v}; }
double Sum(Double2 v) { return v[0] + v[1]; }

// log x from x's mantissa and exponent. One log serves a product of 8 terms d: each is a power
// between the noise floor (σ ≥ 1e-4 gives ≥ ~1e-13) and the patch's total gradient power (≤ ~1e12
// for linear light), so the product stays within 1e±104, far inside the double range.
double LogOfProduct(double x) {
  int exponent = 0;
  const double mantissa = std::frexp(x, &exponent);
  return std::log(mantissa) + exponent * std::numbers::ln2;
}

// The fixed point's sums over one band at level s: Σ k2·p/d² and Σ k2/d, d = s·k2 + n.
void FixedPointSums(const double* k2, const double* p, const double* n, std::size_t count, double s,
                    double& num, double& den) {
  Double2 num2 = Splat(0), den2 = Splat(0);
  const Double2 s2 = Splat(s), one = Splat(1);
  std::size_t i = 0;
  for (; i + 2 <= count; i += 2) {
    const Double2 k = Load(k2 + i);
    const Double2 inverse = one / (s2 * k + Load(n + i));
    const Double2 t = k * inverse;
    num2 += t * Load(p + i) * inverse;
    den2 += t;
  }
  num = Sum(num2), den = Sum(den2);
  for (; i < count; ++i) {
    const double inverse = 1 / (s * k2[i] + n[i]);
    num += k2[i] * p[i] * inverse * inverse;
    den += k2[i] * inverse;
  }
}

// Σ p/d + log d over one band at level s; adds Σ p to `total_power`.
double NegLogLikelihoodSum(const double* k2, const double* p, const double* n, std::size_t count,
                           double s, double& total_power) {
  constexpr std::size_t kTermsPerLog = 8;  // per lane
  Double2 quotient = Splat(0), power = Splat(0);
  const Double2 s2 = Splat(s);
  double logs = 0;
  std::size_t i = 0;
  while (i + 2 <= count) {
    Double2 product = Splat(1);
    const std::size_t end = std::min(count, i + 2 * kTermsPerLog);
    for (; i + 2 <= end; i += 2) {
      const Double2 d = s2 * Load(k2 + i) + Load(n + i), pi = Load(p + i);
      quotient += pi / d;
      power += pi;
      product *= d;
    }
    logs += LogOfProduct(product[0]) + LogOfProduct(product[1]);
  }
  double sum = Sum(quotient) + logs;
  total_power += Sum(power);
  for (; i < count; ++i) {
    const double d = s * k2[i] + n[i];
    sum += p[i] / d + std::log(d);
    total_power += p[i];
  }
  return sum;
}

}  // namespace

double SpectralNegLogLikelihood(const SpectralBands& bands, const std::vector<double>& power,
                                const std::vector<double>& k2, std::vector<double>* levels) {
  Require(power.size() == bands.size() && k2.size() == bands.size(),
          "spectral fit: power and |K|² must be in the bands' order");
  const int nb = bands.bands();
  const double* n = bands.noise.data();
  std::vector<double> s2(nb);
  for (int b = 0; b < nb; ++b) {
    double sum_p = 0, sum_k2 = 0, sum_n = 0;
    for (std::size_t j = bands.start[b]; j < bands.start[b + 1]; ++j) {
      sum_p += power[j], sum_k2 += k2[j], sum_n += n[j];
    }
    s2[b] = std::max(1e-12, (sum_p - sum_n) / std::max(1e-12, sum_k2));
  }
  for (int b = 0; b < nb; ++b) {
    const std::size_t from = bands.start[b], count = bands.start[b + 1] - from;
    for (int iteration = 0; iteration < 6; ++iteration) {
      double num = 0, den = 0;
      FixedPointSums(k2.data() + from, power.data() + from, n + from, count, s2[b], num, den);
      s2[b] = std::max(1e-12, s2[b] * num / std::max(1e-300, den));
    }
  }
  if (levels) *levels = s2;
  double nll = 0, total_power = 0;
  for (int b = 0; b < nb; ++b) {
    const std::size_t from = bands.start[b], count = bands.start[b + 1] - from;
    nll += NegLogLikelihoodSum(k2.data() + from, power.data() + from, n + from, count, s2[b],
                               total_power);
  }
  const double frequencies = static_cast<double>(bands.size());
  return nll / frequencies - std::log(total_power / frequencies);
}

}  // namespace unshake
