// The uavgeo subcommands. Each lives in its own cmd_<name>.cpp and adds itself
// to the root CLI::App through a register_<name> function that main.cpp calls;
// the subcommand's callback runs the command, which ends with an exit status
// of SPEC §10.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo::cli {

// Exit statuses of SPEC §10.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;   // run-time failure
inline constexpr int kExitBadInput = 2;  // bad usage or bad input; nothing written

// The arguments as a POSIX shell would read them back: each word that is
// not plain is single-quoted, with ' written as '\''.
inline std::string shell_quoted(std::span<const char* const> arguments) {
  std::string line;
  for (const std::string_view argument : arguments) {
    if (!line.empty()) line += ' ';
    const bool plain = !argument.empty() && argument.find_first_not_of(
                                                "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
                                                "_-+=/.,:@%") == std::string_view::npos;
    if (plain) {
      line += argument;
      continue;
    }
    line += '\'';
    for (const char c : argument) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += '\'';
  }
  return line;
}

// Runs `command` when `subcommand` is selected. A non-zero status reaches main
// as a CLI::RuntimeError, CLI11's channel for a callback's exit code.
inline void on_run(CLI::App& subcommand, std::function<int()> command) {
  subcommand.callback([command = std::move(command)] {
    if (const int status = command(); status != kExitSuccess) throw CLI::RuntimeError(status);
  });
}

// `--csv FILE` of summary and compare: refused at parse time (status 2,
// nothing computed) unless FILE's folder exists; the table is written
// through FILE.partial and a rename (write_file_atomically).
inline CLI::Option* add_csv_option(CLI::App& subcommand, std::string& path) {
  static const CLI::Validator kInAnExistingFolder(
      [](std::string& file) {
        const std::filesystem::path folder = std::filesystem::path(file).parent_path();
        std::error_code ec;
        if (std::filesystem::is_directory(folder.empty() ? std::filesystem::path(".") : folder, ec)) return std::string();
        return "no folder " + folder.string() + " to write " + file + " in";
      },
      "FILE");
  return subcommand.add_option("--csv", path, "Also write the statistics as tidy CSV to this file")
      ->check(kInAnExistingFolder);
}

// A figure file of compare --plot/--paths and replay --plot. matplotlib takes
// the format from the extension and fails on one it lacks only after the
// table; these are the two the figures are made in (SPEC §12).
inline const CLI::Validator kFigureFile(
    [](std::string& path) {
      std::string extension = std::filesystem::path(path).extension().string();
      std::ranges::transform(extension, extension.begin(),
                             [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      return extension == ".png" || extension == ".pdf" ? std::string() : "expected a .png or .pdf file, got " + path;
    },
    "PNG|PDF");

// `--set key.path=value` (SPEC §9). One value per occurrence, so that
// `--set a=1 config.yaml` leaves config.yaml to the positional argument.
inline CLI::Option* add_set_option(CLI::App& subcommand, std::vector<std::string>& overrides) {
  return subcommand
      .add_option("--set", overrides, "Override a config key, e.g. --set planner.beta_max=20 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

// The value of an integer option, parsed exactly: CLI11 turns "-1" into
// 2^64 - 1 for an unsigned option and saturates past the type's range, so
// that distinct seeds on the command line could run identical campaigns.
// Nullopt after printing why (the caller exits with kExitBadInput).
template <typename Integer>
std::optional<Integer> parse_integer_option(const char* command, std::string_view option, const std::string& text,
                                            Integer minimum, Integer maximum) {
  Integer value{};
  const char* const end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc{} || stop != end || value < minimum || value > maximum) {
    std::cerr << "uavgeo " << command << ": error: " << option << ": expected a whole number from " << +minimum
              << " to " << +maximum << ", got \"" << text << "\"\n";
    return std::nullopt;
  }
  return value;
}

// "png,,pdf" -> {"png", "pdf"}: an option's comma-separated list, without empty items.
inline std::vector<std::string> comma_separated(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  for (std::istringstream list(text); std::getline(list, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

// The config at `path` with `overrides` applied, or nullopt; every error and
// warning goes to stderr.
inline std::optional<MissionConfig> load_config_or_report(const std::string& path,
                                                          const std::vector<std::string>& overrides) {
  ConfigLoadResult result = load_mission_config(path, overrides);
  for (const ConfigDiagnostic& diagnostic : result.errors) std::cerr << diagnostic.format() << '\n';
  for (const ConfigDiagnostic& diagnostic : result.warnings) std::cerr << diagnostic.format() << '\n';
  return std::move(result.config);
}

// The closing message of a long-running command, printed once (by rank 0);
// failures are marked as errors, notes (e.g. how to resume) are not.
inline void report_outcome(const char* command, CampaignStatus status, const std::string& message,
                           const MpiSession& mpi) {
  if (!mpi.is_root() || message.empty()) return;
  const bool error = status == CampaignStatus::bad_input || status == CampaignStatus::runtime_failure;
  std::cerr << "uavgeo " << command << ": " << (error ? "error: " : "") << message << '\n';
}

void register_validate(CLI::App& app);
// `command_line`: the executable's arguments, shell-quoted (shell_quoted),
// for the root attribute command_line (SPEC §17) of the campaign files the
// command writes.
void register_campaign(CLI::App& app, const std::string& command_line);
void register_summary(CLI::App& app);
void register_compare(CLI::App& app);
void register_figures(CLI::App& app, const std::string& command_line);
void register_study(CLI::App& app, const std::string& command_line);
void register_replay(CLI::App& app);
void register_merge(CLI::App& app, const std::string& command_line);
void register_report(CLI::App& app);

}  // namespace uavgeo::cli
