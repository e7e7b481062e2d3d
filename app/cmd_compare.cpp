// uavgeo compare FILE.h5... [--plot OUT.png]   (SPEC §10)
// Wires the command line to analysis/comparison.hpp.
#include <memory>
#include <vector>

#include "commands.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/plotter.hpp"

namespace uavgeo::cli {

namespace {

struct CompareArguments {
  std::vector<std::string> files;
  std::string plot;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
};

int run_compare_command(const CompareArguments& arguments) {
  std::vector<CampaignComparison> campaigns;
  for (const std::string& path : arguments.files) {
    try {
      campaigns.push_back(compare_campaign(CampaignFile::open(path, false)));
    } catch (const std::exception& e) {
      std::cerr << "uavgeo compare: error: " << e.what() << '\n';
      return kExitBadInput;
    }
  }
  print_comparison(campaigns, std::cout);
  if (!arguments.plot.empty()) {
    const Plotter plotter{.script = arguments.plotter};
    if (const int status = plotter.draw_mse_overlay(arguments.files, arguments.plot); status != 0) {
      std::cerr << "uavgeo compare: error: drawing " << arguments.plot << " failed (status " << status << ")\n";
      return kExitFailure;
    }
  }
  return kExitSuccess;
}

}  // namespace

void register_compare(CLI::App& app) {
  auto arguments = std::make_shared<CompareArguments>();
  CLI::App* compare = app.add_subcommand("compare", "Side-by-side table of several campaigns (sensor mixes, beta, kappa)");
  compare->add_option("files", arguments->files, "Campaign files (HDF5)")->required();
  compare->add_option("--plot", arguments->plot, "Also draw the overlaid MSE curves into this PNG/PDF file");
  compare->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*compare, [arguments] { return run_compare_command(*arguments); });
}

}  // namespace uavgeo::cli
