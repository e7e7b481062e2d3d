// uavgeo summary FILE.h5: per-phase MSE, CRLB, efficiency and time to
// accuracy of a campaign (SPEC §10), from montecarlo/campaign_report.hpp.
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_report.hpp"

namespace uavgeo::cli {

void register_summary(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* summary = app.add_subcommand("summary", "Print per-phase statistics of a campaign file");
  summary->add_option("file", *path, "Campaign file (HDF5), finished or partial")->required();
  on_run(*summary, [path] {
    try {
      print_campaign_report(CampaignFile::open(*path, false), std::cout);
    } catch (const std::exception& e) {
      std::cerr << "uavgeo summary: error: " << e.what() << '\n';
      return kExitBadInput;
    }
    return kExitSuccess;
  });
}

}  // namespace uavgeo::cli
