// `meniscus matrix`: cells of a product and of an explicit list, unstable / failed / timed-out cells
// recorded while the matrix goes on, --resume, --plan and --collect, and bad matrix files.
#include "test_helpers.hpp"

#include <meniscus/params.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <signal.h>

namespace fs = std::filesystem;
using meniscus::json;

namespace {

std::string tmp(const std::string& name) {
  const std::string d = meniscus::testing::temp_dir() + "/matrix_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

json read(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

int count_lines(const std::string& path) {
  std::ifstream in(path);
  std::string l;
  int n = 0;
  while (std::getline(in, l)) n += !l.empty();
  return n;
}

const json& cell(const json& m, const std::string& id) {
  for (auto& c : m["cells"])
    if (c["id"] == id) return c;
  throw std::runtime_error("no cell " + id);
}

// A short static droplet at coarse resolution: each cell runs in well under a second.
const char* kCommon = R"("scene": "static_droplet", "set": {"time.tf": 0.02, "output.vtk": false, "dx": 0.05})";

}  // namespace

TEST(MatrixCli, ProductRunsEveryCellAndWritesCsvAndJson) {
  const std::string d = tmp("product");
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(,
    "axes": [{"path": "scheme", "values": ["csf", "adami_2010"]},
             {"path": "kernel", "values": ["quintic_spline", "wendland_c2", "cubic_spline"]}]})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --jobs 2 --no-charts", &out), 0) << out;
  json m = read(d + "/out/matrix.json");
  ASSERT_EQ(m["cells"].size(), 6u);
  EXPECT_EQ(m["axes"], json({"scheme", "kernel"}));
  // The first axis varies slowest.
  EXPECT_EQ(cell(m, "c0000")["axes"]["scheme"], "csf");
  EXPECT_EQ(cell(m, "c0002")["axes"]["kernel"], "cubic_spline");
  EXPECT_EQ(cell(m, "c0003")["axes"]["scheme"], "adami_2010");
  for (auto& c : m["cells"]) {
    EXPECT_EQ(c["status"], "completed") << c.dump();
    EXPECT_EQ(c["particles"], 400);
    EXPECT_GT(c["steps"].get<int>(), 0);
    EXPECT_GT(c["us_per_particle_step"].get<double>(), 0);
    EXPECT_TRUE(c["metrics"].contains("dp_exact"));
    // Each cell is one run in its own folder, with the overrides of its axes.
    json s = read(d + "/out/" + c["dir"].get<std::string>() + "/summary.json");
    EXPECT_EQ(s["scheme"], c["axes"]["scheme"]);
    EXPECT_EQ(s["kernel"], c["axes"]["kernel"]);
  }
  EXPECT_EQ(count_lines(d + "/out/matrix.csv"), 7);
  std::ifstream csv(d + "/out/matrix.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* col : {"cell", "scheme", "kernel", "status", "reason", "t_fail", "particles", "steps", "wall_s",
                          "us_per_particle_step", "dp_rel_err", "spurious_ca"})
    EXPECT_NE(header.find(col), std::string::npos) << col << " missing from " << header;
  // A second matrix into the same folder is refused; nothing of the first is touched.
  EXPECT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --no-charts", &out), 2);
  EXPECT_NE(out.find("--resume"), std::string::npos) << out;
  EXPECT_EQ(count_lines(d + "/out/matrix.csv"), 7);
}

