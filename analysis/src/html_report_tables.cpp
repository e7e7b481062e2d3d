#include "html_report_parts.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "uavgeo/core/text.hpp"

namespace uavgeo::report_page {

namespace {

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

constexpr std::size_t kTidyNumberColumns = 6;  // phase, metric, value, standard_error, ci95_low, ci95_high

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

}  // namespace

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

std::string number_text(const std::string& field, const char* missing) {
  const std::optional<double> value = number(field);
  if (!value) return field.empty() ? missing : field;
  const bool whole = std::isfinite(*value) && *value == std::round(*value) && std::abs(*value) < 1e9;
  return whole ? text::fixed(*value, 0) : text::significant(*value, 3);
}

void add_estimate_cells(std::vector<Cell>& cells, const TidyRow* row, bool standard_error) {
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

std::string metric_title(const std::string& metric) {
  const auto found = metric_titles().find(metric);
  return found == metric_titles().end() ? metric : found->second;
}

std::vector<std::string> phases_of(const TidyTable& table) {
  FirstSeen<std::string> phases;
  for (const TidyRow& row : table.rows) phases.add(row.phase);
  return phases.values();
}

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

}  // namespace uavgeo::report_page
