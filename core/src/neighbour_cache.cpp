#include <meniscus/neighbour_cache.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace meniscus {

template <int D>
void NeighbourCache<D>::configure(const Domain<D>& domain, const Domain<D>& search_domain, double support_radius, Settings s) {
  // The skin is trimmed where it would push the list radius past half a periodic box.
  for (int k = 0; k < D; ++k)
    if (domain.periodic[k]) s.skin_max = std::min(s.skin_max, std::max(0.0, 0.5 * domain.length()[k] / support_radius - 1));
  s.skin = std::min(s.skin, s.skin_max);
  s.skin_min = std::min(s.skin_min, s.skin_max);
  settings_ = s;
  domain_ = domain;
  support_radius_ = support_radius;
  ordering_ = std::make_unique<NeighbourSearch<D>>(search_domain, support_radius * (1 + s.skin));
  search_ = std::make_unique<NeighbourSearch<D>>(search_domain, support_radius * (1 + s.skin), s.reorder_every > 0 ? ordering_->radius() : 0);
  skin_ = s.skin;
  nl_.classes.clear();
  class_used_.clear();
  list_valid_ = false;
}

template <int D>
void NeighbourCache<D>::add_class(double h, double support, bool kernel_values) {
  nl_.classes.push_back({h, support, {}, {}, {}});
  class_used_.push_back(kernel_values);
}

