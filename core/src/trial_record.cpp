#include "uavgeo/core/trial_record.hpp"

#include <limits>

namespace uavgeo {

void TrialRecord::resize(const TrialSizes& sizes) {
  num_epochs = static_cast<int>(sizes.epochs);
  num_uavs = static_cast<int>(sizes.uavs);
  repeats = static_cast<int>(sizes.repeats);
  slots = static_cast<int>(sizes.slots);
  phases = static_cast<int>(sizes.phases);
  threats = static_cast<int>(sizes.threats);
  for (const TrialField& field : kTrialFields) field.resize(*this, static_cast<std::size_t>(field.row_values(sizes)));
}

std::uint64_t trial_record_bytes(const TrialSizes& sizes) {
  // In double: 1000 UAVs × 1000 repeats × 10^9 epochs is near 2^64 bytes, and
  // a saturated answer is as good as an exact one for the caps it is held to.
  double bytes = 0.0;
  for (const TrialField& field : kTrialFields) {
    double values = 1.0;
    for (const TrialDim dim : field.row_dims()) values *= static_cast<double>(sizes.extent(dim));
    bytes += values * static_cast<double>(size_of(field.element));
  }
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  return bytes >= static_cast<double>(kMax) ? kMax : static_cast<std::uint64_t>(bytes);
}

}  // namespace uavgeo
