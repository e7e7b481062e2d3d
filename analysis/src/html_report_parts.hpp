// What the three pages of `uavgeo report` (html_report.hpp) share, one file
// a job: the tidy tables they show, read back from the CSV the library
// writes (html_report_tables.cpp); the page that writes HTML and the blocks
// every page ends with (html_report_page.cpp); the campaign and comparison
// pages (html_report.cpp) and the study page (html_report_study.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/analysis/html_report.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo::report_page {

// --- tidy rows -------------------------------------------------------------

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

// `source` names the table in the message when it is not one.
TidyTable tidy_table(std::string_view csv, const std::string& source);
TidyTable tidy_table_of(const std::function<void(std::ostream&)>& write, const std::string& source);

std::optional<double> number(const std::string& field);

// Three significant digits, as the text reports; whole numbers (counts,
// waypoints) as they are.
std::string number_text(const std::string& field, const char* missing);

struct Cell {
  std::string text;
  bool numeric = false;  // right-aligned, in digits of one width
};

inline Cell text_cell(std::string text) { return {std::move(text), false}; }
inline Cell number_cell(std::string text) { return {std::move(text), true}; }

inline constexpr std::size_t kEstimateCells = 3;

// An estimate as kEstimateCells cells, value, "± SE" and "[low, high]", so
// that each lines up in its column; an interval's missing bound of a
// waypoint is one never reached. Empty cells for no row; `standard_error`
// false leaves the SE out (the interval says as much where space is short).
void add_estimate_cells(std::vector<Cell>& cells, const TidyRow* row, bool standard_error = true);

// What a metric of the tidy tables is, for a reader of the page; a metric
// of none of these shows its CSV name.
std::string metric_title(const std::string& metric);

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

std::vector<std::string> phases_of(const TidyTable& table);

// The rows of a table by phase, first key, last key and metric: a point's
// row (last key `versus` empty) or a pair's, or a campaign's (one key).
using RowIndex = std::map<std::array<std::string, 4>, const TidyRow*>;

RowIndex index_of(const TidyTable& table);

const TidyRow* find_row(const RowIndex& index, const std::string& phase, const std::string& first,
                        const std::string& last, const std::string& metric);

// --- the page --------------------------------------------------------------

std::string file_bytes(const std::filesystem::path& path);

class Page {
 public:
  void heading(int level, std::string_view text);
  void paragraph(std::string_view text, std::string_view css_class = "");
  void table(const std::vector<std::string>& headers, const std::vector<std::vector<Cell>>& rows);
  void body(const std::vector<std::vector<Cell>>& rows);
  // `leading` columns, then per group an estimate's value, SE and interval
  // (add_estimate_cells) under the group's title; a group's SE or interval
  // column that no row fills (a p-value, a count) is left out.
  void estimate_table(const std::vector<std::string>& leading, const std::vector<std::string>& groups,
                      std::vector<std::vector<Cell>> rows);
  void preformatted(std::string_view text);
  // A collapsed block whose body the callback writes.
  void details(std::string_view summary, const std::function<void()>& body);
  void figure(const std::filesystem::path& png, std::string_view caption);

  std::string document(std::string_view title) const;

 private:
  std::string html_;
};

// Rows metric × column of the tidy rows that `in_table` takes, `column`
// saying which column a row is in: summary's (a column per phase) and
// compare's (a table per phase, a column per campaign).
void metric_table(Page& page, const TidyTable& table, const std::function<bool(const TidyRow&)>& in_table,
                  const std::function<std::string(const TidyRow&)>& column);

// Every row of `phase` that compares two points or campaigns (those with a
// `versus`: paired or Welch differences, p-values and Holm's), one row a
// pair and a metric a column; nothing where there is no pair.
void pairs_table(Page& page, const TidyTable& table, const RowIndex& index, const std::string& phase,
                 const std::string& of_what);

// --- the campaign files a page is made from ---------------------------------

CampaignFile open_campaign(const std::filesystem::path& path);

std::string trials_text(const CampaignFile& file);

// Where each file comes from (SPEC §17's root attributes): one row a file.
void provenance_table(Page& page, const std::vector<const CampaignFile*>& files);

void config_blocks(Page& page, const std::vector<const CampaignFile*>& files, const std::string& what);

// --- a study ---------------------------------------------------------------

bool is_study_folder(const std::filesystem::path& path);

HtmlReport study_page(const std::filesystem::path& folder);

}  // namespace uavgeo::report_page
