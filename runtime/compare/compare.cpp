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
#include <thread>
#include <unordered_map>

#include <fmt/format.h>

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
OneSided Distances(const std::vector<Sample>& samples, const Tree& tree, double tau, int threads, std::vector<double>& d) {
  d.assign(samples.size(), 0);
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
  out.b_to_a = Distances(pb, ta, out.tau, threads, db);
  out.worst_a = WorstParts(a, pa, da, options.worst_parts);
  out.worst_b = WorstParts(b, pb, db, options.worst_parts);
  out.chamfer = 0.5 * (out.a_to_b.mean + out.b_to_a.mean);
  out.hausdorff = std::max(out.a_to_b.max, out.b_to_a.max);
  out.p95 = std::max(out.a_to_b.p95, out.b_to_a.p95);
  out.p99 = std::max(out.a_to_b.p99, out.b_to_a.p99);
  out.recall = out.a_to_b.within;
  out.precision = out.b_to_a.within;
  out.fscore = out.precision + out.recall > 0 ? 2 * out.precision * out.recall / (out.precision + out.recall) : 0;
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

}  // namespace sg
