#include "uavgeo/montecarlo/campaign.hpp"

// The run itself: the trials on every rank's threads, MPI rounds, rank 0's
// writing and closing. What comes before, the checks and the choice of
// output, is in campaign_checks.cpp and campaign_output.cpp.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>
#include <span>
#include <system_error>
#include <utility>

#include <omp.h>

#include "uavgeo/core/random.hpp"
#include "uavgeo/core/text.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/progress.hpp"
#include "campaign_steps.hpp"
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

// ---------------------------------------------------------------------------
// The MPI messages. Each lists its fields once (trial_codec.hpp).

// A rank's end of a round, to rank 0: why it stopped, if it did, and its
// encoded trials (a ByteWriter stream of (trial, EncodedTrial)).
struct RoundReport {
  std::int32_t stop_reason = 0;
  std::string failure;
  std::vector<std::byte> trials;
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.stop_reason, m.failure, m.trials);
  }
};

// How one round ended, as rank 0 announces it to every rank.
struct RoundOutcome {
  std::int32_t stop_reason = 0;
  std::string failure;
  std::uint64_t next_share = 0;  // trials per rank in the next round
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.stop_reason, m.failure, m.next_share);
  }
};

// Rank 0's CampaignResult, to every rank, so that all ranks exit alike.
struct ResultLayout {
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.status, m.signal, m.trials_done, m.message);
  }
};

