#include <meniscus/machine.hpp>

#include <fmt/format.h>

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

namespace meniscus {

namespace {

// Cores granted by a cgroup quota (quota/period, rounded up), 0 when unlimited or unknown.
int cgroup_quota_cores() {
  std::ifstream v2("/sys/fs/cgroup/cpu.max");  // "max 100000" or "200000 100000"
  std::string quota;
  double period = 0;
  if (v2 >> quota >> period && quota != "max" && period > 0) return static_cast<int>(std::ceil(std::stod(quota) / period));
  std::ifstream q1("/sys/fs/cgroup/cpu/cpu.cfs_quota_us"), p1("/sys/fs/cgroup/cpu/cpu.cfs_period_us");
  double q = -1, p = 0;
  if (q1 >> q && p1 >> p && q > 0 && p > 0) return static_cast<int>(std::ceil(q / p));
  return 0;
}

int procs_running() {
  std::ifstream st("/proc/stat");
  std::string line;
  while (std::getline(st, line))
    if (line.rfind("procs_running ", 0) == 0) return std::stoi(line.substr(14));
  return -1;
}

}  // namespace

int usable_cores() {
  int n = 0;
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) n = CPU_COUNT(&set);
  if (n <= 0) n = static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  const int quota = cgroup_quota_cores();
  if (quota > 0) n = std::min(n, quota);
  return std::max(1, n);
}

MachineLoad machine_load(int threads) {
  MachineLoad l;
  l.online = static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  // procs_running counts this (single-threaded, still starting) process too; the least of a few samples
  // ignores a shell or a compiler that runs for a moment. A sample that already leaves `threads` idle cores
  // decides (the least can only be smaller), so an idle machine costs one read and no wait.
  int least = -1;
  for (int k = 0; k < 4; ++k) {
    const int r = procs_running();
    if (r >= 0) least = least < 0 ? r : std::min(least, r);
    if (least >= 0 && threads <= l.online - std::max(0, least - 1)) break;
    if (k < 3) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  l.others = std::max(0, least - 1);
  std::ifstream la("/proc/loadavg");
  la >> l.loadavg;
  return l;
}

std::string busy_warning(const MachineLoad& load, int threads) {
  const int idle = load.online - load.others;
  if (threads <= idle) return "";
  return fmt::format("machine busy: {} other runnable task{} on {} core{} (1-minute load {:.2f}); {} threads here will share "
                     "cores with {}: use --threads {} (or OMP_NUM_THREADS), or run when {} finish{}",
                     load.others, load.others == 1 ? "" : "s", load.online, load.online == 1 ? "" : "s", load.loadavg, threads,
                     load.others == 1 ? "it" : "them", std::max(1, idle), load.others == 1 ? "it" : "they",
                     load.others == 1 ? "es" : "");
}

}  // namespace meniscus
