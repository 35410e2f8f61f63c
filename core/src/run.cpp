#include <meniscus/checkpoint.hpp>
#include <meniscus/error.hpp>
#include <meniscus/machine.hpp>
#include <meniscus/output.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/run.hpp>
#include <meniscus/signals.hpp>
#include <meniscus/simulation.hpp>

#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <memory>

namespace fs = std::filesystem;

namespace meniscus {

namespace {


struct Health {
  double max_speed_over_c = 1.0;     // speed above this many sound speeds is unstable (0: off)
  double ke_growth = 1e4;            // KE above this factor times the reference is unstable (0: off)
  double ke_reference = 0;           // reference KE (default: the initial KE)
  double min_distance_over_dx = 0;   // particles closer than this fraction of dx: clumping (0: off)
  double mixing_fraction = 0;        // more than this fraction of particles inside another fluid (0: off)
  double mixing_share = 0.8;         // "inside": more than this share of a particle's neighbours of another phase
};

const std::vector<ParamSpec>& health_keys() {
  using T = ParamType;
  static const std::vector<ParamSpec> keys = {
      P("max_speed_over_c", T::Number, "speed_above_sound: unstable when a particle is faster than this many speeds of sound (0: off)").min(0).def(1.0),
      P("ke_growth", T::Number, "ke_growth: unstable when kinetic energy exceeds this factor times its reference (0: off)").min(0).def(1e4),
      P("ke_reference", T::Number, "reference kinetic energy for ke_growth (0: the initial one; the check is off while it is 0)").unit("J").min(0).def(0.0),
      P("min_distance_over_dx", T::Number, "clumping: unstable when two particles come closer than this fraction of dx (0: off)").min(0).max(1).def(0.0),
      P("mixing_fraction", T::Number, "mixing (interface breakdown, the reference's 'diffusion'): unstable when the fraction of "
                                      "particles sitting inside another fluid grows by more than this over its initial value (0: off)").min(0).max(1).def(0.0),
      P("mixing_share", T::Number, "depth of 'inside' for mixing: more than this share of the particle's neighbours (within the "
                                   "kernel support) belong to other phases; 0.5 is at a flat interface, 0.8 about half a support beyond it").min(0.5).max(1).def(0.8),
  };
  return keys;
}

// The scene's "health" section, validated (its resolved values in `resolved` when given).
Health read_health(const json& j, const std::string& file, json* resolved = nullptr) {
  Params p = validate_params(health_keys(), j, file, "/health");
  if (resolved) *resolved = p.values();
  return {p.num("max_speed_over_c"), p.num("ke_growth"), p.num("ke_reference"), p.num("min_distance_over_dx"),
          p.num("mixing_fraction"), p.num("mixing_share")};
}

// What a health check found: the criterion that tripped, a sentence, and the particles that tripped it.
struct Trip {
  std::string criterion, reason;
  std::vector<Index> offenders;
  bool tripped() const { return !criterion.empty(); }
};

// Particles with more than `share` of their neighbours (self excluded) in other phases.
template <int D>
std::vector<Index> mixed_particles(const Simulation<D>& sim, double share) {
  const int* ph = sim.store.integer("phase");
  const NeighbourList<D>& nl = sim.neighbours.pairs();
  const Index n = nl.particles();
  std::vector<char> mixed(n, 0);
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) {
    int other = 0, all = 0;
    for (Index k = nl.offsets[i]; k < nl.ends[i]; ++k) {
      const Index j = nl.j[k];
      if (j == i) continue;
      ++all;
      other += ph[j] != ph[i];
    }
    mixed[i] = all > 0 && other > share * all;
  }
  std::vector<Index> out;
  for (Index i = 0; i < n; ++i)
    if (mixed[i]) out.push_back(i);
  return out;
}

// The state the health check calls non-finite: totals() stops at the first such particle and the
// check then lists all of them, so both must use this one test.
template <int D>
bool finite_state(double v2, const Vec<D>& x, double rho) {
  return std::isfinite(v2) && std::isfinite(x.squaredNorm()) && std::isfinite(rho);
}

template <int D>
struct Totals {
  double ke = 0, max_speed = 0, mass = 0;
  Vec<D> momentum = Vec<D>::Zero();
  bool finite = true;
  Index worst = -1;
};

// Sums over fixed blocks of particles, each summed in order, then the blocks in order: parallel,
// yet the same round-off whatever the thread count (a scene of one block sums exactly as a
// serial loop). Run after every step, so a serial loop here was the step loop's largest part
// that did not speed up with threads.
template <int D>
Totals<D> totals(const Simulation<D>& sim) {
  const auto& st = sim.store;
  const Vec<D>* v = st.vector("v");
  const Vec<D>* x = st.vector("x");
  const double* m = st.scalar("m");
  const double* rho = st.scalar("rho");
  const Index n = st.size();
  constexpr Index kBlock = 4096;
  const Index nb = (n + kBlock - 1) / kBlock;
  struct Part {
    double ke = 0, mass = 0, vmax2 = 0;
    Vec<D> momentum = Vec<D>::Zero();
    Index worst = -1, bad = -1;
  };
  std::vector<Part> parts(static_cast<std::size_t>(nb));
#pragma omp parallel for schedule(static) if (nb > 1)
  for (Index b = 0; b < nb; ++b) {
    Part& q = parts[static_cast<std::size_t>(b)];
    for (Index i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
      const double v2 = v[i].squaredNorm();
      if (!finite_state(v2, x[i], rho[i])) {
        q.bad = i;
        break;
      }
      q.ke += 0.5 * m[i] * v2;
      q.momentum += m[i] * v[i];
      q.mass += m[i];
      if (v2 > q.vmax2) { q.vmax2 = v2; q.worst = i; }
    }
  }
  Totals<D> t;
  double vmax2 = 0;
  for (const Part& q : parts) {
    if (q.bad >= 0) {  // the first non-finite particle, as a serial scan would stop at
      t.finite = false;
      t.worst = q.bad;
      break;
    }
    t.ke += q.ke;
    t.momentum += q.momentum;
    t.mass += q.mass;
    if (q.vmax2 > vmax2) { vmax2 = q.vmax2; t.worst = q.worst; }
  }
  t.max_speed = std::sqrt(vmax2);
  return t;
}

// The OpenMP settings a run's speed depends on, as the process got them (the meniscus command line sets
// GOMP_SPINCOUNT when neither is given).
json openmp_env() {
  json e = json::object();
  for (const char* k : {"OMP_NUM_THREADS", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "OMP_PROC_BIND"})
    if (const char* v = std::getenv(k)) e[k] = v;
  return e;
}

std::string git_revision() {
#ifdef MENISCUS_SOURCE_DIR
  std::ifstream head(std::string(MENISCUS_SOURCE_DIR) + "/.git/HEAD");
  std::string ref;
  if (!(head >> ref)) return "";
  if (ref == "ref:") {
    head >> ref;
    std::ifstream r(std::string(MENISCUS_SOURCE_DIR) + "/.git/" + ref);
    std::string sha;
    if (r >> sha) return sha.substr(0, 12);
    return "";
  }
  return ref.substr(0, 12);
#else
  return "";
#endif
}

// `keep`: a file of the folder that must survive (the checkpoint a restart reads from).
void prepare_out_dir(const std::string& dir, bool force, const std::string& keep) {
  if (fs::exists(dir)) {
    if (!fs::is_directory(dir)) throw InputError("--out", "", "a folder for the run's files", "'" + dir + "', a file");
    const bool earlier = fs::exists(fs::path(dir) / "summary.json") || fs::exists(fs::path(dir) / "resolved_scene.json") ||
                         fs::exists(fs::path(dir) / "series.csv");
    if (earlier && !force)
      throw InputError("--out", "", "a new or empty folder (or --force to overwrite)", "'" + dir + "', which holds an earlier run");
    if (earlier) {
      for (auto& e : fs::directory_iterator(dir)) {
        std::error_code ec;
        if (!keep.empty() && fs::equivalent(e.path(), keep, ec)) continue;
        const auto ext = e.path().extension();
        const auto fn = e.path().filename().string();
        if (ext == ".vtu" || ext == ".pvd" || fn == "summary.json" || fn == "series.csv" || fn == "metrics.csv" || fn == "resolved_scene.json" ||
            fn == "checkpoint.bin")
          fs::remove(e.path());
      }
    }
  }
  fs::create_directories(dir);
}

// The output section of a scene: how often to write, and what.
const std::vector<ParamSpec>& output_keys() {
  using T = ParamType;
  static const std::vector<ParamSpec> keys = {
      P("every", T::Number, "simulated time between outputs (0: tf/20)").unit("s").min(0).def(0.0),
      P("vtk", T::Boolean, "write ParaView .vtu snapshots and a .pvd collection").def(true),
      P("metrics_every", T::Number,
        "simulated time between metric samples (rows of metrics.csv); 0: the smaller of `every` and 1/20 of the box's acoustic "
        "period L_max/c_sound, so that a WCSPH pressure ringing at that period is averaged, not aliased")
          .unit("s").min(0).def(0.0),
  };
  return keys;
}

// One run of a scene: set-up, the step loop with its outputs and health checks, and the summary.
// The files of the output folder are written only after the scene has been validated.
template <int D>
class Runner {
 public:
  Runner(const SceneSource& src, const RunOptions& opt)
      : opt_(opt), t_build_(std::chrono::steady_clock::now()), sim_ptr_(build_simulation<D>(src)), sim(*sim_ptr_),
        health_(read_health(src.scene.value("health", json::object()), src.scene_file, &sim.resolved["health"])) {
    Params outp = validate_params(output_keys(), src.scene.value("output", json::object()), src.scene_file, "/output");
    sim.resolved["output"] = outp.values();
    out_every_ = outp.num("every") > 0 ? outp.num("every") : sim.tf / 20;
    vtk_ = outp.flag("vtk");
    metrics_every_ = outp.num("metrics_every");  // 0: set by step_loop, once the equations have set c_sound
    // Refused before anything is written rather than at the first step (a simulation built only
    // to be evaluated, as in the tests, needs no time step).
    if (sim.dt_auto && !std::isfinite(sim.stable_dt()))
      throw InputError(src.scene_file, "/time/dt",
                       "a fixed time.dt, or a scheme with an equation that limits the time step (pressure, viscosity, surface tension, body force)",
                       fmt::format("\"auto\" with no limiting equation in scheme '{}'", sim.scheme_name));
    dir_ = opt.out.empty() ? "runs/" + sim.name : opt.out;
    prepare_out_dir(dir_, opt.force, opt.restart);  // only after validation: a refused run writes nothing
    write_file_atomic(dir_ + "/resolved_scene.json", sim.resolved.dump(2) + "\n");
    ckpt_ = dir_ + "/checkpoint.bin";
    vtks_ = std::make_unique<VtkSeries>(dir_);
  }

