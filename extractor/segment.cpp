#include "extractor/segment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <set>
#include <unordered_map>

#include "extractor/verify.h"
#include "runtime/geometry/polygons.h"
#include "runtime/mesh/texture.h"

namespace sg::extract {

using geo::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Solids whose corners lie this close (of the diagonal: a float's rounding in
// a derived or exported mesh) meet; welded farther, they are joined.
constexpr double kMeetNoise = 1e-6;

struct CellKey {
  uint32_t part;
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return part == o.part && x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    uint64_t h = k.part * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(k.x) * 0xC2B2AE3D27D4EB4Full + (h << 6);
    h ^= static_cast<uint64_t>(k.y) * 0x165667B19E3779F9ull + (h >> 3);
    h ^= static_cast<uint64_t>(k.z) * 0x27D4EB2F165667C5ull + (h << 11);
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

// Welded vertex id of each triangle corner: vertices of one file part closer
// than `cell` to each other are one vertex (transitively: a chain of close
// vertices is one vertex); with `cell` 0, only equal positions are. Returns a
// position index per welded id; `exact` says, per welded id, whether all the
// vertices welded into it lie within `noise` of its position (one position
// but for rounding).
std::vector<uint32_t> Weld(const Model& m, double cell, std::vector<std::array<uint32_t, 3>>& tris, double noise = 0,
                           std::vector<char>* exact = nullptr) {
  // Distinct (part, position index) pairs first.
  std::unordered_map<uint64_t, uint32_t> by_index;
  std::vector<std::pair<uint32_t, uint32_t>> vertex;  // (part, position index) per distinct vertex
  tris.resize(m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    uint32_t part = m.triangle_part[t];
    for (int k = 0; k < 3; ++k) {
      uint32_t v = m.triangles[t][k];
      auto [it, fresh] = by_index.emplace((static_cast<uint64_t>(part) << 32) | v, static_cast<uint32_t>(vertex.size()));
      if (fresh) vertex.push_back({part, v});
      tris[t][k] = it->second;
    }
  }
  // Vertices of a part in one grid cell of size `cell` (or at one position);
  // each is united with those within `cell` in the 27 cells around it.
  auto key_of = [&](uint32_t i) {
    const Vec3& p = m.positions[vertex[i].second];
    CellKey c{vertex[i].first, 0, 0, 0};
    if (cell > 0) {
      c.x = static_cast<int64_t>(std::floor(p.x / cell));
      c.y = static_cast<int64_t>(std::floor(p.y / cell));
      c.z = static_cast<int64_t>(std::floor(p.z / cell));
    } else {
      std::memcpy(&c.x, &p.x, 8);
      std::memcpy(&c.y, &p.y, 8);
      std::memcpy(&c.z, &p.z, 8);
    }
    return c;
  };
  UnionFind uf(vertex.size());
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> grid;
  for (uint32_t i = 0; i < vertex.size(); ++i) {
    CellKey c = key_of(i);
    if (cell > 0) {
      const Vec3& p = m.positions[vertex[i].second];
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = grid.find(CellKey{c.part, c.x + dx, c.y + dy, c.z + dz});
            if (it == grid.end()) continue;
            for (uint32_t j : it->second) {
              if (geo::Length(m.positions[vertex[j].second] - p) <= cell) uf.Unite(i, j);
            }
          }
        }
      }
    } else {
      auto it = grid.find(c);
      if (it != grid.end()) uf.Unite(i, it->second.front());
    }
    grid[c].push_back(i);
  }
  // Compact the roots into ids 0..n-1.
  std::vector<uint32_t> id(vertex.size(), UINT32_MAX), rep;
  for (uint32_t i = 0; i < vertex.size(); ++i) {
    uint32_t r = uf.Find(i);
    if (id[r] == UINT32_MAX) {
      id[r] = static_cast<uint32_t>(rep.size());
      rep.push_back(vertex[r].second);
    }
    id[i] = id[r];
  }
  for (auto& t : tris) {
    for (uint32_t& v : t) v = id[v];
  }
  if (exact != nullptr) {
    exact->assign(rep.size(), 1);
    for (uint32_t i = 0; i < vertex.size(); ++i) {
      const Vec3& p = m.positions[vertex[i].second];
      const Vec3& q = m.positions[rep[id[i]]];
      if (geo::Length(p - q) > noise) (*exact)[id[i]] = 0;
    }
  }
  return rep;
}

Vec3 TriNormal(const Model& m, uint32_t t, double* area = nullptr) {
  const auto& tri = m.triangles[t];
  Vec3 n = geo::Cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
  double l = geo::Length(n);
  if (area) *area = 0.5 * l;
  return l > 0 ? n * (1.0 / l) : Vec3{0, 1, 0};
}

uint64_t EdgeKey(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | b;
}

