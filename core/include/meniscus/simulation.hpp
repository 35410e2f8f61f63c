#pragma once
// A loaded scene: particle store, scheme (stages of equations), integrator, metrics, and the
// evaluation of all rates at the current state.
#include <meniscus/equation.hpp>
#include <meniscus/neighbour_cache.hpp>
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
  // that no integrator moves them.
  bool walls = false;

  // Neighbours: one list per evaluation, shared by every equation.
  NeighbourCache<D> neighbours;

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
  // Brings the neighbour list and kernel values up to date with the positions (wrapped into the
  // domain first; see NeighbourCache::refresh), timed as "neighbours" and "kernel".
  void refresh_neighbours();
  // The cache's reorder() and reorder_if_disordered() on the wrapped positions, timed as "reorder".
  void reorder();
  bool reorder_if_disordered();
  void wrap_positions();
  // The integrator's init() and one step() of dt, through an IntegratorContext.
  void init_integrator();
  void advance(double dt);
  // min over equations' dt_limit (times cfl); kInf when no equation limits it.
  double stable_dt();
  double next_dt();
  StageContext<D> context(const Eq& e);
  MetricContext<D> metric_context() const;
  std::size_t bytes() const { return store.bytes() + neighbours.bytes(); }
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
