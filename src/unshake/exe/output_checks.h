// Checks of a command's outputs before any work, so that a refused output never follows a
// written one (README: never a partial output, never touch an input).
#pragma once

#include <filesystem>
#include <initializer_list>

namespace unshake::cli {

// Throws IoError unless `output` can be written: its folder exists, it is not a folder, and it
// is none of `inputs` (same file, hard link or symlink included). Empty inputs are skipped.
void CheckOutputPath(const std::filesystem::path& output,
                     std::initializer_list<std::filesystem::path> inputs);

// CheckOutputPath, and an extension an image can be written with (.png, .jpg, .tif).
void CheckImageOutputPath(const std::filesystem::path& output,
                          std::initializer_list<std::filesystem::path> inputs);

// Throws IoError if two of the non-empty `outputs` name the same file.
void RequireDistinctOutputs(std::initializer_list<std::filesystem::path> outputs);

}  // namespace unshake::cli
