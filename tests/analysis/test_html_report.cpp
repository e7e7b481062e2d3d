// `uavgeo report` (SPEC §23): the page's HTML of real small campaigns and a
// study — every string from a file escaped, every image a data: URI of a
// PNG, nothing fetched from anywhere — and every refusal of the command,
// which leaves its inputs as they were and writes nothing.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/analysis/html_report.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::fresh_process_directory;
using testing::fresh_test_directory;
using testing::read_text;
using testing::run_process;
using testing::sorted_listing;

const Plotter kPlotter{.script = UAVGEO_PLOTTER, .stop = {}};
constexpr const char* kHostileName = "<script>alert(1)</script> & 'q' \"r\"";

TEST(HtmlEscaping, EscapesEveryCharacterThatEndsTextOrAnAttribute) {
  EXPECT_EQ(html_escaped(kHostileName), "&lt;script&gt;alert(1)&lt;/script&gt; &amp; &#39;q&#39; &quot;r&quot;");
  EXPECT_EQ(html_escaped("plain 1.5 m²"), "plain 1.5 m²");
}

TEST(Base64, MatchesTheVectorsOfRfc4648) {
  EXPECT_EQ(base64_encoded(""), "");
  EXPECT_EQ(base64_encoded("f"), "Zg==");
  EXPECT_EQ(base64_encoded("fo"), "Zm8=");
  EXPECT_EQ(base64_encoded("foo"), "Zm9v");
  EXPECT_EQ(base64_encoded("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encoded("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encoded("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encoded(std::string("\0\xff\x10", 3)), "AP8Q");
}

// Two short fig7a campaigns of one seed, stored full, the first named as a
// hostile page would want; made once for the suite.
class HtmlReportOfCampaigns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    directory_ = new fs::path(fresh_process_directory("uavgeo-html-report"));
    run({"name=" + std::string(kHostileName)}, first());
    run({"planner.beta_max=0"}, second());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*directory_);
    delete directory_;
  }
  static fs::path first() { return *directory_ / "hostile.h5"; }
  static fs::path second() { return *directory_ / "beta0.h5"; }

 private:
  static void run(std::vector<std::string> overrides, const fs::path& output) {
    overrides.insert(overrides.end(), {"emitters[0].waypoints=20", "emitters[1].waypoints=20"});
    ConfigLoadResult loaded = load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml", overrides);
    ASSERT_TRUE(loaded.ok()) << loaded.errors.front().format();
    CampaignOptions options;
    options.seed = 5;
    options.trials = 3;
    options.store = StoreMode::full;
    options.output = output;
    const MpiSession mpi;
    ASSERT_EQ(run_campaign(*loaded.config, options, mission_trial_workers(*loaded.config), mpi).status,
              CampaignStatus::completed);
  }
  static fs::path* directory_;
};
fs::path* HtmlReportOfCampaigns::directory_ = nullptr;

// The src of every <img>; by hand, as std::regex recurses once per
// character and overflows the stack on an embedded figure.
std::vector<std::string> image_sources(const std::string& html) {
  std::vector<std::string> sources;
  for (std::size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) {
    const std::size_t end = html.find('>', at);
    const std::size_t src = html.find(" src=\"", at);
    if (src == std::string::npos || src > end) {
      sources.emplace_back();
      continue;
    }
    const std::size_t value = src + 6;
    sources.push_back(html.substr(value, html.find('"', value) - value));
  }
  return sources;
}

// What a self-contained page must be: the images PNGs inside it, no
// address of anywhere else, no script.
void expect_self_contained(const std::string& html, std::size_t images) {
  const std::vector<std::string> sources = image_sources(html);
  EXPECT_EQ(sources.size(), images);
  for (const std::string& source : sources) {
    ASSERT_TRUE(source.starts_with("data:image/png;base64,")) << source.substr(0, 40);
    // The PNG signature, \x89PNG\r\n\x1a\n, in base64.
    EXPECT_TRUE(source.substr(22).starts_with("iVBORw0KGgo")) << source.substr(0, 40);
  }
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
}

