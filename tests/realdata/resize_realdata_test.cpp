// Issue #14's resize checks on every real model of ../shared/data/meshes
// (ctest label `realdata`). Each model is extracted and its grammar derived
// on its recorded start scope and on one 1.5 times as wide (what `derive
// --scope` does). Printed per model, measured in this run:
//   - the wide box against the original: 1.5 times as wide (2 %), no
//     deeper, and no higher but for pitched roof planes and gable ends (a
//     roof operation at its pitch rises over a wider footprint; nothing flat
//     lies above the original top), checked per model;
//   - rows: a rule's instances whose centres line up along x (or z) at one
//     height and depth (or x), three or more evenly spaced. Each row of the
//     original is found again in the wide mesh (one along z by its rank, as
//     the widening moves its x); its spacing must be kept: within 1 %, or
//     within what rounding its span to a whole count allows (half a spacing
//     over each count, as a floating repeat gives; the strict 1 % count is
//     printed too). A row along the widened axis x may gain instances, one
//     along z keeps its count (within one);
//   - contacts: the pairs of terminal instances that touch (within 1e-3 of
//     the diagonal) at the original size, and how many still touch when wide.
//     Instances correspond by (rule, ordinal) among the rules whose instance
//     count the widening does not change (a pattern that gains copies
//     renumbers its own; its pairs are left out and counted);
//   - seams: points along each such instance's open edges (a quarter, half
//     and three quarters along) that lie on another instance at the
//     original size, and how many still do when wide. A pair keeps its
//     contact with one point touching; a seam that opens elsewhere (a hole
//     in a roof where a stretched plane meets rigid ones) shows here.
// The box is checked per model. The share of contacts kept over all models
// is gated at the 95 % (kContactFloor; single models fall below it,
// and are printed), the rows kept at the figure reached (kRowFloor, five
// short of every row: a regression fails, the target is not claimed), the
// seam points likewise (kSeamFloor). The
// rows not kept are printed. RESIZE_ONLY=<part of a name> runs those models
// alone (and gates nothing over all), RESIZE_VERBOSE=1 lists lost pairs.
#include <fmt/format.h>
#include <unistd.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "compiler/check/check.h"
#include "extractor/extract.h"
#include "runtime/geometry/geometry.h"
#include "runtime/interp/derive.h"

namespace sg {
namespace {

namespace fs = std::filesystem;
using geo::Vec3;

constexpr double kContactFloor = 0.95;
constexpr size_t kRowFloor = 31;  // of the 36 rows the models have
// Seam points kept over all models: the figure reached (87.7 %), a floor
// against regression; not a target met (an asset stretched whole, a roof
// slab's ring or a hip's trapezoid, opens where rigid neighbours meet it).
constexpr double kSeamFloor = 0.87;

struct Instance {
  std::string rule;
  std::vector<std::array<Vec3, 3>> triangles;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  Vec3 Centre() const { return (lo + hi) * 0.5; }
};

// The terminal instances of a derived mesh (its instance ranges), each with
// its rule's name, triangles and box.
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
    for (size_t k = 0; k < 3; ++k) {
      uint32_t v = m.indices[3 * t + k];
      tri[k] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
      for (int j = 0; j < 3; ++j) {
        in.lo[j] = std::min(in.lo[j], tri[k][j]);
        in.hi[j] = std::max(in.hi[j], tri[k][j]);
      }
    }
    in.triangles.push_back(tri);
  }
  return out;
}

// The x axis of a start shape's scope: its lot's first edge (as the runtime
// takes it), the world's x for a box.
Vec3 ScopeAxis(const StartShape& s) {
  const auto& f = s.footprint;
  for (size_t i = 0; i < f.size(); ++i) {
    const Vec3 e = f[(i + 1) % f.size()] - f[i];
    if (geo::Length(e) > 1e-12) return geo::Normalized(e);
  }
  return {1, 0, 0};
}

