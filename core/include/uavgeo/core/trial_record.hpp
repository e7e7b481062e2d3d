// One trial's record and the table that describes it. kTrialFields is the one
// description of the per-trial data: the record's sizes, the bytes a campaign
// file stores and reads back, the MPI messages' sizes, and the names and units
// of the /trials datasets and of their dimensions (SPEC §11, §17) all follow
// from it, so that a field added here is added everywhere.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <vector>

#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/geometry.hpp"

namespace uavgeo {

// The dimensions of a trial's row, by their SPEC §17 names; the meaning
// is the dimension scale's long_name in a campaign file.
// phase and threat index the mission metrics (SPEC §11 format 8).
enum class TrialDim : std::uint8_t { position_epoch, epoch, uav, repeat, slot, axis, axis_col, phase, threat };
inline constexpr EnumNames<TrialDim, 9> kTrialDimNames{{
    {TrialDim::position_epoch, "position_epoch", "waypoint index of s(0) ... s(K): s(k) is where epoch k measures"},
    {TrialDim::epoch, "epoch", "epoch (waypoint update) index k over all phases"},
    {TrialDim::uav, "uav", "UAV index, in config order"},
    {TrialDim::repeat, "repeat", "measurement index within a waypoint (measurements_per_waypoint)"},
    {TrialDim::slot, "slot", "measurement slot: one per sensor kind present, named by the attribute slots"},
    {TrialDim::axis, "axis", "coordinate: 0 x (east), 1 y (north)"},
    {TrialDim::axis_col, "axis_col", "second index of a 2x2 matrix: 0 x, 1 y"},
    {TrialDim::phase, "phase", "phase index e: the epochs that measure emitter e (SPEC 7)"},
    {TrialDim::threat, "threat", "threat index, in config order"},
}};
static_assert(names_are_distinct(kTrialDimNames));
constexpr std::string_view to_string(TrialDim dim) { return name_of(kTrialDimNames, dim); }

// K, U, M, S, E, T of one mission; 64-bit so that a config's sizes can be judged
// before they are known to be small.
struct TrialSizes {
  std::int64_t epochs = 0;   // K
  std::int64_t uavs = 0;     // U
  std::int64_t repeats = 0;  // M, measurements per waypoint
  std::int64_t slots = 0;    // S, measurement slots
  std::int64_t phases = 0;   // E, one per emitter
  std::int64_t threats = 0;  // T

  constexpr std::int64_t extent(TrialDim dim) const {
    switch (dim) {
      case TrialDim::position_epoch:
        return epochs + 1;
      case TrialDim::epoch:
        return epochs;
      case TrialDim::uav:
        return uavs;
      case TrialDim::repeat:
        return repeats;
      case TrialDim::slot:
        return slots;
      case TrialDim::axis:
      case TrialDim::axis_col:
        return 2;
      case TrialDim::phase:
        return phases;
      case TrialDim::threat:
        return threats;
    }
    return 0;
  }
};

enum class ElementType : std::uint8_t { float64, int8, int32, uint8 };
constexpr std::size_t size_of(ElementType type) {
  switch (type) {
    case ElementType::float64:
      return sizeof(double);
    case ElementType::int32:
      return sizeof(std::int32_t);
    case ElementType::int8:
    case ElementType::uint8:
      return 1;
  }
  return 1;
}

// One trial's rows of the /trials/* datasets of SPEC §11 (row-major, last
// index fastest), sized by kTrialFields.
struct TrialRecord {
  int num_epochs = 0;  // K
  int num_uavs = 0;    // U
  int repeats = 0;     // M, measurements per waypoint
  int slots = 0;       // S, measurement slots (SensorSuite::slots())
  int phases = 0;      // E
  int threats = 0;     // T
  std::vector<Vec2> uav_positions;                 // [(K+1)·U]: s(0)…s(K)
  std::vector<Vec2> estimates;                     // [K] p̂(k), NaN where none
  std::vector<Mat2> crlb;                          // [K] CRLB(k) at the truth
  // [K] the estimator's own covariance of p̂(k) (SPEC §16): the inverse of the
  // phase's cumulative FIM through epoch k at p̂(k), weights at p̂(k); NaN
  // where there is no estimate or that FIM is singular.
  std::vector<Mat2> covariance;
  std::vector<double> measurements;                // [K·M·U·S] as EpochMeasurementsView
  std::vector<std::int8_t> estimator_status;       // [K] EstimatorStatus
  std::vector<std::int32_t> estimator_iterations;  // [K]
  std::vector<std::uint8_t> projected;             // [K·U] PlannerFlag bits of UAV i's move planning from epoch k
  // The mission metrics of each phase (mission_metrics.hpp), from the true
  // positions above: what a --store summary file keeps of the trajectories.
  std::vector<double> min_threat_clearance;          // [E·T] m
  std::vector<double> min_uav_separation;            // [E] m, +inf for one UAV
  std::vector<std::int32_t> waypoints_to_min_range;  // [E] 0-based, kNeverReachedMinRange if never
  std::vector<double> final_gaps;                    // [E·U] deg, ascending
  std::vector<std::int8_t> estimator_termination;    // [K] EstimatorTermination

