// The ranking of studies and compare (SPEC §23): Holm's adjustment against
// a hand-computed family, Welch's comparison against SciPy's, and rankings
// whose best is unique, tied, or the highest value.
#include <cmath>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/analysis/ranking.hpp"

namespace uavgeo {
namespace {

TEST(Holm, AdjustsAHandComputedFamily) {
  // Sorted: 0.005, 0.01, 0.03, 0.04 -> 4 x 0.005, 3 x 0.01, 2 x 0.03, then
  // max(0.06, 1 x 0.04) = 0.06: the step-down never lowers a later one.
  // The NaN is no test: the family is the other four.
  const std::vector<double> p{0.01, kNaN, 0.04, 0.03, 0.005};
  const std::vector<double> adjusted = holm_adjusted(p);
  ASSERT_EQ(adjusted.size(), 5u);
  EXPECT_DOUBLE_EQ(adjusted[0], 0.03);
  EXPECT_TRUE(std::isnan(adjusted[1]));
  EXPECT_DOUBLE_EQ(adjusted[2], 0.06);
  EXPECT_DOUBLE_EQ(adjusted[3], 0.06);
  EXPECT_DOUBLE_EQ(adjusted[4], 0.02);
}

TEST(Holm, CapsAtOne) {
  const std::vector<double> adjusted = holm_adjusted(std::vector<double>{0.7, 0.6});
  EXPECT_DOUBLE_EQ(adjusted[0], 1.0);
  EXPECT_DOUBLE_EQ(adjusted[1], 1.0);
}

TEST(Welch, EqualsSciPysUnequalVarianceTTest) {
  // scipy.stats.ttest_ind([2, 4, 6, 8, 10], [1, 2, 3, 4], equal_var=False):
  // t 2.2514363231593695, p 0.06913359319239236; df 5.520787746170677 and
  // the interval's half width t.ppf(0.975, df) x SE 3.8853680728174647.
  const MetricDifference d = welch_difference({2, 4, 6, 8, 10}, {1, 2, 3, 4});
  EXPECT_EQ(d.pairing, Pairing::welch);
  EXPECT_DOUBLE_EQ(d.difference.value, 3.5);
  EXPECT_NEAR(d.difference.value / d.difference.standard_error, 2.2514363231593695, 1e-12);
  EXPECT_NEAR(d.welch_df, 5.520787746170677, 1e-12);
  EXPECT_NEAR(d.p_value, 0.06913359319239236, 1e-12);
  // The two libraries' t quantiles (root finds) agree to about 2e-9.
  EXPECT_NEAR(d.difference.high - d.difference.value, 3.8853680728174647, 1e-7);
  EXPECT_NEAR(d.difference.value - d.difference.low, 3.8853680728174647, 1e-7);
  EXPECT_EQ(d.trials_of, 5);
  EXPECT_EQ(d.trials_versus, 4);
}

// Per-trial values of a shared noise term plus an offset and a small
// trial-dependent jitter: paired differences see only offset + jitter.
std::vector<double> trials(double offset, double jitter, int count = 20) {
  std::vector<double> values;
  for (int n = 0; n < count; ++n)
    values.push_back(10.0 + 3.0 * std::sin(1.7 * n) + offset + jitter * (n % 2 == 0 ? 1.0 : -1.0));
  return values;
}

TEST(Ranking, AUniqueBestStandsAlone) {
  const std::vector<RankCandidate> candidates{{1, trials(1.0, 0.01)}, {1, trials(0.0, 0.0)}, {1, trials(2.0, 0.02)}};
  const MetricRanking r = rank_candidates(candidates, Better::lower);
  EXPECT_EQ(r.order, (std::vector<std::size_t>{1, 0, 2}));
  EXPECT_EQ(r.rank, (std::vector<int>{2, 1, 3}));
  EXPECT_EQ(r.with_best, (std::vector<bool>{false, true, false}));
  ASSERT_EQ(r.differences.size(), 3u);
  EXPECT_EQ(r.family, 3u);
  const MetricDifference& d = r.between(1, 0);
  EXPECT_EQ(d.of, 1u);
  EXPECT_EQ(d.versus, 0u);
  EXPECT_EQ(d.pairing, Pairing::paired);
  EXPECT_EQ(d.pairs, 20);
  EXPECT_NEAR(d.difference.value, -1.0, 1e-12);
  EXPECT_LT(d.p_holm, kRankingAlpha);
  EXPECT_GE(d.p_holm, d.p_value);
}

TEST(Ranking, ABestTiedWithAnotherKeepsBothInItsGroup) {
  // 0 and 1 differ by 0.001 ± 0.01 per trial: not significantly.
  const std::vector<RankCandidate> candidates{{1, trials(0.0, 0.0)}, {1, trials(0.001, 0.01)}, {1, trials(2.0, 0.0)}};
  const MetricRanking r = rank_candidates(candidates, Better::lower);
  EXPECT_EQ(r.rank, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(r.with_best, (std::vector<bool>{true, true, false}));
  EXPECT_GT(r.between(0, 1).p_holm, kRankingAlpha);
  // Equal means share a rank.
  const std::vector<RankCandidate> equal{{1, trials(0.0, 0.0)}, {1, trials(0.0, 0.0)}, {1, trials(1.0, 0.0)}};
  const MetricRanking same = rank_candidates(equal, Better::lower);
  EXPECT_EQ(same.rank, (std::vector<int>{1, 1, 3}));
  EXPECT_DOUBLE_EQ(same.between(0, 1).p_value, 1.0);  // identical trials: exactly no difference
}

TEST(Ranking, HigherIsBetterRanksTheLargestFirst) {
  const std::vector<RankCandidate> candidates{{1, trials(1.0, 0.01)}, {1, trials(0.0, 0.0)}, {1, trials(2.0, 0.02)}};
  const MetricRanking r = rank_candidates(candidates, Better::higher);
  EXPECT_EQ(r.order, (std::vector<std::size_t>{2, 0, 1}));
  EXPECT_EQ(r.rank, (std::vector<int>{2, 3, 1}));
  EXPECT_EQ(r.with_best, (std::vector<bool>{false, false, true}));
}

TEST(Ranking, OneSeedOfOtherTrialCountsPairsOnTheSharedTrialsAndOtherSeedsAreWelchs) {
  const std::vector<RankCandidate> candidates{{1, trials(0.0, 0.0, 30)}, {1, trials(1.0, 0.01, 20)},
                                              {2, trials(1.0, 0.01, 20)}};
  const MetricRanking r = rank_candidates(candidates, Better::lower);
  const MetricDifference& shared = r.between(0, 1);
  EXPECT_EQ(shared.pairing, Pairing::paired);
  EXPECT_TRUE(shared.shared_trials_only);
  EXPECT_EQ(shared.pairs, 20);
  const MetricDifference& other_seed = r.between(0, 2);
  EXPECT_EQ(other_seed.pairing, Pairing::welch);
  EXPECT_EQ(other_seed.trials_of, 20);
  EXPECT_EQ(other_seed.trials_versus, 30);

  std::ostringstream text;
  const std::vector<std::string> names{"a", "b", "c"};
  print_ranking(names, "campaign", kRankedMetrics[0], r, "  ", text);
  EXPECT_NE(text.str().find("b - a: "), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("rank  campaign"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("paired on the 20 shared trials"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("unpaired (Welch: other seeds), 20 and 30 trials"), std::string::npos) << text.str();

  std::ostringstream csv;
  write_ranking_csv(kRankedMetrics[0], 0, r,
                    [&](std::size_t of, const std::size_t* versus) {
                      return CsvKey{names[of], versus ? names[*versus] : ""};
                    },
                    csv);
  EXPECT_NE(csv.str().find("\"a\",\"\",0,rank_final_sq_error_m2,1,,,\n"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\"a\",\"\",0,best_group_final_sq_error_m2,1,,,\n"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\"b\",\"a\",0,paired_trials,20,,,\n"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\"c\",\"a\",0,welch_diff_final_sq_error_m2,"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\"c\",\"a\",0,welch_df,"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\"c\",\"b\",0,welch_p_holm,"), std::string::npos) << csv.str();
}

TEST(Ranking, ACandidateWithoutValuesIsUnranked) {
  const std::vector<RankCandidate> candidates{{1, {}}, {1, trials(0.0, 0.0)}};
  const MetricRanking r = rank_candidates(candidates, Better::lower);
  EXPECT_EQ(r.rank, (std::vector<int>{0, 1}));
  EXPECT_EQ(r.order, (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(r.with_best, (std::vector<bool>{false, true}));
  EXPECT_EQ(r.family, 0u);
}

}  // namespace
}  // namespace uavgeo
