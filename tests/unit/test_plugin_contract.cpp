// The plugin contract's checks (issue 36): what a plugin may touch is what it declared.
#include <meniscus/equation.hpp>

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>

namespace {

TEST(PluginContract, AGlobalTheEquationDidNotDeclareIsAnErrorAndIsNotCreated) {
  std::map<std::string, double> globals = {{"c_sound", 20.0}};
  meniscus::FieldUse use;
  use.global_writes = {"max_delta_s"};
  const std::string label = "forces/test_equation";
  meniscus::StageContext<2> ctx{nullptr, nullptr, 0, nullptr, nullptr, &globals};
  ctx.use = &use;
  ctx.label = &label;
  ctx.global("max_delta_s") = 0.5;
  EXPECT_EQ(globals.at("max_delta_s"), 0.5);
  try {
    ctx.global("max_delta");  // misspelt
    ADD_FAILURE() << "an undeclared global was accepted";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("forces/test_equation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'max_delta'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(globals.count("max_delta"), 0u);
  // An optional read of a global an earlier stage may publish needs no declaration and creates nothing.
  ASSERT_NE(ctx.find_global("c_sound"), nullptr);
  EXPECT_EQ(*ctx.find_global("c_sound"), 20.0);
  EXPECT_EQ(ctx.find_global("c_snd"), nullptr);
  EXPECT_EQ(globals.count("c_snd"), 0u);
}

// A field fetched without being declared escapes the loader's dataflow check: with check_fields
// (Debug builds, or MENISCUS_CHECK_FIELDS=1) it is an error that names the equation and the field.
TEST(PluginContract, AFieldTheEquationDidNotDeclareIsAnErrorWhenChecked) {
  meniscus::ParticleStore<2> store;
  store.add(meniscus::S("rho"));
  store.add(meniscus::S("p"));
  store.add(meniscus::V("acc"));
  store.resize(4);
  std::map<std::string, double> globals;
  meniscus::FieldUse use;
  use.reads = {meniscus::S("rho")};
  use.accumulates = {meniscus::V("acc")};
  const std::string label = "forces/test_equation";
  meniscus::StageContext<2> ctx(&store, nullptr, 0, nullptr, nullptr, &globals);
  ctx.use = &use;
  ctx.label = &label;
  EXPECT_NE(ctx.scalar("p"), nullptr) << "unchecked, any allocated column is returned";
  ctx.check_fields = true;
  EXPECT_EQ(ctx.scalar("rho"), store.scalar("rho"));
  EXPECT_EQ(ctx.vector("acc"), store.vector("acc"));
  try {
    ctx.scalar("p");
    ADD_FAILURE() << "an undeclared field was returned";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("forces/test_equation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'p'"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// A plugin written against the flag's former name, uses_neighbours(), still tells the core that it needs no
// kernel values; one that overrides neither needs them.
struct LegacyPass : meniscus::Equation<2> {
  meniscus::FieldUse fields() const override { return {}; }
  void run(const meniscus::StageContext<2>&) override {}
  bool uses_neighbours() const override { return false; }
};
struct PairPass : meniscus::Equation<2> {
  meniscus::FieldUse fields() const override { return {}; }
  void run(const meniscus::StageContext<2>&) override {}
};

TEST(PluginContract, TheFormerFlagNameStillSaysNoKernelValues) {
  EXPECT_FALSE(LegacyPass().needs_kernel_values());
  EXPECT_TRUE(PairPass().needs_kernel_values());
}

}  // namespace
