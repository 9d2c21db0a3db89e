// What every fuzz target does with libFuzzer's bytes: the readers take a path, so the bytes go
// to a file of this process (in /dev/shm where there is one: no disk writes per execution),
// named with the extension the reader dispatches on, and the reader runs on it.
//
// A reader may refuse the bytes with any std::exception: that is the error line the CLI
// prints. It must not crash, trip ASan or UBSan, run past libFuzzer's -timeout, or allocate
// without estimating first: std::bad_alloc and std::length_error (a size from the input reached
// an allocation unchecked) are findings, and so is an allocation over -malloc_limit_mb.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

#include "unshake/util/memory_budget.h"

namespace unshake::fuzz {

// This process's input file: /dev/shm/unshake-fuzz-<binary>.<ext> (or the temporary folder), the
// same path on every run, since the path reaches the readers' string compares and a pid in it
// made two runs with the same -seed differ (docs/reliability.md, "In CI"). The file is held
// with flock for the process's life; a second process of the same binary, which would overwrite
// the first one's input, gets its pid in the name instead.
inline std::filesystem::path InputPath(const std::string& extension) {
  const std::filesystem::path folder = std::filesystem::is_directory("/dev/shm")
                                           ? "/dev/shm"
                                           : std::filesystem::temp_directory_path();
  const std::string stem = std::string("unshake-fuzz-") + program_invocation_short_name;
  const std::filesystem::path fixed = folder / (stem + extension);
  const int fd = ::open(fixed.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
  if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) return fixed;  // fd stays open: the lock
  if (fd >= 0) ::close(fd);
  return folder / (stem + "-" + std::to_string(getpid()) + extension);
}

inline void WriteInput(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr || std::fwrite(data, 1, size, file) != size || std::fclose(file) != 0) {
    std::perror(path.c_str());
    std::abort();  // the harness, not the reader, failed
  }
}

// The input file, removed when the fuzzer exits.
class InputFile {
 public:
  explicit InputFile(const std::string& extension) : path_(InputPath(extension)) {}
  ~InputFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs read(path) on the bytes; aborts (a libFuzzer finding) on an unchecked allocation.
template <class Read>
int FuzzFile(const uint8_t* data, size_t size, const std::string& extension, Read read) {
  // The smallest memory budget (4 MP images): a forged header within the limit is decoded in
  // full, and at the default 64 MP each such input would take seconds.
  static const bool small_budget = (SetMemoryBudgetBytes(kMinMemoryBudgetBytes), true);
  (void)small_budget;
  static const InputFile file(extension);
  WriteInput(file.path(), data, size);
  try {
    read(file.path());
  } catch (const std::bad_alloc& e) {
    std::fprintf(stderr, "unchecked allocation: std::bad_alloc: %s\n", e.what());
    std::abort();
  } catch (const std::length_error& e) {
    std::fprintf(stderr, "unchecked allocation: std::length_error: %s\n", e.what());
    std::abort();
  } catch (const std::exception&) {
    // refused: the CLI prints this as its one error line
  }
  return 0;
}

}  // namespace unshake::fuzz
