// The closed loop on the paper's configs (SPEC §7, §12), with the real
// estimator: what the paper reports must come out of the engine.
#include <algorithm>
#include <array>
#include <csignal>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/core/stop.hpp"
#include "emitter_cost.hpp"  // estimators/src: the estimator's cost, internal to the library
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

constexpr std::uint64_t kSeed = 20261213;

MissionConfig load_panel(const std::string& panel, const std::vector<std::string>& overrides = {}) {
  const ConfigLoadResult loaded = load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/" + panel + ".yaml", overrides);
  if (!loaded.ok()) {
    std::string message;
    for (const auto& error : loaded.errors) message += error.format() + "\n";
    throw std::runtime_error(message);
  }
  return *loaded.config;
}

TrialRecord fly(const MissionConfig& config, std::uint64_t trial = 0) {
  MleEstimator estimator(EstimatorSetup::from_config(config));
  MissionRunner runner(config, estimator);
  TrialRecord record;
  runner.run(TrialNoise(kSeed, trial), record);
  return record;
}

TEST(Mission, SameStreamGivesBitIdenticalRecords) {
  const MissionConfig config = load_panel("fig7a", {"emitters[0].waypoints=40", "emitters[1].waypoints=40"});
  const TrialRecord a = fly(config, 3), b = fly(config, 3), other = fly(config, 4);
  const auto same_bytes = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  EXPECT_TRUE(same_bytes(a.uav_positions, b.uav_positions));
  EXPECT_TRUE(same_bytes(a.estimates, b.estimates));
  EXPECT_TRUE(same_bytes(a.crlb, b.crlb));
  EXPECT_TRUE(same_bytes(a.covariance, b.covariance));
  EXPECT_TRUE(same_bytes(a.measurements, b.measurements));
  EXPECT_TRUE(same_bytes(a.estimator_status, b.estimator_status));
  EXPECT_TRUE(same_bytes(a.estimator_iterations, b.estimator_iterations));
  EXPECT_FALSE(same_bytes(a.measurements, other.measurements));
}

// The cumulative FIM of each epoch's phase at that epoch's estimate (SPEC
// §16's definition), summed from core's epoch FIM at the stored UAV
// positions and the replayed velocities; zero where there is no estimate.
std::vector<Mat2> cumulative_fims_at_estimates(const MissionConfig& config, const TrialRecord& record) {
  const SensorSuite suite = SensorSuite::from_config(config);
  const std::vector<Vec2> velocities = replay_velocities(config, record);
  const EpochSchedule schedule = EpochSchedule::from_config(config);
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  std::vector<Mat2> fims(static_cast<std::size_t>(record.num_epochs), Mat2::Zero());
  int phase_first = 0;
  for (int k = 0; k < record.num_epochs; ++k) {
    const auto e = static_cast<std::size_t>(k);
    if (schedule.waypoint_in_phase[e] == 0) phase_first = k;
    const Vec2& estimate = record.estimates[e];
    for (int j = phase_first; j <= k && estimate.allFinite(); ++j) {
      const auto at = static_cast<std::size_t>(j) * uavs;
      fims[e] += epoch_fim(estimate, std::span<const Vec2>(&record.position(j, 0), uavs),
                           std::span<const Vec2>(velocities).subspan(at, uavs), suite);
    }
  }
  return fims;
}

