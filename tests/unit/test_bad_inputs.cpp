// Bad input through the real `meniscus` binary (issue 7, "Robustness: bad input"). Every case is a
// scene (plus, where needed, a scheme file or a fake plugin next to it) that `meniscus run` must
// refuse with exit code 2 and a message naming the file, the JSON pointer, what was expected and
// what was found (and the nearest valid names for a misspelt one), writing nothing: the --out folder
// does not appear, and a folder holding an earlier run is left exactly as it was, even with --force.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using meniscus::json;

namespace {

// A small valid scene: 100 particles in a periodic unit box, two fluids, the wcsph scheme.
json base_scene() {
  return json::parse(R"({
    "name": "bad_input_base", "dim": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]},
    "dx": 0.1, "h_over_dx": 1.3, "kernel": "quintic_spline",
    "fluids": [{"name": "water", "rho0": 1.0, "nu": 0.01}, {"name": "oil", "rho0": 1.0, "nu": 0.01}],
    "surface_tension": [{"between": ["water", "oil"], "sigma": 1.0}],
    "constants": {"c0": 10.0, "p_b": 1.0},
    "regions": [{"shape": "all", "fluid": "water"},
                {"shape": "circle", "center": [0.5, 0.5], "radius": 0.25, "fluid": "oil"}],
    "scheme": "wcsph",
    "time": {"tf": 0.01},
    "output": {"vtk": false}
  })");
}

// The base scene changed by a JSON merge patch (RFC 7386: null removes a key, arrays are replaced).
std::string patched(const char* patch) {
  json s = base_scene();
  s.merge_patch(json::parse(patch));
  return s.dump(2);
}

// The base scene changed by a function (for edits a merge patch cannot express).
std::string edited(const std::function<void(json&)>& f) {
  json s = base_scene();
  f(s);
  return s.dump(2);
}

// A one-stage inline scheme.
std::string with_scheme(const char* scheme) {
  json s = base_scene();
  s["scheme"] = json::parse(scheme);
  return s.dump(2);
}

std::string wcsph_scheme_with(const std::function<void(json&)>& f) {
  json s = json::parse(std::ifstream(meniscus::testing::source_path("schemes/wcsph.json")));
  f(s);
  return s.dump(2);
}

