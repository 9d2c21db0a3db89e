// The jobs file of `unshake batch` (docs/batch.md): CSV, a header naming the columns like the
// `photo` flags (input, output, imu, camera, exposure_start, exposure, report, method, ...),
// one photo job per row. Relative paths are relative to the CSV's folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "unshake/pipeline/photo_job.h"

namespace unshake {

struct BatchJob {
  int row = 0;   // 0-based among the data rows (what --shard counts)
  int line = 0;  // 1-based line in the file
  PhotoJob job;
};

// Throws IoError / ParseError naming the file and line: no header, an unknown or repeated column,
// a required column missing (input, output, imu, camera, exposure_start), an empty required cell,
// a cell that is not a number or a yes/no where one is needed, an unterminated quote, a row of the
// wrong length, or two rows writing the same file.
std::vector<BatchJob> ReadBatchJobs(const std::filesystem::path& path);

// The columns a jobs file may have.
const std::vector<std::string>& BatchColumns();

}  // namespace unshake
