// Operations on planar faces seen as footprints: roofs, offset and setback.
// Each face is handled in its own 2-D frame (x along its first edge, normal up),
// so they work on lots, facades and any planar face. Roofs rise along the face
// normal. Concave faces go through the straight skeleton (polygons.h).
#pragma once

#include <string>
#include <vector>

#include "runtime/geometry/geometry.h"

namespace sg::geo {

// Each returns false with a reason when a face cannot be processed; `out`
// receives the new faces in the same local coordinates as `in`.
// Overhangs are measured on the roof plane, as CGA's are: the roof covers
// the outline grown by them and its planes pass through the original eaves.
bool RoofHip(const Geometry& in, double angle_deg, Geometry& out, std::string& error, double overhang = 0);
// roofGable: on a rectangle the ridge runs along the longer sides, or along
// edge `ridge_edge` (CGA's index) when it is not negative, the roof reaching
// overhang_x past the eaves and overhang_y past the gable ends (which stay
// where they are); other faces take their gable ends from the straight
// skeleton's triangular faces, with overhang_x all round.
bool RoofGable(const Geometry& in, double angle_deg, Geometry& out, std::string& error, int ridge_edge = -1,
               double overhang_x = 0, double overhang_y = 0);
bool RoofPyramid(const Geometry& in, double angle_deg, Geometry& out, std::string& error);
bool RoofShed(const Geometry& in, double angle_deg, int edge, Geometry& out, std::string& error);

enum class OffsetKeep { All, Inside, Border };
// Insets (d < 0) or outsets (d > 0) every face; the inner faces are tagged
// Inside and the ring between old and new outline Border.
bool Offset(const Geometry& in, double d, OffsetKeep keep, Geometry& out, std::string& error);

// One piece of a setback: the strip along `edge`, or the remainder (edge = -1).
struct SetbackPiece {
  int edge = -1;
  std::vector<Vec3> polygon;
};
// Setback of the first face of `in` by depth d along the edges marked in
// `selected` (one flag per edge). Exact on convex faces; on concave faces each
// strip is the part of the face within d of the edge's line.
bool Setback(const Geometry& in, double d, const std::vector<bool>& selected, std::vector<SetbackPiece>& pieces,
             std::string& error);
// The same with a depth per edge (CGA's `setback(comp(fe) { ... })`).
bool Setback(const Geometry& in, const std::vector<double>& distances, const std::vector<bool>& selected,
             std::vector<SetbackPiece>& pieces, std::string& error);

// The outward direction of each edge of the first face, in local coordinates.
std::vector<Vec3> EdgeOutwardNormals(const Geometry& in);

}  // namespace sg::geo
