// The massing of a building (issue #14, item 3): where the outer walls of
// the model are a prism over a footprint, the grammar extrudes the footprint
// and hangs facades off comp(f), and a roof that matches roofGable, roofHip,
// roofPyramid or roofShed is written as that operation.
//
// Found from geometry alone: the walls' direction is the area-weighted mode
// of the vertical triangles' headings (modulo a quarter turn), each side's
// wall is the plane with the most area facing that way, the footprint is the
// rectangle between the four planes, and the eave is the lowest top of the
// four walls. Tried before it: the rectilinear polygon the walls enclose (an
// L, T or U block): every wall plane that stands on the ground and covers
// its stretch, the plan cut into the cells of their lines, and a cell inside
// when the nearest wall three ways of four faces out of it (outline.h); then
// a convex polygon whose edges leave the heading (a round tower, a slanted
// side: the hull of the walls' feet). Every instance-tree node under the
// root is then a wall of one
// face (flat in its plane: the facade's background, derived as split cells),
// a part of one face (within a depth band of its plane, inside it: cut into
// the facade's splits), part of the roof (above the eave), or residual
// (placed in the mass's scope as today). The roof candidates are made by the
// runtime's own roof operations on the footprint at the eave and measured
// against the roof parts both ways.
//
// This is a hypothesis: Extract derives the grammar written from it and keeps
// it only when the derivation matches the model (else the placement form).
#pragma once

#include <string>
#include <vector>

#include "extractor/discover.h"
#include "extractor/facade.h"
#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

// comp(f) selectors of the four sides in the lot's scope (a face facing +z
// is front, +x right, -z back, -x left).
enum class Side { Front, Right, Back, Left };
constexpr const char* kSideName[4] = {"front", "right", "back", "left"};

struct MassingFace {
  Side side = Side::Front;
  int index = 0;  // its footprint edge: comp(f) face index + 1 (the bottom is face 0)
  // As comp(f) makes it: x along the face, y up, z out of the mass; origin
  // at the face's lower corner. size = (width, height, 0).
  Frame frame;
  std::vector<FacadeItem> items;  // node rectangles in the face's frame
  std::vector<int> walls;         // nodes that are this face's wall
  std::vector<int> shared_walls;  // nodes that are wall on this face and others (welded corners)
  int wall_label = -1;            // the label of its largest wall node
  // The walls' triangles in the face's frame (x, y of each corner): a cell
  // is wall only where they cover it (a curtain wall's openings are not).
  std::vector<std::array<double, 6>> wall_triangles;
  bool Covers(double x, double y) const;
};

enum class RoofKind { None, Flat, Gable, Hip, Pyramid, Shed };
enum class Footprints { Any, Polygon, Convex, Rectangle };

struct Massing {
  bool found = false;
  std::string why;  // what was missing, when not found
  // The lot's frame: origin at the footprint's box corner on the ground, x
  // along the first lot edge; size = (width, eave - ground, depth).
  Frame lot;
  // The footprint in the lot's frame (x, z), the first edge along +x on the
  // far side, each next corner clockwise in (x, z) (the rectangle is
  // (0, D), (W, D), (W, 0), (0, 0)); face i stands on edge i.
  std::vector<std::array<double, 2>> outline;
  Footprints footprint = Footprints::Any;  // the hypothesis it is
  std::vector<MassingFace> faces;
  RoofKind roof = RoofKind::None;
  double roof_angle = 0;
  int roof_edge = 0;            // roofShed's edge
  std::vector<int> roof_nodes;  // what the roof operation derives
  int roof_label = -1, gable_label = -1;
  double roof_deviation = 0;    // the roof's distance to its parts, both ways
  double roof_cover = 0;        // the area of the parts on it over the roof's (1: they are the roof)
  // Roof ends welded to a wall (world triangles, nine numbers each), made by
  // the roof operation with the rest of the roof, and the nodes they are in.
  std::vector<double> roof_ends;
  std::vector<int> roof_end_label_nodes;
  std::vector<int> bottom_nodes;
  int bottom_label = -1;
  std::vector<int> residual;    // nodes placed as they are, in the mass's scope
  // The footprint's corners (world x, z) in lot order: the outline's.
  std::vector<std::array<double, 2>> Footprint() const;
  // How far a point (lot x, z) lies outside the footprint, the larger of its
  // distances along x and along z to the nearest edge (0 inside).
  double Outside(double x, double z) const;
};

// The footprint hypotheses that hold, best first: the rectilinear polygon
// the walls enclose when it has more than four corners, the convex polygon
// of walls that leave the heading, then the rectangle of the four largest
// walls (`which` other than Any asks for one of them); when none holds, one
// that is not found, with why.
std::vector<Massing> FindMassings(const Model& m, const Segmentation& seg, const Discovery& d, const Params& params,
                                  Footprints which = Footprints::Any);
// The first of them.
Massing FindMassing(const Model& m, const Segmentation& seg, const Discovery& d, const Params& params);

const char* RoofName(RoofKind k);

// The box of a component's vertices in a frame's coordinates.
geo::Bounds PartBounds(const Model& m, const Component& c, const Frame& f);

}  // namespace sg::extract