TEST(MatrixCli, UnstableFailedAndTimedOutCellsAreRecordedAndTheMatrixGoesOn) {
  const std::string d = tmp("failures");
  // c0000 fine; c0001 a time step 10x above the surface-tension limit (opted in): unstable;
  // c0002 a misspelt kernel: refused by the run (exit 2); c0003 far too long for its time limit.
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(, "time_limit_s": 3,
    "cells": [{"kernel": "quintic_spline"},
              {"kernel": "quintic_spline", "time.dt": 0.004, "time.allow_unstable_dt": true, "time.tf": 1.0},
              {"kernel": "quintik_spline"},
              {"kernel": "quintic_spline", "time.tf": 1000, "dx": 0.01}]})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --jobs 2 --no-charts", &out), 0) << out;
  json m = read(d + "/out/matrix.json");
  EXPECT_EQ(cell(m, "c0000")["status"], "completed");
  const json& u = cell(m, "c0001");
  EXPECT_EQ(u["status"], "unstable");
  EXPECT_NE(u["reason"].get<std::string>().find("speed_above_sound"), std::string::npos) << u.dump();
  EXPECT_GT(u["t_fail"].get<double>(), 0);
  EXPECT_LT(u["t_fail"].get<double>(), 1.0);
  const json& bad = cell(m, "c0002");
  EXPECT_EQ(bad["status"], "failed");
  EXPECT_NE(bad["reason"].get<std::string>().find("quintic_spline"), std::string::npos) << bad.dump();  // nearest name
  const json& slow = cell(m, "c0003");
  EXPECT_EQ(slow["status"], "timeout");
  EXPECT_NE(slow["reason"].get<std::string>().find("time limit"), std::string::npos);
  EXPECT_EQ(m["counts"]["completed"], 1);
}

TEST(MatrixCli, ResumeRunsOnlyTheCellsWithoutACompleteSummary) {
  const std::string d = tmp("resume");
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(,
    "axes": {"kernel": ["quintic_spline", "wendland_c2", "wendland_c4"]}})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --jobs 1 --no-charts", &out), 0) << out;
  const auto t1 = fs::last_write_time(d + "/out/cells/c0000/summary.json");
  fs::remove(d + "/out/cells/c0001/summary.json");  // as if the matrix had been stopped there
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --resume --no-charts", &out), 0) << out;
  EXPECT_NE(out.find("2 complete already"), std::string::npos) << out;
  EXPECT_EQ(fs::last_write_time(d + "/out/cells/c0000/summary.json"), t1);  // not rerun
  json m = read(d + "/out/matrix.json");
  for (auto& c : m["cells"]) EXPECT_EQ(c["status"], "completed");
  // A changed matrix file cannot resume the old folder: its cells would be numbered differently.
  write(f, std::string("{") + kCommon + R"(, "axes": {"kernel": ["cubic_spline", "quintic_spline", "wendland_c2", "wendland_c4"]}})");
  EXPECT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --resume --no-charts", &out), 2) << out;
  EXPECT_NE(out.find("changed matrix file"), std::string::npos) << out;
}

TEST(MatrixCli, PlanWritesOneCommandPerCellAndCollectGathersThem) {
  const std::string d = tmp("plan");
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(,
    "axes": [{"path": "h_over_dx", "values": [1.3, 1.5]}, {"path": "dx", "values": [0.05, 0.04]}]})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --plan", &out), 0) << out;
  ASSERT_EQ(count_lines(d + "/out/plan.txt"), 4);
  // Run two of the four commands, as a scheduler would.
  std::ifstream plan(d + "/out/plan.txt");
  std::string line;
  for (int k = 0; k < 2 && std::getline(plan, line); ++k) {
    EXPECT_NE(line.find("--set h_over_dx=1.3"), std::string::npos) << line;
    EXPECT_EQ(std::system(line.c_str()), 0) << line;
  }
  ASSERT_EQ(meniscus::testing::run_cli("matrix --collect " + d + "/out --no-charts", &out), 0) << out;
  json m = read(d + "/out/matrix.json");
  EXPECT_EQ(cell(m, "c0000")["status"], "completed");
  EXPECT_EQ(cell(m, "c0001")["status"], "completed");
  EXPECT_EQ(cell(m, "c0001")["particles"], 625);
  EXPECT_EQ(cell(m, "c0002")["status"], "pending");
  EXPECT_EQ(count_lines(d + "/out/matrix.csv"), 5);
}

