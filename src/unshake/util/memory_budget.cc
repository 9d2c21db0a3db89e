#include "unshake/util/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace unshake {

namespace {

double DefaultBudgetBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return kDefaultMemoryBudgetCapBytes;
  const double half_ram = 0.5 * static_cast<double>(pages) * static_cast<double>(page_size);
  return std::clamp(half_ram, kMinMemoryBudgetBytes, kDefaultMemoryBudgetCapBytes);
}

std::atomic<double>& Budget() {
  static std::atomic<double> budget{DefaultBudgetBytes()};
  return budget;
}

}  // namespace

double MemoryBudgetBytes() { return Budget().load(); }

void SetMemoryBudgetBytes(double bytes) {
  if (!(std::isfinite(bytes) && bytes >= kMinMemoryBudgetBytes && bytes <= kMaxMemoryBudgetBytes)) {
    char what[160];
    std::snprintf(what, sizeof what, "--memory-budget %.3g GB is outside [%.2f, %.0f] GB",
                  bytes / 1e9, kMinMemoryBudgetBytes / 1e9, kMaxMemoryBudgetBytes / 1e9);
    throw std::invalid_argument(what);
  }
  Budget().store(bytes);
}

double MaxImagePixels() { return MemoryBudgetBytes() / kBudgetBytesPerImagePixel; }

std::string MemoryBudgetText() {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f GB memory budget (--memory-budget)",
                MemoryBudgetBytes() / 1e9);
  return text;
}

}  // namespace unshake
