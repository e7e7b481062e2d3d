// What a trial's random draws are for (SPEC §15). Each draw's address ends in
// the code of its purpose, and a purpose's code is fixed by its name, in the
// one table below, never by a position in a list: a new sensor kind or error
// source is a new row with a new code, and every draw a stored campaign made
// keeps its address (SPEC Part III).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace uavgeo {

struct NoisePurpose {
  std::string_view name;
  std::uint32_t code;
  std::string_view draw;  // what is drawn at each address, for a reader of the code and the docs
  friend constexpr bool operator==(const NoisePurpose&, const NoisePurpose&) = default;
};

// The codes an address holds (random.cpp: the low 3 bits beside the repeat,
// as before codes had names, and the high 9 in the address word's top bits).
inline constexpr std::uint32_t kNumNoisePurposeCodes = 1u << 12;

// Never change or reuse a code a campaign has drawn. The four measurements
// have their kinds' list indices and the scan beam start 4 + scan's, the
// codes they had when the address was computed from the kind list; 4, 6 and
// 7 were never drawn (only scan draws per repeat). A new purpose takes the
// next free code above the highest.
inline constexpr std::array kNoisePurposes{
    NoisePurpose{"aoa measurement", 0, "a UAV's standardized bearing noise, a unit normal"},
    NoisePurpose{"scan measurement", 1, "a UAV's standardized time-of-intercept noise, a unit normal"},
    NoisePurpose{"tdoa measurement", 2, "a UAV's standardized time-of-arrival noise, a unit normal"},
    NoisePurpose{"fdoa measurement", 3, "a UAV's standardized Doppler shift noise, a unit normal"},
    NoisePurpose{"scan beam start", 5, "the beam's angle at the repeat's start, uniform, one for all UAVs (at UAV 0)"},
};

// Whether every name and every code of `purposes` is its own and every code
// fits the address: what makes two purposes' draws independent.
constexpr bool noise_purposes_are_distinct(std::span<const NoisePurpose> purposes) {
  for (std::size_t i = 0; i < purposes.size(); ++i) {
    if (purposes[i].code >= kNumNoisePurposeCodes) return false;
    for (std::size_t j = 0; j < i; ++j)
      if (purposes[i].name == purposes[j].name || purposes[i].code == purposes[j].code) return false;
  }
  return true;
}
static_assert(noise_purposes_are_distinct(kNoisePurposes));

// The purpose named `name`; a name not in the table does not compile.
consteval NoisePurpose noise_purpose(std::string_view name) {
  for (const NoisePurpose& purpose : kNoisePurposes)
    if (purpose.name == name) return purpose;
  throw "no noise purpose of that name in kNoisePurposes";
}

}  // namespace uavgeo
