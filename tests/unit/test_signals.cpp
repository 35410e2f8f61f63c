// SIGINT / SIGTERM: the run finishes its step, writes a checkpoint and a summary with status
// `interrupted`, and exits 130 / 143; the checkpoint continues the run.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

extern char** environ;
namespace fs = std::filesystem;
using meniscus::json;

namespace {

// Starts `meniscus run` on a long scene, waits until it has written its first output, sends `sig`.
int interrupt_run(const std::string& out, int sig) {
  fs::remove_all(out);
  std::vector<std::string> args = {MENISCUS_BINARY, "run", meniscus::testing::source_path("scenes/static_droplet.json"),
                                   "--out", out, "--no-progress", "--threads", "1", "--log-level", "warn",
                                   "--set", "time.tf=100", "--set", "dx=0.04", "--set", "output.every=0.01"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, MENISCUS_BINARY, nullptr, nullptr, argv.data(), environ) != 0) return -1;
  // The series file appears once the run is past validation and in its time loop.
  for (int k = 0; k < 600 && !fs::exists(out + "/particles_000002.vtu"); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, sig);
  int ws = 0;
  waitpid(pid, &ws, 0);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
}

json read(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

}  // namespace

TEST(Signals, SigintFinishesTheStepWritesACheckpointAndExits130) {
  const std::string out = meniscus::testing::temp_dir() + "/signal_int";
  ASSERT_EQ(interrupt_run(out, SIGINT), 130);
  json s = read(out + "/summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["unstable_reason"], "SIGINT");
  EXPECT_GT(s["steps"].get<int>(), 0);
  EXPECT_LT(s["t_end"].get<double>(), 100.0);
  ASSERT_TRUE(fs::exists(out + "/checkpoint.bin"));
  EXPECT_TRUE(fs::exists(out + "/series.csv"));
  EXPECT_FALSE(fs::exists(out + "/series.csv.tmp"));
  // The checkpoint continues the run from where it stopped.
  fs::remove_all(out + "_continued");
  std::string log;
  ASSERT_EQ(meniscus::testing::run_cli("run --restart " + out + "/checkpoint.bin --out " + out + "_continued --no-progress "
                                       "--set time.tf=" + std::to_string(s["t_end"].get<double>() + 0.02),
                                       &log),
            0)
      << log;
  json c = read(out + "_continued/summary.json");
  EXPECT_EQ(c["status"], "completed");
  EXPECT_GT(c["steps"].get<int>(), s["steps"].get<int>());
}

TEST(Signals, SigtermExits143) {
  const std::string out = meniscus::testing::temp_dir() + "/signal_term";
  ASSERT_EQ(interrupt_run(out, SIGTERM), 143);
  json s = read(out + "/summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["unstable_reason"], "SIGTERM");
  EXPECT_TRUE(fs::exists(out + "/checkpoint.bin"));
}
