// The noise of one Monte Carlo trial (SPEC §8, §15). Every draw is a pure
// function of (campaign seed, trial, phase, waypoint in phase, UAV, repeat,
// purpose): Random123's Philox4x32-10, a counter-based generator, keyed by
// the seed and fed that address as its counter; the purpose is a code fixed
// by its name (noise_purpose.hpp), a sensor kind's measurement, say.
// Nothing is drawn in sequence, so
//   - a campaign is bit-identical at any thread or rank count and in any
//     completion order, and trial n can be run alone (a resume, a shard);
//   - adding or removing a sensor kind, a UAV after the last or a later
//     emitter leaves every other draw as it was, and campaigns of one seed
//     that differ in sensors, planner or β share their standardized noise
//     wherever both draw it (common random numbers).
//
// Philox is specified bit for bit by its authors (Salmon et al., SC 2011);
// the conversions to uniform and normal deviates are this file's, so that no
// library's distribution, which may differ between versions, enters the
// numbers. The only libm calls are log, sqrt and cos in the normal deviate;
// glibc's are deterministic for a given build and within an ulp.
#pragma once

#include <cstdint>
#include <string_view>

#include "uavgeo/core/noise_purpose.hpp"
#include "uavgeo/core/sensor_kind.hpp"

namespace uavgeo {

// What a campaign file says of its noise (root attribute `noise`).
inline constexpr std::string_view kNoiseDescription =
    "Philox4x32-10 keyed by the seed, counter (trial, 0x75617667, phase << 20 | waypoint_in_phase, "
    "uav << 13 | repeat << 3 | purpose), purpose the sensor kind's index (aoa 0, scan 1, tdoa 2, fdoa 3) for a "
    "measurement and 4 + it for a per-repeat draw; normal = sqrt(-2 log(1 - u1)) cos(2 pi u2) from the two "
    "53-bit uniforms of the block (SPEC 15)";

class EpochNoise;

class TrialNoise {
 public:
  TrialNoise(std::uint64_t campaign_seed, std::uint64_t trial);

  // The draws of waypoint `waypoint_in_phase` of phase `phase`.
  EpochNoise epoch(int phase, int waypoint_in_phase) const;

  std::uint64_t seed() const { return seed_; }
  std::uint64_t trial() const { return trial_; }

 private:
  friend class EpochNoise;
  std::uint64_t seed_;
  std::uint32_t trial_;
};

class EpochNoise {
 public:
  // The draws of `purpose` (noise_purpose.hpp) for UAV `uav` in repeat
  // `repeat`: a unit normal, or a uniform on [0, 1), from the same bits.
  double normal(NoisePurpose purpose, int uav, int repeat) const;
  double uniform(NoisePurpose purpose, int uav, int repeat) const;

  // The standardized noise of `kind`'s measurement by UAV `uav` in repeat
  // `repeat`: a unit normal, which the model scales by its σ(d) (SPEC §15).
  double measurement(SensorKind kind, int uav, int repeat) const;

  // Uniform on [0, 1): the draw of a kind that has a repeat purpose (the
  // scan beam's start angle), shared by every UAV of repeat `repeat`.
  double repeat_uniform(SensorKind kind, int repeat) const;

 private:
  friend class TrialNoise;
  EpochNoise(const TrialNoise& trial, int phase, int waypoint_in_phase);
  // The 128 random bits at one address; the purpose's code tells the draws
  // of one (UAV, repeat) apart.
  struct Bits {
    std::uint64_t first;
    std::uint64_t second;
  };
  Bits bits(int uav, int repeat, std::uint32_t purpose_code) const;

  std::uint64_t seed_;
  std::uint32_t trial_;
  std::uint32_t epoch_;  // phase and waypoint in phase
};

}  // namespace uavgeo
