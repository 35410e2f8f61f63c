// libFuzzer target for the scene and scheme loaders (issue 7, "Robustness: fuzzing").
//
// The input is a scene's JSON text. It goes through what `meniscus run` does before the time loop:
// parsing (as read_json_file does), `--set` overrides (an optional top-level "__sets" array of
// "PATH=VALUE" strings, removed before loading), scheme lookup and inlining, validation and the
// dataflow check (load_scene_json + build_simulation<D> for the scene's dim). A scene that loads is
// then evaluated once, stepped once and its metrics sampled, so plugin code sees the accepted
// parameters too. Bad input must end in meniscus::InputError (or, inside the JSON library, a
// nlohmann::json exception); any other exception, a crash or a sanitizer report is a finding.
//
// Guards keep each execution small and harmless: a scene whose lattice would exceed 250 (2D) or 350
// (3D) particles has its dx coarsened to that size (checked before the lattice is built; above 2e8
// points it goes in as given, as the loader must refuse it before sizing anything by it), and a
// scene naming a plugin library that exists is skipped (the fuzzer must not dlopen arbitrary system
// libraries; paths that do not exist still exercise the error path).
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/scene.hpp>
#include <meniscus/simulation.hpp>

#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using meniscus::json;

namespace {

std::string g_outcome;  // what happened to the last input (for the replay's -v)

constexpr double kMaxParticles2D = 250;
constexpr double kMaxParticles3D = 350;

// A scratch file for inputs that are not valid JSON: read_json_file must turn them into InputError.
// Removed at exit (fork mode starts many processes, each with its own). The handler is registered
// after the name is constructed, so it runs before the name is destroyed.
const std::string& scratch_file();
void remove_scratch_file() { std::remove(scratch_file().c_str()); }
const std::string& scratch_file() {
  static const std::string p = [] {
    const std::string dir = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path().string();
    return dir + "/meniscus_fuzz_" + std::to_string(::getpid()) + ".json";
  }();
  static const bool cleanup = (std::atexit(remove_scratch_file), true);
  (void)cleanup;
  return p;
}

// Upper bound of the lattice the scene asks for, or -1 when the loader will refuse it first.
double lattice_points(const json& s) {
  if (!s.is_object() || !s.contains("dx") || !s["dx"].is_number() || !s.contains("domain") || !s["domain"].is_object())
    return -1;
  const json& d = s["domain"];
  if (!d.contains("min") || !d.contains("max") || !d["min"].is_array() || !d["max"].is_array()) return -1;
  const double dx = s["dx"].get<double>();
  if (!(dx > 0)) return -1;
  const std::size_t n = std::min(d["min"].size(), d["max"].size());
  double total = 1;
  for (std::size_t k = 0; k < n && k < 3; ++k) {
    if (!d["min"][k].is_number() || !d["max"][k].is_number()) return -1;
    const double L = d["max"][k].get<double>() - d["min"][k].get<double>();
    if (!(L > 0)) return -1;
    total *= std::max(1.0, std::round(L / dx));
  }
  return std::isfinite(total) ? total : 1e300;
}

bool names_an_existing_library(const json& list) {
  if (!list.is_array()) return false;
  for (auto& e : list) {
    if (!e.is_string()) continue;
    std::error_code ec;
    const std::string p = e.get<std::string>();
    if (p.empty() || fs::exists(p, ec) || ec) return true;
  }
  return false;
}

template <int D>
void exercise(const meniscus::SceneSource& src) {
  auto sim = meniscus::build_simulation<D>(src);
  // A scene that loads: one evaluation, one step and one metric sample.
  sim->evaluate();
  sim->init_integrator();
  sim->dt = sim->next_dt();
  sim->advance(sim->dt);  // its evaluation leaves the neighbour list current
  auto mc = sim->metric_context();
  for (auto& m : sim->metrics) {
    m.metric->sample(mc);
    (void)m.metric->values();
    (void)m.metric->final_values();
  }
  (void)sim->resolved.dump();
}

}  // namespace

