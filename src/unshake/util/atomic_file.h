// Writing a file so that a failure never leaves a partial output and never touches an input.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace unshake {

// Calls write(temp_path) with a temporary path next to `path`, then renames it onto `path`.
// On any exception the temporary is removed and the exception propagates.
void WriteAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

// Throws IoError if `output` exists and is not a regular file: a device (/dev/null, /dev/full),
// a FIFO or a socket would be replaced by the rename (as root, /dev/null itself), a folder
// cannot be. A symlink is judged by what it points to.
void RequireReplaceableOutput(const std::filesystem::path& output);

// Throws IoError if `output` names the same file as `input` (never overwrite an input).
void RequireDistinct(const std::filesystem::path& input, const std::filesystem::path& output);

}  // namespace unshake
