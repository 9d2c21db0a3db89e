// unshake codes: placeholder until its issue lands.
#include <stdexcept>

#include "unshake/exe/commands.h"

namespace unshake::cli {

void AddCodesCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("codes", "list and score flutter-shutter codes (not yet built)");
  cmd->allow_extras();
  cmd->callback([] { throw std::runtime_error("codes: not implemented yet"); });
}

}  // namespace unshake::cli
