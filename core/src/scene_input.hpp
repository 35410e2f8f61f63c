#pragma once
// Helpers of the scene loader (core-internal): JSON checks that throw located InputErrors (dump_short
// is also what params.cpp and scene.cpp show of a wrong value), and the region shapes, a table of
// {name, doc, read, contains} that the loader validates and paints with.
#include <meniscus/error.hpp>
#include <meniscus/params.hpp>
#include <meniscus/types.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <vector>

namespace meniscus::detail {

inline std::string dump_short(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return std::string(v.type_name()) + " " + s;
}

inline const json& need_array(const json& v, const std::string& file, const std::string& ptr, const std::string& what,
                              bool nonempty = true) {
  if (!v.is_array()) throw InputError(file, ptr, "an array of " + what, dump_short(v));
  if (nonempty && v.empty()) throw InputError(file, ptr, "a non-empty array of " + what, "an empty array");
  return v;
}

template <int D>
Vec<D> need_vec(const json& v, const std::string& file, const std::string& ptr) {
  if (!v.is_array() || v.size() != static_cast<std::size_t>(D) ||
      !std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_number(); }))
    throw InputError(file, ptr, fmt::format("an array of {} numbers (the scene's dim)", D), dump_short(v));
  Vec<D> out;
  for (int k = 0; k < D; ++k) out[k] = v[k].get<double>();
  return out;
}

// A region's geometry, whatever its shape: each shape uses the members it needs.
template <int D>
struct RegionGeometry {
  Vec<D> a = Vec<D>::Zero(), b = Vec<D>::Zero(), d = Vec<D>::Zero();
  double radius = 0, amp = 0, kwave = 0;
};

// The region's validated keys, for a shape's `read`: `need` names the key and the shape when it is missing.
struct ShapeKeys {
  const Params& rp;
  const std::string& file;
  const std::string& ptr;  // JSON pointer of the region
  const std::string& shape;
  const json& need(const char* key) const {
    if (rp.raw(key).is_null()) throw InputError(file, ptr + "/" + key, std::string("'") + key + "' for shape " + shape, "nothing");
    return rp.raw(key);
  }
};

template <int D>
struct RegionShape {
  const char* name;
  const char* doc;
  // Validates the shape's keys against the domain and fills the geometry.
  void (*read)(const ShapeKeys&, const Domain<D>&, RegionGeometry<D>&);
  // Whether a lattice point lies inside; called once per point and region at set-up only.
  bool (*contains)(const RegionGeometry<D>&, const Domain<D>&, const Vec<D>&);
};

template <int D>
const std::vector<RegionShape<D>>& region_shapes();

// The shape of that name: one of region_shapes(), which the region's "shape" key is validated against.
template <int D>
const RegionShape<D>& region_shape(const std::string& name);

// "box | circle | ...": the shapes' names, for the "shape" key's documentation.
template <int D>
std::string region_shape_names(const char* sep);

}  // namespace meniscus::detail
