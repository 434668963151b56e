// The massing form (issue #14): a facade cut into floors and bays with runs
// of equal cells, and grammars of examples/ extracted back into extrude,
// comp(f), split repeats and a roof operation that generalize like their
// sources: derived on wider, deeper, taller and other lots, the extracted
// grammar gives the source's mesh.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "compiler/check/check.h"
#include "driver/lots.h"
#include "extractor/extract.h"
#include "extractor/facade.h"
#include "runtime/compare/compare.h"
#include "runtime/export/export.h"
#include "test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;
using extract::FacadeCell;
using extract::FacadeItem;
using extract::FacadeRun;

FacadeItem Item(double x0, double y0, double x1, double y1, int label) {
  FacadeItem f;
  f.lo[0] = x0;
  f.lo[1] = y0;
  f.hi[0] = x1;
  f.hi[1] = y1;
  f.label = label;
  return f;
}

// Three storeys of 3 on a 10 wide face, each with four 1.2 x 1.4 windows
// 2.5 apart (margins 0.65) whose sills are 1 above the floor.
std::vector<FacadeItem> Grid() {
  std::vector<FacadeItem> items;
  for (int floor = 0; floor < 3; ++floor) {
    for (int bay = 0; bay < 4; ++bay) {
      const double x = 0.65 + 2.5 * bay, y = 3.0 * floor + 1.0;
      items.push_back(Item(x, y, x + 1.2, y + 1.4, 7));
    }
  }
  return items;
}

TEST(Facade, AGridIsCutIntoFloorsOfBays) {
  const double eps = 1e-6;
  FacadeCell face = extract::SplitFacade(Grid(), 10, 9, eps, 1);
  ASSERT_EQ(face.axis, 1);
  // wall 1 | row | wall 1.6 | row | wall 1.6 | row | wall 0.6
  ASSERT_EQ(face.parts.size(), 7u);
  EXPECT_TRUE(face.parts[0].wall());
  EXPECT_NEAR(face.parts[2].Size(1), 1.6, 1e-9);
  std::vector<FacadeRun> floors = extract::FindRuns(face, eps);
  ASSERT_EQ(floors.size(), 1u);
  EXPECT_EQ(floors[0].count, 3u);
  EXPECT_NEAR(floors[0].step, 3.0, 1e-9);
  // Storeys from the ground up: the tile takes the whole sill below the row.
  EXPECT_NEAR(floors[0].offset, 1.0, 1e-9);
  EXPECT_NEAR(floors[0].start, 0.0, 1e-9);
  EXPECT_NEAR(floors[0].end, 9.0, 1e-9);
  const FacadeCell& row = face.parts[1];
  ASSERT_EQ(row.axis, 0);
  ASSERT_EQ(row.parts.size(), 9u);
  std::vector<FacadeRun> bays = extract::FindRuns(row, eps);
  ASSERT_EQ(bays.size(), 1u);
  EXPECT_EQ(bays[0].count, 4u);
  EXPECT_EQ(bays[0].stride, 2u);
  EXPECT_NEAR(bays[0].step, 2.5, 1e-9);
  EXPECT_NEAR(bays[0].offset, 0.65, 1e-9);  // centred
  EXPECT_NEAR(bays[0].end - bays[0].start, 10.0, 1e-9);
  // Equal rows are equal cells.
  EXPECT_EQ(face.parts[1].signature, face.parts[5].signature);
}

TEST(Facade, ADifferentCellSplitsARowIntoTwoRuns) {
  std::vector<FacadeItem> items;
  for (int bay = 0; bay < 5; ++bay) {
    const double x = 0.5 + 2.0 * bay;
    items.push_back(bay == 2 ? Item(x - 0.2, 0, x + 1.2, 2.2, 9) : Item(x, 1, x + 1, 2, 7));
  }
  FacadeCell row = extract::SplitFacade(items, 10, 3, 1e-6, 0);
  ASSERT_EQ(row.axis, 0);
  std::vector<FacadeRun> runs = extract::FindRuns(row, 1e-6);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].count, 2u);
  EXPECT_EQ(runs[1].count, 2u);
  EXPECT_NEAR(runs[0].step, 2.0, 1e-9);
  // The tiles of the two runs do not overlap the door between them.
  const FacadeRun& left = runs[0].first < runs[1].first ? runs[0] : runs[1];
  const FacadeRun& right = runs[0].first < runs[1].first ? runs[1] : runs[0];
  EXPECT_LE(left.end, 4.3 + 1e-9);
  EXPECT_GE(right.start, 5.7 - 1e-9);
}

