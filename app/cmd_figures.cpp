// uavgeo figures --out DIR [--trials N] [--seed S] [--threads T] [--formats png,pdf]
// Wires the command line to analysis/figures.hpp.
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "uavgeo/analysis/figures.hpp"

namespace uavgeo::cli {

namespace {

struct FiguresArguments {
  FiguresOptions options;
  std::string out_dir;
  std::string configs_dir = UAVGEO_DEFAULT_CONFIGS_DIR;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
  std::string formats = "png";
};

int run_figures_command(FiguresArguments& arguments) {
  const MpiSession mpi;
  FiguresOptions& options = arguments.options;
  options.out_dir = arguments.out_dir;
  options.configs_dir = arguments.configs_dir;
  options.plotter.script = arguments.plotter;
  options.formats.clear();
  std::stringstream formats(arguments.formats);
  for (std::string format; std::getline(formats, format, ',');)
    if (!format.empty()) options.formats.push_back(format);
  options.progress = mpi.is_root() ? stderr : nullptr;
  const FiguresResult result = make_figures(options, mpi);
  report_outcome("figures", result.status, result.message, mpi);
  return exit_status(result);
}

}  // namespace

void register_figures(CLI::App& app) {
  auto arguments = std::make_shared<FiguresArguments>();
  arguments->options.threads = default_thread_count();
  CLI::App* figures = app.add_subcommand(
      "figures", "Regenerate the paper's figures 4-7: run the panel configs as campaigns and plot them");
  figures->add_option("--out", arguments->out_dir, "Folder for the figures (campaign files in DIR/campaigns)")
      ->required();
  figures->add_option("--trials", arguments->options.trials, "Trials per panel (>= 1)")->capture_default_str();
  figures->add_option("--seed", arguments->options.seed, "Campaign seed")->capture_default_str();
  figures->add_option("--threads", arguments->options.threads, "OpenMP threads per process (>= 1)")
      ->capture_default_str();
  figures->add_option("--formats", arguments->formats, "Comma-separated figure formats: png, pdf")
      ->capture_default_str();
  figures->add_option("--configs", arguments->configs_dir, "Folder with the panel configs fig4a.yaml ... fig7b.yaml")
      ->capture_default_str();
  figures->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*figures, [arguments] { return run_figures_command(*arguments); });
}

}  // namespace uavgeo::cli
