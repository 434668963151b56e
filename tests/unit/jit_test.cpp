// The JIT (runtime/jit/): native code gives the interpreter's bytes, hands
// back to the interpreter what it cannot compute, and auto compiles only when
// the work pays. The golden tests derive every golden file and example under
// both engines too (tests/golden_runner.cpp).

#include "runtime/jit/jit.h"

#include <fmt/format.h>

#include <fstream>

#include "runtime/export/export.h"
#include "tests/unit/test_support.h"

namespace sg {
namespace {

std::string FileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct BothEngines {
  test::Derived interp, jit;
};

// Derives `text` under the interpreter and under --engine jit (and
// optionally a third engine), and expects the same diagnostics, print()
// lines and GLB bytes from both.
BothEngines DeriveBoth(const std::string& text, std::vector<StartShape> starts = {}) {
  BothEngines b;
  DeriveOptions o;
  o.engine = Engine::Interp;
  b.interp = test::DeriveText(text, starts, o);
  o.engine = Engine::Jit;
  b.jit = test::DeriveText(text, starts, o);
  const DeriveResult &i = b.interp.result, &j = b.jit.result;
  EXPECT_EQ(i.log, j.log);
  EXPECT_EQ(i.diagnostics.size(), j.diagnostics.size());
  for (size_t k = 0; k < i.diagnostics.size() && k < j.diagnostics.size(); ++k) {
    EXPECT_EQ(i.diagnostics[k].message, j.diagnostics[k].message);
    EXPECT_EQ(i.diagnostics[k].span.begin, j.diagnostics[k].span.begin);
  }
  if (i.ok() && j.ok()) {
    std::filesystem::path dir = test::FreshTestDir("jit");
    std::string error;
    EXPECT_TRUE(WriteMesh(i.mesh, (dir / "interp.glb").string(), MeshFormat::Glb, error)) << error;
    EXPECT_TRUE(WriteMesh(j.mesh, (dir / "jit.glb").string(), MeshFormat::Glb, error)) << error;
    EXPECT_EQ(FileBytes(dir / "interp.glb"), FileBytes(dir / "jit.glb")) << "the engines' GLB bytes differ";
  }
  return b;
}

// Functions (one recursive, one with locals), built-ins, conditionals and
// the random stream, per tile of a facade.
const char* const kFacade = R"(attr seedA = 0.37
attr grain = 0.11
wave(x, y) = sin(x * 13.1 + y * 7.3 + seedA * 40) * 0.5 + 0.5
ripple(x, y, n) = case n <= 0 : 0 else : wave(x * n, y / n) / n + ripple(x, y, n - 1)
shade(i, j) with (a := ripple(i * grain, j * grain, 4); b := wave(j * 0.02, i * 0.03)) = clamp(a * 0.6 + b * 0.4, 0, 1)
channel(v, k) = floor(clamp(abs(sin(v * 180 * k)), 0, 1) * 4) / 4
Facade --> split(y) { ~1 : Row(split.index) }*
Row(i) --> split(x) { ~1 : Tile(i, split.index) }*
Tile(i, j) -->
  case shade(i, j) > 0.5 && !(i % 3 == 0 || pow(j, 2) > 200) :
    t(0, 0, 0.1 * shade(i, j) + rand(0.01)) color(channel(shade(i, j), 1), channel(j / 10, 2), 0.5) Lit.
  else :
    s('1, '(0.5 + 0.5 * max(atan2(i, j + 1), 30) / 90), 1) color(0.2, channel(i / 10, 3), 0.3) Dark.
)";

TEST(Jit, NativeCodeGivesTheInterpretersBytes) {
  if (!jit::Available()) GTEST_SKIP() << "built without LLVM";
  BothEngines b = DeriveBoth(kFacade, {test::Box(20, 15, 0)});
  ASSERT_TRUE(b.jit.result.ok());
  EXPECT_FALSE(b.interp.result.engine.native);
  EXPECT_TRUE(b.jit.result.engine.native);
  // The tile's guard, translation, scale and colour arguments at least.
  EXPECT_GE(b.jit.result.engine.native_roots, 6u);
  EXPECT_EQ(b.jit.result.engine.deopts, 0u);
  EXPECT_EQ(test::Terminals(b.jit.summary, "Lit") + test::Terminals(b.jit.summary, "Dark"), 300u);
  EXPECT_GT(test::Terminals(b.jit.summary, "Lit"), 0u);
  EXPECT_GT(test::Terminals(b.jit.summary, "Dark"), 0u);
}

TEST(Jit, AStringWhereANumberWasExpectedGoesBackToTheInterpreter) {
  if (!jit::Available()) GTEST_SKIP() << "built without LLVM";
  // `v + rand()` is native code for numbers; for tile 2 `v` is a string, so
  // the sum is text: native code hands it back after drawing from the random
  // stream, and the interpreter draws the same number again.
  BothEngines b = DeriveBoth(R"(Lot --> split(x) { ~1 : Tile(case split.index == 2 : "a" else : split.index) }*
Tile(v) --> print(v + rand() * 2) print(v + 3 * 2) X.
)");
  ASSERT_TRUE(b.jit.result.ok());
  EXPECT_TRUE(b.jit.result.engine.native);
  EXPECT_GT(b.jit.result.engine.deopts, 0u);
  ASSERT_EQ(b.jit.result.log.size(), 20u);
  EXPECT_EQ(b.jit.result.log[4].substr(0, 1), "a");
}

TEST(Jit, RuntimeErrorsAreTheInterpretersWithTheirPlaces) {
  if (!jit::Available()) GTEST_SKIP() << "built without LLVM";
  // Division by zero on the fourth part, and a function nested too deep.
  BothEngines div = DeriveBoth("Lot --> split(x) { ~1 : Tile }*\nTile --> s(1 / (split.index - 3) + 1, 1, 1) X.\n");
  EXPECT_FALSE(div.jit.result.ok());
  ASSERT_FALSE(div.jit.result.diagnostics.empty());
  EXPECT_EQ(div.jit.result.diagnostics[0].message, "division by zero");
  BothEngines deep = DeriveBoth("f(n) = f(n + 1) + 1\nLot --> s(f(1) + 1, 1, 1) X.\n");
  EXPECT_FALSE(deep.jit.result.ok());
  ASSERT_FALSE(deep.jit.result.diagnostics.empty());
  EXPECT_NE(deep.jit.result.diagnostics[0].message.find("256 times deep"), std::string::npos);
}

TEST(Jit, AutoCompilesOnlyWhenTheWorkPays) {
  if (!jit::Available()) GTEST_SKIP() << "built without LLVM";
  if (std::getenv("SPLITGRAM_ENGINE")) GTEST_SKIP() << "SPLITGRAM_ENGINE stands in for auto";
  DeriveOptions o;
  o.engine = Engine::Auto;
  // A few hundred tiles: far less work than compiling.
  test::Derived small = test::DeriveText(kFacade, {test::Box(20, 15, 0)}, o);
  ASSERT_TRUE(small.result.ok());
  EXPECT_FALSE(small.result.engine.native);
  // 400 x 300 tiles with a recursive function per tile: compiled on the way.
  test::Derived big = test::DeriveText(kFacade, {test::Box(400, 300, 0)}, o);
  ASSERT_TRUE(big.result.ok());
  EXPECT_TRUE(big.result.engine.native);
  o.engine = Engine::Interp;
  test::Derived ref = test::DeriveText(kFacade, {test::Box(400, 300, 0)}, o);
  ASSERT_EQ(ref.result.mesh.positions.size(), big.result.mesh.positions.size());
  EXPECT_TRUE(std::equal(ref.result.mesh.positions.begin(), ref.result.mesh.positions.end(),
                         big.result.mesh.positions.begin()));
  EXPECT_EQ(ref.result.mesh.groups.size(), big.result.mesh.groups.size());
}

TEST(Jit, APlanTakesOnlyNumberAndBoolTreesOfTwoNodesOrMore) {
  DiagnosticEngine diags;
  Compilation c = CompileText("plan.sg", R"(attr w = 2
name(x) = "n" + x
Lot --> s(w * 2, 1, 1) t(scope.sx, 0, 0) color(name(w)) r(0, w, 0) X.
)",
                              diags);
  ASSERT_FALSE(diags.has_errors());
  jit::Plan plan = jit::PlanNative(*c.program);
  // `w * 2` only: `scope.sx` and `w` are single nodes, `name(w)` is a string.
  ASSERT_EQ(plan.roots.size(), 1u);
  EXPECT_EQ(plan.roots[0]->op, ir::ExprOp::Mul);
  EXPECT_EQ(plan.weight[plan.roots[0]->id], 3u);
  EXPECT_EQ(plan.functions, 0u);
}

TEST(Jit, EngineJitWithoutLlvmIsAClearError) {
  if (jit::Available()) GTEST_SKIP() << "built with LLVM: --engine jit works";
  DeriveOptions o;
  o.engine = Engine::Jit;
  test::Derived d = test::DeriveText("Lot --> s(1 + 1, 1, 1) X.\n", {}, o);
  ASSERT_FALSE(d.result.ok());
  EXPECT_NE(d.result.diagnostics[0].message.find("without LLVM"), std::string::npos);
}

}  // namespace
}  // namespace sg
