// Every registered module type, alone with its defaults (ros2_control's habit): it must
// instantiate, and building a part around it must either work - then it also runs a few
// cycles on the simulated clock and stops - or fail with a ConfigError that names the
// module. Never a crash, never another exception type.
#include <gtest/gtest.h>

#include "mca/part.h"
#include "mca/registry.h"

namespace {

class EveryType : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryType, LoadsAndConfiguresAloneWithDefaults) {
  const mca::ModuleType* t = mca::Registry::instance().find_module(GetParam());
  ASSERT_NE(t, nullptr);
  mca::Part part("alone");
  part.add_loop("main", mca::LoopConfig{std::chrono::milliseconds(10)});
  auto& g = part.add_group("g", "main");
  mca::Module& m = g.add("m", mca::Registry::instance().create(*t, "g.m"), t->name);
  EXPECT_EQ(m.type_name(), t->name);
  part.use_sim_clock(true);
  try {
    part.build();
  } catch (const mca::ConfigError& e) {
    // a required file or blackboard is missing: the message says which module
    EXPECT_NE(std::string(e.what()).find("'g.m'"), std::string::npos) << e.what();
    return;
  }
  part.start();
  part.run_for(std::chrono::milliseconds(50));
  part.stop();
  EXPECT_EQ(part.loops().front()->stats().cycles, 5u);
}

std::vector<std::string> all_types() {
  std::vector<std::string> names;
  for (const mca::ModuleType* t : mca::Registry::instance().modules()) names.push_back(t->name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryType, ::testing::ValuesIn(all_types()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (c == '.') c = '_';
                           return n;
                         });

TEST(EveryType, TheRegistryHasTheProjectsTypesAndNoConflicts) {
  EXPECT_GE(all_types().size(), 15u);
  for (const char* n : {"control.Pid", "sim.Gripper", "vision.StereoMatcher", "grasp.Controller", "tactile.Dsacon32"})
    EXPECT_NE(mca::Registry::instance().find_module(n), nullptr) << n;
  EXPECT_TRUE(mca::Registry::instance().conflicts().empty());
}

}  // namespace
