#include "uavgeo/montecarlo/progress.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <unistd.h>

namespace uavgeo {
namespace {

constexpr auto kTerminalRedraw = std::chrono::milliseconds(100);
constexpr auto kPlainInterval = std::chrono::seconds(5);
constexpr int kBarWidth = 30;

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return "--:--";
  const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  char text[32];
  if (total >= 3600) {
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  } else {
    std::snprintf(text, sizeof text, "%02lld:%02lld", total / 60, total % 60);
  }
  return text;
}

}  // namespace

ProgressReporter::ProgressReporter(std::FILE* stream, std::int64_t total, std::int64_t already_done)
    : stream_(stream),
      terminal_(stream != nullptr && isatty(fileno(stream)) != 0),
      total_(total),
      already_done_(already_done),
      done_(already_done),
      start_(Clock::now()),
      last_report_(start_),
      last_reported_done_(already_done) {}

double ProgressReporter::elapsed_seconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double ProgressReporter::trials_per_second() const {
  const double elapsed = elapsed_seconds();
  return elapsed > 0.0 ? static_cast<double>(run_this_time()) / elapsed : 0.0;
}

// A reader that went away (progress piped into `head -1`: EPIPE, with
// SIGPIPE ignored by InterruptScope) must not stop the campaign; progress
// just ends.
void ProgressReporter::flush_or_give_up() {
  if (std::fflush(stream_) != 0 || std::ferror(stream_) != 0) {
    std::clearerr(stream_);
    stream_ = nullptr;
  }
}

void ProgressReporter::update(std::int64_t done) {
  done_ = done;
  if (stream_ == nullptr) return;
  const Clock::time_point now = Clock::now();
  if (terminal_) {
    if (now - last_report_ >= kTerminalRedraw || done_ == total_) {
      last_report_ = now;
      draw_bar();
    }
    return;
  }
  const std::int64_t tenth = std::max<std::int64_t>(1, total_ / 10);
  if (done_ / tenth > last_reported_done_ / tenth || now - last_report_ >= kPlainInterval) {
    last_report_ = now;
    last_reported_done_ = done_;
    print_line();
  }
}

void ProgressReporter::draw_bar() {
  const double fraction = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const int filled = static_cast<int>(fraction * kBarWidth);
  const double rate = trials_per_second();
  const double eta = rate > 0.0 ? static_cast<double>(total_ - done_) / rate : NAN;
  std::fprintf(stream_, "\r[%s%s] %lld/%lld %5.1f%%  %.1f trials/s  ETA %s\033[K",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kBarWidth - filled), '.').c_str(),
               static_cast<long long>(done_), static_cast<long long>(total_), 100.0 * fraction, rate,
               format_duration(eta).c_str());
  bar_drawn_ = true;
  flush_or_give_up();
}

void ProgressReporter::print_line() {
  const double rate = trials_per_second();
  const double eta = rate > 0.0 ? static_cast<double>(total_ - done_) / rate : NAN;
  std::fprintf(stream_, "progress: %lld/%lld trials (%.0f%%), %.1f trials/s, ETA %s\n",
               static_cast<long long>(done_), static_cast<long long>(total_),
               total_ > 0 ? 100.0 * static_cast<double>(done_) / static_cast<double>(total_) : 100.0, rate,
               format_duration(eta).c_str());
  flush_or_give_up();
}

void ProgressReporter::finish(std::string_view what, std::string_view detail) {
  if (stream_ == nullptr) return;
  if (bar_drawn_) std::fputs("\r\033[K", stream_);
  std::fprintf(stream_, "%.*s: %lld trials in %.2f s (%.1f trials/s)%.*s\n", static_cast<int>(what.size()),
               what.data(), static_cast<long long>(run_this_time()), elapsed_seconds(), trials_per_second(),
               static_cast<int>(detail.size()),
               detail.data());
  flush_or_give_up();
}

}  // namespace uavgeo