// Around an edge that more than two triangles share (closed solids meeting
// along it), which triangles bound one solid: sorted by their angle round the
// edge, each triangle whose outward normal faces back along the turn opens a
// solid's wedge and the next one closes it. Returns the pairs, or nothing
// when the triangles do not alternate so (a soup whose windings disagree):
// then the edge joins them all, as a shared vertex does.
std::vector<std::pair<uint32_t, uint32_t>> SolidPairs(const Model& m, const std::vector<uint32_t>& rep,
                                                      const std::vector<std::array<uint32_t, 3>>& welded, uint32_t a,
                                                      uint32_t b, const std::vector<uint32_t>& tris) {
  const Vec3 pa = m.positions[rep[a]];
  const Vec3 d = geo::Normalized(m.positions[rep[b]] - pa);
  const Vec3 u = geo::Normalized(std::fabs(d.x) < 0.9 ? geo::Cross(d, Vec3{1, 0, 0}) : geo::Cross(d, Vec3{0, 1, 0}));
  const Vec3 w = geo::Cross(d, u);
  struct Side {
    long long angle;  // in steps of 1e-7 rad
    bool closes;
    uint32_t tri;
  };
  std::vector<Side> sides;
  for (uint32_t t : tris) {
    const auto& v = welded[t];
    const uint32_t c = v[0] != a && v[0] != b ? v[0] : v[1] != a && v[1] != b ? v[1] : v[2];
    Vec3 r = m.positions[rep[c]] - pa;
    r = r - d * geo::Dot(r, d);
    const Vec3 n =
        geo::Cross(m.positions[rep[v[1]]] - m.positions[rep[v[0]]], m.positions[rep[v[2]]] - m.positions[rep[v[0]]]);
    const double turn = geo::Dot(n, geo::Cross(d, r));
    if (geo::Length(r) <= 0 || std::fabs(turn) <= 1e-12 * geo::Length(n) * geo::Length(r)) return {};
    // In [0, 2 pi) steps, so that atan2's -pi and pi (a signed zero) are one.
    double angle = std::atan2(geo::Dot(r, w), geo::Dot(r, u));
    if (angle < 0) angle += 2 * kPi;
    long long step = std::llround(angle * 1e7);
    if (step >= std::llround(2 * kPi * 1e7)) step = 0;
    sides.push_back({step, turn > 0, t});
  }
  // At one angle (faces of two solids laid on each other), closers first.
  std::sort(sides.begin(), sides.end(),
            [](const Side& x, const Side& y) { return x.angle != y.angle ? x.angle < y.angle : x.closes > y.closes; });
  const size_t n = sides.size();
  if (n % 2 != 0) return {};
  const size_t first = sides[0].closes ? 1 : 0;
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (size_t k = 0; k < n; k += 2) {
    const Side& open = sides[(first + k) % n];
    const Side& close = sides[(first + k + 1) % n];
    if (open.closes || !close.closes) return {};
    pairs.push_back({open.tri, close.tri});
  }
  return pairs;
}

using EdgeTriangles = std::unordered_map<uint64_t, std::vector<uint32_t>>;
using Joins = std::unordered_map<uint64_t, std::vector<std::pair<uint32_t, uint32_t>>>;

// Which triangles each junction edge (more than two triangles, both ends
// where solids meet within kMeetNoise) joins: the pairs of one solid, or all
// of them where SolidPairs finds none. Marks the edges' ends in `junction`.
Joins JunctionJoins(const Model& m, const std::vector<uint32_t>& rep, const std::vector<char>& exact,
                    const std::vector<std::array<uint32_t, 3>>& welded, const EdgeTriangles& edge_tris,
                    std::vector<char>& junction) {
  std::vector<uint64_t> keys;
  for (const auto& [key, tris] : edge_tris) {
    if (tris.size() > 2 && exact[key >> 32] && exact[key & 0xffffffffu]) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());
  Joins joins;
  for (uint64_t key : keys) {
    const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key & 0xffffffffu);
    junction[a] = junction[b] = 1;
    const std::vector<uint32_t>& tris = edge_tris.at(key);
    std::vector<std::pair<uint32_t, uint32_t>> pairs = SolidPairs(m, rep, welded, a, b, tris);
    if (pairs.empty()) {
      for (size_t j = 1; j < tris.size(); ++j) pairs.push_back({tris[0], tris[j]});
    }
    joins[key] = std::move(pairs);
  }
  return joins;
}

