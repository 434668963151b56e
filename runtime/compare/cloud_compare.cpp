#include "runtime/compare/cloud_compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "runtime/points/point_index.h"

namespace sg {
namespace {

using points::Point;

// The points a side is measured by: a cloud's own, or samples of a mesh.
std::vector<Point> SamplesOf(const Comparable& c, const CompareOptions& o) {
  if (c.cloud) return c.cloud->xyz;
  std::vector<Point> pts;
  SampleMeshSurface(*c.mesh, o.samples, o.seed, pts);
  return pts;
}

// Distances from `from` to the other side, on several threads.
std::vector<double> DistancesTo(const std::vector<Point>& from, const Comparable& to, int threads) {
  std::vector<double> d(from.size(), INFINITY);
  std::unique_ptr<points::PointIndex> index;
  std::unique_ptr<SurfaceDistance> surface;
  if (to.cloud) {
    index = std::make_unique<points::PointIndex>(to.cloud->xyz);
  } else {
    std::vector<double> tris;
    const Mesh& m = *to.mesh;
    tris.reserve(m.indices.size() * 3);
    for (uint32_t v : m.indices)
      for (int k = 0; k < 3; ++k) tris.push_back(m.positions[3 * v + k]);
    surface = std::make_unique<SurfaceDistance>(tris);
  }
  int t = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  t = std::max(1, std::min<int>(t, int(from.size() / 1024) + 1));
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w) {
    size_t lo = from.size() * size_t(w) / size_t(t), hi = from.size() * size_t(w + 1) / size_t(t);
    pool.emplace_back([&, lo, hi] {
      for (size_t i = lo; i < hi; ++i) {
        if (index)
          index->Nearest(from[i], d[i]);
        else
          d[i] = surface->To(from[i][0], from[i][1], from[i][2]);
      }
    });
  }
  for (auto& th : pool) th.join();
  return d;
}

OneSided Summarise(std::vector<double> d, double tau) {
  OneSided o;
  if (d.empty()) return o;
  double sum = 0;
  size_t within = 0;
  for (double v : d) {
    sum += v;
    within += v <= tau ? 1 : 0;
  }
  o.mean = sum / double(d.size());
  o.within = double(within) / double(d.size());
  std::sort(d.begin(), d.end());
  o.max = d.back();
  auto pct = [&](double q) { return d[std::min(d.size() - 1, size_t(q * double(d.size() - 1) + 0.5))]; };
  o.p95 = pct(0.95);
  o.p99 = pct(0.99);
  return o;
}

double DiagonalOf(const std::vector<Point>& pts) { return points::BoundsOf(pts).Diagonal(); }

}  // namespace

bool CompareClouds(const Comparable& a, const Comparable& b, const CompareOptions& options, Comparison& out,
                   std::string& error) {
  out = Comparison{};
  std::vector<Point> pa = SamplesOf(a, options), pb = SamplesOf(b, options);
  if (pa.empty() || pb.empty()) {
    error = fmt::format("{} has no point or surface to compare", pa.empty() ? "A" : "B");
    return false;
  }
  out.diagonal = DiagonalOf(pa);
  out.tau = options.tau < 0 ? -options.tau * out.diagonal : options.tau;
  out.samples = std::max(pa.size(), pb.size());
  out.a_to_b = Summarise(DistancesTo(pa, b, options.threads), out.tau);
  out.b_to_a = Summarise(DistancesTo(pb, a, options.threads), out.tau);
  CombineDirections(out);
  out.triangles_a = a.mesh ? a.mesh->triangle_count() : 0;
  out.triangles_b = b.mesh ? b.mesh->triangle_count() : 0;
  return true;
}

}  // namespace sg
