#include "unshake/exe/error_line.h"

#include <cstdio>

namespace unshake::cli {

std::string PrintableErrorLine(std::string_view what) {
  std::string line;
  for (const char c : what) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      line += c;
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      line += escaped;
    }
    if (line.size() > kMaxErrorChars) {
      line.resize(kMaxErrorChars - 3);
      line += "...";
      break;
    }
  }
  return line;
}

}  // namespace unshake::cli