// Five houses 6 wide, each a window, a door and a window (1.1 wide, the door
// taller): the period of cells is one run, its tile the house with its share
// of the wall on each side, covering the row.
TEST(Facade, APeriodOfSeveralCellsIsOneRun) {
  std::vector<FacadeItem> items;
  for (int house = 0; house < 5; ++house) {
    const double x = 6.0 * house;
    items.push_back(Item(x + 0.26667, 1, x + 1.36667, 2.4, 7));
    items.push_back(Item(x + 1.63333, 0, x + 2.73333, 2.2, 9));
    items.push_back(Item(x + 3.81667, 1, x + 4.91667, 2.4, 7));
  }
  FacadeCell row = extract::SplitFacade(items, 30, 3, 1e-6, 0);
  ASSERT_EQ(row.axis, 0);
  ASSERT_EQ(row.parts.size(), 31u);  // 15 cells, 16 walls
  std::vector<FacadeRun> runs = extract::FindRuns(row, 1e-4);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].first, 1u);
  EXPECT_EQ(runs[0].span, 5u);    // window, wall, door, wall, window
  EXPECT_EQ(runs[0].stride, 6u);  // and the wall between two houses
  EXPECT_EQ(runs[0].count, 5u);
  EXPECT_EQ(runs[0].Last(), 29u);
  EXPECT_NEAR(runs[0].step, 6.0, 1e-4);
  EXPECT_NEAR(runs[0].offset, 0.26667, 1e-4);  // the wall before the first window
  EXPECT_NEAR(runs[0].start, 0.0, 1e-4);
  EXPECT_NEAR(runs[0].end, 30.0, 1e-4);
  // A row whose houses differ (the third has no door) has no period.
  items.erase(items.begin() + 7);
  FacadeCell broken = extract::SplitFacade(items, 30, 3, 1e-6, 0);
  for (const FacadeRun& r : extract::FindRuns(broken, 1e-4)) EXPECT_LT(r.count, 5u);
}

// A ground floor of shop windows (0.4 to 3.6), then five storeys of 3.2 whose
// windows (1.6 high) sit 0.9 above each storey line, up to eaves at 20.4:
// the storeys' tiles end at the eaves (each the sill, the window and the
// wall above it), not a strip of wall left over above the top storey.
TEST(Facade, StoreysReachTheEaves) {
  std::vector<FacadeItem> items;
  items.push_back(Item(0.3, 0.4, 23.7, 3.6, 5));
  for (int floor = 0; floor < 5; ++floor) {
    const double y = 4.4 + 3.2 * floor + 0.9;
    items.push_back(Item(0.7, y, 2.3, y + 1.6, 7));
  }
  FacadeCell face = extract::SplitFacade(items, 24, 20.4, 1e-6, 1);
  ASSERT_EQ(face.axis, 1);
  std::vector<FacadeRun> runs = extract::FindRuns(face, 1e-6);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].count, 5u);
  EXPECT_NEAR(runs[0].step, 3.2, 1e-9);
  EXPECT_NEAR(runs[0].offset, 0.9, 1e-9);
  EXPECT_NEAR(runs[0].start, 4.4, 1e-9);  // the source's storey line
  EXPECT_NEAR(runs[0].end, 20.4, 1e-9);
}

TEST(Facade, PartsNoLineSeparatesStayOneCell) {
  // A frame and the pane inside it: every line across one crosses the other.
  std::vector<FacadeItem> items = {Item(1, 1, 3, 3, 1), Item(1.5, 1.5, 2.5, 2.5, 2)};
  FacadeCell face = extract::SplitFacade(items, 4, 4, 1e-6, 1);
  // wall | band | wall across y, then wall | cell | wall across x.
  ASSERT_EQ(face.axis, 1);
  ASSERT_EQ(face.parts.size(), 3u);
  const FacadeCell& band = face.parts[1];
  ASSERT_EQ(band.axis, 0);
  ASSERT_EQ(band.parts.size(), 3u);
  EXPECT_EQ(band.parts[1].axis, -1);
  EXPECT_EQ(band.parts[1].items.size(), 2u);
}

fs::path TestDir() {
  fs::path dir = fs::path(testing::TempDir()) / "massing" / testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Compiles a grammar; an extracted one (`clean`) must give no warning either
// (a part whose rule was not written would be a bare leaf: W0202).
std::unique_ptr<ir::Program> Compile(const std::string& path, bool clean = false) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(path, diags);
  EXPECT_FALSE(diags.has_errors()) << path;
  if (clean) {
    for (const Diagnostic& d : diags.diagnostics()) ADD_FAILURE() << path << ": " << d.message;
  }
  return std::move(c.program);
}

