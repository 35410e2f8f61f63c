#include <meniscus/signals.hpp>

#include <atomic>
#include <csignal>

namespace meniscus {

namespace {
std::atomic<int> g_received{0};
extern "C" void on_stop_signal(int s) { g_received = s; }
}  // namespace

StopSignals::StopSignals() : old_int_(std::signal(SIGINT, on_stop_signal)), old_term_(std::signal(SIGTERM, on_stop_signal)) {}

StopSignals::~StopSignals() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
}

int StopSignals::received() { return g_received; }
int StopSignals::exit_code() { return g_received ? 128 + g_received : 0; }
const char* StopSignals::name() { return g_received == SIGINT ? "SIGINT" : g_received == SIGTERM ? "SIGTERM" : ""; }

}  // namespace meniscus