// The corners (3 t + k) round junction vertex v get one new id per fan of
// triangles joined across its edges (all of an edge's triangles, or the
// pairs `joins` keeps), numbered from next_id on.
void SplitFans(uint32_t v, const std::vector<uint32_t>& corners, const std::vector<std::array<uint32_t, 3>>& welded,
               const EdgeTriangles& edge_tris, const Joins& joins, std::vector<uint32_t>& corner, uint32_t& next_id) {
  std::unordered_map<uint32_t, uint32_t> index_of_tri;
  for (uint32_t i = 0; i < corners.size(); ++i) index_of_tri[corners[i] / 3] = i;
  UnionFind fans(corners.size());
  std::set<uint32_t> ends;
  for (uint32_t c : corners) {
    const auto& w = welded[c / 3];
    const int k = static_cast<int>(c % 3);
    ends.insert(w[(k + 1) % 3]);
    ends.insert(w[(k + 2) % 3]);
  }
  ends.erase(v);
  for (uint32_t other : ends) {
    const uint64_t key = EdgeKey(v, other);
    auto j = joins.find(key);
    if (j == joins.end()) {
      const std::vector<uint32_t>& tris = edge_tris.at(key);
      for (size_t q = 1; q < tris.size(); ++q) fans.Unite(index_of_tri[tris[0]], index_of_tri[tris[q]]);
    } else {
      for (const auto& [x, y] : j->second) fans.Unite(index_of_tri[x], index_of_tri[y]);
    }
  }
  std::unordered_map<uint32_t, uint32_t> fan_id;
  for (uint32_t i = 0; i < corners.size(); ++i) {
    auto [it, fresh] = fan_id.emplace(fans.Find(i), next_id);
    if (fresh) ++next_id;
    corner[corners[i]] = it->second;
  }
}

// The connected parts of the welded triangles. Triangles join across shared
// vertices (so a mesh with T-junctions, whose faces meet at corners but not
// along whole edges, stays one part), except where closed solids meet: at
// either end of an edge that more than two triangles share (two boxes set
// corner to corner, as ledges at a building's corner are, or side by side,
// as neighbouring fins are), the triangles round the vertex join only across
// edges, and across that edge only those that bound one solid (SolidPairs),
// so each solid is a part of its own. Only where the solids meet (within
// kMeetNoise): vertices that welding joined across a gap (`exact` false)
// join all, as the weld asked.
std::vector<std::vector<uint32_t>> ConnectedParts(const Model& m, const std::vector<uint32_t>& rep,
                                                  const std::vector<char>& exact,
                                                  const std::vector<std::array<uint32_t, 3>>& welded) {
  EdgeTriangles edge_tris;
  uint32_t vertices = 0;
  for (uint32_t t = 0; t < welded.size(); ++t) {
    const auto& w = welded[t];
    for (int k = 0; k < 3; ++k) {
      vertices = std::max(vertices, w[k] + 1);
      if (w[k] != w[(k + 1) % 3]) edge_tris[EdgeKey(w[k], w[(k + 1) % 3])].push_back(t);
    }
  }
  std::vector<char> junction(vertices, 0);
  const Joins joins = JunctionJoins(m, rep, exact, welded, edge_tris, junction);
  // Each triangle corner's id: its welded vertex, or at a junction vertex,
  // its fan's (SplitFans).
  std::vector<uint32_t> corner(3 * welded.size());
  std::unordered_map<uint32_t, std::vector<uint32_t>> at_junction;  // vertex -> corners
  for (uint32_t t = 0; t < welded.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      corner[3 * t + k] = welded[t][k];
      if (junction[welded[t][k]]) at_junction[welded[t][k]].push_back(3 * t + k);
    }
  }
  std::vector<uint32_t> order;
  for (const auto& entry : at_junction) order.push_back(entry.first);
  std::sort(order.begin(), order.end());
  uint32_t next_id = vertices;
  for (uint32_t v : order) SplitFans(v, at_junction[v], welded, edge_tris, joins, corner, next_id);
  UnionFind uf(next_id);
  for (uint32_t t = 0; t < welded.size(); ++t) {
    uf.Unite(corner[3 * t], corner[3 * t + 1]);
    uf.Unite(corner[3 * t + 1], corner[3 * t + 2]);
  }
  std::unordered_map<uint32_t, uint32_t> part_of_root;
  std::vector<std::vector<uint32_t>> parts;
  for (uint32_t t = 0; t < welded.size(); ++t) {
    const uint32_t r = uf.Find(corner[3 * t]);
    auto [it, fresh] = part_of_root.emplace(r, static_cast<uint32_t>(parts.size()));
    if (fresh) parts.emplace_back();
    parts[it->second].push_back(t);
  }
  return parts;
}

