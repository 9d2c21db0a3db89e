// The Nelder–Mead simplex: the calibration's searches minimize costs that are cheap to evaluate
// but have no gradient (kernels rasterized from the gyro, patches deconvolved).
#pragma once

#include <functional>
#include <vector>

namespace unshake {

// Minimizes f from x0 with a first simplex of x0 + step[i]·e_i (standard coefficients), for at
// most `max_evaluations` calls of f. Returns the best point; its value goes to *best_value and
// the calls made are added to *evaluations (where not null).
std::vector<double> NelderMead(const std::function<double(const std::vector<double>&)>& f,
                               std::vector<double> x0, const std::vector<double>& step,
                               int max_evaluations, double* best_value, int* evaluations);

}  // namespace unshake
