// The Python plotting script (analysis/python/plot_figures.py), which only
// draws what the campaign files hold. Run with an argument vector, never
// through a shell, so that no path needs quoting.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "uavgeo/core/stop.hpp"

namespace uavgeo {

struct Plotter {
  std::filesystem::path python = "/usr/bin/python3";
  std::filesystem::path script;
  // A stop requested while the script runs (a signal that reached uavgeo
  // but not the script: `kill -INT` of uavgeo alone) is passed on to it as
  // that signal; the command then ends as interrupted (128 + the signal).
  StopToken stop;

  // The script's exit status, 128 + the signal that ended it; -1 when it
  // could not be started.
  int run(const std::vector<std::string>& arguments) const;
  // run(), then empty on success, else what went wrong, for the user; once
  // `stop` is requested, that the plotting was interrupted and how to go on
  // (`rerun`: "run the same command again").
  std::string draw(const std::vector<std::string>& arguments) const;
  // Overlaid MSE and CRLB curves of `campaign_files` into `output`.
  int draw_mse_overlay(const std::vector<std::string>& campaign_files, const std::string& output) const;
  // Trial `trial`'s UAV paths of `campaign_files`, over their emitters, d_min
  // circles and threats, into `output`. The files must hold that trial's
  // positions (path_overlay_refusal).
  int draw_path_overlay(const std::vector<std::string>& campaign_files, std::int64_t trial,
                        const std::string& output) const;
  // Trial `trial` of `campaign_file` alone (replay --plot): its UAV paths and
  // estimates over the scene, and its error against sqrt(trace CRLB) per
  // epoch, into `output`. As draw_path_overlay, the file must hold the trial's
  // positions.
  int draw_trial(const std::string& campaign_file, std::int64_t trial, const std::string& output) const;
};

// Why `formats` cannot be drawn (none, or one other than png and pdf); empty when they can.
std::string unsupported_figure_format(const std::vector<std::string>& formats);
// "png,pdf": the items joined by commas, as the script takes lists.
std::string comma_joined(const std::vector<std::string>& items);

}  // namespace uavgeo