// Region growing on one connected part: seeds in order of decreasing area,
// neighbours across edges join while their normal is within `max_angle` of
// the region's mean normal; regions smaller than `min_area` then merge into
// the neighbour they share the longest border with.
std::vector<std::vector<uint32_t>> GrowRegions(const Model& m, const std::vector<std::array<uint32_t, 3>>& welded,
                                               const std::vector<uint32_t>& tris, double max_angle,
                                               double min_area) {
  std::unordered_map<uint64_t, std::vector<uint32_t>> edges;
  edges.reserve(tris.size() * 3);
  for (uint32_t i = 0; i < tris.size(); ++i) {
    const auto& w = welded[tris[i]];
    for (int k = 0; k < 3; ++k) edges[EdgeKey(w[k], w[(k + 1) % 3])].push_back(i);
  }
  std::vector<Vec3> normal(tris.size());
  std::vector<double> area(tris.size());
  for (uint32_t i = 0; i < tris.size(); ++i) normal[i] = TriNormal(m, tris[i], &area[i]);
  std::vector<uint32_t> order(tris.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return area[a] > area[b]; });
  const double cos_max = std::cos(max_angle * kDeg);
  std::vector<int> region(tris.size(), -1);
  std::vector<double> region_area;
  std::vector<uint32_t> queue;
  for (uint32_t seed : order) {
    if (region[seed] >= 0) continue;
    int r = static_cast<int>(region_area.size());
    region_area.push_back(0);
    Vec3 sum = normal[seed] * area[seed];
    Vec3 mean = normal[seed];
    region[seed] = r;
    region_area[r] = area[seed];
    queue.assign(1, seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      const auto& w = welded[tris[queue[q]]];
      for (int k = 0; k < 3; ++k) {
        for (uint32_t nb : edges[EdgeKey(w[k], w[(k + 1) % 3])]) {
          if (region[nb] >= 0 || geo::Dot(normal[nb], mean) < cos_max) continue;
          region[nb] = r;
          region_area[r] += area[nb];
          sum += normal[nb] * area[nb];
          mean = geo::Normalized(sum);
          queue.push_back(nb);
        }
      }
    }
  }
  // Merge small regions, smallest first.
  UnionFind uf(region_area.size());
  std::vector<std::vector<uint32_t>> members(region_area.size());
  for (uint32_t i = 0; i < tris.size(); ++i) members[static_cast<size_t>(region[i])].push_back(i);
  std::vector<uint32_t> rorder(region_area.size());
  std::iota(rorder.begin(), rorder.end(), 0u);
  std::stable_sort(rorder.begin(), rorder.end(), [&](uint32_t a, uint32_t b) { return region_area[a] < region_area[b]; });
  std::vector<double> merged_area = region_area;
  for (uint32_t r : rorder) {
    uint32_t root = uf.Find(r);
    if (merged_area[root] >= min_area) continue;
    std::unordered_map<uint32_t, double> border;
    for (uint32_t i : members[root]) {
      const auto& w = welded[tris[i]];
      for (int k = 0; k < 3; ++k) {
        for (uint32_t nb : edges[EdgeKey(w[k], w[(k + 1) % 3])]) {
          uint32_t other = uf.Find(static_cast<uint32_t>(region[nb]));
          if (other == root) continue;
          border[other] += geo::Length(m.positions[m.triangles[tris[i]][k]] - m.positions[m.triangles[tris[i]][(k + 1) % 3]]);
        }
      }
    }
    if (border.empty()) continue;
    uint32_t best = 0;
    double best_len = -1;
    for (const auto& [other, len] : border) {
      if (len > best_len || (len == best_len && other < best)) {
        best = other;
        best_len = len;
      }
    }
    uf.Unite(root, best);
    uint32_t nr = uf.Find(root);
    uint32_t gone = nr == root ? best : root;
    merged_area[nr] = merged_area[root] + merged_area[best];
    members[nr].insert(members[nr].end(), members[gone].begin(), members[gone].end());
    members[gone].clear();
  }
  std::vector<std::vector<uint32_t>> out;
  for (size_t r = 0; r < members.size(); ++r) {
    if (uf.Find(static_cast<uint32_t>(r)) != r || members[r].empty()) continue;
    std::vector<uint32_t> ts;
    for (uint32_t i : members[r]) ts.push_back(tris[i]);
    std::sort(ts.begin(), ts.end());
    out.push_back(std::move(ts));
  }
  return out;
}

}  // namespace

double WrapDegrees(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg <= -180) deg += 360;
  if (deg > 180) deg -= 360;
  if (std::fabs(deg) < 1e-9) deg = 0;
  return deg;
}

PlaceKey OrderKey(const Component& c, double size, double quantum) {
  auto q = [&](double v) { return static_cast<long long>(std::llround(v / quantum)); };
  Vec3 mid = (c.box.min + c.box.max) * 0.5;
  return {-q(size), q(mid.x), q(mid.y), q(mid.z), ((std::llround(c.frame.yaw * 10) % 3600) + 3600) % 3600};
}

void Frame::SetYaw(double degrees) {
  yaw = degrees;
  cos_yaw = std::cos(yaw * kDeg);
  sin_yaw = std::sin(yaw * kDeg);
}

