#pragma once
// Integrator, metric and initializer plugin interfaces.
#include <meniscus/equation.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace meniscus {

template <int D>
class Simulation;

// State/rate pairs the integrator advances: x <- dx_dt (or v), v <- acc, rho <- drho, u <- du.
struct IntegratedPair {
  std::string state, rate;
  FieldKind kind;
};

// What an integrator sees: the fields, the state/rate pairs the scheme integrates, and the two
// things it asks of the core, the rates at the current state and the positions wrapped into the box.
template <int D>
class IntegratorContext {
 public:
  explicit IntegratorContext(Simulation<D>& sim) : sim_(sim) {}
  const std::vector<IntegratedPair>& integrated() const;
  Index n() const;
  double* scalar(const std::string& f) const;
  Vec<D>* vector(const std::string& f) const;
  // Every rate of the scheme at the current state (neighbours, stages, wall rates zeroed).
  void evaluate() const;
  void wrap_positions() const;

 private:
  Simulation<D>& sim_;
};

template <int D>
class Integrator {
 public:
  virtual ~Integrator() = default;
  // Extra fields the integrator stores (e.g. the start-of-step copies of a predictor-corrector),
  // given the pairs the scheme integrates.
  virtual std::vector<FieldRef> fields(const std::vector<IntegratedPair>&) const { return {}; }
  // Called once before the first step; the rates are already evaluated at t = 0.
  virtual void init(const IntegratorContext<D>&) {}
  // Advance by dt. Must call ctx.evaluate() to get rates at new positions.
  virtual void step(const IntegratorContext<D>& ctx, double dt) = 0;
};

// Metrics are sampled at their own cadence (output.metrics_every); values() gives the current named
// values (a row of metrics.csv, and of series.csv at outputs) and, after the last sample, the final
// values that go into summary.json.
template <int D>
class MetricContext {
 public:
  MetricContext(const ParticleStore<D>* store, const NeighbourList<D>* nl, const PhaseTable* phases, const Domain<D>* domain,
                double t, double dx, double h, const std::map<std::string, double>* globals, double tf)
      : phases(phases), domain(domain), t(t), dx(dx), h(h), globals(globals), tf(tf), store_(store), nl_(nl) {}

  const PhaseTable* phases;
  const Domain<D>* domain;
  double t, dx, h;
  const std::map<std::string, double>* globals;
  double tf = 0;  // the run's end time (a metric may do its costly part only at the last sample)

  Index n() const { return store_->size(); }
  bool has(const std::string& f) const { return store_->has(f); }
  const double* scalar(const std::string& f) const { return store_->scalar(f); }
  const Vec<D>* vector(const std::string& f) const { return store_->vector(f); }
  const int* integer(const std::string& f) const { return store_->integer(f); }
  // The pairs of particle i (self first) as (j, r), over the widest support in use, for a metric
  // whose uses_neighbours() is true (the list is brought up to date for it); rows exist for
  // particles i < pair_rows() only.
  PairRange<D> pairs(Index i) const { return PairRange<D>(*nl_, i); }
  Index pair_rows() const { return nl_->particles(); }
  // The kernel support radius of smoothing-length class c (0: the scene's h when an equation uses it).
  double support(std::size_t c = 0) const { return nl_->classes.size() > c ? nl_->classes[c].support : kInf; }

 private:
  const ParticleStore<D>* store_;
  const NeighbourList<D>* nl_;
};

template <int D>
class Metric {
 public:
  virtual ~Metric() = default;
  virtual FieldUse fields() const { return {}; }
  virtual std::vector<std::string> names() const = 0;
  virtual void sample(const MetricContext<D>& ctx) = 0;
  virtual std::vector<double> values() const = 0;
  // Values for summary.json (default: the last sample's).
  virtual std::vector<double> final_values() const { return values(); }
  // Does sample() read the neighbour list? (the list is brought up to date for it before sampling).
  virtual bool uses_neighbours() const { return true; }
  // What the summary's values could not be as asked, in a sentence each (e.g. an average asked from a time
  // the run never reached): logged at the end of the run and written to summary.json "warnings".
  virtual std::vector<std::string> warnings() const { return {}; }
};

// Initial-velocity (or other field) initializers applied to a region's particles at load.
template <int D>
class Initializer {
 public:
  virtual ~Initializer() = default;
  virtual void apply(const Vec<D>& x, Vec<D>& v) const = 0;
};

}  // namespace meniscus
