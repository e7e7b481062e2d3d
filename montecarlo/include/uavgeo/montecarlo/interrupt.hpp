// Clean interruption (SPEC §8): while an InterruptScope lives, SIGINT and
// SIGTERM only raise a flag that the campaign checks between trials, so every
// completed trial is kept and the file is closed properly.
#pragma once

namespace uavgeo {

class InterruptScope {
 public:
  // Installs the handlers; the previous ones come back on destruction.
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // The first signal received since the scope began (SIGINT or SIGTERM), or 0.
  static int received();
};

}  // namespace uavgeo
