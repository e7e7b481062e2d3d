// uavgeo campaign CONFIG --trials N --seed S --out FILE.h5 [--threads T]
//   [--set k=v]... [--resume] [--store full|summary] [--force]   (SPEC §10)
//   [--flush-interval SECONDS] [--shard I/N]
// Wires the command line to montecarlo/campaign.hpp, which does the work.
#include <cstdint>
#include <cstdio>
#include <limits>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo::cli {

namespace {

struct CampaignArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string trials;
  std::string seed;
  std::string output;
  std::string threads = std::to_string(default_thread_count());
  std::string store = "full";
  std::string shard;  // empty: the whole campaign
  bool resume = false;
  bool force = false;
  double flush_interval_s = CampaignOptions{}.flush_interval_s;
};

int run_campaign_command(const CampaignArguments& arguments, const std::string& command_line) {
  // Every rank of an mpirun loads the config and runs; only rank 0 speaks.
  const MpiSession mpi;
  const auto trials = parse_integer_option<std::int64_t>("campaign", "--trials", arguments.trials, 1, kMaxTrials);
  const auto seed = parse_integer_option<std::uint64_t>("campaign", "--seed", arguments.seed, 0,
                                                        std::numeric_limits<std::uint64_t>::max());
  const auto threads = parse_integer_option<int>("campaign", "--threads", arguments.threads, 1, kMaxThreads);
  if (!trials || !seed || !threads) return kExitBadInput;
  std::optional<Shard> shard;
  if (!arguments.shard.empty()) {
    shard = Shard::parse(arguments.shard);
    if (!shard) {
      if (mpi.is_root()) {
        std::cerr << "uavgeo campaign: error: --shard: expected I/N, whole numbers with 0 <= I < N, got \""
                  << arguments.shard << "\"\n";
      }
      return kExitBadInput;
    }
  }
  std::optional<MissionConfig> config;
  if (mpi.is_root()) {
    config = load_config_or_report(arguments.config, arguments.overrides);
  } else {
    config = load_mission_config(arguments.config, arguments.overrides).config;
  }
  CampaignOptions options;
  options.seed = *seed;
  options.trials = *trials;
  options.threads = *threads;
  options.inputs = {arguments.config};
  options.store = store_mode_from_string(arguments.store).value_or(StoreMode::full);
  options.shard = shard;
  options.output = arguments.output;
  options.resume = arguments.resume;
  options.force = arguments.force;
  options.flush_interval_s = arguments.flush_interval_s;
  options.command_line = command_line;
  for (const std::string& item : arguments.overrides) options.overrides += (options.overrides.empty() ? "" : "\n") + item;
  options.progress = mpi.is_root() ? stderr : nullptr;
  if (!config) {
    // run_campaign checks the options itself; here only so that one run names
    // a bad option beside a bad config.
    const std::string problem = options.validate();
    if (mpi.is_root() && !problem.empty()) std::cerr << "uavgeo campaign: error: " << problem << '\n';
    return kExitBadInput;
  }

  const InterruptScope interrupts;
  options.stop = interrupts.token();
  const CampaignResult result = run_campaign(*config, options, mission_trial_workers(*config), mpi);
  report_outcome("campaign", result.status, result.message, mpi);
  return exit_status(result);
}

}  // namespace

void register_campaign(CLI::App& app, const std::string& command_line) {
  auto arguments = std::make_shared<CampaignArguments>();
  CLI::App* campaign = app.add_subcommand(
      "campaign", "Run a Monte Carlo campaign of a mission and write every trial to an HDF5 file");
  campaign->add_option("config", arguments->config, "Mission config file (YAML)")->required();
  campaign->add_option("--trials", arguments->trials, "Number of trials N (1 to " + std::to_string(kMaxTrials) + ")")
      ->type_name("INT")
      ->required();
  campaign->add_option("--seed", arguments->seed,
                       "Campaign seed, 0 to 2^64-1: trial n's noise depends on (seed, n) only")
      ->type_name("UINT64")
      ->required();
  campaign->add_option("--out", arguments->output, "Output file (HDF5); written as FILE.partial until complete")
      ->required();
  campaign->add_option("--threads", arguments->threads,
                       "OpenMP threads per process (1 to " + std::to_string(kMaxThreads) +
                           "; no more are used than there are trials to run)")
      ->type_name("INT")
      ->capture_default_str();
  add_set_option(*campaign, arguments->overrides);
  campaign->add_option("--shard", arguments->shard,
                       "Run only shard I of N: trials floor(I*T/N) to floor((I+1)*T/N)-1 of the --trials T campaign, "
                       "into a shard file that uavgeo merge joins with the others (0 <= I < N <= T)")
      ->type_name("I/N");
  campaign->add_flag("--resume", arguments->resume,
                     "Finish an interrupted campaign: run only its missing trials; with a larger --trials, grow a "
                     "finished or interrupted one to that many (the result equals a fresh run)");
  campaign->add_option("--store", arguments->store, "full: every dataset; summary: no trajectories or measurements")
      ->check(CLI::IsMember(names_of(kStoreModeNames)))
      ->capture_default_str();
  campaign->add_flag("--force", arguments->force, "Replace an existing output (without --resume: and a partial one)");
  campaign->add_option("--flush-interval", arguments->flush_interval_s,
                       "Seconds between flushes of the completed trials to disk: a killed process loses at most "
                       "the trials of one interval (> 0)")
      ->capture_default_str();
  on_run(*campaign, [arguments, command_line] { return run_campaign_command(*arguments, command_line); });
}

}  // namespace uavgeo::cli
