// Distances between two meshes, for round-trip fidelity: area-weighted
// surface samples of each (a fixed seed, so results repeat to the last
// digit), exact point-to-triangle distances to the other through CGAL's AABB
// tree (compare.cpp is the only file that includes CGAL here), and the usual
// metrics: Chamfer, Hausdorff (both one-sided values), percentiles, F-score
// at a tolerance, normal consistency, each also relative to the bounding-box
// diagonal of the reference mesh A; and the volumetric IoU of closed meshes
// (Monte Carlo with a fixed seed, inside by the winding number along a ray).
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
  // Volumetric IoU: Off (the default: it costs a closedness test and a ray
  // per point and mesh), WhenClosed when both meshes are closed, Always
  // (approximate when one is not).
  enum class Volume { Off, WhenClosed, Always } volume = Volume::Off;
  // Points of the two meshes' common bounding box tested for the IoU.
  uint64_t volume_samples = 100'000;
};

// Whether a mesh bounds a volume: every edge (vertices equal by position)
// is used as often in one direction as in the other, so the surface has no
// border and consistent orientation. Meshes that meet along T-junctions (a
// split facade beside an unsplit roof) are not closed by this test even when
// they have no gap.
struct Closedness {
  bool closed = false;
  size_t open_edges = 0;  // edges with unmatched uses
};
Closedness CheckClosed(const Mesh& m);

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
  // Volumetric IoU (when computed): |A ∩ B| / |A ∪ B| over volume_samples
  // points of the boxes' union, with its standard error; the volumes in
  // model units cubed.
  bool has_iou = false;
  double iou = 0, iou_error = 0, volume_a = 0, volume_b = 0;
  Closedness closed_a, closed_b;
  uint64_t volume_samples = 0;
};

// False with a reason when a mesh has no triangle with area.
bool CompareMeshes(const Mesh& a, const Mesh& b, const CompareOptions& options, Comparison& out, std::string& error);

// Distance from the centroid of each triangle of A to B (for a heat map).
std::vector<double> TriangleDistances(const Mesh& a, const Mesh& b, int threads = 0);

}  // namespace sg
