// unshake calibrate: placeholder until its issue lands.
#include <stdexcept>

#include "unshake/exe/commands.h"

namespace unshake::cli {

void AddCalibrateCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("calibrate", "calibrate intrinsics and IMU axes from photos (not yet built)");
  cmd->allow_extras();
  cmd->callback([] { throw std::runtime_error("calibrate: not implemented yet"); });
}

}  // namespace unshake::cli
