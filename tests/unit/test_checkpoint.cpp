// Checkpoint and restart: 200 steps straight and 100 + restart + 100 give bit-identical fields.
#include "test_helpers.hpp"

#include <meniscus/error.hpp>
#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace meniscus;

namespace {

std::string blobs(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::size_t m = std::strlen("MENISCUS-CHECKPOINT-1\n");
  std::uint64_t hl = 0;
  std::memcpy(&hl, all.data() + m, 8);
  // The fields only: the positions of the last neighbour build (x_built, stored after them) depend
  // on the rebuild schedule, which the skin tuning makes timing-dependent; the physics must not.
  const json h = json::parse(all.substr(m + 8, hl));
  std::size_t built = 0;
  if (h.at("x_built").get<bool>()) built = h.at("particles").get<std::size_t>() * h.at("dim").get<std::size_t>() * sizeof(double);
  const std::string rest = all.substr(m + 8 + hl);
  return rest.substr(0, rest.size() - built);
}

RunOptions options(const std::string& out, const std::vector<std::string>& sets) {
  RunOptions o;
  o.scene = meniscus::testing::source_path("scenes/taylor_green.json");
  o.out = meniscus::testing::temp_dir() + "/" + out;
  o.force = true;
  o.progress = false;
  o.verdict = false;
  o.checkpoint_every = 0.05;
  o.sets = {"dx=0.05", "time.dt=0.001", "output.every=0.05", "output.vtk=false", "time.tf=1"};
  o.sets.insert(o.sets.end(), sets.begin(), sets.end());
  return o;
}

TEST(Checkpoint, RestartIsBitIdentical) {
  ASSERT_EQ(run_scene(options("ckpt_straight", {"time.max_steps=200"})), 0);
  ASSERT_EQ(run_scene(options("ckpt_first", {"time.max_steps=100"})), 0);
  RunOptions r = options("ckpt_restarted", {"time.max_steps=200"});
  r.restart = meniscus::testing::temp_dir() + "/ckpt_first/checkpoint.bin";
  const std::string copy = r.restart + ".step100";
  fs::copy_file(r.restart, copy, fs::copy_options::overwrite_existing);
  r.restart = copy;
  r.scene.clear();
  ASSERT_EQ(run_scene(r), 0);
  const std::string a = blobs(meniscus::testing::temp_dir() + "/ckpt_straight/checkpoint.bin");
  const std::string b = blobs(meniscus::testing::temp_dir() + "/ckpt_restarted/checkpoint.bin");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "fields differ after restart";
  json s = json::parse(std::ifstream(meniscus::testing::temp_dir() + "/ckpt_restarted/summary.json"));
  EXPECT_EQ(s["steps"], 200);
}

// A scheme with two kernel widths: the restarted list must be split by support as the running one
// was (the viscosity over 1.5 h walks the wide rows, everything else the narrow band).
TEST(Checkpoint, RestartIsBitIdenticalWithTwoKernelWidths) {
  const std::string wide = "scheme.stages.2.equations.1.h_factor=1.5";
  ASSERT_EQ(run_scene(options("ckpt2_straight", {wide, "time.max_steps=200"})), 0);
  ASSERT_EQ(run_scene(options("ckpt2_first", {wide, "time.max_steps=100"})), 0);
  RunOptions r = options("ckpt2_restarted", {wide, "time.max_steps=200"});
  r.restart = meniscus::testing::temp_dir() + "/ckpt2_first/checkpoint.bin";
  r.scene.clear();
  ASSERT_EQ(run_scene(r), 0);
  const std::string a = blobs(meniscus::testing::temp_dir() + "/ckpt2_straight/checkpoint.bin");
  const std::string b = blobs(meniscus::testing::temp_dir() + "/ckpt2_restarted/checkpoint.bin");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "fields differ after restart";
}

TEST(Checkpoint, NotACheckpointIsAnInputError) {
  RunOptions r = options("ckpt_bad", {});
  r.restart = meniscus::testing::source_path("README.md");
  EXPECT_THROW(run_scene(r), InputError);
}

}  // namespace