TEST(MatrixCli, BundleValuesSetSeveralPathsUnderOneName) {
  const std::string d = tmp("bundle");
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(,
    "axes": [{"path": "smoothing", "label": "h", "values": [
      {"name": "1.3", "set": {"h_over_dx": 1.3}},
      {"name": "varied", "set": {"h_over_dx": 1.3, "scheme.stages.4.equations.0.h_factor": 1.2}}]}]})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --no-charts", &out), 0) << out;
  json m = read(d + "/out/matrix.json");
  EXPECT_EQ(cell(m, "c0001")["axes"]["smoothing"], "varied");
  EXPECT_EQ(m["labels"]["smoothing"], "h");
  json r = read(d + "/out/cells/c0001/resolved_scene.json");
  EXPECT_DOUBLE_EQ(r["scheme"]["stages"][4]["equations"][0]["h_factor"].get<double>(), 1.2);
}

TEST(MatrixCli, BadMatricesAreInputErrors) {
  const std::string d = tmp("bad");
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"misspelt_axis_path", std::string("{") + kCommon + R"(, "axes": {"kernal": ["cubic_spline"]}})",
       {"/axes", "kernal", "kernel"}},
      {"unknown_key", std::string("{") + kCommon + R"(, "axis": {"kernel": ["cubic_spline"]}})", {"axis", "axes"}},
      {"both_axes_and_cells", std::string("{") + kCommon + R"(, "axes": {"dx": [0.05]}, "cells": [{"dx": 0.05}]})",
       {"exactly one of"}},
      {"empty_values", std::string("{") + kCommon + R"(, "axes": [{"path": "dx", "values": []}]})", {"/axes/0/values", "non-empty"}},
      {"missing_scene", R"({"axes": {"dx": [0.05]}})", {"scene"}},
      {"scene_not_found", R"({"scene": "no_such_scene", "axes": {"dx": [0.05]}})", {"/scene", "no_such_scene"}},
      {"bad_bundle", std::string("{") + kCommon + R"(, "axes": {"h": [{"name": "x", "sett": {}}]}})", {"/axes/h/0", "bundle"}},
      {"not_json", "{\"scene\": \"static_droplet\",", {"line"}},
  };
  for (auto& c : cases) {
    const std::string f = write(d + "/" + c.name + ".json", c.text);
    std::string out;
    EXPECT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out_" + c.name + " --no-charts", &out), 2) << c.name << ": " << out;
    EXPECT_NE(out.find(c.name + std::string(".json")), std::string::npos) << c.name << ": " << out;  // the file
    for (auto& e : c.expect) EXPECT_NE(out.find(e), std::string::npos) << c.name << ": expected '" << e << "' in " << out;
    EXPECT_FALSE(fs::exists(d + "/out_" + c.name + "/matrix.json")) << c.name;
  }
}

// The charts come at the end of a matrix (PNG and SVG); `meniscus plot` remakes them, and makes the
// time series and snapshot of a single run.
TEST(MatrixCli, ChartsOfAMatrixAndOfARun) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3-matplotlib";
  const std::string d = tmp("charts");
  const std::string f = write(d + "/m.json", R"({"scene": "static_droplet",
    "set": {"time.tf": 0.1, "output.vtk": false, "metrics.0.t_average": 0.05},
    "axes": [{"path": "scheme", "values": ["csf", "adami_2010"]}, {"path": "dx", "values": [0.05, 0.04]}]})");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out", &out), 0) << out;
  for (const char* c : {"accuracy_vs_cost", "series_overlay", "stability_map", "convergence"})
    for (const char* ext : {".png", ".svg"}) EXPECT_TRUE(fs::exists(d + "/out/charts/" + c + ext)) << c << ext << "\n" << out;
  fs::remove_all(d + "/out/charts");
  ASSERT_EQ(meniscus::testing::run_cli("plot " + d + "/out", &out), 0) << out;
  EXPECT_TRUE(fs::exists(d + "/out/charts/stability_map.png")) << out;
  // A single run (with its snapshots).
  ASSERT_EQ(meniscus::testing::run_cli("run " + meniscus::testing::source_path("scenes/static_droplet.json") + " --out " + d + "/run --no-progress --set dx=0.05 --set time.tf=0.02", &out), 0) << out;
  ASSERT_EQ(meniscus::testing::run_cli("plot " + d + "/run", &out), 0) << out;
  EXPECT_TRUE(fs::exists(d + "/run/charts/series.png")) << out;
  EXPECT_TRUE(fs::exists(d + "/run/charts/snapshot.png")) << out;
  EXPECT_EQ(meniscus::testing::run_cli("plot " + d + "/nothing_here", &out), 2) << out;
}

