#include "uavgeo/core/random.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include <Random123/philox.h>

#include "uavgeo/core/geometry.hpp"

namespace uavgeo {
namespace {

using Philox = r123::Philox4x32;  // Philox4x32_R<10>

// The counter's four words: trial, a tag that keeps this domain apart from
// any other use of a campaign's seed, phase and waypoint, then UAV, repeat
// and purpose. Their widths hold every value the config admits (SPEC §9:
// at most 1000 emitters, 10^6 waypoints a phase, 1000 UAVs, 1000 repeats).
// The purpose's code has its low 3 bits below the repeat, where the codes
// 0-7 of the first purposes have always been, and its high bits in the
// word's top bits, which were 0: codes 0-7 keep their addresses.
constexpr std::uint32_t kNoiseDomain = 0x75617667;  // "uavg"
constexpr int kWaypointBits = 20;
constexpr int kPhaseBits = 10;
constexpr int kRepeatBits = 10;
constexpr int kPurposeLowBits = 3;
constexpr int kUavBits = 10;
constexpr int kPurposeHighShift = kUavBits + kRepeatBits + kPurposeLowBits;
static_assert(kWaypointBits + kPhaseBits <= 32);
static_assert(kNumNoisePurposeCodes == std::uint64_t{1} << (kPurposeLowBits + 32 - kPurposeHighShift),
              "every code fills the address word, and no more");

template <int Bits>
bool fits(int value) {
  return value >= 0 && value < (1 << Bits);
}

// The top 53 bits as a double in [0, 1).
double unit_interval(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace

TrialNoise::TrialNoise(std::uint64_t campaign_seed, std::uint64_t trial)
    : seed_(campaign_seed), trial_(static_cast<std::uint32_t>(trial)) {
  assert(trial <= std::numeric_limits<std::uint32_t>::max());  // --trials is at most 10^8
}

EpochNoise TrialNoise::epoch(int phase, int waypoint_in_phase) const { return EpochNoise(*this, phase, waypoint_in_phase); }

EpochNoise::EpochNoise(const TrialNoise& trial, int phase, int waypoint_in_phase)
    : seed_(trial.seed_),
      trial_(trial.trial_),
      epoch_(static_cast<std::uint32_t>(phase) << kWaypointBits | static_cast<std::uint32_t>(waypoint_in_phase)) {
  assert(fits<kPhaseBits>(phase) && fits<kWaypointBits>(waypoint_in_phase));
}

EpochNoise::Bits EpochNoise::bits(int uav, int repeat, std::uint32_t purpose_code) const {
  assert(fits<kUavBits>(uav) && fits<kRepeatBits>(repeat) && purpose_code < kNumNoisePurposeCodes);
  const std::uint32_t address = (purpose_code >> kPurposeLowBits) << kPurposeHighShift |
                                static_cast<std::uint32_t>(uav) << (kRepeatBits + kPurposeLowBits) |
                                static_cast<std::uint32_t>(repeat) << kPurposeLowBits |
                                (purpose_code & ((1u << kPurposeLowBits) - 1));
  const Philox::ctr_type counter{{trial_, kNoiseDomain, epoch_, address}};
  const Philox::key_type key{{static_cast<std::uint32_t>(seed_), static_cast<std::uint32_t>(seed_ >> 32)}};
  const Philox::ctr_type out = Philox()(counter, key);
  return {static_cast<std::uint64_t>(out.v[0]) << 32 | out.v[1], static_cast<std::uint64_t>(out.v[2]) << 32 | out.v[3]};
}

// Box–Muller's cosine branch: one normal from one address, with no rejection
// loop, so that every draw costs one Philox block. u₁ is taken in (0, 1] so
// that log u₁ is finite.
double EpochNoise::normal(NoisePurpose purpose, int uav, int repeat) const {
  const Bits random = bits(uav, repeat, purpose.code);
  const double u1 = 1.0 - unit_interval(random.first);
  const double u2 = unit_interval(random.second);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

double EpochNoise::uniform(NoisePurpose purpose, int uav, int repeat) const {
  return unit_interval(bits(uav, repeat, purpose.code).first);
}

double EpochNoise::measurement(SensorKind kind, int uav, int repeat) const {
  return normal(info(kind).measurement_purpose, uav, repeat);
}

double EpochNoise::repeat_uniform(SensorKind kind, int repeat) const {
  assert(info(kind).repeat_purpose);
  return uniform(*info(kind).repeat_purpose, 0, repeat);
}

}  // namespace uavgeo
