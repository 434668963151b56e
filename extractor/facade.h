// A facade (any planar face of a massing) as CGA splits: the parts that lie
// on it are rectangles in the face's own coordinates (x along the face, y up),
// and the face is cut, guillotine fashion, along every line no part crosses:
// first across y (floors), then x (bays) inside each band, alternating down to
// cells that hold one part, or parts no line separates, or nothing (wall).
// Along each cut, equal parts at an equal spacing with wall between them form
// a run, written as a floating repeat (`{ ~step : Bay }*`), so that a wider
// face gets more bays at the same spacing, not stretched ones.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace sg::extract {

struct FacadeItem {
  double lo[2] = {0, 0}, hi[2] = {0, 0};  // x, y in the face's frame
  int node = -1;                          // the instance-tree node placed there
  int label = -1;                         // its label (equal labels may share a rule)
};

struct FacadeCell {
  double lo[2] = {0, 0}, hi[2] = {0, 0};
  int axis = -1;                  // -1: a leaf
  std::vector<int> items;         // a leaf's items (indices into the item list)
  std::vector<FacadeCell> parts;  // along axis, in order
  // Equal cells have equal signatures: the structure, the labels and every
  // size in steps of the tolerance.
  std::string signature;
  bool wall() const { return axis < 0 && items.empty(); }
  double Size(int k) const { return hi[k] - lo[k]; }
};

// The face [0, width] x [0, height] cut along the lines no item crosses;
// lines closer than `eps` are one. `first_axis` is tried first at the top
// (1: floors, then bays). With `floor_lines` (heights of another face's
// storeys) the top cut across y is along them, when no item crosses one
// (`used_floor_lines` says whether it was): a door side whose ground floor
// differs keeps the storeys of the other sides.
FacadeCell SplitFacade(const std::vector<FacadeItem>& items, double width, double height, double eps, int first_axis = 1,
                       const std::vector<double>* floor_lines = nullptr, bool* used_floor_lines = nullptr);

// Calls `fn` on every cell of a tree, depth first.
void ForEachCell(const FacadeCell& root, const std::function<void(const FacadeCell&)>& fn);

// A run of equal cells along a split: parts[first], ..., each `stride` apart in
// the part list (walls between them), `count` of them, centres `step` apart.
// The tile of a run is `step` long with the cell in it at `offset` from its
// start (the wall on each side split between neighbours).
//
// A run of a period (`span` > 1) repeats a sequence of `span` parts that
// begins and ends with a cell (walls among them), back to back (`stride` =
// `span`) or with a wall between repeats (`stride` = `span` + 1), the walls
// shared as a single cell's are: a row of houses, each a door between two
// windows, is `{ ~unit_width : Unit }*` with
// `Unit --> split(x) { ~1 : Wall | 1.1 : Window | 0.27 : Wall | 1.1 : Door | ... | ~4.06 : Wall }`.
struct FacadeRun {
  size_t first = 0, count = 0, stride = 1, span = 1;
  double step = 0, offset = 0;
  double start = 0, end = 0;  // what the tiles cover along the axis
  size_t Last() const { return first + (count - 1) * stride + span - 1; }  // the last tile's last cell
};

// The length along the split of one tile's cells and the walls among them.
double RunWidth(const FacadeCell& split, const FacadeRun& run);

// The runs along a split cell's axis: cells with one signature, consecutive
// but for walls, at one spacing (within eps), at least `min_count` of them;
// where a cell starts none, the shortest period of two to eight parts (two of
// them cells, the first and the last) that repeats from it at least
// `min_count` times. Tiles of neighbouring runs never overlap. Longest first.
std::vector<FacadeRun> FindRuns(const FacadeCell& split, double eps, size_t min_count = 2);

}  // namespace sg::extract
