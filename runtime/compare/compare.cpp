#include "runtime/compare/compare.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <memory>
#include <thread>
#include <unordered_map>

#include <fmt/format.h>

#include "runtime/geometry/geometry.h"
#include "runtime/mesh/texture.h"

namespace sg {

namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct Surface {
  std::vector<Triangle> triangles;
  std::vector<uint32_t> source;    // the mesh's index of each triangle
  std::vector<double> cumulative;  // areas, running sum
  double area = 0;
};

Surface SurfaceOf(const Mesh& m) {
  Surface s;
  size_t n = m.triangle_count();
  s.triangles.reserve(n);
  s.cumulative.reserve(n);
  for (size_t t = 0; t < n; ++t) {
    Point p[3];
    for (int k = 0; k < 3; ++k) {
      uint32_t v = m.indices[3 * t + k];
      p[k] = Point(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    }
    Triangle tri(p[0], p[1], p[2]);
    double a = std::sqrt(std::max(0.0, tri.squared_area()));
    if (!(a > 0) || !std::isfinite(a)) continue;  // degenerate: no surface, and CGAL wants none
    s.triangles.push_back(tri);
    s.source.push_back(static_cast<uint32_t>(t));
    s.area += a;
    s.cumulative.push_back(s.area);
  }
  return s;
}

uint64_t SplitMix(uint64_t& x) {
  uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double Uniform(uint64_t& state) { return static_cast<double>(SplitMix(state) >> 11) * (1.0 / 9007199254740992.0); }

struct Sample {
  Point p;
  K::Vector_3 normal;
  uint32_t triangle = 0;  // in the mesh
  // Barycentric weights of the triangle's second and third corners.
  float b = 0, c = 0;
};

// Area-weighted samples: sample i draws from its own stream (seed, i), so the
// set does not depend on how the work is split.
std::vector<Sample> SampleSurface(const Surface& s, uint64_t count, uint64_t seed) {
  std::vector<Sample> out(count);
  for (uint64_t i = 0; i < count; ++i) {
    uint64_t state = seed * 0x100000001B3ull ^ (i * 0x9E3779B97F4A7C15ull);
    double r = Uniform(state) * s.area;
    size_t t = static_cast<size_t>(std::lower_bound(s.cumulative.begin(), s.cumulative.end(), r) - s.cumulative.begin());
    if (t >= s.triangles.size()) t = s.triangles.size() - 1;
    const Triangle& tri = s.triangles[t];
    double u = Uniform(state), v = Uniform(state);
    double su = std::sqrt(u);
    double a = 1 - su, b = su * (1 - v), c = su * v;
    out[i].p = Point(a * tri[0].x() + b * tri[1].x() + c * tri[2].x(), a * tri[0].y() + b * tri[1].y() + c * tri[2].y(),
                     a * tri[0].z() + b * tri[1].z() + c * tri[2].z());
    K::Vector_3 n = CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]);
    out[i].normal = n / std::sqrt(n.squared_length());
    out[i].triangle = s.source[t];
    out[i].b = static_cast<float>(b);
    out[i].c = static_cast<float>(c);
  }
  return out;
}

int Threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// fn(lo, hi) on contiguous ranges of [0, n), one per thread (fewer for small n).
template <typename F>
void ParallelRanges(size_t n, int threads, F fn) {
  int t = std::max(1, std::min<int>(threads, static_cast<int>(n / 1024) + 1));
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w) {
    size_t lo = n * static_cast<size_t>(w) / static_cast<size_t>(t);
    size_t hi = n * static_cast<size_t>(w + 1) / static_cast<size_t>(t);
    if (lo < hi) pool.emplace_back([&fn, lo, hi] { fn(lo, hi); });
  }
  for (std::thread& th : pool) th.join();
}

