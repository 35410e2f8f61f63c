// The `meniscus` command line: exit codes, messages, files, and refusal to overwrite.
#include "test_helpers.hpp"

#include <meniscus/machine.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using meniscus::json;
using meniscus::testing::run_cli;
using meniscus::testing::source_path;

namespace {

std::string tmp(const std::string& name) { return meniscus::testing::temp_dir() + "/cli_" + name; }

std::string write(const std::string& name, const std::string& text) {
  const std::string p = tmp(name);
  std::ofstream(p) << text;
  return p;
}

std::string small_tg() { return source_path("scenes/taylor_green.json") + " --set dx=0.1 --set time.tf=0.02 --no-progress"; }

TEST(Cli, RunWritesTheContractFiles) {
  const std::string out = tmp("run");
  fs::remove_all(out);
  std::string log;
  ASSERT_EQ(run_cli("run " + small_tg() + " --out " + out, &log), 0) << log;
  for (const char* f : {"summary.json", "series.csv", "resolved_scene.json", "particles.pvd", "particles_000000.vtu"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  json s = json::parse(std::ifstream(out + "/summary.json"));
  for (const char* k : {"scene", "scheme", "kernel", "dim", "particles", "steps", "t_end", "wall_s", "us_per_particle_step",
                        "threads", "status", "unstable_reason", "metrics"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["particles"], 100);
  EXPECT_NEAR(s["t_end"].get<double>(), 0.02, 1e-12);
  // A second run into the same folder is refused (exit 2) and leaves the earlier files alone.
  const auto before = fs::last_write_time(out + "/summary.json");
  EXPECT_EQ(run_cli("run " + small_tg() + " --out " + out, &log), 2);
  EXPECT_NE(log.find("--force"), std::string::npos) << log;
  EXPECT_EQ(fs::last_write_time(out + "/summary.json"), before);
  EXPECT_EQ(run_cli("run " + small_tg() + " --out " + out + " --force", &log), 0) << log;
}

// timings_s is the step loop's (the span of loop_s), the set-up's apart: a share of timings_s over
// loop_s is then a share of the steps, not inflated by the first build and first touch of the arrays.
TEST(Cli, TimingsCoverTheStepLoopAndTheSetUpIsApart) {
  const std::string out = tmp("timings");
  std::string log;
  ASSERT_EQ(run_cli("run " + small_tg() + " --out " + out + " --force --set output.vtk=false", &log), 0) << log;
  json s = json::parse(std::ifstream(out + "/summary.json"));
  const double loop = s.at("loop_s").get<double>();
  const json& t = s.at("timings_s");
  const json& setup = s.at("setup_timings_s");
  // The set-up evaluated the scheme once (the first neighbour build); the loop re-did it every step.
  EXPECT_GT(setup.at("neighbours").get<double>(), 0.0);
  EXPECT_GT(s.at("setup_s").get<double>(), setup.at("neighbours").get<double>());
  // Inside the loop the evaluation timers nest in `step`, and `step` in loop_s.
  double inside_step = t.at("neighbours").get<double>() + t.at("kernel").get<double>();
  for (auto it = t.begin(); it != t.end(); ++it)
    if (it.key().find('/') != std::string::npos) inside_step += it.value().get<double>();
  EXPECT_LE(inside_step, t.at("step").get<double>());
  EXPECT_LE(t.at("step").get<double>(), loop);
}

// summary.json's output_cost adds up: output's own time in the loop (the output timer), the
// excess of the steps beside a background write, and the wait for the last file.
TEST(Cli, OutputCostAddsItsPartsAndCountsTheStepsBesideAWrite) {
  const std::string out = tmp("output_cost");
  std::string log;
  // A snapshot at every step: every step runs after an output.
  ASSERT_EQ(run_cli("run " + small_tg() + " --out " + out + " --force --set output.every=1e-9", &log), 0) << log;
  json s = json::parse(std::ifstream(out + "/summary.json"));
  const json& c = s.at("output_cost");
  EXPECT_DOUBLE_EQ(c.at("in_loop_s").get<double>(), s.at("timings_s").at("output").get<double>());
  EXPECT_GT(c.at("in_loop_s").get<double>(), 0.0);
  EXPECT_GE(c.at("drain_s").get<double>(), 0.0);
  EXPECT_GT(c.at("of_run_without").get<double>(), 0.0);
  EXPECT_EQ(c.at("overlap_steps").get<long>(), s.at("steps").get<long>());
  // Without output files or rows after t = 0, only the two steps after the t = 0 output count.
  ASSERT_EQ(run_cli("run " + small_tg() + " --out " + out + " --force --set output.vtk=false --set output.every=1e9", &log), 0) << log;
  s = json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(s.at("output_cost").at("overlap_steps").get<long>(), 2);
}

TEST(Cli, MalformedJsonGivesLineAndColumn) {
  const std::string p = write("bad.json", "{\n  \"dim\": 2,\n  \"dx\": 0.1,,\n}\n");
  std::string log;
  EXPECT_EQ(run_cli("run " + p + " --out " + tmp("bad_out"), &log), 2);
  EXPECT_NE(log.find("line 3"), std::string::npos) << log;
  EXPECT_NE(log.find("cli_bad.json"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(tmp("bad_out")));
}

TEST(Cli, MisspeltKernelSuggestsNearest) {
  std::string log;
  EXPECT_EQ(run_cli("check " + small_tg().substr(0, small_tg().find(" --no-progress")) + " --set kernel=cubic_splin", &log), 2);
  EXPECT_NE(log.find("/kernel"), std::string::npos) << log;
  EXPECT_NE(log.find("'cubic_spline'"), std::string::npos) << log;
}

TEST(Cli, CheckPrintsTheResolvedScene) {
  std::string log;
  ASSERT_EQ(run_cli("check " + source_path("scenes/taylor_green.json"), &log), 0) << log;
  json r = json::parse(log);
  EXPECT_TRUE(r["scheme"].is_object()) << "scheme inlined";
  EXPECT_EQ(r["kernel"]["type"], "quintic_spline");
  EXPECT_TRUE(r["time"].contains("cfl")) << "defaults filled";
  EXPECT_TRUE(r["scheme"]["stages"][1]["equations"][0]["c0"].is_number()) << "constants substituted";
}

TEST(Cli, PluginsJsonAndSchemaAreValidJson) {
  std::string log;
  ASSERT_EQ(run_cli("plugins --json", &log), 0);
  json p = json::parse(log);
  EXPECT_GE(p["kernel"].size(), 5u);
  for (auto& e : p["equation"]) EXPECT_FALSE(e["doc"].get<std::string>().empty()) << e["id"];
  ASSERT_EQ(run_cli("schema", &log), 0);
  json s = json::parse(log);
  EXPECT_TRUE(s["$defs"].contains("equation:summation_density"));
}

TEST(Cli, FixedTimeStepAboveTheLimitIsRefusedUnlessAllowed) {
  std::string log;
  EXPECT_EQ(run_cli("check " + source_path("scenes/taylor_green.json") + " --set time.dt=0.1", &log), 2);
  EXPECT_NE(log.find("/time/dt"), std::string::npos) << log;
  EXPECT_EQ(run_cli("check " + source_path("scenes/taylor_green.json") + " --set time.dt=0.1 --set time.allow_unstable_dt=true", &log), 0) << log;
}

TEST(Cli, UnstableRunStopsWithExitCode3AndAReason) {
  const std::string out = tmp("unstable");
  fs::remove_all(out);
  std::string log;
  // A time step 20x the acoustic limit blows up within a few steps.
  const int rc = run_cli("run " + small_tg() + " --set time.dt=0.05 --set time.allow_unstable_dt=true --set time.tf=2 --out " + out, &log);
  EXPECT_EQ(rc, 3) << log;
  json s = json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(s["status"], "unstable");
  EXPECT_TRUE(s["unstable_reason"].is_string());
  EXPECT_TRUE(s["unstable_time"].is_number());
}

}  // namespace

// The default thread count is the cores the process may use (its affinity mask here), not the host's;
// OMP_NUM_THREADS and --threads still choose.
TEST(Cli, DefaultThreadsAreTheCoresTheProcessMayUse) {
  const std::string out = tmp("cores");
  fs::remove_all(out);
  const std::string bin = std::string(MENISCUS_BINARY);
  const std::string cmd = "env -u OMP_NUM_THREADS taskset -c 0 " + bin + " run " + small_tg() + " --set output.vtk=false --out " +
                          out + " > " + tmp("cores.log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(json::parse(std::ifstream(out + "/summary.json"))["threads"], 1);
  EXPECT_GE(meniscus::usable_cores(), 1);
}

TEST(Cli, BusyMachineWarningSaysTheLoadAndWhatToDo) {
  meniscus::MachineLoad load;
  load.online = 2;
  load.others = 1;
  load.loadavg = 0.76;
  EXPECT_EQ(meniscus::busy_warning(load, 2),
            "machine busy: 1 other runnable task on 2 cores (1-minute load 0.76); 2 threads here will share cores with it: "
            "use --threads 1 (or OMP_NUM_THREADS), or run when it finishes");
  EXPECT_EQ(meniscus::busy_warning(load, 1), "");
  load.others = 3;
  EXPECT_EQ(meniscus::busy_warning(load, 1),
            "machine busy: 3 other runnable tasks on 2 cores (1-minute load 0.76); 1 threads here will share cores with "
            "them: use --threads 1 (or OMP_NUM_THREADS), or run when they finish");
  const meniscus::MachineLoad now = meniscus::machine_load(1);
  EXPECT_GE(now.online, 1);
  EXPECT_GE(now.others, 0);
}

// libgomp's default barrier spin makes runs that share the cores wait on each other (issue 37): the command
// line sets a short one unless the user chose a wait policy or spin count, and says which in summary.json.
TEST(Cli, ShortOpenMpSpinUnlessTheUserChoseOne) {
  const std::string bin = std::string(MENISCUS_BINARY);
  auto env_of = [&](const std::string& env, const std::string& name) {
    const std::string out = tmp(name);
    fs::remove_all(out);
    const std::string cmd = "env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY " + env + " " + bin + " run " + small_tg() +
                            " --set output.vtk=false --out " + out + " > " + tmp(name + ".log") + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return json::parse(std::ifstream(out + "/summary.json"))["openmp_env"];
  };
  const json plain = env_of("", "spin_default");
  EXPECT_EQ(plain.value("GOMP_SPINCOUNT", ""), "300") << plain.dump();
  EXPECT_EQ(env_of("GOMP_SPINCOUNT=7", "spin_user").value("GOMP_SPINCOUNT", ""), "7");
  const json active = env_of("OMP_WAIT_POLICY=active", "spin_active");
  EXPECT_FALSE(active.contains("GOMP_SPINCOUNT")) << active.dump();
  EXPECT_EQ(active.value("OMP_WAIT_POLICY", ""), "active");
}
