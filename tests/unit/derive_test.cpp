// Derivation semantics: splits, repeats, comp, transforms, limits, determinism.
#include <gtest/gtest.h>

#include <fstream>

#include "runtime/export/export.h"
#include "runtime/ops/ops.h"
#include "bench/facade_grid.h"
#include "test_support.h"

namespace sg::test {
namespace {

const char* const kFacadeGrid = kFacadeGridGrammar;

// Worker::Execute calls through the table without a check: every operation
// the checker lowers needs its function there.
TEST(Operations, EveryKindHasAFunction) {
#define OPERATION(kind, name, min_args, max_args, arg_kinds, block, doc) \
  EXPECT_NE(interp::OpFor(ir::OpKind::kind), nullptr) << name;
#include "compiler/ir/operations.def"
#undef OPERATION
}

TEST(FacadeGrid, YieldsExactly64FloorsTilesPlus2Triangles) {
  for (auto [floors, tiles] : {std::pair{1, 1}, {10, 10}, {7, 13}, {40, 3}}) {
    StartShape lot = Lot({{0, 0}, {3.0 * tiles, 0}, {3.0 * tiles, 3.0 * tiles}, {0, 3.0 * tiles}});
    lot.attrs = {{"floors", ir::Value::Float(floors)}, {"tiles", ir::Value::Float(tiles)}};
    Derived d = DeriveText(kFacadeGrid, {lot});
    ASSERT_TRUE(d.result.ok());
    EXPECT_EQ(d.summary.triangles, static_cast<size_t>(64 * floors * tiles + 2)) << floors << "x" << tiles;
    EXPECT_EQ(Terminals(d.summary, "Glass"), static_cast<uint64_t>(16 * floors * tiles));
  }
}

TEST(Split, FloatingPartsShareWhatAbsolutePartsLeave) {
  Derived d = DeriveText("Lot --> split(x) { 2 : A. | ~1 : B. | ~3 : C. }", {Box(10, 0, 4)});
  // B and C share 8 in proportion 1:3.
  ASSERT_EQ(d.result.mesh.groups.size(), 3u);
  EXPECT_EQ(d.summary.triangles, 6u);
  EXPECT_NEAR(d.summary.max[0], 10, 1e-9);
}

TEST(Split, RepeatRoundsTheCountAndStretches) {
  Derived d = DeriveText("Lot --> split(x) { ~3 : T. }*", {Box(10, 3, 0)});
  EXPECT_EQ(Terminals(d.summary, "T"), 3u) << "round(10 / 3) = 3 tiles of 3.33";
  Derived e = DeriveText("Lot --> split(x) { 3 : T. }*", {Box(10, 3, 0)});
  EXPECT_EQ(Terminals(e.summary, "T"), 3u) << "absolute repeats fit floor(10 / 3) times";
}

TEST(Split, AbsolutePartsBeyondTheScopeAreNotMade) {
  Derived d = DeriveText("Lot --> split(x) { 4 : A. | 4 : B. | 4 : C. }", {Box(10, 3, 0)});
  EXPECT_EQ(Terminals(d.summary, "A"), 1u);
  EXPECT_EQ(Terminals(d.summary, "B"), 1u);
  EXPECT_EQ(Terminals(d.summary, "C"), 1u) << "cut to 2";
  Derived e = DeriveText("Lot --> split(x) { 6 : A. | 0 : Z. | -1 : Z. | 6 : B. | 1 : C. }", {Box(10, 3, 0)});
  EXPECT_EQ(Terminals(e.summary, "Z"), 0u) << "zero and negative sizes make no part";
  EXPECT_EQ(Terminals(e.summary, "C"), 0u) << "starts beyond the scope";
}

TEST(Split, RelativeSizesAndIndex) {
  Derived d = DeriveText(R"(Lot --> split(y) { '0.25 : P | '0.75 : P }
P --> case split.index == 1 && split.total == 2 : Upper. else : Lower.)",
                         {Box(4, 8, 0)});
  EXPECT_EQ(Terminals(d.summary, "Upper"), 1u);
  EXPECT_EQ(Terminals(d.summary, "Lower"), 1u);
}

// A split into more than 64 parts leaves one task for all of them and makes
// each part when the derivation reaches it: each part must be the shape, seed
// and index it would have been made at once. The first 60 of 5,000 parts
// against a split that makes its 60 parts at once, and 5,000 parts on one
// thread against two.
TEST(Split, PartsMadeAsTheDerivationReachesThemAreThoseMadeAtOnce) {
  const char* grammar = R"(Lot --> split(x) { 0.002 : P }*
P --> color(rand(), rand(), split.index / 5000) extrude(rand(1, 2)) P.)";
  DeriveOptions one, two;
  one.threads = 1;
  two.threads = 2;
  Derived many = DeriveText(grammar, {Box(10, 0, 1)}, one);
  Derived many2 = DeriveText(grammar, {Box(10, 0, 1)}, two);
  Derived few = DeriveText(grammar, {Box(0.12, 0, 1)}, one);
  ASSERT_TRUE(many.result.ok() && many2.result.ok() && few.result.ok());
  const Mesh &a = many.result.mesh, &b = few.result.mesh;
  ASSERT_EQ(a.instance_starts.size(), 5000u);
  ASSERT_EQ(b.instance_starts.size(), 60u);
  const size_t verts = b.vertex_count();
  ASSERT_LT(verts, a.vertex_count());
  for (size_t i = 0; i < 3 * verts; ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << i;
  for (size_t t = 0; t < b.triangle_count(); ++t) {
    ASSERT_EQ(a.materials[a.groups[a.triangle_group[t]].material].color,
              b.materials[b.groups[b.triangle_group[t]].material].color);
  }
  EXPECT_TRUE(a.positions == many2.result.mesh.positions);
  EXPECT_TRUE(a.triangle_group == many2.result.mesh.triangle_group);
}

TEST(Split, AClosedMassSplitsIntoClosedFloors) {
  Derived d = DeriveText("Lot --> extrude(9) split(y) { ~3 : Floor }*\nFloor --> comp(f) { top : T. | bottom : B. }");
  EXPECT_EQ(Terminals(d.summary, "T"), 3u);
  EXPECT_EQ(Terminals(d.summary, "B"), 3u);
}

TEST(Repeat, PlacesCountInstancesAndTurnsEachStep) {
  Derived d = DeriveText("Lot --> extrude(30) repeat(y, 10, 3, 0, 9, 0) { 3 : Floor. }");
  EXPECT_EQ(Terminals(d.summary, "Floor"), 10u);
  // The tenth floor is turned 81 degrees about its centre: its corners stick out.
  EXPECT_GT(d.summary.max[0], 10.5);
  EXPECT_NEAR(d.summary.max[1], 30, 1e-6);
}

TEST(Comp, SelectsFacesByDirectionFirstMatchWins) {
  Derived d = DeriveText("Lot --> extrude(3) comp(f) { front : F. | side : S. | top : T. | bottom : B. }");
  EXPECT_EQ(Terminals(d.summary, "F"), 1u);
  EXPECT_EQ(Terminals(d.summary, "S"), 3u);
  EXPECT_EQ(Terminals(d.summary, "T"), 1u);
  EXPECT_EQ(Terminals(d.summary, "B"), 1u);
}

TEST(Comp, FrontIsTheLotsFirstEdge) {
  // The first edge runs along z = 0; its facade faces -z.
  Derived d = DeriveText("Lot --> extrude(3) comp(f) { front : F. }", {Lot({{0, 0}, {8, 0}, {8, 5}, {0, 5}})});
  ExpectMesh(d.summary, {2, {0, 0, 0}, {8, 3, 0}});
}

TEST(Transforms, TranslateScaleAndPrimitives) {
  Derived d = DeriveText("Lot --> s(2, 3, 4) t(1, 0, 0) primitiveCube() Box.", {Box(10, 10, 10)});
  ExpectMesh(d.summary, {12, {1, 0, 0}, {3, 3, 4}});
  Derived r = DeriveText("Lot --> s('0.5, '1, '0.5) center(xz) primitiveCube() Box.", {Box(10, 2, 10)});
  ExpectMesh(r.summary, {12, {2.5, 0, 2.5}, {7.5, 2, 7.5}});
}

// mirror() flips the geometry inside its scope, not the scope: a shed roof
// rising towards -z rises towards +z when mirrored along z, in the same box,
// and its faces still face out (the area facing up is the same).
TEST(Transforms, MirrorFlipsTheGeometryInItsScopeAndKeepsFacesOutward) {
  auto high_z_and_up_area = [](const Derived& d, double& high_z, double& up) {
    const Mesh& m = d.result.mesh;
    double top = -1e300;
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      if (m.positions[3 * v + 1] > top + 1e-9) {
        top = m.positions[3 * v + 1];
        high_z = m.positions[3 * v + 2];
      }
    }
    up = 0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      geo::Vec3 p[3];
      for (int k = 0; k < 3; ++k) {
        uint32_t i = m.indices[t + static_cast<size_t>(k)];
        p[k] = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
      }
      up += 0.5 * geo::Cross(p[1] - p[0], p[2] - p[0]).y;
    }
  };
  const std::vector<geo::Vec3> lot = {{0, 0, 0}, {10, 0, 0}, {10, 0, 6}, {0, 0, 6}};
  StartShape s;
  s.footprint = lot;
  Derived plain = DeriveText("Lot --> roofShed(30) Roof.", {s});
  Derived mirrored = DeriveText("Lot --> roofShed(30) mirror(false, false, true) Roof.", {s});
  ASSERT_TRUE(plain.result.ok() && mirrored.result.ok());
  double z0 = 0, z1 = 0, up0 = 0, up1 = 0;
  high_z_and_up_area(plain, z0, up0);
  high_z_and_up_area(mirrored, z1, up1);
  ExpectMesh(mirrored.summary, {plain.summary.triangles, plain.summary.min, plain.summary.max});
  EXPECT_NEAR(z1, plain.summary.min[2] + plain.summary.max[2] - z0, 1e-6) << "the high side moves to the other end";
  EXPECT_GT(std::fabs(z1 - z0), 1) << "the shed is not symmetric along z";
  EXPECT_GT(up0, 0);
  EXPECT_NEAR(up1, up0, 1e-6) << "faces keep facing out";
  // Mirroring along two axes turns the geometry; the faces keep their side too.
  Derived twice = DeriveText("Lot --> roofShed(30) mirror(true, false, true) Roof.", {s});
  double z2 = 0, up2 = 0;
  high_z_and_up_area(twice, z2, up2);
  EXPECT_NEAR(up2, up0, 1e-6);
}