// Rank 0's `message` on every rank.
template <typename Message, typename Layout = Message>
Message broadcast_message(const MpiSession& mpi, const Message& message) {
  std::vector<std::byte> bytes;
  if (mpi.is_root()) bytes = encode_message<Message, Layout>(message);
  mpi.broadcast(bytes);
  return decode_message<Message, Layout>(bytes);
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
  // encoded)` sees each completed trial, one call at a time. Once `stop` is
  // requested the running trials end at their next epoch and are dropped,
  // and no trial starts; nor after a failure, the first of which is rethrown.
  void run(std::span<const std::int64_t> trials, StopToken stop,
           const std::function<void(std::int64_t, const EncodedTrial&)>& deliver) {
    std::atomic<bool> failed{false};
    std::exception_ptr first_failure;
    const auto count = static_cast<std::int64_t>(trials.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads())
    for (std::int64_t i = 0; i < count; ++i) {
      if (failed.load(std::memory_order_relaxed) || stop.stop_requested()) continue;
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      const std::int64_t trial = trials[static_cast<std::size_t>(i)];
      EncodedTrial& encoded = encoded_[thread];
      std::exception_ptr failure;
      bool completed = false;
      try {
        const TrialNoise noise(seed_, static_cast<std::uint64_t>(trial));
        completed = workers_[thread]->run(noise, records_[thread], stop);
        if (completed) encoders_[thread].encode(records_[thread], encoded);
      } catch (...) {
        failure = std::current_exception();
      }
      if (!completed && !failure) continue;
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
    try {
      file_.write_trial(trial, encoded);
      ++done_;
      flush_if_due();
    } catch (...) {
      file_failed_ = true;
      throw;
    }
    progress_.update(done_);
  }
  std::int64_t done() const { return done_; }
  // A write or flush failed: the file is only as good as its last flush.
  bool file_failed() const { return file_failed_; }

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
  bool file_failed_ = false;
};

// Rank 0 gathers every rank's report of the round and writes their trials;
// its verdict (first stop, first failure) is meaningful on rank 0 only.
RoundOutcome collect_round(const MpiSession& mpi, const RoundReport& own, Writer* writer) {
  const std::vector<std::vector<std::byte>> gathered = mpi.gather(encode_message(own));
  RoundOutcome decided;
  decided.stop_reason = own.stop_reason;
  decided.failure = own.failure;
  EncodedTrial incoming;
  for (std::size_t r = 1; r < gathered.size(); ++r) {
    try {
      const auto report = decode_message<RoundReport>(gathered[r]);
      if (decided.stop_reason == 0) decided.stop_reason = report.stop_reason;
      if (decided.failure.empty() && !report.failure.empty()) {
        decided.failure = "rank " + std::to_string(r) + ": " + report.failure;
      }
      for (ByteReader trials(report.trials); !trials.done();) {
        const std::int64_t trial = trials.get(incoming);
        writer->write(trial, incoming);
      }
    } catch (const std::exception& e) {
      if (decided.failure.empty()) decided.failure = e.what();
    }
  }
  return decided;
}

// Rank 0 closes the file: with the statistics, renamed to the final name,
// when every trial is in; as it is otherwise, with what is kept and how to go
// on. A partial file that holds no completed trial at all is removed: it
// keeps nothing, and it would only make the next run ask for --force.
CampaignResult finish_on_root(const CampaignOptions& options, CampaignFile& file, const Writer& writer,
                              ProgressReporter& progress, const RoundOutcome& outcome, const std::string& run_detail) {
  CampaignResult result;
  const std::int64_t done = writer.done();
  result.signal = outcome.stop_reason;
  result.trials_done = done;
  const std::filesystem::path partial = partial_path(options.output);
  std::string cause = outcome.failure;
  std::string kept = "the " + std::to_string(done) + " completed trials are kept in " + partial.string();
  std::string next = "run the same command with --resume once the cause is fixed";
  try {
    if (writer.file_failed()) {
      result.status = CampaignStatus::runtime_failure;
      file.abandon();
      kept = "the trials completed by its last flush are kept in " + partial.string();
    } else if (!outcome.failure.empty()) {
      result.status = CampaignStatus::runtime_failure;
      file.close();
    } else if (outcome.stop_reason != 0) {
      file.close();
      result.status = CampaignStatus::interrupted;
      progress.finish("interrupted", run_detail);
      cause = "interrupted by " + signal_name(outcome.stop_reason);
      kept = std::to_string(done) + " of " + trials_text(file.header()) + " are kept in " + partial.string();
      next = "run the same command with --resume to finish the campaign";
    } else {
      // A partial file already has them when only the rename failed last
      // time (a read-only directory); they are a function of the trials.
      // A shard's are the merged file's (SPEC §17).
      const std::optional<Shard> shard = file.header().shard;
      if (!shard && !file.statistics()) file.write_statistics(compute_epoch_statistics(file));
      // (issue 24) Every solve failed: the campaign completes with nothing to show, so it says why.
      if (const std::optional<EpochStatistics> statistics = shard ? std::nullopt : file.statistics();
          statistics && std::ranges::all_of(statistics->trials_with_estimate, [](std::int64_t n) { return n == 0; })) {
        result.message =
            "warning: every solve failed" + termination_breakdown(count_terminations(file)) +
            ", so no trial has an estimate at any epoch and the file holds no error "
            "statistics; make estimator.search_region hold every emitter (uavgeo validate warns when one lies "
            "outside it) and check that the UAVs' sensors can localize them";
      }
      file.close();
      std::filesystem::rename(partial, options.output);
      result.status = CampaignStatus::completed;
      progress.finish("campaign", run_detail + ", wrote " + options.output.string() +
                                      (shard ? " (" + trials_text(file.header()) + "; uavgeo merge joins the shards)" : ""));
      return result;
    }
  } catch (const std::exception& e) {
    result.status = CampaignStatus::runtime_failure;
    // A failed write (a full disk, the file-size limit) usually makes the
    // close fail too: the first failure is the cause, and the file on disk
    // is that of the last flush, which marks only trials it holds whole.
    cause = cause.empty() ? std::string("finishing the campaign failed: ") + e.what()
                          : cause + "; closing it failed as well (" + e.what() + ")";
    kept = "the trials completed by the last flush are kept in " + partial.string();
  }
  if (done == 0) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    result.message = cause + "; no trial had completed, so nothing was kept";
  } else {
    result.message = cause + ": " + kept + "; " + next;
  }
  return result;
}

CampaignResult bad_input(std::string message) {
  CampaignResult result;
  result.status = CampaignStatus::bad_input;
  result.message = std::move(message);
  return result;
}

}  // namespace

