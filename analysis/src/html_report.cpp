#include "uavgeo/analysis/html_report.hpp"

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <sstream>
#include <system_error>

#include "html_report_parts.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

namespace fs = std::filesystem;

namespace report_page {
namespace {

// A folder of the process's own for the figures, removed with everything in it.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "uavgeo-report-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot create a folder for the figures in " + fs::temp_directory_path().string());
    path_ = pattern;
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Draws with `plotter` into `folder`, or throws naming what was drawn.
void draw(const Plotter& plotter, const std::vector<std::string>& arguments, const std::string& what) {
  if (std::string failure = plotter.draw(arguments); !failure.empty())
    throw std::runtime_error("drawing " + what + ": " + failure);
}

std::string campaign_lead(const CampaignFile& file) {
  const CampaignHeader& h = file.header();
  std::string kinds;
  for (const SensorKind kind : h.slots) kinds += (kinds.empty() ? "" : ", ") + std::string(to_string(kind));
  return trials_text(file) + " trials, seed " + std::to_string(h.seed) + ", store " + std::string(to_string(h.store)) +
         "; " + std::to_string(h.num_uavs) + " UAVs measuring " + kinds + "; " + std::to_string(h.num_epochs()) +
         " waypoints in " + std::to_string(h.emitters.size()) + " phases.";
}

constexpr const char* kIntervalNote =
    "± is a standard error, [a, b] a 95 % interval (mean ± 1.96 SE; waypoints: bootstrap percentiles).";

HtmlReport campaign_page(const fs::path& path, const Plotter& plotter) {
  const CampaignFile file = open_campaign(path);
  const std::vector<PhaseConfidence> confidence = phase_confidence(file);
  const std::string label = path.filename().string();
  const TidyTable table = tidy_table_of(
      [&](std::ostream& out) {
        write_csv_header(out, {"campaign"});
        write_confidence_csv({label}, confidence, out);
      },
      label);
  std::ostringstream text;
  print_campaign_report(file, confidence, text);

  Page page;
  const std::string title = "Campaign “" + file.header().mission_name + "”";
  page.heading(1, title);
  page.paragraph(path.string() + ": " + campaign_lead(file), "lead");
  page.heading(2, "Final statistics per phase");
  page.paragraph(kIntervalNote, "note");
  metric_table(
      page, table, [](const TidyRow&) { return true; }, [](const TidyRow& row) { return "phase " + row.phase; });

  page.heading(2, "Figures");
  if (!file.statistics()) {
    page.paragraph(
        "No figures: the campaign is unfinished (or a shard), and the figures draw the per-epoch "
        "statistics of a finished one (/summary).",
        "note");
  } else {
    const ScratchFolder scratch;
    const Plotter panels{.python = plotter.python, .script = plotter.script.parent_path() / "report_figures.py",
                        .stop = plotter.stop};
    draw(panels, {"--campaign", path.string(), "--title", file.header().mission_name, "--out", scratch.path().string()},
         "the figures of " + path.string());
    page.figure(scratch.path() / "campaign_mse.png",
                "MSE (band: ± 2 SE) and mean trace CRLB per waypoint; below, the mean NEES and its 95 % band");
    if (fs::exists(scratch.path() / "campaign.png"))
      page.figure(scratch.path() / "campaign.png", "UAV paths of the first trial (others faint), emitters and threats");
  }
  page.heading(2, "uavgeo summary");
  page.preformatted(text.str());
  page.heading(2, "Config");
  config_blocks(page, {&file}, "The resolved config stored in");
  page.heading(2, "Provenance");
  provenance_table(page, {&file});
  return {page.document(title), {path}};
}

HtmlReport comparison_page(const std::vector<fs::path>& paths, const Plotter& plotter) {
  std::vector<CampaignFile> files;
  std::vector<CampaignComparison> campaigns;
  bool paths_drawable = true;
  for (const fs::path& path : paths) {
    files.push_back(open_campaign(path));
    paths_drawable = paths_drawable && path_overlay_refusal(files.back(), 0).empty();
    try {
      campaigns.push_back(compare_campaign(files.back()));
    } catch (const std::exception& e) {
      throw ReportInputError(e.what());
    }
  }
  const TidyTable table =
      tidy_table_of([&](std::ostream& out) { write_comparison_csv(campaigns, out); }, "the comparison");
  std::ostringstream text;
  print_comparison(campaigns, text);
  std::vector<const CampaignFile*> file_list;
  for (const CampaignFile& file : files) file_list.push_back(&file);

  Page page;
  const std::string title = "Comparison of " + std::to_string(paths.size()) + " campaigns";
  page.heading(1, title);
  std::vector<std::vector<Cell>> rows;
  const std::vector<std::string> labels = campaign_labels(campaigns);
  for (std::size_t i = 0; i < campaigns.size(); ++i) {
    const CampaignComparison& c = campaigns[i];
    rows.push_back({text_cell(labels[i]), text_cell(c.path), text_cell(c.sensors),
                    number_cell(std::to_string(c.uavs)), number_cell(std::to_string(c.trials_completed)),
                    number_cell(std::to_string(c.header.seed)), text_cell(std::string(to_string(c.header.store)))});
  }
  page.table({"campaign", "file", "sensors", "UAVs", "trials", "seed", "store"}, rows);
  page.heading(2, "Final statistics per phase, side by side");
  page.paragraph(std::string(kIntervalNote) +
                     " Each phase ranks the campaigns by final squared error and compares every pair: paired on "
                     "their shared trials where they share a seed, unpaired (Welch) otherwise, with Holm's "
                     "adjustment over the pairs.",
                 "note");
  const RowIndex index = index_of(table);
  for (const std::string& phase : phases_of(table)) {
    page.heading(3, "Phase " + phase);
    metric_table(
        page, table, [&](const TidyRow& row) { return row.phase == phase && row.key.back().empty(); },
        [](const TidyRow& row) { return row.key.front(); });
    pairs_table(page, table, index, phase, "campaign");
  }

  page.heading(2, "Figures");
  {
    const ScratchFolder scratch;
    std::vector<std::string> names;
    for (const fs::path& path : paths) names.push_back(path.string());
    const auto unfinished =
        std::find_if(files.begin(), files.end(), [](const CampaignFile& file) { return !file.statistics(); });
    if (unfinished != files.end()) {
      page.paragraph("No figures: " + unfinished->path().string() +
                         " is unfinished (or a shard), and the figures draw the per-epoch statistics of finished "
                         "campaigns (/summary).",
                     "note");
    } else {
      const fs::path mse = scratch.path() / "mse.png";
      std::vector<std::string> arguments{"--dpi", "140", "--overlay", mse.string(), "--files"};
      arguments.insert(arguments.end(), names.begin(), names.end());
      draw(plotter, arguments, "the MSE overlay");
      page.figure(mse, "MSE (solid) and mean trace CRLB (dashed) per waypoint of every campaign");
      if (paths_drawable) {
        const fs::path overlay = scratch.path() / "paths.png";
        arguments = {"--dpi", "140", "--paths", overlay.string(), "--trial", "0", "--files"};
        arguments.insert(arguments.end(), names.begin(), names.end());
        draw(plotter, arguments, "the path overlay");
        page.figure(overlay, "Trial 0's UAV paths of every campaign, over the emitters and threats");
      } else {
        page.paragraph("No path figure: a file keeps no UAV positions of trial 0 (run with --store full).", "note");
      }
    }
  }
  page.heading(2, "uavgeo compare");
  page.preformatted(text.str());
  page.heading(2, "Configs");
  config_blocks(page, file_list, "The resolved config stored in");
  page.heading(2, "Provenance");
  provenance_table(page, file_list);
  return {page.document(title), paths};
}

}  // namespace
}  // namespace report_page

HtmlReport make_html_report(const std::vector<fs::path>& paths, const Plotter& plotter) {
  if (paths.empty()) throw ReportInputError("nothing to report: give a campaign file, several, or a study folder");
  const bool any_study = std::any_of(paths.begin(), paths.end(), report_page::is_study_folder);
  if (any_study && paths.size() > 1)
    throw ReportInputError("a study folder is reported alone: give it without other paths");
  if (any_study) return report_page::study_page(paths.front());
  if (paths.size() == 1) return report_page::campaign_page(paths.front(), plotter);
  return report_page::comparison_page(paths, plotter);
}

}  // namespace uavgeo
