#include "uavgeo/analysis/figures.hpp"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "uavgeo/analysis/campaign_cache.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/config/config_yaml.hpp"

namespace uavgeo {
namespace {

std::filesystem::path campaign_path(const FiguresOptions& options, const std::string& panel) {
  return options.out_dir / "campaigns" / (panel + ".h5");
}

void write_summary(const FiguresOptions& options, const std::vector<std::filesystem::path>& files) {
  std::vector<CampaignComparison> campaigns;
  for (const auto& path : files) campaigns.push_back(compare_campaign(CampaignFile::open(path, false)));
  std::ofstream out(options.out_dir / "summary.txt");
  print_comparison(campaigns, out);
  if (!out) throw std::runtime_error("cannot write " + (options.out_dir / "summary.txt").string());
}

}  // namespace

std::vector<std::string> panels_from_text(const std::string& text, std::string& error) {
  if (text == "paper") return kPaperPanels;
  if (text == "mixes") return kSensorMixPanels;
  if (text == "planners") return kPlannerPanels;
  if (text == "all") {
    std::vector<std::string> all = kPaperPanels;
    for (const auto* group : {&kSensorMixPanels, &kPlannerPanels}) {
      for (const std::string& panel : *group) {
        if (std::ranges::find(all, panel) == all.end()) all.push_back(panel);
      }
    }
    return all;
  }
  std::vector<std::string> panels;
  std::stringstream list(text);
  for (std::string panel; std::getline(list, panel, ',');)
    if (!panel.empty()) panels.push_back(panel);
  if (panels.empty()) error = "--panels needs paper, mixes, planners, all or a list of config names";
  return panels;
}

std::string FiguresOptions::validate() const {
  if (panels.empty()) return "no panels to draw";
  for (const std::string& panel : panels) {
    // A panel names a file in configs_dir and in out_dir/campaigns.
    if (panel.find('/') != std::string::npos || panel == "." || panel == "..")
      return "a panel is a config name without a folder, got '" + panel + "'";
  }
  if (trials < 1) return "--trials must be at least 1";
  if (threads < 1) return "--threads must be at least 1";
  if (std::string problem = unsupported_figure_format(formats); !problem.empty()) return problem;
  std::error_code ec;
  if (!std::filesystem::is_directory(configs_dir, ec)) return "no configs folder at " + configs_dir.string();
  if (!std::filesystem::is_regular_file(plotter.script, ec)) return "no plotting script at " + plotter.script.string();
  return {};
}

int exit_status(const FiguresResult& result) {
  CampaignResult campaign;
  campaign.status = result.status;
  campaign.signal = result.signal;
  return exit_status(campaign);
}

FiguresResult make_figures(const FiguresOptions& options, const MpiSession& mpi) {
  FiguresResult result;
  if (std::string problem = options.validate(); !problem.empty()) {
    result.message = std::move(problem);
    return result;
  }
  // Every config is checked before the first campaign starts (SPEC §9).
  std::vector<MissionConfig> configs;
  const std::vector<std::string>& panels = options.panels;
  for (const std::string& panel : panels) {
    ConfigLoadResult loaded = load_mission_config((options.configs_dir / (panel + ".yaml")).string());
    for (const ConfigDiagnostic& error : loaded.errors) result.message += error.format() + "\n";
    if (loaded.config) configs.push_back(std::move(*loaded.config));
  }
  if (configs.size() != panels.size()) return result;

  std::error_code ec;
  std::filesystem::create_directories(options.out_dir / "campaigns", ec);
  if (ec) {
    result.message = "cannot create " + (options.out_dir / "campaigns").string() + ": " + ec.message();
    return result;
  }
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const std::filesystem::path output = campaign_path(options, panels[p]);
    if (mpi.is_root() && options.progress) std::fprintf(options.progress, "uavgeo figures: %s\n", panels[p].c_str());
    CampaignOptions campaign;
    campaign.seed = options.seed;
    campaign.trials = options.trials;
    campaign.threads = options.threads;
    campaign.store = StoreMode::full;
    campaign.output = output;
    campaign.command_line = options.command_line;
    campaign.progress = options.progress;
    campaign.stop = options.stop;
    campaign.inputs = {options.configs_dir / (panels[p] + ".yaml")};
    const CampaignResult run = run_cached_campaign(configs[p], campaign, mpi);
    if (run.status != CampaignStatus::completed) {
      result.status = run.status;
      result.signal = run.signal;
      result.message = panels[p] + ": " + run.message;
      return result;
    }
    result.campaign_files.push_back(output);
  }
  if (!mpi.is_root()) {
    result.status = CampaignStatus::completed;
    return result;
  }
  try {
    write_summary(options, result.campaign_files);
  } catch (const std::exception& e) {
    result.status = CampaignStatus::runtime_failure;
    result.message = e.what();
    return result;
  }
  if (std::string failure = options.plotter.draw({"--campaigns", (options.out_dir / "campaigns").string(), "--out",
                                                   options.out_dir.string(), "--formats", comma_joined(options.formats),
                                                   "--panels", comma_joined(panels)});
      !failure.empty()) {
    // Exit status 128 + the signal, as a campaign stopped by it (Plotter::draw).
    result.status =
        options.plotter.stop.stop_requested() ? CampaignStatus::interrupted : CampaignStatus::runtime_failure;
    result.signal = options.plotter.stop.reason();
    result.message = std::move(failure);
    return result;
  }
  result.status = CampaignStatus::completed;
  result.message = "figures and summary.txt in " + options.out_dir.string();
  return result;
}

}  // namespace uavgeo
