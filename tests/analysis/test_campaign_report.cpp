// The text report of a campaign (campaign_report.hpp): each phase at its
// last epoch, the time to accuracy, and the CRLB's count where the FIM at
// the truth is singular.
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "montecarlo/synthetic_campaign_test.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

using CampaignReportTest = testing::SyntheticCampaignTest;

TEST_F(CampaignReportTest, ReportSaysHowManyEstimatesHaveACrlb) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 5, StoreMode::summary);
  CampaignFile out = CampaignFile::create(file("singular.h5"), header, false);
  for (std::int64_t n = 0; n < 5; ++n) {
    TrialRecord record = synthetic_trial(n);
    // Every UAV on one line through the emitter, say: no CRLB at any epoch.
    for (Mat2& crlb : record.crlb) crlb = Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
    out.write_trial(n, record);
  }
  out.write_statistics(compute_epoch_statistics(out));
  out.close();
  std::ostringstream report;
  print_campaign_report(CampaignFile::open(file("singular.h5"), false), report);
  EXPECT_NE(report.str().find("RMSE "), std::string::npos) << report.str();
  EXPECT_EQ(report.str().find("nan"), std::string::npos) << report.str();
  EXPECT_NE(report.str().find("mean trace CRLB n/a m^2, efficiency n/a, over the 0 of 5 trials with an estimate whose "
                              "CRLB is finite (the FIM at the truth is singular for the others)"),
            std::string::npos)
      << report.str();
}

TEST(CampaignReport, TimeToAccuracyIsWhereTheRmseStaysBelow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rmse{nan, 5000, 800, 1200, 900, 90, 80, /* next phase */ 50, 40};
  EXPECT_EQ(waypoints_until_below(rmse, 0, 7, 1000.0), 5);  // not 3: it rises above at waypoint 4
  EXPECT_EQ(waypoints_until_below(rmse, 0, 7, 100.0), 6);
  EXPECT_EQ(waypoints_until_below(rmse, 0, 7, 10.0), std::nullopt);
  EXPECT_EQ(waypoints_until_below(rmse, 7, 2, 100.0), 1);
}

TEST_F(CampaignReportTest, ReportSummarizesEachPhaseAtItsLastEpoch) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 6, StoreMode::full);
  CampaignFile out = CampaignFile::create(file("r.h5"), header, false);
  for (std::int64_t n = 0; n < 6; ++n) out.write_trial(n, synthetic_trial(n));
  const EpochStatistics statistics = compute_epoch_statistics(out);
  const std::vector<PhaseSummary> phases = summarize_phases(header, statistics);
  ASSERT_EQ(phases.size(), 2u);
  EXPECT_EQ(phases[0].first_epoch, 0);
  EXPECT_EQ(phases[0].waypoints, 4);
  EXPECT_EQ(phases[1].first_epoch, 4);
  EXPECT_EQ(phases[1].waypoints, 3);
  EXPECT_EQ(phases[1].emitter, config_.emitters[1].position);
  EXPECT_EQ(phases[0].mse, statistics.mse[3]);
  EXPECT_EQ(phases[1].crlb_trace, statistics.crlb_trace[6]);
  std::ostringstream report;
  print_campaign_report(out, report);
  EXPECT_NE(report.str().find("unfinished campaign"), std::string::npos) << report.str();
  EXPECT_NE(report.str().find("phase 1: emitter (-10000, 50000) m, 3 waypoints"), std::string::npos) << report.str();
}

}  // namespace
}  // namespace uavgeo
