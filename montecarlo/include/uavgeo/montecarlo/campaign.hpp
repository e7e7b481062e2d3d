// A Monte Carlo campaign (SPEC §8, §10): N trials of one mission, spread over
// OpenMP threads and MPI ranks, written to one HDF5 file (campaign_file.hpp).
//
// Reproducibility: trial n draws all its noise from RandomStream::for_trial(
// seed, n) and is written to row n, and the statistics are accumulated in
// trial order once every trial is in, so the datasets are bit-identical at
// any thread or rank count and in any completion order, and after any number
// of interruptions and resumes.
//
// Files: results go to OUT.partial next to OUT and are renamed to OUT when
// the last trial and the statistics are in, so OUT never holds a truncated
// campaign. On SIGINT/SIGTERM the running trials finish, the partial file is
// closed with every completed trial, and `--resume` later runs only the
// missing ones. The file is flushed at least every `flush_interval_s`.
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
#include <string>

#include "uavgeo/core/config.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo {

struct CampaignOptions {
  // Campaign seed; trial n's stream is a function of (seed, n) only.
  std::uint64_t seed = 0;
  // N, >= 1.
  std::int64_t trials = 0;
  // OpenMP threads per rank, >= 1.
  int threads = 1;
  StoreMode store = StoreMode::full;
  // The final file name; the campaign writes to `output` + ".partial" first.
  std::filesystem::path output;
  // Continue the partial campaign at `output` (same config, seed, trials, store).
  bool resume = false;
  // Replace an existing output (and discard an existing partial one).
  bool force = false;
  // Longest time between two H5Fflush calls, s, > 0.
  double flush_interval_s = 2.0;
  // Where progress goes (stderr in the executable); null for none.
  std::FILE* progress = nullptr;

  // An empty string when valid, else what is wrong.
  std::string validate() const;
};

std::filesystem::path partial_path(const std::filesystem::path& output);

enum class CampaignStatus {
  completed,        // every trial and the statistics are in `output`
  interrupted,      // stopped by a signal; the partial file holds the completed trials
  bad_input,        // refused before any work: nothing was written
  runtime_failure,  // failed while running; the partial file keeps what was completed
};

struct CampaignResult {
  CampaignStatus status = CampaignStatus::bad_input;
  std::string message;          // for the user; empty when there is nothing to add
  int signal = 0;               // the signal that interrupted it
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
