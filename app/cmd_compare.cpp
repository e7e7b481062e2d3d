// uavgeo compare FILE.h5... [--plot OUT.png] [--paths OUT.png [--trial N]] [--csv FILE]   (SPEC §10, §16)
// Wires the command line to analysis/comparison.hpp.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/plotter.hpp"

namespace uavgeo::cli {

namespace {

struct CompareArguments {
  std::vector<std::string> files;
  std::string plot;
  std::string paths;
  std::string trial = "0";
  std::string csv;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
};

int run_compare_command(const CompareArguments& arguments) {
  const auto trial = parse_integer_option<std::int64_t>("compare", "--trial", arguments.trial, 0, kMaxTrials - 1);
  if (!trial) return kExitBadInput;
  const std::vector<std::filesystem::path> inputs(arguments.files.begin(), arguments.files.end());
  const std::initializer_list<NamedOutput> outputs{
      {"--csv", arguments.csv}, {"--plot", arguments.plot}, {"--paths", arguments.paths}};
  if (!outputs_spare_inputs("compare", outputs, inputs)) return kExitBadInput;
  std::vector<CampaignComparison> campaigns;
  for (const std::string& path : arguments.files) {
    try {
      const CampaignFile file = CampaignFile::open(path, false);
      // Refused before any table or figure, so that bad input writes nothing.
      if (!arguments.paths.empty()) {
        if (const std::string refusal = path_overlay_refusal(file, *trial); !refusal.empty()) {
          std::cerr << "uavgeo compare: error: --paths: " << refusal << '\n';
          return kExitBadInput;
        }
      }
      campaigns.push_back(compare_campaign(file));
    } catch (const std::exception& e) {
      std::cerr << "uavgeo compare: error: " << e.what() << '\n';
      return kExitBadInput;
    }
  }
  print_comparison(campaigns, std::cout);
  if (!arguments.csv.empty()) {
    try {
      write_file_atomically(arguments.csv, [&](std::ostream& out) { write_comparison_csv(campaigns, out); });
    } catch (const std::exception& e) {
      std::cerr << "uavgeo compare: error: " << e.what() << '\n';
      return kExitFailure;
    }
  }
  const Plotter plotter{.script = arguments.plotter, .stop = {}};
  const auto drawn = [](const std::string& output, int status) {
    if (status != 0) std::cerr << "uavgeo compare: error: drawing " << output << " failed (status " << status << ")\n";
    return status == 0;
  };
  if (!arguments.plot.empty() && !drawn(arguments.plot, plotter.draw_mse_overlay(arguments.files, arguments.plot)))
    return kExitFailure;
  if (!arguments.paths.empty() &&
      !drawn(arguments.paths, plotter.draw_path_overlay(arguments.files, *trial, arguments.paths)))
    return kExitFailure;
  return kExitSuccess;
}

}  // namespace

void register_compare(CLI::App& app) {
  auto arguments = std::make_shared<CompareArguments>();
  CLI::App* compare = app.add_subcommand("compare",
                                         "Side-by-side table of several campaigns (sensor mixes, beta, kappa), "
                                         "ranked per phase with every pair's difference");
  compare->add_option("files", arguments->files, "Campaign files (HDF5)")->required();
  compare->add_option("--plot", arguments->plot, "Also draw the overlaid MSE curves into this PNG/PDF file")
      ->check(kFigureFile);
  CLI::Option* paths = compare->add_option(
      "--paths", arguments->paths,
      "Also draw one trial's UAV paths of every campaign, over the emitters and threats, into this PNG/PDF file "
      "(needs --store full files)")
      ->check(kFigureFile);
  compare->add_option("--trial", arguments->trial, "The trial --paths draws")
      ->type_name("INT")
      ->capture_default_str()
      ->needs(paths);
  add_csv_option(*compare, arguments->csv);
  compare->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*compare, [arguments] { return run_compare_command(*arguments); });
}

}  // namespace uavgeo::cli
