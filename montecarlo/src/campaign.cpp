#include "uavgeo/montecarlo/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <exception>
#include <functional>
#include <optional>
#include <span>
#include <system_error>
#include <utility>

#include <omp.h>

#include "uavgeo/core/random.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/progress.hpp"
#include "trial_codec.hpp"

namespace uavgeo {
namespace {

using Clock = std::chrono::steady_clock;

// MPI rounds aim at this many seconds of work, so that rank 0 writes (and
// flushes) the other ranks' trials every few seconds and a signal stops every
// rank within about one round.
constexpr double kRoundSeconds = 2.0;
// Bound on one rank's share of a round, so that a gathered message stays
// small (counted uncompressed, an upper bound of what travels).
constexpr std::size_t kMaxRoundBytesPerRank = std::size_t{256} << 20;

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

std::size_t record_bytes(const CampaignHeader& header) {
  const auto k = static_cast<std::size_t>(header.num_epochs());
  const auto u = static_cast<std::size_t>(header.num_uavs);
  return sizeof(Vec2) * ((k + 1) * u + k) + sizeof(Mat2) * k +
         sizeof(double) * k * epoch_measurement_size(header.num_uavs, header.repeats) +
         (sizeof(std::int8_t) + sizeof(std::int32_t) + u) * k;
}

// What rank 0 found at the output: an error (bad input), a finished campaign,
// or an open partial file and the trials it still lacks.
struct PreparedOutput {
  std::string error;
  bool already_complete = false;
  std::string note;  // said on the progress stream before starting
  std::optional<CampaignFile> file;
  std::vector<std::int64_t> missing;
};

std::vector<std::int64_t> missing_trials(const std::vector<std::uint8_t>& completed) {
  std::vector<std::int64_t> missing;
  for (std::size_t n = 0; n < completed.size(); ++n) {
    if (completed[n] == 0) missing.push_back(static_cast<std::int64_t>(n));
  }
  return missing;
}

// A resume never writes into the file that a stopped process left: killed in
// the middle of a flush, HDF5 1.10 (which keeps no journal) can leave a file
// that opens and reads but whose space allocation no longer matches its
// contents, so that the next write fails. The trials it marks completed are
// carried, chunks as stored, into a fresh file that then takes its place; a
// marked trial that cannot be read back is simply run again.
CampaignFile carry_over(const CampaignFile& stopped, const std::filesystem::path& partial) {
  std::filesystem::path fresh_path = partial;
  fresh_path += ".resuming";
  try {
    CampaignFile fresh = CampaignFile::create(fresh_path, stopped.header(), true);
    const std::vector<std::uint8_t> completed = stopped.completed();
    for (std::size_t n = 0; n < completed.size(); ++n) {
      // One that cannot be read is left missing, to be run again.
      if (completed[n] != 0) fresh.copy_trial(stopped, static_cast<std::int64_t>(n));
    }
    fresh.close();
    std::filesystem::rename(fresh_path, partial);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(fresh_path, ec);
    throw;
  }
  return CampaignFile::open(partial, true);
}

PreparedOutput prepare_output(const CampaignHeader& header, const CampaignOptions& options) {
  PreparedOutput out;
  const std::filesystem::path& final_path = options.output;
  const std::filesystem::path partial = partial_path(final_path);
  std::error_code ec;
  if (std::filesystem::is_directory(final_path, ec)) {
    out.error = final_path.string() + " is a directory; --out takes a file name";
    return out;
  }
  const bool final_exists = std::filesystem::exists(final_path, ec);
  const bool partial_exists = std::filesystem::exists(partial, ec);

  if (options.resume) {
    if (final_exists) {
      try {
        const CampaignFile existing = CampaignFile::open(final_path, false);
        const std::string mismatch = resume_mismatch(existing.header(), header);
        if (mismatch.empty() && existing.statistics() && missing_trials(existing.completed()).empty()) {
          out.already_complete = true;
          return out;
        }
        if (!options.force) {
          out.error = final_path.string() + " exists and is not this campaign (" +
                      (mismatch.empty() ? std::string("it is unfinished") : mismatch) + "); --force replaces it";
          return out;
        }
      } catch (const std::exception& e) {
        if (!options.force) {
          out.error = final_path.string() + " exists (" + e.what() + "); --force replaces it";
          return out;
        }
      }
    }
    if (partial_exists) {
      try {
        // Read-only until it is replaced: a refused resume leaves the file untouched.
        const CampaignFile stopped = CampaignFile::open(partial, false);
        const std::string mismatch = resume_mismatch(stopped.header(), header);
        if (!mismatch.empty()) {
          out.error = "cannot resume from " + partial.string() + ": " + mismatch +
                      "; run without --resume and with --force to start over";
          return out;
        }
        out.file = carry_over(stopped, partial);
        out.missing = missing_trials(out.file->completed());
      } catch (const std::exception& e) {
        out.error = "cannot resume from " + partial.string() + ": " + e.what() +
                    "; run without --resume and with --force to start over";
      }
      return out;
    }
    out.note = "no partial campaign at " + partial.string() + " to resume; starting a new one";
  } else {
    if (final_exists && !options.force) {
      out.error = final_path.string() + " exists; --force replaces it, --resume finishes an interrupted campaign";
      return out;
    }
    if (partial_exists && !options.force) {
      out.error = "an interrupted campaign is in " + partial.string() +
                  "; --resume continues it, --force discards it and starts over";
      return out;
    }
  }
  try {
    out.file = CampaignFile::create(partial, header, options.force);
    // On disk at once: a process killed before its first periodic flush
    // would otherwise leave a file whose superblock was never written, which
    // no resume can open.
    out.file->flush();
  } catch (const std::exception& e) {
    out.file.reset();
    std::filesystem::remove(partial, ec);  // H5Fcreate may leave an empty file behind
    out.error = "cannot create the output " + partial.string() + " (" + e.what() +
                "); check that its directory exists and is writable";
    return out;
  }
  out.missing.resize(static_cast<std::size_t>(header.trials));
  for (std::size_t n = 0; n < out.missing.size(); ++n) out.missing[n] = static_cast<std::int64_t>(n);
  return out;
}

// Rank 0's decision, sent to every rank as bytes.
struct Plan {
  std::string error;
  bool already_complete = false;
  std::vector<std::int64_t> missing;
};

Plan share_plan(const PreparedOutput& prepared, const MpiSession& mpi) {
  std::vector<std::byte> bytes;
  if (mpi.is_root()) {
    ByteWriter writer(bytes);
    writer.put(prepared.error);
    writer.put<std::uint8_t>(prepared.already_complete ? 1 : 0);
    writer.put<std::uint64_t>(prepared.missing.size());
    writer.put_raw(prepared.missing.data(), prepared.missing.size() * sizeof(std::int64_t));
  }
  mpi.broadcast(bytes);
  ByteReader reader(bytes);
  Plan plan;
  plan.error = reader.get_string();
  plan.already_complete = reader.get<std::uint8_t>() != 0;
  plan.missing.resize(reader.get<std::uint64_t>());
  reader.get_raw(plan.missing.data(), plan.missing.size() * sizeof(std::int64_t));
  return plan;
}

// Per thread one worker, record, encoder and encoded trial: no state shared
// between trials.
class ThreadPool {
 public:
  ThreadPool(int threads, const TrialWorkerFactory& make_worker, const CampaignHeader& header)
      : records_(static_cast<std::size_t>(threads)), encoded_(static_cast<std::size_t>(threads)), seed_(header.seed) {
    for (int t = 0; t < threads; ++t) {
      workers_.push_back(make_worker());
      encoders_.emplace_back(header);
    }
  }

