// Normals and the plane-fitting loop, with PCL. Each round fits one plane by
// RANSAC to a sample of the points no plane has taken yet (so a round costs
// the same on 100 k points as on 10 M), takes every remaining point within
// θ_distance spacings of it whose normal is within θ_dir, and splits those
// by Euclidean clustering: coplanar walls that do not touch are separate
// segments. Clusters below θ_den go back to the rest, which is clustered at
// the end. Last, each point on a plane's border moves to the neighbouring
// segment whose plane fits it best, which undoes RANSAC's greed at edges.
#include "extractor/points/cloud_segment.h"

#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <thread>
#include <unordered_map>

#include "runtime/points/point_index.h"

namespace sg::extract::points {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Point>& xyz, const std::vector<uint32_t>* subset = nullptr) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  size_t n = subset ? subset->size() : xyz.size();
  c->resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Point& p = xyz[subset ? (*subset)[i] : i];
    (*c)[i] = pcl::PointXYZ(p[0], p[1], p[2]);
  }
  return c;
}

double Dot(const Point& a, const std::array<double, 3>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Euclidean clustering runs exactly up to this many points; above it, on the
// centroids of voxels of half the tolerance (points in one voxel are within
// the tolerance of each other), each point taking its voxel's cluster. The
// tolerance is many spacings, so a radius search over every point would visit
// thousands of neighbours each.
constexpr size_t kExactClustering = 50'000;

// Euclidean clusters of the points `subset`, as lists of point indices,
// largest first; clusters smaller than min_size are dropped.
std::vector<std::vector<uint32_t>> Clusters(const std::vector<Point>& xyz, const std::vector<uint32_t>& subset,
                                            double tolerance, size_t min_size) {
  std::vector<std::vector<uint32_t>> out;
  if (subset.size() < min_size || subset.empty()) return out;
  // The points clustered: every one, or one per voxel.
  std::vector<Point> reps;
  std::vector<uint32_t> rep_of(subset.size());
  if (subset.size() <= kExactClustering) {
    for (size_t i = 0; i < subset.size(); ++i) {
      reps.push_back(xyz[subset[i]]);
      rep_of[i] = uint32_t(i);
    }
  } else {
    const double voxel = tolerance / 2;
    std::unordered_map<uint64_t, uint32_t> voxel_of;
    std::vector<std::array<double, 4>> sums;
    for (size_t i = 0; i < subset.size(); ++i) {
      const Point& p = xyz[subset[i]];
      auto q = [&](float v) {  // wraps beyond 2^20 voxels; clamped so the conversion is defined
        double k = std::clamp(std::floor(double(v) / voxel), -1e15, 1e15);
        return uint64_t(int64_t(k) + (1ll << 20)) & 0x1FFFFF;
      };
      uint64_t key = q(p[0]) << 42 | q(p[1]) << 21 | q(p[2]);
      auto [it, fresh] = voxel_of.try_emplace(key, uint32_t(sums.size()));
      if (fresh) sums.push_back({0, 0, 0, 0});
      auto& sum = sums[it->second];
      for (int k = 0; k < 3; ++k) sum[size_t(k)] += p[size_t(k)];
      sum[3] += 1;
      rep_of[i] = it->second;
    }
    for (const auto& sum : sums) reps.push_back({float(sum[0] / sum[3]), float(sum[1] / sum[3]), float(sum[2] / sum[3])});
  }
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(reps.size());
  for (size_t i = 0; i < reps.size(); ++i) (*cloud)[i] = pcl::PointXYZ(reps[i][0], reps[i][1], reps[i][2]);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  std::vector<int> cluster_of(reps.size(), -1);
  for (size_t c = 0; c < found.size(); ++c)
    for (int i : found[c].indices) cluster_of[size_t(i)] = int(c);
  std::vector<std::vector<uint32_t>> all(found.size());
  for (size_t i = 0; i < subset.size(); ++i) all[size_t(cluster_of[rep_of[i]])].push_back(subset[i]);
  for (auto& pts : all) {
    if (pts.size() < min_size) continue;
    std::sort(pts.begin(), pts.end());
    out.push_back(std::move(pts));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

// Least-squares plane through points (its normal the smallest principal axis),
// turned to agree with the mean of their normals.
Plane FitPlane(const std::vector<Point>& xyz, const std::vector<Point>& normals, const std::vector<uint32_t>& pts) {
  double c[3] = {0, 0, 0};
  for (uint32_t i : pts)
    for (int k = 0; k < 3; ++k) c[k] += xyz[i][k];
  for (double& v : c) v /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (uint32_t i : pts) {
    Eigen::Vector3d d(xyz[i][0] - c[0], xyz[i][1] - c[1], xyz[i][2] - c[2]);
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  Eigen::Vector3d mean_n = Eigen::Vector3d::Zero();
  for (uint32_t i : pts) mean_n += Eigen::Vector3d(normals[i][0], normals[i][1], normals[i][2]);
  if (n.dot(mean_n) < 0) n = -n;
  Plane p;
  p.normal = {n.x(), n.y(), n.z()};
  p.d = -(n.x() * c[0] + n.y() * c[1] + n.z() * c[2]);
  return p;
}

// One RANSAC plane through a sample of `remaining`; false when none is found.
bool RansacPlane(const std::vector<Point>& xyz, const std::vector<Point>& normals,
                 const std::vector<uint32_t>& remaining, double threshold, std::mt19937_64& rng, Plane& out) {
  constexpr size_t kSample = 20'000;
  std::vector<uint32_t> sample = remaining;
  if (sample.size() > kSample) {
    for (size_t i = 0; i < kSample; ++i) std::swap(sample[i], sample[i + rng() % (sample.size() - i)]);
    sample.resize(kSample);
  }
  auto cloud = ToPcl(xyz, &sample);
  auto cn = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  cn->resize(sample.size());
  for (size_t i = 0; i < sample.size(); ++i) {
    const Point& n = normals[sample[i]];
    (*cn)[i] = pcl::Normal(n[0], n[1], n[2]);
  }
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_NORMAL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setNormalDistanceWeight(0.2);
  seg.setMaxIterations(400);
  seg.setDistanceThreshold(threshold);
  seg.setInputCloud(cloud);
  seg.setInputNormals(cn);
  seg.setNumberOfThreads(1);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  if (inliers.indices.size() < 3 || coeff.values.size() != 4) return false;
  double l = std::sqrt(coeff.values[0] * coeff.values[0] + coeff.values[1] * coeff.values[1] +
                       coeff.values[2] * coeff.values[2]);
  if (!(l > 0)) return false;
  out.normal = {coeff.values[0] / l, coeff.values[1] / l, coeff.values[2] / l};
  out.d = coeff.values[3] / l;
  return true;
}


// Components left without points by the border pass go; the rest are renumbered.
void DropEmpty(CloudSegmentation& seg) {
  std::vector<int> renumber(seg.components.size(), -1);
  std::vector<CloudComponent> kept;
  for (size_t c = 0; c < seg.components.size(); ++c) {
    if (seg.components[c].points.empty()) continue;
    renumber[c] = int(kept.size());
    kept.push_back(std::move(seg.components[c]));
  }
  seg.components = std::move(kept);
  for (int& c : seg.of_point)
    if (c >= 0) c = renumber[size_t(c)];
}

// The border pass: a point whose neighbours include a planar segment it
// fits (within the inlier distance, its normal within θ_dir) goes to the one
// whose plane is nearest, once; points of planes stay unless another fits
// them better, clustered and outlier points join a plane they fit.
void SettleBorders(const std::vector<Point>& xyz, const std::vector<Point>& normals, const sg::points::PointIndex& index,
                   CloudSegmentation& seg, double cos_dir, double max_distance) {
  std::vector<int> moved = seg.of_point;
  std::vector<int> idx;
  std::vector<float> d2;
  for (size_t i = 0; i < xyz.size(); ++i) {
    int own = seg.of_point[i];
    index.KNearest(xyz[i], 8, idx, d2);
    double best = own >= 0 && seg.components[size_t(own)].planar
                      ? std::abs(seg.components[size_t(own)].plane.Distance(xyz[i]))
                      : max_distance;
    int best_c = own;
    for (int j : idx) {
      int c = seg.of_point[size_t(j)];
      if (c < 0 || c == own || !seg.components[size_t(c)].planar) continue;
      const Plane& pl = seg.components[size_t(c)].plane;
      double dist = std::abs(pl.Distance(xyz[i]));
      if (dist < best && std::abs(Dot(normals[i], pl.normal)) >= cos_dir) {
        best = dist;
        best_c = c;
      }
    }
    moved[i] = best_c;
  }
  if (moved == seg.of_point) return;
  seg.of_point = std::move(moved);
  for (auto& c : seg.components) c.points.clear();
  for (size_t i = 0; i < xyz.size(); ++i)
    if (seg.of_point[i] >= 0) seg.components[size_t(seg.of_point[i])].points.push_back(uint32_t(i));
}

// The median, over up to 2,000 points spread through the cloud, of the RMS
// distance of a point's 16 nearest neighbours to their least-squares plane.
double Noise(const std::vector<Point>& xyz, const sg::points::PointIndex& index) {
  if (xyz.size() < 16) return 0;
  size_t step = std::max<size_t>(1, xyz.size() / 2000);
  std::vector<double> rms;
  std::vector<int> idx;
  std::vector<float> d2;
  for (size_t i = 0; i < xyz.size(); i += step) {
    index.KNearest(xyz[i], 16, idx, d2);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j : idx) c += Eigen::Vector3d(xyz[size_t(j)][0], xyz[size_t(j)][1], xyz[size_t(j)][2]);
    c /= double(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j : idx) {
      Eigen::Vector3d d = Eigen::Vector3d(xyz[size_t(j)][0], xyz[size_t(j)][1], xyz[size_t(j)][2]) - c;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    rms.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[0]) / double(idx.size())));
  }
  std::nth_element(rms.begin(), rms.begin() + long(rms.size() / 2), rms.end());
  return rms[rms.size() / 2];
}

}  // namespace

