// Consensus models and planar hole closing (complete.h).
#include "extractor/points/complete.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include "runtime/geometry/polygons.h"
#include "runtime/points/point_index.h"

namespace sg::extract::points {
namespace {

struct Cell {
  double sum[3] = {0, 0, 0};
  double nsum[3] = {0, 0, 0};
  int count = 0;
  int members = 0;
  int last_member = -1;
};

uint64_t CellKey(const Point& p, double cell) {
  // Cells beyond 2^20 either way wrap (they share keys); the clamp keeps the
  // conversion defined for any coordinate.
  auto q = [&](float v) {
    double k = std::clamp(std::floor(double(v) / cell), -1e15, 1e15);
    return uint64_t(int64_t(k) + (1ll << 20)) & 0x1FFFFF;
  };
  return q(p[0]) << 42 | q(p[1]) << 21 | q(p[2]);
}

void AddPoint(PointCloud& out, const Point& p, const Point& n, int segment, int label, int how) {
  out.xyz.push_back(p);
  out.normal.push_back(n);
  out.attributes[0].values.push_back(segment);
  out.attributes[1].values.push_back(label);
  out.attributes[2].values.push_back(how);
}

// Consensus of one label: members aligned to the leader, merged on a grid.
size_t CompleteLabel(const PointCloud& in, const CloudSegmentation& seg, const std::vector<size_t>& members,
                     IcpCache* cache, PointCloud& out) {
  const double s = seg.spacing;
  const size_t leader = members[0];  // the label's leader, as labelling chose it
  std::vector<Point> lead;
  for (uint32_t i : seg.components[leader].points) lead.push_back(in.xyz[i]);
  std::vector<Rigid> to_leader(members.size());
  std::unordered_map<uint64_t, Cell> cells;
  for (size_t k = 0; k < members.size(); ++k) {
    const CloudComponent& c = seg.components[members[k]];
    std::vector<Point> pts;
    for (uint32_t i : c.points) pts.push_back(in.xyz[i]);
    if (k > 0) {
      Alignment a;
      uint64_t key = PairKey(ContentHash(pts), ContentHash(lead));
      if (!cache || !cache->Find(key, a)) {
        a = AlignComponents(pts, lead, s);
        if (cache) cache->Store(key, a);
      }
      to_leader[k] = a.transform;
    }
    // Rotation only, for normals.
    Rigid turn = to_leader[k];
    turn.t = {0, 0, 0};
    for (size_t j = 0; j < pts.size(); ++j) {
      Point p = to_leader[k].Apply(pts[j]);
      Point n = turn.Apply(seg.normals[c.points[j]]);
      Cell& cell = cells[CellKey(p, s)];
      for (int d = 0; d < 3; ++d) {
        cell.sum[d] += p[d];
        cell.nsum[d] += n[d];
      }
      ++cell.count;
      if (cell.last_member != int(k)) {
        cell.last_member = int(k);
        ++cell.members;
      }
    }
  }
  const int need = members.size() >= 3 ? 2 : 1;
  std::vector<Point> model, model_n;
  std::vector<std::pair<uint64_t, const Cell*>> kept;
  for (const auto& [key, cell] : cells)
    if (cell.members >= need) kept.push_back({key, &cell});
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [key, cell] : kept) {
    model.push_back({float(cell->sum[0] / cell->count), float(cell->sum[1] / cell->count),
                     float(cell->sum[2] / cell->count)});
    double l = std::sqrt(cell->nsum[0] * cell->nsum[0] + cell->nsum[1] * cell->nsum[1] + cell->nsum[2] * cell->nsum[2]);
    model_n.push_back(l > 0 ? Point{float(cell->nsum[0] / l), float(cell->nsum[1] / l), float(cell->nsum[2] / l)}
                            : Point{0, 0, 1});
  }
  // Place it on each member; add what the member lacks.
  size_t added = 0;
  for (size_t k = 0; k < members.size(); ++k) {
    const CloudComponent& c = seg.components[members[k]];
    std::vector<Point> own;
    for (uint32_t i : c.points) own.push_back(in.xyz[i]);
    sg::points::PointIndex index(own);
    Rigid back = to_leader[k].Inverse(), turn = back;
    turn.t = {0, 0, 0};
    for (size_t j = 0; j < model.size(); ++j) {
      Point p = back.Apply(model[j]);
      double d;
      index.Nearest(p, d);
      if (d <= 1.5 * s) continue;
      AddPoint(out, p, turn.Apply(model_n[j]), int(members[k]), c.label, 1);
      ++added;
    }
  }
  return added;
}

// An orthonormal basis (u, v) of a plane.
void PlaneBasis(const Plane& pl, std::array<double, 3>& u, std::array<double, 3>& v) {
  const auto& n = pl.normal;
  std::array<double, 3> a = std::abs(n[1]) < 0.9 ? std::array<double, 3>{0, 1, 0} : std::array<double, 3>{1, 0, 0};
  u = {a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2], a[0] * n[1] - a[1] * n[0]};
  double l = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (double& x : u) x /= l;
  v = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
}