  int threads() const { return static_cast<int>(workers_.size()); }

  // Runs and encodes `trials` with dynamic scheduling; `deliver(trial,
  // encoded)` sees each finished trial, one call at a time. No trial starts
  // once a signal has arrived or a trial has failed; the first failure is
  // rethrown.
  void run(std::span<const std::int64_t> trials,
           const std::function<void(std::int64_t, const EncodedTrial&)>& deliver) {
    std::atomic<bool> failed{false};
    std::exception_ptr first_failure;
    const auto count = static_cast<std::int64_t>(trials.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads())
    for (std::int64_t i = 0; i < count; ++i) {
      if (failed.load(std::memory_order_relaxed) || InterruptScope::received() != 0) continue;
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      const std::int64_t trial = trials[static_cast<std::size_t>(i)];
      EncodedTrial& encoded = encoded_[thread];
      std::exception_ptr failure;
      try {
        RandomStream rng = RandomStream::for_trial(seed_, static_cast<std::uint64_t>(trial));
        workers_[thread]->run(rng, records_[thread]);
        encoders_[thread].encode(records_[thread], encoded);
      } catch (...) {
        failure = std::current_exception();
      }
      // HDF5 (serial build) and the progress stream are used by one thread at a time.
#pragma omp critical(uavgeo_campaign_delivery)
      {
        if (!failure) {
          try {
            deliver(trial, encoded);
          } catch (...) {
            failure = std::current_exception();
          }
        }
        if (failure && !first_failure) first_failure = failure;
      }
      if (failure) failed.store(true, std::memory_order_relaxed);
    }
    if (first_failure) std::rethrow_exception(first_failure);
  }

