// The timestamps file of `unshake calibrate --timestamps T.csv` (docs/intrinsics.md): when each
// photo was taken, in seconds on the camera clock (the middle of its exposure).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace unshake {

// One line per photo, "PHOTO,t" or just "t" (commas or blanks separate the fields). PHOTO names
// a photo by its path as given, its file name, or its 0-based index among `photos`; without it
// the lines are in the photos' order. Lines starting with '#' and blank lines are skipped; a
// first line whose time is not a number is a header. Returns one time per photo, in the order
// of `photos`. Throws IoError / ParseError (file and line) for a missing file, a bad time, a
// name that is no photo, a photo named twice or not at all, or a count that does not match.
std::vector<int64_t> ReadPhotoTimestamps(const std::filesystem::path& path,
                                         const std::vector<std::filesystem::path>& photos);

}  // namespace unshake
