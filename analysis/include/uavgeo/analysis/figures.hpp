// `uavgeo figures` (SPEC §10, §12): runs the paper's eight panel configs as
// campaigns and draws figures 4–7 from the campaign files. A campaign file
// whose config, seed and trial count match is reused, and an interrupted one
// is resumed, so re-plotting is instant and an interruption loses nothing.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "uavgeo/analysis/plotter.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo {

// The panels of SPEC §12, each configs/<panel>.yaml.
inline const std::vector<std::string> kPaperPanels{"fig4a", "fig4b", "fig5a", "fig5b",
                                                   "fig6a", "fig6b", "fig7a", "fig7b"};
// The paper scenario with the sensor mixes of SPEC §13, drawn like the panels.
inline const std::vector<std::string> kSensorMixPanels{"mix-tdoa", "mix-aoa-tdoa", "mix-aoa-fdoa", "mix-all-four"};
// Panel 7(a) under the planners of SPEC §14, with the paper's first, so that
// summary.txt compares them side by side.
inline const std::vector<std::string> kPlannerPanels{"fig7a", "fig7a-aoptimal", "fig7a-turn15", "fig7a-orbit"};

// `--panels`: "paper", "mixes", "planners", "all" (each config once), or a comma-separated list of config
// names (configs/<name>.yaml). Empty with `error` set for an empty list.
std::vector<std::string> panels_from_text(const std::string& text, std::string& error);

struct FiguresOptions {
  std::filesystem::path configs_dir;  // holds <panel>.yaml
  std::filesystem::path out_dir;      // figures; campaign files go to out_dir/campaigns
  std::vector<std::string> panels = kPaperPanels;  // each configs_dir/<panel>.yaml
  std::int64_t trials = 100;          // per panel, >= 1
  std::uint64_t seed = 1;
  int threads = 1;  // >= 1
  std::vector<std::string> formats{"png"};  // png and/or pdf
  Plotter plotter;
  std::string command_line;       // root attribute command_line of every campaign file (SPEC §17)
  std::FILE* progress = nullptr;  // campaign progress and pipeline notes
  StopToken stop;                 // ends the running campaign early (CampaignOptions::stop)

  std::string validate() const;  // empty when valid
};

struct FiguresResult {
  CampaignStatus status = CampaignStatus::bad_input;
  std::string message;
  int signal = 0;  // set when a campaign was interrupted
  std::vector<std::filesystem::path> campaign_files;
};

int exit_status(const FiguresResult& result);

// Every rank of an MPI run calls it; the campaigns are distributed, and rank 0
// draws.
FiguresResult make_figures(const FiguresOptions& options, const MpiSession& mpi);

}  // namespace uavgeo
