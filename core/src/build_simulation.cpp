// The scene loader: a validated scene and scheme become a Simulation, one section at a time (see
// SceneBuilder::build for the order; a later section may use what an earlier one set).
#include "scene_input.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/simulation.hpp>

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>

namespace fs = std::filesystem;

namespace meniscus {

using detail::dump_short;
using detail::need_array;
using detail::need_vec;

namespace {

using T = ParamType;

// Splits {"type": id, ...} or "id" into (id, parameters).
std::pair<std::string, json> plugin_ref(const json& v, const std::string& file, const std::string& ptr) {
  if (v.is_string()) return {v.get<std::string>(), json::object()};
  if (v.is_object() && v.contains("type") && v["type"].is_string()) return {v["type"].get<std::string>(), v};
  if (v.is_object()) throw InputError(file, ptr + "/type", "a plugin id (string)", v.contains("type") ? dump_short(v["type"]) : "nothing");
  throw InputError(file, ptr, "a plugin id (string) or an object with \"type\"", dump_short(v));
}

// Replaces "$name" values by the scene's constants.
json substitute(json params, const json& constants, const std::string& file, const std::string& ptr) {
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!it->is_string()) continue;
    const std::string s = it->get<std::string>();
    if (s.size() < 2 || s[0] != '$') continue;
    const std::string name = s.substr(1);
    if (!constants.contains(name)) {
      std::vector<std::string> keys;
      for (auto c = constants.begin(); c != constants.end(); ++c) keys.push_back(c.key());
      throw InputError(file, ptr + "/" + it.key(), "a constant defined in the scene's (or the scheme's) \"constants\"", "'" + s + "'",
                       nearest_names(name, keys));
    }
    *it = constants.at(name);
  }
  return params;
}

// Runs a plugin's constructor (or setup, or a first sample) so that an InputError it throws without a
// file is located: `file` and, for a pointer relative to the plugin's own object, `base` in front.
// Plugins name either a key of their own object ("/g") or a scene key ("/gravity", "/metrics").
template <class F>
auto located(const std::string& file, const std::string& base, const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    if (!e.file.empty()) throw;
    std::string ptr = e.pointer;
    if (ptr.empty() || ptr == "/") ptr = base;
    else if (!base.empty() && ptr.rfind(base, 0) != 0 && ptr.rfind("/gravity", 0) != 0 && ptr.rfind("/fluids", 0) != 0 &&
             ptr.rfind("/surface_tension", 0) != 0 && ptr.rfind("/metrics", 0) != 0 && ptr.rfind("/regions", 0) != 0 &&
             ptr.rfind("/domain", 0) != 0)
      ptr = base + ptr;
    else if (ptr == "/metrics" && base.rfind("/metrics/", 0) == 0)
      ptr = base;  // a metric names the list; the entry is more precise
    throw InputError(file, ptr, e.expected.find(what) == std::string::npos ? e.expected + " (" + what + ")" : e.expected, e.found,
                     e.suggestions);
  }
}

void load_libraries(const json& list, const std::string& file, const std::string& ptr) {
  need_array(list, file, ptr, "paths of plugin libraries", false);
  const fs::path base = file.empty() ? fs::current_path() : fs::path(file).parent_path();
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (!list[k].is_string()) throw InputError(file, ptr + "/" + std::to_string(k), "a path (string)", dump_short(list[k]));
    fs::path p(list[k].get<std::string>());
    std::error_code ec;
    if (p.is_relative() && fs::exists(base / p, ec)) p = base / p;
    Registry::instance().load_library(p.string(), file, ptr + "/" + std::to_string(k));
  }
}

// The index of the fluid called `name`, or an error at `ptr` with the nearest names.
int fluid_index(const PhaseTable& ph, const std::string& name, const std::string& file, const std::string& ptr) {
  auto it = std::find(ph.names.begin(), ph.names.end(), name);
  if (it == ph.names.end()) throw InputError(file, ptr, "the name of a fluid", "'" + name + "'", nearest_names(name, ph.names));
  return static_cast<int>(it - ph.names.begin());
}

template <int D>
class SceneBuilder {
 public:
  explicit SceneBuilder(const SceneSource& src)
      : sim_(std::make_unique<Simulation<D>>()), S_(*sim_), file(src.scene_file), sfile(src.scheme_file),
        sbase(sfile == file ? "/scheme" : ""), top(validate_params(scene_keys(), src.scene, file, "")),
        all_fields(scene_fields().begin(), scene_fields().end()) {}

  std::unique_ptr<Simulation<D>> build() {
    read_header();
    read_domain();
    read_fluids();
    read_surface_tension();
    read_walls();
    read_kernel();
    const json integrator = read_scheme();
    check_dataflow();
    read_integrator(integrator);
    read_metrics();
    read_time_and_neighbours();
    size_neighbour_search();
    paint_lattice(read_regions());
    set_up_equations();
    resolved.erase("plugins");
    resolved["plugins"] = top.raw("plugins");
    S_.resolved = resolved;
    check_time_step();
    probe_metrics();
    return std::move(sim_);
  }

 private:
  struct Region {
    const detail::RegionShape<D>* shape;
    detail::RegionGeometry<D> geo;
    int phase;
    double jitter = 0, rho = 0;
    bool wall = false;
    Vec<D> vel = Vec<D>::Zero();
    std::unique_ptr<Initializer<D>> init;
  };

  std::unique_ptr<Simulation<D>> sim_;
  Simulation<D>& S_;
  const std::string& file;   // the scene's file
  const std::string& sfile;  // the scheme's: the scene's own when it is inline
  const std::string sbase;   // JSON pointer of the scheme inside sfile
  Registry& reg = Registry::instance();
  Params top;
  json resolved, rscheme;       // resolved_scene.json, filled section by section
  json constants, scheme_constants;
  std::vector<FieldRef> all_fields;  // every field the store allocates
  std::vector<double> class_h;       // the distinct smoothing lengths of the equations (kernel classes)
  typename NeighbourCache<D>::Settings neighbour_settings;  // the scene's `neighbours` section
  Domain<D> search_domain;  // the domain grown by the wall layers: the neighbour search's box
  std::array<bool, D> wall_lo{}, wall_hi{};
  int wall_layers = -1;  // -1: enough layers to fill the largest kernel support (set by size_neighbour_search)
  int wall_phase = 0;
  json walls_resolved = json::object();
  std::array<long, D> band_lo{}, band_hi{};  // wall layers outside each face