TEST(Roofs, GableHipPyramidShedDeriveOnALot) {
  for (const char* op : {"roofGable(45)", "roofHip(45)", "roofPyramid(45)", "roofShed(45)"}) {
    Derived d = DeriveText(std::string("Lot --> ") + op + " Roof.", {Lot({{0, 0}, {10, 0}, {10, 6}, {0, 6}})});
    ASSERT_TRUE(d.result.ok()) << op;
    EXPECT_GT(d.summary.triangles, 0u) << op;
    double expect_h = std::string(op).find("Shed") != std::string::npos ? 6 : 3;
    EXPECT_NEAR(d.summary.max[1], expect_h, 1e-6) << op;
  }
}

TEST(Attrs, OverridesAndDependentDefaults) {
  StartShape lot = Lot({{0, 0}, {4, 0}, {4, 4}, {0, 4}});
  lot.attrs = {{"floors", ir::Value::Float(5)}};
  Derived d = DeriveText("attr floors = 2\nattr height = floors * 3\nLot --> extrude(height) Mass.", {lot});
  EXPECT_NEAR(d.summary.max[1], 15, 1e-9);
}

TEST(Stochastic, DependsOnTheSeedAndIsRepeatable) {
  const char* g = "Lot --> split(x) { ~1 : Cell }*\nCell --> 50% : A. else : B.";
  DeriveOptions o1, o2;
  o2.seed = 12345;
  Derived a = DeriveText(g, {Box(100, 1, 0)}, o1);
  Derived b = DeriveText(g, {Box(100, 1, 0)}, o1);
  Derived c = DeriveText(g, {Box(100, 1, 0)}, o2);
  EXPECT_EQ(Terminals(a.summary, "A"), Terminals(b.summary, "A"));
  EXPECT_NE(a.result.mesh.triangle_group, c.result.mesh.triangle_group);
  EXPECT_GT(Terminals(a.summary, "A"), 30u);
  EXPECT_GT(Terminals(a.summary, "B"), 30u);
}

