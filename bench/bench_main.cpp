// Neighbour-search build, pair selection, full-step and memory-bandwidth benchmarks. Run: build/bin/meniscus_bench
#include <meniscus/neighbours.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/scene.hpp>
#include <meniscus/simulation.hpp>

#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace meniscus;

namespace {

// Uniform: a jittered lattice filling the unit box; droplet: the same inside a circle/sphere only.
template <int D>
std::vector<Vec<D>> points(long n, bool droplet, Domain<D>& dom, double& dx) {
  dom.lo.setZero();
  dom.hi.setOnes();
  dom.periodic.fill(true);
  const double frac = droplet ? (D == 2 ? kPi * 0.16 : 4.0 / 3.0 * kPi * 0.064) : 1.0;  // R = 0.4
  dx = std::pow(frac / n, 1.0 / D);
  const long per = static_cast<long>(std::ceil(1.0 / dx));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Vec<D>> x;
  long total = 1;
  for (int k = 0; k < D; ++k) total *= per;
  for (long lin = 0; lin < total; ++lin) {
    long rem = lin;
    Vec<D> p;
    for (int k = 0; k < D; ++k) { p[k] = (rem % per + 0.5 + u(rng)) * dx; rem /= per; }
    if (droplet && (p - Vec<D>::Constant(0.5)).norm() > 0.4) continue;
    for (int k = 0; k < D; ++k) p[k] = std::min(std::max(p[k], 0.0), std::nextafter(1.0, 0.0));
    x.push_back(p);
  }
  return x;
}

// The points in the Morton order of `ns`'s cells, as a run reorders them.
template <int D>
std::vector<Vec<D>> morton_sorted(const NeighbourSearch<D>& ns, const std::vector<Vec<D>>& x) {
  const auto perm = ns.morton_order(x.data(), static_cast<Index>(x.size()));
  std::vector<Vec<D>> xs(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) xs[i] = x[perm[i]];
  return xs;
}

template <int D>
void BM_NeighbourBuild(benchmark::State& st) {
  Domain<D> dom;
  double dx;
  auto x = points<D>(st.range(0), st.range(1) != 0, dom, dx);
  const double radius = 3 * 1.3 * dx;  // quintic spline, h = 1.3 dx
  NeighbourSearch<D> ns(dom, radius);
  NeighbourList<D> nl;
  const auto xs = morton_sorted(ns, x);
  ns.build(xs.data(), static_cast<Index>(xs.size()), nl);  // warm-up: first touch of the buffers
  for (auto _ : st) {
    ns.build(xs.data(), static_cast<Index>(xs.size()), nl);
    benchmark::DoNotOptimize(nl.j.data());
  }
  st.counters["particles"] = static_cast<double>(xs.size());
  st.counters["neighbours"] = static_cast<double>(nl.pairs()) / xs.size();
  st.counters["ns_per_particle"] = benchmark::Counter(1e-9 * xs.size(), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// A Verlet rebuild between two Morton reorders, as a run does it: particles sorted on the reordering
// grid (cells of 1.15 support radii, the default skin's), then each moved by up to range(1) percent
// of dx along every axis (some change cells, and their rows come out of order), and the list built
// for a 4% skin on the reordering grid, j only.
template <int D>
void BM_VerletRebuild(benchmark::State& st) {
  Domain<D> dom;
  double dx;
  auto x = points<D>(st.range(0), false, dom, dx);
  const double support = 3 * 1.3 * dx;
  NeighbourSearch<D> ordering(dom, support * 1.15);
  auto xs = morton_sorted(ordering, x);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.01 * st.range(1) * dx, 0.01 * st.range(1) * dx);
  for (auto& p : xs) {
    for (int k = 0; k < D; ++k) p[k] += u(rng);
    dom.wrap(p);
  }
  NeighbourSearch<D> ns(dom, support * 1.04, ordering.radius());
  NeighbourList<D> verlet;
  ns.build(xs.data(), static_cast<Index>(xs.size()), verlet, false);
  for (auto _ : st) {
    ns.build(xs.data(), static_cast<Index>(xs.size()), verlet, false);
    benchmark::DoNotOptimize(verlet.j.data());
  }
  st.counters["particles"] = static_cast<double>(xs.size());
  st.counters["candidates"] = static_cast<double>(verlet.pairs()) / xs.size();
  st.counters["ns_per_particle"] = benchmark::Counter(1e-9 * xs.size(), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// What a step pays between full builds: the pairs inside the support selected from a Verlet list
// built with `skin` (range 2, in percent of the support radius).
template <int D>
void BM_NeighbourSelect(benchmark::State& st) {
  Domain<D> dom;
  double dx;
  auto x = points<D>(st.range(0), false, dom, dx);
  const double radius = 3 * 1.3 * dx, skin = 0.01 * st.range(1);
  NeighbourSearch<D> ns(dom, radius * (1 + skin));
  NeighbourList<D> verlet, nl;
  const auto xs = morton_sorted(ns, x);
  ns.build(xs.data(), static_cast<Index>(xs.size()), verlet, false);
  ns.select(xs.data(), static_cast<Index>(xs.size()), verlet, radius, nl);
  for (auto _ : st) {
    ns.select(xs.data(), static_cast<Index>(xs.size()), verlet, radius, nl);
    benchmark::DoNotOptimize(nl.j.data());
  }
  st.counters["particles"] = static_cast<double>(xs.size());
  st.counters["candidates"] = static_cast<double>(verlet.pairs()) / xs.size();
  st.counters["neighbours"] = static_cast<double>(nl.active_pairs()) / xs.size();
  st.counters["ns_per_particle"] = benchmark::Counter(1e-9 * xs.size(), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The schemes of BM_Step: wcsph (no surface tension), csf (the target case: index 1, as README's filters say), then
// every other scheme in schemes/ tagged "seed", by name, so that a new seed scheme is benchmarked
// without editing this file. The benchmark's label names the scheme.
const std::vector<std::string>& step_schemes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> seed = tagged_schemes(std::string(MENISCUS_SOURCE_DIR) + "/schemes", "seed");
    seed.erase(std::remove(seed.begin(), seed.end(), "csf"), seed.end());
    seed.insert(seed.begin(), {"wcsph", "csf"});
    return seed;
  }();
  return names;
}
std::vector<int64_t> all_step_schemes() {
  std::vector<int64_t> k(step_schemes().size());
  for (std::size_t q = 0; q < k.size(); ++q) k[q] = static_cast<int64_t>(q);
  return k;
}
int64_t step_scheme(const std::string& name) {
  const auto& s = step_schemes();
  return static_cast<int64_t>(std::find(s.begin(), s.end(), name) - s.begin());
}

// The benchmarks' scene: `scheme` on the static droplet with about n particles; null (and the
// benchmark skipped with the reason) if it does not build.
template <int D>
std::unique_ptr<Simulation<D>> bench_simulation(const std::string& scheme, long n, benchmark::State& st) {
  const double dx = 1.0 / std::round(std::pow(static_cast<double>(n), 1.0 / D));  // a whole number of particles per box
  json scene = json::parse(R"({"name": "bench", "dim": 2, "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]},
    "h_over_dx": 1.3, "kernel": "quintic_spline",
    "fluids": [{"name": "outer", "rho0": 1, "nu": 0.05}, {"name": "inner", "rho0": 1, "nu": 0.05}],
    "surface_tension": [{"between": ["inner", "outer"], "sigma": 1}], "constants": {"c0": 20, "p_b": 0},
    "regions": [{"shape": "all", "fluid": "outer"}, {"shape": "circle", "center": [0.5, 0.5], "radius": 0.25, "fluid": "inner"}],
    "time": {"tf": 1}})");
  scene["dx"] = dx;
  scene["scheme"] = scheme;
  // A fixed skin instead of the tuned one (to explore the trade-off).
  if (const char* skin = std::getenv("MENISCUS_BENCH_SKIN")) scene["neighbours"] = {{"skin", std::atof(skin)}, {"adapt_skin", false}};
  if (D == 3) {
    scene["dim"] = 3;
    scene["domain"] = json::parse(R"({"min": [0, 0, 0], "max": [1, 1, 1], "periodic": [true, true, true]})");
    scene["regions"][1] = json::parse(R"({"shape": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.25, "fluid": "inner"})");
  }
  try {
    return build_simulation<D>(load_scene_json(scene, std::string(MENISCUS_SOURCE_DIR) + "/scenes/bench.json", {}));
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return nullptr;
  }
}

// The first evaluation, the integrator's start, and a warm-up (first touch of every buffer) that
// opens with a reorder as the runner does at step 0; returns the fixed dt (half the stable one).
template <int D>
double warm_up(Simulation<D>& sim) {
  sim.evaluate();
  sim.init_integrator();
  const double dt = 0.5 * sim.stable_dt();
  if (sim.neighbours.settings().reorder_every > 0) sim.reorder_if_disordered();
  for (int k = 0; k < 5; ++k) sim.advance(dt);
  return dt;
}

// One full time step of a scheme on a static droplet (R = 0.25 in a periodic unit box; quintic
// spline, h = 1.3 dx): us per particle-step, plus the share of the step spent in each part.
template <int D>
void BM_Step(benchmark::State& st) {
  const std::string scheme = step_schemes().at(static_cast<std::size_t>(st.range(0)));
  const long n = st.range(1);
  const int threads = static_cast<int>(st.range(2));
  omp_set_num_threads(threads);
  auto sim = bench_simulation<D>(scheme, n, st);
  if (!sim) return;
  const double dt = warm_up(*sim);
  // The timed loop holds plain steps only; the extra cost of the reorder step (the runner's
  // reorder_if_disordered: the order check, and the Morton sort and full neighbour build if the
  // particles have left their cells) is measured once after it and amortised over reorder_every
  // steps, as in a run. (Reordering inside a loop of 3 iterations would count it once in 3 steps,
  // not once in 50.)
  using clock = std::chrono::steady_clock;
  sim->timers.clear();
  const long rebuilds0 = sim->neighbours.counts().rebuilds;
  long steps = 0;
  const auto t0 = clock::now();
  for (auto _ : st) {
    sim->advance(dt);
    ++steps;
  }
  const double plain_s = std::chrono::duration<double>(clock::now() - t0).count() / std::max(1L, steps);
  std::map<std::string, double> plain = sim->timers;
  const long rebuilds_timed = sim->neighbours.counts().rebuilds - rebuilds0;
  sim->timers.clear();
  double reorder_s = plain_s;
  std::map<std::string, double> reo;
  bool reordered = false;
  if (sim->neighbours.settings().reorder_every > 0) {
    const auto t1 = clock::now();
    reordered = sim->reorder_if_disordered();
    sim->advance(dt);
    reorder_s = std::chrono::duration<double>(clock::now() - t1).count();
    reo = sim->timers;
  }
  const double R = sim->neighbours.settings().reorder_every > 0 ? sim->neighbours.settings().reorder_every : 1;
  auto amortised = [&](const std::string& k) {
    const double a = plain.count(k) ? plain[k] / std::max(1L, steps) : 0.0, b = reo.count(k) ? reo[k] : a;
    return sim->neighbours.settings().reorder_every > 0 ? ((R - 1) * a + b) / R : a;
  };
  const double step_s = sim->neighbours.settings().reorder_every > 0 ? ((R - 1) * plain_s + reorder_s) / R : plain_s;
  const double np = sim->store.size();
  st.counters["particles"] = np;
  st.counters["us_per_particle_step"] = 1e6 * step_s / np;          // amortised over the reorder cadence
  st.counters["us_per_particle_step_plain"] = 1e6 * plain_s / np;   // steps without a reorder
  st.counters["us_per_particle_reorder_step"] = 1e6 * reorder_s / np;
  st.counters["reorder_every"] = sim->neighbours.settings().reorder_every;
  st.counters["reordered"] = reordered;  // 0: the particles were still in order, the reorder step only checked
  st.counters["bytes_per_particle"] = static_cast<double>(sim->bytes()) / np;
  st.counters["pairs_per_particle"] = static_cast<double>(sim->neighbours.pairs().active_pairs()) / np;
  st.counters["verlet_pairs_per_particle"] = static_cast<double>(sim->neighbours.verlet().pairs()) / np;
  st.counters["skin"] = sim->neighbours.skin();
  st.counters["rebuilds_per_step"] = static_cast<double>(rebuilds_timed) / std::max(1L, steps);
  // Shares of the (amortised) step wall time: neighbours = list build/refresh + reorder; kernel =
  // W and dW/dr per pair; stage:NAME = the equations of that stage; the rest (integrator updates,
  // position wrapping, zeroing of accumulators) is step - the timed parts.
  std::set<std::string> keys;
  for (auto& kv : plain) keys.insert(kv.first);
  for (auto& kv : reo) keys.insert(kv.first);
  std::map<std::string, double> stage;
  for (auto& k : keys) {
    const auto slash = k.find('/');
    if (slash != std::string::npos) stage[k.substr(0, slash)] += amortised(k);
  }
  double timed = 0;
  for (auto& k : keys) timed += amortised(k);
  st.counters["share_neighbours"] = (amortised("neighbours") + amortised("reorder")) / step_s;
  st.counters["share_kernel"] = amortised("kernel") / step_s;
  for (auto& [k, v] : stage) st.counters["share_stage:" + k] = v / step_s;
  st.counters["share_other"] = std::max(0.0, 1.0 - timed / step_s);
  st.SetLabel(scheme);
}

// The median of a benchmark's per-round figures (0 for none).
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// A per-round figure as counters: its median as `name`, its range as name_min and name_max.
void round_counters(benchmark::State& st, const std::string& name, const std::vector<double>& v) {
  st.counters[name] = median(v);
  st.counters[name + "_min"] = v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
  st.counters[name + "_max"] = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

// The two-thread speedup measured inside one process, on the same evolving state (a run's results
// do not depend on the thread count, bit for bit): segments of reorder_every steps, each opening
// with the runner's reorder_if_disordered as in a run, alternately on one and on two threads
// (OMP_WAIT_POLICY as inherited).
// Separate runs on a shared machine differ by more than the speedup is judged to (its memory
// bandwidth drifts over seconds to minutes); neighbouring segments see the same machine, so each
// round (a segment on each thread count, their order swapped every round) gives one ratio, and the
// median of the rounds' ratios is the figure. The iterations are the rounds.
template <int D>
void BM_ThreadAlternation(benchmark::State& st) {
  const std::string scheme = step_schemes().at(static_cast<std::size_t>(st.range(0)));
  omp_set_num_threads(2);
  auto sim = bench_simulation<D>(scheme, st.range(1), st);
  if (!sim) return;
  const double dt = warm_up(*sim);  // on two threads: every buffer touched by both
  const long seg = sim->neighbours.settings().reorder_every > 0 ? sim->neighbours.settings().reorder_every : 50;
  using clock = std::chrono::steady_clock;
  std::vector<double> one, two, ratio;
  // Each timer's seconds in the segments (summary.json's parts), paired the same way.
  std::map<std::string, std::vector<double>> part_one, part_ratio;
  long round = 0;
  for (auto _ : st) {
    double s[3] = {0, 0, 0};
    std::map<std::string, double> parts[3];
    for (int q = 0; q < 2; ++q) {
      const int threads = (round + q) % 2 == 0 ? 1 : 2;
      omp_set_num_threads(threads);
      sim->timers.clear();
      const auto t0 = clock::now();
      if (sim->neighbours.settings().reorder_every > 0) sim->reorder_if_disordered();
      for (long k = 0; k < seg; ++k) sim->advance(dt);
      s[threads] = std::chrono::duration<double>(clock::now() - t0).count();
      parts[threads] = sim->timers;
    }
    one.push_back(s[1]);
    two.push_back(s[2]);
    ratio.push_back(s[1] / s[2]);
    for (const auto& [k, v] : parts[1]) {
      const auto it = parts[2].find(k);
      if (it == parts[2].end() || !(it->second > 0)) continue;
      part_one[k].push_back(v / s[1]);
      part_ratio[k].push_back(v / it->second);
    }
    ++round;
  }
  omp_set_num_threads(omp_get_num_procs());
  const double np = sim->store.size(), per = 1e6 / (np * seg);
  st.counters["particles"] = np;
  st.counters["steps_per_segment"] = static_cast<double>(seg);
  round_counters(st, "speedup", ratio);
  st.counters["us_per_particle_step_1"] = per * median(one);
  st.counters["us_per_particle_step_2"] = per * median(two);
  // Per part of at least 1% of the one-thread segments: its share there and its own speedup.
  for (const auto& [k, v] : part_one) {
    if (k == "step" || median(v) < 0.01) continue;
    st.counters["share_1:" + k] = median(v);
    st.counters["speedup:" + k] = median(part_ratio[k]);
  }
  st.SetLabel(scheme);
}

// Cost per particle-step against N measured inside one process: the target case (csf on the static
// droplet) at about 1e4, 1e5 and 1e6 particles, each its own evolving simulation, run in turn in
// segments of about 1e7 particle-steps (1000, 100 and 10 steps), so that the three sizes see the
// same machine within seconds of each other. Separate runs minutes apart differ by up to 2x on a
// shared machine, more than the 30% flatness is judged to. Each simulation reorders (or checks its
// order) every reorder_every of its own steps, as a run does, wherever that falls in its segments.
// A round is one segment of each size, their order rotated every round; a round's spread is its
// slowest size's cost over its fastest's, less 1, and the figure is the median of the rounds'
// spreads. The iterations are the rounds; range 0 is the thread count, range 1 the largest size.
template <int D>
void BM_SizeAlternation(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  omp_set_num_threads(threads);
  std::vector<long> sizes;
  for (long n = 10000; n <= st.range(1); n *= 10) sizes.push_back(n);
  struct Case {
    std::unique_ptr<Simulation<D>> sim;
    double dt = 0;
    long steps_per_segment = 0, steps = 0;
    std::vector<double> us;  // per round
  };
  std::vector<Case> cases;
  for (const long n : sizes) {
    Case c;
    c.sim = bench_simulation<D>("csf", n, st);
    if (!c.sim) return;
    c.dt = warm_up(*c.sim);
    c.steps_per_segment = std::max(1L, std::lround(1e7 / static_cast<double>(c.sim->store.size())));
    cases.push_back(std::move(c));
  }
  using clock = std::chrono::steady_clock;
  std::vector<double> spread;
  long round = 0;
  for (auto _ : st) {
    for (std::size_t q = 0; q < cases.size(); ++q) {
      Case& c = cases[(q + static_cast<std::size_t>(round)) % cases.size()];
      Simulation<D>& sim = *c.sim;
      const auto t0 = clock::now();
      for (long k = 0; k < c.steps_per_segment; ++k, ++c.steps) {
        if (sim.neighbours.settings().reorder_every > 0 && c.steps % sim.neighbours.settings().reorder_every == 0) sim.reorder_if_disordered();
        sim.advance(c.dt);
      }
      const double s = std::chrono::duration<double>(clock::now() - t0).count();
      c.us.push_back(1e6 * s / (static_cast<double>(sim.store.size()) * c.steps_per_segment));
    }
    double lo = cases[0].us.back(), hi = lo;
    for (const auto& c : cases) lo = std::min(lo, c.us.back()), hi = std::max(hi, c.us.back());
    spread.push_back(hi / lo - 1);
    ++round;
  }
  omp_set_num_threads(omp_get_num_procs());
  // A state that blew up would time NaN arithmetic, not the method.
  for (const auto& c : cases) {
    const Vec<D>* v = c.sim->store.vector("v");
    for (Index i = 0; i < c.sim->store.size(); ++i)
      if (!v[i].allFinite()) {
        st.SkipWithError("a simulation went unstable during the rounds");
        return;
      }
  }
  round_counters(st, "spread", spread);
  for (const auto& c : cases) {
    const std::string n = std::to_string(c.sim->store.size());
    st.counters["us_per_particle_step:" + n] = median(c.us);
    st.counters["steps_per_segment:" + n] = static_cast<double>(c.steps_per_segment);
  }
  st.SetLabel("csf");
}

// The machine's memory bandwidth, the ceiling of every pass that streams pair arrays far larger than
// the caches (j, r, w, f: tens of MB at 1e5 particles). kind 0 reads two arrays (a dot product),
// kind 1 is STREAM's triad c = a + s b (bytes counted as STREAM does: two reads and a write, not the
// write-allocate read); range 1 is the thread count. A loop that waits on memory cannot speed up
// with two threads by more than this benchmark's two-thread ratio.
void BM_MemoryBandwidth(benchmark::State& st) {
  const int kind = static_cast<int>(st.range(0)), threads = static_cast<int>(st.range(1));
  omp_set_num_threads(threads);
  const long n = 1L << 24;  // 128 MB per array
  std::vector<double> a(n), b(n), c(kind == 1 ? n : 0);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {  // first touch by the thread that streams it
    a[i] = 1.0 + 1e-9 * i;
    b[i] = 2.0;
    if (kind == 1) c[i] = 0.0;
  }
  // Plain pointers: through the vectors' operator[] GCC 12 reloaded the data pointer in the
  // outlined OpenMP body and turned the dot product into gathers with a memory accumulator,
  // bound at about 7 cycles per element, far below the memory's rate.
  const double* pa = a.data();
  const double* pb = b.data();
  double* pc = c.data();
  for (auto _ : st) {
    if (kind == 0) {
      double s = 0;
      // simd: partial sums in vector lanes, so the adds' latency does not bound the loop.
#pragma omp parallel for simd schedule(static) reduction(+ : s)
      for (long i = 0; i < n; ++i) s += pa[i] * pb[i];
      benchmark::DoNotOptimize(s);
    } else {
#pragma omp parallel for schedule(static)
      for (long i = 0; i < n; ++i) pc[i] = pa[i] + 3.0 * pb[i];
      benchmark::DoNotOptimize(pc);
      benchmark::ClobberMemory();
    }
  }
  const double bytes = static_cast<double>(n) * sizeof(double) * (kind == 0 ? 2 : 3);
  st.counters["GB_per_s"] = benchmark::Counter(1e-9 * bytes, benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel(kind == 0 ? "read" : "triad");
}

}  // namespace

BENCHMARK(BM_MemoryBandwidth)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// A fixed iteration count above 1e4 particles: Google Benchmark would otherwise call the function
// twice (a 1-iteration probe, then the real run) and pay the setup twice.
BENCHMARK(BM_Step<2>)->ArgsProduct({all_step_schemes(), {10000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Step<2>)->ArgsProduct({all_step_schemes(), {100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(12);
BENCHMARK(BM_Step<2>)->ArgsProduct({all_step_schemes(), {1000000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Step<3>)->ArgsProduct({{step_scheme("wcsph"), step_scheme("csf")}, {100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
// csf on the static droplet, the issue's target case; one iteration is a round of two segments.
BENCHMARK(BM_ThreadAlternation<2>)->Args({step_scheme("csf"), 10000})->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ThreadAlternation<2>)->Args({step_scheme("csf"), 100000})->Iterations(8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ThreadAlternation<2>)->Args({step_scheme("csf"), 1000000})->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
// Flatness against N: rounds of the three sizes, on one and on two threads.
BENCHMARK(BM_SizeAlternation<2>)->Args({1, 1000000})->Iterations(5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SizeAlternation<2>)->Args({2, 1000000})->Iterations(5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeighbourSelect<2>)->ArgsProduct({{10000, 100000}, {5, 15}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeighbourSelect<3>)->ArgsProduct({{100000}, {5, 15}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeighbourBuild<2>)->ArgsProduct({{10000, 100000, 1000000}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VerletRebuild<2>)->ArgsProduct({{10000, 100000}, {0, 10, 50}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VerletRebuild<3>)->ArgsProduct({{100000}, {0, 10, 50}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeighbourBuild<3>)->ArgsProduct({{10000, 100000, 1000000}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
