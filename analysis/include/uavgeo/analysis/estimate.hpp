// A statistic over trials with its uncertainty: what every interval of
// `summary`, `compare` and studies is (SPEC §16).
#pragma once

#include <vector>

namespace uavgeo {

inline constexpr double kNormalQuantile975 = 1.959963984540054;  // Φ⁻¹(0.975)

// Which way a metric is better, for a ranking of campaigns (ranking.hpp).
enum class Better { lower, higher };

// A mean with its standard error and 95 % interval; NaN where no trial (or,
// for the error and interval, fewer than two) counts.
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;
  double low = 0.0;
  double high = 0.0;
};

// Mean, standard error and mean ± 1.96 SE of the finite values.
Estimate mean_estimate(const std::vector<double>& values);

}  // namespace uavgeo