  int run() {
    threads_ = omp_get_max_threads();
    spdlog::info("{}: {} particles, dim {}, scheme {}, kernel {}, h = {:g}, {} threads -> {}", sim.name, sim.store.size(), D,
                 sim.scheme_name, sim.kernel_id, sim.h, threads_, dir_);
    if (const std::string busy = busy_warning(machine_load(threads_), threads_); !busy.empty()) spdlog::warn("{}", busy);
    open_tables();
    t_start_ = std::chrono::steady_clock::now();
    StopSignals stop;
    start();
    step_loop();
    finish();
    const json summary = write_summary();
    if (opt_.verdict) print_verdict(summary);
    if (status_ == "unstable") return 3;
    return exit_code_;
  }

 private:
  const RunOptions& opt_;
  const std::chrono::steady_clock::time_point t_build_;
  std::unique_ptr<Simulation<D>> sim_ptr_;
  Simulation<D>& sim;
  const Health health_;
  double out_every_ = 0, metrics_every_ = 0;
  bool vtk_ = true;
  std::string dir_, ckpt_;
  int threads_ = 1;

  std::ofstream series_, mcsv_;
  std::vector<std::string> metric_names_;
  std::vector<char> metric_column_;  // whether metric value k has a column of its own in series.csv
  bool metrics_need_neighbours_ = false;
  long sampled_step_ = -1;
  std::vector<double> vals_;  // the latest metric sample
  std::unique_ptr<VtkSeries> vtks_;

