#pragma once
// SIGINT / SIGTERM during a long command: the first one only sets a flag, which the frame loop polls, so that the
// command stops between two frames, joins its threads and writes what it has; a second one kills the program
// (the default action is restored once the first has arrived).
#include <csignal>

namespace ilslam::cli {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers (and clears an earlier request)
  ~InterruptGuard();  // restores the previous handlers
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // The signal that asked to stop (SIGINT or SIGTERM), 0 when none did.
  static int requested();

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// "SIGINT", "SIGTERM" or "signal N".
const char* signalName(int signal);

}  // namespace ilslam::cli
