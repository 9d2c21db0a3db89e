// unshake: the command-line tool. Parses, dispatches, and turns any failure into one line
// on stderr and exit status 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"

int main(int argc, char** argv) {
  CLI::App app{"unshake: remove motion blur using the motion itself (gyro logs, adjacent frames)"};
  app.require_subcommand(1);
  unshake::cli::AddPhotoCommand(app);
  unshake::cli::AddDeconvolveCommand(app);
  unshake::cli::AddSimulateCommand(app);
  unshake::cli::AddKernelsCommand(app);
  unshake::cli::AddEvalCommand(app);
  unshake::cli::AddSequenceCommand(app);
  unshake::cli::AddCodesCommand(app);
  unshake::cli::AddCalibrateCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    unshake::cli::EndProgress();
    std::fprintf(stderr, "unshake: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    unshake::cli::EndProgress();
    std::fprintf(stderr, "unshake: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
