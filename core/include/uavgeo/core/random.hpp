// The random stream of one Monte Carlo trial (SPEC §8). Trial n's stream is a
// function of (campaign seed, n) only, so a campaign is bit-identical at any
// thread or rank count and in any completion order.
//
// Everything here is fully specified by the C++ standard or by this file:
// std::seed_seq and std::mt19937_64 are defined bit for bit by [rand], while
// std::uniform_real_distribution and std::normal_distribution differ between
// standard libraries, so the conversions to uniform and normal deviates are
// written out here. The only libm calls are log and sqrt in the normal
// deviate; sqrt is exact and glibc's log is within one ulp.
#pragma once

#include <cstdint>
#include <random>

namespace uavgeo {

class RandomStream {
 public:
  // Domain tag so that streams of other purposes seeded from the same pair
  // never coincide with a trial's.
  static constexpr std::uint32_t kTrialStreamTag = 0x75617667;  // "uavg"

  static RandomStream for_trial(std::uint64_t campaign_seed, std::uint64_t trial_index);

  // Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Standard normal deviate by Marsaglia's polar method; the second deviate
  // of each pair is kept for the next call.
  double normal();

 private:
  explicit RandomStream(std::seed_seq& seeds) : engine_(seeds) {}
  std::mt19937_64 engine_;
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace uavgeo
