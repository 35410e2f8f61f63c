#pragma once
// Shared helpers for tests that build scenes in memory.
#include <meniscus/run.hpp>
#include <meniscus/scene.hpp>
#include <meniscus/simulation.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <string>
#include <vector>

namespace meniscus::testing {

inline std::string source_path(const std::string& rel) { return std::string(MENISCUS_SOURCE_DIR) + "/" + rel; }

// The schemes in schemes/ that carry `tag` in their "tags" (sorted by name): tests enumerate the seed
// schemes this way, so a new scheme tagged "seed" is tested without editing them.
inline std::vector<std::string> tagged_schemes(const std::string& tag) {
  return meniscus::tagged_schemes(source_path("schemes"), tag);
}

// Scratch space for test output: $TEST_TMPDIR when set, else test_tmp/ in this build tree, so that two
// builds (two checkouts, or a sanitizer build beside the normal one) running their suites at once
// never write the same files.
inline std::string temp_dir() {
  if (const char* e = std::getenv("TEST_TMPDIR"); e && *e) return std::string(e) + "/";
  const std::string d = std::string(MENISCUS_TEST_TMP) + "/";
  std::filesystem::create_directories(d);
  return d;
}

// Runs scenes/SCENE.json (quiet, `sets` as given) into temp_dir()/TAG and returns its summary.json with
// the exit code added as "exit_code": for tests that judge a run that may go unstable.
inline json run_scene_summary(const std::string& scene, const std::string& tag, std::vector<std::string> sets) {
  RunOptions o;
  o.scene = source_path("scenes/" + scene + ".json");
  o.out = temp_dir() + "/" + tag;
  o.force = true;
  o.progress = false;
  o.verdict = false;
  o.sets = std::move(sets);
  const int rc = run_scene(o);
  std::ifstream in(o.out + "/summary.json");
  json s = json::parse(in);
  s["exit_code"] = rc;
  return s;
}

// Runs scenes/SCENE.json (quiet, no VTK snapshots, plus `sets`) into temp_dir()/TAG, expects exit
// code `expect_rc` and returns its summary.json: the reduced runs of the scene tests.
inline json run_scene_file(const std::string& scene, const std::string& tag, std::vector<std::string> sets, int expect_rc = 0) {
  sets.push_back("output.vtk=false");
  json s = run_scene_summary(scene, tag, std::move(sets));
  EXPECT_EQ(s["exit_code"].get<int>(), expect_rc) << scene;
  return s;
}

inline double summary_metric(const json& s, const char* k) { return s["metrics"][k].get<double>(); }

// A summary metric, NaN where it is null (a run too short to measure it).
inline double metric_or_nan(const json& s, const std::string& k) {
  const json& v = s["metrics"][k];
  return v.is_number() ? v.get<double>() : NAN;
}

// A small periodic 2D box of one fluid with the wcsph scheme; tweak with apply_set-style overrides.
inline json basic_scene() {
  return json::parse(R"({
    "name": "test_box", "dim": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]},
    "dx": 0.05, "h_over_dx": 1.3, "kernel": "quintic_spline",
    "fluids": [{"name": "a", "rho0": 1.0, "nu": 0.01}, {"name": "b", "rho0": 2.0, "nu": 0.02}],
    "constants": {"c0": 10.0, "p_b": 1.0},
    "regions": [{"shape": "all", "fluid": "a"}, {"shape": "circle", "center": [0.5, 0.5], "radius": 0.25, "fluid": "b"}],
    "scheme": "wcsph",
    "time": {"tf": 0.01}
  })");
}

template <int D>
std::unique_ptr<Simulation<D>> build(json scene, const std::vector<std::string>& sets = {}) {
  return build_simulation<D>(load_scene_json(std::move(scene), source_path("scenes/test.json"), sets));
}

// Runs the `meniscus` binary; returns its exit code, output in `out`.
inline int run_cli(const std::string& args, std::string* out = nullptr) {
  // One log per process and call: ctest -j runs several test processes at once.
  static int calls = 0;
  const std::string log = meniscus::testing::temp_dir() + "/cli_out_" + std::to_string(::getpid()) + "_" +
                          std::to_string(calls++) + ".txt";
  const std::string cmd = std::string(MENISCUS_BINARY) + " " + args + " > " + log + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (out) {
    FILE* f = std::fopen(log.c_str(), "r");
    out->clear();
    if (f) {
      char buf[4096];
      std::size_t k;
      while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) out->append(buf, k);
      std::fclose(f);
    }
  }
  std::remove(log.c_str());
  return WEXITSTATUS(rc);
}

}  // namespace meniscus::testing
