#include "unshake/testing/test_data.h"

#include <cstdlib>

namespace unshake::testing {

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("UNSHAKE_DATA")) return env;
  if (const char* env = std::getenv("UNSHAKE_DATA_DEFAULT")) return env;
  return "../shared/data";
}

std::filesystem::path DataPath(const std::string& relative) {
  const std::filesystem::path path = DataDir() / relative;
  return std::filesystem::exists(path) ? path : std::filesystem::path();
}

}  // namespace unshake::testing
