// uavgeo summary FILE.h5: per-phase MSE, CRLB, efficiency and time to
// accuracy of a campaign (SPEC §10), from analysis/campaign_report.hpp.
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo::cli {

void register_summary(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto csv = std::make_shared<std::string>();
  CLI::App* summary = app.add_subcommand("summary", "Print per-phase statistics of a campaign file");
  summary->add_option("file", *path, "Campaign file (HDF5), finished or partial")->required();
  add_csv_option(*summary, *csv);
  on_run(*summary, [path, csv] {
    const std::filesystem::path input = *path;
    if (!outputs_spare_inputs("summary", {{"--csv", *csv}}, {&input, 1})) return kExitBadInput;
    std::vector<PhaseConfidence> confidence;
    try {
      const CampaignFile file = CampaignFile::open(*path, false);
      confidence = phase_confidence(file);
      print_campaign_report(file, confidence, std::cout);
    } catch (const std::exception& e) {
      std::cerr << "uavgeo summary: error: " << e.what() << '\n';
      return kExitBadInput;
    }
    if (csv->empty()) return kExitSuccess;
    try {
      const std::string label = std::filesystem::path(*path).filename().string();
      write_file_atomically(*csv, [&](std::ostream& out) {
        write_csv_header(out, {"campaign"});
        write_confidence_csv({label}, confidence, out);
      });
    } catch (const std::exception& e) {
      std::cerr << "uavgeo summary: error: " << e.what() << '\n';
      return kExitFailure;
    }
    return kExitSuccess;
  });
}

}  // namespace uavgeo::cli
