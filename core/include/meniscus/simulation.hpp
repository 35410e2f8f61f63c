#pragma once
// A loaded scene: particle store, scheme (stages of equations), integrator, metrics, and the
// evaluation of all rates at the current state.
#include <meniscus/equation.hpp>
#include <meniscus/plugin_kinds.hpp>
#include <meniscus/scene.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace meniscus {

template <int D>
class Simulation {
 public:
  struct Eq {
    std::string stage, id, label;  // label: "stage/id" for timings
    std::string pointer;           // JSON pointer inside the scheme file
    std::unique_ptr<Equation<D>> eq;
    std::size_t cls = 0;
    double h = 0;
    bool h_absolute = false;  // h was given in length units ("h"), not as an h_factor
    FieldUse use;
  };
  struct MetricEntry {
    std::string id;
    std::unique_ptr<Metric<D>> metric;
  };

  // The loaded state.
  json resolved;  // the fully resolved scene (defaults filled, scheme inlined, constants substituted)
  std::string scene_file, scheme_file, name, scheme_name, kernel_id;
  ParticleStore<D> store;
  Domain<D> domain;
  PhaseTable phases;
  std::unique_ptr<Kernel> kernel;
  double dx = 0, h = 0;
  std::vector<double> gravity;
  std::vector<Eq> equations;
  std::unique_ptr<Integrator<D>> integrator;
  std::vector<IntegratedPair> integrated;
  std::vector<FieldRef> accumulated;
  std::vector<MetricEntry> metrics;
  std::map<std::string, double> globals;
  // Solid walls (scene "walls" faces or regions with "wall": true): the int field "wall" (1 on wall
  // particles) exists only then, and only then does evaluate() zero the wall particles' rates so
  // that no integrator moves them. `search_domain` is the domain grown by the wall layers.
  bool walls = false;
  Domain<D> search_domain;

  // Neighbours: one build per evaluation, shared by every equation.
  std::unique_ptr<NeighbourSearch<D>> search;
  // The grid of the Morton reordering: the starting skin's cells, kept when the skin is retuned, so
  // that the particle order (hence the summation order and the round-off) does not depend on it.
  std::unique_ptr<NeighbourSearch<D>> ordering;
  NeighbourList<D> nl;      // this evaluation's pairs (closer than the largest support radius)
  NeighbourList<D> verlet;  // the Verlet list (support radius plus skin; j only) nl is selected from
  std::vector<bool> class_used;
  int reorder_every = 50;
  double reorder_tolerance = 0.01;    // see reorder_if_disordered
  long reorders = 0, reorders_skipped = 0;
  double skin = 0.15, support_radius = 0;  // Verlet skin (fraction of the largest support radius)
  std::vector<Vec<D>> x_built;             // positions at the last full build
  bool list_valid = false;
  long rebuilds = 0;
  // Skin tuning (neighbours.adapt_skin): at each full build the skin is set to the one that
  // minimises the measured cost per evaluation, select (~ candidates, (1 + skin)^D) plus the build
  // spread over the evaluations the list would last at the measured particle speed. The selected
  // pairs do not depend on the skin, so neither do the results; only the rebuild schedule does.
  bool adapt_skin = true;
  double skin_min = 0.02, skin_max = 0.5;
  double build_s = 0, select_s = 0;  // wall seconds of the last build and select (without the kernel)
  double moved_max = 0;              // largest displacement since the last build
  long evals_since_build = 0, evals_since_reorder = 0, evals_per_reorder = 0;
  void tune_skin();
  // Sets the skin and the search (cells of the list radius support_radius (1 + skin)) that goes with it.
  void set_skin(double s);

  // Time.
  double t = 0, dt = 0, tf = 0;
  long step = 0;
  bool dt_auto = true;
  double dt_fixed = 0, cfl = 1.0;
  long max_steps = 0;

  // Wall-clock seconds by part ("neighbours", "kernel", each equation label, "integrate", "output").
  std::map<std::string, double> timers;

  // Builds neighbours and kernel values at the current positions, zeroes accumulated fields and
  // runs every equation in order.
  void evaluate();
  // Brings the neighbour list and kernel values up to date with the positions: a full build when
  // some particle moved half the skin since the last one (or after a reorder), then the pairs
  // inside the support are selected from it (rij is recomputed from x by the passes).
  void refresh_neighbours();
  // Sorts particles along a Morton curve.
  void reorder();
  // What the runner does every `reorder_every` steps: reorder() unless the particles are still
  // nearly in Morton order (fewer extra cell runs than reorder_tolerance per particle, see
  // NeighbourSearch::extra_cell_runs). Says whether it reordered.
  bool reorder_if_disordered();
  void wrap_positions();
  // min over equations' dt_limit (times cfl); kInf when no equation limits it.
  double stable_dt();
  double next_dt();
  StageContext<D> context(const Eq& e);
  MetricContext<D> metric_context() const;
  std::size_t bytes() const { return store.bytes() + nl.bytes() + verlet.bytes(); }
};

// Validates the scene source and builds the simulation for its dimension D (the caller reads
// `dim` first). Throws InputError on bad input.
template <int D>
std::unique_ptr<Simulation<D>> build_simulation(const SceneSource& src);

// The `dim` key of a scene, validated.
int scene_dim(const SceneSource& src);

// Scoped timer adding into a Simulation's timers.
struct ScopedTimer {
  double& slot;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  explicit ScopedTimer(double& s) : slot(s) {}
  ~ScopedTimer() { slot += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

}  // namespace meniscus
