#include "extractor/points/cloud_eval.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "runtime/compare/compare.h"
#include "runtime/points/point_index.h"

namespace sg::extract::points {

SyntheticScan MakeScan(const Mesh& truth, const ScanOptions& o) {
  SyntheticScan s;
  std::vector<Point> pts;
  SampleMeshSurface(truth, o.points, o.seed, pts);
  s.diagonal = sg::points::BoundsOf(pts).Diagonal();
  std::mt19937_64 rng(o.seed * 7919 + 1);
  std::vector<char> gone(pts.size(), 0);
  size_t removed = 0;
  const double r = o.hole_radius * s.diagonal;
  sg::points::PointIndex index(pts);
  std::vector<int> idx;
  std::vector<float> d2;
  // Holes centred on points of the surface until the share is reached.
  while (double(removed) < o.hole_share * double(pts.size()) && s.holes < 100'000) {
    const Point& c = pts[rng() % pts.size()];
    index.Within(c, r, idx, d2);
    for (int j : idx)
      if (!gone[size_t(j)]) {
        gone[size_t(j)] = 1;
        ++removed;
      }
    ++s.holes;
  }
  std::normal_distribution<double> noise(0.0, o.noise * s.diagonal);
  for (size_t i = 0; i < pts.size(); ++i) {
    if (gone[i]) {
      s.removed.push_back(pts[i]);
      continue;
    }
    Point p = pts[i];
    if (o.noise > 0)
      for (float& v : p) v = float(v + noise(rng));
    s.scan.xyz.push_back(p);
  }
  return s;
}

CompletionScore ScoreCompletion(const Mesh& truth, const SyntheticScan& scan, const PointCloud& completed,
                                size_t added_from, double tolerance_share) {
  CompletionScore sc;
  sc.tolerance = tolerance_share * scan.diagonal;
  sg::points::PointIndex before(scan.scan.xyz), after(completed.xyz);
  size_t near_before = 0, near_after = 0;
  for (const Point& p : scan.removed) {
    double d;
    before.Nearest(p, d);
    near_before += d <= sc.tolerance ? 1 : 0;
    after.Nearest(p, d);
    near_after += d <= sc.tolerance ? 1 : 0;
  }
  double n = double(std::max<size_t>(1, scan.removed.size()));
  sc.recall_before = double(near_before) / n;
  sc.recall = double(near_after) / n;
  std::vector<double> tris;
  for (uint32_t v : truth.indices)
    for (int k = 0; k < 3; ++k) tris.push_back(truth.positions[3 * v + k]);
  SurfaceDistance surface(tris);
  size_t good = 0, good_added = 0;
  for (size_t i = 0; i < completed.size(); ++i) {
    const Point& p = completed.xyz[i];
    bool ok = surface.To(p[0], p[1], p[2]) <= sc.tolerance;
    good += ok ? 1 : 0;
    if (i >= added_from) good_added += ok ? 1 : 0;
  }
  sc.precision = double(good) / double(std::max<size_t>(1, completed.size()));
  size_t added = completed.size() - std::min(added_from, completed.size());
  sc.precision_added = added ? double(good_added) / double(added) : 1.0;
  sc.added_percent = 100.0 * double(added) / double(std::max<size_t>(1, added_from));
  return sc;
}

}  // namespace sg::extract::points