  std::chrono::steady_clock::time_point t_start_, loop_start_;
  std::map<std::string, double> setup_timers_;
  std::string status_ = "completed", reason_;
  double fail_t_ = -1;
  long fail_step_ = -1;
  int exit_code_ = 0;
  Trip trip_;
  double ke_ref_ = 0, mixed0_ = -1;  // mixed0: fraction of mixed particles at the start
  std::string healthy_;              // the last healthy state, as a checkpoint (written if the run goes unstable)
  double healthy_t_ = 0, checkpoint_t_ = -1;
  std::string offenders_file_;
  double loop_s_ = 0, drain_s_ = 0, wall_ = 0;
  // The steps' own time beside output (see OverlapMeter): the t = 0 output's write overlaps the first.
  OverlapMeter overlap_;
  // Momentum drift: max over outputs of |P(t) - P(0)| relative to the largest sum of m|v| seen.
  bool have_p0_ = false;
  Vec<D> p0_ = Vec<D>::Zero();
  double p_scale_ = 0, p_drift_ = 0;

  // The headers of series.csv (totals, then metric values) and metrics.csv (every metric sample).
  void open_tables() {
    series_.open(dir_ + "/series.csv.tmp");
    for (auto& m : sim.metrics)
      for (auto& nm : m.metric->names()) metric_names_.push_back(nm);
    series_ << "step,t,dt,ke,max_speed";
    const char* axes = "xyz";
    for (int k = 0; k < D; ++k) series_ << ",momentum_" << axes[k];
    series_ << ",mass";
    // A metric value named like a column already there (laplace_pressure's max_speed) is the same
    // number: one column of that name.
    std::vector<std::string> columns = {"step", "t", "dt", "ke", "max_speed", "mass", "momentum_x", "momentum_y", "momentum_z"};
    for (auto& nm : metric_names_) {
      const bool fresh = std::find(columns.begin(), columns.end(), nm) == columns.end();
      metric_column_.push_back(fresh);
      if (fresh) {
        columns.push_back(nm);
        series_ << "," << nm;
      }
    }
    series_ << "\n";
    // Metrics are sampled at a cadence of their own (metrics.csv); series.csv repeats the latest sample
    // at each output.
    mcsv_.open(dir_ + "/metrics.csv.tmp");
    mcsv_ << "step,t";
    for (auto& nm : metric_names_) mcsv_ << "," << nm;
    mcsv_ << "\n";
    for (auto& m : sim.metrics) metrics_need_neighbours_ = metrics_need_neighbours_ || m.metric->uses_neighbours();
  }

