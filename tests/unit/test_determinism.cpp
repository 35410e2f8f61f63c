// Results do not depend on the number of OpenMP threads: every particle gathers from its own
// neighbours in a fixed order, so 1 and 2 threads give bit-identical fields. Nor on the Verlet skin.
#include "test_helpers.hpp"

#include <omp.h>

#include <gtest/gtest.h>

using namespace meniscus;

namespace {

// Positions by particle id after 40 steps of a fast random flow (velocities of order 1), reordered
// every neighbours.reorder_every steps (default 50: at the start only).
std::vector<Vec<2>> run(int threads, const std::string& scheme, const json& neighbours, long* rebuilds = nullptr) {
  omp_set_num_threads(threads);
  json s = meniscus::testing::basic_scene();
  s["scheme"] = scheme;
  s["neighbours"] = neighbours;
  auto sim = meniscus::testing::build<2>(s);
  auto* v = sim->store.vector("v");
  for (Index i = 0; i < sim->store.size(); ++i) v[i] = Vec<2>(std::sin(17.0 * i), std::cos(5.0 * i));
  sim->evaluate();
  sim->init_integrator();
  const int reorder_every = neighbours.value("reorder_every", 50);
  for (int step = 0; step < 40; ++step) {
    if (reorder_every > 0 && step % reorder_every == 0) sim->reorder();
    sim->dt = sim->next_dt();
    sim->advance(sim->dt);
    sim->t += sim->dt;
  }
  if (rebuilds) *rebuilds = sim->neighbours.counts().rebuilds;
  std::vector<Vec<2>> out(sim->store.size());
  const int* id = sim->store.integer("id");
  for (Index i = 0; i < sim->store.size(); ++i) out[id[i]] = sim->store.vector("x")[i];
  return out;
}

void expect_same_positions(const std::vector<Vec<2>>& a, const std::vector<Vec<2>>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE((a[i].array() == b[i].array()).all()) << what << ", particle " << i;
}

TEST(Determinism, OneAndTwoThreadsGiveBitIdenticalPositions) {
  const json neighbours = {{"reorder_every", 15}};
  for (const char* scheme : {"wcsph", "wcsph_tvf"})
    expect_same_positions(run(1, scheme, neighbours), run(2, scheme, neighbours), scheme);
}

// Nor on the Verlet skin: a thicker skin only means fewer rebuilds, each triggered when some particle
// has moved half of it, and the pairs selected from the list are the same. The particles move fast,
// so a missed rebuild would drop pairs that entered the support and change the positions.
TEST(Determinism, AVerletSkinGivesTheSamePositionsAsRebuildingEveryStep) {
  long every = 0, fixed = 0, tuned = 0;
  // No reordering here: the reordering grid is the starting skin's, and with it the particle order.
  const auto a = run(2, "wcsph", json{{"reorder_every", 0}, {"skin", 0}}, &every);
  const auto b = run(2, "wcsph", json{{"reorder_every", 0}, {"skin", 0.15}, {"adapt_skin", false}}, &fixed);
  const auto c = run(2, "wcsph", json{{"reorder_every", 0}, {"skin", 0.15}}, &tuned);
  EXPECT_EQ(every, 41);  // the first evaluation and one per step
  EXPECT_GT(fixed, 1);   // the skin was used up, more than once, but not every step
  EXPECT_LT(fixed, 30);
  EXPECT_GT(tuned, 1);
  expect_same_positions(a, b, "skin 0.15");
  expect_same_positions(a, c, "tuned skin");
}

TEST(Determinism, ReorderedRunsDoNotDependOnTheSkinTuning) {
  // Reordered every 15 steps on the starting skin's grid; the tuned skin changes the Verlet grid
  // and the rebuild schedule, and rows of particles that changed cells are sorted back.
  long fixed = 0, tuned = 0;
  const auto b = run(2, "wcsph", json{{"reorder_every", 15}, {"skin", 0.15}, {"adapt_skin", false}}, &fixed);
  const auto c = run(2, "wcsph", json{{"reorder_every", 15}, {"skin", 0.15}}, &tuned);
  EXPECT_GT(fixed, 3);  // three reorders force three builds, and the motion more
  expect_same_positions(b, c, "tuned skin");
}

}  // namespace