TEST_F(HtmlReportOfCampaigns, CampaignPageEscapesTheConfigsStringsAndEmbedsItsFigures) {
  const HtmlReport report = make_html_report({first()}, kPlotter);
  // The MSE/CRLB/NEES panel and the trajectories of a --store full file.
  expect_self_contained(report.html, 2);
  EXPECT_NE(
      report.html.find("<h1>Campaign “&lt;script&gt;alert(1)&lt;/script&gt; &amp; &#39;q&#39; &quot;r&quot;”</h1>"),
      std::string::npos);
  // summary's statistics as rows, and its text.
  EXPECT_NE(report.html.find("<td>final MSE (m²)</td>"), std::string::npos);
  EXPECT_NE(report.html.find("uavgeo summary"), std::string::npos);
  EXPECT_EQ(report.inputs, std::vector<fs::path>{first()});
}

TEST_F(HtmlReportOfCampaigns, ComparisonPageHoldsBothCampaignsAndTheirPairedDifference) {
  const HtmlReport report = make_html_report({first(), second()}, kPlotter);
  // The MSE overlay and the path overlay.
  expect_self_contained(report.html, 2);
  EXPECT_NE(report.html.find("<h1>Comparison of 2 campaigns</h1>"), std::string::npos);
  // A column per campaign, named by its mission as compare names it.
  const std::string second_mission = CampaignFile::open(second(), false).header().mission_name;
  EXPECT_NE(report.html.find("<th colspan=\"3\">" + second_mission + "</th>"), std::string::npos) << report.html;
  // The pair's differences in a table of their own.
  EXPECT_NE(report.html.find("<th colspan=\"3\">paired difference of the final squared error (m²)</th>"),
            std::string::npos);
  EXPECT_EQ(report.inputs, (std::vector<fs::path>{first(), second()}));
}

TEST(HtmlReport, RefusesWhatIsNeitherACampaignNorAStudy) {
  const fs::path directory = fresh_test_directory("uavgeo-html-report");
  const fs::path text = directory / "notes.h5";
  std::ofstream(text) << "not HDF5\n";
  EXPECT_THROW(make_html_report({directory / "missing.h5"}, kPlotter), ReportInputError);
  EXPECT_THROW(make_html_report({text}, kPlotter), ReportInputError);
  EXPECT_THROW(make_html_report({directory}, kPlotter), ReportInputError);  // a folder without study.csv
  EXPECT_THROW(make_html_report({}, kPlotter), ReportInputError);
  EXPECT_EQ(read_text(text), "not HDF5\n");
  fs::remove_all(directory);
}

// The command: `uavgeo report` writes the page, and refuses with status 2,
// writing nothing and changing no input.
class ReportCommand : public HtmlReportOfCampaigns {
 protected:
  void SetUp() override { scratch_ = fresh_test_directory("uavgeo-report-command"); }
  void TearDown() override { fs::remove_all(scratch_); }

  testing::ProcessResult report(const std::vector<std::string>& arguments) {
    std::vector<std::string> argv{UAVGEO_EXECUTABLE, "report", "--plotter", UAVGEO_PLOTTER};
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    return run_process(argv, scratch_);
  }
  // `files`'s bytes, to check that a refusal left them as they were.
  static std::vector<std::string> contents(const std::vector<fs::path>& files) {
    std::vector<std::string> bytes;
    for (const fs::path& file : files) bytes.push_back(read_text(file));
    return bytes;
  }
  fs::path out_dir() const { return scratch_ / "out"; }

  fs::path scratch_;
};