  void resize(const TrialSizes& sizes);
  TrialSizes sizes() const { return {num_epochs, num_uavs, repeats, slots, phases, threats}; }
  const Vec2& position(int epoch, int uav) const { return uav_positions[static_cast<std::size_t>(epoch) * num_uavs + uav]; }
};

// One field of the record: a /trials dataset's row. The accessors see the
// record's vector as the row's values in file order.
struct TrialField {
  std::string_view name;  // of the dataset, /trials/<name>
  ElementType element;
  std::array<TrialDim, 4> dims;  // of the row, the first `rank`
  std::size_t rank;
  std::string_view units;      // UDUNITS; a field over `slot` has its slots' units (the attribute slot_units)
  std::string_view long_name;  // its meaning, for the attribute long_name
  // Sizes the record's vector to `values` elements of `element`.
  void (*resize)(TrialRecord& record, std::size_t values);
  // The row's bytes; `scratch` holds them where the record lays them out
  // otherwise (a 2x2 matrix is column-major in Eigen, row-major in the file).
  std::span<const std::byte> (*row)(const TrialRecord& record, std::vector<double>& scratch);
  // Sets the record's vector from a row's bytes (of the vector's size).
  void (*assign)(TrialRecord& record, std::span<const std::byte> row);

  std::span<const TrialDim> row_dims() const { return {dims.data(), rank}; }
  std::int64_t row_values(const TrialSizes& sizes) const {
    std::int64_t values = 1;
    for (const TrialDim dim : row_dims()) values *= sizes.extent(dim);
    return values;
  }
  std::size_t row_bytes(const TrialSizes& sizes) const {
    return static_cast<std::size_t>(row_values(sizes)) * size_of(element);
  }
};

// A campaign file stores each 2x2 matrix row-major, as a reader in any
// language expects; Eigen's are column-major.
inline void matrices_to_row_major(std::span<const Mat2> matrices, std::vector<double>& out) {
  out.resize(4 * matrices.size());
  for (std::size_t k = 0; k < matrices.size(); ++k) {
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) out[4 * k + static_cast<std::size_t>(2 * r + c)] = matrices[k](r, c);
    }
  }
}
inline void matrices_from_row_major(std::span<const double> values, std::vector<Mat2>& out) {
  out.resize(values.size() / 4);
  for (std::size_t k = 0; k < out.size(); ++k) {
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) out[k](r, c) = values[4 * k + static_cast<std::size_t>(2 * r + c)];
    }
  }
}

// waypoints_to_min_range of a phase in which the UAVs never reach d_min.
inline constexpr std::int32_t kNeverReachedMinRange = -1;

namespace trial_field_detail {

// Values of the row per element of the vector: 2 for a Vec2, 4 for a Mat2.
template <typename T>
constexpr std::size_t scalars_in() {
  if constexpr (std::is_arithmetic_v<T>) {
    return 1;
  } else {
    return sizeof(T) / sizeof(typename T::Scalar);
  }
}

inline void require_row_size(std::size_t have, std::size_t want) {
  if (have != want) throw std::logic_error("a trial row's size is not the record's");
}

template <auto kMember>
void resize(TrialRecord& record, std::size_t values) {
  auto& field = record.*kMember;
  field.resize(values / scalars_in<typename std::remove_reference_t<decltype(field)>::value_type>());
}
template <auto kMember>
std::span<const std::byte> row(const TrialRecord& record, std::vector<double>&) {
  return std::as_bytes(std::span(record.*kMember));
}
template <auto kMember>
void assign(TrialRecord& record, std::span<const std::byte> bytes) {
  const std::span<std::byte> into = std::as_writable_bytes(std::span(record.*kMember));
  require_row_size(bytes.size(), into.size());
  // An empty row (a mission without threats) has no buffer: memcpy's null pointers are undefined even for 0 bytes.
  if (!bytes.empty()) std::memcpy(into.data(), bytes.data(), bytes.size());
}
template <std::vector<Mat2> TrialRecord::*kMember>
std::span<const std::byte> matrix_row(const TrialRecord& record, std::vector<double>& scratch) {
  matrices_to_row_major(record.*kMember, scratch);
  return std::as_bytes(std::span<const double>(scratch));
}
template <std::vector<Mat2> TrialRecord::*kMember>
void matrix_assign(TrialRecord& record, std::span<const std::byte> bytes) {
  std::vector<Mat2>& matrices = record.*kMember;
  require_row_size(bytes.size(), matrices.size() * sizeof(Mat2));
  std::vector<double> values(4 * matrices.size());
  std::memcpy(values.data(), bytes.data(), bytes.size());
  matrices_from_row_major(values, matrices);
}

}  // namespace trial_field_detail