struct BadCase {
  std::string name;
  // Files written into the case's folder; the first is the scene given to `meniscus run` unless
  // `scene` names another (e.g. one that does not exist).
  std::vector<std::pair<std::string, std::string>> files;
  std::string args;        // extra command-line arguments (e.g. --set)
  std::string file;        // the file the message must name (a name in the case folder), or "" for the scene
  std::string pointer;     // the JSON pointer the message must name ("/" for the whole file)
  std::vector<std::string> expect;  // further substrings: what was expected, found, the nearest names
  std::string scene = "";  // the scene argument, relative to the case folder ("" : files[0])
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

const std::string kScene = "scene.json";

std::vector<BadCase> bad_cases() {
  const std::string libm = "/usr/lib/x86_64-linux-gnu/libm.so.6";
  std::vector<BadCase> v = {
      // ---- malformed JSON: line and column --------------------------------------------------------
      {"MalformedJson", {{kScene, "{\n  \"dim\": 2,\n  \"dx\": 0.1,,\n  \"h_over_dx\": 1.3\n}\n"}}, "", "", "/",
       {"expected valid JSON", "line 3, column 13", "syntax error"}},
      {"MalformedJsonInSchemeFile",
       {{kScene, patched(R"({"scheme": "broken.json"})")}, {"broken.json", "{\"stages\": [\n  {\"name\": \"d\"\n]}\n"}},
       "", "broken.json", "/", {"expected valid JSON", "line 3, column 1"}},
      {"NumberTooLargeForADouble", {{kScene, "{\"dim\": 2,\n \"dx\": 1e400}\n"}}, "", "", "/",
       {"numbers a double can hold", "line 2, column 8", "1e400"}},
      // ---- wrong types ------------------------------------------------------------------------------
      {"WrongTypeDxIsAString", {{kScene, patched(R"({"dx": "0.1"})")}}, "", "", "/dx", {"expected number", "found string \"0.1\""}},
      {"WrongTypeDimIsFour", {{kScene, patched(R"({"dim": 4})")}}, "", "", "/dim", {"expected 2 or 3", "found number 4"}},
      {"WrongTypeRegionsIsAnObject", {{kScene, patched(R"({"regions": {"shape": "all"}})")}}, "", "", "/regions",
       {"expected an array of region objects", "found object"}},
      {"WrongLengthDomainMin", {{kScene, patched(R"({"domain": {"min": [0, 0, 0]}})")}}, "", "", "/domain/min",
       {"expected an array of 2 numbers", "found array [0,0,0]"}},
      {"WrongTypeSigmaIsAnArray",
       {{kScene, patched(R"({"surface_tension": [{"between": ["water", "oil"], "sigma": [1, 2]}]})")}}, "", "",
       "/surface_tension/0/sigma", {"expected number", "found array [1,2]"}},
      {"WrongTypeMaxStepsTooLargeForAnInteger", {{kScene, patched(R"({"time": {"max_steps": 1e300}})")}}, "", "",
       "/time/max_steps", {"expected an integer between", "found number 1e+300"}},
      // ---- missing required keys ----------------------------------------------------------------------
      {"MissingDim", {{kScene, patched(R"({"dim": null})")}}, "", "", "/dim", {"expected the spatial dimension", "found nothing"}},
      {"MissingFluids", {{kScene, patched(R"({"fluids": null})")}}, "", "", "/fluids",
       {"expected required parameter 'fluids'", "found nothing"}},
      {"MissingTimeTf", {{kScene, patched(R"({"time": {"tf": null}})")}}, "", "", "/time/tf",
       {"expected required parameter 'tf'", "found nothing"}},
      {"MissingCircleRadius", {{kScene, edited([](json& s) { s["regions"][1].erase("radius"); })}}, "", "", "/regions/1/radius",
       {"expected 'radius' for shape circle", "found nothing"}},
      // ---- unknown keys, with the nearest names --------------------------------------------------------
      {"UnknownKeyTopLevel", {{kScene, patched(R"({"gravty": [0, -1]})")}}, "", "", "/gravty",
       {"unknown key 'gravty'", "did you mean 'gravity'"}},
      {"UnknownKeyInDomain", {{kScene, patched(R"({"domain": {"periodc": [true, true]}})")}}, "", "", "/domain/periodc",
       {"unknown key 'periodc'", "'periodic'"}},
      {"UnknownKeyInRegion", {{kScene, edited([](json& s) { s["regions"][1]["radios"] = 0.2; })}}, "", "", "/regions/1/radios",
       {"unknown key 'radios'", "'radius'"}},
      {"UnknownKeyInSchemeStage",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equation": [{"type": "summation_density"}]}]})")}}, "", "",
       "/scheme/stages/0/equation", {"unknown key 'equation'", "'equations'"}},
      {"UnknownKeyInEquation",
       {{kScene, with_scheme(R"({"stages": [{"name": "eos", "equations": [{"type": "eos_isothermal", "c_0": 10}]}]})")}}, "",
       "", "/scheme/stages/0/equations/0/c_0", {"unknown key 'c_0'", "'c0'"}},
      {"UnknownKeyInEquationOfASchemeFile",
       {{kScene, patched(R"({"scheme": "mine.json"})")},
        {"mine.json", wcsph_scheme_with([](json& s) { s["stages"][2]["equations"][1]["nuu"] = 0.1; })}},
       "", "mine.json", "/stages/2/equations/1/nuu", {"unknown key 'nuu'"}},
      // ---- unknown plugin and scheme names, with the nearest names -----------------------------------
      {"UnknownKernel", {{kScene, patched(R"({"kernel": "quintic_splin"})")}}, "", "", "/kernel",
       {"a registered kernel plugin", "found 'quintic_splin'", "'quintic_spline'"}},
      {"UnknownEquation",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "sumation_density"}]}]})")}}, "", "",
       "/scheme/stages/0/equations/0/type", {"a registered equation plugin", "'summation_density'"}},
      {"UnknownIntegrator",
       {{kScene, with_scheme(R"({"integrator": "predictor_corector", "stages": [{"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/integrator", {"a registered integrator plugin", "'predictor_corrector'"}},
      {"UnknownMetric", {{kScene, patched(R"({"metrics": [{"type": "kinetic_energi"}]})")}}, "", "", "/metrics/0/type",
       {"a registered metric plugin", "'kinetic_energy'"}},
      {"UnknownInitializer",
       {{kScene, edited([](json& s) { s["regions"][0]["velocity"] = {{"type", "taylor_gren"}}; })}}, "", "",
       "/regions/0/velocity/type", {"a registered initializer plugin", "'taylor_green'"}},
      {"UnknownSchemeName", {{kScene, patched(R"({"scheme": "csff"})")}}, "", "", "/scheme",
       {"the name of a scheme in schemes/", "found 'csff'", "'csf'"}},
      // a name that begins like an id, and a scheme found in two data directories suggested once
      {"UnknownKernelPrefix", {{kScene, patched(R"({"kernel": "quintc"})")}}, "", "", "/kernel",
       {"found 'quintc' (did you mean 'quintic_spline'?)"}},
      {"UnknownSchemeSuggestedOnce", {{kScene, patched(R"({"scheme": "cfs"})")}}, "", "", "/scheme",
       {"found 'cfs' (did you mean 'csf', 'csf_fixed_width_curvature' or 'csf_smooth_curvature'?)"}},
      {"UndefinedConstant",
       {{kScene, with_scheme(R"({"stages": [{"name": "eos", "equations": [{"type": "eos_isothermal", "c0": "$c1"}]}]})")}}, "",
       "", "/scheme/stages/0/equations/0/c0", {"a constant defined in the scene's (or the scheme's) \"constants\"", "'$c1'", "'c0'"}},
      // ---- parameters out of range ------------------------------------------------------------------
      {"NegativeDx", {{kScene, patched(R"({"dx": -0.1})")}}, "", "", "/dx", {"expected a value > 0", "found -0.1"}},
      {"ZeroDx", {{kScene, patched(R"({"dx": 0})")}}, "", "", "/dx", {"expected a value > 0", "found 0"}},
      {"HOverDxBelowTheKernelsRange", {{kScene, patched(R"({"kernel": "cubic_spline", "h_over_dx": 0.6})")}}, "", "", "/h_over_dx",
       {"between 1 and 4 for kernel 'cubic_spline'", "found 0.6 (a support radius of 1.2 dx)"}},
      {"HOverDxAboveTheKernelsRange",
       {{kScene, patched(R"({"dx": 0.02, "kernel": {"type": "gaussian", "truncate": 5}, "h_over_dx": 3})")}}, "", "",
       "/h_over_dx", {"between 0.4 and 2.4 for kernel 'gaussian'", "found 3 (a support radius of 15 dx)"}},
      {"HOverDxBelowTheGlobalMinimum", {{kScene, patched(R"({"h_over_dx": 0.3})")}}, "", "", "/h_over_dx",
       {"expected a value >= 0.5", "found 0.3"}},
      {"NegativeDensity", {{kScene, edited([](json& s) { s["fluids"][1]["rho0"] = -1000; })}}, "", "", "/fluids/1/rho0",
       {"expected a value > 0", "found -1000"}},
      {"NegativeViscosity", {{kScene, edited([](json& s) { s["fluids"][0]["nu"] = -0.01; })}}, "", "", "/fluids/0/nu",
       {"expected a value >= 0", "found -0.01"}},
      {"NegativeSigma", {{kScene, patched(R"({"surface_tension": [{"between": ["water", "oil"], "sigma": -1}]})")}}, "", "",
       "/surface_tension/0/sigma", {"expected a value >= 0", "found -1"}},
      {"CflZero", {{kScene, patched(R"({"time": {"cfl": 0}})")}}, "", "", "/time/cfl", {"expected a value > 0", "found 0"}},
      {"CflNegative", {{kScene, patched(R"({"time": {"cfl": -0.5}})")}}, "", "", "/time/cfl", {"expected a value > 0", "found -0.5"}},
      {"SupportRadiusAboveHalfThePeriodicBox", {{kScene, patched(R"({"dx": 0.25, "h_over_dx": 1.0})")}}, "", "", "/h_over_dx",
       {"at most half the periodic box length", "0.75", "found h = 0.25"}},
      {"SupportRadiusAboveHalfThePeriodicBoxThroughAnHFactor",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "summation_density", "h_factor": 3}]},
                                           {"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/stages/0/equations/0/h_factor", {"at most half the periodic box length", "h_factor 3"}},
      {"SupportRadiusAboveHalfThePeriodicBoxThroughAnH",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "summation_density", "h": 0.3}]},
                                           {"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/stages/0/equations/0/h", {"at most half the periodic box length"}},
      {"EquationWithBothHAndHFactor",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "summation_density", "h": 0.1, "h_factor": 2}]},
                                           {"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/stages/0/equations/0/h", {"either \"h_factor\" or \"h\"", "h_factor 2 and h 0.1"}},
      {"EquationHNotPositive",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "summation_density", "h": 0}]},
                                           {"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/stages/0/equations/0/h", {"a number > 0", "found number 0"}},
      {"FixedTimeStepAboveTheStabilityLimit", {{kScene, patched(R"({"time": {"dt": 0.05}})")}}, "", "", "/time/dt",
       {"at most the stability limit", "allow_unstable_dt", "found 0.05"}},
      {"FixedTimeStepThatCannotAdvanceTime", {{kScene, patched(R"({"time": {"dt": 1e-300}})")}}, "", "", "/time/dt",
       {"a time step that advances t", "found 1e-300"}},
      {"AutomaticTimeStepWithNoLimitingEquation",
       {{kScene, with_scheme(R"({"stages": [{"name": "d", "equations": [{"type": "summation_density"}]}]})")}}, "", "", "/time/dt",
       {"an equation that limits the time step", "found \"auto\" with no limiting equation"}},
      // ---- geometry --------------------------------------------------------------------------------------
      {"CircleOutsideTheDomain", {{kScene, edited([](json& s) { s["regions"][1]["center"] = {3.0, 0.5}; })}}, "", "", "/regions/1",
       {"a circle overlapping the domain [0, 1] along axis 0", "found one outside it, [2.75, 3.25]"}},
      {"BoxOutsideTheDomain",
       {{kScene, edited([](json& s) { s["regions"].push_back({{"shape", "box"}, {"fluid", "oil"}, {"min", {0.2, 1.5}}, {"max", {0.4, 2}}}); })}},
       "", "", "/regions/2", {"a box overlapping the domain [0, 1] along axis 1", "found a box outside it, [1.5, 2]"}},
      {"ZeroParticles",
       {{kScene, patched(R"({"regions": [{"shape": "circle", "center": [0.5, 0.5], "radius": 0.001, "fluid": "water"}]})")}}, "",
       "", "/regions", {"regions that contain lattice points", "found a scene with zero particles"}},
      {"DomainLengthOverflows", {{kScene, patched(R"({"domain": {"min": [-1e308, 0], "max": [1e308, 1], "periodic": [false, false]}})")}},
       "", "", "/domain/max/0", {"a domain length a double can hold"}},
      // ---- scheme dataflow ----------------------------------------------------------------------------
      {"DataflowReadsAFieldNobodyWrites",
       {{kScene, with_scheme(R"({"stages": [{"name": "forces", "equations": [{"type": "pressure_gradient"}]}]})")}}, "", "",
       "/scheme/stages/0/equations/0", {"field 'p' (read by 'pressure_gradient' in stage 'forces')", "found no equation of the scheme writes it"}},
      {"DataflowReadsBeforeALaterStageWrites",
       {{kScene, with_scheme(R"({"stages": [{"name": "forces", "equations": [{"type": "pressure_gradient"}]},
                                           {"name": "eos", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/stages/0/equations/0", {"field 'p'", "written by an earlier stage", "first written later, by stage 'eos' (eos_isothermal)"}},
      {"DataflowInASchemeFile",
       {{kScene, patched(R"({"scheme": "swapped.json"})")},
        {"swapped.json", wcsph_scheme_with([](json& s) { std::swap(s["stages"][1], s["stages"][2]); })}},
       "", "swapped.json", "/stages/1/equations/0", {"field 'p'", "first written later, by stage 'eos'"}},
      // ---- schemes that include themselves (there are no includes: a scheme names no other scheme) ---
      {"SceneNamesItselfAsItsScheme", {{kScene, patched(R"({"scheme": "scene.json"})")}}, "", "", "/scheme",
       {"a scheme file other than this scene", "which is this scene file itself"}},
      {"SchemeFileNamesItself",
       {{kScene, patched(R"({"scheme": "loop.json"})")}, {"loop.json", wcsph_scheme_with([](json& s) { s["scheme"] = "loop.json"; })}},
       "", "loop.json", "/scheme", {"schemes cannot include or extend another scheme", "which is this scheme file itself (a cycle)"}},
      {"SchemeFileNamesTheSceneBack",
       {{kScene, patched(R"({"scheme": "back.json"})")}, {"back.json", wcsph_scheme_with([](json& s) { s["scheme"] = "scene.json"; })}},
       "", "back.json", "/scheme", {"schemes cannot include", "which is the scene that uses this scheme (a cycle)"}},
      {"SchemeNameTooLongForTheFileSystem", {{kScene, patched(("{\"scheme\": \"" + std::string(5000, 'w') + "\"}").c_str())}}, "",
       "", "/scheme", {"the name of a scheme in schemes/", "found 'www"}},
      // ---- external plugins -------------------------------------------------------------------------
      {"PluginPathDoesNotExist", {{kScene, patched(R"({"plugins": ["no/such/libplugin.so"]})")}}, "", "", "/plugins/0",
       {"an existing plugin library", "'no/such/libplugin.so' (no such file)"}},
      {"SchemePluginPathDoesNotExist",
       {{kScene, with_scheme(R"({"plugins": ["gone.so"], "stages": [{"name": "eos", "equations": [{"type": "eos_isothermal", "c0": 10}]}]})")}},
       "", "", "/scheme/plugins/0", {"an existing plugin library", "'gone.so' (no such file)"}},
      {"PluginIsATextFile", {{kScene, patched(R"({"plugins": ["notes.so"]})")}, {"notes.so", "not a shared library\n"}}, "", "",
       "/plugins/0", {"expected a loadable plugin library", "notes.so"}},
      {"PluginWithoutTheEntryPoint", {{kScene, edited([&](json& s) { s["plugins"] = {libm}; })}}, "", "", "/plugins/0",
       {"exporting meniscus_plugin_entry", "'" + libm + "', which does not export it"}},
      // ---- fluids and surface tension -----------------------------------------------------------------
      {"EmptyFluidsList", {{kScene, patched(R"({"fluids": []})")}}, "", "", "/fluids",
       {"a non-empty array of fluid objects", "found an empty array"}},
      {"DuplicateFluidNames", {{kScene, edited([](json& s) { s["fluids"][1]["name"] = "water"; })}}, "", "", "/fluids/1/name",
       {"a fluid name not used before", "found 'water' again"}},
      {"RegionNamesAnUnknownFluid", {{kScene, edited([](json& s) { s["regions"][1]["fluid"] = "oill"; })}}, "", "",
       "/regions/1/fluid", {"the name of a fluid", "found 'oill'", "'oil'"}},
      {"SigmaForMorePairsThanTheFluidsMake",
       {{kScene, patched(R"({"surface_tension": [{"between": ["water", "oil"], "sigma": 1}, {"between": ["oil", "water"], "sigma": 2}]})")}},
       "", "", "/surface_tension/1/between", {"each pair of fluids at most once (2 fluids make 1 pair)", "the pair 'oil'/'water' again"}},
      {"SigmaWithOnlyOneFluid",
       {{kScene, patched(R"({"fluids": [{"name": "water", "rho0": 1}], "regions": [{"shape": "all", "fluid": "water"}]})")}}, "", "",
       "/surface_tension/0/between/1", {"the name of a fluid", "found 'oil'"}},
      // ---- plugins' own checks, located by the loader ---------------------------------------------------
      {"MetricFluidIndexBeyondTheFluids", {{kScene, patched(R"({"metrics": [{"type": "laplace_pressure", "inner": 5, "outer": 0}]})")}},
       "", "", "/metrics/0", {"two different fluid indices below 2", "found 5, 0"}},
      {"BodyForceWithTheWrongDimension",
       {{kScene, with_scheme(R"({"stages": [{"name": "e", "equations": [{"type": "eos_isothermal", "c0": 10}, {"type": "body_force", "g": [0, 0, -9.8]}]}]})")}},
       "", "", "/scheme/stages/0/equations/1/g", {"2 components", "(equation 'body_force')", "found 3 components"}},
      // ---- the command line -----------------------------------------------------------------------------
      {"SetIntoANumber", {{kScene, base_scene().dump(2)}}, "--set dx.value=0.05", "--set dx.value=0.05", "/dx/value",
       {"an object or array at /dx to descend into", "found number 0.1", "scene.json"}},
      {"SetIntoAString", {{kScene, base_scene().dump(2)}}, "--set fluids.0.name.first=x", "--set fluids.0.name.first=x",
       "/fluids/0/name/first", {"an object or array at /fluids/0/name", "found string \"water\""}},
      {"SetNumberTooLargeForADouble", {{kScene, base_scene().dump(2)}}, "--set dx=1e400", "--set dx=1e400", "/dx",
       {"numbers a double can hold", "found '1e400'"}},
      {"SetIndexBeyondTheArray", {{kScene, base_scene().dump(2)}}, "--set fluids.7.nu=0", "--set fluids.7.nu=0", "/fluids/7",
       {"an index below 2 into the array at /fluids", "found '7'"}},
      {"SetStageNameMisspelt", {{kScene, base_scene().dump(2)}}, "--set fluids.watr.nu=0", "--set fluids.watr.nu=0", "/fluids/watr",
       {"an index below 2, or the name of an element, of the array at /fluids", "found 'watr'", "'water'"}},
      {"SceneFileDoesNotExist", {}, "", "missing.json", "/", {"a readable JSON file", "found no such file"}, "missing.json"},
      {"SceneIsADirectory", {{"folder.json/keep", "{}"}}, "", "folder.json", "/", {"a readable JSON file", "found a directory"},
       "folder.json"},
      // ---- bad matrices (`meniscus matrix`) -------------------------------------------------------------
      // TODO(issue 7, bad input): bad matrix files belong here, left to the author of `meniscus matrix`
      // (apps/meniscus/matrix.cpp, written in parallel with this file): an unknown axis path, an empty
      // axis, a value of the wrong type for its path, a matrix naming a missing scene, a cell that is
      // itself an invalid scene. Each must exit 2, name the matrix file and the JSON pointer, say what
      // was expected and found, and write nothing. They need `meniscus matrix FILE --out DIR` instead
      // of `run`, so they take a `command` field in BadCase or a table of their own.
  };
  return v;
}

class BadInput : public ::testing::TestWithParam<BadCase> {
 protected:
  void SetUp() override {
    dir_ = fs::path(meniscus::testing::temp_dir()) / "bad_inputs" / GetParam().name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    dir_ = fs::canonical(dir_);
    // run_cli logs into temp_dir(): the case's folder keeps everything of a case together.
    setenv("TEST_TMPDIR", dir_.c_str(), 1);
    for (auto& [name, text] : GetParam().files) {
      const fs::path p = dir_ / name;
      fs::create_directories(p.parent_path());
      std::ofstream(p, std::ios::binary) << text;
    }
  }
  void TearDown() override { unsetenv("TEST_TMPDIR"); }

  std::string scene_path() const {
    const auto& c = GetParam();
    return (dir_ / (c.scene.empty() ? c.files.at(0).first : c.scene)).string();
  }

  fs::path dir_;
};

// A folder holding an earlier run: what must survive a refused run, byte for byte and unmodified.
std::map<std::string, std::pair<std::string, fs::file_time_type>> snapshot(const fs::path& dir) {
  std::map<std::string, std::pair<std::string, fs::file_time_type>> out;
  for (auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::stringstream ss;
    ss << std::ifstream(e.path(), std::ios::binary).rdbuf();
    out[fs::relative(e.path(), dir).string()] = {ss.str(), fs::last_write_time(e.path())};
  }
  return out;
}

TEST_P(BadInput, IsRefusedWithExitCode2AClearMessageAndNoFiles) {
  const BadCase& c = GetParam();
  const std::string scene = scene_path();
  const fs::path out = dir_ / "out";
  std::string log;
  const int rc = meniscus::testing::run_cli("run " + scene + " --out " + out.string() + " --no-progress " + c.args, &log);
  EXPECT_EQ(rc, 2) << log;

  // The message: "FILE: at POINTER: expected WHAT, found WHAT" (+ "did you mean" for names).
  const std::string file = c.file.empty() ? scene : (c.file.rfind("--set", 0) == 0 ? c.file : (dir_ / c.file).string());
  EXPECT_NE(log.find("error: " + file), std::string::npos) << "names the file " << file << ":\n" << log;
  EXPECT_NE(log.find(": at " + c.pointer + ": expected "), std::string::npos) << "names the pointer " << c.pointer << ":\n" << log;
  EXPECT_NE(log.find(", found "), std::string::npos) << log;
  for (auto& s : c.expect) EXPECT_NE(log.find(s), std::string::npos) << "'" << s << "' in:\n" << log;
  EXPECT_EQ(log.find("internal error"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out)) << "a refused run writes nothing";

  // An earlier run in the folder stays untouched, even when --force allows overwriting it.
  const fs::path earlier = dir_ / "earlier";
  fs::create_directories(earlier);
  std::ofstream(earlier / "summary.json") << "{\"status\": \"completed\"}\n";
  std::ofstream(earlier / "series.csv") << "step,t\n0,0\n";
  std::ofstream(earlier / "resolved_scene.json") << "{}\n";
  std::ofstream(earlier / "particles.pvd") << "<VTKFile/>\n";
  std::ofstream(earlier / "particles_000000.vtu") << "<VTKFile/>\n";
  const auto before = snapshot(earlier);
  std::string log2;
  EXPECT_EQ(meniscus::testing::run_cli("run " + scene + " --out " + earlier.string() + " --force --no-progress " + c.args, &log2), 2)
      << log2;
  EXPECT_EQ(snapshot(earlier), before) << "the earlier run is untouched";
  EXPECT_EQ(log2.find("internal error"), std::string::npos) << log2;
}

INSTANTIATE_TEST_SUITE_P(Robustness, BadInput, ::testing::ValuesIn(bad_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return i.param.name; });

TEST(BadInputTable, HasAtLeast32CasesWithDistinctNames) {
  const auto cases = bad_cases();
  EXPECT_GE(cases.size(), 32u);
  std::set<std::string> names;
  for (auto& c : cases) EXPECT_TRUE(names.insert(c.name).second) << c.name;
}

// The other side of the stability check: with time.allow_unstable_dt the same fixed dt is a warning
// and the run proceeds (1.5x the acoustic limit for a few steps stays bounded).
TEST(BadInputUnstableDt, AllowedAboveTheLimitWarnsAndRuns) {
  const fs::path dir = fs::path(meniscus::testing::temp_dir()) / "bad_inputs" / "AllowedUnstableDt";
  fs::remove_all(dir);
  fs::create_directories(dir);
  setenv("TEST_TMPDIR", dir.c_str(), 1);
  const fs::path scene = dir / "scene.json";
  std::ofstream(scene) << patched(R"({"time": {"dt": 0.005, "allow_unstable_dt": true}})");
  const fs::path out = dir / "out";
  std::string log;
  EXPECT_EQ(meniscus::testing::run_cli("run " + scene.string() + " --out " + out.string() + " --no-progress", &log), 0) << log;
  EXPECT_NE(log.find("[warning]"), std::string::npos) << log;
  EXPECT_NE(log.find("exceeds the stability limit"), std::string::npos) << log;
  EXPECT_NE(log.find("allow_unstable_dt"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  // Without the flag the same scene is refused (the table covers the message).
  std::ofstream(scene) << patched(R"({"time": {"dt": 0.005}})");
  EXPECT_EQ(meniscus::testing::run_cli("run " + scene.string() + " --out " + (dir / "out2").string() + " --no-progress", &log), 2) << log;
  EXPECT_FALSE(fs::exists(dir / "out2"));
  unsetenv("TEST_TMPDIR");
}

}  // namespace
