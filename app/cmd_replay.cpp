// uavgeo replay FILE --trial N [--re-estimate]   (SPEC §10, §17)
// Wires the command line to montecarlo/replay.hpp. A trial that replays
// differently is a result, not bad input: status 1, the run-time failure of
// SPEC §10 (what was stored is not what the program computes); a file or
// trial that cannot be replayed is bad input, status 2.
#include <cstdint>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "commands.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/replay.hpp"

namespace uavgeo::cli {

namespace {

struct ReplayArguments {
  std::string file;
  std::string trial;
  bool re_estimate = false;
};

int run_replay_command(const ReplayArguments& arguments) {
  const auto trial = parse_integer_option<std::int64_t>("replay", "--trial", arguments.trial, 0,
                                                        std::numeric_limits<std::int64_t>::max());
  if (!trial) return kExitBadInput;
  const ReplayOptions options{.trial = *trial,
                              .mode = arguments.re_estimate ? ReplayMode::re_estimate : ReplayMode::rerun};
  try {
    const CampaignFile file = CampaignFile::open(arguments.file, false);
    const ReplayResult result = replay_trial(file, options);
    print_replay_report(file, options, result, std::cout);
    return result.equal() ? kExitSuccess : kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "uavgeo replay: error: " << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace

void register_replay(CLI::App& app) {
  auto arguments = std::make_shared<ReplayArguments>();
  CLI::App* replay = app.add_subcommand(
      "replay",
      "Run one trial of a campaign file again and compare it with the stored datasets, bit for bit: exit 0 equal, "
      "1 different, 2 not replayable");
  replay->add_option("file", arguments->file, "Campaign file (HDF5), finished or partial")->required();
  replay->add_option("--trial", arguments->trial, "The trial to replay, from 0; a completed one")
      ->type_name("INT")
      ->required();
  replay->add_flag("--re-estimate", arguments->re_estimate,
                   "Re-estimate from the stored measurements and UAV positions instead (needs a --store full file), "
                   "comparing the estimates, CRLBs, estimator statuses and iterations");
  on_run(*replay, [arguments] { return run_replay_command(*arguments); });
}

}  // namespace uavgeo::cli