  void read_header() {
    S_.scene_file = file;
    S_.scheme_file = sfile;
    resolved = top.values();
    S_.name = top.str("name");
    if (S_.name.empty() && !file.empty()) S_.name = fs::path(file).stem().string();
    resolved["name"] = S_.name;
    S_.dx = top.num("dx");
    S_.h = top.num("h_over_dx") * S_.dx;
    constants = top.raw("constants");
    if (!constants.is_object()) throw InputError(file, "/constants", "an object of named values", dump_short(constants));
    load_libraries(top.raw("plugins"), file, "/plugins");
  }

  void read_domain() {
    static const std::vector<ParamSpec> keys = {
        P("min", T::Vector, "lower corner"), P("max", T::Vector, "upper corner"),
        P("periodic", T::Any, "one boolean per axis (default: none periodic)").def(json::array()), };
    Params d = validate_params(keys, top.raw("domain"), file, "/domain");
    S_.domain.lo = need_vec<D>(d.raw("min"), file, "/domain/min");
    S_.domain.hi = need_vec<D>(d.raw("max"), file, "/domain/max");
    for (int k = 0; k < D; ++k) {
      if (!(S_.domain.hi[k] > S_.domain.lo[k]))
        throw InputError(file, "/domain/max/" + std::to_string(k), "a value above domain.min", fmt::format("{}", S_.domain.hi[k]));
      if (!std::isfinite(S_.domain.hi[k] - S_.domain.lo[k]))
        throw InputError(file, "/domain/max/" + std::to_string(k), "a domain length a double can hold",
                         fmt::format("{} - {}", S_.domain.hi[k], S_.domain.lo[k]));
    }
    const json& per = d.raw("periodic");
    if (per.is_array() && per.empty()) {
      S_.domain.periodic.fill(false);
    } else {
      if (!per.is_array() || per.size() != static_cast<std::size_t>(D) ||
          !std::all_of(per.begin(), per.end(), [](const json& e) { return e.is_boolean(); }))
        throw InputError(file, "/domain/periodic", fmt::format("an array of {} booleans", D), dump_short(per));
      for (int k = 0; k < D; ++k) S_.domain.periodic[k] = per[k].get<bool>();
    }
    json dr = d.values();
    dr["periodic"] = json::array();
    for (int k = 0; k < D; ++k) dr["periodic"].push_back(S_.domain.periodic[k]);
    resolved["domain"] = dr;
  }

  void read_fluids() {
    static const std::vector<ParamSpec> keys = {
        P("name", T::String, "fluid name used by regions and surface_tension"),
        P("rho0", T::Number, "reference density").unit("kg/m^3").min(0, true),
        P("nu", T::Number, "kinematic viscosity").unit("m^2/s").min(0).def(0.0),
        P("colour", T::Number, "colour-function value (default: 0 for the first fluid, 1 for the others)").optional(),
    };
    const json& fl = need_array(top.raw("fluids"), file, "/fluids", "fluid objects");
    json out = json::array();
    for (std::size_t k = 0; k < fl.size(); ++k) {
      const std::string ptr = "/fluids/" + std::to_string(k);
      Params f = validate_params(keys, fl[k], file, ptr);
      json fv = f.values();
      if (fv["colour"].is_null()) fv["colour"] = k == 0 ? 0.0 : 1.0;
      if (!fv["colour"].is_number()) throw InputError(file, ptr + "/colour", "a number", dump_short(fv["colour"]));
      f = Params(fv);
      const std::string nm = f.str("name");
      if (std::find(S_.phases.names.begin(), S_.phases.names.end(), nm) != S_.phases.names.end())
        throw InputError(file, ptr + "/name", "a fluid name not used before", "'" + nm + "' again");
      S_.phases.names.push_back(nm);
      S_.phases.rho0.push_back(f.num("rho0"));
      S_.phases.nu.push_back(f.num("nu"));
      S_.phases.colour.push_back(f.num("colour"));
      out.push_back(f.values());
    }
    resolved["fluids"] = out;
  }

