#pragma once

// One Register function per subcommand, each in its own file (apps/commands/<name>_command.cc).
// A command parses its options there and calls a function that tests can call too.

#include <CLI/CLI.hpp>

namespace mavis::apps {

void RegisterDatasetCommand(CLI::App& app);
void RegisterEvalCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);
void RegisterCalibCommand(CLI::App& app);
void RegisterBenchCommand(CLI::App& app);
void RegisterSimCommand(CLI::App& app);
void RegisterFlyCommand(CLI::App& app);
void RegisterVoCommand(CLI::App& app);
void RegisterSlamCommand(CLI::App& app);
void RegisterReconCommand(CLI::App& app);
void RegisterFuseCommand(CLI::App& app);
void RegisterModelCommand(CLI::App& app);
void RegisterFollowCommand(CLI::App& app);
void RegisterCoslamCommand(CLI::App& app);

}  // namespace mavis::apps
