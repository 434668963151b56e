// Labels for point components: θ_geo is the mean correspondence distance
// after ICP (PCL's IterativeClosestPoint), over the scan's spacing. ICP
// starts from each rotation that takes the source's principal axes onto the
// target's (four signs), so that a turned or mirrored-looking copy still
// aligns; the best of the four is kept. Pairs are compared only when their
// extents and point counts are alike, and results are cached by content.
#include <pcl/console/print.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <chrono>
#include <cmath>
#include <random>

#include "extractor/points/cloud_segment.h"
#include "runtime/points/point_index.h"

namespace sg::extract::points {

Point Rigid::Apply(const Point& p) const {
  Point out;
  for (int i = 0; i < 3; ++i)
    out[i] = float(r[3 * i] * p[0] + r[3 * i + 1] * p[1] + r[3 * i + 2] * p[2] + t[i]);
  return out;
}

Rigid Rigid::Inverse() const {
  Rigid inv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) inv.r[3 * i + j] = r[3 * j + i];
  for (int i = 0; i < 3; ++i) inv.t[i] = -(inv.r[3 * i] * t[0] + inv.r[3 * i + 1] * t[1] + inv.r[3 * i + 2] * t[2]);
  return inv;
}

bool IcpCache::Find(uint64_t key, Alignment& out) {
  std::lock_guard<std::mutex> lock(mu_);
  ++lookups_;
  auto it = map_.find(key);
  if (it == map_.end()) return false;
  ++hits_;
  out = it->second;
  return true;
}

void IcpCache::Store(uint64_t key, const Alignment& a) {
  std::lock_guard<std::mutex> lock(mu_);
  map_[key] = a;
}

uint64_t ContentHash(const std::vector<Point>& pts) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the coordinates' bits
  for (const Point& p : pts)
    for (float v : p) {
      uint32_t b;
      std::memcpy(&b, &v, 4);
      h = (h ^ b) * 1099511628211ull;
    }
  return h ^ pts.size();
}

namespace {

struct Shape {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns, largest spread first, right-handed
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();   // along the axes
  uint64_t hash = 0;
};

Shape ShapeOf(const std::vector<Point>& pts) {
  Shape s;
  for (const Point& p : pts) s.centroid += Eigen::Vector3d(p[0], p[1], p[2]);
  s.centroid /= double(std::max<size_t>(1, pts.size()));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Point& p : pts) {
    Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - s.centroid;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  for (int k = 0; k < 3; ++k) s.axes.col(k) = es.eigenvectors().col(2 - k);
  if (s.axes.determinant() < 0) s.axes.col(2) = -s.axes.col(2);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Point& p : pts) {
    Eigen::Vector3d q = s.axes.transpose() * (Eigen::Vector3d(p[0], p[1], p[2]) - s.centroid);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  s.extent = hi - lo;
  s.hash = ContentHash(pts);
  return s;
}

// At most `cap` of the points, spread evenly through their order (a fixed
// choice, so results repeat).
std::vector<Point> Thin(const std::vector<Point>& pts, size_t cap) {
  if (pts.size() <= cap) return pts;
  std::vector<Point> out;
  out.reserve(cap);
  double step = double(pts.size()) / double(cap);
  for (size_t i = 0; i < cap; ++i) out.push_back(pts[size_t(double(i) * step)]);
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Point>& pts) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  c->resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) (*c)[i] = pcl::PointXYZ(pts[i][0], pts[i][1], pts[i][2]);
  return c;
}

double MeanDistance(const std::vector<Point>& src, const Rigid& t, const sg::points::PointIndex& target) {
  double sum = 0;
  for (const Point& p : src) {
    double d;
    target.Nearest(t.Apply(p), d);
    sum += d;
  }
  return src.empty() ? INFINITY : sum / double(src.size());
}

Rigid FromEigen(const Eigen::Matrix4d& m) {
  Rigid r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.r[3 * i + j] = m(i, j);
    r.t[i] = m(i, 3);
  }
  return r;
}