Vec3 Frame::Axis(int k) const {
  if (k == 0) return {cos_yaw, 0, -sin_yaw};
  if (k == 1) return {0, 1, 0};
  return {sin_yaw, 0, cos_yaw};
}
Vec3 Frame::ToLocal(const Vec3& w) const {
  Vec3 d = w - origin;
  return {geo::Dot(d, Axis(0)), d.y, geo::Dot(d, Axis(2))};
}
Vec3 Frame::ToWorld(const Vec3& l) const { return origin + Axis(0) * l.x + Axis(1) * l.y + Axis(2) * l.z; }

Frame FitFrame(const Model& m, const std::vector<uint32_t>& verts, double yaw) {
  Frame f;
  f.SetYaw(WrapDegrees(yaw));
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (uint32_t v : verts) {
    Vec3 l = f.ToLocal(m.positions[v]);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], l[k]);
      hi[k] = std::max(hi[k], l[k]);
    }
  }
  f.size = hi - lo;
  f.origin = f.ToWorld(lo);
  return f;
}

using ColorSums = std::array<std::array<double, 4>, Descriptor::kColorCells>;  // r, g, b, weight

// Adds a triangle's colour to the grid cells of its part's box: 36 points of
// a barycentric grid (p: its corners about the box centre, size: the box),
// each a 36th of its area, coloured by the material and its texture there.
static void CellColors(const Model& m, uint32_t t, double area, const Vec3 p[3], const Vec3& size, ColorSums& sums) {
  const uint32_t k = t < m.triangle_material.size() ? m.triangle_material[t] : UINT32_MAX;
  const bool textured = k < m.textures.size() && m.textures[k] && t < m.triangle_uv.size();
  constexpr int kSteps = 8;
  constexpr double kShare = 1.0 / (kSteps * (kSteps + 1) / 2);
  constexpr int g = Descriptor::kColorGrid;
  ForEachTrianglePoint(kSteps, [&](double wb, double wc) {
    const Vec3 q = p[0] * (1 - wb - wc) + p[1] * wb + p[2] * wc;
    const std::array<float, 3> col =
        textured ? MaterialColorAt(m.materials[k], m.textures[k].get(), m.triangle_uv[t], wb, wc) : m.triangle_color[t];
    size_t cell = 0;
    for (int a = 2; a >= 0; --a) {
      const double u = size[a] > 0 ? (q[a] + 0.5 * size[a]) / size[a] : 0.5;
      cell = cell * g + static_cast<size_t>(std::clamp(static_cast<int>(u * g), 0, g - 1));
    }
    for (size_t c = 0; c < 3; ++c) sums[cell][c] += area * kShare * col[c];
    sums[cell][3] += area * kShare;
  });
}