// SIGINT to the matrix: the running cell checkpoints and stops, the rest stay pending, the matrix
// exits 130 at once; --resume then runs what is left.
TEST(MatrixCli, InterruptedMatrixExits130AndResumes) {
  const std::string d = tmp("interrupt");
  const std::string f = write(d + "/m.json", R"({"scene": "static_droplet", "set": {"output.vtk": false, "dx": 0.04, "time.tf": 0.4},
    "axes": {"kernel": ["quintic_spline", "wendland_c2", "wendland_c4"]}})");
  const std::string cmd = std::string(MENISCUS_BINARY) + " matrix " + f + " --out " + d + "/out --jobs 1 --no-charts > " + d +
                          "/log.txt 2>&1 & echo $! > " + d + "/pid";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  int pid = 0;
  for (int k = 0; k < 100 && pid == 0; ++k) {
    std::ifstream(d + "/pid") >> pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(pid, 0);
  for (int k = 0; k < 600 && !fs::exists(d + "/out/cells/c0000/series.csv.tmp"); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  // The matrix is not our child: wait for it to go.
  for (int k = 0; k < 500 && kill(pid, 0) == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_NE(kill(pid, 0), 0) << "the matrix did not stop after SIGINT";
  json m = read(d + "/out/matrix.json");
  EXPECT_EQ(cell(m, "c0000")["status"], "interrupted");
  EXPECT_EQ(cell(m, "c0002")["status"], "pending");
  std::string out;
  ASSERT_EQ(meniscus::testing::run_cli("matrix " + f + " --out " + d + "/out --resume --no-charts", &out), 0) << out;
  m = read(d + "/out/matrix.json");
  for (auto& c : m["cells"]) EXPECT_EQ(c["status"], "completed") << c.dump();
}

// Oversubscribed OpenMP cells wait on each other's barriers (issue 37): jobs x threads never exceed the cores
// the matrix may use, here one core by its affinity mask.
TEST(MatrixCli, JobsNeverOversubscribeTheUsableCores) {
  const std::string d = tmp("cores");
  const std::string f = write(d + "/m.json", std::string("{") + kCommon + R"(, "threads_per_cell": 2,
    "axes": {"kernel": ["quintic_spline", "wendland_c2"]}})");
  const std::string log = d + "/log.txt";
  const std::string cmd = "taskset -c 0 " + std::string(MENISCUS_BINARY) + " matrix " + f + " --out " + d +
                          "/out --jobs 4 --no-charts > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(log);
  const std::string out((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(out.find("threads_per_cell 2 is more than the 1 cores this process may use: each cell runs 1 threads"),
            std::string::npos) << out;
  EXPECT_NE(out.find("--jobs 4 x 1 thread a cell would oversubscribe the 1 core this process may use: 1 at once"),
            std::string::npos) << out;
  EXPECT_NE(out.find("2 cells (2 to run), 1 job x 1 thread on 1 core"), std::string::npos) << out;
  // The cells ran with the thread count the plan line says.
  json s = read(d + "/out/cells/c0000/summary.json");
  EXPECT_EQ(s["threads"], 1) << s.dump();
}