  void sample_metrics() {
    if (sampled_step_ == sim.step) return;
    sampled_step_ = sim.step;
    if (metrics_need_neighbours_) {
      // The metrics' neighbour refresh is output work, timed by "output" alone: summary.json's
      // neighbours and kernel timers then hold only what the steps spend, nested in "step".
      const double neighbours_s = sim.timers["neighbours"], kernel_s = sim.timers["kernel"];
      sim.refresh_neighbours();
      sim.timers["neighbours"] = neighbours_s;
      sim.timers["kernel"] = kernel_s;
    }
    auto mc = sim.metric_context();
    vals_.clear();
    for (auto& m : sim.metrics) {
      m.metric->sample(mc);
      for (double v : m.metric->values()) vals_.push_back(v);
    }
    if (vals_.empty()) return;
    mcsv_ << fmt::format("{},{:.10g}", sim.step, sim.t);
    for (double v : vals_) mcsv_ << fmt::format(",{:.10g}", v);
    mcsv_ << "\n";
  }

  void output(const Totals<D>& tot) {
    ScopedTimer tm(sim.timers["output"]);
    {
      const Vec<D>* v = sim.store.vector("v");
      const double* m = sim.store.scalar("m");
      double sc = 0;
      for (Index i = 0; i < sim.store.size(); ++i) sc += m[i] * v[i].norm();
      p_scale_ = std::max(p_scale_, sc);
      if (!have_p0_) { p0_ = tot.momentum; have_p0_ = true; }
      p_drift_ = std::max(p_drift_, (tot.momentum - p0_).norm());
    }
    sample_metrics();
    series_ << fmt::format("{},{:.10g},{:.6g},{:.10g},{:.10g}", sim.step, sim.t, sim.dt, tot.ke, tot.max_speed);
    for (int k = 0; k < D; ++k) series_ << fmt::format(",{:.10g}", tot.momentum[k]);
    series_ << fmt::format(",{:.14g}", tot.mass);
    for (std::size_t k = 0; k < vals_.size(); ++k)
      if (k < metric_column_.size() && metric_column_[k]) series_ << fmt::format(",{:.10g}", vals_[k]);
    series_ << "\n";
    series_.flush();
    if (vtk_) vtks_->write(take_snapshot(sim.store), sim.t);
  }

