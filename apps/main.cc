// mavis: the command-line tool. Errors become exit codes here and only here:
// 0 success, 1 internal error (a bug), 2 bad input or options (the message names file:line).

#include <exception>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/base/logging.h"

int main(int argc, char** argv) {
  CLI::App app{"mavis: vision-based navigation and active sensing for micro aerial vehicles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mavis 0.1.0");
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.parse_complete_callback([&log_level] { mavis::SetupLogging(log_level); });

  mavis::apps::RegisterDemoCommand(app);  // one line per subcommand, in --help order
#ifdef MAVIS_COMMAND_FLY
  mavis::apps::RegisterFlyCommand(app);
#endif
#ifdef MAVIS_COMMAND_VO
  mavis::apps::RegisterVoCommand(app);
#endif
#ifdef MAVIS_COMMAND_SLAM
  mavis::apps::RegisterSlamCommand(app);
#endif
#ifdef MAVIS_COMMAND_RECON
  mavis::apps::RegisterReconCommand(app);
#endif
#ifdef MAVIS_COMMAND_FUSE
  mavis::apps::RegisterFuseCommand(app);
#endif
#ifdef MAVIS_COMMAND_MODEL
  mavis::apps::RegisterModelCommand(app);
#endif
#ifdef MAVIS_COMMAND_FOLLOW
  mavis::apps::RegisterFollowCommand(app);
#endif
#ifdef MAVIS_COMMAND_COSLAM
  mavis::apps::RegisterCoslamCommand(app);
#endif
#ifdef MAVIS_COMMAND_SIM
  mavis::apps::RegisterSimCommand(app);
#endif
  mavis::apps::RegisterDatasetCommand(app);
  mavis::apps::RegisterCalibCommand(app);
  mavis::apps::RegisterEvalCommand(app);
  mavis::apps::RegisterBenchCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mavis::UserError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return 1;
  }
  return 0;
}