Mesh DeriveOn(const ir::Program& p, StartShape s, const std::vector<std::pair<std::string, double>>& attrs = {}) {
  for (const auto& [name, v] : attrs) s.attrs.push_back({name, ir::Value::Float(v)});
  DeriveResult r = Derive(p, {s}, {});
  EXPECT_TRUE(r.ok());
  return std::move(r.mesh);
}

StartShape LotOf(double w, double d) {
  StartShape s;
  std::string error;
  EXPECT_TRUE(ParseLot(fmt::format("0,0 {},0 {},{} 0,{}", w, w, d, d), {}, s.footprint, error)) << error;
  return s;
}

// Chamfer and Hausdorff of b against a, in percent of a's diagonal.
std::pair<double, double> Distance(const Mesh& a, const Mesh& b) {
  CompareOptions o;
  o.samples = 50'000;
  Comparison c;
  std::string error;
  EXPECT_TRUE(CompareMeshes(a, b, o, c, error)) << error;
  return {100 * c.chamfer / c.diagonal, 100 * c.hausdorff / c.diagonal};
}

size_t Lines(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

class GableHouse : public testing::TestWithParam<bool> {};

// house_gable.sg on its 12 x 8 lot, with one node per terminal or per
// instance: the grammar extracted is the massing form, with the source's
// wall height, storey height and roof pitch, and it derives the source's
// mesh on other lots and heights.
TEST_P(GableHouse, ComesBackAsMassingFloorsBaysAndARoofThatGeneralize) {
  fs::path dir = TestDir();
  const std::string source = std::string(SG_SOURCE_DIR) + "/examples/house_gable.sg";
  std::unique_ptr<ir::Program> src = Compile(source);
  ASSERT_TRUE(src);
  Mesh input = DeriveOn(*src, LotOf(12, 8));
  std::string glb = (dir / "house.glb").string(), error;
  ExportOptions eo;
  eo.instance_nodes = GetParam();
  ASSERT_TRUE(WriteMesh(input, glb, MeshFormat::Glb, error, eo)) << error;
  extract::Extraction e;
  const extract::ExtractOptions defaults;
  ASSERT_TRUE(extract::Extract(glb, (dir / "out").string(), defaults, e, error)) << error;
  ASSERT_TRUE(e.massing_kept) << e.stages.back().summary;
  EXPECT_EQ(e.massing.roof, extract::RoofKind::Gable);
  const std::string grammar = (dir / "out" / "house.sg").string();
  std::ifstream in(grammar);
  std::stringstream text;
  text << in.rdbuf();
  for (const char* want : {"@StartLot(", "extrude(wall_height) Mass", "comp(f) {", "roofGable(roof_angle)",
                           "{ ~floor_height : Floor }*", "{ ~bay_width : Bay }*"}) {
    EXPECT_NE(text.str().find(want), std::string::npos) << want << "\n" << text.str();
  }
  // At most twice the source's lines (the target; it is about one).
  EXPECT_LE(Lines(grammar), 2 * Lines(source));
  std::unique_ptr<ir::Program> ex = Compile(grammar, true);
  ASSERT_TRUE(ex);
  auto attr = [&](const std::string& name) {
    int i = ex->FindAttr(name);
    EXPECT_GE(i, 0) << name;
    if (i < 0) return -1.0;
    const ir::Attr& a = ex->attrs[static_cast<size_t>(i)];
    EXPECT_TRUE(a.init && a.init->op == ir::ExprOp::Const) << name;
    return a.init && a.init->op == ir::ExprOp::Const ? a.init->constant.num : -1.0;
  };
  // The source's own values (house_gable.sg): wall_height 6, floor_height 3, roof_angle 35.
  EXPECT_NEAR(attr("wall_height"), 6, 1e-6);
  EXPECT_NEAR(attr("floor_height"), 3, 1e-6);
  EXPECT_NEAR(attr("roof_angle"), 35, 1e-3);
  // And its tile_width 2.5 for every bay: the storeys' (five on the 12 m
  // fronts, three on the 8 m ends) and the ground floor's beside the door.
  EXPECT_NEAR(attr("bay_width"), 2.5, 1e-6);
  EXPECT_LT(ex->FindAttr("bay_width_2"), 0);
  // Unedited, the grammar derives the input.
  auto [c0, h0] = Distance(input, DeriveOn(*ex, RecordedStart(*ex)));
  EXPECT_LE(h0, 1e-4);
  // In the source's colours (walls, roof, gables, frames, panes, door), on
  // its lot and on a lot half as wide again.
  auto colour = [&](const Mesh& a, const Mesh& b) {
    CompareOptions o;
    o.samples = 50'000;
    o.color = true;
    Comparison c;
    EXPECT_TRUE(CompareMeshes(a, b, o, c, error)) << error;
    return c.color_within;
  };
  EXPECT_GE(colour(input, DeriveOn(*ex, RecordedStart(*ex))), 0.99);
  EXPECT_GE(colour(DeriveOn(*src, LotOf(18, 8)), DeriveOn(*ex, ScopeStart(*ex, {18, 1, 8}))), 0.99);
  // Half as wide again, half as deep again, another footprint: the source
  // on that lot against the extracted grammar on the scope (its lot
  // stretched); two storeys taller through the wall height.
  struct Case {
    const char* name;
    double w, d, wall;
  } cases[] = {{"1.5x wider", 18, 8, 6}, {"1.5x deeper", 12, 12, 6}, {"another footprint", 9, 14, 6}, {"2 storeys taller", 12, 8, 12}};
  for (const Case& k : cases) {
    Mesh a = DeriveOn(*src, LotOf(k.w, k.d), {{"wall_height", k.wall}});
    Mesh b = DeriveOn(*ex, ScopeStart(*ex, {k.w, 1, k.d}), {{"wall_height", k.wall}});
    auto [chamfer, hausdorff] = Distance(a, b);
    EXPECT_LE(chamfer, 0.5) << k.name;
    EXPECT_LE(hausdorff, 2.0) << k.name;
  }
}

// A grammar (its text) derived on a lot and extracted in DIR/NAME: the
// input mesh and the extraction; the grammar written is DIR/NAME/NAME.sg.
struct Extracted {
  Mesh input;
  extract::Extraction e;
  std::string grammar;
};

Extracted DeriveAndExtract(const fs::path& dir, const std::string& name, const std::string& text,
                           const std::string& lot, const extract::ExtractOptions& options) {
  Extracted out;
  const std::string source = (dir / (name + "_source.sg")).string();
  std::ofstream(source) << text;
  std::unique_ptr<ir::Program> p = Compile(source);
  if (!p) return out;
  StartShape start;
  std::string error;
  EXPECT_TRUE(ParseLot(lot, {}, start.footprint, error)) << error;
  out.input = DeriveOn(*p, start);
  const std::string glb = (dir / (name + ".glb")).string();
  EXPECT_TRUE(WriteMesh(out.input, glb, MeshFormat::Glb, error)) << error;
  EXPECT_TRUE(extract::Extract(glb, (dir / name).string(), options, out.e, error)) << error;
  out.grammar = (dir / name / (name + ".sg")).string();
  return out;
}

Extracted DeriveAndExtract(const fs::path& dir, const std::string& name, const std::string& text,
                           const std::string& lot) {
  const extract::ExtractOptions defaults;
  return DeriveAndExtract(dir, name, text, lot, defaults);
}

// The extracted grammar derives its input again (Hausdorff in % of the diagonal).
void DerivesItsInput(const Extracted& x, const std::string& name) {
  std::unique_ptr<ir::Program> ex = Compile(x.grammar, true);
  ASSERT_TRUE(ex) << name;
  auto [chamfer, hausdorff] = Distance(x.input, DeriveOn(*ex, RecordedStart(*ex)));
  EXPECT_LE(hausdorff, 1e-4) << name;
}

// The footprint found has the lot's corners (text "x,z ..."), each within
// tol of one of its own, and as many.
void HasTheLotsCorners(const Extracted& x, const std::string& lot_text, size_t count, double tol,
                       const std::string& name) {
  const auto corners = x.e.massing.Footprint();
  ASSERT_EQ(corners.size(), count) << name;
  StartShape lot;
  std::string error;
  ASSERT_TRUE(ParseLot(lot_text, {}, lot.footprint, error)) << error;
  for (const geo::Vec3& p : lot.footprint) {
    double nearest = 1e300;
    for (const auto& c : corners) nearest = std::min(nearest, std::hypot(c[0] - p.x, c[1] - p.z));
    EXPECT_LE(nearest, tol) << name << " corner " << p.x << "," << p.z;
  }
}

// Widened by --scope: the extracted grammar on its scope 1.5 times as wide
// (along its lot's first edge) against the source on the lot that gives
// (the source's faces all alike, so the lot's first corner does not matter
// to it).
void WidenedLikeItsSource(const Extracted& x, const fs::path& dir, const std::string& name) {
  std::unique_ptr<ir::Program> ex = Compile(x.grammar, true);
  std::unique_ptr<ir::Program> src = Compile((dir / (name + "_source.sg")).string());
  ASSERT_TRUE(ex && src) << name;
  const std::optional<geo::Vec3> sc = RecordedScope(*ex);
  ASSERT_TRUE(sc.has_value()) << name;
  const StartShape wide = ScopeStart(*ex, {1.5 * sc->x, sc->y, sc->z});
  StartShape wide_lot;
  wide_lot.footprint = wide.footprint;
  auto [chamfer, hausdorff] = Distance(DeriveOn(*src, wide_lot), DeriveOn(*ex, wide));
  EXPECT_LE(hausdorff, 1e-3) << name << " widened";
}

constexpr const char* kBlockWall = "Wall --> split(y) { ~1 : Plaster. | 1 : t(0, 0, -0.2) Band. | ~1 : Plaster. }\n";

// Blocks on rectilinear lots that are not rectangles (U, T, stepped, a
// shallow recess): the footprint found is the lot's polygon, corner for
// corner, and the grammar written derives the block again. An L whose faces
// facing one way differ takes them by index (its door, recessed in a wall,
// is no wall of the plan). Two blocks apart are not one footprint.
TEST(Footprints, RectilinearLotsComeBackAsTheirPolygon) {
  const fs::path dir = TestDir();
  const std::string block =
      std::string("@StartRule\nLot --> extrude(6) comp(f) { side : Wall | top : Roof. | bottom : NIL }\n") + kBlockWall;
  struct Case {
    const char* name;
    const char* lot;
    size_t corners;
  } cases[] = {{"U", "0,0 18,0 18,12 12,12 12,5 6,5 6,12 0,12", 8},
               {"T", "0,0 6,0 6,8 14,8 14,12 -8,12 -8,8 0,8", 8},
               {"stepped", "0,0 12,0 12,4 8,4 8,8 4,8 4,12 0,12", 8},
               // A recess whose returns (0.8) are shorter than a wall on its own.
               {"recess", "0,0 20,0 20,10 13,10 13,9.2 7,9.2 7,10 0,10", 8}};
  for (const Case& k : cases) {
    Extracted x = DeriveAndExtract(dir, k.name, block, k.lot);
    ASSERT_TRUE(x.e.massing_kept) << k.name << ": " << x.e.stages.back().summary;
    // Every corner of the lot is a corner of the footprint.
    HasTheLotsCorners(x, k.lot, k.corners, 1e-6, k.name);
    DerivesItsInput(x, k.name);
  }
  // An L whose inner face (its third edge's) has a door: that face and the
  // other one facing the same way differ, so comp(f) takes each by its index.
  {
    const std::string door =
        std::string(
            "@StartRule\nLot --> extrude(6) comp(f) { 3 : Entrance | side : Wall | top : Roof. | bottom : NIL }\n") +
        kBlockWall +
        "Entrance --> split(x) { ~1 : Wall | 2 : split(y) { 2.5 : t(0, 0, -0.3) Door. | ~1 : Plaster. } | ~1 : Wall "
        "}\n";
    Extracted x = DeriveAndExtract(dir, "door", door, "0,0 20,0 20,8 8,8 8,18 0,18");
    ASSERT_TRUE(x.e.massing_kept) << x.e.stages.back().summary;
    EXPECT_EQ(x.e.massing.outline.size(), 6u);
    std::ifstream in(x.grammar);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_TRUE(std::regex_search(text, std::regex("comp\\(f\\)[^}]*\\b[1-6] : "))) << text;
    DerivesItsInput(x, "door");
  }
  // Two blocks 5 m apart on one lot: neither a rectangle nor one polygon.
  const std::string apart = std::string("@StartRule\nLot --> split(x) { 8 : Block | 5 : NIL | ~1 : Block }\n") +
                            "Block --> extrude(6) comp(f) { side : Wall | top : Roof. | bottom : NIL }\n" + kBlockWall;
  Extracted x = DeriveAndExtract(dir, "apart", apart, "0,0 30,0 30,10 0,10");
  EXPECT_FALSE(x.e.massing_kept);
  EXPECT_NE(x.e.massing.why.find("more than one footprint"), std::string::npos) << x.e.massing.why;
}

// A block whose walls are two storeys of different colours (no one colour
// or projected texture shows a face): each face is cut into its two walls,
// every face is one facade rule (`side`), no face becomes an asset of its
// own, and widened by --scope it is the source on the widened lot.
TEST(Footprints, FacesOfUnlikeWallsAreCutIntoThem) {
  const fs::path dir = TestDir();
  const std::string block =
      "@StartRule\nLot --> extrude(7) comp(f) { side : Wall | top : Roof. | bottom : NIL }\n"
      "Wall --> split(y) { ~1 : color(\"#b03030\") Lower. | 2.5 : color(\"#3030b0\") Upper. }\n";
  Extracted x = DeriveAndExtract(dir, "storeys", block, "0,0 12,0 12,8 0,8");
  ASSERT_TRUE(x.e.massing_kept) << x.e.stages.back().summary;
  std::ifstream in(x.grammar);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(std::regex_search(text, std::regex("comp\\(f\\) \\{ side : (\\w+) \\|"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex("split\\(y\\) \\{ ~[0-9.]+ : [^|]*\\| 2\\.5 : "))) << text;
  for (const auto& e : fs::directory_iterator(dir / "storeys" / "assets" / "storeys")) {
    EXPECT_EQ(e.path().filename().string().find("Facade"), std::string::npos) << e.path();
  }
  DerivesItsInput(x, "storeys");
  WidenedLikeItsSource(x, dir, "storeys");
}

// A box standing on a flat roof with a sign on its side (its child in the
// instance tree): the flat roof does not derive it, so it is placed as it
// is, and its rule places the sign; the sign, classified with the roof
// before, is not placed a second time (each triangle derived once).
TEST(Footprints, APartOnTheRoofIsPlacedOnceWithItsChildren) {
  const fs::path dir = TestDir();
  const std::string block =
      "@StartRule\nLot --> extrude(6) comp(f) { side : Wall | top : Top | bottom : NIL }\n"
      "Wall --> color(\"#cccccc\")\n"
      "Top --> [ color(\"#888888\") Deck. ] t(3, 0, 2) s(4, 2, 3) Plant\n"
      "Plant --> [ primitiveCube() color(\"#555555\") Box. ] t(0, 0.2, 0) s(scope.sx, 1.2, 0) t(0, 0, -0.01) "
      "primitiveQuad() color(\"#aa2222\") Sign.\n";
  Extracted x = DeriveAndExtract(dir, "plant", block, "0,0 12,0 12,8 0,8");
  ASSERT_TRUE(x.e.massing_kept) << x.e.stages.back().summary;
  EXPECT_EQ(x.e.massing.residual.size(), 1u);
  std::unique_ptr<ir::Program> ex = Compile(x.grammar, true);
  ASSERT_TRUE(ex);
  EXPECT_EQ(DeriveOn(*ex, RecordedStart(*ex)).triangle_count(), x.input.triangle_count());
  DerivesItsInput(x, "plant");
}

// A block with a balcony before a recessed door on each upper storey, whose slab
// and railing stand out across the door and the wall beside it, and a ledge
// round the building on each storey that meets its neighbours at the
// corners: the ledges are parts of their faces, not rings round the mass; the
// balcony is pushed before a split of the door and the wall beside it, so
// the wall behind the railing is derived; and the grammar derives the block
// again. (The massing form is asked for: its derivation welds the railing's
// three sides, which the input has apart, so extracting it again does not
// give the same values, and `auto` keeps the placement form. Nor does it
// widen like its source yet: the railing's sides, edge-on to the face, pin
// the cells beside the balcony to fixed widths.)
TEST(Footprints, PartsStandingOutBeforeTheWallAreLaidOverIt) {
  const fs::path dir = TestDir();
  const std::string block =
      "@StartRule\nLot --> extrude(9) comp(f) { front : Front | side : Wall | top : Roof. | bottom : NIL }\n"
      "Wall --> split(y) { { ~3 : Storey }* }\n"
      "Storey --> split(y) { ~1 : Plaster. | 0.3 : extrude(0.25) Ledge. }\n"
      "Front --> split(y) { 3 : Storey | { ~3 : FrontStorey }* }\n"
      "FrontStorey --> split(y) { ~1 : split(x) { ~1 : Plaster. | 3 : Balcony | ~1 : Plaster. } | 0.3 : extrude(0.25) "
      "Ledge. }\n"
      "Balcony --> [ s('1, 1.1, 1.2) primitiveCube() split(y) { 0.15 : Slab. | ~1 : comp(f) { front : Rail. | left : "
      "Rail. | right : Rail. | all : NIL } } ] split(x) { ~1 : Plaster. | 1.1 : split(y) { 2.2 : t(0, 0, -0.1) Door. | "
      "~1 : Plaster. } | ~1 : Plaster. }\n";
  extract::ExtractOptions options;
  options.massing_force = true;
  Extracted x = DeriveAndExtract(dir, "balcony", block, "0,0 14,0 14,10 0,10", options);
  ASSERT_TRUE(x.e.massing_kept) << x.e.stages.back().summary;
  EXPECT_TRUE(x.e.massing.residual.empty()) << x.e.massing.residual.size() << " parts placed as they are";
  const std::string text = test::ReadText(x.grammar);
  // The slab pushed, then the door split between walls.
  EXPECT_TRUE(std::regex_search(text, std::regex("Slab \\][^|]*split\\(x\\) \\{"))) << text;
  DerivesItsInput(x, "balcony");
}

// Blocks on convex lots with slanted edges (a regular octagon, a long
// hexagon, a trapezoid): the footprint found is the lot's polygon, corner for
// corner, the grammar written derives the block again, and widened by
// --scope (along its lot's first edge) it is the source derived on that
// widened lot: every face stretches with its edge.
TEST(Footprints, ConvexLotsWithSlantedEdgesComeBackAsTheirPolygon) {
  const fs::path dir = TestDir();
  const std::string block =
      std::string("@StartRule\nLot --> extrude(6) comp(f) { side : Wall | top : Roof. | bottom : NIL }\n") + kBlockWall;
  std::string octagon;
  for (int k = 0; k < 8; ++k) {
    const double a = (22.5 + 45.0 * k) * 3.14159265358979323846 / 180;
    octagon += fmt::format("{}{:.6f},{:.6f}", k ? " " : "", 8 * std::cos(a), 8 * std::sin(a));
  }
  struct Case {
    const char* name;
    std::string lot;
    size_t corners;
  } cases[] = {
      {"octagon", octagon, 8}, {"hexagon", "0,0 12,0 16,5 12,10 0,10 -4,5", 6}, {"trapezoid", "0,0 14,0 10,9 0,9", 4}};
  for (const Case& k : cases) {
    Extracted x = DeriveAndExtract(dir, k.name, block, k.lot);
    ASSERT_TRUE(x.e.massing_kept) << k.name << ": " << x.e.stages.back().summary;
    EXPECT_EQ(x.e.massing.footprint, extract::Footprints::Convex) << k.name;
    HasTheLotsCorners(x, k.lot, k.corners, 1e-4, k.name);
    DerivesItsInput(x, k.name);
    WidenedLikeItsSource(x, dir, k.name);
  }
}

// More CGA-style sources (bench/grammars/, examples/): each comes back in the
// massing form with its roof operation, and derives like its source on a
// wider, a deeper and another lot and two storeys taller (Chamfer <= 0.5 %,
// Hausdorff <= 2 % of the diagonal: the targets of issue #14).
struct SourceCase {
  const char* path;
  double w, d;
  const char* roof;         // the operation the extracted grammar must use, or ""
  const char* taller_attr;  // the source's, and its value two storeys taller
  double taller_value, taller_eave;
  bool instance_nodes;
  // A lot that is not the w x d rectangle ("x,z x,z ..." inside it), and the
  // corners the extracted footprint must have.
  const char* lot = nullptr;
  size_t corners = 4;
  double bay_width = 0;  // the source's, which the extracted `bay_width` must be (0: not asked)
};

// The source's lot, or the w x d rectangle, stretched by (sx, sz).
StartShape SourceLot(const SourceCase& k, double sx, double sz) {
  if (!k.lot) return LotOf(k.w * sx, k.d * sz);
  std::string text;
  std::istringstream in(k.lot);
  for (std::string pair; in >> pair;) {
    const size_t comma = pair.find(',');
    text += fmt::format("{}{},{}", text.empty() ? "" : " ", std::stod(pair.substr(0, comma)) * sx,
                        std::stod(pair.substr(comma + 1)) * sz);
  }
  StartShape s;
  std::string error;
  EXPECT_TRUE(ParseLot(text, {}, s.footprint, error)) << error;
  return s;
}

class Recovered : public testing::TestWithParam<SourceCase> {};

TEST_P(Recovered, InTheMassingFormAndGeneralizesLikeItsSource) {
  const SourceCase& k = GetParam();
  fs::path dir = TestDir();
  std::unique_ptr<ir::Program> src = Compile(std::string(SG_SOURCE_DIR) + "/" + k.path);
  ASSERT_TRUE(src);
  Mesh input = DeriveOn(*src, SourceLot(k, 1, 1));
  std::string glb = (dir / "model.glb").string(), error;
  ExportOptions eo;
  eo.instance_nodes = k.instance_nodes;
  ASSERT_TRUE(WriteMesh(input, glb, MeshFormat::Glb, error, eo)) << error;
  extract::Extraction e;
  const extract::ExtractOptions defaults;
  ASSERT_TRUE(extract::Extract(glb, (dir / "out").string(), defaults, e, error)) << error;
  ASSERT_TRUE(e.massing_kept) << e.stages.back().summary;
  EXPECT_EQ(e.massing.outline.size(), k.corners);
  std::unique_ptr<ir::Program> ex = Compile((dir / "out" / "model.sg").string(), true);
  ASSERT_TRUE(ex);
  std::ifstream in(dir / "out" / "model.sg");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The facade most sides have is comp(f)'s `side`, after the sides that
  // differ (the door side of the hip and shed houses). cga_style's four
  // facades differ (its windows are a stochastic choice), so none is.
  if (std::string(k.path).find("cga_style") == std::string::npos) {
    EXPECT_TRUE(std::regex_search(text, std::regex("comp\\(f\\) \\{[^}]*\\bside : [A-Za-z0-9]+\\s*\\|\\s*top : ")))
        << text;
  }
  // The row block's ground floor is a row of houses, each a window, a door
  // and a window: one repeat of that period, at the source's house width.
  if (std::string(k.path).find("row_block") != std::string::npos) {
    EXPECT_TRUE(std::regex_search(text, std::regex("\\{ \\{ ~unit_width : Unit \\}\\* \\}"))) << text;
    EXPECT_NE(text.find("attr unit_width = 6\n"), std::string::npos) << text;
  }
  // The bays' width is the source's (a round number that lays every face's
  // bays as they were, one attr for the storeys' and the ground floor's
  // bays), and the rules of one label name (Glass, Glass2) that place one
  // asset are one rule (a door and a window that place one box stay two).
  if (k.bay_width > 0) {
    EXPECT_NE(text.find(fmt::format("attr bay_width = {}\n", k.bay_width)), std::string::npos) << text;
    EXPECT_EQ(text.find("attr bay_width_2 = " + fmt::format("{}\n", k.bay_width)), std::string::npos) << text;
  }
  std::set<std::string> placed;
  const std::regex asset_rule("([A-Za-z]+)[0-9]* --> (i\\(\"[^\"]+\"\\))");
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_match(line, m, asset_rule)) {
      EXPECT_TRUE(placed.insert(m[1].str() + " " + m[2].str()).second) << line << " twice in\n" << text;
    }
  }
  // The office grid's panes (shop windows of two widths, windows) are one
  // rule and asset, and its frames another.
  if (std::string(k.path).find("office_grid") != std::string::npos) {
    EXPECT_EQ(placed.size(), 2u) << text;
  }
  if (*k.roof) {
    EXPECT_STREQ(extract::RoofName(e.massing.roof), k.roof);
  }
  struct Shape {
    double sx, sz;
    bool taller;
  } shapes[] = {{1.5, 1, false}, {1, 1.5, false}, {0.8, 1.3, false}, {1, 1, true}};
  for (const Shape& sh : shapes) {
    std::vector<std::pair<std::string, double>> sa, ea;
    if (sh.taller) {
      sa.push_back({k.taller_attr, k.taller_value});
      ea.push_back({"wall_height", k.taller_eave});
    }
    Mesh a = DeriveOn(*src, SourceLot(k, sh.sx, sh.sz), sa);
    Mesh b = DeriveOn(*ex, ScopeStart(*ex, {k.w * sh.sx, 1, k.d * sh.sz}), ea);
    auto [chamfer, hausdorff] = Distance(a, b);
    EXPECT_LE(chamfer, 0.5) << sh.sx << " x " << sh.sz << (sh.taller ? " taller" : "");
    EXPECT_LE(hausdorff, 2.0) << sh.sx << " x " << sh.sz << (sh.taller ? " taller" : "");
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sources, Recovered,
    testing::Values(SourceCase{"bench/grammars/hip_house.sg", 14, 10, "roofHip", "wall_height", 9.6, 9.6, false},
                    SourceCase{"bench/grammars/shed_house.sg", 10, 7, "roofShed", "wall_height", 10.5, 10.5, false,
                               nullptr, 4, 2.5},
                    SourceCase{"bench/grammars/row_block.sg", 30, 9, "roofGable", "floors", 5, 14.5, false},
                    SourceCase{"bench/grammars/office_grid.sg", 24, 15, "flat", "floors", 7, 26.8, true, nullptr, 4, 3},
                    SourceCase{"bench/grammars/office_grid.sg", 24, 15, "flat", "floors", 7, 26.8, false, nullptr, 4,
                               3},
                    SourceCase{"examples/cga_style.sg", 10, 10, "", "Nbr_of_floors", 6, 19.2, false},
                    SourceCase{"bench/grammars/hip_house.sg", 14, 10, "roofHip", "wall_height", 9.6, 9.6, true},
                    // Not a rectangle: the footprint is the polygon its walls enclose.
                    SourceCase{"bench/grammars/l_block.sg", 20, 18, "flat", "floors", 5, 15, false,
                               "0,0 20,0 20,8 8,8 8,18 0,18", 6},
                    SourceCase{"bench/grammars/l_block.sg", 20, 18, "flat", "floors", 5, 15, true,
                               "0,0 20,0 20,8 8,8 8,18 0,18", 6}),
    [](const testing::TestParamInfo<SourceCase>& i) {
      std::string n = fs::path(i.param.path).stem().string();
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n + (i.param.instance_nodes ? "_instances" : "");
    });

INSTANTIATE_TEST_SUITE_P(Nodes, GableHouse, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& i) { return i.param ? "PerInstance" : "PerTerminal"; });

}  // namespace
}  // namespace sg
