#include "unshake/util/bounded_line.h"

#include "unshake/util/errors.h"

namespace unshake {

bool ReadBoundedLine(std::istream& in, std::string& line, const std::string& file, int line_number,
                     std::size_t max_bytes) {
  line.clear();
  std::streambuf* buffer = in.rdbuf();
  if (buffer == nullptr || !in.good()) return false;
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n') return true;
    if (line.size() >= max_bytes) {
      throw ParseError(
          file, line_number,
          "line longer than " + std::to_string(max_bytes) + " bytes (not a text table)");
    }
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace unshake