template <int D>
bool NeighbourCache<D>::moved_past_skin(const Vec<D>* x, Index n) {
  // Pairs can only enter the support once some particle has moved half the skin.
  const double limit2 = std::pow(0.5 * skin_ * support_radius_, 2);
  // The largest displacement since the build, by minimum image, from plain arrays so that the loop
  // vectorises. Only the rebuild schedule depends on it, not the pairs.
  static_assert(sizeof(Vec<D>) == D * sizeof(double), "positions must be D packed doubles");
  const double* const xa = x[0].data();
  const double* const xb = x_built_[0].data();
  double L[D];
  bool per[D];
  for (int k = 0; k < D; ++k) {
    L[k] = domain_.hi[k] - domain_.lo[k];
    per[k] = domain_.periodic[k];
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
  measured_.moved_max = std::sqrt(worst);
  return worst >= limit2;
}

template <int D>
double NeighbourCache<D>::refresh(const Vec<D>* x, Index n) {
  using clock = std::chrono::steady_clock;
  const bool rebuild = !list_valid_ || static_cast<Index>(x_built_.size()) != n || moved_past_skin(x, n);
  if (rebuild) {
    if (settings_.adapt_skin) tune_skin();
    const auto t0 = clock::now();
    search_->build(x, n, verlet_, false);
    measured_.build_s = std::chrono::duration<double>(clock::now() - t0).count();
    x_built_.assign(x, x + n);
    list_valid_ = true;
    ++counts_.rebuilds;
    measured_.evals_since_build = 0;
    measured_.moved_max = 0;
  }
  ++measured_.evals_since_build;
  ++measured_.evals_since_reorder;
  // Every pass then loops over the pairs inside the support only, not over the skin's, whose
  // kernel values are exactly zero. A narrower kernel's passes walk their own band of each row (see
  // partition_classes). The kernel values come with the pairs, but are timed apart from them.
  const auto t1 = clock::now();
  const double kernel_s = search_->select_classes(x, n, verlet_, support_radius_, nl_, kernel_, class_used_);
  measured_.select_s = std::chrono::duration<double>(clock::now() - t1).count() - kernel_s;
  return kernel_s;
}

template <int D>
void NeighbourCache<D>::tune_skin(const Measured& m) {
  // Only once a whole list lifetime has been measured (build time, select time, displacement).
  if (!(m.build_s > 0) || !(m.select_s > 0) || m.evals_since_build < 1) return;
  const double rate = m.moved_max / m.evals_since_build;  // the fastest particle, per evaluation
  // A list lives at most until the next reorder forces a rebuild: as long as the last interval
  // between reorders, or as the one running now if that is longer. A due reorder that found the
  // particles in order (reorder_if_disordered) forced nothing, so the running interval spans it; the
  // last interval alone would stay at the run's opening one (the set-up's few evaluations) for as
  // long as the reorders are skipped, and the tune would see every list die within it.
  const double cap = settings_.reorder_every > 0 && m.evals_per_reorder > 0
                         ? static_cast<double>(std::max(m.evals_per_reorder, m.evals_since_reorder))
                         : 1e6;
  const double now = std::pow(1 + skin_, D);
  auto cost_of = [&](double s) {
    const double life = rate > 0 ? std::clamp(0.5 * s * support_radius_ / rate, 1.0, cap) : cap;
    return std::pow(1 + s, D) / now * (m.select_s + m.build_s / life);
  };
  double best = skin_, best_cost = kInf;
  for (int q = 0;; ++q) {
    const double s = settings_.skin_min + 0.01 * q;
    if (s > settings_.skin_max + 1e-12) break;
    const double cost = cost_of(s);
    if (cost < best_cost) {
      best_cost = cost;
      best = s;
    }
  }
  // At most halved per build: a flow that starts from rest accelerates, so the lifetime just measured
  // overstates the next one, and a skin cut to the minimum was rebuilt again within a few steps.
  if (best < 0.5 * skin_) {
    best = std::max(settings_.skin_min, 0.01 * std::round(50.0 * skin_));
    best_cost = cost_of(best);
  }
  // Kept unless another skin is clearly cheaper: the measured times are noisy, and each change
  // regrids the search.
  if (std::abs(best - skin_) > 1e-9 && best_cost < 0.95 * cost_of(skin_)) set_skin(best);
}

template <int D>
void NeighbourCache<D>::set_skin(double s) {
  skin_ = s;
  // On the reordering's grid while the list radius fits its cells: the rows of a full build then
  // come out sorted (see build()), which saves more than the wider cells' extra candidates cost.
  const double min_cell = settings_.reorder_every > 0 ? ordering_->radius() : 0;
  search_->set_radius(support_radius_ * (1 + skin_), min_cell);
}

template <int D>
void NeighbourCache<D>::reorder(ParticleStore<D>& store) {
  measured_.evals_per_reorder = measured_.evals_since_reorder;
  measured_.evals_since_reorder = 0;
  domain_.wrap(store.vector("x"), store.size());
  store.permute(ordering_->morton_order(store.vector("x"), store.size()));
  list_valid_ = false;
  ++counts_.reorders;
}

template <int D>
bool NeighbourCache<D>::reorder_if_disordered(ParticleStore<D>& store) {
  const Index n = store.size();
  // Particles within a cell stay within a few cells' span of the indices: the passes' gathers keep
  // their locality, and a reordering (a sort, every column moved, a full neighbour build) would buy
  // nothing.
  if (n > 0 && static_cast<double>(ordering_->extra_cell_runs(store.vector("x"), n)) < settings_.reorder_tolerance * static_cast<double>(n)) {
    ++counts_.reorders_skipped;
    return false;
  }
  reorder(store);
  return true;
}

template <int D>
void NeighbourCache<D>::save(nlohmann::json& header, std::string& blobs, Index n) const {
  const bool have_built = list_valid_ && static_cast<Index>(x_built_.size()) == n;
  if (have_built) blobs.append(reinterpret_cast<const char*>(x_built_.data()->data()), static_cast<std::size_t>(n) * D * sizeof(double));
  header["x_built"] = have_built;
  header["rebuilds"] = counts_.rebuilds;
  header["reorders"] = counts_.reorders;
  header["reorders_skipped"] = counts_.reorders_skipped;
  header["skin"] = skin_;
}

template <int D>
void NeighbourCache<D>::restore(const nlohmann::json& h, const std::function<void(void*, std::size_t)>& take, const Vec<D>* x, Index n) {
  counts_.rebuilds = h.at("rebuilds").get<long>();
  counts_.reorders = h.value("reorders", 0L);  // absent from checkpoints written before they were counted
  counts_.reorders_skipped = h.value("reorders_skipped", 0L);
  list_valid_ = false;
  // The skin the list was built with (adapt_skin may have changed it): x may have moved up to half
  // of it from x_built.
  if (h.contains("skin") && h.at("skin").is_number() && h.at("skin").get<double>() != skin_) set_skin(h.at("skin").get<double>());
  if (!h.at("x_built").get<bool>()) return;
  std::vector<Vec<D>> xb(n);
  take(xb.data()->data(), static_cast<std::size_t>(n) * D * sizeof(double));
  search_->build(xb.data(), n, verlet_, false);
  x_built_ = std::move(xb);
  list_valid_ = true;
  search_->select_classes(x, n, verlet_, support_radius_, nl_, kernel_, class_used_);
}

template class NeighbourCache<2>;
template class NeighbourCache<3>;

}  // namespace meniscus