  // The health checks in order; the first that trips names the criterion and its particles.
  Trip check(const Totals<D>& tot) {
    Trip tr;
    const Index np = sim.store.size();
    const Vec<D>* v = sim.store.vector("v");
    if (!tot.finite) {
      const Vec<D>* x = sim.store.vector("x");
      const double* rho = sim.store.scalar("rho");
      for (Index i = 0; i < np; ++i)
        if (!finite_state(v[i].squaredNorm(), x[i], rho[i])) tr.offenders.push_back(i);
      tr.criterion = "non_finite";
      tr.reason = fmt::format("non_finite: {} particles (first: {}) have a NaN or infinite position, velocity or density",
                              tr.offenders.size(), tot.worst);
      return tr;
    }
    if (health_.max_speed_over_c > 0) {
      auto it = sim.globals.find("c_sound");
      const double lim = it != sim.globals.end() ? health_.max_speed_over_c * it->second : kInf;
      if (tot.max_speed > lim) {
        for (Index i = 0; i < np; ++i)
          if (v[i].norm() > lim) tr.offenders.push_back(i);
        tr.criterion = "speed_above_sound";
        tr.reason = fmt::format("speed_above_sound: {} particles faster than {:g} x c = {:.4g}; particle {} moves at {:.4g}",
                                tr.offenders.size(), health_.max_speed_over_c, lim, tot.worst, tot.max_speed);
        return tr;
      }
    }
    if (health_.ke_growth > 0 && ke_ref_ > 0 && tot.ke > health_.ke_growth * ke_ref_) {
      // The fastest particles carry the growth: those above half the maximum speed (at most 1000).
      std::vector<std::pair<double, Index>> fast;
      for (Index i = 0; i < np; ++i)
        if (v[i].norm() > 0.5 * tot.max_speed) fast.push_back({-v[i].norm(), i});
      std::sort(fast.begin(), fast.end());
      for (std::size_t k = 0; k < fast.size() && k < 1000; ++k) tr.offenders.push_back(fast[k].second);
      tr.criterion = "ke_growth";
      tr.reason = fmt::format("ke_growth: kinetic energy {:.4g} exceeds {:g} x its reference {:.4g}", tot.ke, health_.ke_growth, ke_ref_);
      return tr;
    }
    if (health_.min_distance_over_dx > 0 && check_clumping(tr)) return tr;
    if (health_.mixing_fraction > 0 && sim.phases.size() > 1) {
      auto mixed = mixed_particles(sim, health_.mixing_share);
      const double frac = static_cast<double>(mixed.size()) / std::max<Index>(1, np);
      if (mixed0_ < 0) mixed0_ = frac;
      if (frac - mixed0_ > health_.mixing_fraction) {
        tr.offenders = std::move(mixed);
        tr.criterion = "mixing";
        tr.reason = fmt::format("mixing: {:.3g}% of the particles sit inside another fluid (more than {:g}% of their neighbours "
                                "of another phase), up from {:.3g}% at the start, more than the allowed {:g}%",
                                100 * frac, 100 * health_.mixing_share, 100 * mixed0_, 100 * health_.mixing_fraction);
        return tr;
      }
    }
    return tr;
  }

  bool check_clumping(Trip& tr) const {
    const double lim = health_.min_distance_over_dx * sim.dx;
    double rmin = kInf;
    const NeighbourList<D>& nl = sim.neighbours.pairs();
    for (Index i = 0; i < nl.particles(); ++i)
      for (Index k = nl.offsets[i]; k < nl.ends[i]; ++k)
        if (nl.j[k] != i) {
          rmin = std::min(rmin, nl.r[k]);
          if (nl.r[k] < lim && nl.j[k] > i) { tr.offenders.push_back(i); tr.offenders.push_back(nl.j[k]); }
        }
    if (rmin < lim) {
      tr.criterion = "clumping";
      tr.reason = fmt::format("clumping: {} pairs closer than {:g} dx; the closest are {:.3g} dx apart", tr.offenders.size() / 2,
                              health_.min_distance_over_dx, rmin / sim.dx);
      return true;
    }
    tr.offenders.clear();
    return false;
  }

  // The offending particles and their neighbours, with a field `offender` (1 tripped the check, 0 neighbour).
  std::string dump_offenders(const Trip& tr) {
    if (tr.offenders.empty()) return "";
    std::vector<char> mark(sim.store.size(), 0);
    for (Index i : tr.offenders) mark[i] = 2;
    const NeighbourList<D>& nl = sim.neighbours.pairs();
    if (nl.particles() == sim.store.size())
      for (Index i : tr.offenders)
        for (Index k = nl.offsets[i]; k < nl.ends[i]; ++k)
          if (!mark[nl.j[k]]) mark[nl.j[k]] = 1;
    std::vector<Index> subset;
    for (Index i = 0; i < sim.store.size(); ++i)
      if (mark[i]) subset.push_back(i);
    Snapshot snap = take_snapshot(sim.store, &subset);
    Snapshot::Array a{"offender", "Int32", 1, std::vector<char>(subset.size() * sizeof(std::int32_t))};
    auto* o = reinterpret_cast<std::int32_t*>(a.bytes.data());
    for (std::size_t k = 0; k < subset.size(); ++k) o[k] = mark[subset[k]] == 2;
    snap.arrays.push_back(std::move(a));
    const std::string path = dir_ + "/unstable_particles.vtu";
    write_vtu(path, snap);
    return path;
  }

  bool tripped(const Trip& tr) {
    if (!tr.tripped()) return false;
    status_ = "unstable";
    reason_ = tr.reason;
    fail_t_ = sim.t;
    fail_step_ = sim.step;
    return true;
  }

