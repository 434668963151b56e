// How an extracted rule's children follow their parent when its scope is
// resized (issue #14: parts placed relative to their parent). Internal to the
// extractor; no AST here (the builder writes the expressions).
//
// Along each axis of a parent's scope the children are either rigid (they
// keep their size) or stretch. A resize by Δ along the axis maps every
// coordinate x of the parent to x + Δ · Share(x), where Share rises from 0 at
// the scope's start to 1 at its end, only across elastic zones:
//   - the spans of patterns written as floating repeats along the axis
//     (their tiles take up the resize, their margins are fixed), else
//   - the widest gaps between the rigid children (equal gaps share it): the
//     floating middles between fixed margins a person writes as
//     `split(x) { 1.2 : A | ~1 : B | 0.8 : C }`, else
//   - with nothing rigid, what every child covers, or where children only
//     meet end to end, what lies between the margins they all leave at the
//     scope's ends (the whole span where that reaches both ends: it scales).
// Every rigid child lies where Share is flat, so it moves without changing
// size; a stretching child's ends both follow the map. Two children that
// touch (at one coordinate) therefore still touch after any resize, which
// attaching each child to its nearest side on its own did not keep.
#pragma once

#include <array>
#include <vector>

#include "runtime/geometry/vec.h"

namespace sg::extract::detail {

struct Interval {
  double lo = 0, hi = 0;
};

class AxisMap {
 public:
  AxisMap() = default;
  // `length`: the parent's span along the axis; `rigid`: the rigid
  // children's extents; `tiled`: the spans of the patterns tiled along it;
  // `stretching`: the other children's (with nothing rigid, the margins they
  // leave at the ends are fixed); `eps`: how far apart two extents may be
  // and still touch.
  AxisMap(double length, const std::vector<Interval>& rigid, const std::vector<Interval>& tiled,
          const std::vector<Interval>& stretching, double eps);

  // The share of a resize taken up before x (0 at the start, 1 at the end).
  double Share(double x) const;
  // Share(x) = x / length (nothing rigid, or no room between the rigid).
  bool linear() const { return linear_; }
  // The rigid children leave no gap: the axis scales, and every child that
  // can stretch must (else neighbours would part).
  bool crowded() const { return crowded_; }

 private:
  struct Zone {
    double lo, hi, weight;
  };
  std::vector<Zone> zones_;
  double total_ = 0, length_ = 0;
  bool linear_ = true, crowded_ = false;
};

// A child's box in its parent's frame: min x, y, z, max x, y, z.
using Box6 = std::array<double, 6>;
using Axes = std::array<bool, 3>;

// The maps of a parent's three axes (scope `L`), for children with boxes
// `box`. `can[i][k]`: child i can stretch along k (its own axis lies along k);
// `tiled[i][k]`: child i is a pattern tiled along k (an elastic zone there).
// Returns the maps and sets `stretch[i][k]`: a child that can stretch does
// where it is large (`large` of the span or more, at least half of it inside
// the scope: walls, slabs with their overhang) or where the axis is crowded
// (unless `large` is 1: only what spans the scope stretches, and on a crowded
// axis the rest keeps to the side it is nearest).
std::array<AxisMap, 3> AxisMaps(const std::vector<Box6>& box, const std::vector<Axes>& can,
                                const std::vector<Axes>& tiled, const geo::Vec3& L, double tiny, double large,
                                std::vector<Axes>& stretch);

}  // namespace sg::extract::detail