CampaignResult run_campaign(const MissionConfig& config, const CampaignOptions& options,
                            const TrialWorkerFactory& workers, const MpiSession& mpi) {
  if (std::string problem = options.validate(); !problem.empty()) return bad_input(std::move(problem));
  if (!mpi.configuration_error().empty()) return bad_input(mpi.configuration_error());
  CampaignHeader header = CampaignHeader::from_config(config, options.seed, options.trials, options.store);
  header.command_line = options.command_line;
  header.overrides = options.overrides;
  header.shard = options.shard;
  const std::int64_t to_hold = header.trial_range().size();

  PreparedOutput prepared;
  if (mpi.is_root()) prepared = prepare_output(header, options);
  const Plan plan = broadcast_message(mpi, prepared.plan);
  if (!plan.error.empty()) return bad_input(plan.error);
  if (plan.already_complete != 0) {
    CampaignResult result;
    result.status = CampaignStatus::completed;
    result.trials_done = to_hold;
    result.message = options.output.string() + " is already complete; nothing to do";
    return result;
  }
  std::FILE* const notes = mpi.is_root() ? options.progress : nullptr;
  if (notes != nullptr && !prepared.note.empty()) std::fprintf(notes, "%s\n", prepared.note.c_str());

  const auto ranks = static_cast<std::size_t>(mpi.size());
  const auto rank = static_cast<std::size_t>(mpi.rank());
  // Threads beyond the trials there are to run would only sit idle, each
  // holding a mission's buffers.
  const std::size_t trials_per_rank = (plan.missing.size() + ranks - 1) / ranks;
  const int threads = static_cast<int>(std::clamp<std::size_t>(trials_per_rank, 1, static_cast<std::size_t>(options.threads)));
  if (notes != nullptr && threads < options.threads) {
    std::fprintf(notes, "using %s, one per trial to run (--threads %d)\n", text::counted(threads, "thread").c_str(),
                 options.threads);
  }

  const std::int64_t already_done = to_hold - static_cast<std::int64_t>(plan.missing.size());
  if (notes != nullptr) {
    std::fprintf(notes, "running %zu of %s on %s x %s into %s\n", plan.missing.size(), trials_text(header).c_str(),
                 text::counted(threads, "thread").c_str(), text::counted(ranks, "rank").c_str(),
                 partial_path(options.output).c_str());
  }
  ProgressReporter progress(notes, to_hold, already_done);
  std::optional<Writer> writer;
  if (mpi.is_root()) writer.emplace(*prepared.file, progress, options.flush_interval_s, already_done);
  ThreadPool pool(threads, workers, header);

  const std::size_t max_share = std::max<std::size_t>(
      static_cast<std::size_t>(pool.threads()), kMaxRoundBytesPerRank / std::max<std::size_t>(1, record_bytes(header)));
  RoundOutcome outcome;
  outcome.next_share = ranks == 1 ? plan.missing.size() : 2 * static_cast<std::size_t>(pool.threads());
  std::vector<std::int64_t> share;
  RoundReport report;
  for (std::size_t next = 0; next < plan.missing.size() && outcome.stop_reason == 0 && outcome.failure.empty();) {
    const std::size_t round_size = std::min(plan.missing.size() - next, ranks * outcome.next_share);
    share.clear();
    for (std::size_t j = rank; j < round_size; j += ranks) share.push_back(plan.missing[next + j]);
    next += round_size;

    const Clock::time_point round_start = Clock::now();
    report.trials.clear();
    report.failure.clear();
    ByteWriter box(report.trials);
    try {
      pool.run(share, options.stop, [&](std::int64_t trial, const EncodedTrial& encoded) {
        if (writer) {
          writer->write(trial, encoded);
        } else {
          box.put(trial, encoded);
        }
      });
    } catch (const std::exception& e) {
      report.failure = e.what();
    }
    report.stop_reason = options.stop.reason();
    if (ranks == 1) {
      outcome.stop_reason = report.stop_reason;
      outcome.failure = report.failure;
      continue;
    }
    const double round_seconds = std::chrono::duration<double>(Clock::now() - round_start).count();
    RoundOutcome decided = collect_round(mpi, report, writer ? &*writer : nullptr);
    // Size the next round from this one's pace on rank 0.
    const double per_second = round_seconds > 0.0 ? static_cast<double>(share.size()) / round_seconds : 0.0;
    decided.next_share = std::clamp<std::size_t>(static_cast<std::size_t>(per_second * kRoundSeconds),
                                                 static_cast<std::size_t>(pool.threads()), max_share);
    outcome = broadcast_message(mpi, decided);
  }

  CampaignResult root;
  if (mpi.is_root()) {
    const std::string run_detail =
        ", " + text::counted(pool.threads(), "thread") + " x " + text::counted(ranks, "rank");
    root = finish_on_root(options, *prepared.file, *writer, progress, outcome, run_detail);
  }
  CampaignResult result = broadcast_message<CampaignResult, ResultLayout>(mpi, root);
  result.trials_run = result.trials_done - already_done;
  result.wall_seconds = progress.elapsed_seconds();
  return result;
}

}  // namespace uavgeo
