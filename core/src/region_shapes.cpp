#include "scene_input.hpp"

namespace meniscus::detail {

namespace {

template <int D>
void read_box(const ShapeKeys& k, const Domain<D>& dom, RegionGeometry<D>& g) {
  g.a = need_vec<D>(k.need("min"), k.file, k.ptr + "/min");
  g.b = need_vec<D>(k.need("max"), k.file, k.ptr + "/max");
  for (int q = 0; q < D; ++q) {
    if (!(g.b[q] > g.a[q])) throw InputError(k.file, k.ptr + "/max/" + std::to_string(q), "a value above min", fmt::format("{}", g.b[q]));
    if (g.b[q] <= dom.lo[q] || g.a[q] >= dom.hi[q])
      throw InputError(k.file, k.ptr, fmt::format("a box overlapping the domain [{:g}, {:g}] along axis {}", dom.lo[q], dom.hi[q], q),
                       fmt::format("a box outside it, [{:g}, {:g}]", g.a[q], g.b[q]));
  }
}

template <int D>
void read_ball(const ShapeKeys& k, const Domain<D>& dom, RegionGeometry<D>& g) {
  if ((k.shape == "circle") != (D == 2))
    throw InputError(k.file, k.ptr + "/shape", D == 2 ? "circle (dim 2)" : "sphere (dim 3)", "'" + k.shape + "'");
  g.a = need_vec<D>(k.need("center"), k.file, k.ptr + "/center");
  g.radius = k.need("radius").template get<double>();
  for (int q = 0; q < D; ++q)
    if (g.a[q] + g.radius <= dom.lo[q] || g.a[q] - g.radius >= dom.hi[q])
      throw InputError(k.file, k.ptr,
                       fmt::format("a {} overlapping the domain [{:g}, {:g}] along axis {}", k.shape, dom.lo[q], dom.hi[q], q),
                       fmt::format("one outside it, [{:g}, {:g}] (centre {:g}, radius {:g})", g.a[q] - g.radius, g.a[q] + g.radius,
                                   g.a[q], g.radius));
}

template <int D>
Vec<D> unit(const ShapeKeys& k, const char* key) {
  Vec<D> v = need_vec<D>(k.need(key), k.file, k.ptr + "/" + key);
  if (!(v.norm() > 0)) throw InputError(k.file, k.ptr + "/" + key, "a non-zero vector", "zero");
  return v.normalized();
}

template <int D>
void read_half_space(const ShapeKeys& k, const Domain<D>&, RegionGeometry<D>& g) {
  g.a = need_vec<D>(k.need("point"), k.file, k.ptr + "/point");
  g.b = unit<D>(k, "normal");
}

// A half space whose boundary plane is displaced along its normal by A cos(2 pi s / lambda), s the
// distance from `point` along `direction`: inside (x - p).n <= A cos(k (x - p).d).
template <int D>
void read_wave(const ShapeKeys& k, const Domain<D>& dom, RegionGeometry<D>& g) {
  read_half_space<D>(k, dom, g);
  g.d = unit<D>(k, "direction");
  if (std::abs(g.d.dot(g.b)) > 1e-9)
    throw InputError(k.file, k.ptr + "/direction", "a direction orthogonal to the normal", fmt::format("one at cos = {:g} to it", g.d.dot(g.b)));
  g.amp = k.need("amplitude").template get<double>();
  g.kwave = 2 * kPi / k.need("wavelength").template get<double>();
}

template <int D>
void read_nothing(const ShapeKeys&, const Domain<D>&, RegionGeometry<D>&) {}

template <int D>
bool in_box(const RegionGeometry<D>& g, const Domain<D>&, const Vec<D>& x) {
  return (x.array() >= g.a.array()).all() && (x.array() < g.b.array()).all();
}
template <int D>
bool in_ball(const RegionGeometry<D>& g, const Domain<D>& dom, const Vec<D>& x) {
  return dom.separation(x, g.a).norm() < g.radius;  // periodic-aware: a drop may straddle the box's edge
}
template <int D>
bool in_half_space(const RegionGeometry<D>& g, const Domain<D>&, const Vec<D>& x) {
  return (x - g.a).dot(g.b) <= 0;
}
template <int D>
bool in_wave(const RegionGeometry<D>& g, const Domain<D>&, const Vec<D>& x) {
  return (x - g.a).dot(g.b) <= g.amp * std::cos(g.kwave * (x - g.a).dot(g.d));
}
template <int D>
bool in_all(const RegionGeometry<D>&, const Domain<D>&, const Vec<D>&) {
  return true;
}

}  // namespace

template <int D>
const std::vector<RegionShape<D>>& region_shapes() {
  static const std::vector<RegionShape<D>> shapes = {
      {"box", "min <= x < max (keys min, max)", read_box<D>, in_box<D>},
      {"circle", "|x - center| < radius, periodic-aware (dim 2; keys center, radius)", read_ball<D>, in_ball<D>},
      {"sphere", "|x - center| < radius, periodic-aware (dim 3; keys center, radius)", read_ball<D>, in_ball<D>},
      {"half_space", "(x - point).normal <= 0 (keys point, normal)", read_half_space<D>, in_half_space<D>},
      {"wave", "(x - point).normal <= amplitude cos(2 pi (x - point).direction / wavelength)", read_wave<D>, in_wave<D>},
      {"all", "the whole domain", read_nothing<D>, in_all<D>},
  };
  return shapes;
}

template <int D>
const RegionShape<D>& region_shape(const std::string& name) {
  for (auto& s : region_shapes<D>())
    if (name == s.name) return s;
  throw std::logic_error("region shape '" + name + "' is not in the table");  // the "shape" key's choices come from it
}

template <int D>
std::string region_shape_names(const char* sep) {
  std::string out;
  for (auto& s : region_shapes<D>()) out += (out.empty() ? "" : sep) + std::string(s.name);
  return out;
}

template const std::vector<RegionShape<2>>& region_shapes<2>();
template const std::vector<RegionShape<3>>& region_shapes<3>();
template const RegionShape<2>& region_shape<2>(const std::string&);
template const RegionShape<3>& region_shape<3>(const std::string&);
template std::string region_shape_names<2>(const char*);
template std::string region_shape_names<3>(const char*);

}  // namespace meniscus::detail
