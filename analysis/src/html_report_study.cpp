#include "html_report_parts.hpp"

#include <algorithm>
#include <cmath>

#include "uavgeo/analysis/study.hpp"
#include "uavgeo/config/study.hpp"
#include "uavgeo/montecarlo/campaign.hpp"

namespace uavgeo::report_page {

namespace fs = std::filesystem;

namespace {

// A table past this many rows is a file to open, not a page to read.
constexpr std::size_t kMaxRowsShown = 5000;

// The answer's columns: a point's accuracy, consistency and speed.
// The rank and group of the final squared error (ranking.hpp) come first: the answer is ordered by them.
const std::vector<std::string> kHeadlineMetrics{"rank_final_sq_error_m2", "best_group_final_sq_error_m2",
                                                "final_rmse_m",           "final_mse_m2",
                                                "final_crlb_trace_m2",    "efficiency",
                                                "final_nees",             "waypoints_to_rmse_100m"};

// The words of a command line as shell_quoted (app/commands.hpp) writes it:
// plain words and single-quoted ones, ' written as '\''.
std::vector<std::string> shell_words(std::string_view line) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\'') {
      const std::size_t end = line.find('\'', i + 1);
      word += line.substr(i + 1, end == std::string_view::npos ? std::string_view::npos : end - i - 1);
      i = end == std::string_view::npos ? line.size() : end;
      in_word = true;
    } else if (c == '\\' && i + 1 < line.size()) {
      word += line[++i];
      in_word = true;
    } else if (c == ' ') {
      if (in_word) words.push_back(std::move(word));
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(std::move(word));
  return words;
}

// The study file that `uavgeo study FILE …` names in a point's command_line,
// when it is still where the study ran from (the path is the command's,
// relative to where it ran) and still the study of `folder`'s points.
std::optional<Study> study_of(const CampaignFile& point, const fs::path& folder,
                              const std::vector<fs::path>& point_files) {
  const std::vector<std::string> words = shell_words(point.header().command_line);
  if (words.size() < 3 || words[1] != "study") return std::nullopt;
  StudyLoadResult loaded = load_study(words[2], kMaxTrials);
  if (!loaded.study || loaded.study->points.size() != point_files.size()) return std::nullopt;
  for (const StudyPoint& study_point : loaded.study->points) {
    if (std::find(point_files.begin(), point_files.end(), point_path(folder, study_point)) == point_files.end())
      return std::nullopt;
  }
  return std::move(loaded.study);
}

std::vector<fs::path> files_in(const fs::path& folder, std::string_view extension) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file() && it->path().extension() == extension) files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_study_file(const fs::path& path, const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ReportInputError(folder.string() + ": not a finished study (no " + path.filename().string() + ")");
  return file_bytes(path);
}

}  // namespace

bool is_study_folder(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(path / "study.csv", ec);
}

