#include "uavgeo/analysis/trial_table.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/trial_record.hpp"

namespace uavgeo {

namespace {

std::string status_name(std::int8_t code) {
  // -1 is the fill value of a trial not run; read_trial refuses other codes outside the table.
  return code < 0 ? "not_run" : std::string(to_string(static_cast<EstimatorStatus>(code)));
}

}  // namespace

void print_trial_table(const CampaignFile& file, std::int64_t trial, std::ostream& out) {
  const CampaignHeader& header = file.header();
  TrialRecord record;
  file.read_trial(trial, record);
  out << "epoch phase waypoint     estimate_x_m     estimate_y_m        error_m sqrt_trace_crlb_m  status\n";
  std::array<char, 160> line{};
  for (std::size_t k = 0; k < record.estimates.size(); ++k) {
    const std::int32_t phase = header.epochs.phase[k];
    const Vec2& estimate = record.estimates[k];
    const double error = (estimate - header.emitters[static_cast<std::size_t>(phase)]).norm();
    // Ten digits tell estimates a centimetre apart at 100 km.
    std::snprintf(line.data(), line.size(), "%5zu %5d %8d %16.10g %16.10g %14.8g %17.8g  ", k, phase,
                  header.epochs.waypoint_in_phase[k], estimate.x(), estimate.y(), error,
                  std::sqrt(record.crlb[k].trace()));
    out << line.data() << status_name(record.estimator_status[k]) << '\n';
  }
}

}  // namespace uavgeo
