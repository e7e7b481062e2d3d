// Readers for the golden cases in tests/data/*.json (see REFERENCE.md) and
// Eigen-aware comparisons shared by the test suites.
#pragma once

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"

namespace uavgeo::testing {

inline nlohmann::json load_reference(const std::string& file_name) {
  const std::string path = std::string(UAVGEO_TEST_DATA_DIR) + "/" + file_name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

inline Vec2 to_vec2(const nlohmann::json& xy) { return Vec2(xy.at(0).get<double>(), xy.at(1).get<double>()); }

inline std::vector<Vec2> to_positions(const nlohmann::json& list) {
  std::vector<Vec2> positions;
  for (const auto& xy : list) positions.push_back(to_vec2(xy));
  return positions;
}

inline Mat2 to_mat2(const nlohmann::json& rows) {
  Mat2 m;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) m(r, c) = rows.at(r).at(c).get<double>();
  return m;
}

inline std::vector<SensorSet> to_layout(const nlohmann::json& sensors) {
  std::vector<SensorSet> layout;
  for (const auto& uav : sensors) {
    SensorSet set;
    for (const auto& name : uav) {
      const auto s = name.get<std::string>();
      if (s == "aoa") set.aoa = true;
      else if (s == "scan") set.scan = true;
      else throw std::runtime_error("unknown sensor " + s);
    }
    layout.push_back(set);
  }
  return layout;
}

// The case's `noise` block uses the config schema's keys (SPEC §9).
inline SensorNoise to_noise(const nlohmann::json& noise) {
  const auto& aoa = noise.at("aoa");
  const auto& scan = noise.at("scan");
  const auto& beam = noise.at("emitter_scan");
  return SensorNoise{
      .aoa = {.sigma_ref = deg_to_rad(aoa.at("sigma_deg").get<double>()),
              .reference_range = aoa.at("reference_range").get<double>(),
              .range_exponent = aoa.at("range_exponent").get<double>()},
      .scan = {.sigma_ref = scan.at("sigma_s").get<double>(),
               .reference_range = scan.at("reference_range").get<double>(),
               .range_exponent = scan.at("range_exponent").get<double>()},
      .omega = kTwoPi / beam.at("period_s").get<double>(),
      .beam_sign = beam.at("direction").get<std::string>() == "ccw" ? 1.0 : -1.0};
}

// Relative comparison scaled by the matrix's norm, printing both sides.
template <typename A, typename B>
::testing::AssertionResult matrices_near(const A& actual, const B& expected, double relative_tolerance) {
  const double scale = std::max(expected.norm(), 1e-300);
  const double error = (actual - expected).norm();
  if (error <= relative_tolerance * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "relative error " << error / scale << " > " << relative_tolerance
                                       << "\nactual:\n" << actual << "\nexpected:\n" << expected
                                       << "\ndifference:\n" << (actual - expected);
}

}  // namespace uavgeo::testing
