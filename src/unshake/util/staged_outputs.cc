#include "unshake/util/staged_outputs.h"

#include <unistd.h>

#include <string>

#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace fs = std::filesystem;

StagedOutputs::~StagedOutputs() {
  for (const auto& [temp, path] : staged_) {
    std::error_code ignored;
    fs::remove(temp, ignored);
  }
}

void StagedOutputs::Stage(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  RequireReplaceableOutput(path);
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw IoError(path.string(), "folder does not exist");
  const fs::path temp =
      parent / ("." + path.stem().string() + ".stage" + std::to_string(staged_.size()) + ".tmp" +
                std::to_string(::getpid()) + path.extension().string());
  staged_.emplace_back(temp, path);  // (removed by the destructor if write throws)
  write(temp);
}

void StagedOutputs::Commit() {
  for (const auto& [temp, path] : staged_) {
    std::error_code ec;
    fs::rename(temp, path, ec);
    if (ec) throw IoError(path.string(), "could not be written: " + ec.message());
  }
  staged_.clear();
}

}  // namespace unshake
