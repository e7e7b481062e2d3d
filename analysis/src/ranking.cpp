#include "uavgeo/analysis/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <boost/math/distributions/students_t.hpp>

#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

MetricDifference paired(const std::vector<double>& of, const std::vector<double>& versus) {
  const PairedDifference d = paired_difference(versus, of);
  MetricDifference result;
  result.pairing = Pairing::paired;
  result.difference = d.difference;
  result.pairs = d.pairs;
  result.shared_trials_only = of.size() != versus.size();
  // One pair has no spread to test against.
  if (d.pairs >= 2) {
    result.p_value = d.p_value;
    result.unpaired_trials_for_the_same_width = d.unpaired_trials_for_the_same_width;
  }
  return result;
}

Estimate negated(const Estimate& e) { return {-e.value, e.standard_error, -e.high, -e.low}; }

// "0.0025 (Holm 0.01)"
std::string p_text(const MetricDifference& d) {
  return format("%.2g", d.p_value) + " (Holm " + format("%.2g", d.p_holm) + ")";
}

std::string method_text(const MetricDifference& d) {
  if (d.pairing == Pairing::welch) {
    return "unpaired (Welch: other seeds), " + std::to_string(d.trials_of) + " and " +
           std::to_string(d.trials_versus) + " trials, df " + format("%.1f", d.welch_df);
  }
  return std::string("paired on ") + (d.shared_trials_only ? "the " : "") + std::to_string(d.pairs) +
         (d.shared_trials_only ? " shared" : "") + " trials, unpaired " +
         format("%.0f", d.unpaired_trials_for_the_same_width) + " for that width";
}

}  // namespace

std::string_view to_string(Pairing pairing) { return pairing == Pairing::paired ? "paired" : "welch"; }

std::vector<double> holm_adjusted(std::span<const double> p_values) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p_values.size(); ++i) {
    if (!std::isnan(p_values[i])) order.push_back(i);
  }
  std::ranges::stable_sort(order, {}, [&](std::size_t i) { return p_values[i]; });
  std::vector<double> adjusted(p_values.size(), kNaN);
  const double m = static_cast<double>(order.size());
  double running = 0.0;  // the step-down's maximum keeps the adjusted values in the order of the raw ones
  for (std::size_t j = 0; j < order.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p_values[order[j]]));
    adjusted[order[j]] = running;
  }
  return adjusted;
}

MetricDifference welch_difference(const std::vector<double>& of, const std::vector<double>& versus) {
  RunningMoments a, b;
  for (const double x : of) {
    if (std::isfinite(x)) a.add(x);
  }
  for (const double x : versus) {
    if (std::isfinite(x)) b.add(x);
  }
  MetricDifference result;
  result.pairing = Pairing::welch;
  result.trials_of = a.count;
  result.trials_versus = b.count;
  if (a.count < 2 || b.count < 2) {
    result.difference = {a.count > 0 && b.count > 0 ? a.mean - b.mean : kNaN, kNaN, kNaN, kNaN};
    return result;
  }
  const double va = a.variance() / static_cast<double>(a.count);
  const double vb = b.variance() / static_cast<double>(b.count);
  const double difference = a.mean - b.mean;
  const double se = std::sqrt(va + vb);
  if (se == 0.0) {
    // Both constant: the difference is exact.
    result.difference = {difference, 0.0, difference, difference};
    result.p_value = difference == 0.0 ? 1.0 : 0.0;
    return result;
  }
  // Welch–Satterthwaite.
  result.welch_df = (va + vb) * (va + vb) /
                    (va * va / static_cast<double>(a.count - 1) + vb * vb / static_cast<double>(b.count - 1));
  const boost::math::students_t_distribution<double> t(result.welch_df);
  const double half_width = boost::math::quantile(boost::math::complement(t, 0.025)) * se;
  result.difference = {difference, se, difference - half_width, difference + half_width};
  result.p_value = 2.0 * boost::math::cdf(boost::math::complement(t, std::abs(difference) / se));
  return result;
}