  // The initial state: from the restart's checkpoint or evaluated, checked, and written at t = 0.
  void start() {
    if (!opt_.restart.empty()) {
      read_checkpoint(opt_.restart, sim);  // rates of the last evaluation come with the fields
    } else {
      sim.evaluate();
      sim.init_integrator();
    }
    const Totals<D> tot = totals(sim);
    ke_ref_ = health_.ke_reference == 0 ? tot.ke : health_.ke_reference;
    trip_ = check(tot);
    if (trip_.tripped()) {
      status_ = "unstable";
      reason_ = trip_.reason;
      fail_t_ = 0;
      fail_step_ = 0;
      return;
    }
    output(tot);
    healthy_ = checkpoint_bytes(sim);
    healthy_t_ = sim.t;
  }

  void step_loop() {
    const double eps_t = 1e-12 * std::max(1.0, sim.tf);
    double next_ckpt = opt_.checkpoint_every > 0 ? sim.t + opt_.checkpoint_every : kInf;
    double next_out = out_every_;
    while (next_out <= sim.t + eps_t) next_out += out_every_;
    if (!(metrics_every_ > 0)) {
      const auto it = sim.globals.find("c_sound");
      const double L = sim.domain.length().maxCoeff();
      metrics_every_ = it != sim.globals.end() && it->second > 0 ? std::min(out_every_, L / (20 * it->second)) : out_every_;
    }
    double next_sample = sim.t + metrics_every_;
    // timings_s covers the step loop, the span of loop_s: the set-up (first neighbour build, first
    // touch of the pair arrays, the initial evaluation and output) is reported apart, as it is not
    // a cost per step (at 1e6 particles it was 9 of the 20 s a 100-step run spent in neighbours).
    setup_timers_ = sim.timers;
    loop_start_ = std::chrono::steady_clock::now();
    Progress progress(opt_.progress, sim.t, sim.tf, loop_start_);
    constexpr long kOutputTail = 2;  // steps after an output counted as overlapped (its caches' wake)
    long since_output = 0;
    while (status_ == "completed" && sim.t < sim.tf - eps_t && (sim.max_steps == 0 || sim.step < sim.max_steps)) {
      const int every = sim.neighbours.settings().reorder_every;
      if (every > 0 && sim.step % every == 0) sim.reorder_if_disordered();
      const auto step_start = std::chrono::steady_clock::now();
      const bool writing = vtks_->busy();
      sim.dt = sim.next_dt();
      {
        ScopedTimer tm(sim.timers["step"]);
        sim.advance(sim.dt);
      }
      sim.t += sim.dt;
      ++sim.step;
      const Totals<D> tot = totals(sim);
      trip_ = check(tot);
      if (tripped(trip_)) break;
      overlap_.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count(),
                   writing || since_output < kOutputTail || vtks_->busy());
      ++since_output;
      if (!sim.metrics.empty() && sim.t >= next_sample - eps_t) {
        {
          ScopedTimer tm(sim.timers["output"]);
          sample_metrics();
        }
        while (next_sample <= sim.t + eps_t) next_sample += metrics_every_;
      }
      if (sim.t >= next_out - eps_t || sim.t >= sim.tf - eps_t) {
        output(tot);
        since_output = 0;
        while (next_out <= sim.t + eps_t) next_out += out_every_;
        ScopedTimer tm(sim.timers["output"]);
        healthy_ = checkpoint_bytes(sim);
        healthy_t_ = sim.t;
      }
      if (sim.t >= next_ckpt - eps_t || (opt_.checkpoint_every > 0 && sim.t >= sim.tf - eps_t)) {
        write_checkpoint(ckpt_, sim);
        while (next_ckpt <= sim.t + eps_t) next_ckpt += opt_.checkpoint_every;
      }
      if (StopSignals::received()) {
        status_ = "interrupted";
        reason_ = StopSignals::name();
        exit_code_ = StopSignals::exit_code();
        write_checkpoint(ckpt_, sim);
        break;
      }
      progress.update(sim.step, sim.t, sim.dt, eps_t);
    }
    progress.clear();
  }

