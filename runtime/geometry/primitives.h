// CGA's primitives and the face operations on them: cylinders, cones,
// spheres and disks fitted to a scope box, taper, and reversed normals.
#pragma once

#include "runtime/geometry/geometry.h"

namespace sg::geo {

// A prism of n sides (n >= 3) in the box [0, size]: its base the ellipse in
// y = 0 that fills x and z, its top at y = size.y; cap faces included.
Geometry Cylinder(const Vec3& size, int n);
// The same with the top drawn to the point at the box's top centre.
Geometry Cone(const Vec3& size, int n);
// The ellipsoid that fills the box, in rows x columns quads (triangles at the poles).
Geometry Sphere(const Vec3& size, int rows, int columns);
// An n-gon filling the box's x and y at z = 0 (the plane of primitiveQuad).
Geometry Disk(const Vec3& size, int n);
// Every face drawn to a point h above its centroid along its normal (CGA's
// taper: a pyramid on each face; the base face stays).
Geometry Taper(const Geometry& g, double h);
// The same faces wound the other way.
void ReverseNormals(Geometry& g);
// True when a polygon has a reflex corner (turns against its normal).
bool IsConcave(const Vec3* p, uint32_t n);
// Every concave face cut into triangles (convex faces stay as they are); the
// surface is unchanged. CityEngine's convexify makes fewer, larger pieces.
Geometry Convexify(const Geometry& g);

}  // namespace sg::geo
