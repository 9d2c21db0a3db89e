// Kernel-field files (docs/kernel_field.md): the whole field of an exposure in one file that
// numpy reads without unshake. Line 1 is a JSON header ending in '\n'; right after it come the
// kernels as little-endian float32, C order, shape [tiles_y, tiles_x, kernel_height,
// kernel_width], each tile's kernel centred in its slot with zeros around it.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

// The header WriteKernelField writes for `field` (grid, tile rectangles and centres, each
// kernel's own size, the conventions), without the data.
nlohmann::json KernelFieldHeader(const KernelField& field);

// Writes atomically (a temporary, then renamed).
void WriteKernelField(const std::filesystem::path& path, const KernelField& field);

// Throws IoError / ParseError naming the file: a header that is not JSON or not this format,
// sizes that do not agree, even or oversized kernels, data of the wrong length, negative or
// non-finite values, a kernel summing to zero, or tile centres other than the grid's. Each
// kernel is cropped to its own size (kernel_sizes, optional) and normalized to sum 1.
KernelField ReadKernelField(const std::filesystem::path& path);

}  // namespace unshake