TEST_F(ReportCommand, WritesThePageThroughAPartialFileAndARename) {
  fs::create_directories(out_dir());
  const testing::ProcessResult result = report({first().string(), "--out", (out_dir() / "page.html").string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(sorted_listing(out_dir()), std::vector<std::string>{"page.html"});
  expect_self_contained(read_text(out_dir() / "page.html"), 2);
}

// A --store summary file has no paths to draw, and a shard no per-epoch
// statistics (/summary) to draw at all: the page says so, and holds the rest.
TEST_F(ReportCommand, DrawsWhatAFileKeepsAndSaysWhatItCannot) {
  const fs::path summary = scratch_ / "summary.h5";
  const fs::path shard = scratch_ / "shard.h5";
  for (const auto& [file, extra] : {std::pair{summary, std::vector<std::string>{"--store", "summary"}},
                                    std::pair{shard, std::vector<std::string>{"--shard", "0/2"}}}) {
    const testing::ProcessResult ran = run_process(testing::short_campaign_command(file, 4, "5", 1, extra), scratch_);
    ASSERT_EQ(ran.exit_code, 0) << ran.err;
  }
  ASSERT_EQ(report({summary.string(), "--out", (scratch_ / "summary.html").string()}).exit_code, 0);
  const std::string summary_page = read_text(scratch_ / "summary.html");
  expect_self_contained(summary_page, 1);  // the MSE/CRLB/NEES panel alone
  EXPECT_NE(summary_page.find("<td>final RMSE (m)</td>"), std::string::npos);

  ASSERT_EQ(report({shard.string(), "--out", (scratch_ / "shard.html").string()}).exit_code, 0);
  const std::string shard_page = read_text(scratch_ / "shard.html");
  expect_self_contained(shard_page, 0);
  EXPECT_NE(shard_page.find("No figures: the campaign is unfinished (or a shard)"), std::string::npos);
  EXPECT_NE(shard_page.find("<td>0/2</td>"), std::string::npos);  // its provenance names the shard

  // A comparison of files without trajectories draws the MSE overlay alone.
  ASSERT_EQ(report({summary.string(), first().string(), "--out", (scratch_ / "both.html").string()}).exit_code, 0);
  const std::string comparison = read_text(scratch_ / "both.html");
  expect_self_contained(comparison, 1);
  EXPECT_NE(comparison.find("No path figure"), std::string::npos);
  // and with a shard none, but the tables.
  ASSERT_EQ(report({shard.string(), first().string(), "--out", (scratch_ / "shards.html").string()}).exit_code, 0);
  const std::string with_shard = read_text(scratch_ / "shards.html");
  expect_self_contained(with_shard, 0);
  EXPECT_NE(with_shard.find("No figures: " + shard.string() + " is unfinished"), std::string::npos);
  EXPECT_NE(with_shard.find("<td>final RMSE (m)</td>"), std::string::npos);
}

TEST_F(ReportCommand, RefusesBadInputWithStatus2AndWritesNothing) {
  fs::create_directories(out_dir());
  const fs::path text = scratch_ / "notes.h5";
  std::ofstream(text) << "not HDF5\n";
  const std::string page = (out_dir() / "page.html").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{(scratch_ / "missing.h5").string(), "--out", page}, "no such file"},
      {{text.string(), "--out", page}, "notes.h5"},
      {{scratch_.string(), "--out", page}, "no study"},
      {{first().string(), "--out", (out_dir() / "page.png").string()}, "expected an .html file"},
      {{first().string(), "--out", (scratch_ / "no-folder" / "page.html").string()}, "no folder"},
  };
  const std::vector<std::string> before = contents({first(), text});
  for (const auto& [arguments, message] : cases) {
    const testing::ProcessResult result = report(arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments.front();
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
    EXPECT_TRUE(sorted_listing(out_dir()).empty()) << arguments.front();
  }
  EXPECT_EQ(contents({first(), text}), before);
}

TEST_F(ReportCommand, RefusesAnOutputThatIsAnInputHoweverItIsSpelled) {
  // A campaign file may have any name, .html too.
  const fs::path campaign = scratch_ / "campaign.html";
  fs::copy_file(first(), campaign);
  fs::create_symlink(campaign, scratch_ / "link.html");
  fs::create_hard_link(campaign, scratch_ / "hard.html");
  const std::vector<std::string> before = contents({campaign});
  const std::vector<std::string> listing = sorted_listing(scratch_);
  for (const fs::path& out :
       {campaign, scratch_ / "." / "campaign.html", scratch_ / "link.html", scratch_ / "hard.html"}) {
    const testing::ProcessResult result = report({campaign.string(), "--out", out.string()});
    EXPECT_EQ(result.exit_code, 2) << out;
    EXPECT_NE(result.err.find("(the same file)"), std::string::npos) << result.err;
  }
  EXPECT_EQ(contents({campaign}), before);
  // run_process's own capture files aside, nothing new.
  std::vector<std::string> after = sorted_listing(scratch_);
  std::erase(after, "child.out");
  std::erase(after, "child.err");
  EXPECT_EQ(after, listing);
}

TEST_F(ReportCommand, StudyPageAsksTheStudysQuestionAndRefusesToOverwriteItsTables) {
  const fs::path study = testing::write_small_study(scratch_, 2);
  const fs::path dir = scratch_ / "study";
  const testing::ProcessResult ran = run_process({UAVGEO_EXECUTABLE, "study", study.string(), "--out", dir.string(),
                                                  "--threads", "1", "--plotter", UAVGEO_PLOTTER},
                                                 scratch_);
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  const testing::ProcessResult result = report({dir.string(), "--out", (dir / "report.html").string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string html = read_text(dir / "report.html");
  // The plots of its two factors.
  expect_self_contained(html, 2);
  EXPECT_NE(html.find("<h1>Study “small”</h1>"), std::string::npos);
  EXPECT_NE(html.find("<td>planner.beta_max</td><td>0, 10</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>variants</td><td>aoa_only, hybrid</td>"), std::string::npos);
  EXPECT_NE(html.find(html_escaped(read_text(dir / "report.txt"))), std::string::npos);
  EXPECT_NE(html.find("<td>mix=hybrid,beta=10</td><td>mix=hybrid,beta=0</td>"), std::string::npos);

  const std::vector<std::string> before = contents({dir / "study.csv"});
  const testing::ProcessResult onto_table = report({dir.string(), "--out", (dir / "study.csv").string()});
  EXPECT_EQ(onto_table.exit_code, 2);  // not .html
  fs::create_hard_link(dir / "report.txt", scratch_ / "report.html");
  const std::vector<std::string> text_before = contents({dir / "report.txt"});
  const testing::ProcessResult onto_text = report({dir.string(), "--out", (scratch_ / "report.html").string()});
  EXPECT_EQ(onto_text.exit_code, 2);
  EXPECT_NE(onto_text.err.find("(the same file)"), std::string::npos) << onto_text.err;
  EXPECT_EQ(contents({dir / "study.csv"}), before);
  EXPECT_EQ(contents({dir / "report.txt"}), text_before);

  // With the study file gone, the page names the study by its folder and
  // still holds every point's config.
  fs::rename(study, scratch_ / "moved.yaml");
  ASSERT_EQ(report({dir.string(), "--out", (scratch_ / "moved.html").string()}).exit_code, 0);
  const std::string moved = read_text(scratch_ / "moved.html");
  EXPECT_NE(moved.find("<h1>Study “study”</h1>"), std::string::npos);
  EXPECT_NE(moved.find("is not where it was"), std::string::npos);
  EXPECT_NE(moved.find("The resolved config of point mix=hybrid,beta=10.h5"), std::string::npos);

  const testing::ProcessResult mixed =
      report({dir.string(), first().string(), "--out", (scratch_ / "x.html").string()});
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.err.find("reported alone"), std::string::npos) << mixed.err;
  EXPECT_FALSE(fs::exists(scratch_ / "x.html"));
}

}  // namespace
}  // namespace uavgeo
