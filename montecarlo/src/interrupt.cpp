#include "uavgeo/montecarlo/interrupt.hpp"

#include <array>
#include <csignal>
#include <cstring>
#include <string>

#include <unistd.h>

namespace uavgeo {
namespace {

// The handler's state: a lock-free atomic, and what it says at the first
// signal (set before the handler is installed, and a string constant).
StopSource g_stop;
const char* g_stopping = nullptr;

constexpr std::array kStopSignals{SIGINT, SIGTERM, SIGHUP};
constexpr std::array kIgnoredSignals{SIGPIPE, SIGXFSZ};

std::array<struct sigaction, kStopSignals.size()> g_previous_stop{};
std::array<struct sigaction, kIgnoredSignals.size()> g_previous_ignored{};

void say(const char* text) {
  // write(2) is async-signal-safe; a failure has nowhere to be reported.
  const ssize_t ignored = write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

extern "C" void request_stop_on_signal(int signal_number) {
  const bool first = !g_stop.token().stop_requested();
  g_stop.request_stop(signal_number);
  say(first ? g_stopping : "\nuavgeo: already stopping\n");
}

}  // namespace

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  if (signal == SIGHUP) return "SIGHUP";
  return "signal " + std::to_string(signal);
}

InterruptScope::InterruptScope(const char* stopping) {
  g_stop.reset();
  g_stopping = stopping;
  struct sigaction action {};
  action.sa_handler = request_stop_on_signal;
  // One stop signal at a time, so that the first to arrive is the one reported.
  sigemptyset(&action.sa_mask);
  for (const int signal_number : kStopSignals) sigaddset(&action.sa_mask, signal_number);
  action.sa_flags = SA_RESTART;  // let interrupted writes finish rather than fail with EINTR
  for (std::size_t i = 0; i < kStopSignals.size(); ++i) {
    // A signal ignored by whoever started us stays ignored: `nohup` ignores
    // SIGHUP so that the campaign outlives the terminal, and a shell running
    // a job in the background ignores SIGINT for it.
    sigaction(kStopSignals[i], nullptr, &g_previous_stop[i]);
    if (g_previous_stop[i].sa_handler != SIG_IGN) sigaction(kStopSignals[i], &action, nullptr);
  }
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  for (std::size_t i = 0; i < kIgnoredSignals.size(); ++i) {
    sigaction(kIgnoredSignals[i], &ignore, &g_previous_ignored[i]);
  }
}

InterruptScope::~InterruptScope() {
  for (std::size_t i = 0; i < kStopSignals.size(); ++i) sigaction(kStopSignals[i], &g_previous_stop[i], nullptr);
  for (std::size_t i = 0; i < kIgnoredSignals.size(); ++i) {
    sigaction(kIgnoredSignals[i], &g_previous_ignored[i], nullptr);
  }
}

StopToken InterruptScope::token() const { return g_stop.token(); }

}  // namespace uavgeo