// SPEC §16: the stored covariance is the inverse of the phase's cumulative
// FIM at the estimate, summed here from core's epoch FIM at the stored UAV
// positions and the replayed velocities (mix-all-four's FDOA reads them),
// at every epoch; NaN exactly where there is no estimate.
// Within SPEC §16's 2e-4 (the error of the expansion about the anchor,
// mission.cpp), in either estimator mode, over whole phases: from the first
// epochs, where the estimate moves most, to the last.
TEST(Mission, TheCovarianceIsTheInverseOfTheCumulativeFimAtTheEstimate) {
  struct Mode {
    const char* mode;
    const char* waypoints;
    double tolerance;  // relative, in the Frobenius norm
  };
  const std::vector<std::pair<Mode, std::string>> cases{
      {{"exact", "250", 2e-4}, "fig7a"},
      {{"exact", "150", 2e-4}, "mix-all-four"},
      {{"incremental", "150", 2e-4}, "fig7a"},
      {{"incremental", "150", 2e-4}, "mix-all-four"},
  };
  for (const auto& [m, panel] : cases) {
    SCOPED_TRACE(panel + " " + m.mode);
    const MissionConfig config =
        load_panel(panel, {std::string("emitters[0].waypoints=") + m.waypoints,
                           std::string("emitters[1].waypoints=") + m.waypoints,
                           std::string("estimator.mode=") + m.mode});
    const TrialRecord record = fly(config, 1);
    const std::vector<Mat2> fims = cumulative_fims_at_estimates(config, record);
    int compared = 0;
    double worst = 0.0;
    for (int k = 0; k < record.num_epochs; ++k) {
      const auto e = static_cast<std::size_t>(k);
      const Vec2& estimate = record.estimates[e];
      const Mat2& covariance = record.covariance[e];
      const Mat2& fim = fims[e];
      if (!estimate.allFinite() || is_singular_fim(fim)) {
        EXPECT_TRUE(covariance.array().isNaN().all()) << "epoch " << k;
        continue;
      }
      const Mat2 expected = fim.inverse();
      worst = std::max(worst, (covariance - expected).norm() / expected.norm());
      EXPECT_LT((covariance - expected).norm(), m.tolerance * expected.norm())
          << "epoch " << k << "\n" << covariance << "\nexpected\n" << expected;
      ++compared;
    }
    EXPECT_GT(compared, 50);
    RecordProperty(panel + "_" + m.mode + "_worst_relative_deviation", std::to_string(worst));
  }
}

// Why the mission computes the covariance rather than taking the
// estimator's JᵀJ (mission.cpp): after a converged solve JᵀJ differs from
// the cumulative FIM at p̂ only by the weights, taken at the last reweighting
// pass's start instead of at p̂, which the reweighting tolerance (1e-6 of the
// range) puts within 2 · range_exponent · 1e-6 · (mean / least range) of
// each other, relatively: below 1e-5 on fig7a, whose exponent is 1 and whose
// UAVs are within less than 5 times each other's range (measured: 2e-6).
// Compared with that FIM itself, not the stored covariance, whose own
// expansion error (the test above) is larger.
TEST(Mission, AfterAConvergedSolveTheEstimatorsInformationAgreesWithTheCovariance) {
  const MissionConfig config = load_panel("fig7a", {"emitters[0].waypoints=60", "emitters[1].waypoints=30"});
  // Keeps the estimator's JᵀJ at each epoch's estimate, with its weights then.
  class RecordingEstimator final : public EmitterEstimator {
   public:
    explicit RecordingEstimator(const MissionConfig& c) : inner_(EstimatorSetup::from_config(c)) {}
    void reset() override { inner_.reset(); }
    EstimateResult add_epoch(std::span<const Vec2> positions, std::span<const Vec2> velocities,
                             const EpochMeasurementsView& measured) override {
      const EstimateResult result = inner_.add_epoch(positions, velocities, measured);
      EmitterCost cost = inner_.cost();
      NormalEquations normal;
      information.push_back(result.status == EstimatorStatus::converged && cost.evaluate(result.estimate, normal)
                                ? normal.jtj
                                : Mat2::Constant(std::numeric_limits<double>::quiet_NaN()));
      return result;
    }
    std::vector<Mat2> information;

   private:
    MleEstimator inner_;
  };
  RecordingEstimator estimator(config);
  MissionRunner runner(config, estimator);
  TrialRecord record;
  ASSERT_TRUE(runner.run(TrialNoise(kSeed, 5), record));
  ASSERT_EQ(estimator.information.size(), static_cast<std::size_t>(record.num_epochs));
  const std::vector<Mat2> fims = cumulative_fims_at_estimates(config, record);
  int compared = 0;
  double largest = 0.0;
  for (std::size_t k = 0; k < estimator.information.size(); ++k) {
    const Mat2& information = estimator.information[k];
    if (!information.allFinite() || !record.covariance[k].allFinite()) continue;
    const Mat2& fim = fims[k];
    largest = std::max(largest, (information - fim).norm() / fim.norm());
    ++compared;
  }
  RecordProperty("largest_relative_difference", std::to_string(largest));
  EXPECT_GT(compared, 60);
  EXPECT_LT(largest, 1e-5);
  EXPECT_GT(largest, 0.0);  // they are not the same matrix
}