void Describe(const Model& m, Component& c, const std::vector<uint32_t>& welded_of_corner) {
  // Vertices of the component.
  std::vector<uint32_t> verts;
  for (uint32_t t : c.triangles) {
    for (uint32_t v : m.triangles[t]) verts.push_back(v);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  c.box = geo::Bounds();
  for (uint32_t v : verts) c.box.Add(m.positions[v]);
  // Yaw of the minimum-area footprint rectangle; ties prefer the world axes.
  std::vector<geo::Vec2> pts;
  pts.reserve(verts.size());
  for (uint32_t v : verts) pts.push_back({m.positions[v].x, m.positions[v].z});
  const std::vector<geo::Vec2> hull = geo::ConvexHull(pts);
  double best_yaw = 0, best_area = 1e300;
  double scale = std::max(1e-12, geo::Length(c.box.max - c.box.min));
  auto rect_area = [&](double yaw) {
    double cs = std::cos(yaw * kDeg), sn = std::sin(yaw * kDeg);
    double lo0 = 1e300, hi0 = -1e300, lo2 = 1e300, hi2 = -1e300;
    for (const auto& p : hull) {
      double u = p.x * cs - p.y * sn, w = p.x * sn + p.y * cs;
      lo0 = std::min(lo0, u);
      hi0 = std::max(hi0, u);
      lo2 = std::min(lo2, w);
      hi2 = std::max(hi2, w);
    }
    return (hi0 - lo0) * (hi2 - lo2);
  };
  if (hull.size() >= 2) {
    best_area = rect_area(0);
    for (size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      double dx = b.x - a.x, dz = b.y - a.y;
      if (std::hypot(dx, dz) < 1e-9 * scale) continue;
      double yaw = std::atan2(-dz, dx) / kDeg;
      yaw = std::fmod(yaw + 360.0, 90.0);
      double area = rect_area(yaw);
      if (area < best_area * (1 - 1e-4) - 1e-12 * scale * scale) {
        best_area = area;
        best_yaw = yaw;
      }
    }
  }
  // Candidate frames: the rectangle's four turns. Prefer x along the longer
  // side, then z towards the mean normal (a panel faces +z), then towards the
  // centroid, so that congruent parts get congruent frames.
  double area_total = 0;
  Vec3 normal_sum, centroid_sum;
  for (uint32_t t : c.triangles) {
    double a = 0;
    Vec3 n = TriNormal(m, t, &a);
    area_total += a;
    normal_sum += n * a;
    const auto& tri = m.triangles[t];
    centroid_sum += (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) * (a / 3.0);
  }
  Vec3 centroid = area_total > 0 ? centroid_sum * (1.0 / area_total) : (c.box.min + c.box.max) * 0.5;
  Vec3 mean_normal = area_total > 0 ? normal_sum * (1.0 / area_total) : Vec3{};
  auto frame_for = [&](double yaw) { return FitFrame(m, verts, yaw); };
  // Sizes equal within what coordinates stored as floats can tell apart
  // (a part 0.37 wide at x = 30 may read 0.370001).
  Frame f = frame_for(best_yaw);
  double same = 1e-4 * std::max(f.size.x, f.size.z) + 1e-6 * m.diagonal;
  if (f.size.z > f.size.x + same) f = frame_for(best_yaw + 90);
  const bool square = std::fabs(f.size.x - f.size.z) <= same;
  // Which way z (and x) points, by cues that do not depend on placement or
  // triangulation and flip sign with a half turn: +1, -1, or 0 (undecided).
  auto orient = [&](const Frame& fr, int axis) {
    Vec3 mid = fr.ToWorld(fr.size * 0.5);
    double cov = 0, skew = 0;
    for (uint32_t t : c.triangles) {
      double a = 0;
      TriNormal(m, t, &a);
      const auto& tri = m.triangles[t];
      Vec3 q = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) * (1.0 / 3.0) - mid;
      double l = geo::Dot(q, fr.Axis(axis));
      cov += a * l * q.y;
      skew += a * l * l * l;
    }
    double A = std::max(area_total, 1e-300);
    double e = std::max(fr.size[axis], 1e-12), ey = std::max(fr.size.y, 1e-12);
    double cues[] = {geo::Dot(mean_normal, fr.Axis(axis)) / 0.05, cov / (A * e * ey) / 1e-3,
                     skew / (A * e * e * e) / 1e-3, geo::Dot(centroid - mid, fr.Axis(axis)) / (1e-4 * scale)};
    for (double cue : cues) {
      if (std::fabs(cue) > 1) return cue > 0 ? 1 : -1;
    }
    return 0;
  };
  if (square) {
    // A square footprint: any quarter turn is a candidate. Take the first
    // whose z and x cues both point forward, else whose z cue does.
    int chosen = -1, fallback = -1;
    for (int k = 0; k < 4 && chosen < 0; ++k) {
      Frame cand = frame_for(best_yaw + 90.0 * k);
      int oz = orient(cand, 2), ox = orient(cand, 0);
      if (oz >= 0 && ox >= 0 && (oz > 0 || ox > 0)) chosen = k;
      if (fallback < 0 && oz > 0) fallback = k;
    }
    int k = chosen >= 0 ? chosen : (fallback >= 0 ? fallback : 0);
    f = frame_for(best_yaw + 90.0 * k);
  }
  if (!square) {
    // Half turns: z forward by its cues, else x forward.
    int oz = orient(f, 2);
    int ox = oz == 0 ? orient(f, 0) : 0;
    if (oz < 0 || (oz == 0 && ox < 0)) f = frame_for(f.yaw + 180);
  }
  c.frame = f;
  // Descriptor in the frame.
  Descriptor& d = c.desc;
  d = Descriptor();
  d.extent = f.size;
  d.area = area_total;
  double emax = std::max({f.size.x, f.size.y, f.size.z, 1e-12});
  Vec3 mid = f.size * 0.5;
  Vec3 mom;
  double handed = 0;
  Vec3 color;
  ColorSums cells{};
  for (uint32_t t : c.triangles) {
    double a = 0;
    Vec3 n = TriNormal(m, t, &a);
    const auto& tri = m.triangles[t];
    Vec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = f.ToLocal(m.positions[tri[k]]) - mid;
    for (int k = 0; k < 3; ++k) {
      double s = p[0][k] * p[0][k] + p[1][k] * p[1][k] + p[2][k] * p[2][k] + p[0][k] * p[1][k] + p[1][k] * p[2][k] +
                 p[2][k] * p[0][k];
      mom[k] += a * s / 6.0;
    }
    // ∫ x y z dA over the triangle, exactly (a cubic: Strang and Fix's
    // four-point rule).
    auto xyz = [](const Vec3& q) { return q.x * q.y * q.z; };
    double cubic = -27.0 / 48.0 * xyz((p[0] + p[1] + p[2]) * (1.0 / 3.0));
    for (int k = 0; k < 3; ++k) cubic += 25.0 / 48.0 * xyz(p[k] * 0.6 + p[(k + 1) % 3] * 0.2 + p[(k + 2) % 3] * 0.2);
    handed += a * cubic;
    if (t < m.triangle_color.size()) {
      for (int k = 0; k < 3; ++k) color[k] += a * m.triangle_color[t][k];
      CellColors(m, t, a, p, f.size, cells);
    }
    Vec3 ln{geo::Dot(n, f.Axis(0)), n.y, geo::Dot(n, f.Axis(2))};
    for (int k = 0; k < 3; ++k) d.normals[static_cast<size_t>(2 * k + (ln[k] < 0 ? 1 : 0))] += a * ln[k] * ln[k];
  }
  if (area_total > 0) {
    for (int k = 0; k < 3; ++k) d.moment[k] = mom[k] / area_total / (emax * emax);
    if (!m.triangle_color.empty()) {
      for (int k = 0; k < 3; ++k) d.color[static_cast<size_t>(k)] = static_cast<float>(color[k] / area_total);
      for (size_t o = 0; o < Descriptor::kColorCells; ++o) {
        if (!(cells[o][3] > 0)) continue;
        d.cell_weight[o] = static_cast<float>(cells[o][3] / area_total);
        for (size_t k = 0; k < 3; ++k) d.cell_color[o][k] = static_cast<float>(cells[o][k] / cells[o][3]);
      }
    }
    // Handedness: ∫ xyz flips sign in a mirror image and keeps it under the
    // frame's half turns; a quarter turn flips it too, so it means nothing
    // when the footprint is square, nor when the part is flat.
    double emin = std::min({f.size.x, f.size.y, f.size.z});
    if (!square && emin > 1e-3 * emax) d.handedness = handed / area_total / (f.size.x * f.size.y * f.size.z);
    for (double& h : d.normals) h /= area_total;
  }
  // Topology on the welded vertices: Euler characteristic and boundary loops.
  std::unordered_map<uint64_t, int> edge_use;
  std::vector<uint32_t> wv;
  for (uint32_t t : c.triangles) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = welded_of_corner[3 * t + k], b = welded_of_corner[3 * t + (k + 1) % 3];
      ++edge_use[EdgeKey(a, b)];
      wv.push_back(a);
    }
  }
  std::sort(wv.begin(), wv.end());
  wv.erase(std::unique(wv.begin(), wv.end()), wv.end());
  d.euler = static_cast<int>(wv.size()) - static_cast<int>(edge_use.size()) + static_cast<int>(c.triangles.size());
  std::unordered_map<uint32_t, uint32_t> bindex;
  std::vector<std::pair<uint32_t, uint32_t>> bedges;
  for (const auto& [key, n] : edge_use) {
    if (n != 1) continue;
    uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key & 0xffffffffu);
    bedges.push_back({a, b});
    bindex.emplace(a, static_cast<uint32_t>(bindex.size()));
    bindex.emplace(b, static_cast<uint32_t>(bindex.size()));
  }
  UnionFind uf(bindex.size());
  for (const auto& [a, b] : bedges) uf.Unite(bindex[a], bindex[b]);
  int loops = 0;
  for (uint32_t i = 0; i < bindex.size(); ++i) loops += uf.Find(i) == i ? 1 : 0;
  d.boundary_loops = loops;
}