const MetricDifference& MetricRanking::between(std::size_t a, std::size_t b) const {
  const std::size_t of = std::max(a, b);
  return differences.at(of * (of - 1) / 2 + std::min(a, b));
}

MetricRanking rank_candidates(std::span<const RankCandidate> candidates, Better better, double alpha) {
  MetricRanking ranking;
  const std::size_t n = candidates.size();
  for (const RankCandidate& c : candidates) ranking.means.push_back(mean_estimate(c.values));
  // In between()'s order: of = 1, 2, ..., and versus below it.
  for (std::size_t of = 1; of < n; ++of) {
    for (std::size_t versus = 0; versus < of; ++versus) {
      MetricDifference d = candidates[of].seed == candidates[versus].seed
                               ? paired(candidates[of].values, candidates[versus].values)
                               : welch_difference(candidates[of].values, candidates[versus].values);
      d.of = of;
      d.versus = versus;
      ranking.differences.push_back(d);
    }
  }
  std::vector<double> p_values;
  for (const MetricDifference& d : ranking.differences) p_values.push_back(d.p_value);
  const std::vector<double> adjusted = holm_adjusted(p_values);
  for (std::size_t i = 0; i < adjusted.size(); ++i) {
    ranking.differences[i].p_holm = adjusted[i];
    if (!std::isnan(adjusted[i])) ++ranking.family;
  }

  const auto has_mean = [&](std::size_t c) { return !std::isnan(ranking.means[c].value); };
  // Higher-is-better ranks by the negated mean, so that one comparison serves both.
  const auto score = [&](std::size_t c) {
    return better == Better::lower ? ranking.means[c].value : -ranking.means[c].value;
  };
  ranking.order.resize(n);
  std::iota(ranking.order.begin(), ranking.order.end(), std::size_t{0});
  std::ranges::stable_sort(ranking.order, [&](std::size_t a, std::size_t b) {
    if (has_mean(a) != has_mean(b)) return has_mean(a);
    return has_mean(a) && score(a) < score(b);
  });
  ranking.rank.assign(n, 0);
  ranking.with_best.assign(n, false);
  if (n == 0 || !has_mean(ranking.order.front())) return ranking;
  const std::size_t best = ranking.order.front();
  for (std::size_t place = 0; place < n && has_mean(ranking.order[place]); ++place) {
    const std::size_t c = ranking.order[place];
    // Equal means share the rank of the first of them.
    ranking.rank[c] = place > 0 && score(c) == score(ranking.order[place - 1]) ? ranking.rank[ranking.order[place - 1]]
                                                                                : static_cast<int>(place) + 1;
    // Without a p-value (too few trials to test) nothing tells it from the best.
    const double p = c == best ? 1.0 : ranking.between(best, c).p_holm;
    ranking.with_best[c] = std::isnan(p) || p >= alpha;
  }
  return ranking;
}

std::vector<std::vector<MetricRanking>> rank_phases(std::span<const RankedCampaign> campaigns) {
  std::size_t phases = 0;
  for (const RankedCampaign& c : campaigns) phases = std::max(phases, c.phases->size());
  std::vector<std::vector<MetricRanking>> rankings(phases);
  for (std::size_t phase = 0; phase < phases; ++phase) {
    for (const RankedMetric& metric : kRankedMetrics) {
      std::vector<RankCandidate> candidates;
      for (const RankedCampaign& c : campaigns) {
        candidates.push_back({c.seed, phase < c.phases->size() ? metric.per_trial((*c.phases)[phase])
                                                                : std::vector<double>{}});
      }
      rankings[phase].push_back(rank_candidates(candidates, metric.better));
    }
  }
  return rankings;
}

