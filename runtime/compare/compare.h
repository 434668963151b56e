// Distances between two meshes, for round-trip fidelity: area-weighted
// surface samples of each (a fixed seed, so results repeat to the last
// digit), exact point-to-triangle distances to the other through CGAL's AABB
// tree (compare.cpp is the only file that includes CGAL here), and the usual
// metrics: Chamfer, Hausdorff (both one-sided values), percentiles, F-score
// at a tolerance, normal consistency, each also relative to the bounding-box
// diagonal of the reference mesh A; and the volumetric IoU of closed meshes
// (Monte Carlo with a fixed seed, inside by the winding number along a ray).
#pragma once

#include <array>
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
  // Parts of each mesh farthest from the other, listed in Comparison::worst_a
  // and worst_b (0: none).
  size_t worst_parts = 0;
  // Colour agreement: at each sample of B, B's colour against A's colour at
  // A's nearest point (base colour times texture), as CIE76 ΔE; a sample
  // agrees within max_delta_e.
  bool color = false;
  double max_delta_e = 2;
};

// One part of a mesh and how far its samples lie from the other mesh. A part
// is a terminal instance (Mesh::instance_starts) where the mesh records them,
// else one group; it is named by its symbol and its ordinal among that
// symbol's parts ("Window#3", counting from 0).
struct PartDeviation {
  std::string name;
  double distance = 0;                // the largest distance of one of its samples
  std::array<double, 3> where{};      // that sample
  std::array<double, 3> center{};     // the centre of the part's bounding box
  size_t triangles = 0;
};

// The part of each triangle and the parts' names, as PartDeviation says.
struct MeshParts {
  std::vector<uint32_t> of_triangle;
  std::vector<std::string> names;
};
MeshParts PartsOf(const Mesh& m);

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
  // The parts of A farthest from B and of B farthest from A, farthest first
  // (CompareOptions::worst_parts of each; parts with no sample are not listed).
  std::vector<PartDeviation> worst_a, worst_b;
  // Colour (CompareOptions::color): the fraction of B's samples whose colour
  // is within color_max_delta_e of A's at the nearest point (of A's surfaces
  // facing as the sample does; where several coincide there, as near within
  // 1e-4 of the diagonal, the one nearest in colour), and ΔE's mean and 95th
  // percentile; color_coincident is the fraction of samples that agree only
  // with such another coincident surface.
  bool has_color = false;
  double color_max_delta_e = 2, color_within = 0, color_mean_delta_e = 0, color_p95_delta_e = 0;
  double color_coincident = 0;
  // The parts of B with the largest share of samples off A's colour (the
  // CompareOptions::worst_parts of them that have any), worst first.
  struct ColorPart {
    std::string name;
    double off = 0;          // share of its samples beyond max_delta_e
    double mean_delta_e = 0;
    size_t samples = 0;
  };
  std::vector<ColorPart> worst_color_b;
};

// The two-sided figures (Chamfer, Hausdorff, percentiles, precision, recall,
// F-score) from a comparison's a_to_b and b_to_a.
void CombineDirections(Comparison& out);

// False with a reason when a mesh has no triangle with area.
bool CompareMeshes(const Mesh& a, const Mesh& b, const CompareOptions& options, Comparison& out, std::string& error);

// Exact distances from points to a fixed set of triangles (CGAL's AABB tree
// behind a small interface): the extractor measures how far a part's derived
// copy lies from the part with it. Degenerate triangles are ignored; with no
// triangle left every distance is infinite.
class SurfaceDistance {
 public:
  // Nine coordinates per triangle.
  explicit SurfaceDistance(const std::vector<double>& triangles);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;
  double To(double x, double y, double z) const;
  // The largest distance of the corners, edge midpoints and centroids of
  // `triangles` (nine coordinates each) to this surface.
  double FarthestOf(const std::vector<double>& triangles) const;

 private:
  struct Impl;
  Impl* impl_;
};

// `count` area-weighted points on a mesh's surface (the samples CompareMeshes
// draws, same seed, same points), with the normal of the triangle each lies on.
void SampleMeshSurface(const Mesh& m, uint64_t count, uint64_t seed, std::vector<std::array<float, 3>>& points,
                       std::vector<std::array<float, 3>>* normals = nullptr);

// Distance from the centroid of each triangle of A to B (for a heat map).
std::vector<double> TriangleDistances(const Mesh& a, const Mesh& b, int threads = 0);

}  // namespace sg
