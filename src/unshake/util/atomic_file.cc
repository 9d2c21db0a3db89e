#include "unshake/util/atomic_file.h"

#include <unistd.h>

#include "unshake/util/errors.h"

namespace unshake {

namespace fs = std::filesystem;

void RequireReplaceableOutput(const fs::path& output) {
  std::error_code ec;
  const fs::file_status status = fs::status(output, ec);
  if (ec || !fs::exists(status) || fs::is_regular_file(status)) return;
  if (fs::is_directory(status)) throw IoError(output.string(), "is a folder, not a file");
  throw IoError(output.string(),
                "is a device, pipe or socket, not a file (an output replaces a file)");
}

void WriteAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  RequireReplaceableOutput(path);
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw IoError(path.string(), "folder does not exist");
  // Keep the extension last: encoders choose the format from it.
  const fs::path temp = parent / ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) +
                                  path.extension().string());
  try {
    write(temp);
    fs::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

void RequireDistinct(const fs::path& input, const fs::path& output) {
  std::error_code ec;
  if (fs::exists(output, ec) && fs::equivalent(input, output, ec)) {
    throw IoError(output.string(), "output would overwrite the input");
  }
}

}  // namespace unshake
