#pragma once
// y = a + c * rate over every integrated pair of a given kind; shared by the integrators.
#include <meniscus/plugin_kinds.hpp>

namespace meniscus::integrate {

// For each pair p (optionally only those with state != "x" or == "x"):
//   state = base(state) + c * rate, where base is the field named `prefix + state` or the state itself.
template <int D>
void axpy(const IntegratorContext<D>& st, const IntegratedPair& p, const std::string& base_prefix, double c) {
  const Index n = st.n();
  const std::string base = base_prefix.empty() ? p.state : p.state + base_prefix;
  if (p.kind == FieldKind::Vector) {
    Vec<D>* y = st.vector(p.state);
    const Vec<D>* y0 = st.vector(base);
    const Vec<D>* r = st.vector(p.rate);
    for_each_particle(n, [&](Index i) { y[i] = y0[i] + c * r[i]; });
  } else {
    double* y = st.scalar(p.state);
    const double* y0 = st.scalar(base);
    const double* r = st.scalar(p.rate);
    for_each_particle(n, [&](Index i) { y[i] = y0[i] + c * r[i]; });
  }
}

template <int D>
void save(const IntegratorContext<D>& st, const IntegratedPair& p, const std::string& suffix) {
  const Index n = st.n();
  if (p.kind == FieldKind::Vector) {
    const Vec<D>* y = st.vector(p.state);
    Vec<D>* y0 = st.vector(p.state + suffix);
    for_each_particle(n, [&](Index i) { y0[i] = y[i]; });
  } else {
    const double* y = st.scalar(p.state);
    double* y0 = st.scalar(p.state + suffix);
    for_each_particle(n, [&](Index i) { y0[i] = y[i]; });
  }
}

}  // namespace meniscus::integrate
