// Indexed access is bounds-checked under MCA_BOUNDS_CHECK (this executable is built with
// it, as Debug and sanitizer builds are): a bad index throws std::out_of_range, which the
// loop isolates as a module fault instead of reading or writing past the vector.
#include <gtest/gtest.h>

#include "mca/part.h"

#ifndef MCA_BOUNDS_CHECK
#error "test_bounds.cpp must be compiled with MCA_BOUNDS_CHECK"
#endif

namespace {

using namespace mca;

class OffByOne : public Module {
 public:
  SoBlock cells{this, "cell", 4};
  SiElement x{this, "x"};
  void sense() override {
    for (size_t i = 0; i <= cells.size(); ++i) cells.set(i, 1.0);  // the classic mistake
  }
};

TEST(Bounds, BlockAndVectorIndicesAreChecked) {
  OffByOne m;
  EXPECT_NO_THROW(m.cells.set(3, 1.0));
  EXPECT_THROW(m.cells.set(4, 1.0), std::out_of_range);
  EXPECT_THROW((void)m.cells[4], std::out_of_range);
  EXPECT_THROW((void)m.si()[1], std::out_of_range);
  EXPECT_THROW(m.so().set(4, 0.0), std::out_of_range);
  try {
    (void)m.cells.get(9);
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "element block index 9 out of range (size 4)");
  }
}

TEST(Bounds, AnOutOfRangeWriteInTheLoopIsAnIsolatedModuleFault) {
  Part part("p");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  auto& m = part.add_group("g", "l").add<OffByOne>("m");
  part.use_sim_clock(true);
  part.start();
  part.run_for(std::chrono::milliseconds(5));
  part.stop();
  EXPECT_EQ(m.stats().faults, 5u);
  EXPECT_NE(m.stats().last_fault.find("out of range"), std::string::npos) << m.stats().last_fault;
}

}  // namespace