// Dilation (erode = false: a cell is set when any cell of the square of
// radius r about it is) or erosion (when every one is, inside the grid), one
// axis at a time.
std::vector<uint8_t> Morph(const std::vector<uint8_t>& in, long nu, long nv, long r, bool erode) {
  std::vector<uint8_t> tmp(in.size()), out(in.size());
  auto pass = [&](const std::vector<uint8_t>& src, std::vector<uint8_t>& dst, bool rows) {
    long lines = rows ? nv : nu, len = rows ? nu : nv;
    std::vector<long> prefix(size_t(len) + 1);
    for (long l = 0; l < lines; ++l) {
      auto idx = [&](long k) { return size_t(rows ? l * nu + k : k * nu + l); };
      for (long k = 0; k < len; ++k) prefix[size_t(k) + 1] = prefix[size_t(k)] + src[idx(k)];
      for (long k = 0; k < len; ++k) {
        long lo = std::max(0L, k - r), hi = std::min(len - 1, k + r);
        long set = prefix[size_t(hi) + 1] - prefix[size_t(lo)];
        long outside = (2 * r + 1) - (hi - lo + 1);
        dst[idx(k)] = erode ? uint8_t(outside == 0 && set == 2 * r + 1) : uint8_t(set > 0);
      }
    }
  };
  pass(in, tmp, true);
  pass(tmp, out, false);
  return out;
}

// Closing on the grid padded by r empty cells on every side, so that it
// fills notches at the raster's edge but not a band along it.
std::vector<uint8_t> Close(const std::vector<uint8_t>& occ, long nu, long nv, long r) {
  if (r <= 0) return occ;
  const long pu = nu + 2 * r, pv = nv + 2 * r;
  std::vector<uint8_t> padded(size_t(pu * pv), 0);
  for (long b = 0; b < nv; ++b)
    for (long a = 0; a < nu; ++a) padded[size_t((b + r) * pu + a + r)] = occ[size_t(b * nu + a)];
  std::vector<uint8_t> closed = Morph(Morph(padded, pu, pv, r, false), pu, pv, r, true);
  std::vector<uint8_t> out(occ.size());
  for (long b = 0; b < nv; ++b)
    for (long a = 0; a < nu; ++a) out[size_t(b * nu + a)] = closed[size_t((b + r) * pu + a + r)];
  return out;
}

// A planar segment's raster in its plane: cells of `cell` over the box of
// its points in the basis (u, v); 0 empty, 1 occupied, 2 outside, 3 a hole, 4
// a notch closing fills.
struct PlaneRaster {
  std::array<double, 3> u{}, v{};
  double u0 = 0, v0 = 0, cell = 0;
  long nu = 0, nv = 0;
  std::vector<uint8_t> grid;
  std::vector<uint8_t> own;  // cells holding a point of the segment itself
  uint8_t& at(long a, long b) { return grid[size_t(b * nu + a)]; }
  std::pair<double, double> UV(const Point& p) const {
    return {p[0] * u[0] + p[1] * u[1] + p[2] * u[2], p[0] * v[0] + p[1] * v[1] + p[2] * v[2]};
  }
};

