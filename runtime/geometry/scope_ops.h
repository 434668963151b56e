// CGA's scope operations beyond t, r and s: translate and rotate in a chosen
// coordinate system, mirrorScope, and alignScopeToGeometry.
#pragma once

#include <string>
#include <utility>

#include "runtime/geometry/geometry.h"

namespace sg::geo {

// translate(rel|abs, scope|world, x, y, z): moves the shape (scope and
// geometry together) by d, or (abs) puts the scope origin at d, along the
// scope's axes or the world's.
void TranslateScope(Scope& s, bool absolute, bool world, const Vec3& d);

// rotate(rel|abs, scope|world, x, y, z): turns the shape by Euler angles
// (degrees, x then y then z) about the scope's axes through its origin, or
// about the world's axes through the world origin; abs sets the scope's
// orientation to those angles (about its origin). The geometry turns with it.
void RotateShape(Scope& s, bool absolute, bool world, const Vec3& degrees);

// mirrorScope(x, y, z): each chosen axis turned around, the origin moved to
// its far end; the geometry stays where it is in the world.
void MirrorScope(Scope& s, Geometry& g, const bool flip[3]);

// alignScopeToGeometry(yUp|zUp, face, edge): the scope's up axis along the
// face's normal and its x along the edge; face -1 is the largest face, edge -1
// the longest edge of it; the scope is then fitted to the geometry. False
// (with why) for an empty shape or an index past the end.
bool AlignScopeToGeometry(Scope& s, Geometry& g, bool z_up, int face, int edge, std::string& error);

// The lowest and highest world y of the geometry's vertices ({0, 0} without any).
std::pair<double, double> WorldHeightRange(const Scope& s, const Geometry& g);

}  // namespace sg::geo
