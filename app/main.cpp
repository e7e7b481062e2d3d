// uavgeo: one executable, one subcommand per task (SPEC §10). A new command
// goes in its own cmd_<name>.cpp with a register_<name> declared in
// commands.hpp, and one line below.
#include <exception>
#include <iostream>
#include <span>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  namespace cli = uavgeo::cli;
  CLI::App app{"uavgeo: Monte Carlo engine for passive emitter localization by UAVs"};
  app.set_version_flag("--version", std::string("uavgeo ") + UAVGEO_VERSION + " (git " + UAVGEO_GIT_REVISION + ")");
  app.require_subcommand(1);

  cli::register_validate(app);
  const std::span arguments(static_cast<const char* const*>(argv), static_cast<std::size_t>(argc));
  const std::string command_line = cli::shell_quoted(arguments);
  cli::register_campaign(app, command_line);
  cli::register_summary(app);
  cli::register_compare(app);
  cli::register_figures(app, command_line);
  cli::register_study(app, command_line);
  cli::register_replay(app);
  cli::register_merge(app, command_line);
  cli::register_report(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status, already reported
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here as well, with CLI11's status 0.
    return app.exit(e) == 0 ? cli::kExitSuccess : cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "uavgeo: error: " << e.what() << '\n';
    return cli::kExitFailure;
  }
  return cli::kExitSuccess;
}