extern "C" const char* meniscus_fuzz_last_outcome() { return g_outcome.c_str(); }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  omp_set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool init = (LLVMFuzzerInitialize(nullptr, nullptr), true);
  (void)init;
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  g_outcome = "?";
  try {
    json scene;
    try {
      scene = json::parse(text);
    } catch (const json::exception&) {
      // Not JSON (or a number no double holds): the file reader must say so as an InputError.
      {
        std::ofstream out(scratch_file(), std::ios::binary | std::ios::trunc);
        out << text;
      }
      try {
        (void)meniscus::read_json_file(scratch_file());
      } catch (const meniscus::InputError& e) {
        g_outcome = std::string("InputError: ") + e.what();
        return 0;
      }
      std::fprintf(stderr, "read_json_file accepted text that json::parse rejects\n");
      __builtin_trap();
    }
    std::vector<std::string> sets;
    if (scene.is_object() && scene.contains("__sets")) {
      if (scene["__sets"].is_array())
        for (auto& s : scene["__sets"])
          if (s.is_string()) sets.push_back(s.get<std::string>());
      scene.erase("__sets");
    }
    if (scene.is_object() && scene.contains("plugins") && names_an_existing_library(scene["plugins"])) {
      g_outcome = "skipped: names an existing plugin library";
      return 0;
    }
    const auto src = meniscus::load_scene_json(std::move(scene), "", sets);
    const json& s = src.scene;
    if (s.is_object() && s.contains("plugins") && names_an_existing_library(s["plugins"])) {
      g_outcome = "skipped: names an existing plugin library";
      return 0;
    }
    if (s.is_object() && s.contains("scheme") && s["scheme"].is_object() && s["scheme"].contains("plugins") &&
        names_an_existing_library(s["scheme"]["plugins"])) {
      g_outcome = "skipped: names an existing plugin library";
      return 0;
    }
    const int dim = meniscus::scene_dim(src);
    // A lattice above the cap: coarsen dx to reach it (the rest of the scene is checked as given).
    meniscus::SceneSource small = src;
    const double cap = dim == 2 ? kMaxParticles2D : kMaxParticles3D;
    const double points = lattice_points(s);
    for (int round = 0; round < 4 && lattice_points(small.scene) > cap; ++round) {
      const double dx = small.scene["dx"].get<double>() * std::pow(lattice_points(small.scene) / cap, 1.0 / dim) * 1.01;
      if (!std::isfinite(dx)) break;
      small.scene["dx"] = dx;
    }
    // Above 2e8 points the loader must refuse the scene before it sizes anything by the lattice:
    // build it as given. Between the cap and that (an axis of one cell keeps the product up): skip.
    if (points > 2e8) small = src;
    else if (lattice_points(small.scene) > cap) {
      g_outcome = "skipped: a lattice of " + std::to_string(points) + " points";
      return 0;
    }
    if (dim == 2) exercise<2>(small);
    else exercise<3>(small);
    g_outcome = "loaded, evaluated and stepped";
  } catch (const meniscus::InputError& e) {
    g_outcome = std::string("InputError: ") + e.what();
    // The contract of an InputError: a message in the documented form.
    const std::string what = e.what();
    if (what.find(": at ") == std::string::npos || what.find(": expected ") == std::string::npos ||
        what.find(", found ") == std::string::npos) {
      std::fprintf(stderr, "InputError not in the FILE: at POINTER: expected ..., found ... form: %s\n", what.c_str());
      __builtin_trap();
    }
  } catch (const json::exception& e) {
    g_outcome = std::string("json exception: ") + e.what();
    // An error of the JSON library after parsing (a type error the loader let through) is exit
    // code 1 in the CLI instead of 2. Tolerated by default; a finding with MENISCUS_FUZZ_STRICT=1.
    static const bool strict = [] {
      const char* v = std::getenv("MENISCUS_FUZZ_STRICT");
      return v && *v && *v != '0';
    }();
    if (strict) {
      std::fprintf(stderr, "nlohmann::json exception escaped the loader: %s\n", e.what());
      __builtin_trap();
    }
  }
  return 0;
}

#ifdef MENISCUS_LIBFUZZER
// ---- a JSON-aware mutator ---------------------------------------------------------------------
// Byte-level mutations of a JSON text mostly produce syntax errors (read_json_file's path, covered
// quickly). Half of the mutations therefore parse the input and change its structure instead: a value
// of another type or at the edge of its range, a misspelt or swapped name, a removed, added or
// renamed key, a duplicated or dropped array element, or a `--set` override ("__sets") of a path
// that exists. The vocabulary comes from the registry (every plugin id, parameter name and choice).
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace {

const std::vector<std::string>& vocabulary() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> w = {"box", "circle", "sphere", "half_space", "all", "auto", "$c0", "$p_b", "", "csf",
                                  "wcsph", "wcsph_tvf", "adami_2010", "csf.json", "../schemes/csf.json", "none.so",
                                  "x", "__sets", std::string(300, 'a')};
    for (auto& k : meniscus::scene_keys()) w.push_back(k.name);
    for (auto& k : meniscus::scheme_keys()) w.push_back(k.name);
    for (const char* k : {"min", "max", "periodic", "rho0", "nu", "colour", "between", "sigma", "type", "shape", "fluid",
                          "center", "radius", "point", "normal", "velocity", "jitter", "tf", "dt", "cfl", "max_steps",
                          "allow_unstable_dt", "every", "vtk", "reorder_every", "skin", "equations", "h_factor"})
      w.push_back(k);
    auto& reg = meniscus::Registry::instance();
    for (auto kind : meniscus::all_plugin_kinds())
      for (auto* e : reg.entries(kind)) {
        w.push_back(e->info.id);
        for (auto& p : e->info.params) {
          w.push_back(p.name);
          for (auto& c : p.choices) w.push_back(c);
        }
      }
    return w;
  }();
  return v;
}

