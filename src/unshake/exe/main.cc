// unshake: the command-line tool. Parses, dispatches, and turns any failure into one line
// on stderr and exit status 2.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/error_line.h"
#include "unshake/image/fft.h"
#include "unshake/image/mat_allocator.h"

static bool IsCommand(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == name) return true;
  }
  return false;
}

// One line, whatever the message holds (paths and log text may hold control characters).
static int PrintError(const char* what) {
  unshake::cli::EndProgress();
  std::fprintf(stderr, "unshake: error: %s\n", unshake::cli::PrintableErrorLine(what).c_str());
  return 2;
}

int main(int argc, char** argv) {
  // Restoration allocates and frees many multi-megabyte FFT windows; glibc would map and unmap
  // each one (page faults were 12% of a 12 MP run). Keep freed memory for reuse instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  unshake::UseHugePageMatAllocator();  // and large images on huge pages (fewer page faults)
  CLI::App app{"unshake: remove motion blur using the motion itself (gyro logs, adjacent frames)"};
  app.set_version_flag("--version", "unshake " UNSHAKE_VERSION);
  app.require_subcommand(1);
  unshake::cli::AddPhotoCommand(app);
  unshake::cli::AddDeconvolveCommand(app);
  unshake::cli::AddSimulateCommand(app);
  unshake::cli::AddKernelsCommand(app);
  unshake::cli::AddEvalCommand(app);
  unshake::cli::AddSequenceCommand(app);
  unshake::cli::AddCodesCommand(app);
  unshake::cli::AddCalibrateCommand(app);
  unshake::cli::AddVideoCommand(app);
  unshake::cli::AddBatchCommand(app);
  for (CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    unshake::cli::AddMemoryBudgetOption(*command);
  }
  // CLI11 would report a missing subcommand; name the unknown word instead.
  if (argc > 1 && argv[1][0] != '-' && !IsCommand(app, argv[1])) {
    std::fprintf(stderr, "unshake: error: unknown command \"%s\" (see unshake --help)\n",
                 unshake::cli::PrintableErrorLine(argv[1]).c_str());
    return 2;
  }
  if (argc > 1 && argv[1][0] != '-') unshake::LoadFftPlansInBackground();  // while it reads
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return PrintError(e.what());
  } catch (const std::bad_alloc&) {
    return PrintError("out of memory (the input asks for more than this machine has)");
  } catch (const std::exception& e) {
    return PrintError(e.what());
  } catch (...) {
    return PrintError("unexpected failure");
  }
  return 0;
}