std::vector<Point> EstimateNormals(const std::vector<Point>& xyz, int k, int threads) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  auto cloud = ToPcl(xyz);
#ifdef SG_NO_OPENMP
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  (void)threads;
#else
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(threads > 0 ? unsigned(threads)
                                                                     : std::max(1u, std::thread::hardware_concurrency()));
#endif
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  ne.setSearchMethod(tree);
  ne.setInputCloud(cloud);
  ne.setKSearch(std::max(3, k));
  // Viewpoint: far above the cloud's centre, so that normals of floors and
  // roofs point up and walls get a consistent, if arbitrary, side.
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*cloud, c);
  ne.setViewPoint(c.x(), c.y(), c.z() + 1e6f);
  pcl::PointCloud<pcl::Normal> out;
  ne.compute(out);
  std::vector<Point> n(xyz.size(), Point{0, 0, 1});
  for (size_t i = 0; i < xyz.size() && i < out.size(); ++i) {
    const auto& p = out[i];
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
      n[i] = {p.normal_x, p.normal_y, p.normal_z};
  }
  return n;
}

namespace {

// What the plane stages share.
struct PlaneStage {
  const std::vector<Point>& xyz;
  const std::vector<Point>& normals;
  double threshold = 0, cos_dir = 1, tolerance = 0;
  size_t min_points = 12;
  bool Fits(const Plane& p, uint32_t i) const {
    return std::abs(p.Distance(xyz[i])) <= threshold && std::abs(Dot(normals[i], p.normal)) >= cos_dir;
  }
};

void AddPlanar(const PlaneStage& st, std::vector<uint32_t> pts, CloudSegmentation& seg) {
  CloudComponent comp;
  comp.planar = true;
  comp.plane = FitPlane(st.xyz, st.normals, pts);
  for (uint32_t i : pts) seg.of_point[i] = int(seg.components.size());
  comp.points = std::move(pts);
  seg.components.push_back(std::move(comp));
}

// Rounds in a row that may find no segment before the loop ends.
constexpr int kMaxMisses = 10;

// The paper's loop: RANSAC, then Euclidean clusters of the plane's inliers.
// Returns the points no plane took.
std::vector<uint32_t> RansacLoop(const PlaneStage& st, const CloudParams& params, CloudSegmentation& seg) {
  const size_t n = st.xyz.size();
  std::mt19937_64 rng(params.seed);
  std::vector<uint32_t> remaining(n);
  std::iota(remaining.begin(), remaining.end(), 0u);
  std::vector<uint32_t> rest;  // points of clusters too small to be a segment
  std::vector<char> taken(n, 0);
  int misses = 0;
  for (int round = 0; round < params.num && remaining.size() >= st.min_points && misses < kMaxMisses; ++round) {
    Plane plane;
    if (!RansacPlane(st.xyz, st.normals, remaining, st.threshold, rng, plane)) break;
    std::vector<uint32_t> inliers, others;
    for (uint32_t i : remaining) (st.Fits(plane, i) ? inliers : others).push_back(i);
    bool any = false;
    for (auto& c : Clusters(st.xyz, inliers, st.tolerance, 1)) {
      for (uint32_t i : c) taken[i] = 1;
      if (c.size() < st.min_points) {
        rest.insert(rest.end(), c.begin(), c.end());
        continue;
      }
      any = true;
      AddPlanar(st, std::move(c), seg);
    }
    for (uint32_t i : inliers)
      if (!taken[i]) rest.push_back(i);  // isolated inliers
    if (!any) {
      // The sample's plane holds no segment of the rest: its points near it
      // (whatever their normals) leave the loop for the final clustering, so
      // the next round cannot find the same plane again.
      std::vector<uint32_t> keep;
      for (uint32_t i : others) (std::abs(plane.Distance(st.xyz[i])) <= st.threshold ? rest : keep).push_back(i);
      others = std::move(keep);
    }
    remaining = std::move(others);
    misses = any ? 0 : misses + 1;
  }
  rest.insert(rest.end(), remaining.begin(), remaining.end());
  std::sort(rest.begin(), rest.end());
  return rest;
}

// Region growing on planes: seeds taken flattest first (their neighbourhood's
// residual), each region grown through neighbours within the clustering
// tolerance that fit its plane, the plane refitted whenever the region has
// doubled. Deterministic, and connected by construction. Returns the points
// no plane took.
std::vector<uint32_t> GrowPlanes(const PlaneStage& st, const sg::points::PointIndex& index, const CloudParams& params,
                                 CloudSegmentation& seg) {
  const size_t n = st.xyz.size();
  std::vector<double> flat(n, 0);
  std::vector<int> idx;
  std::vector<float> d2;
  for (size_t i = 0; i < n; ++i) {
    index.KNearest(st.xyz[i], 10, idx, d2);
    double r = 0;
    for (int j : idx) {
      double d = Dot(st.xyz[size_t(j)], {st.normals[i][0], st.normals[i][1], st.normals[i][2]}) -
                 Dot(st.xyz[i], {st.normals[i][0], st.normals[i][1], st.normals[i][2]});
      r += d * d;
    }
    flat[i] = r;
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return flat[a] < flat[b]; });
  std::vector<int> state(n, -1);  // -1 free, else the seed that last visited it
  std::vector<char> assigned(n, 0);
  std::vector<uint32_t> region, queue;
  for (uint32_t seed : order) {
    if (assigned[seed] || state[seed] >= 0) continue;
    Plane plane;
    const Point& sn = st.normals[seed];
    plane.normal = {sn[0], sn[1], sn[2]};
    plane.d = -Dot(st.xyz[seed], plane.normal);
    region.assign(1, seed);
    state[seed] = int(seed);
    size_t fitted = 1;
    for (size_t head = 0; head < region.size(); ++head) {
      index.Within(st.xyz[region[head]], st.tolerance, idx, d2);
      for (int j : idx) {
        uint32_t q = uint32_t(j);
        if (assigned[q] || state[q] == int(seed) || !st.Fits(plane, q)) continue;
        state[q] = int(seed);
        region.push_back(q);
      }
      if (region.size() >= 2 * fitted && region.size() >= 8) {
        plane = FitPlane(st.xyz, st.normals, region);
        fitted = region.size();
      }
    }
    if (region.size() < st.min_points) continue;  // its points stay free for other seeds
    for (uint32_t i : region) assigned[i] = 1;
    std::sort(region.begin(), region.end());
    AddPlanar(st, region, seg);
  }
  std::vector<uint32_t> rest;
  for (uint32_t i = 0; i < n; ++i)
    if (!assigned[i]) rest.push_back(i);
  return rest;
}

}  // namespace

