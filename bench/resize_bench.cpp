// Issue #14's resize checks on real models: each model is extracted, and the
// grammar is derived on its recorded start scope and on one 1.5 times as
// wide. Printed per model, measured in this run:
//   - the wide box against the original (width ratio, height and depth),
//   - contacts: the pairs of terminal instances that touch (within 1e-3 of
//     the diagonal) at the original size, and how many still touch when
//     wide. Instances correspond by (rule, ordinal) among the rules whose
//     instance count the widening does not change (a pattern that gains
//     copies renumbers its own; its pairs are left out and counted).
//   resize_bench [MODEL...]   (default: every model of ../shared/data/meshes)
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "compiler/check/check.h"
#include "extractor/extract.h"
#include "runtime/geometry/geometry.h"
#include "runtime/interp/derive.h"

namespace fs = std::filesystem;
using namespace sg;
using geo::Vec3;

namespace {

struct Instance {
  std::string rule;
  std::vector<std::array<Vec3, 3>> triangles;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
};

std::vector<Instance> Instances(const Mesh& m) {
  std::vector<Instance> out;
  const auto& starts = m.instance_starts;
  std::vector<int64_t> of(starts.size() + 1, -1);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t v0 = m.indices[3 * t];
    size_t i = static_cast<size_t>(std::upper_bound(starts.begin(), starts.end(), v0) - starts.begin());
    if (of[i] < 0) {
      of[i] = static_cast<int64_t>(out.size());
      out.emplace_back();
      out.back().rule = m.symbols[m.groups[m.triangle_group[t]].symbol].name;
    }
    Instance& in = out[static_cast<size_t>(of[i])];
    std::array<Vec3, 3> tri;
    for (int k = 0; k < 3; ++k) {
      uint32_t v = m.indices[3 * t + static_cast<size_t>(k)];
      tri[static_cast<size_t>(k)] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
      for (int j = 0; j < 3; ++j) {
        in.lo[j] = std::min(in.lo[j], tri[static_cast<size_t>(k)][j]);
        in.hi[j] = std::max(in.hi[j], tri[static_cast<size_t>(k)][j]);
      }
    }
    in.triangles.push_back(tri);
  }
  return out;
}

// Do two instances touch: boxes within eps, and a corner or edge midpoint of
// one within eps of a triangle of the other?
bool Touch(const Instance& a, const Instance& b, double eps) {
  for (int j = 0; j < 3; ++j) {
    if (a.lo[j] > b.hi[j] + eps || b.lo[j] > a.hi[j] + eps) return false;
  }
  auto near = [&](const Instance& x, const Instance& y) {
    for (const auto& t : x.triangles) {
      for (int k = 0; k < 3; ++k) {
        for (const Vec3& p : {t[static_cast<size_t>(k)], (t[static_cast<size_t>(k)] + t[static_cast<size_t>((k + 1) % 3)]) * 0.5}) {
          for (const auto& u : y.triangles) {
            if (geo::Length(p - geo::ClosestOnTriangle(p, u[0], u[1], u[2])) <= eps) return true;
          }
        }
      }
    }
    return false;
  };
  return near(a, b) || near(b, a);
}

