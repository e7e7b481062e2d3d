// A Monte Carlo campaign (SPEC §8, §10): N trials of one mission, spread over
// OpenMP threads and MPI ranks, written to one HDF5 file (campaign_file.hpp).
//
// Reproducibility: trial n draws all its noise from TrialNoise(seed, n)
// (SPEC §15) and is written to row n, and the statistics are accumulated in
// trial order once every trial is in, so the datasets are bit-identical at
// any thread or rank count and in any completion order, and after any number
// of interruptions and resumes.
//
// Files: results go to OUT.partial next to OUT and are renamed to OUT when
// the last trial and the statistics are in, so OUT never holds a truncated
// campaign. When CampaignOptions::stop is requested (the executable's
// SIGINT/SIGTERM/SIGHUP) the running trials stop at their next epoch, the
// partial file is closed with every completed trial, and `--resume` later
// runs only the missing ones. `--resume` with more trials than OUT (or
// OUT.partial) holds grows the campaign: trial n depends on (seed, n) only,
// so the stored trials are carried over, the new ones run, and the result is
// the campaign a fresh run of that many trials writes. The file is flushed
// at least every `flush_interval_s`. One process at a time writes a
// campaign: it holds OUT.lock (campaign_lock.hpp) from start to end.
//
// MPI: rank 0 owns the file. Trials are dealt round-robin to the ranks in
// rounds; each rank runs its share with its threads and sends the records to
// rank 0, which writes them (as it writes its own as they finish), then
// announces whether to stop and how large the next round is. One writer
// rather than parallel HDF5: Debian's libhdf5 is the serial build, and
// compressed datasets need collective writes in parallel HDF5 anyway, which
// would lock the ranks into step trial by trial.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/stop.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo {

// Bounds of the command-line integers, so that a typo is refused rather than
// run: more threads than this per process only adds scheduling overhead (and
// each thread holds a mission's buffers); more trials than this would keep
// more bookkeeping in memory than a file of one machine should. It bounds a
// sharded campaign's T too: each shard's file has T completion flags, while
// the chunk index, the larger part, is its range's only.
inline constexpr int kMaxThreads = 4096;
inline constexpr std::int64_t kMaxTrials = 100'000'000;

struct CampaignOptions {
  // Campaign seed; trial n's stream is a function of (seed, n) only.
  std::uint64_t seed = 0;
  // N, in [1, kMaxTrials].
  std::int64_t trials = 0;
  // OpenMP threads per rank, in [1, kMaxThreads]; a campaign uses no more
  // threads than it has trials to run, and says so.
  int threads = 1;
  StoreMode store = StoreMode::full;
  // --shard I/N: run only trials [⌊I·T/N⌋, ⌊(I+1)·T/N⌋) of the T = `trials`
  // campaign into a shard's file (campaign_file.hpp, Shard), 0 <= I < N <= T;
  // `merge_shards` joins the shards. Resumed as one; never grown.
  std::optional<Shard> shard;
  // The final file name; the campaign writes to `output` + ".partial" first.
  std::filesystem::path output;
  // Files the campaign reads (its config): the output may not be one of them.
  std::vector<std::filesystem::path> inputs;
  // Continue the partial campaign at `output` (same config, seed, trials,
  // store), or grow the one at `output` or its partial file when it has
  // fewer trials (same config, seed, store); never shrink one.
  bool resume = false;
  // Replace an existing output (and discard an existing partial one); never
  // one that another campaign is writing.
  bool force = false;
  // Longest time between two H5Fflush calls, s, > 0.
  double flush_interval_s = 2.0;
  // How the campaign was asked for, kept in the file's root attributes
  // command_line and overrides (SPEC §17): the command's arguments,
  // shell-quoted, and its --set overrides as given, one per line.
  std::string command_line;
  std::string overrides;
  // Where progress and notes go (stderr in the executable); null for none.
  std::FILE* progress = nullptr;
  // Ends the campaign early: running trials stop at their next epoch and are
  // not kept, completed ones are; the result is `interrupted` with the
  // token's reason as its signal. The executable passes InterruptScope's.
  StopToken stop;

  // An empty string when valid, else what is wrong.
  std::string validate() const;
};

std::filesystem::path partial_path(const std::filesystem::path& output);

// Why `path` may not be written (replaced or renamed over), or empty: it is
// not a regular file, or it is one of `inputs`; --force changes neither.
std::string unwritable_output(const std::filesystem::path& path, std::span<const std::filesystem::path> inputs);

enum class CampaignStatus {
  completed,        // every trial and the statistics are in `output`
  interrupted,      // stopped by CampaignOptions::stop; the partial file holds the completed trials
  bad_input,        // refused before any work: nothing was written
  runtime_failure,  // failed while running; the partial file keeps what was completed
};

struct CampaignResult {
  CampaignStatus status = CampaignStatus::bad_input;
  std::string message;          // for the user; empty when there is nothing to add
  int signal = 0;               // the stop's reason (the signal) when interrupted
  std::int64_t trials_done = 0;  // completed trials in the file, all invocations
  std::int64_t trials_run = 0;   // of which this invocation ran
  double wall_seconds = 0.0;
};

// The default for CampaignOptions::threads: OpenMP's (OMP_NUM_THREADS, else
// the number of cores).
int default_thread_count();

// The exit status of SPEC §10: 0, 130/143 (128 + signal), 2 or 1.
int exit_status(const CampaignResult& result);

// Runs the campaign on every rank of `mpi` (all ranks call it with the same
// arguments); `workers` makes one TrialWorker per thread.
CampaignResult run_campaign(const MissionConfig& config, const CampaignOptions& options,
                            const TrialWorkerFactory& workers, const MpiSession& mpi);

}  // namespace uavgeo
