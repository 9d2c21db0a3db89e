#include "unshake/util/errors.h"

namespace unshake {

IoError::IoError(const std::string& path, const std::string& what)
    : std::runtime_error(path + ": " + what), path_(path) {}

static std::string Where(const std::string& path, int line) {
  return line > 0 ? path + ":" + std::to_string(line) : path;
}

ParseError::ParseError(const std::string& path, int line, const std::string& what)
    : std::runtime_error(Where(path, line) + ": " + what), path_(path), line_(line) {}

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument(what);
}

}  // namespace unshake