// A stop request ends a trial at the next epoch, not at its end: a trial of
// 10^5 waypoints runs for minutes, and Ctrl-C must not wait for it.
TEST(Mission, AStopRequestEndsTheTrialBeforeTheNextEpoch) {
  const MissionConfig config = load_panel("fig7a", {"emitters[0].waypoints=40", "emitters[1].waypoints=40"});
  // Counts the epochs the mission asks for and requests the stop inside the 5th.
  class StoppingEstimator final : public EmitterEstimator {
   public:
    StoppingEstimator(const MissionConfig& c, StopSource& stop) : inner_(EstimatorSetup::from_config(c)), stop_(stop) {}
    void reset() override { inner_.reset(); }
    EstimateResult add_epoch(std::span<const Vec2> positions, std::span<const Vec2> velocities,
                             const EpochMeasurementsView& measured) override {
      if (++epochs == 5) stop_.request_stop(SIGINT);
      return inner_.add_epoch(positions, velocities, measured);
    }
    int epochs = 0;

   private:
    MleEstimator inner_;
    StopSource& stop_;
  };
  StopSource stop;
  StoppingEstimator estimator(config, stop);
  MissionRunner runner(config, estimator);
  const TrialNoise noise(kSeed, 0);
  TrialRecord record;
  EXPECT_FALSE(runner.run(noise, record, stop.token()));
  EXPECT_EQ(estimator.epochs, 5);

  // Without a request the same runner flies every epoch.
  StopSource never;
  estimator.epochs = 0;
  EXPECT_TRUE(runner.run(noise, record, never.token()));
  EXPECT_EQ(estimator.epochs, 80);
}

TEST(Mission, EveryUavMovesOneStepOrIsProjectedOntoTheMinRangeCircle) {
  for (const std::string panel : {"fig4a", "fig6a", "fig7b"}) {
    const MissionConfig config = load_panel(panel);
    const TrialRecord record = fly(config);
    const double step = config.platform.speed * config.platform.update_interval;
    int projected_moves = 0;
    for (int k = 0; k < record.num_epochs; ++k) {
      const Vec2& estimate = record.estimates[static_cast<std::size_t>(k)];
      ASSERT_TRUE(estimate.allFinite()) << panel << " epoch " << k;
      for (int i = 0; i < record.num_uavs; ++i) {
        const Vec2& next = record.position(k + 1, i);
        if (record.projected[static_cast<std::size_t>(k) * record.num_uavs + i]) {
          ++projected_moves;
          EXPECT_NEAR((next - estimate).norm(), config.planner.min_range, 1e-9 * config.planner.min_range);
        } else {
          EXPECT_NEAR((next - record.position(k, i)).norm(), step, 1e-9 * step) << panel << " epoch " << k << " uav " << i;
          EXPECT_GE((next - estimate).norm(), config.planner.min_range * (1.0 - 1e-12));
        }
      }
    }
    EXPECT_GT(projected_moves, 0) << panel;
  }
}

struct GeometryCase {
  const char* panel;
  std::array<double, 3> expected_gaps_deg;  // sorted
};

class PaperGeometry : public ::testing::TestWithParam<GeometryCase> {};

// SPEC §12: the angular gaps on the d_min circle at the end of each phase.
TEST_P(PaperGeometry, UavsSettleAtThePapersAngularSeparation) {
  const GeometryCase& c = GetParam();
  const MissionConfig config = load_panel(c.panel);
  const MissionGeometry geometry = MissionGeometry::from_config(config);
  const TrialRecord record = fly(config);
  for (int phase = 0; phase < geometry.num_phases(); ++phase) {
    const auto gaps = final_angular_gaps_deg(geometry, record, phase);
    for (std::size_t g = 0; g < 3; ++g)
      EXPECT_NEAR(gaps[g], c.expected_gaps_deg[g], 15.0)
          << c.panel << " phase " << phase << " gaps " << gaps[0] << "/" << gaps[1] << "/" << gaps[2];
  }
}

INSTANTIATE_TEST_SUITE_P(Panels, PaperGeometry,
                         ::testing::Values(GeometryCase{"fig4a", {120, 120, 120}}, GeometryCase{"fig5a", {120, 120, 120}},
                                           GeometryCase{"fig6a", {60, 60, 240}}, GeometryCase{"fig6b", {60, 60, 240}},
                                           GeometryCase{"fig7a", {120, 120, 120}}, GeometryCase{"fig7b", {120, 120, 120}}),
                         [](const auto& info) { return std::string(info.param.panel); });

