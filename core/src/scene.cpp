#include "scene_input.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/scene.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace meniscus {

namespace {

// "line L, column C" of byte offset `upto` (0-based) in `text`.
std::string line_col(const std::string& text, std::size_t upto) {
  std::size_t line = 1, col = 1;
  upto = std::min(upto, text.size());
  for (std::size_t i = 0; i < upto; ++i) {
    if (text[i] == '\n') { ++line; col = 1; } else ++col;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// A name (from a file) cut to a length a message can show.
std::string quoted(const std::string& s) {
  return "'" + (s.size() > 120 ? s.substr(0, 117) + "..." : s) + "'";
}

// fs::exists / is_regular_file without exceptions: names too long for the file system, or with
// components that are not folders, are simply absent.
bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string canonical_or(const fs::path& p) {
  std::error_code ec;
  auto c = fs::canonical(p, ec);
  return ec ? p.string() : c.string();
}

}  // namespace

json read_json_file(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (fs::is_directory(st))
    throw InputError(path, "", "a readable JSON file", "a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "a readable JSON file", fs::exists(st) ? "a file that cannot be read" : "no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    throw InputError(path, "", "valid JSON", "a syntax error at " + line_col(text, e.byte == 0 ? 0 : e.byte - 1) + " (" + msg + ")");
  } catch (const json::exception& e) {
    // E.g. out_of_range.406 "number overflow parsing '1e400'": valid syntax, but no double holds it.
    std::string msg = e.what();
    if (auto p = msg.find("] "); p != std::string::npos) msg = msg.substr(p + 2);
    std::string where;
    if (auto a = msg.find('\''), b = msg.rfind('\''); a != std::string::npos && b > a + 1)
      if (auto at = text.find(msg.substr(a + 1, b - a - 1)); at != std::string::npos) where = " at " + line_col(text, at);
    throw InputError(path, "", "valid JSON with numbers a double can hold", "a value that cannot be read" + where + " (" + msg + ")");
  }
}

std::vector<std::string> data_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("MENISCUS_PATH")) {
    std::stringstream ss(env);
    std::string d;
    while (std::getline(ss, d, ':'))
      if (!d.empty()) dirs.push_back(d);
  }
#ifdef MENISCUS_SOURCE_DIR
  dirs.push_back(MENISCUS_SOURCE_DIR);
#endif
  std::error_code ec;
  const auto cwd = fs::current_path(ec);
  if (!ec) dirs.push_back(cwd.string());
  return dirs;
}

std::string default_scene_path() {
  // The square droplet once it exists; the Taylor-Green vortex before that.
  for (const char* name : {"square_droplet.json", "taylor_green.json"})
    for (auto& d : data_dirs()) {
      fs::path p = fs::path(d) / "scenes" / name;
      if (fs::exists(p)) return p.string();
    }
  return "scenes/square_droplet.json";
}

std::vector<std::string> tagged_schemes(const std::string& dir, const std::string& tag) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const json tags = read_json_file(e.path().string()).value("tags", json::array());
    if (std::find(tags.begin(), tags.end(), tag) != tags.end()) out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

static json parse_value(const std::string& s, const std::string& file, const std::string& path) {
  try {
    return json::parse(s);
  } catch (const json::parse_error&) {
    return json(s);  // not JSON: a plain string such as a kernel name
  } catch (const json::exception& e) {
    // Valid syntax that no double holds (1e400): neither a number nor meant as a string.
    std::string pointer = "/" + path;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    throw InputError(file, pointer, "a value that parses as JSON with numbers a double can hold", quoted(s) + " (" + e.what() + ")");
  }
}