// Every point of the cloud near the plane and inside the segment's box
// occupies its cell; false when the raster is too small or too large.
bool Rasterise(const PointCloud& in, const CloudComponent& c, double cell, double band, PlaneRaster& r) {
  PlaneBasis(c.plane, r.u, r.v);
  double u1 = -INFINITY, v1 = -INFINITY;
  r.u0 = r.v0 = INFINITY;
  for (uint32_t i : c.points) {
    auto [a, b] = r.UV(in.xyz[i]);
    r.u0 = std::min(r.u0, a), u1 = std::max(u1, a), r.v0 = std::min(r.v0, b), v1 = std::max(v1, b);
  }
  r.cell = cell;
  r.nu = long((u1 - r.u0) / cell) + 1, r.nv = long((v1 - r.v0) / cell) + 1;
  if (r.nu < 3 || r.nv < 3 || r.nu * r.nv > 50'000'000) return false;
  r.grid.assign(size_t(r.nu * r.nv), 0);
  r.own.assign(r.grid.size(), 0);
  for (uint32_t i : c.points) {
    auto [a, b] = r.UV(in.xyz[i]);
    long ia = std::clamp(long((a - r.u0) / cell), 0L, r.nu - 1), ib = std::clamp(long((b - r.v0) / cell), 0L, r.nv - 1);
    r.own[size_t(ib * r.nu + ia)] = 1;
  }
  for (const Point& p : in.xyz) {
    if (std::abs(c.plane.Distance(p)) > band) continue;
    auto [a, b] = r.UV(p);
    long ia = long((a - r.u0) / cell), ib = long((b - r.v0) / cell);
    if (ia >= 0 && ib >= 0 && ia < r.nu && ib < r.nv) r.at(ia, ib) = 1;
  }
  return true;
}

// Flood fill of empty cells from (a, b) with `mark`; the cells reached.
std::vector<std::pair<long, long>> Flood(PlaneRaster& r, std::vector<std::pair<long, long>> stack, uint8_t mark) {
  std::vector<std::pair<long, long>> region;
  while (!stack.empty()) {
    auto [a, b] = stack.back();
    stack.pop_back();
    if (a < 0 || b < 0 || a >= r.nu || b >= r.nv || r.at(a, b) != 0) continue;
    r.at(a, b) = mark;
    region.push_back({a, b});
    stack.push_back({a + 1, b}), stack.push_back({a - 1, b}), stack.push_back({a, b + 1}), stack.push_back({a, b - 1});
  }
  return region;
}

// Empty cells outside the convex hull of the segment's own cells are
// outside (2): a hole at the segment's edge (a corner of two walls, where
// both lost points) is then bounded by the outline the rest of the edge
// gives. Row by row, the hull's span at the row's centre.
bool MarkOutsideHull(PlaneRaster& r) {
  std::vector<geo::Vec2> pts;
  for (long b = 0; b < r.nv; ++b)
    for (long a = 0; a < r.nu; ++a)
      if (r.own[size_t(b * r.nu + a)]) pts.push_back({double(a) + 0.5, double(b) + 0.5});
  if (pts.size() < 3) return false;  // no area: the border flood is all there is
  const std::vector<geo::Vec2> hull = geo::ConvexHull(pts);
  if (hull.size() < 3) return false;
  for (long b = 0; b < r.nv; ++b) {
    double y = double(b) + 0.5, lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < hull.size(); ++i) {
      const geo::Vec2& p = hull[i];
      const geo::Vec2& q = hull[(i + 1) % hull.size()];
      if ((p.y - y) * (q.y - y) > 0) continue;  // the edge does not reach the row
      if (p.y == q.y) {
        lo = std::min({lo, p.x, q.x}), hi = std::max({hi, p.x, q.x});
        continue;
      }
      double x = p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    for (long a = 0; a < r.nu; ++a) {
      double x = double(a) + 0.5;
      if ((x < lo - 0.5 || x > hi + 0.5) && r.at(a, b) == 0) r.at(a, b) = 2;
    }
  }
  return true;
}

