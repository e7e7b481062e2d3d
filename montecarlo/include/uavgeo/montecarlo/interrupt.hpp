// Clean interruption (SPEC §8). While an InterruptScope lives:
// - SIGINT, SIGTERM and SIGHUP (the terminal closed) request a stop through
//   the scope's token: the campaign stops within one epoch of each running
//   trial, keeps every completed trial and closes its file properly. A
//   repeated signal says that the stop is under way rather than going
//   unanswered. A signal that was already ignored when the scope began
//   (SIGHUP under `nohup`) stays ignored.
// - SIGPIPE is ignored, so a progress stream piped into `head -1` fails
//   with EPIPE (and progress stops) instead of killing the process.
// - SIGXFSZ is ignored, so a write past the file-size limit (ulimit -f)
//   fails with EFBIG and takes the path of a full disk: status 1, the
//   completed trials kept for a resume.
// The previous dispositions come back on destruction.
#pragma once

#include <string>

#include "uavgeo/core/stop.hpp"

namespace uavgeo {

// What a campaign says at the first stop signal.
inline constexpr const char* kCampaignStopping =
    "\nuavgeo: stopping: the running trials end at their next waypoint; every completed trial is kept\n";

class InterruptScope {
 public:
  // `stopping` (a string constant: a signal handler writes it) is said at
  // the first stop signal.
  explicit InterruptScope(const char* stopping = kCampaignStopping);
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // Stops once one of the signals has arrived; its reason is the signal number.
  StopToken token() const;
};

// "SIGINT", "SIGTERM", "SIGHUP", else "signal N": a stop's reason in words.
std::string signal_name(int signal);

}  // namespace uavgeo
