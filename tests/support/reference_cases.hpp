// Readers for the golden cases in tests/data/*.json (see REFERENCE.md) and
// Eigen-aware comparisons shared by the test suites.
#pragma once

#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensor_models.hpp"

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
      const std::optional<SensorKind> kind = sensor_kind_from_string(s);
      if (!kind) throw std::runtime_error("unknown sensor " + s);
      set.add(*kind);
    }
    layout.push_back(set);
  }
  return layout;
}

// The case's `noise` block uses the config schema's keys (SPEC §9); a kind
// without its section keeps the paper's default.
inline SensorParameters to_parameters(const nlohmann::json& noise) {
  SensorParameters parameters;
  for (const SensorKindInfo& kind : kSensorKindInfo) {
    if (!noise.contains(kind.name)) continue;
    const auto& section = noise.at(kind.name);
    parameters.of(kind.kind) = {.sigma_ref = section.at(kind.sigma_key).get<double>() * kind.sigma_to_internal,
                                .reference_range = section.at("reference_range").get<double>(),
                                .range_exponent = section.at("range_exponent").get<double>()};
  }
  const auto& beam = noise.at("emitter_scan");
  parameters.omega = kTwoPi / beam.at("period_s").get<double>();
  parameters.beam_sign = beam.at("direction").get<std::string>() == "ccw" ? 1.0 : -1.0;
  if (noise.contains("emitter_carrier_hz")) parameters.carrier_hz = noise.at("emitter_carrier_hz").get<double>();
  return parameters;
}

// The sensors of a case with `sensors` and `noise`, one repeat per epoch.
inline SensorSuite to_suite(const nlohmann::json& c) {
  return SensorSuite(to_layout(c.at("sensors")), to_parameters(c.at("noise")), 1);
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