struct Node {
  json* value;
  std::string path;  // dotted, for --set
};

void collect(json& j, const std::string& path, std::vector<Node>& out) {
  out.push_back({&j, path});
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) collect(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) collect(j[k], path.empty() ? std::to_string(k) : path + "." + std::to_string(k), out);
  }
}

json random_value(std::mt19937_64& rng, const json& donor) {
  const auto& voc = vocabulary();
  switch (rng() % 9) {
    case 0: return nullptr;
    case 1: return json::array();
    case 2: return json::object();
    case 3: return voc[rng() % voc.size()];
    case 4: return static_cast<int>(rng() % 7) - 2;
    case 5: return (rng() % 2) == 0;
    case 6: {
      static const double edge[] = {0.0, -0.0, 1e-300, 5e-324, -1.0, 0.5, 1.5, 4.0, 1e6, 1e300, -1e300, 2147483648.0, 9.3e18};
      return edge[rng() % (sizeof edge / sizeof edge[0])];
    }
    case 7: return json::array({static_cast<double>(rng() % 3), 0.5, -1.0}).get<json>();
    default: return donor;
  }
}

void mutate_json(json& doc, std::mt19937_64& rng) {
  std::vector<Node> nodes;
  collect(doc, "", nodes);
  Node n = nodes[rng() % nodes.size()];
  json& v = *n.value;
  const json donor = *nodes[rng() % nodes.size()].value;
  const auto& voc = vocabulary();
  switch (rng() % 8) {
    case 0:  // another value, of any type
      v = random_value(rng, donor);
      break;
    case 1:  // a number at the edge of a range, or scaled
      if (v.is_number()) {
        const double x = v.get<double>();
        static const double f[] = {-1.0, 0.0, 0.5, 2.0, 10.0, 1e-6, 1e6};
        v = (rng() % 2) ? json(x * f[rng() % 7]) : random_value(rng, donor);
      } else {
        v = random_value(rng, donor);
      }
      break;
    case 2:  // a misspelt or another name
      if (v.is_string() && !v.get<std::string>().empty() && rng() % 2) {
        std::string s = v.get<std::string>();
        const std::size_t at = rng() % s.size();
        if (rng() % 2) s.erase(at, 1);
        else s.insert(at, 1, static_cast<char>('a' + rng() % 26));
        v = s;
      } else {
        v = voc[rng() % voc.size()];
      }
      break;
    case 3:  // remove a key or an element
      if (v.is_object() && !v.empty()) {
        auto it = v.begin();
        std::advance(it, static_cast<long>(rng() % v.size()));
        v.erase(it);
      } else if (v.is_array() && !v.empty()) {
        v.erase(v.begin() + static_cast<long>(rng() % v.size()));
      }
      break;
    case 4:  // add a key or an element
      if (v.is_object()) v[voc[rng() % voc.size()]] = random_value(rng, donor);
      else if (v.is_array()) v.push_back(v.empty() ? random_value(rng, donor) : v[rng() % v.size()]);
      break;
    case 5:  // rename a key
      if (v.is_object() && !v.empty()) {
        auto it = v.begin();
        std::advance(it, static_cast<long>(rng() % v.size()));
        json moved = it.value();
        const std::string key = it.key();
        v.erase(key);
        v[voc[rng() % voc.size()]] = std::move(moved);
      }
      break;
    case 6:  // swap two elements (e.g. stages: dataflow order)
      if (v.is_array() && v.size() > 1) std::swap(v[rng() % v.size()], v[rng() % v.size()]);
      break;
    default:  // a --set override of an existing path
      if (doc.is_object() && !n.path.empty()) {
        json val = random_value(rng, donor);
        if (!doc.contains("__sets") || !doc["__sets"].is_array()) doc["__sets"] = json::array();
        doc["__sets"].push_back(n.path + "=" + (val.is_string() ? val.get<std::string>() : val.dump()));
      }
      break;
  }
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned int seed) {
  std::mt19937_64 rng(seed);
  if (rng() % 2) {
    try {
      json doc = json::parse(data, data + size);
      const int rounds = 1 + static_cast<int>(rng() % 3);
      for (int r = 0; r < rounds; ++r) mutate_json(doc, rng);
      const std::string out = doc.dump();
      if (out.size() <= max_size) {
        std::copy(out.begin(), out.end(), data);
        return out.size();
      }
    } catch (const json::exception&) {
      // not JSON: a byte-level mutation below
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}
#endif  // MENISCUS_LIBFUZZER
