#include "unshake/sensor/gcsv_reader.h"

#include "unshake/util/errors.h"

namespace unshake {

ImuLog ReadGcsv(const std::filesystem::path& path) {
  throw ParseError(path.string(), 0, ".gcsv reading is not implemented yet");
}

}  // namespace unshake