// Paper §8, fig. 4(c): β_max = 20 closes on the emitter about 20 waypoints
// sooner than β_max = 0; the test asks for at least 10.
TEST(Mission, LargeBetaReachesTheMinRangeCircleSooner) {
  const MissionConfig slow = load_panel("fig4a"), fast = load_panel("fig4b");
  const std::optional<int> slow_waypoints = waypoints_to_min_range(MissionGeometry::from_config(slow), fly(slow), 0);
  const std::optional<int> fast_waypoints = waypoints_to_min_range(MissionGeometry::from_config(fast), fly(fast), 0);
  ASSERT_TRUE(slow_waypoints && fast_waypoints);
  RecordProperty("waypoints_beta0", *slow_waypoints);
  RecordProperty("waypoints_beta20", *fast_waypoints);
  EXPECT_LE(*fast_waypoints + 10, *slow_waypoints) << "beta 0: " << *slow_waypoints << ", beta 20: " << *fast_waypoints;
}

// Paper §8, figs. 5–7: the larger κ keeps the UAVs farther from each threat.
TEST(Mission, LargerKappaKeepsUavsFartherFromThreats) {
  for (const auto& [near_panel, far_panel] : {std::pair{"fig5a", "fig5b"}, {"fig6a", "fig6b"}, {"fig7a", "fig7b"}}) {
    const MissionConfig kappa1 = load_panel(near_panel), kappa5 = load_panel(far_panel);
    const MissionGeometry near_geometry = MissionGeometry::from_config(kappa1);
    const MissionGeometry far_geometry = MissionGeometry::from_config(kappa5);
    const TrialRecord near_record = fly(kappa1), far_record = fly(kappa5);
    for (std::size_t t = 0; t < kappa1.threats.size(); ++t) {
      double near_clearance = std::numeric_limits<double>::infinity(), far_clearance = near_clearance;
      for (int phase = 0; phase < near_geometry.num_phases(); ++phase) {
        near_clearance = std::min(near_clearance, min_threat_clearance(near_geometry, near_record, phase, kappa1.threats[t]));
        far_clearance = std::min(far_clearance, min_threat_clearance(far_geometry, far_record, phase, kappa5.threats[t]));
      }
      EXPECT_GT(far_clearance, near_clearance) << near_panel << " threat " << t << ": kappa 1 km " << near_clearance
                                               << " m, kappa 5 km " << far_clearance << " m";
    }
  }
}

// SPEC §15: a later emitter leaves the earlier phases bit for bit as they
// were: the same noise, so the same estimates and the same paths.
TEST(Mission, ALaterEmitterLeavesTheEarlierPhaseUnchanged) {
  MissionConfig one = load_panel("fig7a", {"emitters[0].waypoints=60", "emitters[1].waypoints=40"});
  MissionConfig two = one;
  one.emitters.pop_back();
  two.emitters.push_back(EmitterConfig{.position = Vec2(30000, -20000), .waypoints = 20});
  const TrialRecord a = fly(one, 2), b = fly(two, 2);
  const std::size_t uavs = one.uavs.size();
  const auto prefix_equal = [](const auto& x, const auto& y, std::size_t count) {
    return std::memcmp(x.data(), y.data(), count * sizeof(x[0])) == 0;
  };
  EXPECT_TRUE(prefix_equal(a.estimates, b.estimates, 60));
  EXPECT_TRUE(prefix_equal(a.uav_positions, b.uav_positions, 61 * uavs));
  EXPECT_TRUE(prefix_equal(a.measurements, b.measurements, a.measurements.size()));
}

// SPEC §15, common random numbers: AOA-only and AOA + scan missions of one
// seed fly different paths, yet at every epoch the standardized AOA noise
// n/σ(d) at the true range is the same (on main before, the two correlated
// at 0.03 at epoch 0).
TEST(Mission, MissionsOfDifferentSensorMixesShareTheirStandardizedNoise) {
  const MissionConfig aoa = load_panel("fig6a", {"emitters[0].waypoints=80", "emitters[1].waypoints=30"});
  const MissionConfig hybrid = load_panel("fig7a", {"emitters[0].waypoints=80", "emitters[1].waypoints=30"});
  const EpochSchedule schedule = EpochSchedule::from_config(aoa);
  const int uavs = static_cast<int>(aoa.uavs.size());
  double largest_difference = 0.0;
  double largest_path_difference = 0.0;
  for (const std::uint64_t trial : {0u, 1u, 2u}) {
    const TrialRecord a = fly(aoa, trial), h = fly(hybrid, trial);
    const int hybrid_aoa_slot = SensorSuite::from_config(hybrid).slot_of(SensorKind::aoa);
    for (int k = 0; k < a.num_epochs; ++k) {
      const Vec2& truth = aoa.emitters[static_cast<std::size_t>(schedule.phase[static_cast<std::size_t>(k)])].position;
      const EpochMeasurementsView va(std::span(a.measurements).subspan(static_cast<std::size_t>(k) * uavs, uavs), uavs, 1);
      const EpochMeasurementsView vh(
          std::span(h.measurements).subspan(static_cast<std::size_t>(k) * uavs * 2, static_cast<std::size_t>(uavs) * 2),
          uavs, 2);
      for (int i = 0; i < uavs; ++i) {
        const auto standardized = [&](const TrialRecord& r, double measured) {
          const Vec2& uav = r.position(k, i);
          return wrap_angle(measured - aoa_bearing<double>(truth, uav)) /
                 noise_sigma(aoa.noise(SensorKind::aoa), (truth - uav).norm());
        };
        largest_difference = std::max(largest_difference, std::abs(standardized(a, va.value(0, i, 0)) -
                                                                   standardized(h, vh.value(0, i, hybrid_aoa_slot))));
        largest_path_difference = std::max(largest_path_difference, (a.position(k, i) - h.position(k, i)).norm());
      }
    }
  }
  EXPECT_LT(largest_difference, 1e-9);
  EXPECT_GT(largest_path_difference, 1000.0);  // the paths do differ
}

