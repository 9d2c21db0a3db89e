#include "unshake/exe/output_checks.h"

#include <vector>

#include "unshake/image/codecs.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace fs = std::filesystem;

void CheckOutputPath(const fs::path& output, std::initializer_list<fs::path> inputs) {
  for (const auto& input : inputs) {
    if (!input.empty()) RequireDistinct(input, output);
  }
  const fs::path parent = output.has_parent_path() ? output.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw IoError(output.string(), "folder does not exist");
  RequireReplaceableOutput(output);  // a folder, a device (/dev/full), a FIFO
}

void CheckImageOutputPath(const fs::path& output, std::initializer_list<fs::path> inputs) {
  CheckOutputPath(output, inputs);
  FormatFromExtension(output);  // throws on an extension no encoder writes
}

void RequireDistinctOutputs(std::initializer_list<fs::path> outputs) {
  std::vector<fs::path> seen;
  for (const auto& output : outputs) {
    if (output.empty()) continue;
    const fs::path canonical = fs::weakly_canonical(output);
    for (const auto& other : seen) {
      std::error_code ec;  // (hard links: two existing names of one file)
      if (other == canonical || fs::equivalent(other, canonical, ec)) {
        throw IoError(output.string(), "is given as two of the outputs");
      }
    }
    seen.push_back(canonical);
  }
}

}  // namespace unshake::cli
