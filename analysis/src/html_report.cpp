#include "uavgeo/analysis/html_report.hpp"

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>

#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/study.hpp"
#include "uavgeo/config/study.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

namespace fs = std::filesystem;

std::string html_escaped(std::string_view text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      case '\'': escaped += "&#39;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

std::string base64_encoded(std::string_view bytes) {
  using namespace boost::archive::iterators;
  using Encoder = base64_from_binary<transform_width<std::string_view::const_iterator, 6, 8>>;
  // The iterators read the last group's missing bits as zeros; the padding
  // that says how many there were is the caller's.
  std::string encoded(Encoder(bytes.begin()), Encoder(bytes.end()));
  encoded.append((3 - bytes.size() % 3) % 3, '=');
  return encoded;
}

namespace {

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportInputError("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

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

// --- tidy rows -------------------------------------------------------------

// RFC 4180 records, as write_csv_row writes them (every text field quoted).
std::vector<std::vector<std::string>> csv_records(std::string_view text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
    } else if (c == '\n') {
      record.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(record));
      record.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (!field.empty() || !record.empty()) {
    record.push_back(std::move(field));
    records.push_back(std::move(record));
  }
  return records;
}

// One row of the tidy tables of campaign_report.hpp: KEY...,phase,metric,
// value,standard_error,ci95_low,ci95_high.
struct TidyRow {
  std::vector<std::string> key;
  std::string phase;
  std::string metric;
  std::string value, standard_error, low, high;  // as written: full precision, empty where none
};

struct TidyTable {
  std::vector<std::string> key_columns;
  std::vector<TidyRow> rows;
};

constexpr std::size_t kTidyNumberColumns = 6;  // phase, metric, value, standard_error, ci95_low, ci95_high

// `source` names the table in the message when it is not one.
TidyTable tidy_table(std::string_view csv, const std::string& source) {
  std::vector<std::vector<std::string>> records = csv_records(csv);
  if (records.empty() || records.front().size() < kTidyNumberColumns ||
      records.front()[records.front().size() - kTidyNumberColumns] != "phase") {
    throw ReportInputError(source +
                           ": not a uavgeo table (expected the columns ...,phase,metric,value,"
                           "standard_error,ci95_low,ci95_high)");
  }
  TidyTable table;
  const std::size_t keys = records.front().size() - kTidyNumberColumns;
  table.key_columns.assign(records.front().begin(), records.front().begin() + static_cast<std::ptrdiff_t>(keys));
  for (std::size_t r = 1; r < records.size(); ++r) {
    std::vector<std::string>& fields = records[r];
    if (fields.size() != keys + kTidyNumberColumns) {
      throw ReportInputError(source + ":" + std::to_string(r + 1) + ": " + std::to_string(fields.size()) +
                             " fields, the header has " + std::to_string(keys + kTidyNumberColumns));
    }
    TidyRow row;
    row.key.assign(fields.begin(), fields.begin() + static_cast<std::ptrdiff_t>(keys));
    row.phase = fields[keys];
    row.metric = fields[keys + 1];
    row.value = fields[keys + 2];
    row.standard_error = fields[keys + 3];
    row.low = fields[keys + 4];
    row.high = fields[keys + 5];
    table.rows.push_back(std::move(row));
  }
  return table;
}

TidyTable tidy_table_of(const std::function<void(std::ostream&)>& write, const std::string& source) {
  std::ostringstream csv;
  write(csv);
  return tidy_table(csv.str(), source);
}

std::optional<double> number(const std::string& field) {
  if (field.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size()) return std::nullopt;
  return value;
}

// Three significant digits, as the text reports; whole numbers (counts,
// waypoints) as they are.
std::string number_text(const std::string& field, const char* missing) {
  const std::optional<double> value = number(field);
  if (!value) return field.empty() ? missing : field;
  char text[32];
  if (std::isfinite(*value) && *value == std::round(*value) && std::abs(*value) < 1e9)
    std::snprintf(text, sizeof text, "%.0f", *value);
  else
    std::snprintf(text, sizeof text, "%.3g", *value);
  return text;
}

struct Cell {
  std::string text;
  bool numeric = false;  // right-aligned, in digits of one width
};

Cell text_cell(std::string text) { return {std::move(text), false}; }
Cell number_cell(std::string text) { return {std::move(text), true}; }

constexpr std::size_t kEstimateCells = 3;

// An estimate as kEstimateCells cells, value, "± SE" and "[low, high]", so
// that each lines up in its column; an interval's missing bound of a
// waypoint is one never reached. Empty cells for no row; `standard_error`
// false leaves the SE out (the interval says as much where space is short).
void add_estimate_cells(std::vector<Cell>& cells, const TidyRow* row, bool standard_error = true) {
  if (row == nullptr) {
    cells.insert(cells.end(), kEstimateCells, number_cell(""));
    return;
  }
  const char* missing = row->metric.starts_with("waypoints_") ? "never" : "n/a";
  cells.push_back(number_cell(number_text(row->value, missing)));
  cells.push_back(number_cell(
      row->standard_error.empty() || !standard_error ? "" : "± " + number_text(row->standard_error, "n/a")));
  std::string interval;
  if (!row->low.empty() || !row->high.empty()) {
    interval = "[";
    interval += number_text(row->low, missing);
    interval += ", ";
    interval += number_text(row->high, missing);
    interval += "]";
  }
  cells.push_back(number_cell(interval));
}

// What a metric of the tidy tables is, for a reader of the page; a metric
// of none of these shows its CSV name.
const std::map<std::string, std::string, std::less<>>& metric_titles() {
  static const std::map<std::string, std::string, std::less<>> titles{
      {"rank_final_sq_error_m2", "rank by final squared error"},
      {"best_group_final_sq_error_m2", "in the best group (1: not significantly different from the best)"},
      {"final_mse_m2", "final MSE (m²)"},
      {"final_rmse_m", "final RMSE (m)"},
      {"final_crlb_trace_m2", "mean trace CRLB (m²)"},
      {"efficiency", "efficiency, CRLB / MSE"},
      {"final_nees", "NEES, own covariance"},
      {"final_nees_crlb", "NEES, CRLB"},
      {"final_nees_band", "NEES 95 % band, own covariance"},
      {"final_nees_crlb_band", "NEES 95 % band, CRLB"},
      {"waypoints_to_rmse_1km", "waypoints to RMSE < 1 km"},
      {"waypoints_to_rmse_100m", "waypoints to RMSE < 100 m"},
      {"paired_diff_final_sq_error_m2", "paired difference of the final squared error (m²)"},
      {"paired_p_value", "p-value"},
      {"paired_p_holm", "Holm-adjusted p-value"},
      {"welch_diff_final_sq_error_m2", "unpaired (Welch) difference of the final squared error (m²)"},
      {"welch_p_value", "Welch p-value"},
      {"welch_p_holm", "Holm-adjusted Welch p-value"},
      {"welch_df", "Welch degrees of freedom"},
      {"paired_trials", "paired trials"},
      {"unpaired_trials_for_same_width", "unpaired trials for the same width"},
  };
  return titles;
}

std::string metric_title(const std::string& metric) {
  const auto found = metric_titles().find(metric);
  return found == metric_titles().end() ? metric : found->second;
}

// The answer's columns: a point's accuracy, consistency and speed.
// A table past this many rows is a file to open, not a page to read.
constexpr std::size_t kMaxRowsShown = 5000;

// The rank and group of the final squared error (ranking.hpp) come first: the answer is ordered by them.
const std::vector<std::string> kHeadlineMetrics{"rank_final_sq_error_m2", "best_group_final_sq_error_m2",
                                                "final_rmse_m",           "final_mse_m2",
                                                "final_crlb_trace_m2",    "efficiency",
                                                "final_nees",             "waypoints_to_rmse_100m"};

// Distinct values in first-seen order; a study's table has a row per
// point × phase × metric, so membership is a set's, not a scan's.
template <typename T>
class FirstSeen {
 public:
  void add(const T& value) {
    if (seen_.insert(value).second) values_.push_back(value);
  }
  const std::vector<T>& values() const { return values_; }

 private:
  std::set<T> seen_;
  std::vector<T> values_;
};

std::vector<std::string> phases_of(const TidyTable& table) {
  FirstSeen<std::string> phases;
  for (const TidyRow& row : table.rows) phases.add(row.phase);
  return phases.values();
}

// The rows of a table by phase, first key, last key and metric: a point's
// row (last key `versus` empty) or a pair's, or a campaign's (one key).
using RowIndex = std::map<std::array<std::string, 4>, const TidyRow*>;

RowIndex index_of(const TidyTable& table) {
  RowIndex index;
  for (const TidyRow& row : table.rows)
    index.emplace(std::array{row.phase, row.key.front(), row.key.back(), row.metric}, &row);
  return index;
}

const TidyRow* find_row(const RowIndex& index, const std::string& phase, const std::string& first,
                        const std::string& last, const std::string& metric) {
  const auto found = index.find({phase, first, last, metric});
  return found == index.end() ? nullptr : found->second;
}

// --- the page --------------------------------------------------------------

class Page {
 public:
  void heading(int level, std::string_view text) {
    const std::string tag = "h" + std::to_string(level);
    html_ += "<" + tag + ">" + html_escaped(text) + "</" + tag + ">\n";
  }
  void paragraph(std::string_view text, std::string_view css_class = "") {
    html_ += css_class.empty() ? "<p>" : "<p class=\"" + std::string(css_class) + "\">";
    html_ += html_escaped(text) + "</p>\n";
  }
  void table(const std::vector<std::string>& headers, const std::vector<std::vector<Cell>>& rows) {
    html_ += "<table>\n<thead><tr>";
    for (const std::string& header : headers) html_ += "<th>" + html_escaped(header) + "</th>";
    html_ += "</tr></thead>\n";
    body(rows);
  }
  void body(const std::vector<std::vector<Cell>>& rows) {
    html_ += "<tbody>\n";
    for (const std::vector<Cell>& row : rows) {
      html_ += "<tr>";
      for (const Cell& cell : row)
        html_ += (cell.numeric ? "<td class=\"n\">" : "<td>") + html_escaped(cell.text) + "</td>";
      html_ += "</tr>\n";
    }
    html_ += "</tbody>\n</table>\n";
  }
  // `leading` columns, then per group an estimate's value, SE and interval
  // (add_estimate_cells) under the group's title; a group's SE or interval
  // column that no row fills (a p-value, a count) is left out.
  void estimate_table(const std::vector<std::string>& leading, const std::vector<std::string>& groups,
                      std::vector<std::vector<Cell>> rows) {
    static constexpr std::array<const char*, kEstimateCells> kParts{"value", "± SE", "95 % interval"};
    std::vector<bool> kept(leading.size() + groups.size() * kEstimateCells, true);
    for (std::size_t column = leading.size(); column < kept.size(); ++column) {
      const bool value_column = (column - leading.size()) % kEstimateCells == 0;
      kept[column] = value_column || std::any_of(rows.begin(), rows.end(), [&](const std::vector<Cell>& row) {
                       return !row.at(column).text.empty();
                     });
    }
    html_ += "<table>\n<thead><tr>";
    for (const std::string& header : leading) html_ += "<th rowspan=\"2\">" + html_escaped(header) + "</th>";
    std::string parts;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      std::size_t span = 0;
      for (std::size_t part = 0; part < kEstimateCells; ++part) {
        if (!kept[leading.size() + g * kEstimateCells + part]) continue;
        ++span;
        parts += std::string("<th>") + kParts[part] + "</th>";
      }
      html_ += "<th colspan=\"" + std::to_string(span) + "\">" + html_escaped(groups[g]) + "</th>";
    }
    html_ += "</tr>\n<tr>" + parts + "</tr></thead>\n";
    for (std::vector<Cell>& row : rows) {
      std::vector<Cell> shown;
      for (std::size_t column = 0; column < row.size(); ++column)
        if (kept.at(column)) shown.push_back(std::move(row[column]));
      row = std::move(shown);
    }
    body(rows);
  }
  void preformatted(std::string_view text) { html_ += "<pre>" + html_escaped(text) + "</pre>\n"; }
  // A collapsed block whose body the callback writes.
  void details(std::string_view summary, const std::function<void()>& body) {
    html_ += "<details><summary>" + html_escaped(summary) + "</summary>\n";
    body();
    html_ += "</details>\n";
  }
  void figure(const fs::path& png, std::string_view caption) {
    html_ += "<figure><img alt=\"" + html_escaped(caption) + "\" src=\"data:image/png;base64," +
             base64_encoded(file_bytes(png)) + "\"><figcaption>" + html_escaped(caption) + "</figcaption></figure>\n";
  }

  std::string document(std::string_view title) const {
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
           "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
           html_escaped(title) + "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n" + html_ +
           "</body>\n</html>\n";
  }

 private:
  static constexpr const char* kStyle =
      "body{font-family:system-ui,sans-serif;max-width:80rem;margin:1.5rem auto;padding:0 1rem;color:#1a1a1a;"
      "background:#fff;line-height:1.4}\n"
      "h1{font-size:1.6rem;border-bottom:2px solid #2a5d8f;padding-bottom:.3rem}\n"
      "h2{font-size:1.25rem;margin-top:2rem;color:#2a5d8f}\nh3{font-size:1.05rem}\n"
      "p.lead{font-size:1.05rem}\np.note{color:#555;font-size:.9rem}\n"
      "table{border-collapse:collapse;margin:.5rem 0 "
      "1rem;font-size:.9rem;display:block;max-width:100%;overflow-x:auto}\n"
      "th,td{border:1px solid #ccc;padding:.25rem .5rem;text-align:left;vertical-align:top}\n"
      "th{background:#eef3f8}\ntbody tr:nth-child(even){background:#fafafa}\n"
      "td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\n"
      "pre{background:#f6f6f6;border:1px solid #ddd;padding:.6rem;overflow-x:auto;font-size:.8rem}\n"
      "details{margin:.4rem 0}\nsummary{cursor:pointer;font-weight:600}\n"
      "figure{display:inline-block;margin:.5rem 1rem .5rem 0;vertical-align:top}\n"
      "img{max-width:100%;border:1px solid #ddd}\nfigcaption{font-size:.85rem;color:#555}\n";
  std::string html_;
};

// Rows metric × column of the tidy rows that `in_table` takes, `column`
// saying which column a row is in: summary's (a column per phase) and
// compare's (a table per phase, a column per campaign).
void metric_table(Page& page, const TidyTable& table, const std::function<bool(const TidyRow&)>& in_table,
                  const std::function<std::string(const TidyRow&)>& column) {
  FirstSeen<std::string> metrics;
  FirstSeen<std::string> columns;
  std::map<std::pair<std::string, std::string>, const TidyRow*> cell_rows;  // (metric, column)
  for (const TidyRow& row : table.rows) {
    if (!in_table(row)) continue;
    metrics.add(row.metric);
    columns.add(column(row));
    cell_rows.emplace(std::pair{row.metric, column(row)}, &row);
  }
  std::vector<std::vector<Cell>> rows;
  for (const std::string& metric : metrics.values()) {
    std::vector<Cell> cells{text_cell(metric_title(metric))};
    for (const std::string& name : columns.values()) {
      const auto found = cell_rows.find({metric, name});
      add_estimate_cells(cells, found == cell_rows.end() ? nullptr : found->second);
    }
    rows.push_back(std::move(cells));
  }
  page.estimate_table({"metric"}, columns.values(), rows);
}

std::string trials_text(const CampaignFile& file) {
  const std::vector<std::uint8_t> completed = file.completed();
  return std::to_string(std::count(completed.begin(), completed.end(), std::uint8_t{1})) + " of " +
         std::to_string(file.header().trials);
}

// Where each file comes from (SPEC §17's root attributes): one row a file.
void provenance_table(Page& page, const std::vector<const CampaignFile*>& files) {
  std::vector<std::vector<Cell>> rows;
  for (const CampaignFile* file : files) {
    const CampaignHeader& h = file->header();
    rows.push_back({text_cell(file->path().string()), text_cell(h.mission_name), number_cell(trials_text(*file)),
                    number_cell(std::to_string(h.seed)), text_cell(std::string(to_string(h.store))),
                    text_cell(h.shard ? h.shard->text() : ""), text_cell(h.version), text_cell(h.git_revision),
                    text_cell(h.created), text_cell(h.command_line.empty() ? "(not recorded)" : h.command_line),
                    text_cell(h.overrides)});
  }
  page.table({"file", "mission", "trials completed", "seed", "store", "shard", "uavgeo", "git revision", "created",
              "command line", "--set overrides"},
             rows);
}

void config_blocks(Page& page, const std::vector<const CampaignFile*>& files, const std::string& what) {
  for (const CampaignFile* file : files) {
    page.details(what + " " + file->path().filename().string(), [&] { page.preformatted(file->header().config_yaml); });
  }
}

// Draws with `plotter` into `folder`, or throws naming what was drawn.
void draw(const Plotter& plotter, const std::vector<std::string>& arguments, const std::string& what) {
  if (std::string failure = plotter.draw(arguments); !failure.empty())
    throw std::runtime_error("drawing " + what + ": " + failure);
}

CampaignFile open_campaign(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ReportInputError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) {
    throw ReportInputError(path.string() +
                           ": a folder that is no study's (no study.csv; uavgeo study --out DIR writes one)");
  }
  try {
    return CampaignFile::open(path, false);
  } catch (const std::exception& e) {
    throw ReportInputError(e.what());
  }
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

// Every row of `phase` that compares two points or campaigns (those with a
// `versus`: paired or Welch differences, p-values and Holm's), one row a
// pair and a metric a column; nothing where there is no pair.
void pairs_table(Page& page, const TidyTable& table, const RowIndex& index, const std::string& phase,
                 const std::string& of_what) {
  FirstSeen<std::pair<std::string, std::string>> pairs;
  FirstSeen<std::string> pair_metrics;
  for (const TidyRow& row : table.rows) {
    if (row.phase != phase || row.key.back().empty()) continue;
    pairs.add({row.key.front(), row.key.back()});
    pair_metrics.add(row.metric);
  }
  if (pairs.values().empty()) return;
  std::vector<std::vector<Cell>> pair_rows;
  for (const auto& [of, versus] : pairs.values()) {
    std::vector<Cell> cells{text_cell(of), text_cell(versus)};
    for (const std::string& metric : pair_metrics.values())
      add_estimate_cells(cells, find_row(index, phase, of, versus, metric));
    pair_rows.push_back(std::move(cells));
  }
  std::vector<std::string> titles_of_pairs;
  for (const std::string& metric : pair_metrics.values()) titles_of_pairs.push_back(metric_title(metric));
  page.paragraph("Differences of every pair, " + of_what + " − versus:", "note");
  page.estimate_table({of_what, "versus"}, titles_of_pairs, pair_rows);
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

// --- a study ---------------------------------------------------------------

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

bool is_study_folder(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(path / "study.csv", ec);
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

}  // namespace

HtmlReport make_html_report(const std::vector<fs::path>& paths, const Plotter& plotter) {
  if (paths.empty()) throw ReportInputError("nothing to report: give a campaign file, several, or a study folder");
  const bool any_study = std::any_of(paths.begin(), paths.end(), is_study_folder);
  if (any_study && paths.size() > 1)
    throw ReportInputError("a study folder is reported alone: give it without other paths");
  if (any_study) return study_page(paths.front());
  if (paths.size() == 1) return campaign_page(paths.front(), plotter);
  return comparison_page(paths, plotter);
}

}  // namespace uavgeo