  // The progress line on a terminal, or a log line at every tenth of the simulated time otherwise
  // (a log file, a batch job).
  class Progress {
   public:
    using clock = std::chrono::steady_clock;
    Progress(bool on, double t, double tf, clock::time_point start)
        : on_(on), tty_(on && isatty(STDERR_FILENO)), tf_(tf), next_log_(t + 0.1 * tf), start_(start), last_(start) {}
    void update(long step, double t, double dt, double eps_t) {
      const auto now = clock::now();
      const double el = std::chrono::duration<double>(now - start_).count();
      if (on_ && !tty_ && t >= next_log_ - eps_t) {
        spdlog::info("step {} t = {:.5g} ({:.0f}%) dt = {:.3g}, {:.1f} steps/s, ETA {:.0f} s", step, t, 100 * t / tf_, dt,
                     step / std::max(el, 1e-9), t > 0 ? el * (tf_ - t) / t : 0.0);
        while (next_log_ <= t + eps_t) next_log_ += 0.1 * tf_;
      }
      if (tty_ && now - last_ > std::chrono::milliseconds(500)) {
        last_ = now;
        fmt::print(stderr, "\rstep {:>7}  t = {:<10.5g} dt = {:<10.3g} {:>8.1f} steps/s  ETA {:>6.0f} s   ", step, t, dt, step / el,
                   t > 0 ? el * (tf_ - t) / t : 0);
      }
    }
    void clear() const {
      if (tty_) fmt::print(stderr, "\r{:<90}\r", "");
    }

   private:
    bool on_, tty_;
    double tf_, next_log_;
    clock::time_point start_, last_;
  };

