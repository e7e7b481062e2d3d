// uavgeo replay FILE --trial N [--re-estimate] [--print] [--plot OUT.png]   (SPEC §10, §17)
// Wires the command line to montecarlo/replay.hpp, and to analysis/ for
// showing the stored trial (its table, its figure). A trial that replays
// differently is a result, not bad input: status 1, the run-time failure of
// SPEC §10 (what was stored is not what the program computes); a file or
// trial that cannot be replayed, or a figure that cannot be drawn, is bad
// input, status 2, refused before anything is written.
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/plotter.hpp"
#include "uavgeo/analysis/trial_table.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/replay.hpp"

namespace uavgeo::cli {

namespace {

struct ReplayArguments {
  std::string file;
  std::string trial;
  bool re_estimate = false;
  bool print = false;
  std::string plot;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
};

// Why --plot cannot go to `plot`, empty when it can: the figure never
// replaces the campaign it draws (output_paths.hpp), and the file must keep
// the trial's positions.
std::string plot_refusal(const std::string& plot, const CampaignFile& file, std::int64_t trial) {
  const std::filesystem::path campaign = file.path();
  if (std::string refusal = output_replaces_input("--plot", plot, {&campaign, 1}); !refusal.empty()) return refusal;
  const std::string undrawable = path_overlay_refusal(file, trial);
  return undrawable.empty() ? undrawable : "--plot: " + undrawable;
}

int run_replay_command(const ReplayArguments& arguments) {
  const auto trial = parse_integer_option<std::int64_t>("replay", "--trial", arguments.trial, 0,
                                                        std::numeric_limits<std::int64_t>::max());
  if (!trial) return kExitBadInput;
  const ReplayOptions options{.trial = *trial,
                              .mode = arguments.re_estimate ? ReplayMode::re_estimate : ReplayMode::rerun};
  try {
    const CampaignFile file = CampaignFile::open(arguments.file, false);
    if (!arguments.plot.empty()) {
      if (const std::string refusal = plot_refusal(arguments.plot, file, options.trial); !refusal.empty()) {
        std::cerr << "uavgeo replay: error: " << refusal << '\n';
        return kExitBadInput;
      }
    }
    const ReplayResult result = replay_trial(file, options);
    print_replay_report(file, options, result, std::cout);
    if (arguments.print) print_trial_table(file, options.trial, std::cout);
    if (!arguments.plot.empty()) {
      const Plotter plotter{.script = arguments.plotter, .stop = {}};
      if (const int status = plotter.draw_trial(arguments.file, options.trial, arguments.plot); status != 0) {
        std::cerr << "uavgeo replay: error: drawing " << arguments.plot << " failed (status " << status << ")\n";
        return kExitFailure;
      }
    }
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
  replay->add_flag("--print", arguments->print,
                   "Also print the stored trial per epoch: phase, waypoint, estimate x and y, its error, "
                   "sqrt(trace CRLB), the estimator status");
  replay->add_option("--plot", arguments->plot,
                     "Also draw the stored trial into this PNG/PDF file: its UAV paths and estimates over the "
                     "emitters and threats, and its error against sqrt(trace CRLB) (needs a --store full file)")
      ->check(kFigureFile);
  replay->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*replay, [arguments] { return run_replay_command(*arguments); });
}

}  // namespace uavgeo::cli