// The index of the one element of `arr` whose "name" (failing that, whose "type") is `key`.
static long find_named(const json& arr, const std::string& key, const std::string& file, const std::string& pointer,
                       const std::string& parent) {
  std::vector<std::string> names;
  for (const char* field : {"name", "type"}) {
    long found = -1, count = 0;
    for (std::size_t q = 0; q < arr.size(); ++q) {
      const json& e = arr[q];
      if (!e.is_object() || !e.contains(field) || !e[field].is_string()) continue;
      names.push_back(e[field].get<std::string>());
      if (e[field] == key) { found = static_cast<long>(q); ++count; }
    }
    if (count == 1) return found;
    if (count > 1)
      throw InputError(file, pointer, "an index, or a " + std::string(field) + " that only one element of the array at " + parent +
                                          " has", quoted(key) + " (" + std::to_string(count) + " elements have it)");
  }
  throw InputError(file, pointer,
                   "an index below " + std::to_string(arr.size()) + ", or the name of an element, of the array at " + parent,
                   quoted(key), nearest_names(key, names));
}

void apply_set(json& doc, const std::string& assignment, const std::string& file) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(file, "", "an override of the form PATH=VALUE (e.g. time.tf=0.1)", "'" + assignment + "'");
  const std::string path = assignment.substr(0, eq);
  json value = parse_value(assignment.substr(eq + 1), file, path);
  json* node = &doc;
  std::string pointer;
  std::stringstream ss(path);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (parts.empty()) throw InputError(file, "", "an override of the form PATH=VALUE (e.g. time.tf=0.1)", quoted(assignment));
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& key = parts[k];
    if (key.empty()) throw InputError(file, pointer, "a dotted path without empty parts", quoted(path));
    const std::string parent = pointer.empty() ? "/" : pointer;
    pointer += "/" + key;
    const bool last = k + 1 == parts.size();
    if (node->is_array()) {
      char* end = nullptr;
      errno = 0;
      long idx = std::strtol(key.c_str(), &end, 10);
      if (*end || end == key.c_str()) {
        // A name instead of an index: the element whose "name" is the key (a stage), else the one
        // whose "type" is (an equation), so that inserting a stage does not break an override.
        idx = find_named(*node, key, file, pointer, parent);
        pointer = parent == "/" ? "/" + std::to_string(idx) : parent + "/" + std::to_string(idx);
      } else if (errno || idx < 0 || idx >= static_cast<long>(node->size())) {
        throw InputError(file, pointer, "an index below " + std::to_string(node->size()) + " into the array at " + parent, quoted(key));
      }
      node = &(*node)[idx];
    } else {
      if (node->is_null()) *node = json::object();
      else if (!node->is_object()) {
        throw InputError(file, pointer, "an object or array at " + parent + " to descend into (for '" + key + "')",
                         detail::dump_short(*node));
      }
      node = &(*node)[key];
    }
    if (last) *node = value;
  }
}

static std::string find_scheme_file(const std::string& name, const std::string& scene_file, const std::string& pointer) {
  std::vector<fs::path> tries;
  const fs::path given(name);
  fs::path scene_dir = fs::path(scene_file).parent_path();
  if (scene_file.empty()) {
    std::error_code ec;
    scene_dir = fs::current_path(ec);
  }
  if (given.extension() == ".json") {
    tries.push_back(scene_dir / given);
    tries.push_back(given);
  }
  const std::string file = given.extension() == ".json" ? name : name + ".json";
  tries.push_back(scene_dir / ".." / "schemes" / file);
  tries.push_back(scene_dir / "schemes" / file);
  for (auto& d : data_dirs()) tries.push_back(fs::path(d) / "schemes" / file);
  for (auto& p : tries)
    if (is_file(p)) return canonical_or(p);
  std::vector<std::string> known;
  for (auto& d : data_dirs()) {
    fs::path dir = fs::path(d) / "schemes";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
      if (it->path().extension() == ".json") known.push_back(it->path().stem().string());
  }
  std::sort(known.begin(), known.end());
  throw InputError(scene_file, pointer, "the name of a scheme in schemes/ or a path to a scheme file", quoted(name),
                   nearest_names(name, known));
}

