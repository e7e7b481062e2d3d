#include "uavgeo/montecarlo/interrupt.hpp"

#include <csignal>

namespace uavgeo {
namespace {

// The only state a handler may touch: a lock-free atomic of the signal number.
volatile std::sig_atomic_t g_received_signal = 0;

extern "C" void record_signal(int signal_number) {
  if (g_received_signal == 0) g_received_signal = signal_number;
}

struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

}  // namespace

InterruptScope::InterruptScope() {
  g_received_signal = 0;
  struct sigaction action {};
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // let interrupted writes finish rather than fail with EINTR
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptScope::~InterruptScope() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

int InterruptScope::received() { return g_received_signal; }

}  // namespace uavgeo
