#include "unshake/pipeline/photo_output.h"

#include "unshake/image/codecs.h"
#include "unshake/image/image_io.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace fs = std::filesystem;

std::string WritePhotoResult(const fs::path& input, const fs::path& path, const PhotoResult& result,
                             bool linear) {
  if (!result.restored && StoredImageFormat(input) == FormatFromExtension(path)) {
    fs::copy_file(input, path, fs::copy_options::overwrite_existing);
    return "";
  }
  const WriteImageOptions format{.bit_depth = 8, .linear = linear};
  WriteImage(path, result.latent, format);
  try {
    CopyPhotoMetadata(input, path);
  } catch (const IoError& e) {
    WriteImage(path, result.latent, format);
    return std::string("metadata not kept: ") + e.what();
  }
  return "";
}

}  // namespace unshake
