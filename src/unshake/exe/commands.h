// Each command registers itself on the top-level app; its callback does the work.
#pragma once

#include <CLI/CLI.hpp>

namespace unshake::cli {

void AddPhotoCommand(CLI::App& app);
void AddDeconvolveCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddKernelsCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddSequenceCommand(CLI::App& app);   // robot side camera (sequence_command.cc)
void AddCodesCommand(CLI::App& app);      // flutter-shutter codes (codes_command.cc)
void AddCalibrateCommand(CLI::App& app);  // intrinsics and axes (calibrate_command.cc)
void AddVideoCommand(CLI::App& app);      // video and image sequences (video_command.cc)
void AddBatchCommand(CLI::App& app);      // a CSV of photo jobs (batch_command.cc)

}  // namespace unshake::cli
