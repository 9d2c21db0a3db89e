#include "unshake/calib/nelder_mead.h"

#include <algorithm>
#include <cmath>

namespace unshake {

std::vector<double> NelderMead(const std::function<double(const std::vector<double>&)>& f,
                               std::vector<double> x0, const std::vector<double>& step,
                               int max_evaluations, double* best_value, int* evaluations) {
  const std::size_t n = x0.size();
  std::vector<std::vector<double>> simplex(n + 1, x0);
  std::vector<double> value(n + 1);
  for (std::size_t i = 0; i < n; ++i) simplex[i + 1][i] += step[i];
  int used = 0;
  auto eval = [&](const std::vector<double>& x) {
    ++used;
    return f(x);
  };
  for (std::size_t i = 0; i <= n; ++i) value[i] = eval(simplex[i]);
  while (used < max_evaluations) {
    std::vector<std::size_t> order(n + 1);
    for (std::size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return value[a] < value[b]; });
    const std::size_t best = order[0], worst = order[n], second = order[n - 1];
    if (std::isfinite(value[worst]) &&
        value[worst] - value[best] < 1e-7 * (1 + std::fabs(value[best])))
      break;
    std::vector<double> centroid(n, 0.0);
    for (std::size_t i = 0; i <= n; ++i) {
      if (i == worst) continue;
      for (std::size_t j = 0; j < n; ++j) centroid[j] += simplex[i][j] / n;
    }
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t j = 0; j < n; ++j)
        x[j] = centroid[j] + t * (simplex[worst][j] - centroid[j]);
      return x;
    };
    const std::vector<double> xr = along(-1);
    const double fr = eval(xr);
    if (fr < value[best]) {
      const std::vector<double> xe = along(-2);
      const double fe = eval(xe);
      if (fe < fr) {
        simplex[worst] = xe;
        value[worst] = fe;
      } else {
        simplex[worst] = xr;
        value[worst] = fr;
      }
    } else if (fr < value[second]) {
      simplex[worst] = xr;
      value[worst] = fr;
    } else {
      const bool outside = fr < value[worst];
      const std::vector<double> xc = along(outside ? -0.5 : 0.5);
      const double fc = eval(xc);
      if (fc < std::min(fr, value[worst])) {
        simplex[worst] = xc;
        value[worst] = fc;
      } else {  // shrink toward the best
        for (std::size_t i = 0; i <= n; ++i) {
          if (i == best) continue;
          for (std::size_t j = 0; j < n; ++j)
            simplex[i][j] = simplex[best][j] + 0.5 * (simplex[i][j] - simplex[best][j]);
          value[i] = eval(simplex[i]);
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i <= n; ++i)
    if (value[i] < value[best]) best = i;
  *best_value = value[best];
  if (evaluations) *evaluations += used;
  return simplex[best];
}

}  // namespace unshake
