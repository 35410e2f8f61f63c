// The Simulation's step machinery: neighbour refresh, evaluation of the stages, reordering and the
// time step. Building one from a scene is build_simulation.cpp's.
#include <meniscus/error.hpp>
#include <meniscus/simulation.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

namespace meniscus {

// Debug builds check every field an equation touches against its fields(); Release builds when
// MENISCUS_CHECK_FIELDS=1 (a string compare per equation and field fetched, never per particle).
static bool field_checks() {
#ifndef NDEBUG
  return true;
#else
  static const bool on = [] {
    const char* e = std::getenv("MENISCUS_CHECK_FIELDS");
    return e != nullptr && std::string(e) == "1";
  }();
  return on;
#endif
}

template <int D>
StageContext<D> Simulation<D>::context(const Eq& e) {
  StageContext<D> c(&store, &neighbours.pairs(), e.cls, &phases, &domain, &globals);
  c.check_fields = field_checks();
  c.t = t;
  c.dt = dt;
  c.h = e.h;
  c.dx = dx;
  c.use = &e.use;
  c.label = &e.label;
  return c;
}

template <int D>
MetricContext<D> Simulation<D>::metric_context() const {
  return MetricContext<D>(&store, &neighbours.pairs(), &phases, &domain, t, dx, h, &globals, tf);
}

template <int D>
void Simulation<D>::wrap_positions() {
  domain.wrap(store.vector("x"), store.size());
}

template <int D>
void Simulation<D>::refresh_neighbours() {
  wrap_positions();
  double kernel_s = 0;  // filled with the pairs, timed apart from them
  {
    ScopedTimer tm(timers["neighbours"]);
    kernel_s = neighbours.refresh(store.vector("x"), store.size());
  }
  timers["neighbours"] -= kernel_s;
  timers["kernel"] += kernel_s;
}

template <int D>
void Simulation<D>::evaluate() {
  refresh_neighbours();
  const Index n = store.size();
  for (auto& f : accumulated) {
    if (f.kind == FieldKind::Scalar) {
      double* a = store.scalar(f.name);
      for_each_particle(n, [&](Index i) { a[i] = 0.0; });
    } else if (f.kind == FieldKind::Vector) {
      Vec<D>* a = store.vector(f.name);
      for_each_particle(n, [&](Index i) { a[i].setZero(); });
    } else {
      int* a = store.integer(f.name);
      for_each_particle(n, [&](Index i) { a[i] = 0; });
    }
  }
  for (auto& e : equations) {
    ScopedTimer tm(timers[e.label]);
    e.eq->run(context(e));
  }
  if (walls) {
    // Wall particles are fixed (Adami, Hu & Adams 2012, sec. 2.3): every rate an integrator applies
    // (acc, drho, dx_dt, du; v for x) is zeroed on them, so x, v and the integrated rho stay put
    // whatever the integrator. The wall equations set p, rho and the ghost velocity each evaluation.
    const int* w = store.integer("wall");
    for (auto& p : integrated) {
      if (p.kind == FieldKind::Vector) {
        Vec<D>* r = store.vector(p.rate);
        for_each_particle(n, [&](Index i) { if (w[i]) r[i].setZero(); });
      } else {
        double* r = store.scalar(p.rate);
        for_each_particle(n, [&](Index i) { if (w[i]) r[i] = 0; });
      }
    }
  }
}

template <int D>
void Simulation<D>::reorder() {
  ScopedTimer tm(timers["reorder"]);
  neighbours.reorder(store);
}

template <int D>
bool Simulation<D>::reorder_if_disordered() {
  ScopedTimer tm(timers["reorder"]);
  return neighbours.reorder_if_disordered(store);
}

template <int D>
double Simulation<D>::stable_dt() {
  double lim = kInf;
  for (auto& e : equations) lim = std::min(lim, e.eq->dt_limit(context(e)));
  return lim * cfl;
}

template <int D>
double Simulation<D>::next_dt() {
  double d = dt_fixed;
  if (dt_auto) {
    d = stable_dt();
    if (!std::isfinite(d))
      throw InputError(scheme_file, "", "time.dt \"auto\" to be limited by some equation of the scheme (or a fixed time.dt)",
                       "no equation that limits the time step");
    // A limit that rounds to nothing would loop forever without advancing t.
    if (!(d > 0) || t + d == t)
      throw InputError(scene_file, "/time/dt", fmt::format("an automatic time step that advances t = {:g} (towards tf = {:g})", t, tf),
                       fmt::format("dt = {:g} from the equations' limits times cfl", d));
  }
  if (t + d > tf) d = tf - t;
  return d;
}

template <int D>
void Simulation<D>::init_integrator() {
  integrator->init(IntegratorContext<D>(*this));
}

template <int D>
void Simulation<D>::advance(double step_dt) {
  integrator->step(IntegratorContext<D>(*this), step_dt);
}

template <int D>
const std::vector<IntegratedPair>& IntegratorContext<D>::integrated() const { return sim_.integrated; }
template <int D>
Index IntegratorContext<D>::n() const { return sim_.store.size(); }
template <int D>
double* IntegratorContext<D>::scalar(const std::string& f) const { return sim_.store.scalar(f); }
template <int D>
Vec<D>* IntegratorContext<D>::vector(const std::string& f) const { return sim_.store.vector(f); }
template <int D>
void IntegratorContext<D>::evaluate() const { sim_.evaluate(); }
template <int D>
void IntegratorContext<D>::wrap_positions() const { sim_.wrap_positions(); }

template class IntegratorContext<2>;
template class IntegratorContext<3>;
template class Simulation<2>;
template class Simulation<3>;

}  // namespace meniscus
