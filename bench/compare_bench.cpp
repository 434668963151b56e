// Comparison benchmark of issue #5: two meshes of about 1 M triangles (the
// facade grid of derive_bench at floors = tiles = 125, and the same mesh with
// every vertex moved by up to 1 cm), compared with 1 M samples on each
// (target: under 5 s on this 2-core machine). Prints the median of the runs,
// samples per second, and the metrics, so the run shows it measured what it
// claims.
//
//   compare_bench [--runs N] [--samples N] [--tiles N]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "bench/facade_grid.h"
#include "compiler/check/check.h"
#include "runtime/compare/compare.h"
#include "runtime/interp/derive.h"

int main(int argc, char** argv) {
  int runs = 3, tiles = 125;
  uint64_t samples = 1'000'000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--samples") == 0) samples = std::strtoull(argv[++i], nullptr, 10);
    else if (std::strcmp(argv[i], "--tiles") == 0) tiles = std::max(1, std::atoi(argv[++i]));
  }
  sg::DiagnosticEngine diags;
  sg::Compilation c = sg::CompileText("bench.sg", sg::kFacadeGridGrammar, diags);
  if (diags.has_errors()) return 1;
  sg::StartShape lot;
  double side = 3.0 * tiles;
  lot.footprint = {{0, 0, 0}, {side, 0, 0}, {side, 0, side}, {0, 0, side}};
  lot.attrs = {{"floors", sg::ir::Value::Float(tiles)}, {"tiles", sg::ir::Value::Float(tiles)}};
  sg::DeriveResult a = sg::Derive(*c.program, {lot}, {});
  sg::DeriveResult b = sg::Derive(*c.program, {lot}, {});
  if (!a.ok() || !b.ok()) return 1;
  // B: every vertex moved by up to 1 cm, deterministically.
  uint64_t state = 12345;
  for (size_t i = 0; i < b.mesh.positions.size(); ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    b.mesh.positions[i] += static_cast<float>((static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 0.02);
  }
  fmt::print("A: {} triangles, B: {} triangles (A with each coordinate moved by up to 1 cm); {} samples per mesh\n",
             a.mesh.triangle_count(), b.mesh.triangle_count(), samples);
  std::vector<double> times;
  sg::Comparison result;
  for (int r = 0; r < runs; ++r) {
    sg::CompareOptions o;
    o.samples = samples;
    std::string error;
    auto t0 = std::chrono::steady_clock::now();
    if (!sg::CompareMeshes(a.mesh, b.mesh, o, result, error)) {
      fmt::print(stderr, "{}\n", error);
      return 1;
    }
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    fmt::print("run {}: {:.3f} s\n", r + 1, times.back());
  }
  std::sort(times.begin(), times.end());
  double median = times[times.size() / 2];
  fmt::print("median {:.3f} s for 2 AABB trees and {} distance queries ({:.2f} M queries/s); target under 5 s: {}\n", median,
             2 * samples, 2.0 * static_cast<double>(samples) / median / 1e6, median < 5 ? "met" : "NOT met");
  fmt::print("chamfer {:.6f}, hausdorff {:.6f}, F-score {:.4f} at tau {:.4f}, normal consistency {:.4f}\n", result.chamfer,
             result.hausdorff, result.fscore, result.tau, result.normal_consistency);
  // What `compare --iou closed` adds: the closedness test of both meshes
  // and, when both are closed, the volumetric IoU.
  std::vector<double> with_volume;
  for (int r = 0; r < runs; ++r) {
    sg::CompareOptions o;
    o.samples = samples;
    o.volume = sg::CompareOptions::Volume::WhenClosed;
    std::string error;
    auto t0 = std::chrono::steady_clock::now();
    if (!sg::CompareMeshes(a.mesh, b.mesh, o, result, error)) return 1;
    with_volume.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(with_volume.begin(), with_volume.end());
  double v = with_volume[with_volume.size() / 2];
  fmt::print("with --iou closed: median {:.3f} s ({:.2f}x the distances alone); A {}, B {}", v, v / median,
             result.closed_a.closed ? "closed" : fmt::format("open ({} edges)", result.closed_a.open_edges),
             result.closed_b.closed ? "closed" : fmt::format("open ({} edges)", result.closed_b.open_edges));
  if (result.has_iou) fmt::print("; IoU {:.4f} ± {:.4f} over {} points", result.iou, result.iou_error, result.volume_samples);
  fmt::print("\n");
  return 0;
}
