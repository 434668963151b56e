// Texture coordinates of shapes: CGA's projection (setupProjection, then
// projectUV) and the operations that change coordinates already made
// (scaleUV, translateUV, rotateUV). Only uv set 0, the colour map, exists.
#pragma once

#include "runtime/geometry/geometry.h"

namespace sg::geo {

// u = dot(p - origin, u_axis) + u0 and v likewise, p in world coordinates:
// the tile size and the offsets are folded into the axes and u0, v0.
struct UvProjection {
  Vec3 origin, u_axis, v_axis;
  double u0 = 0, v0 = 0;
};

// The projection setupProjection(0, axes, width, height, width_offset,
// height_offset) makes on `scope`: `axes` 0-5 are scope.xy, xz, yx, yz, zx,
// zy (the scope's origin and axes), 6-11 the same of the world. A tile size
// that is zero or not finite gives no projection (false).
bool SetupProjection(const Scope& scope, int axes, double width, double height, double width_offset,
                     double height_offset, UvProjection& out);

// The scope axis (0-2) the first (which = 0) or second (1) letter of an
// axes selector names, for the relative and floating tile sizes.
int ProjectionAxis(int axes, int which);

// Texture coordinates for every vertex of g (in the scope's coordinates).
void ProjectUV(Geometry& g, const Scope& scope, const UvProjection& p);

void ScaleUV(Geometry& g, double u, double v);

// The world length of one unit of u and of v on g (its vertices are in a
// scope's orthonormal frame), from each face's affine map of texture
// coordinates, area-weighted over the faces' triangles; and the range of u
// and v. False when no face has coordinates that span an area.
struct UvExtent {
  double metres_per[2] = {0, 0};          // u, v
  double lo[2] = {0, 0}, hi[2] = {0, 0};  // the coordinates' range
};
bool MeasureUV(const Geometry& g, UvExtent& out);

// normalizeUV's modes: u and v each onto [0, 1], both by one scale (the
// aspect kept), or u or v alone; over each face or over all of them.
enum class UvNormalize { Uv = 0, UvUniform = 1, U = 2, V = 3 };
void NormalizeUV(Geometry& g, UvNormalize mode, bool per_face);
void TranslateUV(Geometry& g, double u, double v);
// Counter-clockwise by `degrees` about (0, 0).
void RotateUV(Geometry& g, double degrees);

}  // namespace sg::geo
