// unshake sequence: placeholder until its issue lands.
#include <stdexcept>

#include "unshake/exe/commands.h"

namespace unshake::cli {

void AddSequenceCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("sequence", "deblur a robot side-camera sequence (not yet built)");
  cmd->allow_extras();
  cmd->callback([] { throw std::runtime_error("sequence: not implemented yet"); });
}

}  // namespace unshake::cli
