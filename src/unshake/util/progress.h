// Progress reporting: the library calls back, the command line draws.
#pragma once

#include <functional>
#include <string_view>

namespace unshake {

// Called with a stage name and the fraction of that stage done, in [0, 1].
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

inline void ReportProgress(const ProgressCallback& callback, std::string_view stage,
                           double fraction) {
  if (callback) callback(stage, fraction);
}

}  // namespace unshake
