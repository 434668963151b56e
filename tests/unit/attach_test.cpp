// How an extracted rule's children follow a resized parent (extractor/attach.h):
// each case's shares are worked out by hand from the rule in the header (the
// elastic zones: tiled spans, else the widest gaps between rigid children,
// else what lies between the margins), not read back from the code.
#include "extractor/attach.h"

#include <gtest/gtest.h>

namespace sg::extract::detail {
namespace {

constexpr double kEps = 1e-3;

// A door [4, 5] between two walls in a 10-wide parent: the gaps either side
// are 4 and 5 wide, so the wider one takes the resize; the door stays with the
// start and keeps its size, and both walls still meet it.
TEST(AxisMap, TheWidestGapBetweenRigidChildrenTakesTheResize) {
  AxisMap m(10, {{4, 5}}, {}, {{0, 4}, {5, 10}}, kEps);
  EXPECT_FALSE(m.linear());
  EXPECT_FALSE(m.crowded());
  EXPECT_EQ(m.Share(0), 0);
  EXPECT_EQ(m.Share(4), 0);
  EXPECT_EQ(m.Share(5), 0);
  EXPECT_EQ(m.Share(7.5), 0.5);
  EXPECT_EQ(m.Share(10), 1);
  EXPECT_EQ(m.Share(12), 1);  // beyond the end: with the end
}

// Equal gaps share it: a centred door moves half the resize.
TEST(AxisMap, EqualGapsShareTheResizeSoACentredPartStaysCentred) {
  AxisMap m(10, {{4.5, 5.5}}, {}, {}, kEps);
  EXPECT_EQ(m.Share(4.5), 0.5);
  EXPECT_EQ(m.Share(5.5), 0.5);
  EXPECT_EQ(m.Share(2.25), 0.25);
  // Two windows near the ends and a wide middle: only the middle grows.
  AxisMap two(10, {{1, 2}, {8, 9}}, {}, {}, kEps);
  EXPECT_EQ(two.Share(1.5), 0);
  EXPECT_EQ(two.Share(8.5), 1);
  EXPECT_EQ(two.Share(5), 0.5);
}

// A pattern tiled over [2, 8]: its tiles take the resize, its margins and the
// rigid parts in them are fixed.
TEST(AxisMap, ATiledPatternsSpanTakesTheResize) {
  AxisMap m(10, {{0, 1}, {9, 10}}, {{2, 8}}, {}, kEps);
  EXPECT_EQ(m.Share(1), 0);
  EXPECT_EQ(m.Share(2), 0);
  EXPECT_EQ(m.Share(5), 0.5);
  EXPECT_EQ(m.Share(8), 1);
  EXPECT_EQ(m.Share(9), 1);
  // A rigid part inside the span is cut out of it: [2, 4] and [6, 8] share
  // by length, 2 and 2.
  AxisMap cut(10, {{4, 6}}, {{2, 8}}, {}, kEps);
  EXPECT_EQ(cut.Share(4), 0.5);
  EXPECT_EQ(cut.Share(6), 0.5);
  EXPECT_EQ(cut.Share(3), 0.25);
}

// Nothing rigid: what every child covers takes the resize (a panel 0.3 in
// from both sides stays 0.3 in); children that only meet end to end leave
// margins fixed, and where those reach both ends it scales.
TEST(AxisMap, WithNothingRigidWhatAllCoverTakesTheResize) {
  AxisMap margins(10, {}, {}, {{0.3, 9.7}}, kEps);
  EXPECT_FALSE(margins.linear());
  EXPECT_EQ(margins.Share(0.3), 0);
  EXPECT_EQ(margins.Share(9.7), 1);
  EXPECT_EQ(margins.Share(5), 0.5);
  // Children that only meet end to end share nothing: their margins (none)
  // are fixed, so the axis scales.
  AxisMap scales(10, {}, {}, {{0, 4}, {4, 10}}, kEps);
  EXPECT_TRUE(scales.linear());
  EXPECT_EQ(scales.Share(4), 0.4);
  EXPECT_EQ(scales.Share(10), 1);
  // Beams 180 long beside ones 185 long: what all cover, [0, 180], takes the
  // resize, so the short ones keep their 5 short of the end.
  AxisMap beams(185, {}, {}, {{0, 180}, {0, 185}}, kEps);
  EXPECT_FALSE(beams.linear());
  EXPECT_EQ(beams.Share(90), 0.5);
  EXPECT_EQ(beams.Share(180), 1);
  // A wall and a panel 0.3 in from both its sides: the panel keeps its margins.
  AxisMap panel(10, {}, {}, {{0, 10}, {0.3, 9.7}}, kEps);
  EXPECT_EQ(panel.Share(0.3), 0);
  EXPECT_EQ(panel.Share(9.7), 1);
  EXPECT_EQ(panel.Share(0), 0);
  EXPECT_EQ(panel.Share(10), 1);
}

// Rigid children that cover the span leave no gap: crowded, and it scales.
TEST(AxisMap, RigidChildrenCoveringTheSpanCrowdIt) {
  AxisMap m(10, {{0, 6}, {5.9995, 10}}, {}, {}, kEps);
  EXPECT_TRUE(m.crowded());
  EXPECT_TRUE(m.linear());
  EXPECT_EQ(m.Share(3), 0.3);
}

// Shares are snapped to 0, 1/2 and 1 within a hundredth, so two children
// that touch at one coordinate get one share either way.
TEST(AxisMap, SharesNearZeroHalfOrOneAreThose) {
  AxisMap m(100, {}, {}, {{0.5, 100}}, kEps);
  EXPECT_EQ(m.Share(1), 0);       // (1 - 0.5) / 99.5 = 0.005
  EXPECT_EQ(m.Share(99.5), 1);    // 0.99497
  EXPECT_EQ(m.Share(50.5), 0.5);  // 0.50251
  EXPECT_EQ(m.Share(30), 0.2965);
}

// The maps of a parent: who stretches, and the crowded fallback.
TEST(AxisMaps, LargeChildrenThatCanStretchDoAndTheRestAreRigid) {
  const geo::Vec3 L{10, 3, 0.5};
  // A wall across x (it can stretch), a door [4, 5] and a slab turned off the
  // axis (it cannot): the door and the slab are rigid along x.
  std::vector<Box6> box = {{0, 0, 0, 10, 3, 0.2}, {4, 0, 0, 5, 2, 0.2}, {1, 2.9, 0, 9, 3, 0.5}};
  std::vector<Axes> can = {{true, true, true}, {true, true, true}, {false, true, false}};
  std::vector<Axes> tiled(3, Axes{false, false, false});
  std::vector<Axes> stretch;
  std::array<AxisMap, 3> maps = AxisMaps(box, can, tiled, L, 1e-6, 0.25, stretch);
  EXPECT_TRUE(stretch[0][0]);
  EXPECT_FALSE(stretch[1][0]);
  EXPECT_FALSE(stretch[2][0]);
  // The slab [1, 9] and the door merge into one rigid block: the gaps [0, 1]
  // and [9, 10] share the resize.
  EXPECT_EQ(maps[0].Share(4), 0.5);
  EXPECT_EQ(maps[0].Share(0.5), 0.25);
  // Along y the door (2 of 3) and the wall stretch; the slab [2.9, 3] is
  // rigid at the top, so the gap below it takes the resize.
  EXPECT_TRUE(stretch[1][1]);
  EXPECT_EQ(maps[1].Share(3), 1);
  // With `large` 1 only what spans the axis stretches, and a crowded axis
  // leaves the rest rigid.
  std::vector<Box6> cells = {{0, 0, 0, 6, 1, 0}, {5.9995, 0, 0, 10, 1, 0}};
  std::vector<Axes> can2(2, Axes{true, true, true}), tiled2(2, Axes{false, false, false});
  maps = AxisMaps(cells, can2, tiled2, {10, 1, 0}, 1e-6, 1, stretch);
  EXPECT_TRUE(maps[0].crowded());
  EXPECT_FALSE(stretch[0][0]);
  EXPECT_FALSE(stretch[1][0]);
  maps = AxisMaps(cells, can2, tiled2, {10, 1, 0}, 1e-6, 0.25, stretch);
  EXPECT_TRUE(stretch[0][0]);
  EXPECT_TRUE(stretch[1][0]);
}

}  // namespace
}  // namespace sg::extract::detail
