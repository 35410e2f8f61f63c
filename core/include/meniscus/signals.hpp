#pragma once
// SIGINT and SIGTERM as a request to stop: a long loop (a run's steps, a matrix's cells) polls
// received() and stops cleanly, keeping what it has, instead of dying mid-write.
namespace meniscus {

class StopSignals {
 public:
  StopSignals();   // installs the handlers
  ~StopSignals();  // restores the ones found
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static int received();           // 0 until a signal arrives, then SIGINT or SIGTERM
  static int exit_code();          // the shell's convention, 128 + the signal: 130 (SIGINT), 143 (SIGTERM)
  static const char* name();       // "SIGINT" or "SIGTERM" ("" before one)

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

}  // namespace meniscus
