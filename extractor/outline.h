// The rectilinear footprint a building's walls enclose (issue #14: massing
// over footprints that are not rectangles: L, T, U and stepped blocks).
//
// From geometry alone, in a frame whose axes are the walls' heading: the
// upright triangles facing +x, -x, +z or -z are gathered into planes (within
// `flat`), each plane into stretches along it; a stretch is a wall when it
// stands on the ground, is long enough (or joins two walls end to end, a
// recess's return), is not set back behind a wall that covers its span (a
// recessed door), and its triangles cover at least 30 % of it up to its top.
// The plan is cut into the cells between those walls' lines, and a cell is
// inside when the nearest wall three ways of the four along x and z faces
// out of it (a wall inside the plan, where a wing meets a block, is seen one
// way), outside when one or none does; two of four refuses the hypothesis.
// The inside cells must make one polygon without holes; its corners are the
// footprint.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "extractor/model.h"
#include "extractor/segment.h"

namespace sg::extract {

struct WallOutline {
  // Corners in the frame's (x, z): the first edge along +x on the far side
  // (largest z, then smallest x), each next corner clockwise in (x, z).
  std::vector<std::array<double, 2>> corners;
  double ground = 0;  // the frame's y of the walls' foot
  double eave = 0;    // the lowest top of the walls the edges stand on
  std::string why;    // when none was found
};

bool FindWallOutline(const Model& m, const Frame& f, double eps, double flat, WallOutline& out);

// A convex footprint whose edges need not run along the walls' heading (a
// round or many-sided tower, a block with a slanted side): the convex hull in
// plan of the upright triangles' corners on the ground (within `eps` of the
// model's lowest point), less the corners within `flat` of the line through
// their neighbours. Every edge must have wall in its plane (within `flat`)
// over 30 % of it up to the eave, and one edge at least must leave the
// heading's axes (else the rectilinear hypotheses hold it). The first edge is
// the one facing nearest the heading's +z; `yaw` is its heading, and the
// corners are in the frame of that yaw at the world origin (the first edge
// along +x on the far side, each next corner clockwise, as WallOutline's).
bool FindConvexOutline(const Model& m, const Frame& heading, double eps, double flat, WallOutline& out, double& yaw);

// Which way a wall faces, from its unit normal's x and z in a frame: +x, -x,
// +z, -z (0 to 3) within about 10 degrees, else -1. Shared with the
// rectangle's wall planes (massing.cpp).
int WallSide(double nx, double nz);

}  // namespace sg::extract
