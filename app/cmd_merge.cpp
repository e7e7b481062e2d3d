// uavgeo merge OUT SHARD... [--force]   (SPEC §10, §17)
// Wires the command line to montecarlo/merge.hpp, which does the work.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/merge.hpp"

namespace uavgeo::cli {

namespace {

struct MergeArguments {
  std::string output;
  std::vector<std::string> shards;
  bool force = false;
};

int run_merge_command(const MergeArguments& arguments, const std::string& command_line) {
  MergeOptions options;
  options.output = arguments.output;
  options.shards.assign(arguments.shards.begin(), arguments.shards.end());
  options.force = arguments.force;
  options.command_line = command_line;
  options.progress = stderr;
  const InterruptScope interrupts("\nuavgeo merge: stopping: nothing will be written\n");
  options.stop = interrupts.token();
  const CampaignResult result = merge_shards(options);
  if (!result.message.empty()) {
    const bool error = result.status == CampaignStatus::bad_input || result.status == CampaignStatus::runtime_failure;
    std::cerr << "uavgeo merge: " << (error ? "error: " : "") << result.message << '\n';
  }
  return exit_status(result);
}

}  // namespace

void register_merge(CLI::App& app, const std::string& command_line) {
  auto arguments = std::make_shared<MergeArguments>();
  CLI::App* merge = app.add_subcommand(
      "merge",
      "Join the shard files of campaign --shard I/N into the file one run of all the trials writes (summary "
      "recomputed); refuses gaps, overlaps, incomplete shards and shards of another campaign");
  merge->add_option("out", arguments->output, "The merged campaign file (HDF5); written as OUT.partial until complete")
      ->required();
  merge->add_option("shards", arguments->shards, "The shard files, in any order")->required()->expected(1, -1);
  merge->add_flag("--force", arguments->force, "Replace an existing OUT");
  on_run(*merge, [arguments, command_line] { return run_merge_command(*arguments, command_line); });
}

}  // namespace uavgeo::cli
