#include "unshake/sensor/gpmf_reader.h"

#include "unshake/util/errors.h"

namespace unshake {

ImuLog ReadGpmf(const std::filesystem::path& path) {
  throw ParseError(path.string(), 0, "GPMF reading is not implemented yet");
}

}  // namespace unshake