 private:
  std::vector<std::unique_ptr<TrialWorker>> workers_;
  std::vector<TrialRecord> records_;
  std::vector<TrialEncoder> encoders_;
  std::vector<EncodedTrial> encoded_;
  std::uint64_t seed_;
};

// Rank 0's side of the file: writes trials, keeps count, flushes on time.
class Writer {
 public:
  Writer(CampaignFile& file, ProgressReporter& progress, double flush_interval_s, std::int64_t done)
      : file_(file), progress_(progress), flush_interval_(flush_interval_s), done_(done), last_flush_(Clock::now()) {}

  void write(std::int64_t trial, const EncodedTrial& encoded) {
    file_.write_trial(trial, encoded);
    progress_.update(++done_);
    flush_if_due();
  }
  std::int64_t done() const { return done_; }

 private:
  void flush_if_due() {
    if (std::chrono::duration<double>(Clock::now() - last_flush_).count() >= flush_interval_) {
      file_.flush();
      last_flush_ = Clock::now();
    }
  }

  CampaignFile& file_;
  ProgressReporter& progress_;
  double flush_interval_;
  std::int64_t done_;
  Clock::time_point last_flush_;
};

// How one round ended, as rank 0 announces it.
struct RoundOutcome {
  int signal = 0;
  std::string failure;
  std::size_t next_share = 0;  // trials per rank in the next round
};

// Rank 0 gathers every rank's signal, failure and encoded trials of the round
// and writes the trials; its verdict (first signal, first failure) is
// meaningful on rank 0 only.
RoundOutcome collect_round(const MpiSession& mpi, const std::string& failure, std::span<const std::byte> outbox,
                           Writer* writer) {
  std::vector<std::byte> message;
  ByteWriter header(message);
  header.put<std::int32_t>(InterruptScope::received());
  header.put(failure);
  message.insert(message.end(), outbox.begin(), outbox.end());
  const std::vector<std::vector<std::byte>> gathered = mpi.gather(message);

  RoundOutcome decided;
  decided.signal = InterruptScope::received();
  decided.failure = failure;
  EncodedTrial incoming;
  for (std::size_t r = 1; r < gathered.size(); ++r) {
    ByteReader reader(gathered[r]);
    const auto signal = reader.get<std::int32_t>();
    if (decided.signal == 0) decided.signal = signal;
    const std::string rank_failure = reader.get_string();
    if (decided.failure.empty() && !rank_failure.empty()) {
      decided.failure = "rank " + std::to_string(r) + ": " + rank_failure;
    }
    try {
      while (!reader.done()) {
        const std::int64_t trial = reader.get(incoming);
        writer->write(trial, incoming);
      }
    } catch (const std::exception& e) {
      if (decided.failure.empty()) decided.failure = e.what();
    }
  }
  return decided;
}

// Rank 0's `decided` on every rank.
RoundOutcome broadcast_outcome(const MpiSession& mpi, const RoundOutcome& decided) {
  std::vector<std::byte> bytes;
  if (mpi.is_root()) {
    ByteWriter writer(bytes);
    writer.put<std::int32_t>(decided.signal);
    writer.put(decided.failure);
    writer.put<std::uint64_t>(decided.next_share);
  }
  mpi.broadcast(bytes);
  ByteReader reader(bytes);
  RoundOutcome outcome;
  outcome.signal = reader.get<std::int32_t>();
  outcome.failure = reader.get_string();
  outcome.next_share = reader.get<std::uint64_t>();
  return outcome;
}

// Rank 0 closes the file: with the statistics, renamed to the final name,
// when every trial is in; as it is otherwise.
CampaignResult finish_on_root(const CampaignOptions& options, CampaignFile& file, ProgressReporter& progress,
                              const RoundOutcome& outcome, std::int64_t done, const std::string& run_detail) {
  CampaignResult result;
  result.signal = outcome.signal;
  result.trials_done = done;
  const std::filesystem::path partial = partial_path(options.output);
  try {
    if (!outcome.failure.empty()) {
      file.close();
      result.status = CampaignStatus::runtime_failure;
      result.message = outcome.failure + "; the " + std::to_string(done) + " completed trials are kept in " +
                       partial.string();
    } else if (outcome.signal != 0) {
      file.close();
      result.status = CampaignStatus::interrupted;
      progress.finish("interrupted", run_detail);
      result.message = "interrupted by " + signal_name(outcome.signal) + ": " + std::to_string(done) + " of " +
                       std::to_string(options.trials) + " trials are kept in " + partial.string() +
                       "; run the same command with --resume to finish the campaign";
    } else {
      // A partial file already has them when only the rename failed last
      // time (a read-only directory); they are a function of the trials.
      if (!file.statistics()) file.write_statistics(compute_epoch_statistics(file));
      file.close();
      std::filesystem::rename(partial, options.output);
      result.status = CampaignStatus::completed;
      progress.finish("campaign", run_detail + ", wrote " + options.output.string());
    }
  } catch (const std::exception& e) {
    result.status = CampaignStatus::runtime_failure;
    // A failed write (a full disk) usually makes the close fail too: the
    // first failure is the cause.
    result.message = outcome.failure.empty() ? std::string("finishing the campaign failed: ") + e.what()
                                             : outcome.failure + "; closing " + partial.string() +
                                                   " failed as well (" + e.what() + ")";
  }
  return result;
}

// Rank 0's result on every rank, so that all ranks exit alike.
CampaignResult broadcast_result(const MpiSession& mpi, const CampaignResult& root) {
  std::vector<std::byte> bytes;
  if (mpi.is_root()) {
    ByteWriter writer(bytes);
    writer.put<std::int32_t>(static_cast<std::int32_t>(root.status));
    writer.put<std::int32_t>(root.signal);
    writer.put<std::int64_t>(root.trials_done);
    writer.put(root.message);
  }
  mpi.broadcast(bytes);
  ByteReader reader(bytes);
  CampaignResult result;
  result.status = static_cast<CampaignStatus>(reader.get<std::int32_t>());
  result.signal = reader.get<std::int32_t>();
  result.trials_done = reader.get<std::int64_t>();
  result.message = reader.get_string();
  return result;
}

CampaignResult bad_input(std::string message) {
  CampaignResult result;
  result.status = CampaignStatus::bad_input;
  result.message = std::move(message);
  return result;
}

}  // namespace

std::string CampaignOptions::validate() const {
  if (trials < 1) return "--trials must be at least 1 (got " + std::to_string(trials) + ")";
  if (threads < 1) return "--threads must be at least 1 (got " + std::to_string(threads) + ")";
  if (output.empty()) return "--out needs a file name";
  if (!(flush_interval_s > 0.0)) return "--flush-interval must be positive (seconds)";
  return {};
}

std::filesystem::path partial_path(const std::filesystem::path& output) {
  std::filesystem::path partial = output;
  partial += ".partial";
  return partial;
}

int default_thread_count() { return omp_get_max_threads(); }

int exit_status(const CampaignResult& result) {
  switch (result.status) {
    case CampaignStatus::completed:
      return 0;
    case CampaignStatus::interrupted:
      return 128 + result.signal;
    case CampaignStatus::bad_input:
      return 2;
    case CampaignStatus::runtime_failure:
      return 1;
  }
  return 1;
}

CampaignResult run_campaign(const MissionConfig& config, const CampaignOptions& options,
                            const TrialWorkerFactory& workers, const MpiSession& mpi) {
  if (std::string problem = options.validate(); !problem.empty()) return bad_input(std::move(problem));
  if (!mpi.configuration_error().empty()) return bad_input(mpi.configuration_error());
  const CampaignHeader header = CampaignHeader::from_config(config, options.seed, options.trials, options.store);

  PreparedOutput prepared;
  if (mpi.is_root()) prepared = prepare_output(header, options);
  const Plan plan = share_plan(prepared, mpi);
  if (!plan.error.empty()) return bad_input(plan.error);
  if (plan.already_complete) {
    CampaignResult result;
    result.status = CampaignStatus::completed;
    result.trials_done = options.trials;
    result.message = options.output.string() + " is already complete; nothing to do";
    return result;
  }
  if (options.progress != nullptr && mpi.is_root() && !prepared.note.empty()) {
    std::fprintf(options.progress, "%s\n", prepared.note.c_str());
  }

  InterruptScope interrupts;
  const std::int64_t already_done = options.trials - static_cast<std::int64_t>(plan.missing.size());
  ProgressReporter progress(mpi.is_root() ? options.progress : nullptr, options.trials, already_done);
  std::optional<Writer> writer;
  if (mpi.is_root()) writer.emplace(*prepared.file, progress, options.flush_interval_s, already_done);
  ThreadPool pool(options.threads, workers, header);

  const auto ranks = static_cast<std::size_t>(mpi.size());
  const auto rank = static_cast<std::size_t>(mpi.rank());
  const std::size_t max_share = std::max<std::size_t>(
      static_cast<std::size_t>(pool.threads()), kMaxRoundBytesPerRank / std::max<std::size_t>(1, record_bytes(header)));
  RoundOutcome outcome;
  outcome.next_share = ranks == 1 ? plan.missing.size() : 2 * static_cast<std::size_t>(pool.threads());
  std::vector<std::int64_t> share;
  std::vector<std::byte> outbox;
  for (std::size_t next = 0; next < plan.missing.size() && outcome.signal == 0 && outcome.failure.empty();) {
    const std::size_t round_size = std::min(plan.missing.size() - next, ranks * outcome.next_share);
    share.clear();
    for (std::size_t j = rank; j < round_size; j += ranks) share.push_back(plan.missing[next + j]);
    next += round_size;

    const Clock::time_point round_start = Clock::now();
    outbox.clear();
    ByteWriter box(outbox);
    std::string failure;
    try {
      pool.run(share, [&](std::int64_t trial, const EncodedTrial& encoded) {
        if (writer) {
          writer->write(trial, encoded);
        } else {
          box.put(trial, encoded);
        }
      });
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (ranks == 1) {
      outcome.signal = InterruptScope::received();
      outcome.failure = failure;
      continue;
    }
    const double round_seconds = std::chrono::duration<double>(Clock::now() - round_start).count();
    RoundOutcome decided = collect_round(mpi, failure, outbox, writer ? &*writer : nullptr);
    // Size the next round from this one's pace on rank 0.
    const double per_second = round_seconds > 0.0 ? static_cast<double>(share.size()) / round_seconds : 0.0;
    decided.next_share = std::clamp<std::size_t>(static_cast<std::size_t>(per_second * kRoundSeconds),
                                                 static_cast<std::size_t>(pool.threads()), max_share);
    outcome = broadcast_outcome(mpi, decided);
  }

  CampaignResult root;
  if (mpi.is_root()) {
    const std::string run_detail = ", " + std::to_string(pool.threads()) + " thread" +
                                   (pool.threads() == 1 ? "" : "s") + " x " + std::to_string(ranks) + " rank" +
                                   (ranks == 1 ? "" : "s");
    root = finish_on_root(options, *prepared.file, progress, outcome, writer->done(), run_detail);
  }
  CampaignResult result = broadcast_result(mpi, root);
  result.trials_run = result.trials_done - already_done;
  result.wall_seconds = progress.elapsed_seconds();
  return result;
}

}  // namespace uavgeo