// Marks the notches a closing by `radius` cells fills (4), the outside (2:
// empty cells the raster's border reaches, or with `hull` those outside the
// segment's convex hull) and the holes small enough to fill (3); returns the
// holes marked.
size_t MarkFills(PlaneRaster& r, long radius, double max_hole_share, bool hull) {
  std::vector<uint8_t> occ(r.grid.size());
  for (size_t k = 0; k < r.grid.size(); ++k) occ[k] = r.grid[k] == 1;
  std::vector<uint8_t> closed = Close(occ, r.nu, r.nv, radius);
  for (size_t k = 0; k < r.grid.size(); ++k)
    if (closed[k] && !occ[k]) r.grid[k] = 4;
  if (!hull || !MarkOutsideHull(r)) {
    std::vector<std::pair<long, long>> border;
    for (long a = 0; a < r.nu; ++a) border.push_back({a, 0}), border.push_back({a, r.nv - 1});
    for (long b = 0; b < r.nv; ++b) border.push_back({0, b}), border.push_back({r.nu - 1, b});
    Flood(r, border, 2);
  }
  const size_t occupied = size_t(std::count(occ.begin(), occ.end(), uint8_t(1)));
  size_t holes = 0;
  for (long b = 0; b < r.nv; ++b)
    for (long a = 0; a < r.nu; ++a) {
      if (r.at(a, b) != 0) continue;
      auto region = Flood(r, {{a, b}}, 3);
      if (region.size() >= 3 && double(region.size()) <= max_hole_share * double(occupied)) {
        ++holes;
        continue;
      }
      for (auto [x, y] : region) r.at(x, y) = 2;  // too large or too small: left as it is
    }
  return holes;
}

// Fills the holes a planar segment surrounds, and the notches at its edge
// that closing fills, at the segment's own density (its points over its
// occupied cells, at positions drawn from a hash of the cell, so results
// repeat); returns the points added.
size_t CloseHoles(const PointCloud& in, const CloudSegmentation& seg, size_t ci, const sg::points::PointIndex& all,
                  const CompletionOptions& options, double diagonal, PointCloud& out, size_t& holes) {
  const CloudComponent& c = seg.components[ci];
  // Cells of five spacings hold about five points of a scan (its median
  // spacing is about half the mean distance of uniform samples), so an empty
  // cell is a gap, not chance.
  const double s = seg.spacing;
  PlaneRaster r;
  if (!Rasterise(in, c, 5 * s, std::max(options.band * s, 3 * seg.noise), r)) return 0;
  const size_t occupied = size_t(std::count(r.grid.begin(), r.grid.end(), uint8_t(1)));
  holes += MarkFills(r, long(options.close_radius * diagonal / r.cell), options.max_hole_share, options.hull);
  const double per_cell = double(c.points.size()) / double(std::max<size_t>(1, occupied));
  const double d = -c.plane.d;
  const auto& n = c.plane.normal;
  size_t added = 0;
  for (long b = 0; b < r.nv; ++b)
    for (long a = 0; a < r.nu; ++a) {
      if (r.at(a, b) != 3 && r.at(a, b) != 4) continue;
      uint64_t h = uint64_t(a) * 0x9E3779B97F4A7C15ull ^ uint64_t(b) * 0xC2B2AE3D27D4EB4Full ^ uint64_t(ci);
      auto next = [&] {
        h ^= h >> 33;
        h *= 0xFF51AFD7ED558CCDull;
        h ^= h >> 33;
        return double(h >> 11) / 9007199254740992.0;
      };
      int k = int(per_cell);
      if (next() < per_cell - double(k)) ++k;
      for (int j = 0; j < k; ++j) {
        double pu = r.u0 + (double(a) + next()) * r.cell, pv = r.v0 + (double(b) + next()) * r.cell;
        Point p{float(pu * r.u[0] + pv * r.v[0] + d * n[0]), float(pu * r.u[1] + pv * r.v[1] + d * n[1]),
                float(pu * r.u[2] + pv * r.v[2] + d * n[2])};
        double dist;
        all.Nearest(p, dist);
        if (dist <= 0.75 * s) continue;
        AddPoint(out, p, Point{float(n[0]), float(n[1]), float(n[2])}, int(ci), c.label, 2);
        ++added;
      }
    }
  return added;
}