SceneSource load_scene_json(json scene, const std::string& file, const std::vector<std::string>& sets) {
  if (!scene.is_object()) throw InputError(file, "", "a JSON object (a scene)", std::string(scene.type_name()));
  SceneSource src;
  src.scene_file = file;
  std::vector<std::string> late;
  // Errors in an override name the override and the scene it applies to.
  auto origin = [&](const std::string& s) {
    return "--set " + (s.size() > 80 ? s.substr(0, 77) + "..." : s) + " (on " + (file.empty() ? std::string("<input>") : file) + ")";
  };
  for (auto& s : sets) {
    if (s.rfind("scheme.", 0) == 0) late.push_back(s);
    else apply_set(scene, s, origin(s));
  }
  src.scheme_file = file;
  if (scene.contains("scheme") && scene["scheme"].is_string()) {
    const std::string name = scene["scheme"].get<std::string>();
    src.scheme_file = find_scheme_file(name, file, "/scheme");
    if (!file.empty() && src.scheme_file == canonical_or(file))
      throw InputError(file, "/scheme", "the name or path of a scheme file other than this scene",
                       quoted(name) + ", which is this scene file itself");
    json scheme = read_json_file(src.scheme_file);
    // Schemes do not include other schemes: a "scheme" key inside one is a mistake (and one naming
    // the file itself would be a cycle), reported as such rather than as an unknown key.
    if (scheme.is_object() && scheme.contains("scheme")) {
      std::string found = "a \"scheme\" key";
      if (scheme["scheme"].is_string()) {
        const std::string inner = scheme["scheme"].get<std::string>();
        found += " naming " + quoted(inner);
        try {
          const std::string target = find_scheme_file(inner, src.scheme_file, "/scheme");
          if (target == src.scheme_file) found += ", which is this scheme file itself (a cycle)";
          else if (!file.empty() && target == canonical_or(file)) found += ", which is the scene that uses this scheme (a cycle)";
        } catch (const InputError&) {
        }
      }
      throw InputError(src.scheme_file, "/scheme", "a scheme object (schemes cannot include or extend another scheme)", found);
    }
    scene["scheme"] = std::move(scheme);
  }
  for (auto& s : late) apply_set(scene, s, origin(s));
  src.scene = std::move(scene);
  return src;
}

SceneSource load_scene(const std::string& path, const std::vector<std::string>& sets) {
  std::string file = path;
  std::error_code ec;
  if (fs::exists(path, ec)) file = canonical_or(path);
  return load_scene_json(read_json_file(file), file, sets);
}

const std::vector<ParamSpec>& scene_keys() {
  using T = ParamType;
  static const std::vector<ParamSpec> k = {
      P("name", T::String, "short name of the scene").def(""),
      P("description", T::String, "what the scene models and where its setup comes from").def(""),
      P("reference", T::String, "paper or code the setup and its reference values come from").def(""),
      P("dim", T::Integer, "spatial dimension").min(2).max(3),
      P("dx", T::Number, "initial particle spacing (lattice)").unit("m").min(0, true),
      P("h_over_dx", T::Number, "smoothing length h divided by dx").min(0.5).max(4.0),
      P("kernel", T::Any, "kernel id (string) or {\"type\": id, ...parameters}"),
      P("scheme", T::Any, "scheme name (schemes/NAME.json), path, or inline scheme object"),
      P("domain", T::Any, "{\"min\": [..], \"max\": [..], \"periodic\": [bool per axis]}"),
      P("fluids", T::Any, "array of {\"name\", \"rho0\", \"nu\", \"colour\"}; the index is the phase"),
      P("surface_tension", T::Any, "array of {\"between\": [fluid, fluid], \"sigma\": N/m}").def(json::array()),
      P("constants", T::Any, "named numbers that scheme parameters may reference as \"$name\"").def(json::object()),
      P("gravity", T::Vector, "body acceleration (used by body_force)").unit("m/s^2").def(json::array()),
      P("regions", T::Any, "array of regions painted in order onto the lattice (later ones win)"),
      P("walls", T::Any, "{\"faces\": [\"x-\", \"y-\", ...], \"layers\", \"fluid\"}: layers of fixed wall particles outside "
                         "the named domain faces (Adami, Hu & Adams 2012)").def(json::object()),
      P("time", T::Any, "{\"tf\", \"dt\": number or \"auto\", \"cfl\", \"max_steps\", \"allow_unstable_dt\"}"),
      P("output", T::Any, "{\"every\": time between outputs, \"vtk\": bool}").def(json::object()),
      P("metrics", T::Any, "array of metric plugins {\"type\": id, ...parameters}").def(json::array()),
      P("health", T::Any, "instability criteria and their thresholds").def(json::object()),
      P("neighbours", T::Any, "{\"reorder_every\": steps between Morton reorderings}").def(json::object()),
      P("plugins", T::Any, "shared libraries with extra plugins, loaded before the scheme").def(json::array()),
  };
  return k;
}

