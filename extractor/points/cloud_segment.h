// S for point clouds (paper §4.1.3.2): a loop of plane fitting (RANSAC) and
// Euclidean clustering gives planar segments; what no plane takes is
// clustered into the remaining components, and clusters below the minimum
// density are outliers. Components are then labelled: two share a label when
// ICP aligns one onto the other with a mean correspondence distance, in units
// of the scan's spacing, of at most θ_geo. PCL is included only in the .cpp
// files of this folder.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "runtime/points/point_cloud.h"

namespace sg::extract::points {

using sg::points::Point;
using sg::points::PointCloud;

// Θ_S for points.
struct CloudParams {
  // The plane stage: the paper's loop of RANSAC and Euclidean clustering, or
  // region growing on planes (deterministic, connected by construction).
  enum class Method { Ransac, Grow } method = Method::Ransac;
  int num = 96;           // θ_num: plane-fitting iterations, the most planar segments expected
  double den = 2e-3;      // θ_den: a component's fewest points, as a share of the cloud (at least 12)
  double geo = 1.5;       // θ_geo: ICP mean correspondence distance over the spacing for one label
  double dir = 35;        // θ_dir: a point joins a plane when its normal is within this many degrees
  double distance = 8;    // a plane's inliers lie within this many spacings of it
  double cluster = 20;    // Euclidean clustering's tolerance, in spacings
  int normal_k = 16;      // neighbours for normal estimation
  uint64_t seed = 1;
};

struct Plane {
  std::array<double, 3> normal{0, 0, 1};
  double d = 0;  // normal · p + d = 0
  double Distance(const Point& p) const { return normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] + d; }
};

struct CloudComponent {
  std::vector<uint32_t> points;
  bool planar = false;
  Plane plane;
  int label = -1;
};

struct CloudSegmentation {
  std::vector<CloudComponent> components;
  std::vector<int> of_point;  // component of each point, -1 for an outlier
  std::vector<Point> normals;  // the cloud's own, or estimated
  bool normals_estimated = false;
  double spacing = 0;
  // The scan's noise: the median RMS distance of a point's neighbourhood to
  // its own best plane.
  double noise = 0;
  // The unit θ_geo is measured in: the spacing, or the noise where larger.
  double unit = 0;
  int labels = 0;
  std::vector<size_t> leaders;  // the component that leads each label
  size_t outliers = 0;
  // The ICP cache's use while labelling.
  uint64_t icp_pairs = 0, icp_hits = 0;
  double seconds_normals = 0, seconds_planes = 0, seconds_clusters = 0, seconds_labels = 0;
};

// A rigid transform: y = R x + t.
struct Rigid {
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> t{0, 0, 0};
  Point Apply(const Point& p) const;
  Rigid Inverse() const;
};

// One ICP alignment of a component onto another.
struct Alignment {
  Rigid transform;         // source into target
  double mean = INFINITY;  // mean correspondence distance after it, in model units
  bool converged = false;
};

// Pairwise ICP results kept across calls (labelling runs again for every Θ
// the guided search tries): keyed by a hash of both point sets' coordinates,
// so the same two components, however numbered, hit.
class IcpCache {
 public:
  bool Find(uint64_t key, Alignment& out);
  void Store(uint64_t key, const Alignment& a);
  uint64_t hits() const { return hits_; }
  uint64_t lookups() const { return lookups_; }

 private:
  std::mutex mu_;
  std::map<uint64_t, Alignment> map_;
  uint64_t hits_ = 0, lookups_ = 0;
};

// Normals by PCL's NormalEstimationOMP over the k nearest neighbours, each
// turned towards a viewpoint far above the cloud (a scan has no inside to
// orient them by).
std::vector<Point> EstimateNormals(const std::vector<Point>& xyz, int k, int threads = 0);

// Segmentation and labelling. `cache` may be null.
CloudSegmentation SegmentCloud(const PointCloud& cloud, const CloudParams& params, IcpCache* cache = nullptr);

// A hash of a point set's coordinates, and the cache key of aligning one set
// onto another.
uint64_t ContentHash(const std::vector<Point>& pts);
inline uint64_t PairKey(uint64_t source, uint64_t target) { return source * 0x9E3779B97F4A7C15ull ^ target; }

// Labels the components of `seg` (again) with θ_geo; the rest of `seg` stays.
void LabelComponents(const PointCloud& cloud, CloudSegmentation& seg, const CloudParams& params, IcpCache* cache);

// ICP of `source` onto `target` from several starting rotations (their
// principal axes matched, with every sign that keeps a rotation), keeping the
// best.
Alignment AlignComponents(const std::vector<Point>& source, const std::vector<Point>& target, double spacing);

// Agreement of a segmentation with a ground truth, over the points the truth
// assigns (truth ≥ 0): the adjusted Rand index, and for each true segment the
// IoU of the found segment that overlaps it most.
struct SegmentationScore {
  double ari = 0;
  double ari_with_unassigned = 0;  // unassigned points as one more class on both sides
  std::vector<double> best_iou;     // per true segment, by its index
  double mean_iou = 0;
  size_t truth_segments = 0, found_segments = 0, scored_points = 0;
};
SegmentationScore ScoreSegmentation(const std::vector<int>& found, const std::vector<int>& truth);

}  // namespace sg::extract::points