double ColorDistance(const Descriptor& a, const Descriptor& b) {
  double d = DeltaE(a.color, b.color);
  for (size_t o = 0; o < Descriptor::kColorCells; ++o) {
    // Cells with a sliver of surface (below 0.5 % of it) say little.
    if (a.cell_weight[o] > 0.005f && b.cell_weight[o] > 0.005f) d = std::max(d, DeltaE(a.cell_color[o], b.cell_color[o]));
  }
  return d;
}

double GeometricDistance(const Descriptor& a, const Descriptor& b) {
  double s = std::max({a.extent.x, a.extent.y, a.extent.z, b.extent.x, b.extent.y, b.extent.z, 1e-12});
  double d = 0;
  // Each extent relative to itself (a fin 0.25 wide is not one 0.37 wide,
  // however tall both are), flat ones against a twentieth of the largest.
  for (int k = 0; k < 3; ++k) {
    d = std::max(d, std::fabs(a.extent[k] - b.extent[k]) / std::max({a.extent[k], b.extent[k], 0.05 * s}));
  }
  d = std::max(d, std::fabs(a.area - b.area) / std::max({a.area, b.area, 1e-300}));
  for (int k = 0; k < 3; ++k) d = std::max(d, 12.0 * std::fabs(a.moment[k] - b.moment[k]));
  double h = 0;
  for (size_t k = 0; k < 6; ++k) h += std::fabs(a.normals[k] - b.normals[k]);
  d = std::max(d, 0.5 * h);
  // Mirror images (a left and a right hand): opposite handedness, each beyond
  // noise, counts as far as it is large (a box with one corner raised by its
  // height is 0.0036 each way, 0.15 apart), so that a looser geo still joins
  // noisy copies of a symmetric part whose noise goes either way.
  if (a.handedness * b.handedness < 0 && std::min(std::fabs(a.handedness), std::fabs(b.handedness)) > kHanded) {
    d = std::max(d, 20.0 * (std::fabs(a.handedness) + std::fabs(b.handedness)));
  }
  return d;
}