// Samples in Morton order: neighbours in the list are neighbours in space,
// so each query starts from the previous one's answer (a hint within a few
// millimetres beats CGAL's k-d tree of vertices, and needs no tree).
std::vector<uint32_t> SpatialOrder(const std::vector<Sample>& samples) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const Sample& s : samples) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.p[k]);
      hi[k] = std::max(hi[k], s.p[k]);
    }
  }
  auto spread = [](uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  std::vector<std::pair<uint64_t, uint32_t>> keys(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      double t = hi[k] > lo[k] ? (samples[i].p[k] - lo[k]) / (hi[k] - lo[k]) : 0;
      code |= spread(static_cast<uint64_t>(t * 2097151.0)) << k;
    }
    keys[i] = {code, static_cast<uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint32_t> order(samples.size());
  for (size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  return order;
}

// Distances of the samples to the tree's surface (into `d`, per sample) and their statistics.
// With `nearest`, each sample's closest point on the tree's surface and the
// index of its triangle among the tree's.
struct Nearest {
  std::vector<Point> point;
  std::vector<uint32_t> triangle;
};

OneSided Distances(const std::vector<Sample>& samples, const Tree& tree, double tau, int threads, std::vector<double>& d,
                   Iterator first = {}, Nearest* nearest = nullptr) {
  d.assign(samples.size(), 0);
  if (nearest != nullptr) {
    nearest->point.assign(samples.size(), Point(0, 0, 0));
    nearest->triangle.assign(samples.size(), 0);
  }
  std::vector<double> cosines(samples.size());
  std::vector<uint32_t> order = SpatialOrder(samples);
  // Each thread takes a contiguous run of the order; the first query of a run
  // finds its own start (the result does not depend on hints).
  ParallelRanges(order.size(), threads, [&](size_t lo, size_t hi) {
    Tree::Point_and_primitive_id hint = tree.closest_point_and_primitive(samples[order[lo]].p);
    for (size_t j = lo; j < hi; ++j) {
      size_t i = order[j];
      hint = tree.closest_point_and_primitive(samples[i].p, hint);
      d[i] = std::sqrt(CGAL::squared_distance(samples[i].p, hint.first));
      if (nearest != nullptr) {
        nearest->point[i] = hint.first;
        nearest->triangle[i] = static_cast<uint32_t>(hint.second - first);
      }
      const Triangle& tri = *hint.second;
      K::Vector_3 n = CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]);
      cosines[i] = std::fabs(n * samples[i].normal) / std::sqrt(n.squared_length());
    }
  });
  OneSided o;
  double sum = 0, cos_sum = 0;
  size_t within = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    sum += d[i];
    cos_sum += cosines[i];
    within += d[i] <= tau ? 1 : 0;
  }
  o.mean = sum / static_cast<double>(d.size());
  o.normal = cos_sum / static_cast<double>(d.size());
  o.within = static_cast<double>(within) / static_cast<double>(d.size());
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  o.max = sorted.back();
  auto pct = [&](double q) {
    return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5))];
  };
  o.p95 = pct(0.95);
  o.p99 = pct(0.99);
  return o;
}

double Diagonal(const Mesh& m) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t t = 0; t < m.indices.size(); ++t) {
    uint32_t v = m.indices[t];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], static_cast<double>(m.positions[3 * v + k]));
      hi[k] = std::max(hi[k], static_cast<double>(m.positions[3 * v + k]));
    }
  }
  if (lo[0] > hi[0]) return 0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// Whether p is inside the closed surface of `tree`: the winding number
// along one ray, each crossing counted +1 where the surface faces along the
// ray (leaving the solid) and -1 where it faces against it. Overlapping
// closed parts each add one, so "at least 1" is inside their union. The
// direction is skewed so that rays from random points miss edges and
// vertices (with probability one).
bool Inside(const Tree& tree, const Point& p) {
  static const K::Vector_3 dir(0.8660254037844387, 0.3141592653589793, 0.2718281828459045);
  K::Ray_3 ray(p, dir);
  std::vector<Tree::Primitive_id> hits;
  tree.all_intersected_primitives(ray, std::back_inserter(hits));
  int winding = 0;
  for (const Tree::Primitive_id& id : hits) {
    const Triangle& t = *id;
    K::Vector_3 n = CGAL::cross_product(t[1] - t[0], t[2] - t[0]);
    winding += n * dir > 0 ? 1 : -1;
  }
  return winding >= 1;
}

