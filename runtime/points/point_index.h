// Nearest-neighbour queries over a fixed set of points: PCL's FLANN k-d tree
// behind a small interface (point_index.cpp is the only file that includes
// it). Queries are const and may run on several threads at once.
#pragma once

#include <memory>
#include <vector>

#include "runtime/points/point_cloud.h"

namespace sg::points {

class PointIndex {
 public:
  explicit PointIndex(const std::vector<Point>& points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  bool empty() const { return size_ == 0; }
  // The nearest point's index and its distance (not squared); -1 when empty.
  long Nearest(const Point& q, double& distance) const;
  // The k nearest (fewer when the set is smaller), nearest first, with their
  // squared distances.
  void KNearest(const Point& q, int k, std::vector<int>& index, std::vector<float>& sq_distance) const;
  // Every point within r of q.
  void Within(const Point& q, double r, std::vector<int>& index, std::vector<float>& sq_distance) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  size_t size_ = 0;
};

// The median distance of a point to its nearest other point, over up to
// `samples` points spread through the cloud: the scan's spacing, the unit
// θ_geo and the resampling are measured in.
double MedianSpacing(const std::vector<Point>& points, const PointIndex& index, size_t samples = 5000);

}  // namespace sg::points
