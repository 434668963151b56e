// PCL's FLANN k-d tree, fenced here.
#include "runtime/points/point_index.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>

namespace sg::points {

struct PointIndex::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false};  // unsorted radius results, sorted k-nearest
};

PointIndex::PointIndex(const std::vector<Point>& points) : impl_(std::make_unique<Impl>()), size_(points.size()) {
  if (points.empty()) return;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) (*cloud)[i] = pcl::PointXYZ(points[i][0], points[i][1], points[i][2]);
  impl_->tree.setInputCloud(cloud);
}

PointIndex::~PointIndex() = default;

long PointIndex::Nearest(const Point& q, double& distance) const {
  distance = INFINITY;
  if (empty()) return -1;
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  if (impl_->tree.nearestKSearch(pcl::PointXYZ(q[0], q[1], q[2]), 1, idx, d2) < 1) return -1;
  distance = std::sqrt(double(d2[0]));
  return long(idx[0]);
}

void PointIndex::KNearest(const Point& q, int k, std::vector<int>& index, std::vector<float>& sq_distance) const {
  index.clear();
  sq_distance.clear();
  if (empty() || k <= 0) return;
  pcl::Indices idx;
  impl_->tree.nearestKSearch(pcl::PointXYZ(q[0], q[1], q[2]), std::min<int>(k, int(size_)), idx, sq_distance);
  index.assign(idx.begin(), idx.end());
}

void PointIndex::Within(const Point& q, double r, std::vector<int>& index, std::vector<float>& sq_distance) const {
  index.clear();
  sq_distance.clear();
  if (empty() || !(r > 0)) return;
  pcl::Indices idx;
  impl_->tree.radiusSearch(pcl::PointXYZ(q[0], q[1], q[2]), r, idx, sq_distance);
  index.assign(idx.begin(), idx.end());
}

double MedianSpacing(const std::vector<Point>& points, const PointIndex& index, size_t samples) {
  if (points.size() < 2) return 0;
  size_t step = std::max<size_t>(1, points.size() / samples);
  std::vector<double> d;
  std::vector<int> idx;
  std::vector<float> d2;
  for (size_t i = 0; i < points.size(); i += step) {
    index.KNearest(points[i], 2, idx, d2);
    if (d2.size() == 2) d.push_back(std::sqrt(double(d2[1])));
  }
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace sg::points