  // sigma for each pair of fluids, at most one entry a pair.
  void read_surface_tension() {
    const std::size_t nph = S_.phases.names.size();
    S_.phases.sigma.assign(nph * nph, 0.0);
    static const std::vector<ParamSpec> st_keys = {
        P("between", T::Any, "the two fluids' names"),
        P("sigma", T::Number, "surface tension coefficient").unit("N/m").min(0),
    };
    const json& st = need_array(top.raw("surface_tension"), file, "/surface_tension", "{between, sigma} objects", false);
    const std::size_t npairs = nph * (nph - 1) / 2;
    std::vector<int> given_by(nph * nph, -1);  // which entry set each pair
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::string ptr = "/surface_tension/" + std::to_string(k);
      Params p = validate_params(st_keys, st[k], file, ptr);
      const json& b = p.raw("between");
      if (!b.is_array() || b.size() != 2 || !b[0].is_string() || !b[1].is_string())
        throw InputError(file, ptr + "/between", "two fluid names", dump_short(b));
      int ab[2];
      for (int q = 0; q < 2; ++q) ab[q] = fluid_index(S_.phases, b[q].get<std::string>(), file, ptr + "/between/" + std::to_string(q));
      if (ab[0] == ab[1]) throw InputError(file, ptr + "/between", "two different fluids", dump_short(b));
      if (const int prev = given_by[ab[0] * nph + ab[1]]; prev >= 0)
        throw InputError(file, ptr + "/between",
                         fmt::format("each pair of fluids at most once ({} fluids make {} pair{})", nph, npairs, npairs == 1 ? "" : "s"),
                         fmt::format("the pair '{}'/'{}' again (given by /surface_tension/{}); {} entries", S_.phases.names[ab[0]],
                                     S_.phases.names[ab[1]], prev, st.size()));
      given_by[ab[0] * nph + ab[1]] = given_by[ab[1] * nph + ab[0]] = static_cast<int>(k);
      S_.phases.sigma[ab[0] * nph + ab[1]] = S_.phases.sigma[ab[1] * nph + ab[0]] = p.num("sigma");
    }
  }

  // Solid walls (Adami, Hu & Adams 2012): layers of fixed particles outside the faces listed in
  // "walls", and regions with "wall": true. A scene with neither has no "wall" field and runs no
  // wall code at all.
  void read_walls() {
    static const std::vector<ParamSpec> keys = {
        P("faces", T::Any, "domain faces that carry walls: \"x-\", \"x+\", \"y-\", \"y+\" (\"z-\", \"z+\" in 3D)").def(json::array()),
        P("layers", T::Integer, "number of wall particle layers (default: ceil(largest kernel support radius / dx))").min(1).max(100).optional(),
        P("fluid", T::String, "fluid whose phase, rho0 (inverse EOS) and colour the wall particles take (default: the first fluid)")
            .optional(),
    };
    Params wp = validate_params(keys, top.raw("walls"), file, "/walls");
    const json& faces = need_array(wp.raw("faces"), file, "/walls/faces", "face names such as \"y-\"", false);
    const std::string axes = D == 2 ? "xy" : "xyz";
    const std::string valid = D == 2 ? "\"x-\", \"x+\", \"y-\" or \"y+\"" : "\"x-\", \"x+\", \"y-\", \"y+\", \"z-\" or \"z+\"";
    for (std::size_t q = 0; q < faces.size(); ++q) {
      const std::string fptr = "/walls/faces/" + std::to_string(q);
      const std::string f = faces[q].is_string() ? faces[q].get<std::string>() : "";
      const auto ax = f.size() == 2 ? axes.find(f[0]) : std::string::npos;
      if (ax == std::string::npos || (f[1] != '-' && f[1] != '+')) throw InputError(file, fptr, "a face name: " + valid, dump_short(faces[q]));
      const int k = static_cast<int>(ax);
      if (S_.domain.periodic[k])
        throw InputError(file, fptr, "a face on a non-periodic axis (a wall replaces the open or periodic boundary there)",
                         fmt::format("'{}', but domain.periodic makes axis {} periodic", f, k));
      bool& on = f[1] == '-' ? wall_lo[k] : wall_hi[k];
      if (on) throw InputError(file, fptr, "each face at most once", fmt::format("'{}' again", f));
      on = true;
    }
    if (wp.has("layers")) wall_layers = wp.integer("layers");
    if (wp.has("fluid")) wall_phase = fluid_index(S_.phases, wp.str("fluid"), file, "/walls/fluid");
    bool any = !faces.empty();
    // Regions are validated later; a wall region only needs to be seen now for the dataflow check.
    const json& rs = top.raw("regions");
    if (rs.is_array())
      for (auto& r : rs) any |= r.is_object() && r.contains("wall") && r["wall"].is_boolean() && r["wall"].get<bool>();
    S_.walls = any;
    if (!faces.empty()) {
      walls_resolved = wp.values();
      walls_resolved["fluid"] = S_.phases.names[wall_phase];
    }
  }

  void read_kernel() {
    auto [id, given] = plugin_ref(top.raw("kernel"), file, "/kernel");
    const auto& e = reg.get(PluginKind::Kernel, id, file, top.raw("kernel").is_string() ? "/kernel" : "/kernel/type");
    Params kp = validate_params(e.info.params, given, file, "/kernel", {"type"});
    S_.kernel = located(file, "/kernel", "kernel '" + id + "'", [&] { return e.kernel(D, kp); });
    S_.kernel_id = id;
    // The kernel's sensible range of h / dx: a support radius of 2 to 12 lattice spacings (fewer
    // leaves a particle with its nearest lattice neighbours at or outside the support; more costs
    // hundreds to thousands of neighbours for no accuracy).
    const double sf = S_.kernel->support_factor();
    const double hdx = top.num("h_over_dx");
    const double lo = 2.0 / sf, hi = std::min(4.0, 12.0 / sf);
    if (hdx < lo * (1 - 1e-12) || hdx > hi * (1 + 1e-12))
      throw InputError(file, "/h_over_dx",
                       fmt::format("h_over_dx between {:.4g} and {:.4g} for kernel '{}' (support radius {:g} h: 2 to 12 dx)", lo, hi,
                                   id, sf),
                       fmt::format("{:g} (a support radius of {:.3g} dx)", hdx, hdx * sf));
    json kr = kp.values();
    kr["type"] = id;
    resolved["kernel"] = kr;
    S_.gravity = top.vec("gravity");
    if (!S_.gravity.empty() && S_.gravity.size() != static_cast<std::size_t>(D))
      throw InputError(file, "/gravity", fmt::format("an array of {} numbers (or empty)", D), dump_short(top.raw("gravity")));
  }

  // The scheme's name, constants and stages (its equations built); returns its "integrator" as given,
  // which is read once the dataflow check has found the fields to integrate.
  json read_scheme() {
    const json& scheme_json = top.raw("scheme");
    if (!scheme_json.is_object()) throw InputError(file, "/scheme", "a scheme object or name", dump_short(scheme_json));
    Params sch = validate_params(scheme_keys(), scheme_json, sfile, sbase);
    rscheme = sch.values();
    S_.scheme_name = sch.str("name");
    if (S_.scheme_name.empty() && sfile != file) S_.scheme_name = fs::path(sfile).stem().string();
    rscheme["name"] = S_.scheme_name;
    load_libraries(sch.raw("plugins"), sfile, sbase + "/plugins");
    // The scheme's constants are defaults: the scene's of the same name win.
    scheme_constants = sch.raw("constants");
    if (!scheme_constants.is_object()) throw InputError(sfile, sbase + "/constants", "an object of named values", dump_short(scheme_constants));
    for (auto it = constants.begin(); it != constants.end(); ++it) scheme_constants[it.key()] = it.value();

    const json& stages = need_array(sch.raw("stages"), sfile, sbase + "/stages", "stage objects");
    static const std::vector<ParamSpec> stage_keys = {
        P("name", T::String, "stage name (timings, errors)").def(""),
        P("equations", T::Any, "ordered equations of the stage"),
    };
    json rstages = json::array();
    for (std::size_t s = 0; s < stages.size(); ++s) {
      const std::string sptr = sbase + "/stages/" + std::to_string(s);
      Params st = validate_params(stage_keys, stages[s], sfile, sptr);
      std::string sname = st.str("name");
      if (sname.empty()) sname = "stage" + std::to_string(s);
      const json& eqs = need_array(st.raw("equations"), sfile, sptr + "/equations", "equation objects");
      json reqs = json::array();
      for (std::size_t q = 0; q < eqs.size(); ++q) reqs.push_back(read_equation(eqs[q], sname, sptr + "/equations/" + std::to_string(q)));
      json rs = st.values();
      rs["name"] = sname;
      rs["equations"] = reqs;
      rstages.push_back(rs);
    }
    rscheme["stages"] = rstages;
    return sch.raw("integrator");
  }

  // One equation of stage `sname` at `eptr`: added to the simulation unless "enabled" is false;
  // returns its resolved parameters.
  json read_equation(const json& given_eq, const std::string& sname, const std::string& eptr) {
    if (!given_eq.is_object()) throw InputError(sfile, eptr, "an equation object {\"type\": id, ...}", dump_short(given_eq));
    auto [id, given] = plugin_ref(given_eq, sfile, eptr);
    const auto& e = reg.get(PluginKind::Equation, id, sfile, eptr + "/type");
    given = substitute(given, scheme_constants, sfile, eptr);
    Params ep = validate_params(e.info.params, given, sfile, eptr, {"type", "h_factor", "h", "enabled"});
    json rq = ep.values();
    rq["type"] = id;
    // "enabled": false keeps an equation in the scheme (and in resolved_scene.json) but leaves it out
    // of the run, fields and passes included: a remedy stays one --set away and costs nothing when off.
    if (ep.has("enabled")) {
      const json& v = ep.raw("enabled");
      if (!v.is_boolean()) throw InputError(sfile, eptr + "/enabled", "true or false", dump_short(v));
      if (!v.get<bool>()) return rq;
    }
    // The equation's smoothing length: the scene's h times h_factor, or "h" in length units, which
    // stays put when dx (and with it the scene's h) is refined.
    double hf = 1.0, h_eq = S_.h;
    if (ep.has("h_factor") && ep.has("h"))
      throw InputError(sfile, eptr + "/h", "either \"h_factor\" or \"h\", not both",
                       "h_factor " + ep.raw("h_factor").dump() + " and h " + ep.raw("h").dump());
    if (ep.has("h_factor")) {
      const json& v = ep.raw("h_factor");
      if (!v.is_number() || !(v.get<double>() > 0))
        throw InputError(sfile, eptr + "/h_factor", "a number > 0 (multiplies the scene's h)", dump_short(v));
      hf = v.get<double>();
      h_eq = S_.h * hf;
    }
    const bool h_given = ep.has("h");
    if (h_given) {
      const json& v = ep.raw("h");
      if (!v.is_number() || !(v.get<double>() > 0))
        throw InputError(sfile, eptr + "/h", "a number > 0 (the equation's smoothing length, in length units)", dump_short(v));
      h_eq = v.get<double>();
      if (h_eq < S_.dx)
        spdlog::warn("{}: at {}: h = {:g} is below dx = {:g}: the equation's kernel holds almost no neighbours", sfile, eptr, h_eq, S_.dx);
    }
    typename Simulation<D>::Eq entry;
    entry.stage = sname;
    entry.id = id;
    entry.label = sname + "/" + id;
    entry.pointer = eptr;
    entry.eq = located(sfile, eptr, "equation '" + id + "'", [&] { return factories<D>(e).equation(ep); });
    entry.h = h_eq;
    entry.h_absolute = h_given;
    auto it = std::find(class_h.begin(), class_h.end(), h_eq);
    entry.cls = static_cast<std::size_t>(it - class_h.begin());
    if (it == class_h.end()) class_h.push_back(h_eq);
    entry.use = entry.eq->fields();
    S_.equations.push_back(std::move(entry));
    if (h_given)
      rq["h"] = h_eq;
    else
      rq["h_factor"] = hf;
    return rq;
  }

  // Every read must be set by the scene or written by an earlier stage; then the fields to allocate,
  // those to zero before each evaluation, and the pairs (field, rate) to integrate.
  void check_dataflow() {
    std::map<std::string, FieldKind> kinds;
    std::set<std::string> available, globals_available;
    auto declare = [&](const FieldRef& f, const std::string& where_file, const std::string& where) {
      auto it = kinds.find(f.name);
      if (it == kinds.end()) kinds[f.name] = f.kind;
      else if (it->second != f.kind)
        throw InputError(where_file, where, std::string("field '") + f.name + "' as a " + to_string(it->second) + " (as declared earlier)",
                         std::string("it declared as a ") + to_string(f.kind));
    };
    for (auto& f : scene_fields()) { declare(f, file, ""); available.insert(f.name); }
    if (S_.walls) {
      declare(I("wall"), file, "/walls");
      available.insert("wall");
      all_fields.push_back(I("wall"));
    }
    std::map<std::string, std::string> first_writer;  // for the error message
    for (auto& e : S_.equations)
      for (auto* lst : {&e.use.writes, &e.use.accumulates})
        for (auto& f : *lst)
          if (!first_writer.count(f.name)) first_writer[f.name] = "stage '" + e.stage + "' (" + e.id + ")";
    std::size_t k = 0;
    while (k < S_.equations.size()) {
      const std::string stage = S_.equations[k].stage;
      std::size_t end = k;
      std::vector<std::string> writes, gwrites;
      while (end < S_.equations.size() && S_.equations[end].stage == stage) {
        auto& e = S_.equations[end];
        for (auto* lst : {&e.use.reads, &e.use.writes, &e.use.accumulates})
          for (auto& f : *lst) declare(f, sfile, e.pointer);
        for (auto& f : e.use.reads) {
          if (available.count(f.name)) continue;
          const std::string by = first_writer.count(f.name) ? "it is first written later, by " + first_writer[f.name]
                                 : f.name == "wall" ? "a scene without walls (no \"walls\" faces and no region with \"wall\": true)"
                                                    : "no equation of the scheme writes it";
          throw InputError(sfile, e.pointer,
                           "field '" + f.name + "' (read by '" + e.id + "' in stage '" + stage +
                               "') to be set by the scene or written by an earlier stage",
                           by);
        }
        for (auto& g : e.use.global_reads)
          if (!globals_available.count(g))
            throw InputError(sfile, e.pointer,
                             "global '" + g + "' (read by '" + e.id + "' in stage '" + stage + "') to be computed by an earlier stage",
                             "no earlier stage computes it");
        for (auto* lst : {&e.use.writes, &e.use.accumulates})
          for (auto& f : *lst) writes.push_back(f.name);
        for (auto& g : e.use.global_writes) gwrites.push_back(g);
        ++end;
      }
      available.insert(writes.begin(), writes.end());
      globals_available.insert(gwrites.begin(), gwrites.end());
      k = end;
    }
    for (auto& [nm, kind] : kinds) {
      bool have = false;
      for (auto& f : all_fields) have |= f.name == nm;
      if (!have) all_fields.push_back({nm, kind});
    }
    std::set<std::string> acc_seen;
    for (auto& e : S_.equations)
      for (auto& f : e.use.accumulates)
        if (acc_seen.insert(f.name).second) S_.accumulated.push_back(f);
    auto written = [&](const std::string& f) {
      for (auto& e : S_.equations) {
        for (auto& w : e.use.writes) if (w.name == f) return true;
        for (auto& w : e.use.accumulates) if (w.name == f) return true;
      }
      return false;
    };
    S_.integrated.push_back({"x", written("dx_dt") ? "dx_dt" : "v", FieldKind::Vector});
    if (written("acc")) S_.integrated.push_back({"v", "acc", FieldKind::Vector});
    if (written("drho")) S_.integrated.push_back({"rho", "drho", FieldKind::Scalar});
    if (written("du")) {
      S_.integrated.push_back({"u", "du", FieldKind::Scalar});
      all_fields.push_back(S("u"));
    }
  }

  void read_integrator(const json& integrator) {
    const std::string iptr = sbase + "/integrator";
    auto [id, given] = plugin_ref(integrator, sfile, iptr);
    const auto& e = reg.get(PluginKind::Integrator, id, sfile, integrator.is_string() ? iptr : iptr + "/type");
    Params ip = validate_params(e.info.params, given, sfile, iptr, {"type"});
    S_.integrator = located(sfile, iptr, "integrator '" + id + "'", [&] { return factories<D>(e).integrator(ip); });
    for (auto& f : S_.integrator->fields(S_.integrated)) all_fields.push_back(f);
    json ir = ip.values();
    ir["type"] = id;
    rscheme["integrator"] = ir;
    resolved["scheme"] = rscheme;
  }

  // Metrics may read only what the scheme allocates.
  void read_metrics() {
    const json& ms = need_array(top.raw("metrics"), file, "/metrics", "metric objects", false);
    json rms = json::array();
    for (std::size_t q = 0; q < ms.size(); ++q) {
      const std::string mptr = "/metrics/" + std::to_string(q);
      auto [id, given] = plugin_ref(ms[q], file, mptr);
      const auto& e = reg.get(PluginKind::Metric, id, file, ms[q].is_string() ? mptr : mptr + "/type");
      given = substitute(given, constants, file, mptr);
      Params mp = validate_params(e.info.params, given, file, mptr, {"type"});
      auto m = located(file, mptr, "metric '" + id + "'", [&] { return factories<D>(e).metric(mp); });
      for (auto& f : m->fields().reads) {
        bool have = false;
        for (auto& a : all_fields) have |= a.name == f.name;
        if (!have)
          throw InputError(file, mptr, "field '" + f.name + "' (read by metric '" + id + "') to be allocated by the scheme",
                           "a scheme that does not compute it");
      }
      S_.metrics.push_back({id, std::move(m)});
      json r = mp.values();
      r["type"] = id;
      rms.push_back(r);
    }
    resolved["metrics"] = rms;
  }

  void read_time_and_neighbours() {
    static const std::vector<ParamSpec> keys = {
        P("tf", T::Number, "end time").unit("s").min(0, true),
        P("dt", T::Any, "time step, or \"auto\" for the minimum of the equations' limits times cfl").def("auto"),
        P("cfl", T::Number, "factor on the automatic time step").min(0, true).max(2.0).def(1.0),
        P("max_steps", T::Integer, "stop after this many steps (0: no limit)").min(0).def(0),
        P("allow_unstable_dt", T::Boolean, "accept a fixed dt above the stability limits (warn only)").def(false),
    };
    Params tp = validate_params(keys, top.raw("time"), file, "/time");
    S_.tf = tp.num("tf");
    S_.cfl = tp.num("cfl");
    S_.max_steps = tp.integer("max_steps");
    const json& dt = tp.raw("dt");
    if (dt.is_string() && dt.get<std::string>() == "auto") S_.dt_auto = true;
    else if (dt.is_number() && dt.get<double>() > 0) { S_.dt_auto = false; S_.dt_fixed = dt.get<double>(); }
    else throw InputError(file, "/time/dt", "a positive number or \"auto\"", dump_short(dt));
    resolved["time"] = tp.values();
    static const std::vector<ParamSpec> nkeys = {
        P("reorder_every", T::Integer, "steps between Morton reorderings of the particles (0: never); each one carried out (see reorder_tolerance) forces a full neighbour build").min(0).def(50),
        P("reorder_tolerance", T::Number, "a due reordering is skipped while the particles are still this close to Morton order: "
                                          "fewer extra runs than this fraction of the particles, where a run is a stretch of consecutive "
                                          "particles in one cell and each cell holds one run right after a reordering (a particle that "
                                          "moved into a neighbouring cell adds about two); slow flows then keep their order and their "
                                          "neighbour list, and the check depends on the particles only, so results do not depend on timing "
                                          "or on a restart (0: reorder every reorder_every steps)").min(0).max(1).def(0.01),
        P("skin", T::Number, "Verlet skin as a fraction of the support radius: the list holds pairs within (1 + skin) "
                             "times the support and is rebuilt only when a particle has moved skin/2 of it (0: rebuild every evaluation); "
                             "with adapt_skin, the starting value").min(0).max(1).def(0.15),
        P("adapt_skin", T::Boolean, "retune the skin at every full build, between 0.02 and 0.5, to the one that minimises the measured "
                                    "cost of selecting pairs plus rebuilding at the measured particle speed (slow flows get a thin skin, "
                                    "fast ones a thick one); results do not depend on it, only the rebuild schedule does").def(true),
    };
    Params np = validate_params(nkeys, top.raw("neighbours"), file, "/neighbours");
    neighbour_settings.reorder_every = np.integer("reorder_every");
    neighbour_settings.reorder_tolerance = np.num("reorder_tolerance");
    neighbour_settings.skin = np.num("skin");
    neighbour_settings.adapt_skin = np.flag("adapt_skin") && neighbour_settings.skin > 0;
    resolved["neighbours"] = np.values();
  }

  // The neighbour search over every smoothing-length class in use, its box grown by the wall layers.
  void size_neighbour_search() {
    // The lattice size first, before anything is sized by it: counted in floating point, as an int or
    // long would overflow for absurd spacings.
    double total_d = 1;
    for (int k = 0; k < D; ++k) total_d *= std::max(1.0, std::round(S_.domain.length()[k] / S_.dx));
    if (!(total_d <= 200000000.0))
      throw InputError(file, "/dx", "a spacing giving at most 2e8 lattice points", fmt::format("{} ({:.3g} points)", S_.dx, total_d));

    double h_max = S_.h;
    for (double v : class_h) h_max = std::max(h_max, v);
    if (class_h.empty()) class_h.push_back(S_.h);
    const double radius = S_.kernel->support_factor() * h_max;
    check_support_fits(h_max, radius);
    search_domain = S_.domain;
    if (S_.walls) add_wall_band(radius);
    resolved["walls"] = walls_resolved;
    S_.neighbours.configure(S_.domain, search_domain, radius, neighbour_settings);
    S_.neighbours.set_kernel(S_.kernel.get());
    for (std::size_t c = 0; c < class_h.size(); ++c) {
      bool kernel_values = false;
      for (auto& e : S_.equations) kernel_values |= e.cls == c && e.eq->needs_kernel_values();
      S_.neighbours.add_class(class_h[c], S_.kernel->support_factor() * class_h[c], kernel_values);
    }
  }

  // A support wider than half a periodic box would meet a particle's own image: blame the equation
  // whose h_factor (or h) makes it so wide, else the scene's h_over_dx.
  void check_support_fits(double h_max, double radius) const {
    for (int k = 0; k < D; ++k) {
      if (!S_.domain.periodic[k] || radius <= 0.5 * S_.domain.length()[k]) continue;
      std::string where_file = file, where = "/h_over_dx";
      if (h_max > S_.h)
        for (auto& e : S_.equations)
          if (e.h == h_max) {
            where_file = sfile;
            where = e.pointer + (e.h_absolute ? "/h" : "/h_factor");
            break;
          }
      throw InputError(where_file, where,
                       fmt::format("a kernel support radius ({:g} = {:g} x h x h_factor {:g}) at most half the periodic box length along axis {} ({:g})",
                                   radius, S_.kernel->support_factor(), h_max / S_.h, k, 0.5 * S_.domain.length()[k]),
                       fmt::format("h = {:g}", S_.h));
    }
  }

  // Wall layers lie outside the domain: the search box grows by them (on non-periodic axes only).
  void add_wall_band(double radius) {
    if (wall_layers < 0) wall_layers = std::max(1, static_cast<int>(std::ceil(radius / S_.dx - 1e-9)));
    for (int k = 0; k < D; ++k) {
      band_lo[k] = wall_lo[k] ? wall_layers : 0;
      band_hi[k] = wall_hi[k] ? wall_layers : 0;
      search_domain.lo[k] -= band_lo[k] * S_.dx;
      search_domain.hi[k] += band_hi[k] * S_.dx;
      const double L = S_.domain.length()[k];
      if ((wall_lo[k] || wall_hi[k]) && std::abs(std::lround(L / S_.dx) * S_.dx - L) > 1e-6 * S_.dx)
        spdlog::warn("{}: domain length {} along walled axis {} is not a multiple of dx = {}: the wall surface is at "
                     "domain.min + round(L/dx) dx, not at domain.max", file, L, k, S_.dx);
    }
    if (!walls_resolved.empty()) walls_resolved["layers"] = wall_layers;
    bool read = false;
    for (auto& e : S_.equations)
      for (auto& f : e.use.reads) read |= f.name == "wall";
    if (!read)
      spdlog::warn("{}: the scene has walls but no equation of scheme '{}' reads them (e.g. wall_pressure): the wall "
                   "particles stay fixed but take p and rho from the fluid equations", file, S_.scheme_name);
  }

  std::vector<Region> read_regions() {
    static const std::vector<ParamSpec> keys = {
        P("shape", T::String, detail::region_shape_names<D>(" | ")).choices([] {
          std::vector<std::string> names;
          for (auto& s : detail::region_shapes<D>()) names.push_back(s.name);
          return names;
        }()),
        P("fluid", T::String, "name of the fluid filling the region"),
        P("min", T::Vector, "box lower corner").optional(), P("max", T::Vector, "box upper corner").optional(),
        P("center", T::Vector, "circle/sphere centre").optional(), P("radius", T::Number, "circle/sphere radius").min(0, true).optional(),
        P("point", T::Vector, "a point on the half-space boundary").optional(),
        P("normal", T::Vector, "outward normal of the half space (inside: (x - point).normal <= 0)").optional(),
        P("amplitude", T::Number, "wave: amplitude A of the cosine displacement of the boundary along the normal").optional(),
        P("wavelength", T::Number, "wave: wavelength of the boundary's cosine").min(0, true).optional(),
        P("direction", T::Vector, "wave: direction along which the boundary varies (orthogonal to the normal)").optional(),
        P("velocity", T::Any, "initial velocity: array of numbers, or an initializer {\"type\": id, ...}").optional(),
        P("wall", T::Boolean, "the region's particles are fixed wall particles (of its fluid) instead of fluid").def(false),
        P("jitter", T::Number, "random displacement of each lattice point, per axis uniform in +-jitter dx / 2 (a fixed, "
                               "thread-independent sequence); breaks the perfect lattice's symmetry").min(0).max(0.5).def(0.0),
        P("rho", T::Number, "initial density of the region's particles (mass rho dx^dim; default the fluid's rho0): a drop "
                            "started at its Laplace pressure dp has rho0 + dp/c0^2 with the isothermal EOS, so no acoustic "
                            "wave starts from the pressure jump").min(0, true).optional(),
    };
    const json& regions = need_array(top.raw("regions"), file, "/regions", "region objects");
    std::vector<Region> regs;
    json rregs = json::array();
    for (std::size_t q = 0; q < regions.size(); ++q) {
      const std::string rptr = "/regions/" + std::to_string(q);
      json given = regions[q];
      Params rp = validate_params(keys, given, file, rptr);
      Region r;
      const std::string shape = rp.str("shape");
      r.shape = &detail::region_shape<D>(shape);
      r.jitter = rp.num("jitter");
      r.wall = rp.flag("wall");
      r.phase = fluid_index(S_.phases, rp.str("fluid"), file, rptr + "/fluid");
      r.rho = rp.raw("rho").is_null() ? S_.phases.rho0[r.phase] : rp.num("rho");
      r.shape->read(detail::ShapeKeys{rp, file, rptr, shape}, S_.domain, r.geo);
      const json& vel = rp.raw("velocity");
      if (vel.is_array()) r.vel = need_vec<D>(vel, file, rptr + "/velocity");
      else if (vel.is_object()) {
        auto [id, g] = plugin_ref(vel, file, rptr + "/velocity");
        const auto& e = reg.get(PluginKind::Initializer, id, file, rptr + "/velocity/type");
        g = substitute(g, constants, file, rptr + "/velocity");
        Params ipar = validate_params(e.info.params, g, file, rptr + "/velocity", {"type"});
        r.init = located(file, rptr + "/velocity", "initializer '" + id + "'", [&] { return factories<D>(e).initializer(ipar); });
        json vr = ipar.values();
        vr["type"] = id;
        given["velocity"] = vr;
      } else if (!vel.is_null())
        throw InputError(file, rptr + "/velocity", "an array of numbers or an initializer object", dump_short(vel));
      if (r.wall && !vel.is_null())
        throw InputError(file, rptr + "/velocity", "no velocity on a wall region (wall particles are fixed)", dump_short(vel));
      json rr = json::object();
      for (auto i2 = given.begin(); i2 != given.end(); ++i2)
        if (!i2->is_null()) rr[i2.key()] = *i2;
      rregs.push_back(rr);
      regs.push_back(std::move(r));
    }
    resolved["regions"] = rregs;
    return regs;
  }

  // Particles: a lattice painted by the regions in order (the last region containing a point owns it),
  // with wall layers outside the walled faces; then the store, sized once, with every field allocated.
  void paint_lattice(const std::vector<Region>& regs) {
    std::array<long, D> counts;
    long total = 1;
    for (int k = 0; k < D; ++k) {
      const double L = S_.domain.length()[k];
      counts[k] = std::max(1L, std::lround(L / S_.dx)) + band_lo[k] + band_hi[k];
      if (S_.domain.periodic[k] && std::abs(counts[k] * S_.dx - L) > 1e-6 * S_.dx)
        spdlog::warn("{}: domain length {} along periodic axis {} is not a multiple of dx = {}: the lattice spacing across the boundary differs",
                     file, L, k, S_.dx);
      total *= counts[k];
      if (total > 200000000L) throw InputError(file, "/dx", "a spacing giving at most 2e8 lattice points", fmt::format("{}", S_.dx));
    }
    std::vector<Vec<D>> xs, vs;
    std::vector<int> ph, wl;
    std::vector<double> rhos;
    for (long lin = 0; lin < total; ++lin) {
      long rem = lin;
      Vec<D> x;
      bool in_band = false;  // in the wall layers outside a walled face
      for (int k = 0; k < D; ++k) {
        const long idx = rem % counts[k] - band_lo[k];
        x[k] = S_.domain.lo[k] + (static_cast<double>(idx) + 0.5) * S_.dx;
        in_band |= idx < 0 || idx >= counts[k] - band_lo[k] - band_hi[k];
        rem /= counts[k];
      }
      if (in_band) {
        xs.push_back(x);
        vs.push_back(Vec<D>::Zero());
        ph.push_back(wall_phase);
        wl.push_back(1);
        rhos.push_back(S_.phases.rho0[wall_phase]);
        continue;
      }
      const Region* owner = nullptr;
      for (auto& r : regs)
        if (r.shape->contains(r.geo, S_.domain, x)) owner = &r;
      if (!owner) continue;
      if (owner->jitter > 0) jitter(x, lin, owner->jitter);
      Vec<D> v = owner->vel;
      if (owner->init) owner->init->apply(x, v);
      xs.push_back(x);
      vs.push_back(owner->wall ? Vec<D>::Zero() : v);
      ph.push_back(owner->phase);
      wl.push_back(owner->wall ? 1 : 0);
      rhos.push_back(owner->rho);
    }
    if (xs.empty()) throw InputError(file, "/regions", "regions that contain lattice points inside the domain", "a scene with zero particles");
    S_.store.resize(static_cast<Index>(xs.size()));
    for (auto& f : all_fields) {
      try {
        S_.store.add(f);
      } catch (const std::logic_error& e) {
        throw InputError(sfile, sbase + "/stages", "fields declared with one kind by every plugin", e.what());
      }
    }
    auto* x = S_.store.vector("x");
    auto* v = S_.store.vector("v");
    auto* m = S_.store.scalar("m");
    auto* rho = S_.store.scalar("rho");
    auto* phase = S_.store.integer("phase");
    auto* id = S_.store.integer("id");
    const double vol = std::pow(S_.dx, D);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      x[i] = xs[i];
      v[i] = vs[i];
      phase[i] = ph[i];
      rho[i] = rhos[i];
      m[i] = rho[i] * vol;
      id[i] = static_cast<int>(i);
    }
    if (S_.walls) std::copy(wl.begin(), wl.end(), S_.store.integer("wall"));
  }

  // Displaces lattice point `lin` by +-amount dx/2 per axis: splitmix64 of (lattice index, axis), the
  // same displacements on every machine and thread count.
  void jitter(Vec<D>& x, long lin, double amount) const {
    for (int k = 0; k < D; ++k) {
      std::uint64_t z = static_cast<std::uint64_t>(lin) * 4 + static_cast<std::uint64_t>(k) + 0x9E3779B97F4A7C15ull;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      const double u = static_cast<double>(z >> 11) * 0x1.0p-53;  // [0, 1)
      x[k] += (u - 0.5) * amount * S_.dx;
    }
    S_.domain.wrap(x);
  }

  // Equations see their smoothing length and the phase table before step 0.
  void set_up_equations() {
    for (auto& e : S_.equations) {
      SetupContext sc;
      sc.dim = D;
      sc.dx = S_.dx;
      sc.h = e.h;
      sc.h_base = S_.h;
      sc.phases = &S_.phases;
      sc.gravity = S_.gravity;
      sc.kernel = S_.kernel.get();
      // Setup sees the scene (gravity, fluids): its errors name the scene file and say which equation.
      located(file, "", "needed by equation '" + e.id + "' at " + e.pointer + " of " + sfile, [&] { e.eq->setup(sc); });
    }
  }

  // A fixed time step above the equations' limits is refused unless the scene opts in; one that
  // cannot advance time is refused always (the run would never end).
  void check_time_step() {
    if (S_.dt_auto) {
      if (!S_.metrics.empty()) S_.refresh_neighbours();  // the metric probes may look at neighbours
      return;
    }
    if (S_.tf + S_.dt_fixed == S_.tf)
      throw InputError(file, "/time/dt", fmt::format("a time step that advances t up to tf = {:g}", S_.tf), fmt::format("{:g}", S_.dt_fixed));
    S_.evaluate();
    const double lim = S_.stable_dt() / S_.cfl;
    if (S_.dt_fixed > lim) {
      if (!S_.resolved["time"]["allow_unstable_dt"].template get<bool>())
        throw InputError(file, "/time/dt", fmt::format("a time step at most the stability limit {:.4g} (or time.allow_unstable_dt: true)", lim),
                         fmt::format("{:g}", S_.dt_fixed));
      spdlog::warn("{}: time.dt = {:g} exceeds the stability limit {:.4g}; running anyway (allow_unstable_dt)", file, S_.dt_fixed, lim);
    }
  }

  // A throw-away copy of each metric samples the initial state (the run's own copies keep their
  // state untouched): a metric that cannot measure this scene (e.g. a fluid index beyond the
  // fluids) is refused now, with the scene file and the metric's pointer.
  void probe_metrics() {
    auto mc = S_.metric_context();
    const json& ms = top.raw("metrics");
    for (std::size_t q = 0; q < S_.metrics.size() && q < ms.size(); ++q) {
      const std::string mptr = "/metrics/" + std::to_string(q);
      const auto& e = reg.get(PluginKind::Metric, S_.metrics[q].id, file, mptr);
      located(file, mptr, "metric '" + S_.metrics[q].id + "'", [&] {
        auto probe = factories<D>(e).metric(Params(S_.resolved["metrics"][q]));
        probe->sample(mc);
      });
    }
  }
};

}  // namespace

int scene_dim(const SceneSource& src) {
  const json& s = src.scene;
  if (!s.is_object()) throw InputError(src.scene_file, "", "a scene object", dump_short(s));
  if (!s.contains("dim")) throw InputError(src.scene_file, "/dim", "the spatial dimension, 2 or 3", "nothing");
  const json& d = s["dim"];
  if (!d.is_number_integer() || (d.get<int>() != 2 && d.get<int>() != 3))
    throw InputError(src.scene_file, "/dim", "2 or 3", dump_short(d));
  return d.get<int>();
}

template <int D>
std::unique_ptr<Simulation<D>> build_simulation(const SceneSource& src) {
  return SceneBuilder<D>(src).build();
}

template std::unique_ptr<Simulation<2>> build_simulation<2>(const SceneSource&);
template std::unique_ptr<Simulation<3>> build_simulation<3>(const SceneSource&);

}  // namespace meniscus
