// A sequential random source for test inputs (geometries, synthetic
// records), seeded by two numbers. The missions' own noise is the
// counter-based TrialNoise of core/random.hpp; tests that draw measurements
// use that.
#pragma once

#include <cstdint>
#include <random>

namespace uavgeo::testing {

class TestRandom {
 public:
  TestRandom(std::uint64_t seed, std::uint64_t index) : engine_(seeded(seed, index)) {}

  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() { return normal_(engine_); }

 private:
  static std::mt19937_64 seeded(std::uint64_t seed, std::uint64_t index) {
    std::seed_seq seeds{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                        static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
    return std::mt19937_64(seeds);
  }

  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_;
};

}  // namespace uavgeo::testing
