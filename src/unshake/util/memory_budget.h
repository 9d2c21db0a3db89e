// The memory a run may allocate from its input (issue 16, "Limits before work"): every size that
// follows from a file or a flag (an image's pixels, a kernel field) is estimated first and
// refused over its share of this budget, with a message naming the estimate and the budget.
//
// The default is half of this machine's RAM, at most 4 GB (the README's promise: no run above
// 4 GB); `--memory-budget GB` on every command sets it (docs/reliability.md, "Limits"). Its
// shares: decoded images (image/codecs.cc) and a kernel field's kernels (kernel/blur_limits.h).
#pragma once

#include <string>

namespace unshake {

// Bytes; the default until SetMemoryBudgetBytes is called.
double MemoryBudgetBytes();

// Throws std::invalid_argument unless `bytes` is in [kMinMemoryBudgetBytes,
// kMaxMemoryBudgetBytes].
void SetMemoryBudgetBytes(double bytes);

// 0.25 GB (a 1 MP photo takes ~64 MB to restore) to 1000 GB; GB = 1e9 bytes.
constexpr double kMinMemoryBudgetBytes = 0.25e9;
constexpr double kMaxMemoryBudgetBytes = 1000e9;
constexpr double kDefaultMemoryBudgetCapBytes = 4e9;

// The most pixels an image (a photo, a video frame, a kernel drawing) may have: restoring takes
// ~40 bytes a pixel; at 62.5 bytes a pixel (the rest is headroom) the default 4 GB budget
// allows 64 MP, above any phone or camera photo that unshake restores.
constexpr double kBudgetBytesPerImagePixel = 62.5;
double MaxImagePixels();

// "4.0 GB memory budget (--memory-budget)", for refusals.
std::string MemoryBudgetText();

}  // namespace unshake