void print_ranking(std::span<const std::string> names, std::string_view noun, const RankedMetric& metric,
                   const MetricRanking& ranking, std::string_view indent, std::ostream& out) {
  const std::string unit(metric.unit);
  out << indent << metric.label << " (" << unit << "), " << (metric.better == Better::lower ? "lower" : "higher")
      << " is better; * = not significantly different from the best (Holm-adjusted p >= "
      << format("%g", kRankingAlpha) << " over the " << ranking.family << (ranking.family == 1 ? " pair" : " pairs")
      << ")\n";
  std::vector<std::vector<std::string>> rows{
      {"rank", std::string(noun), "mean (" + unit + ") [95%]", "- best (" + unit + ") [95%]", "p (Holm)"}};
  const std::size_t best = ranking.order.empty() ? 0 : ranking.order.front();
  for (const std::size_t c : ranking.order) {
    const std::string rank =
        ranking.rank[c] > 0 ? std::to_string(ranking.rank[c]) + (ranking.with_best[c] ? " *" : "") : "-";
    std::vector<std::string> row{rank, names[c], interval_text(ranking.means[c])};
    if (ranking.rank[c] == 0) {
      row.insert(row.end(), {"", ""});
    } else if (c == best) {
      row.insert(row.end(), {"(best)", ""});
    } else {
      const MetricDifference& d = ranking.between(best, c);
      row.push_back(interval_text(d.of == c ? d.difference : negated(d.difference)));
      row.push_back(p_text(d));
    }
    rows.push_back(std::move(row));
  }
  print_aligned_rows(rows, indent, out);
  if (ranking.differences.empty()) return;
  out << indent << "paired differences of the " << metric.label << ", each pair (" << unit
      << ") [95%], p-value (Holm-adjusted):\n";
  for (const MetricDifference& d : ranking.differences) {
    out << indent << "  " << names[d.of] << " - " << names[d.versus] << ": " << interval_text(d.difference) << ", p "
        << p_text(d) << ", " << method_text(d) << "\n";
  }
}

void write_ranking_csv(const RankedMetric& metric, int phase, const MetricRanking& ranking,
                       const std::function<CsvKey(std::size_t of, const std::size_t* versus)>& key,
                       std::ostream& out) {
  const std::string key_name(metric.key);
  const std::string suffix(metric.csv_suffix);
  for (std::size_t c = 0; c < ranking.rank.size(); ++c) {
    const CsvKey row_key = key(c, nullptr);
    const bool ranked = ranking.rank[c] > 0;
    write_csv_row(out, row_key, phase, "rank_" + key_name, plain_number(ranked ? ranking.rank[c] : kNaN));
    write_csv_row(out, row_key, phase, "best_group_" + key_name,
                  plain_number(ranked ? (ranking.with_best[c] ? 1.0 : 0.0) : kNaN));
  }
  for (const MetricDifference& d : ranking.differences) {
    const CsvKey row_key = key(d.of, &d.versus);
    const std::string pairing(to_string(d.pairing));
    write_csv_row(out, row_key, phase, pairing + "_diff_" + key_name, d.difference);
    write_csv_row(out, row_key, phase, pairing + "_p_value" + suffix, plain_number(d.p_value));
    write_csv_row(out, row_key, phase, pairing + "_p_holm" + suffix, plain_number(d.p_holm));
    if (d.pairing == Pairing::paired) {
      write_csv_row(out, row_key, phase, "paired_trials" + suffix, count_estimate(d.pairs));
      write_csv_row(out, row_key, phase, "unpaired_trials_for_same_width" + suffix,
                    plain_number(d.unpaired_trials_for_the_same_width));
    } else {
      write_csv_row(out, row_key, phase, "welch_df" + suffix, plain_number(d.welch_df));
    }
  }
}

void write_rankings_csv(const std::vector<std::vector<MetricRanking>>& rankings,
                        const std::function<CsvKey(std::size_t of, const std::size_t* versus)>& key,
                        std::ostream& out) {
  for (std::size_t phase = 0; phase < rankings.size(); ++phase) {
    for (std::size_t m = 0; m < kRankedMetrics.size(); ++m) {
      if (rankings[phase][m].ranks_any())
        write_ranking_csv(kRankedMetrics[m], static_cast<int>(phase), rankings[phase][m], key, out);
    }
  }
}

}  // namespace uavgeo
