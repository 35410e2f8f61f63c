// Solid walls (issue 8): Adami, Hu & Adams 2012 wall particles. The hydrostatic tank at reduced
// size, the exact pressure extrapolation of a linear profile, fixed walls, no wall field without
// walls, and bad wall input.
#include "test_helpers.hpp"

#include <meniscus/error.hpp>
#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

using namespace meniscus;
using meniscus::testing::basic_scene;
using meniscus::testing::build;

namespace {

bool has_field(const std::vector<std::string>& names, const std::string& f) {
  return std::find(names.begin(), names.end(), f) != names.end();
}

json tank_scene() {
  return read_json_file(meniscus::testing::source_path("scenes/hydrostatic_tank.json"));
}

TEST(Walls, SceneWithoutWallsAllocatesNoWallField) {
  auto sim = build<2>(basic_scene());
  const auto& names = sim->store.names();
  EXPECT_FALSE(sim->walls);
  for (const char* f : {"wall", "v_ghost"}) EXPECT_FALSE(has_field(names, f)) << f << " allocated in a scene without walls";
}

// Walls on x-, x+, y- with 4 layers at dx = 0.1 around a 1 x 1 fluid box: (10 + 8) * 4 bottom + 2 * 4 * 12 side
// particles (the side walls reach the domain top y = 1.2); none inside the domain, all of them fixed.
TEST(Walls, FaceWallsAreLayersOutsideTheDomainAndStayFixed) {
  json s = tank_scene();
  auto sim = build<2>(s, {"dx=0.1", "time.tf=0.05"});
  ASSERT_TRUE(sim->walls);
  const int* w = sim->store.integer("wall");
  const Vec<2>* x = sim->store.vector("x");
  const Index n = sim->store.size();
  long nw = 0, nf = 0;
  for (Index i = 0; i < n; ++i) {
    if (w[i]) {
      ++nw;
      EXPECT_TRUE(x[i][0] < 0 || x[i][0] > 1 || x[i][1] < 0) << "wall particle inside the fluid domain at " << x[i].transpose();
    } else {
      ++nf;
    }
  }
  EXPECT_EQ(nw, 18 * 4 + 2 * 4 * 12);
  EXPECT_EQ(nf, 100);
  std::vector<std::pair<int, Vec<2>>> before;
  const int* id = sim->store.integer("id");
  for (Index i = 0; i < n; ++i)
    if (w[i]) before.push_back({id[i], x[i]});
  for (int k = 0; k < 20; ++k) {
    const double dt = sim->next_dt();
    sim->dt = dt;
    sim->advance(dt);
    sim->t += dt;
    ++sim->step;
  }
  const int* id2 = sim->store.integer("id");
  const int* w2 = sim->store.integer("wall");
  const Vec<2>* x2 = sim->store.vector("x");
  const Vec<2>* v2 = sim->store.vector("v");
  std::map<int, Vec<2>> after;
  for (Index i = 0; i < n; ++i)
    if (w2[i]) {
      after[id2[i]] = x2[i];
      EXPECT_EQ(v2[i].norm(), 0.0);
    }
  for (auto& [i, xb] : before) EXPECT_EQ((after.at(i) - xb).norm(), 0.0) << "wall particle " << i << " moved";
}

// Eq. 27 is exact for a linear hydrostatic profile: with p_f = rho0 g (H - y_f) and rho_f = rho0 + p_f/c0^2,
// p_w = sum W (p_f + rho_f g (y_f - y_w)) / sum W = rho0 g (H - y_w) + O(g H / c0^2) relative. With c0 = 1000
// (g H / c0^2 = 1e-5) every wall particle with fluid neighbours matches to 1e-4 of rho0 g H.
TEST(Walls, WallPressureExtrapolatesAHydrostaticProfile) {
  json s = tank_scene();
  auto sim = build<2>(s, {"dx=0.05", "constants.c0=1000", "constants.alpha=0"});
  const Index n = sim->store.size();
  double* rho = sim->store.scalar("rho");
  const int* w = sim->store.integer("wall");
  const Vec<2>* x = sim->store.vector("x");
  const double r0 = 1000, g = 9.81, H = 1.0, c0 = 1000;
  for (Index i = 0; i < n; ++i)
    if (!w[i]) rho[i] = r0 + r0 * g * (H - x[i][1]) / (c0 * c0);
  sim->evaluate();
  const double* p = sim->store.scalar("p");
  const auto& nl = sim->neighbours.pairs();
  long checked = 0;
  for (Index i = 0; i < n; ++i) {
    if (!w[i]) continue;
    bool fluid_near = false;
    for (Index k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k)
      fluid_near |= !w[nl.j[k]] && nl.r[k] < 3 * sim->h;
    if (!fluid_near) continue;
    ++checked;
    EXPECT_NEAR(p[i], r0 * g * (H - x[i][1]), 1e-4 * r0 * g * H) << "wall particle at " << x[i].transpose();
  }
  EXPECT_GT(checked, 50);
}

// The tank at H/dx = 20 through the runner, 0.6 s damped + 0.4 s free (about 2600 steps): p_rel_err
// (max over fluid deeper than 3 h) below 4% (the full scene's criterion is 2% at H/dx = 40), and no
// fluid particle beyond a wall at any output.
TEST(Walls, HydrostaticTankReducedSettlesToTheHydrostaticPressure) {
  RunOptions o;
  o.scene = meniscus::testing::source_path("scenes/hydrostatic_tank.json");
  o.out = meniscus::testing::temp_dir() + "/walls_tank";
  o.force = true;
  o.progress = false;
  o.verdict = false;
  o.sets = {"dx=0.05", "time.tf=1.0", "constants.t_damp=0.6", "output.vtk=false"};
  ASSERT_EQ(run_scene(o), 0);
  std::ifstream in(o.out + "/summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["status"], "completed");
  EXPECT_LT(s["metrics"]["p_rel_err"].get<double>(), 0.04);
  EXPECT_LT(s["metrics"]["p_rel_err_rms"].get<double>(), 0.02);
  EXPECT_EQ(s["metrics"]["wall_penetration_max"].get<double>(), 0.0);
  EXPECT_GT(s["metrics"]["samples"].get<double>(), 200);
}

void expect_refused(const json& scene, const std::vector<std::string>& sets, const std::string& pointer, const std::string& says) {
  try {
    build<2>(scene, sets);
    FAIL() << "no error for " << pointer;
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer, pointer) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(Walls, BadWallInputIsRefusedWithPointer) {
  json s = tank_scene();
  expect_refused(s, {"domain.periodic=[false, true]"}, "/walls/faces/2", "non-periodic axis");
  expect_refused(s, {"walls.faces=[\"x-\", \"w+\"]"}, "/walls/faces/1", "a face name");
  expect_refused(s, {"walls.faces=[\"y-\", \"y-\"]"}, "/walls/faces/1", "at most once");
  expect_refused(s, {"walls.fluid=oil"}, "/walls/fluid", "the name of a fluid");
  expect_refused(s, {"walls.layers=0"}, "/walls/layers", "");
  expect_refused(s, {"regions.0.wall=true", "regions.0.velocity=[1, 0]"}, "/regions/0/velocity", "wall region");
  // A scheme that reads the wall mask on a scene without walls names the missing walls.
  json nw = basic_scene();
  nw["constants"]["alpha"] = 0.0;
  nw["constants"]["damping"] = 0.0;
  nw["constants"]["t_damp"] = 0.0;
  expect_refused(nw, {"scheme=wcsph_walls"}, "/stages/1/equations/0", "a scene without walls");
}

// Through the binary: walls on a periodic axis exit with code 2 and a message with file and pointer.
TEST(Walls, WallsOnAPeriodicAxisExitWithCode2) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(meniscus::testing::temp_dir()) / "walls_bad";
  fs::create_directories(dir);
  json s = tank_scene();
  s["domain"]["periodic"] = {true, false};
  const fs::path scene = dir / "tank_periodic.json";
  std::ofstream(scene) << s.dump(2);
  std::string log;
  const int rc = meniscus::testing::run_cli("run " + scene.string() + " --out " + (dir / "out").string() + " --no-progress", &log);
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("/walls/faces/0"), std::string::npos) << log;
  EXPECT_NE(log.find("non-periodic axis"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