// The `count` parts of `m` whose samples lie farthest from the other mesh.
std::vector<PartDeviation> WorstParts(const Mesh& m, const std::vector<Sample>& samples, const std::vector<double>& d,
                                      size_t count) {
  if (count == 0) return {};
  MeshParts parts = PartsOf(m);
  std::vector<PartDeviation> all(parts.names.size());
  std::vector<bool> sampled(parts.names.size(), false);
  std::vector<std::array<double, 6>> box(parts.names.size(), {1e300, 1e300, 1e300, -1e300, -1e300, -1e300});
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t p = parts.of_triangle[t];
    ++all[p].triangles;
    for (int k = 0; k < 3; ++k) {
      uint32_t v = m.indices[3 * t + static_cast<size_t>(k)];
      for (int j = 0; j < 3; ++j) {
        double x = m.positions[3 * v + static_cast<size_t>(j)];
        box[p][j] = std::min(box[p][j], x);
        box[p][3 + j] = std::max(box[p][3 + j], x);
      }
    }
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    uint32_t p = parts.of_triangle[samples[i].triangle];
    if (sampled[p] && d[i] <= all[p].distance) continue;
    sampled[p] = true;
    all[p].distance = d[i];
    all[p].where = {samples[i].p.x(), samples[i].p.y(), samples[i].p.z()};
  }
  std::vector<PartDeviation> out;
  for (size_t p = 0; p < all.size(); ++p) {
    if (!sampled[p]) continue;
    all[p].name = parts.names[p];
    for (int j = 0; j < 3; ++j) all[p].center[j] = 0.5 * (box[p][j] + box[p][3 + j]);
    out.push_back(std::move(all[p]));
  }
  // Farthest first; equal distances by name, so the list does not depend on threads.
  std::sort(out.begin(), out.end(), [](const PartDeviation& x, const PartDeviation& y) {
    return x.distance != y.distance ? x.distance > y.distance : x.name < y.name;
  });
  if (out.size() > count) out.resize(count);
  return out;
}

}  // namespace

MeshParts PartsOf(const Mesh& m) {
  MeshParts parts;
  parts.of_triangle.assign(m.triangle_count(), 0);
  std::vector<uint32_t> ordinal(m.symbols.size(), 0);
  auto name_of = [&](uint32_t group) {
    uint32_t symbol = group < m.groups.size() ? m.groups[group].symbol : 0;
    std::string name = symbol < m.symbols.size() ? m.symbols[symbol].name : "part";
    uint32_t k = symbol < ordinal.size() ? ordinal[symbol]++ : 0;
    return fmt::format("{}#{}", name.empty() ? "part" : name, k);
  };
  if (m.instance_starts.empty()) {
    // One part per group, numbered in the order groups first appear.
    std::vector<int64_t> part_of_group(m.groups.size() + 1, -1);
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      uint32_t g = t < m.triangle_group.size() ? m.triangle_group[t] : 0;
      size_t slot = std::min<size_t>(g, m.groups.size());
      if (part_of_group[slot] < 0) {
        part_of_group[slot] = static_cast<int64_t>(parts.names.size());
        parts.names.push_back(name_of(g));
      }
      parts.of_triangle[t] = static_cast<uint32_t>(part_of_group[slot]);
    }
    return parts;
  }
  // Instances: the one whose vertex range holds the triangle's first vertex.
  const BigVector<uint32_t>& starts = m.instance_starts;
  std::vector<int64_t> part_of_instance(starts.size() + 1, -1);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t v = m.indices[3 * t];
    size_t i = static_cast<size_t>(std::upper_bound(starts.begin(), starts.end(), v) - starts.begin());
    if (part_of_instance[i] < 0) {
      part_of_instance[i] = static_cast<int64_t>(parts.names.size());
      parts.names.push_back(name_of(t < m.triangle_group.size() ? m.triangle_group[t] : 0));
    }
    parts.of_triangle[t] = static_cast<uint32_t>(part_of_instance[i]);
  }
  return parts;
}

