// Issue 25: a draw's address holds its purpose's code, fixed by name
// (noise_purpose.hpp), so that no new kind or error source moves a draw a
// stored campaign made (SPEC Part III, §15).
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <Random123/philox.h>
#include <gtest/gtest.h>

#include "uavgeo/core/noise_purpose.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {
namespace {

// The address as it was computed before purposes had names, from the kind
// list: uav << 13 | repeat << 3 | purpose, purpose the kind's index for a
// measurement and 4 + it for its per-repeat draw. Written here from the
// format's description, not from random.cpp.
struct KindBefore {
  SensorKind kind;
  std::uint32_t index;
};
constexpr std::array<KindBefore, 4> kKindsBefore{
    {{SensorKind::aoa, 0}, {SensorKind::scan, 1}, {SensorKind::tdoa, 2}, {SensorKind::fdoa, 3}}};

// SPEC §15's addition: the code's low 3 bits beside the repeat, as before,
// and its high bits in the address word's top 9.
std::uint32_t documented_address(int uav, int repeat, std::uint32_t code) {
  return (code >> 3) << 23 | static_cast<std::uint32_t>(uav) << 13 | static_cast<std::uint32_t>(repeat) << 3 |
         (code & 7u);
}

struct Draws {
  double normal;
  double uniform;
};

// The draws at one address, by SPEC §15's conversions, with Random123 alone.
Draws documented_draws(std::uint64_t seed, std::uint32_t trial, int phase, int waypoint, std::uint32_t address) {
  using Philox = r123::Philox4x32;
  const Philox::ctr_type counter{
      {trial, 0x75617667u, static_cast<std::uint32_t>(phase) << 20 | static_cast<std::uint32_t>(waypoint), address}};
  const Philox::key_type key{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  const Philox::ctr_type out = Philox()(counter, key);
  const auto unit = [](std::uint32_t high, std::uint32_t low) {
    return static_cast<double>((static_cast<std::uint64_t>(high) << 32 | low) >> 11) * 0x1.0p-53;
  };
  const double u1 = 1.0 - unit(out.v[0], out.v[1]);
  const double u2 = unit(out.v[2], out.v[3]);
  return {std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2), unit(out.v[0], out.v[1])};
}

// Addresses at the edges of every field of the counter (SPEC §9's limits).
struct Epoch {
  std::uint64_t seed;
  std::uint32_t trial;
  int phase;
  int waypoint;
};
const std::vector<Epoch> kEpochs{{0, 0, 0, 0},
                                 {20261215, 7, 1, 249},
                                 {0x0123456789ABCDEF, 99999999, 999, 999999},
                                 {~std::uint64_t{0}, ~std::uint32_t{0}, 1023, (1 << 20) - 1}};
constexpr std::array kUavs{0, 1, 2, 17, 999, 1023};
constexpr std::array kRepeats{0, 1, 3, 42, 999, 1023};

// A stand-in for the kind list with a fifth and a sixth kind, added as a new
// kind is: rows of their own purposes after the table's, and rows of the
// kind list that name them. The first four rows are kSensorKindInfo's.
struct StandInKind {
  std::string_view name;
  NoisePurpose measurement;
  std::optional<NoisePurpose> repeat;
};
constexpr NoisePurpose kRssMeasurement{"rss measurement", 8, "a UAV's standardized received-power noise"};
constexpr NoisePurpose kPulseMeasurement{"pulse measurement", 9, "a UAV's standardized pulse-time noise"};
constexpr NoisePurpose kPulseTrainStart{"pulse train start", kNumNoisePurposeCodes - 1, "the train's phase"};

std::vector<StandInKind> six_kinds() {
  std::vector<StandInKind> kinds;
  for (const SensorKindInfo& kind : kSensorKindInfo)
    kinds.push_back({kind.name, kind.measurement_purpose, kind.repeat_purpose});
  kinds.push_back({"rss", kRssMeasurement, std::nullopt});
  kinds.push_back({"pulse", kPulseMeasurement, kPulseTrainStart});
  return kinds;
}

std::vector<NoisePurpose> purposes_of(const std::vector<StandInKind>& kinds) {
  std::vector<NoisePurpose> purposes;
  for (const StandInKind& kind : kinds) {
    purposes.push_back(kind.measurement);
    if (kind.repeat) purposes.push_back(*kind.repeat);
  }
  return purposes;
}

TEST(NoisePurposes, EveryKindsDrawsKeepTheCodesOfTheKindList) {
  for (const KindBefore& before : kKindsBefore) {
    SCOPED_TRACE(std::string(to_string(before.kind)));
    EXPECT_EQ(info(before.kind).measurement_purpose.code, before.index);
    EXPECT_EQ(info(before.kind).measurement_purpose.name, std::string(to_string(before.kind)) + " measurement");
  }
  EXPECT_EQ(info(SensorKind::scan).repeat_purpose, noise_purpose("scan beam start"));
  EXPECT_EQ(info(SensorKind::scan).repeat_purpose->code, 4u + 1u);
}

// The simulator draws a kind's per-repeat uniform where its model says it
// draws one (sensor_models.cpp); the kind's row must give it a purpose then,
// and only then.
TEST(NoisePurposes, AKindHasARepeatPurposeExactlyWhenItsModelDrawsPerRepeat) {
  for (const SensorKind kind : kSensorKinds) {
    visit_model(kind, [&](auto model) {
      EXPECT_EQ(decltype(model)::kDrawsPerRepeat, info(kind).repeat_purpose.has_value()) << to_string(kind);
    });
  }
}

// kNoiseDescription is the root attribute `noise` of every campaign file:
// it must state the codes the table gives, and a kind added to the table
// without it fails here.
TEST(NoisePurposes, TheFilesNoiseDescriptionStatesEveryKindsCode) {
  std::string codes;
  for (const SensorKindInfo& kind : kSensorKindInfo) {
    codes += (codes.empty() ? "(" : ", ") + std::string(kind.name) + " " + std::to_string(kind.measurement_purpose.code);
    if (kind.repeat_purpose) {
      EXPECT_EQ(kind.repeat_purpose->code, 4u + index_of(kind.kind)) << kind.name;
    }
  }
  codes += ") for a measurement and 4 + it for a per-repeat draw";
  EXPECT_NE(kNoiseDescription.find(codes), std::string_view::npos) << codes << "\nnot in\n" << kNoiseDescription;
}

TEST(NoisePurposes, ATableWithAFifthAndSixthKindStillHasDistinctCodes) {
  const std::vector<NoisePurpose> purposes = purposes_of(six_kinds());
  EXPECT_EQ(purposes.size(), kNoisePurposes.size() + 3);
  EXPECT_TRUE(noise_purposes_are_distinct(purposes));
  std::vector<NoisePurpose> reused = purposes;
  reused.push_back({"detection", 5, "a code taken twice"});
  EXPECT_FALSE(noise_purposes_are_distinct(reused));
  reused.back() = {"scan beam start", 10, "a name taken twice"};
  EXPECT_FALSE(noise_purposes_are_distinct(reused));
  reused.back() = {"beyond", kNumNoisePurposeCodes, "a code the address cannot hold"};
  EXPECT_FALSE(noise_purposes_are_distinct(reused));
}

// Every draw of the four kinds, at every purpose code they use, over a grid
// of trials, epochs, UAVs and repeats, is the draw of the address before
// purposes had names.
TEST(NoisePurposes, ASixthKindLeavesEveryExistingDrawWhereItWas) {
  const std::vector<StandInKind> kinds = six_kinds();
  for (const Epoch& e : kEpochs) {
    const EpochNoise epoch = TrialNoise(e.seed, e.trial).epoch(e.phase, e.waypoint);
    for (const int repeat : kRepeats) {
      for (const KindBefore& before : kKindsBefore) {
        SCOPED_TRACE(std::string(to_string(before.kind)) + " seed " + std::to_string(e.seed) + " trial " +
                     std::to_string(e.trial) + " repeat " + std::to_string(repeat));
        for (const int uav : kUavs) {
          const Draws old = documented_draws(e.seed, e.trial, e.phase, e.waypoint,
                                             static_cast<std::uint32_t>(uav) << 13 |
                                                 static_cast<std::uint32_t>(repeat) << 3 | before.index);
          EXPECT_EQ(epoch.measurement(before.kind, uav, repeat), old.normal);
          EXPECT_EQ(epoch.normal(kinds[before.index].measurement, uav, repeat), old.normal);
        }
        if (info(before.kind).repeat_purpose) {
          const Draws old = documented_draws(e.seed, e.trial, e.phase, e.waypoint,
                                             static_cast<std::uint32_t>(repeat) << 3 | (4 + before.index));
          EXPECT_EQ(epoch.repeat_uniform(before.kind, repeat), old.uniform);
        }
      }
    }
  }
}

// The new kinds' codes, 8 and above, are at the documented addresses, and
// no address of the six kinds' purposes is another's: every draw differs.
TEST(NoisePurposes, CodesAboveSevenHaveAddressesOfTheirOwn) {
  const std::vector<NoisePurpose> purposes = purposes_of(six_kinds());
  for (const Epoch& e : kEpochs) {
    const EpochNoise epoch = TrialNoise(e.seed, e.trial).epoch(e.phase, e.waypoint);
    std::set<double> uniforms;
    std::size_t draws = 0;
    for (const NoisePurpose& purpose : purposes) {
      for (const int uav : kUavs) {
        for (const int repeat : kRepeats) {
          const Draws documented = documented_draws(e.seed, e.trial, e.phase, e.waypoint,
                                                    documented_address(uav, repeat, purpose.code));
          EXPECT_EQ(epoch.normal(purpose, uav, repeat), documented.normal) << purpose.name;
          const double uniform = epoch.uniform(purpose, uav, repeat);
          EXPECT_EQ(uniform, documented.uniform) << purpose.name;
          uniforms.insert(uniform);
          ++draws;
        }
      }
    }
    EXPECT_EQ(uniforms.size(), draws) << "two purposes share an address at seed " << e.seed;
  }
}

}  // namespace
}  // namespace uavgeo
