// Campaign progress on a stream (SPEC §10): a bar with trials done, rate and
// ETA, redrawn in place when the stream is a terminal; otherwise a plain line
// at every 10 % of the trials or every 5 s, whichever comes first, so that
// batch logs stay short. The rate counts only trials run by this invocation
// (a resumed campaign starts with the earlier ones done).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string_view>

namespace uavgeo {

class ProgressReporter {
 public:
  // `stream` null: report nothing.
  ProgressReporter(std::FILE* stream, std::int64_t total, std::int64_t already_done);

  // `done`: trials completed in total so far, including earlier invocations.
  void update(std::int64_t done);
  // The closing line: "<what>: R trials in W s (X trials/s)<detail>".
  void finish(std::string_view what, std::string_view detail);

  double elapsed_seconds() const;
  double trials_per_second() const;  // this invocation's
  std::int64_t run_this_time() const { return done_ - already_done_; }

 private:
  void draw_bar();
  void print_line();
  void flush_or_give_up();

  using Clock = std::chrono::steady_clock;
  std::FILE* stream_;
  bool terminal_;
  std::int64_t total_;
  std::int64_t already_done_;
  std::int64_t done_;
  Clock::time_point start_;
  Clock::time_point last_report_;
  std::int64_t last_reported_done_;
  bool bar_drawn_ = false;
};

}  // namespace uavgeo