namespace {

// Directed edges per undirected edge, from vertex ids: the edges whose uses
// in one direction do not match those in the other, as (lo << 32 | hi) keys.
std::vector<uint64_t> OpenEdges(const Mesh& m, const std::vector<uint32_t>& id_of, size_t& edges) {
  std::vector<uint64_t> uses;  // key << 1 | (1 when used lo -> hi)
  uses.reserve(m.indices.size());
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t c[3];
    for (int k = 0; k < 3; ++k) c[k] = id_of[m.indices[3 * t + k]];
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;  // degenerate: bounds nothing
    for (int k = 0; k < 3; ++k) {
      uint32_t a = c[k], b = c[(k + 1) % 3];
      uint64_t key = a < b ? (static_cast<uint64_t>(a) << 32 | b) : (static_cast<uint64_t>(b) << 32 | a);
      uses.push_back(key << 1 | (a < b ? 1u : 0u));  // ids < 2^31: the shift keeps every bit
    }
  }
  std::sort(uses.begin(), uses.end());
  std::vector<uint64_t> open;
  edges = 0;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    long balance = 0;
    while (j < uses.size() && (uses[j] >> 1) == (uses[i] >> 1)) balance += (uses[j++] & 1) ? 1 : -1;
    ++edges;
    if (balance != 0) open.push_back(uses[i] >> 1);
    i = j;
  }
  return open;
}

}  // namespace

Closedness CheckClosed(const Mesh& m) {
  Closedness out;
  const size_t n = m.vertex_count();
  if (n == 0 || n >= (1u << 31)) return out;
  // Vertices equal by position are one (-0 and 0 too).
  auto pos = [&](size_t v, int k) {
    float x = m.positions[3 * v + static_cast<size_t>(k)];
    return x == 0 ? 0.0f : x;
  };
  std::vector<uint32_t> order(n);
  for (uint32_t v = 0; v < n; ++v) order[v] = v;
  auto less = [&](uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k) {
      if (pos(a, k) != pos(b, k)) return pos(a, k) < pos(b, k);
    }
    return false;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint32_t> id_of(n);
  uint32_t ids = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && less(order[i - 1], order[i])) ++ids;
    id_of[order[i]] = ids;
  }
  size_t edges = 0;
  std::vector<uint64_t> open = OpenEdges(m, id_of, edges);
  // Placed copies of one asset meet at positions that differ in the last
  // bits: when few edges are open, the vertices on them that lie within a
  // millionth of the diagonal of each other are one, and edges are counted
  // again. (Many open edges is an open surface or T-junctions, which no
  // tolerance closes.)
  if (!open.empty() && open.size() * 20 <= edges) {
    const double eps = std::max(1e-6 * Diagonal(m), 1e-12);
    std::vector<uint32_t> loose;  // ids on open edges
    for (uint64_t e : open) {
      loose.push_back(static_cast<uint32_t>(e >> 32));
      loose.push_back(static_cast<uint32_t>(e & 0xffffffffu));
    }
    std::sort(loose.begin(), loose.end());
    loose.erase(std::unique(loose.begin(), loose.end()), loose.end());
    std::vector<uint32_t> vertex_of(ids + 1);
    for (size_t v = 0; v < n; ++v) vertex_of[id_of[v]] = static_cast<uint32_t>(v);
    // Along x first, then the full distance: ids within eps become the smallest of them.
    std::sort(loose.begin(), loose.end(), [&](uint32_t a, uint32_t b) { return pos(vertex_of[a], 0) < pos(vertex_of[b], 0); });
    std::vector<uint32_t> merged(ids + 1);
    for (uint32_t i = 0; i <= ids; ++i) merged[i] = i;
    for (size_t i = 0; i < loose.size(); ++i) {
      for (size_t j = i + 1; j < loose.size(); ++j) {
        uint32_t a = vertex_of[loose[i]], b = vertex_of[loose[j]];
        if (pos(b, 0) - pos(a, 0) > eps) break;
        double d1 = pos(a, 1) - pos(b, 1), d2 = pos(a, 2) - pos(b, 2);
        if (d1 * d1 + d2 * d2 <= eps * eps) {
          uint32_t lo = std::min(merged[loose[i]], merged[loose[j]]);
          merged[loose[i]] = merged[loose[j]] = lo;
        }
      }
    }
    for (uint32_t& id : id_of) id = merged[id];
    open = OpenEdges(m, id_of, edges);
  }
  out.open_edges = open.size();
  out.closed = open.empty() && edges > 0;
  return out;
}

