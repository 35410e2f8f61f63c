#pragma once
// Equation plugins: small classes whose per-particle body reads like the formula. One virtual call
// per equation per evaluation; the loops inside are plain code over raw pointers.
#include <meniscus/fields.hpp>
#include <meniscus/kernel.hpp>
#include <meniscus/neighbours.hpp>
#include <meniscus/phases.hpp>
#include <meniscus/params.hpp>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

namespace meniscus {

// What an equation knows after the scene is loaded (before step 0).
struct SetupContext {
  int dim = 2;
  double dx = 0;       // lattice spacing of the scene
  double h = 0;        // smoothing length of this equation (scene h times its h_factor)
  double h_base = 0;   // the scene's smoothing length
  const PhaseTable* phases = nullptr;
  std::vector<double> gravity;  // scene body force (may be empty)
  const Kernel* kernel = nullptr;  // the scene's kernel, for constants such as W(dx, h) (never per pair)
};

// The smoothing length an equation works with: the one it saw at setup (SetupContext::h), or the
// stage's when it was never set up (equations built directly in tests).
inline double smoothing_length(double setup_h, double stage_h) { return setup_h > 0 ? setup_h : stage_h; }

template <int D>
struct PairView {
  Index j;
  Vec<D> rij;         // x_i - x_j (minimum image)
  double r;
  double w;           // W(r, h) for this equation's smoothing length
  double f;           // (dW/dr)/r
  Vec<D> grad_w() const { return f * rij; }  // grad_i W_ij
};

template <int D>
class NeighbourRange {
 public:
  NeighbourRange(const NeighbourList<D>& nl, const typename NeighbourList<D>::Class& c, Index i)
      : nl_(nl), c_(c), b_(nl.offsets[i]), e_(nl.end(i, c)), xi_(nl.x[i]), wrap_(nl.wrap[i]) {
    if (wrap_) image_ = nl.domain.image();  // the image's constants once per row, not per pair
  }
  struct iterator {
    const NeighbourRange* r;
    Index k;
    PairView<D> operator*() const {
      // j as stored, 32 bits: narrower offsets made the pair loops slower (docs/performance-notes.md).
      const Index j = r->nl_.j[k];
      const Vec<D> d = r->xi_ - r->nl_.x[j];
      return {j, r->wrap_ ? r->image_.apply(d, r->wrap_) : d, r->nl_.r[k], r->c_.w[k], r->c_.f[k]};
    }
    iterator& operator++() { ++k; return *this; }
    bool operator!=(const iterator& o) const { return k != o.k; }
  };
  iterator begin() const { return {this, b_}; }
  iterator end() const { return {this, e_}; }

 private:
  const NeighbourList<D>& nl_;
  const typename NeighbourList<D>::Class& c_;
  Index b_, e_;
  Vec<D> xi_;
  unsigned wrap_;  // NeighbourList::wrap of the row
  typename Domain<D>::Image image_;
};

// The pairs of row i as (j, r) only, for a pass that needs no kernel values and no rij (the
// nearest other phase of particle_sigma): the row of the equation's class, self first.
template <int D>
class PairRange {
 public:
  struct Pair {
    Index j;
    double r;
  };
  PairRange(const NeighbourList<D>& nl, std::size_t cls, Index i) : nl_(nl), b_(nl.offsets[i]), e_(nl.end(i, cls)) {}
  PairRange(const NeighbourList<D>& nl, Index i) : nl_(nl), b_(nl.offsets[i]), e_(nl.ends[i]) {}  // the whole row
  struct iterator {
    const NeighbourList<D>* nl;
    Index k;
    Pair operator*() const { return {nl->j[k], nl->r[k]}; }
    iterator& operator++() {
      ++k;
      return *this;
    }
    bool operator!=(const iterator& o) const { return k != o.k; }
  };
  iterator begin() const { return {&nl_, b_}; }
  iterator end() const { return {&nl_, e_}; }

 private:
  const NeighbourList<D>& nl_;
  Index b_, e_;
};

// What an equation's run() and dt_limit() see: the fields, the pairs of its smoothing-length class
// and the globals, through accessors only (the store and the list's layout stay the core's).
template <int D>
class StageContext {
 public:
  StageContext(ParticleStore<D>* store, const NeighbourList<D>* nl, std::size_t cls, const PhaseTable* phases,
               const Domain<D>* domain, std::map<std::string, double>* globals)
      : cls(cls), phases(phases), domain(domain), store_(store), nl_(nl), globals_(globals) {}

