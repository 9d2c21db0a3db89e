// Writing a photo job's result: the deblurred photo with the input's metadata, or, where the
// guard left the photo as it was, the input file itself.
#pragma once

#include <filesystem>
#include <string>

#include "unshake/pipeline/photo_pipeline.h"

namespace unshake {

// Writes `result.latent` to `path` (a staged temporary whose extension names the format) with
// the input's EXIF, IPTC, XMP and ICC profile. Where the guard kept the input
// (`result.restored` false) and `path` names the input's own format, the input's bytes are
// copied instead: the same pixels at the same bit depth, no second JPEG encoding, all metadata.
// Returns a warning where the metadata could not be kept (the photo is written without it).
std::string WritePhotoResult(const std::filesystem::path& input, const std::filesystem::path& path,
                             const PhotoResult& result, bool linear);

}  // namespace unshake
