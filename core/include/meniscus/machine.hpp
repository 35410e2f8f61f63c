#pragma once
// What the machine lends this process: the cores it may use and how busy they are already.
#include <string>

namespace meniscus {

// Cores this process may run on: its affinity mask (taskset, Slurm, docker --cpuset-cpus), capped by a
// cgroup CPU quota (v2 cpu.max, v1 cpu.cfs_quota_us; docker --cpus), rounded up. At least 1.
int usable_cores();

struct MachineLoad {
  int online = 1;       // cores the kernel has online (the whole machine, not only this process's)
  int others = 0;       // runnable tasks of other processes now (/proc/stat procs_running, least of a few samples)
  double loadavg = 0;   // 1-minute load average
};
// Samples until one leaves `threads` cores idle (then busy_warning says nothing) or four have been taken.
MachineLoad machine_load(int threads);

// One line for a run that asks for `threads` threads on a machine already running `load.others` tasks,
// or "" when they fit on the idle cores.
std::string busy_warning(const MachineLoad& load, int threads);

}  // namespace meniscus
