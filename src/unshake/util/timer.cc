#include "unshake/util/timer.h"

namespace unshake {

void StageTimer::Start(const std::string& name) {
  Stop();
  running_ = name;
  begin_ = std::chrono::steady_clock::now();
}

void StageTimer::Stop() {
  if (running_.empty()) return;
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - begin_;
  seconds_[running_] += elapsed.count();
  running_.clear();
}

}  // namespace unshake