  // After the loop: the last checkpoint, the unstable run's offenders and healthy state, the files closed.
  void finish() {
    if (opt_.checkpoint_every > 0 && status_ == "completed") write_checkpoint(ckpt_, sim);
    if (status_ == "unstable") {
      offenders_file_ = dump_offenders(trip_);
      if (!healthy_.empty()) {
        write_file_atomic(ckpt_, healthy_);
        checkpoint_t_ = healthy_t_;
      }
    }
    loop_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start_).count();
    const auto drain_start = std::chrono::steady_clock::now();
    vtks_->wait();
    drain_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - drain_start).count();
    series_.close();
    fs::rename(dir_ + "/series.csv.tmp", dir_ + "/series.csv");
    mcsv_.close();
    fs::rename(dir_ + "/metrics.csv.tmp", dir_ + "/metrics.csv");
    wall_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  // Output's whole cost to the run: its own time in the loop, what it slowed the steps beside it
  // by, and the wait for the last file; as a fraction of the run without it.
  json output_cost(const json& timings) const {
    const double out_in_loop = timings.value("output", 0.0), out_excess = overlap_.excess_s();
    const double out_total = out_in_loop + out_excess + drain_s_;
    return {
        {"in_loop_s", out_in_loop},
        {"overlap_steps", overlap_.steps()},
        {"overlap_excess_s", out_excess},
        {"drain_s", drain_s_},
        {"total_s", out_total},
        {"of_run_without", loop_s_ + drain_s_ - out_total > 0 ? json(out_total / (loop_s_ + drain_s_ - out_total)) : json(nullptr)},
    };
  }

  json write_summary() {
    json metrics = json::object();
    json warnings = json::array();
    for (auto& m : sim.metrics) {
      auto names = m.metric->names();
      auto vals = m.metric->final_values();
      for (std::size_t k = 0; k < names.size() && k < vals.size(); ++k)
        metrics[names[k]] = std::isfinite(vals[k]) ? json(vals[k]) : json(nullptr);
      for (auto& w : m.metric->warnings()) {
        warnings.push_back("metric " + m.id + ": " + w);
        spdlog::warn("{}: metric {}: {}", sim.name, m.id, w);
      }
    }
    json timings = json::object(), setup_timings = json::object();
    for (auto& [k, v] : sim.timers) {
      const auto it = setup_timers_.find(k);
      const double before = it == setup_timers_.end() ? 0.0 : it->second;
      timings[k] = v - before;
      if (before > 0) setup_timings[k] = before;
    }
    const Index n = sim.store.size();
    json summary = {
        {"scene", sim.name},
        {"scene_file", sim.scene_file},
        {"scheme", sim.scheme_name},
        {"kernel", sim.kernel_id},
        {"dim", D},
        {"particles", n},
        {"steps", sim.step},
        {"t_end", sim.t},
        {"wall_s", wall_},
        {"loop_s", loop_s_},
        {"metrics_every", sim.metrics.empty() ? json(nullptr) : json(metrics_every_)},
        {"neighbour_rebuilds", sim.neighbours.counts().rebuilds},
        {"reorders", sim.neighbours.counts().reorders},
        {"reorders_skipped", sim.neighbours.counts().reorders_skipped},
        {"momentum_drift_rel", p_scale_ > 0 ? json(p_drift_ / p_scale_) : json(nullptr)},
        {"restarted_from", opt_.restart.empty() ? json(nullptr) : json(opt_.restart)},
        {"checkpoint", fs::exists(ckpt_) ? json(fs::absolute(ckpt_).string()) : json(nullptr)},
        {"us_per_particle_step", sim.step > 0 ? 1e6 * loop_s_ / (static_cast<double>(n) * sim.step) : 0.0},
        {"threads", threads_},
        {"openmp_env", openmp_env()},
        {"status", status_},
        {"unstable_reason", reason_.empty() ? json(nullptr) : json(reason_)},
        {"unstable_time", fail_t_ >= 0 ? json(fail_t_) : json(nullptr)},
        {"unstable_step", fail_step_ >= 0 ? json(fail_step_) : json(nullptr)},
        {"unstable_criterion", trip_.tripped() ? json(trip_.criterion) : json(nullptr)},
        {"unstable_particles", offenders_file_.empty() ? json(nullptr) : json(fs::absolute(offenders_file_).string())},
        {"checkpoint_t", checkpoint_t_ >= 0 ? json(checkpoint_t_) : json(nullptr)},
        {"metrics", metrics},
        {"warnings", warnings},
        {"timings_s", timings},
        {"output_cost", output_cost(timings)},
        {"setup_s", std::chrono::duration<double>(loop_start_ - t_build_).count()},
        {"setup_timings_s", setup_timings},
        {"fields", sim.store.names()},
        {"bytes_per_particle", static_cast<double>(sim.bytes()) / n},
        {"git_revision", git_revision()},
        {"output_dir", fs::absolute(dir_).string()},
    };
    write_file_atomic(dir_ + "/summary.json", summary.dump(2) + "\n");
    return summary;
  }

  // One line: every metric K with a K_exact twin as "K = measured vs exact (error)", then the rest.
  void print_verdict(const json& summary) const {
    const json& metrics = summary["metrics"];
    std::string cmp, rest;
    for (auto& [k, v] : metrics.items()) {
      if (!v.is_number()) continue;
      const double val = v.template get<double>();
      if (metrics.contains(k + "_exact") && metrics[k + "_exact"].is_number()) {
        const double ex = metrics[k + "_exact"].template get<double>();
        cmp += fmt::format("{}{} = {:.4g} vs exact {:.4g} ({:+.2f}%)", cmp.empty() ? "" : ", ", k, val, ex, 100 * (val - ex) / ex);
      } else if (k.size() < 6 || (k.compare(k.size() - 6, 6, "_exact") != 0 && k.find("_rel_err") == std::string::npos)) {
        rest += fmt::format(" {}={:.4g}", k, val);
      }
    }
    fmt::print("{} [{}]: {}{}{}; {} particles, {} steps, t = {:.4g}, {:.1f} s ({:.3g} us/particle-step);{} -> {}\n", sim.name,
               sim.scheme_name, status_, cmp.empty() ? "" : ": ", cmp, sim.store.size(), sim.step, sim.t, wall_,
               summary["us_per_particle_step"].template get<double>(), rest, fs::absolute(dir_).string());
    if (!reason_.empty()) fmt::print("  reason: {}\n", reason_);
    for (auto& w : summary["warnings"]) fmt::print("  warning: {}\n", w.template get<std::string>());
    if (!offenders_file_.empty())
      fmt::print("  offending particles and their neighbours: {}; last healthy state (t = {:.4g}): {}\n",
                 fs::absolute(offenders_file_).string(), checkpoint_t_, fs::absolute(ckpt_).string());
  }
};

template <int D>
int run_impl(const SceneSource& src, const RunOptions& opt) {
  return Runner<D>(src, opt).run();
}

SceneSource load(const RunOptions& opt) {
  for (auto& p : opt.plugins) Registry::instance().load_library(p, "--plugin", "");
  if (!opt.restart.empty()) return load_scene_json(checkpoint_scene(opt.restart), opt.restart, opt.sets);
  return load_scene(opt.scene, opt.sets);
}

}  // namespace

int run_scene(const RunOptions& opt) {
  // Default: the cores this process may use (affinity, cgroup quota), not the host's, unless OMP_NUM_THREADS says.
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  else if (!std::getenv("OMP_NUM_THREADS")) omp_set_num_threads(usable_cores());
  SceneSource src = load(opt);
  return scene_dim(src) == 2 ? run_impl<2>(src, opt) : run_impl<3>(src, opt);
}

std::string check_scene(const RunOptions& opt) {
  SceneSource src = load(opt);
  json resolved = scene_dim(src) == 2 ? build_simulation<2>(src)->resolved : build_simulation<3>(src)->resolved;
  read_health(src.scene.value("health", json::object()), src.scene_file);
  return resolved.dump(2);
}

}  // namespace meniscus