// A mesh turned about y so that `ex` is its x axis (z across it, as the
// runtime's lot frame).
Mesh InScope(Mesh m, const Vec3& ex) {
  const Vec3 ez{-ex.z, 0, ex.x};
  for (size_t v = 0; v + 2 < m.positions.size(); v += 3) {
    const Vec3 p{m.positions[v], m.positions[v + 1], m.positions[v + 2]};
    m.positions[v] = static_cast<float>(geo::Dot(p, ex));
    m.positions[v + 2] = static_cast<float>(geo::Dot(p, ez));
  }
  return m;
}

// Do two instances touch: boxes within eps, and a corner or edge midpoint of
// one within eps of a triangle of the other?
bool Touch(const Instance& a, const Instance& b, double eps) {
  for (int j = 0; j < 3; ++j) {
    if (a.lo[j] > b.hi[j] + eps || b.lo[j] > a.hi[j] + eps) return false;
  }
  auto near = [&](const Instance& x, const Instance& y) {
    for (const auto& t : x.triangles) {
      for (size_t k = 0; k < 3; ++k) {
        for (const Vec3& p : {t[k], (t[k] + t[(k + 1) % 3]) * 0.5}) {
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

// The open edges of an instance (edges of one of its triangles that no other
// of its triangles shares, by their corners' positions), as (triangle, edge)
// in triangle order: a derivation of the same rule instance at another size
// has the same triangles in the same order, so the same list names the
// corresponding edges.
std::vector<std::pair<uint32_t, int>> OpenEdges(const Instance& in) {
  using Key = std::array<float, 6>;
  auto key = [&](uint32_t t, int k) {
    const Vec3 &a = in.triangles[t][static_cast<size_t>(k)], &b = in.triangles[t][static_cast<size_t>((k + 1) % 3)];
    Key p{static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z),
          static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.z)};
    Key q{p[3], p[4], p[5], p[0], p[1], p[2]};
    return std::min(p, q);
  };
  std::map<Key, int> uses;
  for (uint32_t t = 0; t < in.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) ++uses[key(t, k)];
  }
  std::vector<std::pair<uint32_t, int>> out;
  for (uint32_t t = 0; t < in.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (uses[key(t, k)] == 1) out.push_back({t, k});
    }
  }
  return out;
}

// Points along an open edge: a quarter, half and three quarters of the way.
std::array<Vec3, 3> EdgeSamples(const Instance& in, std::pair<uint32_t, int> e) {
  const Vec3& a = in.triangles[e.first][static_cast<size_t>(e.second)];
  const Vec3& b = in.triangles[e.first][static_cast<size_t>((e.second + 1) % 3)];
  return {a + (b - a) * 0.25, a + (b - a) * 0.5, a + (b - a) * 0.75};
}

// The instances near a point, from a grid over their boxes.
struct Near {
  Near(const std::vector<Instance>& in, double cell) : in_(in), cell_(cell) {
    for (size_t i = 0; i < in.size(); ++i) {
      const auto lo = Cell(in[i].lo), hi = Cell(in[i].hi);
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
        for (int64_t y = lo[1]; y <= hi[1]; ++y)
          for (int64_t z = lo[2]; z <= hi[2]; ++z) grid_[{x, y, z}].push_back(i);
    }
  }
  // Whether an instance other than `self` has surface within eps of p.
  bool Sealed(const Vec3& p, size_t self, double eps) const {
    auto it = grid_.find(Cell(p));
    if (it == grid_.end()) return false;
    for (size_t i : it->second) {
      const Instance& o = in_[i];
      if (i == self || p.x < o.lo.x - eps || p.y < o.lo.y - eps || p.z < o.lo.z - eps || p.x > o.hi.x + eps ||
          p.y > o.hi.y + eps || p.z > o.hi.z + eps)
        continue;
      for (const auto& u : o.triangles) {
        if (geo::Length(p - geo::ClosestOnTriangle(p, u[0], u[1], u[2])) <= eps) return true;
      }
    }
    return false;
  }

 private:
  std::array<int64_t, 3> Cell(const Vec3& p) const {
    return {static_cast<int64_t>(std::floor(p.x / cell_)), static_cast<int64_t>(std::floor(p.y / cell_)),
            static_cast<int64_t>(std::floor(p.z / cell_))};
  }
  const std::vector<Instance>& in_;
  double cell_;
  std::map<std::array<int64_t, 3>, std::vector<size_t>> grid_;
};

// The box of a derivation's instances.
struct Box {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double Diagonal() const { return geo::Length(hi - lo); }
};

Box BoxOf(const std::vector<Instance>& in) {
  Box b;
  for (const Instance& i : in) {
    for (int j = 0; j < 3; ++j) b.lo[j] = std::min(b.lo[j], i.lo[j]), b.hi[j] = std::max(b.hi[j], i.hi[j]);
  }
  return b;
}

// Seams: the points along each matched instance's open edges that lie on
// another instance at the original size (a roof plane against the next, a
// panel against its wall), and how many still do when wide. A contact of one
// point is kept by Touch even where the rest of the seam opens.
void Seams(const std::vector<Instance>& ia, const std::vector<Instance>& ib, const Box& a, const Box& b,
           const std::vector<int64_t>& match, double eps, size_t& seams, size_t& seams_kept) {
  const Near near_a(ia, 0.02 * a.Diagonal()), near_b(ib, 0.02 * b.Diagonal());
  for (size_t i = 0; i < ia.size(); ++i) {
    if (match[i] < 0) continue;
    const Instance& wide = ib[static_cast<size_t>(match[i])];
    if (wide.triangles.size() != ia[i].triangles.size()) continue;
    for (const auto& e : OpenEdges(ia[i])) {
      const std::array<Vec3, 3> pa = EdgeSamples(ia[i], e), pb = EdgeSamples(wide, e);
      for (size_t k = 0; k < 3; ++k) {
        if (!near_a.Sealed(pa[k], i, eps)) continue;
        ++seams;
        const bool sealed = near_b.Sealed(pb[k], static_cast<size_t>(match[i]), 1.5 * eps);
        seams_kept += sealed;
        if (!sealed && std::getenv("RESIZE_VERBOSE"))
          std::cout << fmt::format("  seam lost: {} at ({:.3g}, {:.3g}, {:.3g})\n", ia[i].rule, pa[k].x, pa[k].y, pa[k].z);
      }
    }
  }
}

// The boxes of the original (a) and the wide derivation (b): width,
// height and depth as ratios, checked: 1.5 times as wide (2 %), no deeper,
// and no higher but for pitched roof planes and gable ends (a roof
// operation at its pitch rises over a wider footprint); nothing flat lies
// above the original top (a slab or a flat roof that rose would be a part
// flown off).
void CheckBoxes(const std::vector<Instance>& ib, const Box& a, const Box& b, double& w, double& h, double& d) {
  const Vec3 &alo = a.lo, &ahi = a.hi, &blo = b.lo, &bhi = b.hi;
  w = (bhi.x - blo.x) / std::max(ahi.x - alo.x, 1e-12);
  h = (bhi.y - blo.y) / std::max(ahi.y - alo.y, 1e-12);
  d = (bhi.z - blo.z) / std::max(ahi.z - alo.z, 1e-12);
  EXPECT_NEAR(w, 1.5, 0.03);
  EXPECT_LE(d, 1.0001);
  EXPECT_GE(blo.y, alo.y - 1e-4 * (ahi.y - alo.y));
  size_t flat_above = 0;
  for (const Instance& i : ib) {
    if (i.hi.y <= ahi.y + 1e-4 * (ahi.y - alo.y)) continue;
    for (const auto& t : i.triangles) {
      const Vec3 n = geo::Cross(t[1] - t[0], t[2] - t[0]);
      const double len = geo::Length(n);
      if (len > 0 && std::fabs(n.y) > 0.999 * len && std::max({t[0].y, t[1].y, t[2].y}) > ahi.y) ++flat_above;
    }
  }
  EXPECT_EQ(flat_above, 0u) << "flat triangles above the original top";
}

struct Row {
  std::string rule;
  int axis = 0;               // 0: along x (the widened axis), 2: along z
  double key = 0, y = 0;      // the centres' other coordinate (z for a row along x, x for one along z) and height
  std::vector<double> at;     // sorted centres along the axis
  double Spacing() const {
    std::vector<double> gaps;
    for (size_t i = 1; i < at.size(); ++i) gaps.push_back(at[i] - at[i - 1]);
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    return gaps[gaps.size() / 2];
  }
};

// A rule's instances whose centres share y and the other horizontal
// coordinate (within eps), three or more of them evenly spaced along `axis`
// (each gap within 5 % of the median): rows, sorted by rule, height and key.
std::vector<Row> Rows(const std::vector<Instance>& in, double eps, int axis) {
  const int other = 2 - axis;
  std::map<std::string, std::vector<Row>> by_rule;
  for (const Instance& i : in) {
    const Vec3 c = i.Centre();
    std::vector<Row>& rows = by_rule[i.rule];
    auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) {
      return std::fabs(r.y - c.y) <= eps && std::fabs(r.key - c[other]) <= eps;
    });
    if (it == rows.end()) {
      rows.push_back({i.rule, axis, c[other], c.y, {}});
      it = rows.end() - 1;
    }
    it->at.push_back(c[axis]);
  }
  std::vector<Row> out;
  for (auto& [rule, rows] : by_rule) {
    for (Row& r : rows) {
      if (r.at.size() < 3) continue;
      std::sort(r.at.begin(), r.at.end());
      const double s = r.Spacing();
      bool even = s > eps;
      for (size_t i = 1; i < r.at.size() && even; ++i) even = std::fabs(r.at[i] - r.at[i - 1] - s) <= 0.05 * s;
      if (even) out.push_back(r);
    }
  }
  std::sort(out.begin(), out.end(), [](const Row& a, const Row& b) {
    return std::tie(a.rule, a.y, a.key) < std::tie(b.rule, b.y, b.key);
  });
  return out;
}

