// Exceptions the library throws for bad files. Bad arguments throw std::invalid_argument.
#pragma once

#include <stdexcept>
#include <string>

namespace unshake {

// A file that cannot be opened, read or written.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& what);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A file whose content is malformed; line is 1-based, 0 when it is not about one line.
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& path, int line, const std::string& what);
  const std::string& path() const { return path_; }
  int line() const { return line_; }

 private:
  std::string path_;
  int line_;
};

// Throws std::invalid_argument with `what` unless `condition` holds.
void Require(bool condition, const std::string& what);

}  // namespace unshake