double TopologicalDistance(const Descriptor& a, const Descriptor& b) {
  double diff = std::abs(a.euler - b.euler) + std::abs(a.boundary_loops - b.boundary_loops);
  double mag = 0.5 * (std::abs(a.euler) + std::abs(b.euler) + a.boundary_loops + b.boundary_loops);
  return diff / std::max(1.0, mag);
}

Segmentation Segment(const Model& m, const Params& params) {
  Segmentation out;
  std::vector<std::array<uint32_t, 3>> welded;
  std::vector<char> exact;
  const std::vector<uint32_t> rep =
      Weld(m, params[ParamId::Weld] * m.diagonal, welded, kMeetNoise * m.diagonal, &exact);
  std::vector<uint32_t> corner(3 * welded.size());
  for (size_t t = 0; t < welded.size(); ++t) {
    for (int k = 0; k < 3; ++k) corner[3 * t + k] = welded[t][k];
  }
  std::vector<std::vector<uint32_t>> parts = ConnectedParts(m, rep, exact, welded);
  out.connected_parts = parts.size();
  const double grow_diag = params[ParamId::Num] * m.diagonal;
  const double min_area = params[ParamId::Den] * m.area;
  for (std::vector<uint32_t>& tris : parts) {
    geo::Bounds b;
    for (uint32_t t : tris) {
      for (uint32_t v : m.triangles[t]) b.Add(m.positions[v]);
    }
    if (geo::Length(b.max - b.min) >= grow_diag && tris.size() > 1) {
      ++out.grown_parts;
      for (std::vector<uint32_t>& region : GrowRegions(m, welded, tris, params[ParamId::Dir], min_area)) {
        Component c;
        c.triangles = std::move(region);
        c.grown = true;
        out.components.push_back(std::move(c));
      }
    } else {
      Component c;
      c.triangles = std::move(tris);
      out.components.push_back(std::move(c));
    }
  }
  for (Component& c : out.components) {
    Describe(m, c, corner);
    std::unordered_map<uint32_t, size_t> votes;
    for (uint32_t t : c.triangles) ++votes[m.triangle_part[t]];
    size_t best = 0;
    for (const auto& [p, n] : votes) {
      if (n > best || (n == best && p < c.main_part)) {
        best = n;
        c.main_part = p;
      }
    }
  }
  // Larger components first (by the square root of the area, a length), so
  // that each label's leader is its largest member; in an order that does not
  // depend on the file's (OrderKey).
  {
    const double quantum = std::max(kOrderStep * m.diagonal, 1e-12);
    std::vector<std::pair<PlaceKey, size_t>> keyed;
    for (size_t i = 0; i < out.components.size(); ++i) {
      const Component& c = out.components[i];
      keyed.push_back({OrderKey(c, std::sqrt(std::max(c.desc.area, 0.0)), quantum), i});
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<Component> sorted;
    sorted.reserve(out.components.size());
    for (const auto& [key, i] : keyed) sorted.push_back(std::move(out.components[i]));
    out.components = std::move(sorted);
  }
  std::vector<size_t> leaders;
  for (size_t i = 0; i < out.components.size(); ++i) {
    Component& c = out.components[i];
    double best = 1e300;
    int label = -1;
    for (size_t l = 0; l < leaders.size(); ++l) {
      const Descriptor& d = out.components[leaders[l]].desc;
      if (TopologicalDistance(c.desc, d) > params[ParamId::Top]) continue;
      if (params[ParamId::Col] < 100 && ColorDistance(c.desc, d) > params[ParamId::Col]) continue;
      double g = GeometricDistance(c.desc, d);
      if (g <= params[ParamId::Geo] && g < best) {
        best = g;
        label = static_cast<int>(l);
      }
    }
    if (label < 0) {
      label = static_cast<int>(leaders.size());
      leaders.push_back(i);
    }
    c.label = label;
  }
  out.labels = static_cast<int>(leaders.size());
  VerifyLabels(m, welded, out, params);
  return out;
}

}  // namespace sg::extract