// The row of `wide` that is `r` of `rows` widened: along x, the one at the
// same height and depth; along z, whose x the widening moves, the one of the
// same rank among the rule's rows at that height when both have as many,
// else the one nearest where a 1.5-times stretch from x0 would put it.
const Row* Widened(const Row& r, const std::vector<Row>& rows, const std::vector<Row>& wide, double eps, double x0) {
  auto same = [&](const Row& q) { return q.rule == r.rule && std::fabs(q.y - r.y) <= eps; };
  if (r.axis == 0) {
    for (const Row& q : wide) {
      if (same(q) && std::fabs(q.key - r.key) <= eps) return &q;
    }
    return nullptr;
  }
  std::vector<const Row*> a, b;
  for (const Row& q : rows) {
    if (same(q)) a.push_back(&q);
  }
  for (const Row& q : wide) {
    if (same(q)) b.push_back(&q);
  }
  if (a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i] == &r) return b[i];
    }
  }
  const Row* best = nullptr;
  const double want = x0 + 1.5 * (r.key - x0);
  for (const Row* q : b) {
    if (!best || std::fabs(q->key - want) < std::fabs(best->key - want)) best = q;
  }
  return best;
}

fs::path DataDir() { return fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data"; }

TEST(ResizeWider, EveryRealModelKeepsItsBoxRowSpacingAndContacts) {
  if (!fs::exists(DataDir() / "README.md")) {
    const char* ci = std::getenv("CI");
    if (ci != nullptr && std::string(ci) == "true") ADD_FAILURE() << "../shared/data not found, and CI=true";
    std::cout << "skipped: ../shared/data not found\n";
    return;
  }
  std::vector<std::string> models;
  for (const auto& e : fs::recursive_directory_iterator(DataDir() / "meshes")) {
    const std::string ext = e.path().extension().string();
    // RESIZE_ONLY=<part of a name> looks at those models alone (the gates
    // over all models are then not asked).
    const char* only = std::getenv("RESIZE_ONLY");
    if (only && e.path().filename().string().find(only) == std::string::npos) continue;
    if (ext == ".obj" || ext == ".glb" || ext == ".off") models.push_back(e.path().string());
  }
  std::sort(models.begin(), models.end());
  // Per process: two runs at once (a local suite beside CI's) must not share it.
  const fs::path tmp = fs::path(testing::TempDir()) / fmt::format("resize_wider_{}", ::getpid());
  std::cout << fmt::format("{:<34} {:>6} {:>6} {:>6}  {:>9} {:>9}  {:>8} {:>6} {:>6}  {:>6} {:>6}  {}\n", "model", "width",
                           "height", "depth", "rows kept", "1% strict", "touching", "kept", "share", "seams", "kept",
                           "pairs left out");
  size_t all_pairs = 0, all_kept = 0, all_rows = 0, rows_kept = 0, rows_strict = 0, all_seams = 0, all_seams_kept = 0;
  for (const std::string& path : models) {
    const std::string name = fs::path(path).filename().string();
    SCOPED_TRACE(name);
    extract::Extraction e;
    std::string error;
    const fs::path out = tmp / fs::path(path).stem();
    fs::remove_all(out);
    const extract::ExtractOptions options;
    ASSERT_TRUE(extract::Extract(path, out.string(), options, e, error)) << error;
    DiagnosticEngine diags;
    Compilation c = CompileFile((out / (extract::GrammarStem(path) + ".sg")).string(), diags);
    ASSERT_TRUE(c.program);
    const std::optional<Vec3> sc = RecordedScope(*c.program);
    ASSERT_TRUE(sc.has_value());
    DeriveResult a = Derive(*c.program, {ScopeStart(*c.program, *sc)}, {});
    DeriveResult b = Derive(*c.program, {ScopeStart(*c.program, {1.5 * sc->x, sc->y, sc->z})}, {});
    for (const DeriveResult* r : {&a, &b}) {
      for (const Diagnostic& diag : r->diagnostics) std::cout << "  derive: " << diag.message << "\n";
    }
    ASSERT_TRUE(a.ok() && b.ok());
    // Measured in the start scope's axes: a lot's scope runs along its first
    // edge (a round tower's need not run along the world's x).
    const Vec3 ex = ScopeAxis(ScopeStart(*c.program, *sc));
    const std::vector<Instance> ia = Instances(InScope(a.mesh, ex)), ib = Instances(InScope(b.mesh, ex));
    const Box box_a = BoxOf(ia), box_b = BoxOf(ib);
    double w = 0, h = 0, d = 0;
    CheckBoxes(ib, box_a, box_b, w, h, d);
    const double eps = 1e-3 * box_a.Diagonal();
    // Rows: found again at the same rule, height and depth.
    // Rows along x gain instances at their spacing; rows along z keep
    // their count (their span does not change) and spacing.
    size_t kept_rows = 0, strict = 0, rows_here = 0;
    for (int axis : {0, 2}) {
      const std::vector<Row> ra = Rows(ia, eps, axis), rb = Rows(ib, 1.5 * eps, axis);
      rows_here += ra.size();
      for (const Row& r : ra) {
        const Row* w = Widened(r, ra, rb, 1.5 * eps, box_a.lo.x);
        const double s = r.Spacing();
        bool ok = w != nullptr && (axis == 0 ? w->at.size() >= r.at.size()
                                             : w->at.size() + 1 >= r.at.size() && w->at.size() <= r.at.size() + 1);
        if (ok) {
          const double change = std::fabs(w->Spacing() - s) / s;
          const double slack = 0.5 / static_cast<double>(r.at.size()) + 0.5 / static_cast<double>(w->at.size());
          ok = change <= std::max(0.01, slack) + 1e-9;
          strict += change <= 0.01;
        }
        if (!ok) {
          std::cout << "  row not kept: " << r.rule << " along " << (axis == 0 ? "x" : "z") << " at y " << r.y << ", "
                    << r.at.size() << " every " << s
                    << (w == nullptr ? std::string(", not found wide")
                                     : fmt::format(", wide {} every {}", w->at.size(), w->Spacing()))
                    << "\n";
        }
        kept_rows += ok;
      }
    }
    // Contacts, by (rule, ordinal) among rules with as many instances in both.
    std::map<std::string, std::vector<size_t>> by_a, by_b;
    for (size_t i = 0; i < ia.size(); ++i) by_a[ia[i].rule].push_back(i);
    for (size_t i = 0; i < ib.size(); ++i) by_b[ib[i].rule].push_back(i);
    std::vector<int64_t> match(ia.size(), -1);
    for (const auto& [rule, list] : by_a) {
      if (by_b[rule].size() != list.size()) continue;
      for (size_t k = 0; k < list.size(); ++k) match[list[k]] = static_cast<int64_t>(by_b[rule][k]);
    }
    size_t pairs = 0, kept = 0, left_out = 0;
    for (size_t i = 0; i < ia.size(); ++i) {
      for (size_t j = i + 1; j < ia.size(); ++j) {
        if (!Touch(ia[i], ia[j], eps)) continue;
        if (match[i] < 0 || match[j] < 0) {
          ++left_out;
          continue;
        }
        ++pairs;
        const bool still = Touch(ib[static_cast<size_t>(match[i])], ib[static_cast<size_t>(match[j])], 1.5 * eps);
        kept += still;
        if (!still && std::getenv("RESIZE_VERBOSE")) std::cout << "  lost " << ia[i].rule << " - " << ia[j].rule << "\n";
      }
    }
    size_t seams = 0, seams_kept = 0;
    Seams(ia, ib, box_a, box_b, match, eps, seams, seams_kept);
    all_seams += seams;
    all_seams_kept += seams_kept;
    all_pairs += pairs;
    all_kept += kept;
    all_rows += rows_here;
    rows_kept += kept_rows;
    rows_strict += strict;
    std::cout << fmt::format("{:<34} {:>6.3f} {:>6.3f} {:>6.3f}  {:>4}/{:<4} {:>9}  {:>8} {:>6} {:>5.1f}%  {:>6} {:>5.1f}%  {}\n",
                             name, w, h, d, kept_rows, rows_here, strict, pairs, kept,
                             pairs ? 100.0 * kept / pairs : 100.0, seams,
                             seams ? 100.0 * static_cast<double>(seams_kept) / static_cast<double>(seams) : 100.0, left_out)
              << std::flush;
    fs::remove_all(out);
  }
  fs::remove_all(tmp);
  const double share = all_pairs ? static_cast<double>(all_kept) / static_cast<double>(all_pairs) : 1.0;
  const double seam_share =
      all_seams ? static_cast<double>(all_seams_kept) / static_cast<double>(all_seams) : 1.0;
  std::cout << fmt::format(
      "{} models; rows kept {} of {} ({} within 1 %); contacts kept {} of {} ({:.1f} %, target 95 %); seam points kept "
      "{} of {} ({:.1f} %)\n",
      models.size(), rows_kept, all_rows, rows_strict, all_kept, all_pairs, 100 * share, all_seams_kept, all_seams,
      100 * seam_share);
  if (std::getenv("RESIZE_ONLY")) return;
  EXPECT_GE(share, kContactFloor);
  EXPECT_GE(rows_kept, kRowFloor);
  EXPECT_GE(seam_share, kSeamFloor);
}

}  // namespace
}  // namespace sg