TEST(Stochastic, ALocalEditLeavesUnrelatedPartsUnchanged) {
  // Streams hang off the shape's path: changing the left part's rule does not
  // change the random choices made in the right part.
  const char* before = "Lot --> split(x) { '0.5 : L | '0.5 : R }\nL --> X.\nR --> split(x) { ~1 : C }*\nC --> 50% : A. else : B.";
  const char* after = "Lot --> split(x) { '0.5 : L | '0.5 : R }\nL --> split(x) { ~1 : X. }*\nR --> split(x) { ~1 : C }*\nC --> 50% : A. else : B.";
  Derived a = DeriveText(before, {Box(100, 1, 0)});
  Derived b = DeriveText(after, {Box(100, 1, 0)});
  EXPECT_EQ(Terminals(a.summary, "A"), Terminals(b.summary, "A"));
  EXPECT_GT(Terminals(a.summary, "A"), 5u);
}

std::string GlbBytes(const char* grammar, int threads, std::vector<StartShape> starts) {
  DeriveOptions o;
  o.threads = threads;
  Derived d = DeriveText(grammar, starts, o);
  std::string path = testing::TempDir() + "/det_" + std::to_string(threads) + ".glb";
  std::string error;
  EXPECT_TRUE(WriteMesh(d.result.mesh, path, MeshFormat::Glb, error)) << error;
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Determinism, OneThreadAndAllThreadsWriteTheSameBytes) {
  std::vector<StartShape> lots;
  for (int i = 0; i < 20; ++i) {
    StartShape s = Lot({{i * 40.0, 0}, {i * 40.0 + 30, 0}, {i * 40.0 + 30, 30}, {i * 40.0, 30}});
    s.attrs = {{"floors", ir::Value::Float(5 + i % 7)}};
    lots.push_back(s);
  }
  std::string grammar = std::string(kFacadeGrid) + "";
  std::string one = GlbBytes(grammar.c_str(), 1, lots);
  std::string all = GlbBytes(grammar.c_str(), 0, lots);
  std::string again = GlbBytes(grammar.c_str(), 0, lots);
  EXPECT_GT(one.size(), 100000u);
  EXPECT_TRUE(one == all) << "1 thread vs all threads";
  EXPECT_TRUE(all == again) << "two runs";
}

