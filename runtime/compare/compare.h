// Distances between two meshes, for round-trip fidelity: area-weighted
// surface samples of each (a fixed seed, so results repeat to the last
// digit), exact point-to-triangle distances to the other through CGAL's AABB
// tree (compare.cpp is the only file that includes CGAL here), and the usual
// metrics: Chamfer, Hausdorff (both one-sided values), percentiles, F-score
// at a tolerance, normal consistency, each also relative to the bounding-box
// diagonal of the reference mesh A.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/mesh/mesh.h"

namespace sg {

struct CompareOptions {
  // Samples on each mesh.
  uint64_t samples = 200'000;
  uint64_t seed = 1;
  // F-score tolerance in model units; negative: this fraction of A's diagonal, negated.
  double tau = -0.005;
  // Worker threads for the queries; 0 uses every core.
  int threads = 0;
};

// Distances from the samples of one mesh to the other.
struct OneSided {
  double mean = 0, max = 0, p95 = 0, p99 = 0;
  // Fraction of samples within tau of the other mesh.
  double within = 0;
  // Mean |cos| between a sample's normal and the normal of the closest triangle.
  double normal = 0;
};

struct Comparison {
  double diagonal = 0;  // of A's bounding box
  double tau = 0;
  uint64_t samples = 0;
  OneSided a_to_b, b_to_a;
  double chamfer = 0;      // mean of the two mean distances
  double hausdorff = 0;    // max of the two maxima
  double p95 = 0, p99 = 0; // the larger of the two directions
  double precision = 0;    // samples of B within tau of A
  double recall = 0;       // samples of A within tau of B
  double fscore = 0;
  double normal_consistency = 0;
  size_t triangles_a = 0, triangles_b = 0;
};

// False with a reason when a mesh has no triangle with area.
bool CompareMeshes(const Mesh& a, const Mesh& b, const CompareOptions& options, Comparison& out, std::string& error);

// Distance from the centroid of each triangle of A to B (for a heat map).
std::vector<double> TriangleDistances(const Mesh& a, const Mesh& b, int threads = 0);

}  // namespace sg
