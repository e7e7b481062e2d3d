// uavgeo report PATH... --out report.html   (SPEC §23)
// Wires the command line to analysis/html_report.hpp: one campaign file, several
// (a comparison) or a study folder, as one self-contained HTML page.
#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/html_report.hpp"

namespace uavgeo::cli {

namespace {

struct ReportArguments {
  std::vector<std::string> paths;
  std::string out;
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
};

// The page is HTML whatever the name says; a name that says otherwise is a
// slip (`--out report.png`) better refused than written.
const CLI::Validator kHtmlFile(
    [](std::string& path) {
      std::string extension = std::filesystem::path(path).extension().string();
      std::ranges::transform(extension, extension.begin(),
                             [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (extension != ".html" && extension != ".htm") return "expected an .html file, got " + path;
      const std::filesystem::path folder = std::filesystem::path(path).parent_path();
      std::error_code ec;
      if (!std::filesystem::is_directory(folder.empty() ? std::filesystem::path(".") : folder, ec))
        return "no folder " + folder.string() + " to write " + path + " in";
      return std::string();
    },
    "HTML");

int run_report_command(const ReportArguments& arguments) {
  HtmlReport report;
  try {
    const std::vector<std::filesystem::path> paths(arguments.paths.begin(), arguments.paths.end());
    report = make_html_report(paths, Plotter{.script = arguments.plotter, .stop = {}});
  } catch (const ReportInputError& e) {
    std::cerr << "uavgeo report: error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "uavgeo report: error: " << e.what() << '\n';
    return kExitFailure;
  }
  if (!outputs_spare_inputs("report", {{"--out", arguments.out}}, report.inputs)) return kExitBadInput;
  try {
    write_file_atomically(arguments.out, [&](std::ostream& out) { out << report.html; });
  } catch (const std::exception& e) {
    std::cerr << "uavgeo report: error: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitSuccess;
}

}  // namespace

void register_report(CLI::App& app) {
  auto arguments = std::make_shared<ReportArguments>();
  CLI::App* report = app.add_subcommand(
      "report", "Write one self-contained HTML page of a campaign, a comparison of several, or a study folder");
  report
      ->add_option("paths", arguments->paths,
                   "A campaign file (summary), several (compare), or a study's --out folder (study.csv, report.txt, "
                   "points/, plots/)")
      ->required();
  report->add_option("--out", arguments->out, "The page to write (.html), through FILE.partial and a rename")
      ->required()
      ->check(kHtmlFile);
  report->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  on_run(*report, [arguments] { return run_report_command(*arguments); });
}

}  // namespace uavgeo::cli