// Run under ThreadSanitizer by the tsan preset (see scripts/test-all.sh).
TEST(Concurrency, ManyLotsOnAllThreadsMatchOneThread) {
  const char* g = R"(attr floors = 4
Lot --> extrude(floors * 3) comp(f) { top : Roof | side : Facade | bottom : NIL }
Roof --> 50% : roofHip(30) R. else : roofGable(35) R.
Facade --> split(y) { ~3 : split(x) { ~2 : Cell }* }*
Cell --> 30% : color("#336699") W. else : [ t(0, 0, -0.1) Glass. ] Frame.)";
  std::vector<StartShape> lots;
  for (int i = 0; i < 200; ++i) {
    double x = (i % 20) * 25.0, z = (i / 20) * 25.0;
    StartShape s = Lot({{x, z}, {x + 12 + i % 5, z}, {x + 12 + i % 5, z + 10}, {x, z + 10}});
    s.attrs = {{"floors", ir::Value::Float(2 + i % 6)}};
    lots.push_back(s);
  }
  DeriveOptions one, all;
  one.threads = 1;
  all.threads = 0;
  Derived a = DeriveText(g, lots, one);
  Derived b = DeriveText(g, lots, all);
  ASSERT_TRUE(a.result.ok());
  EXPECT_GT(a.summary.triangles, 10000u);
  EXPECT_TRUE(a.result.mesh.positions == b.result.mesh.positions);
  EXPECT_TRUE(a.result.mesh.indices == b.result.mesh.indices);
  EXPECT_TRUE(a.result.mesh.triangle_group == b.result.mesh.triangle_group);
}

TEST(Limits, ARunawayGrammarStopsWithANamedLimit) {
  DeriveOptions o;
  o.limits.max_shapes = 10000;
  Derived d = DeriveText("Lot --> A\nA --> split(x) { '0.5 : A | '0.5 : A }", {}, o);
  ASSERT_FALSE(d.result.ok());
  EXPECT_NE(d.result.diagnostics[0].message.find("--max-shapes"), std::string::npos);
  DeriveOptions t;
  t.limits.max_triangles = 100;
  Derived e = DeriveText(kFacadeGrid, {Lot({{0, 0}, {30, 0}, {30, 30}, {0, 30}})}, t);
  ASSERT_FALSE(e.result.ok());
  EXPECT_NE(e.result.diagnostics[0].message.find("--max-triangles"), std::string::npos);
}

TEST(Limits, AHugeRepeatSplitIsRefusedBeforeAllocating) {
  DeriveOptions o;
  o.limits.max_shapes = 1000000;
  Derived d = DeriveText("Lot --> split(x) { 0.000000001 : A. }*", {Box(10, 1, 0)}, o);
  ASSERT_FALSE(d.result.ok());
  EXPECT_NE(d.result.diagnostics[0].message.find("more than"), std::string::npos);
}

TEST(Lots, ManyLotsKeepTheirOwnAttrs) {
  std::vector<StartShape> lots;
  for (int i = 0; i < 3; ++i) {
    StartShape s = Lot({{i * 20.0, 0}, {i * 20.0 + 10, 0}, {i * 20.0 + 10, 10}, {i * 20.0, 10}});
    s.attrs = {{"h", ir::Value::Float(3 + 3 * i)}};
    lots.push_back(s);
  }
  Derived d = DeriveText("attr h = 1\nLot --> extrude(h) M.", lots);
  EXPECT_NEAR(d.summary.max[1], 9, 1e-9);
  EXPECT_EQ(Terminals(d.summary, "M"), 3u);
}

}  // namespace
}  // namespace sg::test