// The colour of a mesh at a point of one of its triangles (barycentric
// weights of the second and third corners): its material's base colour,
// times its texture at the interpolated texture coordinate.
std::array<float, 3> ColorAt(const Mesh& m, uint32_t t, double wb, double wc,
                             const std::vector<std::shared_ptr<const TextureImage>>& textures) {
  const uint32_t material = m.groups[m.triangle_group[t]].material;
  const MeshMaterial& mat = m.materials[material];
  const TextureImage* tex = textures[material].get();
  if (tex == nullptr) return mat.color;
  double u = 0, v = 0;
  const double w[3] = {1 - wb - wc, wb, wc};
  for (int k = 0; k < 3; ++k) {
    const uint32_t vi = m.indices[3 * static_cast<size_t>(t) + static_cast<size_t>(k)];
    u += w[k] * m.uvs[2 * static_cast<size_t>(vi)];
    v += w[k] * m.uvs[2 * static_cast<size_t>(vi) + 1];
  }
  return MaterialColorAt(mat, tex, u, v);
}

std::vector<std::shared_ptr<const TextureImage>> TexturesOf(const Mesh& m, TextureCache& cache) {
  std::vector<std::shared_ptr<const TextureImage>> out(m.materials.size());
  if (m.uvs.size() != 2 * m.vertex_count()) return out;
  for (size_t i = 0; i < m.materials.size(); ++i) out[i] = cache.Get(m.materials[i]);
  return out;
}

// How many of B's samples have A's colour at A's nearest point (ΔE within
// `max_delta_e`), and the mean and 95th percentile of ΔE.
// A's triangles by the way they face (the axis of the largest normal
// component, and its sign), each bucket in a tree of its own: a surface
// modelled as two layers (a slab's top and underside in one plane) is
// sampled on the layer that faces as the sample does.
struct FacingTrees {
  std::vector<Triangle> triangles[6];
  std::vector<uint32_t> index[6];  // into the surface's triangles
  std::unique_ptr<Tree> tree[6];
  static int Bucket(const K::Vector_3& n) {
    double ax = std::fabs(n.x()), ay = std::fabs(n.y()), az = std::fabs(n.z());
    int axis = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
    return 2 * axis + (n[axis] < 0 ? 1 : 0);
  }
  explicit FacingTrees(const Surface& s) {
    for (size_t t = 0; t < s.triangles.size(); ++t) {
      const Triangle& tri = s.triangles[t];
      int k = Bucket(CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]));
      triangles[k].push_back(tri);
      index[k].push_back(static_cast<uint32_t>(t));
    }
    for (int k = 0; k < 6; ++k) {
      if (triangles[k].empty()) continue;
      tree[k] = std::make_unique<Tree>(triangles[k].begin(), triangles[k].end());
      tree[k]->do_not_accelerate_distance_queries();
      tree[k]->build();
    }
  }
};

// A's colour at a point of its surface triangle `at` (an index into sa).
std::array<float, 3> ColourOfNearest(const Mesh& a, const Surface& sa, uint32_t at, const Point& point,
                                     const std::vector<std::shared_ptr<const TextureImage>>& ta) {
  const Triangle& tri = sa.triangles[at];
  // Barycentric weights of the point in the triangle.
  const K::Vector_3 e1 = tri[1] - tri[0], e2 = tri[2] - tri[0], q = point - tri[0];
  const double d11 = e1 * e1, d12 = e1 * e2, d22 = e2 * e2, q1 = q * e1, q2 = q * e2;
  const double det = d11 * d22 - d12 * d12;
  double wb = det > 0 ? (d22 * q1 - d12 * q2) / det : 0, wc = det > 0 ? (d11 * q2 - d12 * q1) / det : 0;
  wb = std::clamp(wb, 0.0, 1.0);
  wc = std::clamp(wc, 0.0, 1.0 - wb);
  return ColorAt(a, sa.source[at], wb, wc, ta);
}

