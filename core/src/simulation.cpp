// The Simulation's step machinery: neighbour refresh, evaluation of the stages, reordering and the
// time step. Building one from a scene is build_simulation.cpp's.
#include <meniscus/error.hpp>
#include <meniscus/simulation.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace meniscus {

template <int D>
StageContext<D> Simulation<D>::context(const Eq& e) {
  StageContext<D> c{&store, &nl, e.cls, &phases, &domain, &globals};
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
  return MetricContext<D>{&store, &nl, &phases, &domain, t, dx, h, &globals, tf};
}

template <int D>
void Simulation<D>::wrap_positions() {
  Vec<D>* x = store.vector("x");
  const Index n = store.size();
  const Domain<D> dom = domain;
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) dom.wrap(x[i]);
}

template <int D>
void Simulation<D>::refresh_neighbours() {
  wrap_positions();
  double kernel_s = 0;  // filled with the pairs, timed apart from them
  {
    ScopedTimer tm(timers["neighbours"]);
    const Vec<D>* x = store.vector("x");
    const Index n = store.size();
    bool rebuild = !list_valid || static_cast<Index>(x_built.size()) != n;
    if (!rebuild) {
      // Pairs can only enter the support once some particle has moved half the skin.
      const double limit2 = std::pow(0.5 * skin * support_radius, 2);
      // The largest displacement since the build, by minimum image, from plain arrays so that the loop
      // vectorises. Only the rebuild schedule depends on it, not the pairs.
      static_assert(sizeof(Vec<D>) == D * sizeof(double), "positions must be D packed doubles");
      const double* const xa = x[0].data();
      const double* const xb = x_built[0].data();
      double L[D];
      bool per[D];
      for (int k = 0; k < D; ++k) {
        L[k] = domain.hi[k] - domain.lo[k];
        per[k] = domain.periodic[k];
      }
      double worst = 0;
#pragma omp parallel for simd schedule(static) reduction(max : worst)
      for (Index i = 0; i < n; ++i) {
        double s = 0;
        for (int k = 0; k < D; ++k) {
          double d = xa[D * i + k] - xb[D * i + k];
          if (per[k]) d = Domain<D>::nearest_image(d, L[k]);
          s += d * d;
        }
        worst = std::max(worst, s);
      }
      rebuild = worst >= limit2;
      moved_max = std::sqrt(worst);
    }
    using clock = std::chrono::steady_clock;
    if (rebuild) {
      if (adapt_skin) tune_skin();
      const auto t0 = clock::now();
      search->build(x, n, verlet, false);
      build_s = std::chrono::duration<double>(clock::now() - t0).count();
      x_built.assign(x, x + n);
      list_valid = true;
      ++rebuilds;
      evals_since_build = 0;
      moved_max = 0;
    }
    ++evals_since_build;
    ++evals_since_reorder;
    // Every pass then loops over the pairs inside the support only, not over the skin's, whose
    // kernel values are exactly zero.
    const auto t1 = clock::now();
    // A narrower kernel's passes walk their own band of each row (see partition_classes). The
    // kernel values come with the pairs, but are timed as "kernel", not as search.
    kernel_s = search->select_classes(x, n, verlet, support_radius, nl, kernel.get(), class_used);
    select_s = std::chrono::duration<double>(clock::now() - t1).count() - kernel_s;
  }
  timers["neighbours"] -= kernel_s;
  timers["kernel"] += kernel_s;
}

template <int D>
void Simulation<D>::tune_skin() {
  // Only once a whole list lifetime has been measured (build time, select time, displacement).
  if (!(build_s > 0) || !(select_s > 0) || evals_since_build < 1) return;
  const double rate = moved_max / evals_since_build;  // the fastest particle, per evaluation
  // A list lives at most until the next reorder forces a rebuild: as long as the last interval
  // between reorders, or as the one running now if that is longer. A due reorder that found the
  // particles in order (reorder_if_disordered) forced nothing, so the running interval spans it; the
  // last interval alone would stay at the run's opening one (the set-up's few evaluations) for as
  // long as the reorders are skipped, and the tune would see every list die within it.
  const double cap = reorder_every > 0 && evals_per_reorder > 0
                         ? static_cast<double>(std::max(evals_per_reorder, evals_since_reorder))
                         : 1e6;
  const double now = std::pow(1 + skin, D);
  auto cost_of = [&](double s) {
    const double life = rate > 0 ? std::clamp(0.5 * s * support_radius / rate, 1.0, cap) : cap;
    return std::pow(1 + s, D) / now * (select_s + build_s / life);
  };
  double best = skin, best_cost = kInf;
  for (int q = 0;; ++q) {
    const double s = skin_min + 0.01 * q;
    if (s > skin_max + 1e-12) break;
    const double cost = cost_of(s);
    if (cost < best_cost) {
      best_cost = cost;
      best = s;
    }
  }
  // At most halved per build: a flow that starts from rest accelerates, so the lifetime just measured
  // overstates the next one, and a skin cut to the minimum was rebuilt again within a few steps.
  if (best < 0.5 * skin) {
    best = std::max(skin_min, 0.01 * std::round(50.0 * skin));
    best_cost = cost_of(best);
  }
  // Kept unless another skin is clearly cheaper: the measured times are noisy, and each change
  // regrids the search.
  if (std::abs(best - skin) > 1e-9 && best_cost < 0.95 * cost_of(skin)) set_skin(best);
}

template <int D>
void Simulation<D>::set_skin(double s) {
  skin = s;
  // On the reordering's grid while the list radius fits its cells: the rows of a full build then
  // come out sorted (see build()), which saves more than the wider cells' extra candidates cost.
  const double min_cell = ordering && reorder_every > 0 ? ordering->radius() : 0;
  if (search) search->set_radius(support_radius * (1 + skin), min_cell);
  else search = std::make_unique<NeighbourSearch<D>>(search_domain, support_radius * (1 + skin), min_cell);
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
  evals_per_reorder = evals_since_reorder;
  evals_since_reorder = 0;
  wrap_positions();
  store.permute(ordering->morton_order(store.vector("x"), store.size()));
  list_valid = false;
  ++reorders;
}

template <int D>
bool Simulation<D>::reorder_if_disordered() {
  {
    ScopedTimer tm(timers["reorder"]);
    const Index n = store.size();
    // Particles within a cell stay within a few cells' span of the indices: the passes' gathers
    // keep their locality, and a reordering (a sort, every column moved, a full neighbour build)
    // would buy nothing.
    if (n > 0 && static_cast<double>(ordering->extra_cell_runs(store.vector("x"), n)) < reorder_tolerance * static_cast<double>(n)) {
      ++reorders_skipped;
      return false;
    }
  }
  reorder();
  return true;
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

template class Simulation<2>;
template class Simulation<3>;

}  // namespace meniscus
