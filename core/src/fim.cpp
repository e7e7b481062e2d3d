#include "uavgeo/core/fim.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace uavgeo {

bool is_singular_fim(const Mat2& fim) {
  const double scale = 0.5 * fim.trace();
  const double det = fim.determinant();
  return !(std::isfinite(det) && scale > 0.0 && det > 1e-12 * scale * scale);
}

Mat2 crlb_from_fim(const Mat2& fim) {
  if (is_singular_fim(fim)) return Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
  return fim.inverse();
}

double error_ellipse_area(const Mat2& fim) {
  if (is_singular_fim(fim)) return std::numeric_limits<double>::infinity();
  return kPi / std::sqrt(fim.determinant());
}

}  // namespace uavgeo