bool Alike(const Shape& a, size_t na, const Shape& b, size_t nb, double spacing) {
  if (na > 2 * nb || nb > 2 * na) return false;
  for (int k = 0; k < 3; ++k) {
    double tol = 0.15 * std::max(a.extent[k], b.extent[k]) + 3 * spacing;
    if (std::abs(a.extent[k] - b.extent[k]) > tol) return false;
  }
  return true;
}

}  // namespace

Alignment AlignComponents(const std::vector<Point>& source_all, const std::vector<Point>& target_all, double spacing) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  constexpr size_t kCap = 600;
  std::vector<Point> source = Thin(source_all, kCap), target = Thin(target_all, kCap * 3);
  Shape s = ShapeOf(source), t = ShapeOf(target);
  sg::points::PointIndex target_index(target_all);
  auto tgt = ToPcl(target);
  auto src = ToPcl(source);
  Alignment best;
  const double reach = std::max(4 * spacing, 0.1 * t.extent.maxCoeff());
  static const int kSigns[4][3] = {{1, 1, 1}, {-1, -1, 1}, {-1, 1, -1}, {1, -1, -1}};
  for (const auto& sign : kSigns) {
    Eigen::Matrix3d ta = t.axes;
    for (int k = 0; k < 3; ++k) ta.col(k) *= sign[k];
    Eigen::Matrix3d rot = ta * s.axes.transpose();
    Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
    init.block<3, 3>(0, 0) = rot;
    init.block<3, 1>(0, 3) = t.centroid - rot * s.centroid;
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.setMaxCorrespondenceDistance(reach);
    icp.setMaximumIterations(25);
    icp.setTransformationEpsilon(1e-10);
    icp.setEuclideanFitnessEpsilon(1e-12);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    icp.align(aligned, init.cast<float>());
    Eigen::Matrix4d m = icp.getFinalTransformation().cast<double>();
    Rigid r = FromEigen(m);
    double mean = MeanDistance(source, r, target_index);
    if (mean < best.mean) {
      best.mean = mean;
      best.transform = r;
      best.converged = icp.hasConverged();
    }
  }
  return best;
}

void LabelComponents(const PointCloud& cloud, CloudSegmentation& seg, const CloudParams& params, IcpCache* cache) {
  auto t0 = std::chrono::steady_clock::now();
  const size_t m = seg.components.size();
  std::vector<std::vector<Point>> pts(m);
  std::vector<Shape> shapes(m);
  for (size_t c = 0; c < m; ++c) {
    for (uint32_t i : seg.components[c].points) pts[c].push_back(cloud.xyz[i]);
    shapes[c] = ShapeOf(pts[c]);
  }
  // Leaders are taken largest first, ties by position, never by file order.
  std::vector<size_t> order(m);
  for (size_t c = 0; c < m; ++c) order[c] = c;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (pts[a].size() != pts[b].size()) return pts[a].size() > pts[b].size();
    for (int k = 0; k < 3; ++k)
      if (shapes[a].centroid[k] != shapes[b].centroid[k]) return shapes[a].centroid[k] < shapes[b].centroid[k];
    return a < b;
  });
  std::vector<size_t>& leaders = seg.leaders;
  leaders.clear();
  seg.labels = 0;
  seg.icp_pairs = 0;
  uint64_t hits0 = cache ? cache->hits() : 0;
  for (size_t c : order) {
    CloudComponent& comp = seg.components[c];
    comp.label = -1;
    for (size_t l : leaders) {
      const CloudComponent& lead = seg.components[l];
      if (lead.planar != comp.planar) continue;
      if (!Alike(shapes[c], pts[c].size(), shapes[l], pts[l].size(), seg.spacing)) continue;
      uint64_t key = PairKey(shapes[c].hash, shapes[l].hash);
      Alignment a;
      ++seg.icp_pairs;
      if (!cache || !cache->Find(key, a)) {
        a = AlignComponents(pts[c], pts[l], seg.spacing);
        if (cache) cache->Store(key, a);
      }
      if (a.mean <= params.geo * seg.unit) {
        comp.label = lead.label;
        break;
      }
    }
    if (comp.label < 0) {
      comp.label = seg.labels++;
      leaders.push_back(c);
    }
  }
  seg.icp_hits = cache ? cache->hits() - hits0 : 0;
  seg.seconds_labels = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sg::extract::points
