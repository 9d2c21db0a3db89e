// All of a command's outputs or none: each is written to a temporary next to it, and only when
// every one has been written are they renamed into place.
#pragma once

#include <filesystem>
#include <functional>
#include <utility>
#include <vector>

namespace unshake {

class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  // Removes the temporaries of a set never committed (a later output failed).
  ~StagedOutputs();

  // Calls write(temp_path) for a temporary next to `path` (same extension, so encoders choose
  // the format from it); nothing appears at `path` until Commit. Throws IoError if the folder
  // is missing; what `write` throws propagates (and the temporary is removed).
  void Stage(const std::filesystem::path& path,
             const std::function<void(const std::filesystem::path&)>& write);

  // Renames every staged temporary onto its path.
  void Commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // temp, path
};

}  // namespace unshake