void CompareColours(const Mesh& a, const Surface& sa, const Mesh& b, const std::vector<Sample>& pb,
                    const Nearest& nearest, double max_delta_e, int threads, size_t worst_parts, Comparison& out) {
  TextureCache cache;
  const auto ta = TexturesOf(a, cache), tb = TexturesOf(b, cache);
  const FacingTrees facing(sa);
  const double slack = 1e-4 * out.diagonal;
  std::vector<double> de(pb.size());
  std::vector<uint8_t> ambiguous(pb.size(), 0);
  ParallelRanges(pb.size(), threads, [&](size_t lo, size_t hi) {
   for (size_t i = lo; i < hi; ++i) {
    // The nearest point of A, on a triangle facing as the sample's does
    // where one lies about as near as the nearest of all.
    uint32_t at = nearest.triangle[i];
    Point q_point = nearest.point[i];
    const int k = FacingTrees::Bucket(pb[i].normal);
    if (facing.tree[k]) {
      auto hit = facing.tree[k]->closest_point_and_primitive(pb[i].p);
      const double all = std::sqrt(CGAL::squared_distance(pb[i].p, q_point));
      if (std::sqrt(CGAL::squared_distance(pb[i].p, hit.first)) <= all + slack) {
        at = facing.index[k][static_cast<size_t>(hit.second - facing.triangles[k].begin())];
        q_point = hit.first;
      }
    }
    std::array<float, 3> cb = ColorAt(b, pb[i].triangle, pb[i].b, pb[i].c, tb);
    de[i] = DeltaE(ColourOfNearest(a, sa, at, q_point, ta), cb);
    // Other triangles of A facing the same way as near as this one (within
    // the slack: surfaces of A that coincide, as a wall and a panel painted
    // on it in one plane): the input shows no one colour there, and the
    // sample agrees with any of them.
    if (facing.tree[k]) {
      const double reach = std::sqrt(CGAL::squared_distance(pb[i].p, q_point)) + slack;
      const CGAL::Bbox_3 box(pb[i].p.x() - reach, pb[i].p.y() - reach, pb[i].p.z() - reach, pb[i].p.x() + reach,
                             pb[i].p.y() + reach, pb[i].p.z() + reach);
      std::vector<Tree::Primitive_id> near;
      facing.tree[k]->all_intersected_primitives(box, std::back_inserter(near));
      for (const Tree::Primitive_id& id : near) {
        const uint32_t other = facing.index[k][static_cast<size_t>(id - facing.triangles[k].begin())];
        if (other == at) continue;
        const Triangle& t3 = *id;
        auto vec = [](const Point& q) { return geo::Vec3{q.x(), q.y(), q.z()}; };
        const geo::Vec3 c = geo::ClosestOnTriangle(vec(pb[i].p), vec(t3[0]), vec(t3[1]), vec(t3[2]));
        const Point on(c.x, c.y, c.z);
        if (std::sqrt(CGAL::squared_distance(pb[i].p, on)) > reach) continue;
        const double e = DeltaE(ColourOfNearest(a, sa, other, on, ta), cb);
        if (e > max_delta_e && de[i] > max_delta_e) continue;
        if (e <= max_delta_e && de[i] > max_delta_e) ++ambiguous[i];
        de[i] = std::min(de[i], e);
      }
    }
   }
  });
  size_t within = 0;
  double sum = 0;
  for (double e : de) {
    within += e <= max_delta_e ? 1 : 0;
    sum += e;
  }
  const std::vector<double> unsorted = de;
  std::sort(de.begin(), de.end());
  out.has_color = true;
  out.color_max_delta_e = max_delta_e;
  out.color_within = static_cast<double>(within) / static_cast<double>(de.size());
  size_t settled = 0;
  for (uint8_t x : ambiguous) settled += x > 0 ? 1 : 0;
  if (worst_parts > 0) {
    const MeshParts parts = PartsOf(b);
    struct Tally {
      size_t n = 0, off = 0;
      double sum = 0;
    };
    std::vector<Tally> per(parts.names.size());
    for (size_t i = 0; i < pb.size(); ++i) {
      Tally& t = per[parts.of_triangle[pb[i].triangle]];
      ++t.n;
      t.off += unsorted[i] > max_delta_e ? 1 : 0;
      t.sum += unsorted[i];
    }
    std::vector<size_t> order;
    for (size_t k = 0; k < per.size(); ++k) {
      if (per[k].off > 0) order.push_back(k);
    }
    auto share = [&](size_t k) { return static_cast<double>(per[k].off) / static_cast<double>(per[k].n); };
    std::sort(order.begin(), order.end(), [&](size_t x, size_t y) {
      return per[x].off != per[y].off ? per[x].off > per[y].off : x < y;
    });
    for (size_t k = 0; k < order.size() && k < worst_parts; ++k) {
      const Tally& t = per[order[k]];
      out.worst_color_b.push_back({parts.names[order[k]], share(order[k]), t.sum / static_cast<double>(t.n), t.n});
    }
  }
  out.color_coincident = static_cast<double>(settled) / static_cast<double>(de.size());
  out.color_mean_delta_e = sum / static_cast<double>(de.size());
  out.color_p95_delta_e = de[std::min(de.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(de.size() - 1) + 0.5))];
}