CloudSegmentation SegmentCloud(const PointCloud& cloud, const CloudParams& params, IcpCache* cache) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  CloudSegmentation seg;
  const auto& xyz = cloud.xyz;
  seg.of_point.assign(xyz.size(), -1);
  sg::points::PointIndex index(xyz);
  seg.spacing = std::max(1e-9, sg::points::MedianSpacing(xyz, index));
  auto t0 = Clock::now();
  if (cloud.has_normals()) {
    seg.normals = cloud.normal;
  } else {
    seg.normals = EstimateNormals(xyz, params.normal_k);
    seg.normals_estimated = true;
  }
  seg.noise = Noise(xyz, index);
  seg.unit = std::max(seg.spacing, seg.noise);
  seg.seconds_normals = Since(t0);

  auto t1 = Clock::now();
  PlaneStage st{xyz, seg.normals};
  st.min_points = std::max<size_t>(12, size_t(params.den * double(xyz.size())));
  st.threshold = std::max(params.distance * seg.spacing, 2.5 * seg.noise);
  st.cos_dir = std::cos(params.dir * M_PI / 180.0);
  st.tolerance = params.cluster * seg.unit;
  std::vector<uint32_t> rest =
      params.method == CloudParams::Method::Grow ? GrowPlanes(st, index, params, seg) : RansacLoop(st, params, seg);
  seg.seconds_planes = Since(t1);

  auto t2 = Clock::now();
  for (auto& c : Clusters(xyz, rest, st.tolerance, st.min_points)) {
    CloudComponent comp;
    for (uint32_t i : c) seg.of_point[i] = int(seg.components.size());
    comp.points = std::move(c);
    seg.components.push_back(std::move(comp));
  }
  SettleBorders(xyz, seg.normals, index, seg, st.cos_dir, st.threshold);
  DropEmpty(seg);
  seg.outliers = size_t(std::count(seg.of_point.begin(), seg.of_point.end(), -1));
  seg.seconds_clusters = Since(t2);

  LabelComponents(cloud, seg, params, cache);
  return seg;
}

}  // namespace sg::extract::points