// The input's colours and other attributes, on every point: an input point
// keeps its own, an added point takes its nearest input point's. Attributes
// completion writes itself (segment, label, completed) are not carried.
void CarryOver(const PointCloud& input, PointCloud& out) {
  const size_t n = input.size(), total = out.size();
  std::vector<size_t> source(total);
  for (size_t i = 0; i < n; ++i) source[i] = i;
  if (total > n && (!input.color.empty() || !input.attributes.empty())) {
    sg::points::PointIndex index(input.xyz);
    for (size_t i = n; i < total; ++i) {
      double d;
      source[i] = size_t(std::max(0L, index.Nearest(out.xyz[i], d)));
    }
  }
  if (!input.color.empty()) {
    out.color.resize(total);
    for (size_t i = 0; i < total; ++i) out.color[i] = input.color[source[i]];
  }
  for (const auto& a : input.attributes) {
    if (a.name == "segment" || a.name == "label" || a.name == "completed") continue;
    PointCloud::Attribute copy{a.name, std::vector<double>(total)};
    for (size_t i = 0; i < total; ++i) copy.values[i] = a.values[source[i]];
    out.attributes.push_back(std::move(copy));
  }
}

}  // namespace

Completion Complete(const PointCloud& input, const CloudSegmentation& seg, const CompletionOptions& options,
                    IcpCache* cache) {
  auto t0 = std::chrono::steady_clock::now();
  Completion r;
  r.input_points = input.size();
  PointCloud& out = r.cloud;
  out.xyz = input.xyz;
  out.normal = seg.normals;
  out.color.clear();  // carried over at the end, when the added points are known
  out.attributes = {{"segment", {}}, {"label", {}}, {"completed", {}}};
  for (size_t i = 0; i < input.size(); ++i) {
    int c = seg.of_point[i];
    out.attributes[0].values.push_back(c);
    out.attributes[1].values.push_back(c >= 0 ? seg.components[size_t(c)].label : -1);
    out.attributes[2].values.push_back(0);
  }
  if (options.consensus) {
    std::map<int, std::vector<size_t>> by_label;
    for (size_t l = 0; l < seg.leaders.size(); ++l) by_label[int(l)].push_back(seg.leaders[l]);
    for (size_t c = 0; c < seg.components.size(); ++c)
      if (seg.components[c].label >= 0 && seg.leaders[size_t(seg.components[c].label)] != c)
        by_label[seg.components[c].label].push_back(c);
    for (const auto& [label, members] : by_label) {
      if (members.size() < 2 || label < 0) continue;
      ++r.consensus_labels;
      r.consensus_points += CompleteLabel(input, seg, members, cache, out);
    }
  }
  if (options.holes) {
    // Hole points keep away from the input's points and the consensus points.
    const double diagonal = sg::points::BoundsOf(input.xyz).Diagonal();
    sg::points::PointIndex all(out.xyz);
    for (size_t c = 0; c < seg.components.size(); ++c)
      if (seg.components[c].planar)
        r.hole_points += CloseHoles(input, seg, c, all, options, diagonal, out, r.holes_filled);
  }
  CarryOver(input, out);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace sg::extract::points