// SPEC §14 over whole missions with the real estimator. Teams of 4–6 AOA UAVs
// stack on shared bearings without the separation (measured on main before
// it: gaps of 0–1° between neighbours); with 1 km it holds after every update
// of both phases, and no update had to give it up.
TEST(Mission, TheSeparationHoldsOverWholeMissionsOfFourToSixUavs) {
  const std::vector<Vec2> extra_starts{Vec2(-40000, 28000), Vec2(-47000, 30000), Vec2(-43000, 36500)};
  for (const std::size_t uavs : {4u, 5u, 6u}) {
    SCOPED_TRACE(std::to_string(uavs) + " UAVs");
    MissionConfig config = load_panel("fig6a");
    for (std::size_t i = 3; i < uavs; ++i) {
      config.uavs.push_back(UavConfig{.position = extra_starts[i - 3], .sensors = {SensorKind::aoa}});
    }
    const MissionGeometry geometry = MissionGeometry::from_config(config);
    double free_closest = std::numeric_limits<double>::infinity();
    const TrialRecord free = fly(config);
    for (int phase = 0; phase < geometry.num_phases(); ++phase) {
      free_closest = std::min(free_closest, min_pairwise_distance(geometry, free, phase));
    }
    EXPECT_LT(free_closest, 1000.0);

    config.planner.min_separation = 1000.0;
    const TrialRecord record = fly(config);
    for (int phase = 0; phase < geometry.num_phases(); ++phase) {
      EXPECT_GE(min_pairwise_distance(geometry, record, phase), 1000.0) << "phase " << phase;
    }
    EXPECT_TRUE(std::ranges::none_of(record.projected, [](std::uint8_t flag) { return (flag & kFlagRelaxed) != 0; }));
    EXPECT_TRUE(std::ranges::any_of(record.projected, [](std::uint8_t flag) { return (flag & kFlagSeparation) != 0; }));
  }
}

// fig7a-turn15: a free move (no eq. 17 projection) never turns a heading —
// the direction of the UAV's last move — by more than 15°, and the limit binds.
TEST(Mission, NoFreeMoveOfATurnLimitedMissionTurnsMoreThanTheLimit) {
  const MissionConfig config = load_panel("fig7a-turn15");
  const double limit = deg_to_rad(config.platform.max_turn_deg);
  const double step = config.platform.speed * config.platform.update_interval;
  const TrialRecord record = fly(config);
  int bound = 0;
  for (int i = 0; i < record.num_uavs; ++i) {
    Vec2 heading = Vec2::Zero();
    for (int k = 0; k < record.num_epochs; ++k) {
      const std::uint8_t flag = record.projected[static_cast<std::size_t>(k) * record.num_uavs + i];
      const Vec2 moved = record.position(k + 1, i) - record.position(k, i);
      if (!heading.isZero() && (flag & kFlagMinRange) == 0) {
        const double turn = std::atan2(heading.x() * moved.y() - heading.y() * moved.x(), heading.dot(moved));
        EXPECT_LE(std::abs(turn), limit + 1e-9) << "epoch " << k << " UAV " << i;
      }
      bound += (flag & kFlagTurnLimit) != 0;
      if (moved.norm() > 1e-9 * step) heading = moved.normalized();
    }
  }
  EXPECT_GT(bound, 10);
}

}  // namespace
}  // namespace uavgeo
