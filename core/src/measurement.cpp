#include "uavgeo/core/measurement.hpp"

#include <cassert>

namespace uavgeo {

Eigen::MatrixXd difference_covariance(std::span<const double> sigmas) {
  const auto differences = static_cast<Eigen::Index>(sigmas.size()) - 1;
  assert(differences >= 1);
  const double reference_variance = sigmas[0] * sigmas[0];
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Constant(differences, differences, reference_variance);
  for (Eigen::Index j = 0; j < differences; ++j) {
    const double sigma = sigmas[static_cast<std::size_t>(j) + 1];
    covariance(j, j) += sigma * sigma;
  }
  return covariance;
}

}  // namespace uavgeo