// `--scope` semantics: a box, or a recorded lot stretched to box.x by box.z.
bool DeriveOn(const ir::Program& p, const Vec3& box, DeriveResult& out) {
  StartShape s = ScopeStart(p, box);
  out = Derive(p, {s}, {});
  return out.ok();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> models(argv + 1, argv + argc);
  if (models.empty()) {
    fs::path dir = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes";
    if (!fs::exists(dir)) {
      fmt::print("skipped: ../shared/data not found\n");
      return 0;
    }
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      if (ext == ".obj" || ext == ".glb" || ext == ".off") models.push_back(e.path().string());
    }
    std::sort(models.begin(), models.end());
  }
  fs::path tmp = fs::temp_directory_path() / fmt::format("resize_bench_{}", ::getpid());
  fmt::print("{:<34} {:>7} {:>7} {:>7}  {:>8} {:>8} {:>7}  {}\n", "model", "width", "height", "depth", "touching", "kept",
             "share", "pairs left out (patterns that grew)");
  size_t all_pairs = 0, all_kept = 0, box_ok = 0;
  for (const std::string& path : models) {
    extract::Extraction e;
    std::string error;
    fs::path out = tmp / fs::path(path).stem();
    const extract::ExtractOptions options;
    if (!extract::Extract(path, out.string(), options, e, error)) {
      fmt::print("{:<34} extract failed: {}\n", fs::path(path).filename().string(), error);
      continue;
    }
    DiagnosticEngine diags;
    Compilation c = CompileFile((out / (extract::GrammarStem(path) + ".sg")).string(), diags);
    if (!c.program) continue;
    // The recorded start: a box, or a massing grammar's lot (its extent
    // along its first edge and across it).
    const std::optional<Vec3> sc = RecordedScope(*c.program);
    if (!sc) continue;
    DeriveResult a, b;
    if (!DeriveOn(*c.program, *sc, a) || !DeriveOn(*c.program, {1.5 * sc->x, sc->y, sc->z}, b)) {
      fmt::print("{:<34} derive failed\n", fs::path(path).filename().string());
      continue;
    }
    std::vector<Instance> ia = Instances(a.mesh), ib = Instances(b.mesh);
    Vec3 alo{1e300, 1e300, 1e300}, ahi{-1e300, -1e300, -1e300}, blo = alo, bhi = ahi;
    for (const Instance& i : ia) {
      for (int j = 0; j < 3; ++j) alo[j] = std::min(alo[j], i.lo[j]), ahi[j] = std::max(ahi[j], i.hi[j]);
    }
    for (const Instance& i : ib) {
      for (int j = 0; j < 3; ++j) blo[j] = std::min(blo[j], i.lo[j]), bhi[j] = std::max(bhi[j], i.hi[j]);
    }
    double w = (bhi.x - blo.x) / std::max(ahi.x - alo.x, 1e-12);
    double h = (bhi.y - blo.y) / std::max(ahi.y - alo.y, 1e-12);
    double d = (bhi.z - blo.z) / std::max(ahi.z - alo.z, 1e-12);
    box_ok += std::fabs(w - 1.5) <= 0.03 && h <= 1.0001 && d <= 1.0001;
    // Correspondence by (rule, ordinal) among rules with as many instances in both.
    std::map<std::string, std::vector<size_t>> by_a, by_b;
    for (size_t i = 0; i < ia.size(); ++i) by_a[ia[i].rule].push_back(i);
    for (size_t i = 0; i < ib.size(); ++i) by_b[ib[i].rule].push_back(i);
    std::vector<int64_t> match(ia.size(), -1);
    for (const auto& [rule, list] : by_a) {
      if (by_b[rule].size() != list.size()) continue;
      for (size_t k = 0; k < list.size(); ++k) match[list[k]] = static_cast<int64_t>(by_b[rule][k]);
    }
    const double eps = 1e-3 * geo::Length(ahi - alo);
    size_t pairs = 0, kept = 0, left_out = 0;
    for (size_t i = 0; i < ia.size(); ++i) {
      for (size_t j = i + 1; j < ia.size(); ++j) {
        if (!Touch(ia[i], ia[j], eps)) continue;
        if (match[i] < 0 || match[j] < 0) {
          ++left_out;
          continue;
        }
        ++pairs;
        bool still = Touch(ib[static_cast<size_t>(match[i])], ib[static_cast<size_t>(match[j])], 1.5 * eps);
        kept += still;
        if (!still && std::getenv("RESIZE_BENCH_VERBOSE")) fmt::print("  lost {} - {}\n", ia[i].rule, ia[j].rule);
      }
    }
    all_pairs += pairs;
    all_kept += kept;
    fmt::print("{:<34} {:>7.3f} {:>7.3f} {:>7.3f}  {:>8} {:>8} {:>6.1f}%  {}\n", fs::path(path).filename().string(), w, h, d,
               pairs, kept, pairs ? 100.0 * kept / pairs : 100.0, left_out);
    std::fflush(stdout);
  }
  fmt::print("boxes 1.5 times as wide (2 %) and no higher or deeper: {} of {}; contacts kept: {} of {} ({:.1f}%)\n", box_ok,
             models.size(), all_kept, all_pairs, all_pairs ? 100.0 * all_kept / all_pairs : 100.0);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return 0;
}