  std::size_t cls;  // this equation's smoothing-length class in the list
  const PhaseTable* phases;
  const Domain<D>* domain;
  double t = 0, dt = 0, h = 0, dx = 0;
  const FieldUse* use = nullptr;  // what the running equation declared (fields()): global() checks against it
  const std::string* label = nullptr;  // "stage/id" of the running equation, for the error
  // Field accesses checked against `use` too (a field read without being declared escapes the
  // loader's dataflow check): on by default in Debug builds, or with MENISCUS_CHECK_FIELDS=1.
  bool check_fields = false;

  Index n() const { return store_->size(); }
  NeighbourRange<D> neighbours(Index i) const { return NeighbourRange<D>(*nl_, nl_->classes[cls], i); }
  PairRange<D> pairs(Index i) const { return PairRange<D>(*nl_, cls, i); }
  double support() const { return nl_->classes[cls].support; }  // the kernel support radius of this class
  double* scalar(const std::string& f) const { declared(f); return store_->scalar(f); }
  Vec<D>* vector(const std::string& f) const { declared(f); return store_->vector(f); }
  int* integer(const std::string& f) const { declared(f); return store_->integer(f); }
  // A global scalar the equation declared in fields().global_reads or global_writes; any other name is a
  // logic error (a misspelt global would otherwise be created silently, and read as 0).
  double& global(const std::string& g) const {
    if (use && std::find(use->global_reads.begin(), use->global_reads.end(), g) == use->global_reads.end() &&
        std::find(use->global_writes.begin(), use->global_writes.end(), g) == use->global_writes.end())
      throw std::logic_error("equation " + (label ? *label : std::string("?")) + " uses global '" + g +
                             "', which its fields() does not declare in global_reads or global_writes");
    return (*globals_)[g];
  }
  // A global that an earlier stage may have published (c_sound from an EOS), or null: an optional read.
  const double* find_global(const std::string& g) const {
    const auto it = globals_->find(g);
    return it == globals_->end() ? nullptr : &it->second;
  }

 private:
  void declared(const std::string& f) const {
    if (!check_fields || !use) return;
    auto in = [&](const std::vector<FieldRef>& v) {
      return std::any_of(v.begin(), v.end(), [&](const FieldRef& r) { return r.name == f; });
    };
    if (!in(use->reads) && !in(use->writes) && !in(use->accumulates))
      throw std::logic_error("equation " + (label ? *label : std::string("?")) + " uses field '" + f +
                             "', which its fields() does not declare in reads, writes or accumulates");
  }
  ParticleStore<D>* store_;
  const NeighbourList<D>* nl_;
  std::map<std::string, double>* globals_;
};

// for_each_particle(ctx, [&](Index i) { ... }): OpenMP over particles, static schedule (results do
// not depend on the thread count because every particle gathers from its own neighbours).
template <class F>
inline void for_each_particle(Index n, F&& body) {
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) body(i);
}

// for_each_particle for a pass whose work sits on a few particles (the interface: curvature over
// reliable normals only), in dynamic chunks, so the threads share the interface however a static
// split into halves would cut it. Each particle still writes only its own results, so they do not
// depend on the schedule either.
template <class F>
inline void for_each_particle_sparse(Index n, F&& body) {
#pragma omp parallel for schedule(dynamic, 512)
  for (Index i = 0; i < n; ++i) body(i);
}

template <int D>
class Equation {
 public:
  virtual ~Equation() = default;
  virtual FieldUse fields() const = 0;
  // Called once after loading, with this equation's smoothing length and the phase table.
  virtual void setup(const SetupContext&) {}
  virtual void run(const StageContext<D>& ctx) = 0;
  // The largest stable time step this equation allows in the current state (kInf if none).
  virtual double dt_limit(const StageContext<D>&) const { return kInf; }
  // Does run() read the kernel values (w, f = (dW/dr)/r) of its smoothing-length class? False for
  // per-particle updates and reductions, and for passes that walk only the pairs' j and r (csf_force's
  // per-particle sigma): the core then fills no kernel values for a class that no equation needs.
  virtual bool needs_kernel_values() const { return uses_neighbours(); }
  // The former name of needs_kernel_values(), still honoured for plugins written against it.
  virtual bool uses_neighbours() const { return true; }
};

}  // namespace meniscus