HtmlReport study_page(const fs::path& folder) {
  HtmlReport report;
  const fs::path csv_path = folder / "study.csv";
  const fs::path text_path = folder / "report.txt";
  const TidyTable table = tidy_table(read_study_file(csv_path, folder), csv_path.string());
  const std::string report_text = read_study_file(text_path, folder);
  if (table.key_columns.size() < 2 || table.key_columns.front() != "point" || table.key_columns.back() != "versus")
    throw ReportInputError(csv_path.string() + ": not a study table (its key columns are point, the factors, versus)");
  std::vector<fs::path> point_paths = files_in(folder / "points", ".h5");
  if (point_paths.empty()) throw ReportInputError(folder.string() + ": not a study folder (no points/*.h5)");
  std::vector<CampaignFile> points;
  for (const fs::path& path : point_paths) points.push_back(open_campaign(path));
  const std::vector<fs::path> plots = files_in(folder / "plots", ".png");
  report.inputs = {csv_path, text_path};
  report.inputs.insert(report.inputs.end(), point_paths.begin(), point_paths.end());
  report.inputs.insert(report.inputs.end(), plots.begin(), plots.end());

  const std::optional<Study> study = study_of(points.front(), folder, point_paths);
  if (study) {
    report.inputs.push_back(study->file);
    report.inputs.push_back(study->base);
  }
  const std::string name = study ? study->name : fs::absolute(folder).lexically_normal().filename().string();
  const std::vector<std::string> factors(table.key_columns.begin() + 1, table.key_columns.end() - 1);
  const auto is_point_row = [](const TidyRow& row) { return row.key.back().empty(); };
  const RowIndex index = index_of(table);

  Page page;
  const std::string title = "Study “" + name + "”";
  page.heading(1, title);
  // The points differ in what the factors set (sensors, say): only what
  // they share is said of them all.
  const CampaignHeader& first_point = points.front().header();
  page.paragraph(folder.string() + ": " + std::to_string(points.size()) + " points of " +
                     std::to_string(first_point.trials) + " trials, seed " + std::to_string(first_point.seed) +
                     ", store " + std::string(to_string(first_point.store)) + "; " +
                     std::to_string(first_point.emitters.size()) + " phases.",
                 "lead");

  page.heading(2, "The question");
  std::vector<std::vector<Cell>> factor_rows;
  for (std::size_t f = 0; f < factors.size(); ++f) {
    FirstSeen<std::string> levels;
    for (const TidyRow& row : table.rows)
      if (is_point_row(row)) levels.add(row.key[f + 1]);
    std::string joined;
    for (const std::string& level : levels.values()) joined += (joined.empty() ? "" : ", ") + level;
    const std::string key = study && f < study->factors.size() ? study->factors[f].key : "";
    factor_rows.push_back({text_cell(factors[f]), text_cell(key.empty() ? "variants" : key), text_cell(joined)});
  }
  page.paragraph(
      "Which point of the grid of these factors localizes best, and how sure is that? Every point runs "
      "the same trials (one seed), so points pair trial by trial.");
  page.table({"factor", "key", "levels"}, factor_rows);

  page.heading(2, "The answer");
  page.paragraph(
      "Each phase's points ranked by final squared error, best first; the best group holds the best point and "
      "those not significantly different from it after Holm's adjustment over every pair (SPEC §23). 95 % "
      "intervals are mean ± 1.96 SE (waypoints: bootstrap percentiles); the standard errors are in study.csv's "
      "rows below.",
      "note");
  for (const std::string& phase : phases_of(table)) {
    page.heading(3, "Phase " + phase);
    FirstSeen<std::string> points_seen;
    FirstSeen<std::string> metrics_seen;
    for (const TidyRow& row : table.rows) {
      if (row.phase != phase || !is_point_row(row)) continue;
      points_seen.add(row.key.front());
      if (std::find(kHeadlineMetrics.begin(), kHeadlineMetrics.end(), row.metric) != kHeadlineMetrics.end())
        metrics_seen.add(row.metric);
    }
    std::vector<std::string> names = points_seen.values();
    std::vector<std::string> metrics = metrics_seen.values();
    std::sort(metrics.begin(), metrics.end(), [](const std::string& a, const std::string& b) {
      return std::find(kHeadlineMetrics.begin(), kHeadlineMetrics.end(), a) <
             std::find(kHeadlineMetrics.begin(), kHeadlineMetrics.end(), b);
    });
    const auto row_of = [&](const std::string& point, const std::string& metric) {
      return find_row(index, phase, point, "", metric);
    };
    const auto rank = [&](const std::string& point) {
      const TidyRow* row = row_of(point, "rank_final_sq_error_m2");
      return row ? number(row->value).value_or(HUGE_VAL) : HUGE_VAL;
    };
    std::stable_sort(names.begin(), names.end(),
                     [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
    std::vector<std::vector<Cell>> rows;
    for (const std::string& point : names) {
      std::vector<Cell> cells;
      const TidyRow* any = row_of(point, metrics.empty() ? "" : metrics.front());
      for (std::size_t f = 0; f < factors.size(); ++f) cells.push_back(text_cell(any ? any->key[f + 1] : ""));
      for (const std::string& metric : metrics) add_estimate_cells(cells, row_of(point, metric), false);
      rows.push_back(std::move(cells));
    }
    std::vector<std::string> titles;
    for (const std::string& metric : metrics) titles.push_back(metric_title(metric));
    page.estimate_table(factors, titles, rows);

    pairs_table(page, table, index, phase, "point");
  }
  page.heading(3, "The study's report (report.txt)");
  page.preformatted(report_text);
  if (table.rows.size() > kMaxRowsShown) {
    page.paragraph("study.csv has " + std::to_string(table.rows.size()) + " rows, too many to show here.", "note");
  } else {
    page.details("Every row of study.csv", [&] {
      for (const std::string& phase : phases_of(table)) {
        std::vector<std::vector<Cell>> rows;
        for (const TidyRow& row : table.rows) {
          if (row.phase != phase) continue;
          std::vector<Cell> cells;
          for (const std::string& key : row.key) cells.push_back(text_cell(key));
          cells.push_back(text_cell(row.metric));
          for (const std::string* field : {&row.value, &row.standard_error, &row.low, &row.high})
            cells.push_back(number_cell(number_text(*field, "")));
          rows.push_back(std::move(cells));
        }
        std::vector<std::string> headers = table.key_columns;
        headers.insert(headers.end(), {"metric", "value", "standard error", "95 % low", "95 % high"});
        page.heading(3, "Phase " + phase);
        page.table(headers, rows);
      }
    });
  }

  page.heading(2, "Figures");
  if (plots.empty()) page.paragraph("No PNG figure in " + (folder / "plots").string() + ".", "note");
  for (const fs::path& plot : plots) page.figure(plot, plot.filename().string());

  page.heading(2, "Configs");
  if (study) {
    page.details("The study file " + study->file.string(), [&] { page.preformatted(file_bytes(study->file)); });
    page.details("The base config " + study->base.string(), [&] { page.preformatted(file_bytes(study->base)); });
  } else {
    page.paragraph(
        "The study file that the points' command line names is not where it was; each point's resolved "
        "config follows.",
        "note");
  }
  std::vector<const CampaignFile*> file_list;
  for (const CampaignFile& file : points) file_list.push_back(&file);
  config_blocks(page, file_list, "The resolved config of point");
  page.heading(2, "Provenance");
  provenance_table(page, file_list);
  report.html = page.document(title);
  return report;
}

}  // namespace uavgeo::report_page
