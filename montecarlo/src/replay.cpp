#include "uavgeo/montecarlo/replay.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/text.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo {
namespace {

// What re-estimation starts from rather than recomputes: the simulator's
// measurements, and the planner's positions and flags. Every other stored
// dataset is compared, so one added to the file is checked by a re-estimate
// as soon as MissionRunner::reestimate computes it, and fails loudly until
// it does.
constexpr std::array<std::string_view, 3> kReestimationInputs{"/trials/uav_positions", "/trials/measurements",
                                                              "/trials/projected"};

void check_replayable(const CampaignFile& file, const ReplayOptions& options) {
  const CampaignHeader& header = file.header();
  const std::string name = file.path().string();
  const std::int64_t n = options.trial;
  if (n < 0 || n >= header.trials) {
    throw std::runtime_error(name + " has no trial " + std::to_string(n) + ": it holds " +
                             text::counted(header.trials, "trial") + ", 0 to " + std::to_string(header.trials - 1));
  }
  const std::vector<std::uint8_t> completed = file.completed();
  if (completed[static_cast<std::size_t>(n)] == 0) {
    const auto done = std::count(completed.begin(), completed.end(), std::uint8_t{1});
    throw std::runtime_error(name + ": trial " + std::to_string(n) + " is not completed (/trials/completed[" +
                             std::to_string(n) + "] = 0; " + std::to_string(done) + " of " +
                             text::counted(header.trials, "trial") + " are): resume the campaign to run it");
  }
  if (options.mode == ReplayMode::re_estimate && header.store != StoreMode::full) {
    throw std::runtime_error(name + " was stored with --store " + std::string(to_string(header.store)) +
                             ", without /trials/measurements and /trials/uav_positions: --re-estimate needs a "
                             "--store full campaign (a replay without it re-runs the trial)");
  }
  if (options.mode == ReplayMode::rerun && header.format_version < kCounterNoiseFormatVersion) {
    throw std::runtime_error(name + " is in campaign format " + std::to_string(header.format_version) +
                             ", whose trials drew noise this program no longer draws (format " +
                             std::to_string(kCounterNoiseFormatVersion) +
                             " was the first of SPEC §15's): --re-estimate re-estimates from its stored "
                             "measurements");
  }
}

std::string index_text(const std::vector<std::uint64_t>& index) {
  std::string text = "[";
  for (std::size_t d = 0; d < index.size(); ++d) {
    if (d > 0) text += ", ";
    text += std::to_string(index[d]);
  }
  return text + "]";
}

}  // namespace

ReplayResult replay_trial(const CampaignFile& file, const ReplayOptions& options) {
  check_replayable(file, options);
  const CampaignHeader& header = file.header();
  // open() checked that /config parses and agrees with the datasets.
  const ConfigLoadResult loaded = parse_mission_config(header.config_yaml, file.path().string() + ":/config");
  if (!loaded.ok()) throw std::runtime_error(loaded.errors.front().format());
  const MissionConfig& config = *loaded.config;

  TrialRecord stored;
  file.read_trial(options.trial, stored);
  TrialRecord replayed;
  ReplayResult result;
  if (options.mode == ReplayMode::rerun) {
    const auto worker = mission_trial_workers(config)();
    worker->run(TrialNoise(header.seed, static_cast<std::uint64_t>(options.trial)), replayed, StopToken{});
    result.compared = stored_trial_datasets(header);
  } else {
    reestimate_mission_trial(config, stored, replayed);
    for (std::string& path : stored_trial_datasets(header)) {
      const bool input = std::ranges::find(kReestimationInputs, path) != kReestimationInputs.end();
      (input ? result.taken : result.compared).push_back(std::move(path));
    }
  }
  result.comparison = compare_trial_rows(header, options.trial, stored, replayed, result.compared);
  return result;
}

void print_replay_report(const CampaignFile& file, const ReplayOptions& options, const ReplayResult& result,
                         std::ostream& out) {
  const CampaignHeader& header = file.header();
  out << "trial " << options.trial << " of " << file.path().string();
  if (options.mode == ReplayMode::rerun) {
    out << " re-run from its config and seed " << header.seed;
  } else {
    out << " re-estimated from its stored measurements and UAV positions";
  }
  out << ": " << (result.equal() ? "equal to the stored datasets, bit for bit" : "differs from the stored datasets")
      << '\n';
  if (const std::optional<TrialDifference>& first = result.comparison.first) {
    out << "  first difference: " << first->dataset << index_text(first->index) << " (" << first->element
        << "): stored " << first->a_value << ", replayed " << first->b_value << '\n';
    out << "  datasets that differ: " << text::join(result.comparison.differing) << '\n';
  }
  out << "  compared: " << text::join(result.compared) << '\n';
  if (!result.taken.empty()) out << "  taken from the file: " << text::join(result.taken) << '\n';
  if (!result.equal() && (header.version != UAVGEO_VERSION || header.git_revision != UAVGEO_GIT_REVISION)) {
    out << "  the file was written by uavgeo " << header.version << " (git " << header.git_revision
        << "), this is uavgeo " << UAVGEO_VERSION << " (git " << UAVGEO_GIT_REVISION << ")\n";
  }
}

}  // namespace uavgeo
