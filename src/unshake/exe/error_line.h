// The error line's text: what an exception says, made safe for a terminal and short.
#pragma once

#include <string>
#include <string_view>

namespace unshake::cli {

// The longest error message printed after "unshake: error: ", in bytes.
constexpr std::size_t kMaxErrorChars = 200;

// `what` with control characters and non-ASCII bytes escaped as \xNN (a file's text may hold
// terminal escapes), cut to kMaxErrorChars with "..." where longer (a 5 MB log line).
std::string PrintableErrorLine(std::string_view what);

}  // namespace unshake::cli
