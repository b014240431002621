// Element handles (mca/element.h): one declaration per element or block gives the layout,
// the names, units and defaults, and the access the module uses.
#include <gtest/gtest.h>

#include <array>

#include "mca/part.h"

namespace {

using namespace mca;

struct FingerOut {  // a record: its fields are adjacent, records follow one another
  FingerOut(Module* m, size_t f) : cu{m, indexed("cu", f), "mm"}, cv{m, indexed("cv", f), "mm"}, ok{m, indexed("ok", f)} {}
  SoElement cu, cv, ok;
};

class Handles : public Module {
 public:
  SiElement in{this, "in", "m", 0.25, "an input"};
  SiBlock cells{this, "cell", 4, "counts", 7.0};
  SoElement valid{this, "valid", "", 0, "1 when valid"};
  std::array<FingerOut, 2> fingers{{{this, 0}, {this, 1}}};
  SoBlock named{this, "pair", {{"left", "px", 1, ""}, {"right", "px", 2, ""}}};
  SoBlock late{this};  // declared in configure(), after everything above
  Parameter<int> n_late{this, "n_late", 3};
  CoElement cmd{this, "cmd", "N"};

  void configure() override { late.declare(make_late(), "late"); }
  std::vector<ElementSpec> make_late() const {
    std::vector<ElementSpec> e;
    for (int i = 0; i < n_late(); ++i) e.push_back({indexed("l", size_t(i)), "", -1.0, ""});
    return e;
  }
  void sense() override {
    valid.set(in() > 0.5);
    for (size_t f = 0; f < fingers.size(); ++f) fingers[f].cu.set(cells[f] * 2);
    late.set(0, cells[3]);
  }
};

TEST(Elements, LayoutNamesUnitsAndDefaultsComeFromTheHandles) {
  Handles h;
  EXPECT_EQ(h.si().names(), "in, cell0, cell1, cell2, cell3");
  EXPECT_EQ(h.si().element(0).unit, "m");
  EXPECT_EQ(h.si()[0], 0.25);
  EXPECT_EQ(h.si().element(3).unit, "counts");
  EXPECT_EQ(h.cells[2], 7.0);
  EXPECT_EQ(h.so().names(), "valid, cu0, cv0, ok0, cu1, cv1, ok1, left, right");
  EXPECT_EQ(h.fingers[1].cu.index(), 4u);  // record 1 starts after record 0's three fields
  EXPECT_EQ(h.fingers[1].cu.name(), "cu1");
  EXPECT_EQ(h.named.index(), 7u);
  EXPECT_EQ(h.named[1], 2.0);
  EXPECT_EQ(h.late.size(), 0u);
  EXPECT_EQ(h.co().names(), "cmd");
  ASSERT_EQ(h.si().blocks().size(), 1u);
  EXPECT_EQ(h.si().blocks()[0].name, "cell");
  EXPECT_EQ(h.si().blocks()[0].offset, 1u);
  EXPECT_EQ(h.si().blocks()[0].size, 4u);
}

TEST(Elements, DeferredBlockFollowsInConfigureAndLayoutFreezesAtBuild) {
  Part part("p");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  auto& g = part.add_group("g", "l");
  auto& h = g.add<Handles>("h");
  ASSERT_TRUE(h.n_late.set_text("2").ok());
  part.build();
  EXPECT_EQ(h.late.index(), 9u);
  EXPECT_EQ(h.late.size(), 2u);
  EXPECT_EQ(h.so().element(10).name, "l1");
  EXPECT_EQ(h.so()[10], -1.0);
  EXPECT_THROW(h.late.declare({{"again", "", 0, ""}}), std::logic_error);  // declared already
  EXPECT_THROW(h.so().add({"more", "", 0, ""}), std::logic_error);         // frozen
}

TEST(Elements, WritesMarkChangedOnlyWhenAValueDiffers) {
  Handles h;
  h.so().clear_changed();
  h.fingers[0].ok.set(0.0);  // the default: no change
  EXPECT_FALSE(h.so().changed());
  h.fingers[0].ok.set(1.0);
  EXPECT_TRUE(h.so().changed());
  EXPECT_EQ(h.so()[h.fingers[0].ok.index()], 1.0);
  h.so().clear_changed();
  const double same[2] = {1, 2};
  h.named.assign(same);
  EXPECT_FALSE(h.so().changed());
  const double other[2] = {1, 3};
  h.named.assign(other);
  EXPECT_TRUE(h.so().changed());
  EXPECT_EQ(h.named[1], 3.0);
}

TEST(Elements, AtReadsAnElementByNameAndNamesTheKnownOnesWhenThereIsNone) {
  Handles h;
  h.fingers[1].cv.set(4.5);
  EXPECT_EQ(h.so().at("cv1"), 4.5);
  EXPECT_EQ(h.so().at("right"), 2.0);  // a block's element by its own name
  EXPECT_EQ(h.si().at("in"), 0.25);    // the declared default
  try {
    h.so().at("cv2");
    FAIL() << "no exception for an unknown name";
  } catch (const std::out_of_range& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'cv2'"), std::string::npos) << what;
    EXPECT_NE(what.find("valid, cu0, cv0, ok0, cu1, cv1, ok1, left, right"), std::string::npos) << what;
  }
  EXPECT_THROW(h.co().at("in"), std::out_of_range);  // an element of another vector
  DataVector empty;
  try {
    empty.at("x");
    FAIL() << "no exception for an empty vector";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

class Twice : public Module {
 public:
  SoElement a{this, "x"};
  SoElement b{this, "x"};
};

TEST(Elements, ADuplicateNameIsRejectedAtDeclaration) {
  try {
    Twice t;
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
  }
}

// Edges copy index ranges of a vector whose layout the handles made: contiguity is kept.
TEST(Elements, EdgesCopyRangesOfHandleDeclaredVectors) {
  Part part("p");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  auto& g = part.add_group("g", "l");
  g.add<Handles>("src");
  auto& dst = g.add<Handles>("dst");
  g.connect("src.so[1:5]", "dst.si[1:5]");  // cu0 cv0 ok0 cu1 -> cell0..cell3
  g.connect("src.so.valid", "dst.si.in");
  part.use_sim_clock(true);
  part.build();
  part.start();
  part.run_for(std::chrono::milliseconds(3));
  // src: cells default 7 -> cu0 = cu1 = 14, cv0 = ok0 = 0; dst's cells receive them in order
  EXPECT_EQ(dst.cells[0], 14.0);
  EXPECT_EQ(dst.cells[1], 0.0);
  EXPECT_EQ(dst.cells[2], 0.0);
  EXPECT_EQ(dst.cells[3], 14.0);
  EXPECT_EQ(dst.fingers[0].cu(), 28.0);  // dst's own sense(): 2 * cells[0]
  EXPECT_EQ(dst.fingers[1].cu(), 0.0);   // 2 * cells[1]
  part.stop();
}

}  // namespace