const std::vector<ParamSpec>& scheme_keys() {
  using T = ParamType;
  static const std::vector<ParamSpec> k = {
      P("name", T::String, "short name of the scheme").def(""),
      P("description", T::String, "what the scheme computes").def(""),
      P("reference", T::String, "papers the scheme's equations come from").def(""),
      P("tags", T::Any, "labels by which tests, benchmarks and reports pick schemes out of schemes/ (e.g. \"surface_tension\", "
                        "\"two_phase\", \"seed\": the reference document's five)")
          .def(json::array()),
      P("plugins", T::Any, "shared libraries with extra plugins").def(json::array()),
      P("constants", T::Any, "defaults of the scheme's own \"$name\" values; the scene's constants of the same name win "
                             "(e.g. \"tvf\": true, so that --set constants.tvf=false switches a remedy off)")
          .def(json::object()),
      P("integrator", T::Any, "integrator id or {\"type\": id, ...}").def("predictor_corrector"),
      P("stages", T::Any, "ordered array of {\"name\", \"equations\": [{\"type\": id, \"h_factor\" or \"h\", ...}]}"),
  };
  return k;
}

json json_schema() {
  auto& reg = Registry::instance();
  json defs = json::object();
  json eq_variants = json::array();
  for (auto kind : all_plugin_kinds()) {
    for (auto* e : reg.entries(kind)) {
      json s = params_schema(e->info.params);
      s["properties"]["type"] = {{"const", e->info.id}};
      if (kind == PluginKind::Equation) {
        s["properties"]["h_factor"] = {{"type", "number"}, {"exclusiveMinimum", 0}};
        s["properties"]["h"] = {{"type", "number"}, {"exclusiveMinimum", 0}};
      }
      s["additionalProperties"] = false;
      s["description"] = e->info.doc;
      const std::string key = std::string(to_string(kind)) + ":" + e->info.id;
      defs[key] = s;
      if (kind == PluginKind::Equation) eq_variants.push_back({{"$ref", "#/$defs/" + key}});
    }
  }
  json scene = params_schema(scene_keys());
  scene["additionalProperties"] = false;
  json scheme = params_schema(scheme_keys());
  scheme["additionalProperties"] = false;
  scheme["properties"]["stages"] = {
      {"type", "array"},
      {"items", {{"type", "object"},
                 {"properties", {{"name", {{"type", "string"}}}, {"equations", {{"type", "array"}, {"items", {{"oneOf", eq_variants}}}}}}}}}};
  defs["scheme"] = scheme;
  scene["properties"]["scheme"] = {{"oneOf", json::array({{{"type", "string"}}, {{"$ref", "#/$defs/scheme"}}})}};
  scene["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  scene["title"] = "Meniscus scene";
  scene["$defs"] = defs;
  return scene;
}

}  // namespace meniscus