bool CompareMeshes(const Mesh& a, const Mesh& b, const CompareOptions& options, Comparison& out, std::string& error) {
  Surface sa = SurfaceOf(a), sb = SurfaceOf(b);
  if (sa.triangles.empty() || sb.triangles.empty()) {
    error = fmt::format("mesh {} has no triangle with an area", sa.triangles.empty() ? "A" : "B");
    return false;
  }
  if (options.samples == 0) {
    error = "the sample count must be positive";
    return false;
  }
  out = Comparison();
  out.triangles_a = a.triangle_count();
  out.triangles_b = b.triangle_count();
  out.diagonal = Diagonal(a);
  out.tau = options.tau >= 0 ? options.tau : -options.tau * out.diagonal;
  out.samples = options.samples;
  int threads = Threads(options.threads);
  // CGAL builds trees lazily on the first query, which is not thread safe:
  // build them here, before the queries run in parallel (found by TSan).
  Tree ta(sa.triangles.begin(), sa.triangles.end()), tb(sb.triangles.begin(), sb.triangles.end());
  ta.do_not_accelerate_distance_queries();
  tb.do_not_accelerate_distance_queries();
  ta.build();
  tb.build();
  std::vector<Sample> pa = SampleSurface(sa, options.samples, options.seed);
  std::vector<Sample> pb = SampleSurface(sb, options.samples, options.seed + 1);
  std::vector<double> da, db;
  out.a_to_b = Distances(pa, tb, out.tau, threads, da);
  Nearest nearest;
  out.b_to_a = Distances(pb, ta, out.tau, threads, db, sa.triangles.begin(), options.color ? &nearest : nullptr);
  if (options.color) CompareColours(a, sa, b, pb, nearest, options.max_delta_e, threads, options.worst_parts, out);
  out.worst_a = WorstParts(a, pa, da, options.worst_parts);
  out.worst_b = WorstParts(b, pb, db, options.worst_parts);
  CombineDirections(out);
  out.normal_consistency = 0.5 * (out.a_to_b.normal + out.b_to_a.normal);
  if (options.volume == CompareOptions::Volume::Off || options.volume_samples == 0) return true;
  {
    std::thread other([&] { out.closed_b = CheckClosed(b); });
    out.closed_a = CheckClosed(a);
    other.join();
  }
  if (options.volume == CompareOptions::Volume::WhenClosed && !(out.closed_a.closed && out.closed_b.closed)) return true;
  // Monte Carlo over the union of the two bounding boxes.
  CGAL::Bbox_3 box = ta.bbox() + tb.bbox();
  const double lo[3] = {box.xmin(), box.ymin(), box.zmin()}, hi[3] = {box.xmax(), box.ymax(), box.zmax()};
  const uint64_t n = options.volume_samples;
  std::atomic<uint64_t> in_a{0}, in_b{0}, both{0};
  ParallelRanges(n, threads, [&](size_t first, size_t last) {
    uint64_t na = 0, nb = 0, nab = 0;
    for (size_t i = first; i < last; ++i) {
      // The i-th point depends on the seed and i only, not on the threads.
      uint64_t state = options.seed * 0x9E3779B97F4A7C15ull + i;
      double c[3];
      for (int k = 0; k < 3; ++k) c[k] = lo[k] + Uniform(state) * (hi[k] - lo[k]);
      Point p(c[0], c[1], c[2]);
      bool ia = Inside(ta, p), ib = Inside(tb, p);
      na += ia;
      nb += ib;
      nab += ia && ib;
    }
    in_a += na;
    in_b += nb;
    both += nab;
  });
  const double box_volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  const uint64_t either = in_a + in_b - both;
  out.has_iou = true;
  out.volume_samples = n;
  out.volume_a = box_volume * static_cast<double>(in_a) / static_cast<double>(n);
  out.volume_b = box_volume * static_cast<double>(in_b) / static_cast<double>(n);
  out.iou = either > 0 ? static_cast<double>(both) / static_cast<double>(either) : 1.0;
  // Binomial standard error of the ratio over the points in the union.
  out.iou_error = either > 0 ? std::sqrt(out.iou * (1 - out.iou) / static_cast<double>(either)) : 0;
  return true;
}

