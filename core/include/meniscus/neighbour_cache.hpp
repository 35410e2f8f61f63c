#pragma once
// The neighbour cache: the Verlet list, the pairs inside the support selected from it at every
// evaluation, and what keeps them cheap (the skin and its tuning, the Morton reordering, the
// displacement check), with their checkpoint. A Simulation owns one; equations see its pairs only
// through StageContext.
#include <meniscus/fields.hpp>
#include <meniscus/kernel.hpp>
#include <meniscus/neighbours.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace meniscus {

template <int D>
class NeighbourCache {
 public:
  // The scene's `neighbours` section.
  struct Settings {
    double skin = 0.15;              // starting Verlet skin, a fraction of the support radius
    double skin_min = 0.02, skin_max = 0.5;
    bool adapt_skin = true;          // retune the skin at every full build (see tune_skin)
    int reorder_every = 50;          // steps between Morton reorderings (0: never)
    double reorder_tolerance = 0.01; // see reorder_if_disordered
  };
  // What the current list's life has measured: the skin tune weighs it.
  struct Measured {
    double build_s = 0, select_s = 0;  // wall seconds of the last build and select (without the kernel)
    double moved_max = 0;              // largest displacement since the last build
    long evals_since_build = 0, evals_since_reorder = 0, evals_per_reorder = 0;
  };
  struct Counts {
    long rebuilds = 0, reorders = 0, reorders_skipped = 0;
  };

  // Sets the cache up for pairs within `support_radius` (the widest class's support) in `domain`
  // (periodic axes wrap the displacement check); the search covers `search_domain` (the domain grown
  // by any wall layers). The skin bounds are trimmed so that the list radius stays within half a
  // periodic box.
  void configure(const Domain<D>& domain, const Domain<D>& search_domain, double support_radius, Settings s);
  // A smoothing-length class: its h, support and whether some equation reads its kernel values.
  void add_class(double h, double support, bool kernel_values);
  void set_kernel(const Kernel* kernel) { kernel_ = kernel; }

  // Brings the pairs up to date with x: a full build when some particle has moved half the skin
  // since the last one (or after a reorder), then the pairs inside the support selected from it, with
  // the kernel values of every class that needs them. Returns the seconds the kernel fill took.
  double refresh(const Vec<D>* x, Index n);
  // Sorts the store's particles along a Morton curve (positions wrapped into the domain first).
  void reorder(ParticleStore<D>& store);
  // reorder() unless the particles are still nearly in Morton order (fewer extra cell runs than
  // reorder_tolerance per particle, see NeighbourSearch::extra_cell_runs). Says whether it reordered.
  bool reorder_if_disordered(ParticleStore<D>& store);
  // The next refresh builds the Verlet list afresh.
  void invalidate() { list_valid_ = false; }

  // At each full build (adapt_skin): the skin that minimises the measured cost per evaluation, select
  // (~ candidates, (1 + skin)^D) plus the build spread over the evaluations the list would last at the
  // measured particle speed. The pairs do not depend on the skin, so neither do the results.
  void tune_skin() { tune_skin(measured_); }
  void tune_skin(const Measured& m);
  // Sets the skin and the search (cells of the list radius support_radius (1 + skin)) that goes with it.
  void set_skin(double s);

  // Checkpoint: the counters, the skin and the positions of the last build go into the header and
  // after `blobs`; restore() rebuilds the very list the run had (built at x_built, selected at x).
  void save(nlohmann::json& header, std::string& blobs, Index n) const;
  void restore(const nlohmann::json& header, const std::function<void(void*, std::size_t)>& take, const Vec<D>* x, Index n);

  const NeighbourList<D>& pairs() const { return nl_; }
  const NeighbourList<D>& verlet() const { return verlet_; }
  const NeighbourSearch<D>& search() const { return *search_; }
  const NeighbourSearch<D>& ordering() const { return *ordering_; }
  const Settings& settings() const { return settings_; }
  Settings& settings() { return settings_; }  // read at the next refresh or reorder
  const Counts& counts() const { return counts_; }
  const Measured& measured() const { return measured_; }
  double skin() const { return skin_; }
  double support_radius() const { return support_radius_; }
  std::size_t bytes() const { return nl_.bytes() + verlet_.bytes(); }

 private:
  // Whether some particle has moved half the skin since the last build (and the largest displacement).
  bool moved_past_skin(const Vec<D>* x, Index n);

  Settings settings_;
  Domain<D> domain_;
  const Kernel* kernel_ = nullptr;
  double support_radius_ = 0, skin_ = 0.15;
  std::unique_ptr<NeighbourSearch<D>> search_;
  // The grid of the Morton reordering: the starting skin's cells, kept when the skin is retuned, so
  // that the particle order (hence the summation order and the round-off) does not depend on it.
  std::unique_ptr<NeighbourSearch<D>> ordering_;
  NeighbourList<D> nl_;      // this evaluation's pairs (closer than the largest support radius)
  NeighbourList<D> verlet_;  // the Verlet list (support radius plus skin; j only) nl_ is selected from
  std::vector<bool> class_used_;
  std::vector<Vec<D>> x_built_;  // positions at the last full build
  bool list_valid_ = false;
  Measured measured_;
  Counts counts_;
};

}  // namespace meniscus
