// The JIT's benchmark (issue #19): the interpreter against native code from
// the LLVM JIT, measured in one run.
//
//  - expr: an expression-heavy parametric facade of 1,000 x 1,000 tiles
//    (1 M tile shapes), where every tile computes its shade, colour and depth
//    through several functions (one of them recursive), under
//    --engine interp, jit and auto. Prints shapes/s of the derivation, the
//    compile time, end-to-end time (check + compile + derive) and the ratios.
//  - grid: the facade grid of bench/derive_bench.cpp (300 x 300, 5.76 M
//    triangles), interp against auto: auto must not be slower.
//
// Each engine's runs alternate with the others' so that the machine's noise
// falls on all alike; figures are medians. Every run's mesh is checked to be
// the same size under every engine (the golden tests check the bytes).
//
//   jit_bench [--runs N] [--case expr|grid]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench/facade_grid.h"
#include "compiler/check/check.h"
#include "runtime/interp/derive.h"
#include "runtime/jit/jit.h"

namespace {

using Clock = std::chrono::steady_clock;

const char* const kExpressionFacade = R"(attr seedA = 0.37
attr seedB = 1.9
attr grain = 0.013

// A smooth field over the facade, summed over octaves by recursion.
wave(x, y) = sin(x * 13.1 + y * 7.3 + seedA * 40) * 0.5 + 0.5
ripple(x, y, n) = case n <= 0 : 0 else : wave(x * n, y / n) / n + ripple(x, y, n - 1)
shade(i, j) with (a := ripple(i * grain, j * grain, 5); b := wave(j * 0.02, i * 0.03)) = clamp(a * 0.6 + b * 0.4, 0, 1)
channel(v, k) = floor(clamp(abs(sin(v * 180 * k + seedB * 10)), 0, 1) * 4) / 4
depth(i, j) = 0.05 + 0.1 * pow(shade(i, j), 2) + (case (i + j) % 7 == 0 : 0.02 else : 0)

@StartRule
Facade --> split(y) { ~1 : Row(split.index) }*
Row(i) --> split(x) { ~1 : Tile(i, split.index) }*
Tile(i, j) -->
  case shade(i, j) > 0.55 :
    t(0, 0, depth(i, j)) color(channel(shade(i, j), 1), channel(shade(i, j), 2), channel(shade(i, j), 3)) Lit.
  else :
    t(0, 0, depth(i, j) * 0.5) color(channel(depth(i, j) * 5, 1), 0.3, 0.4) Dark.
)";

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Case {
  const char* name;
  const char* grammar;
  std::vector<sg::StartShape> starts;
  std::vector<sg::Engine> engines;
};

struct Runs {
  std::vector<double> derive, compile, total;
  uint64_t shapes = 0, triangles = 0, deopts = 0;
  size_t roots = 0;
  uint64_t nodes = 0;
  bool native = false;
};

// One run: check the grammar, derive it (compiling first under jit, on the
// way under auto), all timed.
bool RunOnce(const Case& c, sg::Engine engine, Runs& out) {
  auto t0 = Clock::now();
  sg::DiagnosticEngine diags;
  sg::Compilation comp = sg::CompileText(std::string(c.name) + ".sg", c.grammar, diags);
  if (diags.has_errors() || !comp.program) {
    fmt::print(stderr, "jit_bench: the {} grammar does not check\n", c.name);
    return false;
  }
  sg::DeriveOptions o;
  o.engine = engine;
  // Each run compiles anew, as a fresh `splitgram derive` would.
  sg::jit::ClearCache();
  auto t1 = Clock::now();
  sg::DeriveResult r = sg::Derive(*comp.program, c.starts, o);
  auto t2 = Clock::now();
  if (!r.ok()) {
    fmt::print(stderr, "jit_bench: {} under {} failed: {}\n", c.name, sg::NameOf(engine),
               r.diagnostics.empty() ? "?" : r.diagnostics[0].message);
    return false;
  }
  out.derive.push_back(Seconds(t1, t2) - r.engine.compile_seconds);
  out.compile.push_back(r.engine.compile_seconds);
  out.total.push_back(Seconds(t0, t2));
  out.shapes = r.shapes;
  out.triangles = r.mesh.triangle_count();
  out.deopts = r.engine.deopts;
  out.roots = r.engine.native_roots;
  out.nodes = r.engine.native_nodes;
  out.native = r.engine.native;
  return true;
}

bool RunCase(const Case& c, int runs) {
  std::map<sg::Engine, Runs> all;
  for (int i = 0; i < runs; ++i) {
    for (sg::Engine e : c.engines) {
      if (!RunOnce(c, e, all[e])) return false;
    }
  }
  const Runs& base = all[sg::Engine::Interp];
  fmt::print("\n## {} ({} shapes, {} triangles; medians of {} runs, 2 threads)\n\n", c.name, base.shapes,
             base.triangles, runs);
  fmt::print(
      "| engine | derive s | shapes/s | compile s | end to end s | native code | vs interp (derive) | vs interp "
      "(end to end) |\n|---|---|---|---|---|---|---|---|\n");
  for (sg::Engine e : c.engines) {
    const Runs& r = all[e];
    if (r.shapes != base.shapes || r.triangles != base.triangles) {
      fmt::print(stderr, "jit_bench: {} under {} made {} shapes and {} triangles, the interpreter {} and {}\n", c.name,
                 sg::NameOf(e), r.shapes, r.triangles, base.shapes, base.triangles);
      return false;
    }
    double d = Median(r.derive), t = Median(r.total);
    std::string code =
        r.native ? fmt::format("{} roots, {} nodes, {} handed back", r.roots, r.nodes, r.deopts) : std::string("none");
    fmt::print("| {} | {:.3f} | {:.3g} | {:.4f} | {:.3f} | {} | {:.2f}x | {:.2f}x |\n", sg::NameOf(e), d, r.shapes / d,
               Median(r.compile), t, code, Median(base.derive) / d, Median(base.total) / t);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    if (!std::strcmp(argv[i], "--case") && i + 1 < argc) only = argv[++i];
  }
  if (!sg::jit::Available()) {
    fmt::print("jit_bench: this build has no JIT (SPLITGRAM_WITH_LLVM=OFF)\n");
    return 1;
  }
  fmt::print("# jit_bench: interpreter against the LLVM JIT\n");
  if (only.empty() || only == "expr") {
    Case c{"expr", kExpressionFacade, {}, {sg::Engine::Interp, sg::Engine::Jit, sg::Engine::Auto}};
    sg::StartShape s;
    s.box = {1000, 1000, 0};
    c.starts.push_back(s);
    if (!RunCase(c, runs)) return 1;
  }
  if (only.empty() || only == "grid") {
    Case c{"grid", sg::kFacadeGridGrammar, {}, {sg::Engine::Interp, sg::Engine::Auto}};
    sg::StartShape s;
    double side = 3.0 * 300;
    s.footprint = {{0, 0, 0}, {side, 0, 0}, {side, 0, side}, {0, 0, side}};
    s.attrs = {{"floors", sg::ir::Value::Float(300)}, {"tiles", sg::ir::Value::Float(300)}};
    c.starts.push_back(s);
    if (!RunCase(c, runs)) return 1;
  }
  return 0;
}
