// Wall-clock stage timing for reports.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace unshake {

class StageTimer {
 public:
  // Ends the running stage (if any) and starts `name`.
  void Start(const std::string& name);
  // Ends the running stage.
  void Stop();
  const std::map<std::string, double>& seconds() const { return seconds_; }

 private:
  std::string running_;
  std::chrono::steady_clock::time_point begin_;
  std::map<std::string, double> seconds_;
};

}  // namespace unshake