struct SurfaceDistance::Impl {
  std::vector<Triangle> triangles;
  Tree tree;
};

SurfaceDistance::SurfaceDistance(const std::vector<double>& t) : impl_(new Impl) {
  for (size_t i = 0; i + 9 <= t.size(); i += 9) {
    Triangle tri(Point(t[i], t[i + 1], t[i + 2]), Point(t[i + 3], t[i + 4], t[i + 5]), Point(t[i + 6], t[i + 7], t[i + 8]));
    double a = tri.squared_area();
    if (a > 0 && std::isfinite(a)) impl_->triangles.push_back(tri);
  }
  if (impl_->triangles.empty()) return;
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

SurfaceDistance::~SurfaceDistance() { delete impl_; }

double SurfaceDistance::To(double x, double y, double z) const {
  if (impl_->triangles.empty()) return std::numeric_limits<double>::infinity();
  return std::sqrt(impl_->tree.squared_distance(Point(x, y, z)));
}

double SurfaceDistance::FarthestOf(const std::vector<double>& t) const {
  double worst = 0;
  for (size_t i = 0; i + 9 <= t.size(); i += 9) {
    const double* c = &t[i];
    for (int k = 0; k < 3; ++k) {
      const double* p = c + 3 * k;
      const double* q = c + 3 * ((k + 1) % 3);
      worst = std::max(worst, To(p[0], p[1], p[2]));
      worst = std::max(worst, To(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])));
    }
    worst = std::max(worst, To((c[0] + c[3] + c[6]) / 3, (c[1] + c[4] + c[7]) / 3, (c[2] + c[5] + c[8]) / 3));
  }
  return worst;
}

std::vector<double> TriangleDistances(const Mesh& a, const Mesh& b, int threads) {
  Surface sb = SurfaceOf(b);
  std::vector<double> out(a.triangle_count(), 0);
  if (sb.triangles.empty()) return out;
  Tree tb(sb.triangles.begin(), sb.triangles.end());
  tb.build();
  tb.accelerate_distance_queries();
  // The k-d tree of the distance hint is built lazily too: one query first.
  if (!out.empty()) tb.squared_distance(sb.triangles[0][0]);
  ParallelRanges(out.size(), Threads(threads), [&](size_t lo, size_t hi) {
    for (size_t t = lo; t < hi; ++t) {
      double c[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        uint32_t v = a.indices[3 * t + k];
        for (int j = 0; j < 3; ++j) c[j] += a.positions[3 * v + j] / 3.0;
      }
      out[t] = std::sqrt(tb.squared_distance(Point(c[0], c[1], c[2])));
    }
  });
  return out;
}

void SampleMeshSurface(const Mesh& m, uint64_t count, uint64_t seed, std::vector<std::array<float, 3>>& points,
                       std::vector<std::array<float, 3>>* normals) {
  Surface s = SurfaceOf(m);
  points.clear();
  if (normals) normals->clear();
  if (s.triangles.empty()) return;
  for (const Sample& x : SampleSurface(s, count, seed)) {
    points.push_back({float(x.p.x()), float(x.p.y()), float(x.p.z())});
    if (normals) normals->push_back({float(x.normal.x()), float(x.normal.y()), float(x.normal.z())});
  }
}

void CombineDirections(Comparison& out) {
  out.chamfer = 0.5 * (out.a_to_b.mean + out.b_to_a.mean);
  out.hausdorff = std::max(out.a_to_b.max, out.b_to_a.max);
  out.p95 = std::max(out.a_to_b.p95, out.b_to_a.p95);
  out.p99 = std::max(out.a_to_b.p99, out.b_to_a.p99);
  out.recall = out.a_to_b.within;
  out.precision = out.b_to_a.within;
  out.fscore = out.precision + out.recall > 0 ? 2 * out.precision * out.recall / (out.precision + out.recall) : 0;
}

}  // namespace sg
