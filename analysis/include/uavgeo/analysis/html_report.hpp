// `uavgeo report PATH… --out report.html` (SPEC §23): one self-contained
// HTML page of a campaign, a comparison or a study, to read in a browser or
// send on. Self-contained means it loads nothing: the figures are embedded
// as data:image/png URIs, the style sheet is inline, and there is no script.
//
// The page shows what the library reports, not a second computation: the
// tables are the tidy rows of `summary --csv`, `compare --csv` and a study's
// study.csv, pivoted, and the text reports are printed verbatim, so a metric
// or a row added to those shows up on the page without a change here.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/analysis/plotter.hpp"

namespace uavgeo {

// Input that cannot be reported (no such file, not a campaign file, not a
// study folder, a study folder among other paths); the message names the path.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HtmlReport {
  std::string html;
  // Every file the page was made from, so that the caller can refuse an
  // output that would replace one of them.
  std::vector<std::filesystem::path> inputs;
};

// The page of `paths`:
// - one campaign file: what `summary` reports, as a table of metric × phase,
//   its text, and the MSE/CRLB/NEES figure (and the trajectories where the
//   file keeps them);
// - several campaign files: what `compare` reports, as a table of metric ×
//   campaign per phase, its text, the overlaid MSE figure and, where every
//   file keeps trial 0's positions, the paths figure;
// - one study folder (what `uavgeo study … --out DIR` wrote: study.csv,
//   report.txt, points/, plots/): the question (the factors and their
//   levels), the answer (the points by final MSE with intervals, the paired
//   differences, report.txt), the figures of plots/, the configs and the
//   provenance of every point's file.
// `plotter` is plot_figures.py; its figures are drawn into a temporary
// folder that is removed afterwards. Throws ReportInputError for input that
// cannot be reported, std::runtime_error when a figure cannot be drawn.
HtmlReport make_html_report(const std::vector<std::filesystem::path>& paths, const Plotter& plotter);

// `text` safe as HTML text and as an attribute value: & < > " ' escaped.
std::string html_escaped(std::string_view text);

// RFC 4648 base64, with padding.
std::string base64_encoded(std::string_view bytes);

}  // namespace uavgeo
