#include "html_report_parts.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <system_error>

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>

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

namespace report_page {

namespace {

constexpr const char* kStyle =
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

}  // namespace

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportInputError("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Page::heading(int level, std::string_view text) {
  // Appended, not "h" + to_string: GCC 12 warns of an overlap that is not
  // there (-Wrestrict, its bug 105329) when it inlines the latter here.
  std::string tag = "h";
  tag += std::to_string(level);
  html_ += "<" + tag + ">" + html_escaped(text) + "</" + tag + ">\n";
}

void Page::paragraph(std::string_view text, std::string_view css_class) {
  html_ += css_class.empty() ? "<p>" : "<p class=\"" + std::string(css_class) + "\">";
  html_ += html_escaped(text) + "</p>\n";
}

void Page::table(const std::vector<std::string>& headers, const std::vector<std::vector<Cell>>& rows) {
  html_ += "<table>\n<thead><tr>";
  for (const std::string& header : headers) html_ += "<th>" + html_escaped(header) + "</th>";
  html_ += "</tr></thead>\n";
  body(rows);
}

void Page::body(const std::vector<std::vector<Cell>>& rows) {
  html_ += "<tbody>\n";
  for (const std::vector<Cell>& row : rows) {
    html_ += "<tr>";
    for (const Cell& cell : row)
      html_ += (cell.numeric ? "<td class=\"n\">" : "<td>") + html_escaped(cell.text) + "</td>";
    html_ += "</tr>\n";
  }
  html_ += "</tbody>\n</table>\n";
}

void Page::estimate_table(const std::vector<std::string>& leading, const std::vector<std::string>& groups,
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

void Page::preformatted(std::string_view text) { html_ += "<pre>" + html_escaped(text) + "</pre>\n"; }

void Page::details(std::string_view summary, const std::function<void()>& body) {
  html_ += "<details><summary>" + html_escaped(summary) + "</summary>\n";
  body();
  html_ += "</details>\n";
}

void Page::figure(const fs::path& png, std::string_view caption) {
  html_ += "<figure><img alt=\"" + html_escaped(caption) + "\" src=\"data:image/png;base64," +
           base64_encoded(file_bytes(png)) + "\"><figcaption>" + html_escaped(caption) + "</figcaption></figure>\n";
}

std::string Page::document(std::string_view title) const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         html_escaped(title) + "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n" + html_ +
         "</body>\n</html>\n";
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

}  // namespace report_page
}  // namespace uavgeo
