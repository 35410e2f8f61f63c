#pragma once
// ParaView output (.vtu per snapshot, binary appended data, and a .pvd time collection) and small
// file helpers. Files are written to a temporary name and renamed, so a killed run never leaves a
// truncated file under its final name.
#include <meniscus/fields.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <future>
#include <string>
#include <utility>
#include <vector>

namespace meniscus {

void write_file_atomic(const std::string& path, const std::string& content);

// A snapshot of the particle fields, copied so that writing can overlap the next steps.
struct Snapshot {
  struct Array {
    std::string name, type;  // type: Float64 or Int32
    int components;
    std::vector<char> bytes;
  };
  std::vector<double> points;  // 3 per particle
  std::vector<Array> arrays;
  std::size_t n = 0;
};

template <int D>
Snapshot take_snapshot(const ParticleStore<D>& store, const std::vector<Index>* subset = nullptr);
void write_vtu(const std::string& path, const Snapshot& s);

// Writes snapshots in a background thread, one at a time, and keeps the .pvd collection current.
class VtkSeries {
 public:
  explicit VtkSeries(std::string dir, std::string stem = "particles") : dir_(std::move(dir)), stem_(std::move(stem)) {}
  ~VtkSeries() { wait(); }
  void write(Snapshot s, double t);
  void wait();
  // A snapshot is still being written (the steps now run beside the writer thread).
  bool busy() const { return pending_.valid() && pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready; }
  const std::vector<std::pair<double, std::string>>& files() const { return files_; }

 private:
  std::string dir_, stem_;
  std::vector<std::pair<double, std::string>> files_;
  std::future<void> pending_;
};

// What output costs the steps it does not run in: the steps that overlap a background write (or
// follow an output closely, while its copy of the fields has evicted theirs from the caches),
// each against the median of the last quiet steps before it. The wall times of whole runs with and
// without output cannot show a few per cent on a shared machine (runs of one kind differ by more);
// the local baseline follows the machine's drift. Steps that overlap before any quiet step was
// seen (the write of t = 0) wait for the baseline of the first quiet steps. Its biases err high: a
// Verlet rebuild or a slow moment inside an overlapped step counts as output, while random noise
// cancels (a step faster than its baseline counts negative).
class OverlapMeter {
 public:
  static constexpr int kQuiet = 15;  // the baseline's window, in steps
  // One step's seconds; overlapped: it ran beside a write or right after an output.
  void add(double s, bool overlapped) {
    if (overlapped) {
      ++steps_;
      if (nq_ >= kMinBaseline) excess_ += s - baseline();
      else if (early_.size() < 4096) early_.push_back(s);
      return;
    }
    quiet_[head_] = s;
    head_ = (head_ + 1) % kQuiet;
    nq_ = std::min(nq_ + 1, kQuiet);
    if (nq_ >= kMinBaseline && !early_.empty()) settle();
  }
  long steps() const { return steps_; }
  // The overlapped steps' seconds beyond their baselines (early ones against the first quiet steps).
  double excess_s() const { return excess_ + (nq_ > 0 ? early_excess(baseline()) : 0.0); }

 private:
  static constexpr int kMinBaseline = 5;
  double baseline() const {
    std::array<double, kQuiet> q{};
    std::copy_n(quiet_.begin(), nq_, q.begin());
    const int m = nq_ / 2;
    std::nth_element(q.begin(), q.begin() + m, q.begin() + nq_);
    return q[m];
  }
  double early_excess(double b) const {
    double e = 0;
    for (double s : early_) e += s - b;
    return e;
  }
  void settle() {
    excess_ += early_excess(baseline());
    early_.clear();
  }
  std::array<double, kQuiet> quiet_{};
  int head_ = 0, nq_ = 0;
  long steps_ = 0;
  double excess_ = 0;
  std::vector<double> early_;
};

}  // namespace meniscus
