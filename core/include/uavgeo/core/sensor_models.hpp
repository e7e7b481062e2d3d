// The sensor models as one list (SPEC §13). Every kind is one model
// (sensors/<kind>.hpp) that owns its raw measurement h_i(p), its Jacobian,
// its noise scale and its simulator draw; kSensorKindInfo (sensor_kind.hpp)
// holds its config and file facts. The FIM (fim.hpp), the simulator, the
// planner and the estimator loop over SensorModels, so a new kind is one
// model file, one entry here and in kSensorKindInfo, and its test data.
#pragma once

#include <cstddef>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/kind_list.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensors/aoa.hpp"
#include "uavgeo/core/sensors/fdoa.hpp"
#include "uavgeo/core/sensors/parameters.hpp"
#include "uavgeo/core/sensors/scan.hpp"
#include "uavgeo/core/sensors/tdoa.hpp"

namespace uavgeo {

using SensorModels = std::tuple<AoaModel, ScanModel, TdoaModel, FdoaModel>;

static_assert(lists_every_kind_in_order<SensorModels>(kSensorKinds),
              "SensorModels lists one model per SensorKind, in kSensorKinds order");

// f(Model{}) for every model, in list order.
template <typename F>
void for_each_model(F&& f) {
  std::apply([&](auto... model) { (f(model), ...); }, SensorModels{});
}

// f(Model{}) for the model of `kind`.
template <typename F>
decltype(auto) visit_model(SensorKind kind, F&& f) {
  return visit_kind<SensorModels>(kind, std::forward<F>(f));
}

// The sensors of a mission: which UAV carries what, every kind's parameters
// and how many times an epoch repeats each measurement. What the simulator,
// the FIM, the planner and the estimator share.
class SensorSuite {
 public:
  SensorSuite() : SensorSuite({}, {}, 1) {}  // no UAVs
  SensorSuite(std::vector<SensorSet> layout, SensorParameters parameters, int repeats);
  static SensorSuite from_config(const MissionConfig& config);

  const std::vector<SensorSet>& layout() const { return layout_; }
  const SensorParameters& parameters() const { return parameters_; }
  int repeats() const { return repeats_; }
  int num_uavs() const { return static_cast<int>(layout_.size()); }

  // The UAVs carrying `kind`, in index order (for a difference kind the first
  // is the reference). Empty for a difference kind on fewer than two UAVs,
  // which measures nothing.
  std::span<const int> uavs_with(SensorKind kind) const { return uavs_with_[index_of(kind)]; }
  bool measures(SensorKind kind) const { return !uavs_with(kind).empty(); }

  // The kinds some UAV carries, in list order: the measurement slots of an
  // epoch (SPEC §13), and that kind's slot, or −1.
  std::span<const SensorKind> slots() const { return slots_; }
  int slot_of(SensorKind kind) const { return slot_of_[index_of(kind)]; }
  int num_slots() const { return static_cast<int>(slots_.size()); }

  // Scalar measurements per epoch and repeat that carry information:
  // #aoa + Σ over difference kinds of (#UAVs of that kind − 1) (SPEC §13).
  int independent_measurements() const;
  // Whether the velocities matter (some measured kind's model reads them).
  bool needs_velocities() const { return needs_velocities_; }
  // Whether every measured kind's parameters are usable (finite, positive rates).
  bool valid_parameters() const;

 private:
  std::vector<SensorSet> layout_;
  SensorParameters parameters_;
  int repeats_;
  std::array<std::vector<int>, kNumSensorKinds> uavs_with_;
  std::vector<SensorKind> slots_;
  std::array<int, kNumSensorKinds> slot_of_{};
  bool needs_velocities_ = false;  // asked per epoch by the estimator: fixed at construction
};

// The velocity of each UAV at epoch k (SPEC §13): `speed` along its last move
// s(k) − s(k−1), or the previous velocity if it did not move; at k = 0,
// `speed` along heading_deg.
Vec2 initial_velocity(const UavConfig& uav, double speed);
// The velocity after a move from `from` to `to`. "Did not move" is the
// planner's test (planner.hpp: a move shorter than 1e-9 of a step is rounding).
Vec2 next_velocity(const Vec2& previous, const Vec2& from, const Vec2& to, double speed, double step_length);

class RandomStream;

// Draws the measurements at the true emitter position. It is the only place
// besides the CRLB that sees the truth, and gets it per call.
class MeasurementSimulator {
 public:
  explicit MeasurementSimulator(SensorSuite suite);

  // Per repeat: each measured kind's per-repeat draw (scan: one beam start
  // angle), then per UAV one draw per kind it carries, each from its own
  // address of `noise` (SPEC §15). `out` has epoch_size() elements laid out
  // as EpochMeasurementsView, NaN where the UAV lacks the kind. `velocities`
  // may be empty when no kind reads them.
  void draw(const Vec2& true_emitter, std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
            const EpochNoise& noise, std::span<double> out) const;

  const SensorSuite& suite() const { return suite_; }
  std::size_t epoch_size() const;

 private:
  SensorSuite suite_;
};

}  // namespace uavgeo
