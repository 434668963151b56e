// Synthetic scans with a known truth, for measuring completion: points drawn
// from a mesh's surface, holes punched in them, noise added; and the scores
// of a completed cloud against the surface and the points that were removed.
#pragma once

#include <string>

#include "runtime/mesh/mesh.h"
#include "runtime/points/point_cloud.h"

namespace sg::extract::points {

using sg::points::Point;
using sg::points::PointCloud;

struct ScanOptions {
  uint64_t points = 200'000;   // drawn from the surface, area-weighted
  double hole_share = 0.2;     // at least this share of them removed
  double hole_radius = 0.03;   // each hole a ball of this share of the diagonal
  double noise = 0.0;          // σ of Gaussian noise, as a share of the diagonal
  uint64_t seed = 7;
};

struct SyntheticScan {
  PointCloud scan;              // what a scanner would have seen: no normals
  std::vector<Point> removed;   // the true (noise-free) points the holes took
  double diagonal = 0;
  size_t holes = 0;
};

SyntheticScan MakeScan(const Mesh& truth, const ScanOptions& options);

struct CompletionScore {
  // Of the removed points, the share within `tolerance` of a point of the
  // scan as it was (the baseline) and of the completed cloud.
  double recall_before = 0, recall = 0;
  // Of all completed points, and of the added ones alone, the share within
  // `tolerance` of the true surface.
  double precision = 0, precision_added = 0;
  double added_percent = 0;
  double tolerance = 0;
};

// `added_from` is the index of the first added point in `completed`.
CompletionScore ScoreCompletion(const Mesh& truth, const SyntheticScan& scan, const PointCloud& completed,
                                size_t added_from, double tolerance_share = 0.01);

}  // namespace sg::extract::points
