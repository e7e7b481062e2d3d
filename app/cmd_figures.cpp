// uavgeo figures --out DIR [--panels paper|mixes|planners|all|LIST] [--trials N] [--seed S] [--threads T] [--formats png,pdf]
// Wires the command line to analysis/figures.hpp.
#include <cstdint>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/figures.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"

namespace uavgeo::cli {

namespace {

struct FiguresArguments {
  FiguresOptions options;
  std::string trials = std::to_string(FiguresOptions{}.trials);
  std::string seed = std::to_string(FiguresOptions{}.seed);
  std::string threads = std::to_string(default_thread_count());
  std::string out_dir;
  std::string configs_dir = UAVGEO_DEFAULT_CONFIGS_DIR;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
  std::string formats = "png";
  std::string panels = "paper";
};

int run_figures_command(FiguresArguments& arguments, const std::string& command_line) {
  const MpiSession mpi;
  FiguresOptions& options = arguments.options;
  const auto trials = parse_integer_option<std::int64_t>("figures", "--trials", arguments.trials, 1, kMaxTrials);
  const auto seed = parse_integer_option<std::uint64_t>("figures", "--seed", arguments.seed, 0,
                                                        std::numeric_limits<std::uint64_t>::max());
  const auto threads = parse_integer_option<int>("figures", "--threads", arguments.threads, 1, kMaxThreads);
  if (!trials || !seed || !threads) return kExitBadInput;
  std::string panels_error;
  options.panels = panels_from_text(arguments.panels, panels_error);
  if (!panels_error.empty()) {
    std::cerr << "uavgeo figures: error: " << panels_error << '\n';
    return kExitBadInput;
  }
  std::vector<std::filesystem::path> configs;
  for (const std::string& panel : options.panels)
    configs.push_back(std::filesystem::path(arguments.configs_dir) / (panel + ".yaml"));
  if (!outputs_spare_inputs("figures", {{"--out", std::filesystem::path(arguments.out_dir) / "summary.txt"}},
                            configs))
    return kExitBadInput;
  options.trials = *trials;
  options.seed = *seed;
  options.threads = *threads;
  options.out_dir = arguments.out_dir;
  options.configs_dir = arguments.configs_dir;
  options.plotter.script = arguments.plotter;
  options.formats = comma_separated(arguments.formats);
  options.command_line = command_line;
  options.progress = mpi.is_root() ? stderr : nullptr;
  const InterruptScope interrupts;
  options.stop = interrupts.token();
  options.plotter.stop = options.stop;
  const FiguresResult result = make_figures(options, mpi);
  report_outcome("figures", result.status, result.message, mpi);
  return exit_status(result);
}

}  // namespace

void register_figures(CLI::App& app, const std::string& command_line) {
  auto arguments = std::make_shared<FiguresArguments>();
  CLI::App* figures = app.add_subcommand(
      "figures", "Regenerate the paper's figures 4-7: run the panel configs as campaigns and plot them");
  figures->add_option("--out", arguments->out_dir, "Folder for the figures (campaign files in DIR/campaigns)")
      ->required();
  figures->add_option("--trials", arguments->trials, "Trials per panel (1 to " + std::to_string(kMaxTrials) + ")")
      ->type_name("INT")
      ->capture_default_str();
  figures->add_option("--seed", arguments->seed, "Campaign seed, 0 to 2^64-1")
      ->type_name("UINT64")
      ->capture_default_str();
  figures->add_option("--threads", arguments->threads, "OpenMP threads per process (1 to " + std::to_string(kMaxThreads) + ")")
      ->type_name("INT")
      ->capture_default_str();
  figures->add_option("--formats", arguments->formats, "Comma-separated figure formats: png, pdf")
      ->capture_default_str();
  figures->add_option("--panels", arguments->panels,
                      "paper (figures 4-7), mixes (the TDOA/FDOA sensor mixes), planners (fig7a under the planners "
                      "of SPEC 14), all, or a comma-separated list of config names in --configs")
      ->capture_default_str();
  figures->add_option("--configs", arguments->configs_dir, "Folder with the panel configs fig4a.yaml ... fig7b.yaml")
      ->capture_default_str();
  figures->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*figures, [arguments, command_line] { return run_figures_command(*arguments, command_line); });
}

}  // namespace uavgeo::cli