// The fields in file order (SPEC §11), indexed by TrialFieldId.
enum TrialFieldId : std::size_t {
  kUavPositions,
  kMeasurements,
  kProjected,
  kEstimate,
  kCrlb,
  kCovariance,
  kEstimatorStatus,
  kEstimatorIterations,
  kMinThreatClearance,
  kMinUavSeparation,
  kWaypointsToMinRange,
  kFinalGaps,
  kEstimatorTermination,
  kTrialFieldCount
};

namespace trial_field_detail {
using enum TrialDim;
template <auto kMember>
constexpr TrialField field(std::string_view name, ElementType element, std::array<TrialDim, 4> dims, std::size_t rank,
                           std::string_view units, std::string_view long_name) {
  return {name, element, dims, rank, units, long_name, resize<kMember>, row<kMember>, assign<kMember>};
}
template <std::vector<Mat2> TrialRecord::*kMember>
constexpr TrialField matrix_field(std::string_view name, std::string_view long_name) {
  return {name, ElementType::float64, {epoch, axis, axis_col}, 3, "m^2", long_name, resize<kMember>,
          matrix_row<kMember>, matrix_assign<kMember>};
}
}  // namespace trial_field_detail

inline constexpr std::array<TrialField, kTrialFieldCount> kTrialFields = [] {
  using namespace trial_field_detail;
  using enum TrialDim;
  return std::array<TrialField, kTrialFieldCount>{{
      field<&TrialRecord::uav_positions>("uav_positions", ElementType::float64, {position_epoch, uav, axis}, 3, "m",
                                         "UAV positions s(0) ... s(K): s(k) is where epoch k measures"),
      field<&TrialRecord::measurements>(
          "measurements", ElementType::float64, {epoch, repeat, uav, slot}, 4, "",
          "measured values of epoch k, measurement m, UAV i, slot: the AOA bearing, the scan beam's bearing at the "
          "intercept, the TDOA arrival time, the FDOA frequency (SPEC 11, 13); NaN where the UAV lacks that sensor"),
      field<&TrialRecord::projected>("projected", ElementType::uint8, {epoch, uav}, 2, "1",
                                     "hard constraints that changed UAV i's move planned from epoch k (bit field)"),
      field<&TrialRecord::estimates>("estimate", ElementType::float64, {epoch, axis}, 2, "m",
                                     "estimated emitter position after epoch k; NaN where there is none"),
      matrix_field<&TrialRecord::crlb>("crlb", "Cramer-Rao lower bound CRLB(k) of the phase's epochs through k, at "
                                               "the true emitter"),
      matrix_field<&TrialRecord::covariance>(
          "covariance", "the estimator's own covariance of its estimate after epoch k: the inverse FIM at the "
                        "estimate (SPEC 16); NaN where there is no estimate or that FIM is singular"),
      field<&TrialRecord::estimator_status>("estimator_status", ElementType::int8, {epoch}, 1, "1",
                                            "estimator status code of epoch k (codes in the attributes)"),
      field<&TrialRecord::estimator_iterations>("estimator_iterations", ElementType::int32, {epoch}, 1, "1",
                                                "solver iterations spent on epoch k"),
      field<&TrialRecord::min_threat_clearance>(
          "min_threat_clearance", ElementType::float64, {phase, threat}, 2, "m",
          "smallest distance of any UAV to the threat over s(first) ... s(last + 1) of the phase"),
      field<&TrialRecord::min_uav_separation>(
          "min_uav_separation", ElementType::float64, {phase}, 1, "m",
          "smallest distance between two UAVs over s(first) ... s(last + 1) of the phase; inf for one UAV"),
      field<&TrialRecord::waypoints_to_min_range>(
          "waypoints_to_min_range", ElementType::int32, {phase}, 1, "1",
          "first waypoint of the phase (0-based) at which every UAV is within one step of the d_min circle "
          "about the true emitter; -1 if none is (or the trial has not run)"),
      field<&TrialRecord::final_gaps>("final_gaps", ElementType::float64, {phase, uav}, 2, "degree",
                                      "angular gaps between neighbouring UAVs about the true emitter at the "
                                      "phase's end, ascending; they sum to 360"),
      field<&TrialRecord::estimator_termination>(
          "estimator_termination", ElementType::int8, {epoch}, 1, "1",
          "why the estimator's solve of epoch k ended, finer than estimator_status (codes in the attributes)"),
  }};
}();

// Bytes of a record of `sizes`, saturating instead of overflowing, so that it
// can judge sizes before they are known to be small.
std::uint64_t trial_record_bytes(const TrialSizes& sizes);

}  // namespace uavgeo
