// The extractor on models with known answers: grammars from examples/ are
// derived, the meshes extracted, and the extracted grammar must recover the
// structure (floors, tiles per floor, the window pattern, the twist) and
// derive back to the same geometry. Also the invariances the labelling
// promises, the parameters, and Γ of hand-written grammars.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "bench/pane_facade.h"
#include "compiler/check/check.h"
#include "driver/lots.h"
#include "extractor/extract.h"
#include "extractor/guide.h"
#include "runtime/export/export.h"
#include "test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;
using extract::Extraction;
using geo::Vec3;

fs::path TestDir() {
  fs::path dir = fs::path(testing::TempDir()) / "extract" / testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Derives a grammar file of examples/ on the given footprints (none: its
// .geojson lots) and writes it as GLB, with one node per terminal instance
// when `instance_nodes`, else one per terminal.
std::string DeriveExample(const std::string& name, const std::vector<std::string>& lots, const fs::path& dir,
                          bool instance_nodes = false) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(std::string(SG_SOURCE_DIR) + "/examples/" + name + ".sg", diags);
  EXPECT_FALSE(diags.has_errors());
  std::vector<StartShape> starts;
  for (const std::string& lot : lots) {
    StartShape s;
    std::string error;
    EXPECT_TRUE(ParseLot(lot, {}, s.footprint, error)) << error;
    starts.push_back(s);
  }
  if (lots.empty()) {
    std::string error;
    EXPECT_TRUE(LoadGeoJsonLots(std::string(SG_SOURCE_DIR) + "/examples/" + name + ".geojson", *c.program, starts, error))
        << error;
  }
  DeriveResult r = Derive(*c.program, starts, {});
  EXPECT_TRUE(r.ok());
  std::string path = (dir / (name + ".glb")).string(), error;
  ExportOptions options;
  options.instance_nodes = instance_nodes;
  EXPECT_TRUE(WriteMesh(r.mesh, path, MeshFormat::Glb, error, options)) << error;
  return path;
}

Extraction ExtractFile(const std::string& path, const fs::path& out, const extract::ExtractOptions& o) {
  Extraction e;
  std::string error;
  EXPECT_TRUE(extract::Extract(path, out.string(), o, e, error)) << error;
  return e;
}

Extraction ExtractFile(const std::string& path, const fs::path& out) {
  static const extract::ExtractOptions kDefaults;
  return ExtractFile(path, out, kDefaults);
}

const extract::LabelRule* RuleNamed(const Extraction& e, const std::string& name) {
  for (const extract::LabelRule& r : e.discovery.rules) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

// Patterns of a label anywhere in the reachable rules.
std::vector<const extract::Pattern*> PatternsOf(const Extraction& e, const std::string& child) {
  std::vector<const extract::Pattern*> out;
  const extract::LabelRule* c = RuleNamed(e, child);
  if (c == nullptr) return out;
  for (int l : extract::ReachableLabels(e.discovery)) {
    for (const extract::Pattern& p : e.discovery.rules[static_cast<size_t>(l)].patterns) {
      if (p.label == c->label) out.push_back(&p);
    }
  }
  return out;
}

// The largest distance from a vertex of `a` to the nearest vertex of `b`
// (a uniform grid over b): the extracted grammar's mesh is made of the same
// triangles placed again, so its vertices must coincide with the input's.
double VertexDistance(const Mesh& a, const Mesh& b, double cell) {
  auto key = [cell](double x, double y, double z) {
    return std::make_tuple(static_cast<int64_t>(std::floor(x / cell)), static_cast<int64_t>(std::floor(y / cell)),
                           static_cast<int64_t>(std::floor(z / cell)));
  };
  std::map<std::tuple<int64_t, int64_t, int64_t>, std::vector<size_t>> grid;
  for (size_t i = 0; i < b.vertex_count(); ++i) {
    grid[key(b.positions[3 * i], b.positions[3 * i + 1], b.positions[3 * i + 2])].push_back(i);
  }
  double worst = 0;
  for (size_t i = 0; i < a.vertex_count(); ++i) {
    double x = a.positions[3 * i], y = a.positions[3 * i + 1], z = a.positions[3 * i + 2];
    auto [kx, ky, kz] = key(x, y, z);
    double best = 1e300;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({kx + dx, ky + dy, kz + dz});
          if (it == grid.end()) continue;
          for (size_t j : it->second) {
            double ex = x - b.positions[3 * j], ey = y - b.positions[3 * j + 1], ez = z - b.positions[3 * j + 2];
            best = std::min(best, std::sqrt(ex * ex + ey * ey + ez * ez));
          }
        }
      }
    }
    worst = std::max(worst, best);
  }
  return worst;
}

Mesh ReadMesh(const std::string& path) {
  IndexedMesh m;
  std::string error;
  EXPECT_TRUE(LoadIndexedMesh(path, m, error)) << error;
  Mesh out;
  for (const Vec3& p : m.positions) {
    out.positions.push_back(static_cast<float>(p.x));
    out.positions.push_back(static_cast<float>(p.y));
    out.positions.push_back(static_cast<float>(p.z));
  }
  return out;
}

// The extracted grammar, derived on its own start shape, gives back the
// input: the same triangle count, and every vertex of each within `tol` of
// one of the other's.
void ExpectReproduces(const std::string& input, const Extraction& e, const fs::path& out, double tol) {
  std::string grammar = (out / (fs::path(input).stem().string() + ".sg")).string();
  extract::GrammarValues g;
  DeriveResult derived;
  std::string error;
  ASSERT_TRUE(extract::EvaluateFile(grammar, g, error, &derived)) << error;
  EXPECT_EQ(derived.mesh.triangle_count(), e.model.triangles.size());
  Mesh in = ReadMesh(input);
  double cell = std::max(tol * 4, 1e-3);
  EXPECT_LT(VertexDistance(in, derived.mesh, cell), tol);
  EXPECT_LT(VertexDistance(derived.mesh, in, cell), tol);
}

TEST(ExtractParams, SetChecksNamesNumbersAndBounds) {
  extract::Params p;
  std::string error;
  EXPECT_TRUE(p.Set("geo=0.1", error)) << error;
  EXPECT_DOUBLE_EQ(p[extract::ParamId::Geo], 0.1);
  EXPECT_TRUE(p.Set("theta_dir=30", error)) << error;
  EXPECT_DOUBLE_EQ(p[extract::ParamId::Dir], 30);
  EXPECT_TRUE(p.Set("pat=3.4", error));
  EXPECT_DOUBLE_EQ(p[extract::ParamId::Pat], 3);  // an integer parameter
  EXPECT_FALSE(p.Set("geo=9", error));
  EXPECT_NE(error.find("outside its range"), std::string::npos);
  EXPECT_FALSE(p.Set("geo=x", error));
  EXPECT_FALSE(p.Set("bogus=1", error));
  EXPECT_NE(error.find("unknown parameter"), std::string::npos);
  EXPECT_FALSE(p.Set("geo", error));
  std::string table = extract::ParamTable();
  for (int i = 0; i < extract::kParamCount; ++i) {
    const extract::ParamInfo& info = extract::InfoOf(static_cast<extract::ParamId>(i));
    EXPECT_NE(table.find(info.name), std::string::npos);
    EXPECT_LE(info.lo, info.def);
    EXPECT_LE(info.def, info.hi);
  }
}

// docs/extractor.md documents every parameter with its default and range.
TEST(ExtractParams, DocumentedInDocs) {
  std::ifstream in(std::string(SG_SOURCE_DIR) + "/docs/extractor.md");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string doc = ss.str();
  for (int i = 0; i < extract::kParamCount; ++i) {
    const extract::ParamInfo& info = extract::InfoOf(static_cast<extract::ParamId>(i));
    std::string row = fmt::format("| `{}` | {} | {} | [{}, {}] |", info.name, info.stage, info.def, info.lo, info.hi);
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/extractor.md lacks the row " << row;
  }
}

// A box of the given size, turned `yaw` degrees about y and moved, written as
// its own part; `fine` splits the top face into four triangles instead of two.
void AddBox(extract::Model& m, Vec3 size, double yaw, Vec3 at, bool fine, bool flip_diagonals) {
  uint32_t part = static_cast<uint32_t>(m.part_names.size());
  m.part_names.push_back("box" + std::to_string(part));
  double c = std::cos(yaw * M_PI / 180), s = std::sin(yaw * M_PI / 180);
  uint32_t base = static_cast<uint32_t>(m.positions.size());
  for (int i = 0; i < 8; ++i) {
    Vec3 l{(i & 1) ? size.x : 0, (i & 2) ? size.y : 0, (i & 4) ? size.z : 0};
    m.positions.push_back(Vec3{c * l.x + s * l.z, l.y, -s * l.x + c * l.z} + at);
  }
  auto quad = [&](int a, int b, int cc, int d) {
    if (flip_diagonals) {
      m.triangles.push_back({base + a, base + b, base + d});
      m.triangles.push_back({base + b, base + cc, base + d});
    } else {
      m.triangles.push_back({base + a, base + b, base + cc});
      m.triangles.push_back({base + a, base + cc, base + d});
    }
  };
  quad(0, 2, 3, 1);
  quad(4, 5, 7, 6);
  quad(0, 1, 5, 4);
  quad(0, 4, 6, 2);
  quad(1, 3, 7, 5);
  if (fine) {
    // The top face 2-6-7-3 as four triangles around its centre.
    uint32_t mid = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back((m.positions[base + 2] + m.positions[base + 7]) * 0.5);
    int ring[4] = {2, 6, 7, 3};
    for (int k = 0; k < 4; ++k) {
      m.triangles.push_back({base + static_cast<uint32_t>(ring[k]), base + static_cast<uint32_t>(ring[(k + 1) % 4]), mid});
    }
  } else {
    quad(2, 6, 7, 3);
  }
  while (m.triangle_part.size() < m.triangles.size()) m.triangle_part.push_back(part);
}

void Finish(extract::Model& m) {
  for (const Vec3& p : m.positions) m.bounds.Add(p);
  m.diagonal = geo::Length(m.bounds.max - m.bounds.min);
  for (const auto& t : m.triangles) {
    m.area += 0.5 * geo::Length(geo::Cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
  }
}

// Boxes written as one part of the file (one mesh, welded together).
extract::Model OneMeshOfBoxes(const std::vector<std::pair<Vec3, Vec3>>& boxes) {
  extract::Model m;
  for (const auto& [size, at] : boxes) AddBox(m, size, 0, at, false, false);
  m.part_names = {"boxes"};
  m.triangle_part.assign(m.triangles.size(), 0);
  Finish(m);
  return m;
}

size_t ComponentsOf(const extract::Model& m, double weld = -1) {
  extract::Params p;
  p[extract::ParamId::Num] = 1.5;  // no region growing
  if (weld >= 0) p[extract::ParamId::Weld] = weld;
  return extract::Segment(m, p).components.size();
}

// Closed solids that meet along an edge (ledges at a building's corner) or a
// face (fins side by side) are parts of their own, though welding gives them
// common vertices; a weld wide enough to close a gap between two still joins
// them, and triangles that share one corner (no solid met) stay one part.
TEST(ExtractSegment, SolidsThatMeetAreSeparateParts) {
  const Vec3 unit{1, 1, 1};
  EXPECT_EQ(ComponentsOf(OneMeshOfBoxes({{unit, {0, 0, 0}}, {unit, {1, 0, 1}}})), 2u);  // along an edge
  EXPECT_EQ(ComponentsOf(OneMeshOfBoxes({{unit, {0, 0, 0}}, {unit, {1, 0, 0}}})), 2u);  // face to face
  EXPECT_EQ(ComponentsOf(OneMeshOfBoxes({{unit, {0, 0, 0}}, {unit, {1, 0, 0}}, {unit, {2, 0, 0}}})), 3u);
  // Sharing one corner and no edge, they join there as any shared vertex does.
  EXPECT_EQ(ComponentsOf(OneMeshOfBoxes({{unit, {0, 0, 0}}, {unit, {1, 1, 1}}})), 1u);
  const extract::Model gap = OneMeshOfBoxes({{unit, {0, 0, 0}}, {unit, {1.0001, 0, 0}}});
  EXPECT_EQ(ComponentsOf(gap), 2u);
  EXPECT_EQ(ComponentsOf(gap, 1e-4), 1u);  // welded across the gap: joined, as the weld asks
  // A bow tie: two triangles sharing one vertex.
  extract::Model tie;
  tie.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  tie.triangles = {{0, 1, 2}, {0, 3, 4}};
  tie.part_names = {"tie"};
  tie.triangle_part = {0, 0};
  Finish(tie);
  EXPECT_EQ(ComponentsOf(tie), 1u);
}

TEST(ExtractSegment, LabelsIgnorePlacementYawAndTriangulation) {
  extract::Model m;
  AddBox(m, {1.2, 2.0, 0.3}, 0, {0, 0, 0}, false, false);
  AddBox(m, {1.2, 2.0, 0.3}, 37, {20, 1, 5}, true, true);      // moved, turned, triangulated otherwise
  AddBox(m, {1.2, 2.0, 0.3}, 90, {-15, 3, -4}, false, true);   // a quarter turn
  AddBox(m, {1.2, 2.6, 0.3}, 0, {5, 0, 0}, false, false);      // taller: another label
  Finish(m);
  extract::Params p;
  p[extract::ParamId::Num] = 1.5;  // no region growing: each box is a part
  extract::Segmentation seg = extract::Segment(m, p);
  ASSERT_EQ(seg.components.size(), 4u);
  std::map<uint32_t, int> label_of_part;
  for (const extract::Component& c : seg.components) label_of_part[c.main_part] = c.label;
  EXPECT_EQ(label_of_part[0], label_of_part[1]);
  EXPECT_EQ(label_of_part[0], label_of_part[2]);
  EXPECT_NE(label_of_part[0], label_of_part[3]);
  EXPECT_EQ(seg.labels, 2);
  // The frames recover the turn (up to the box's symmetry) and the size.
  for (const extract::Component& c : seg.components) {
    if (c.main_part != 1) continue;
    EXPECT_NEAR(c.frame.size.x, 1.2, 1e-9);
    EXPECT_NEAR(c.frame.size.y, 2.0, 1e-9);
    EXPECT_NEAR(c.frame.size.z, 0.3, 1e-9);
    double yaw = std::fmod(c.frame.yaw - 37 + 720, 180.0);
    EXPECT_TRUE(std::fabs(yaw) < 1e-6 || std::fabs(yaw - 180) < 1e-6) << c.frame.yaw;
  }
}

TEST(ExtractSynthetic, OfficeTowerFloorsAndTilesPerFloor) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("office_tower", {"0,0 30,0 30,20 0,20"}, dir);
  Extraction e = ExtractFile(glb, dir / "out");
  // 14 floors of windows: 10 tiles of 3 m on the 30 m facades, 7 of 20/7 m on
  // the 20 m ones, every 3.6 m up; one 2-D grid per facade.
  int long_grids = 0, short_grids = 0, windows = 0;
  for (const char* name : {"Glass", "Glass2"}) {
    const extract::LabelRule* r = RuleNamed(e, name);
    ASSERT_NE(r, nullptr) << name;
    windows += r->instances;
    for (const extract::Pattern* p : PatternsOf(e, name)) {
      ASSERT_EQ(p->dims, 2);
      EXPECT_EQ(p->axis[1], 1);  // rows are floors
      EXPECT_EQ(p->count[1], 14);
      EXPECT_NEAR(p->step[1], 3.6, 1e-3);
      if (p->count[0] == 10) {
        EXPECT_NEAR(p->step[0], 3.0, 1e-3);
        ++long_grids;
      } else {
        EXPECT_EQ(p->count[0], 7);
        EXPECT_NEAR(p->step[0], 20.0 / 7, 1e-3);
        ++short_grids;
      }
    }
  }
  EXPECT_EQ(windows, 476);  // as many as the source grammar made
  EXPECT_EQ(long_grids, 2);
  EXPECT_EQ(short_grids, 2);
  // Every terminal of the source is a rule of the extracted grammar.
  for (const char* t : {"Column", "Cornice", "Deck", "Fin", "Glass", "Panel", "Parapet", "PlantRoom", "Sign", "Storefront"}) {
    EXPECT_NE(RuleNamed(e, t), nullptr) << t;
  }
  ExpectReproduces(glb, e, dir / "out", 1e-3);
}

TEST(ExtractSynthetic, RotatingTowerKeepsItsTwist) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("rotating_tower", {"0,0 18,0 18,18 0,18"}, dir);
  Extraction e = ExtractFile(glb, dir / "out");
  std::vector<const extract::Pattern*> slabs = PatternsOf(e, "Slab");
  ASSERT_EQ(slabs.size(), 1u);
  EXPECT_EQ(slabs[0]->count[0], 36);  // floors
  EXPECT_NEAR(slabs[0]->step[0], 3.4, 1e-3);      // floor height
  EXPECT_NEAR(slabs[0]->yaw_step, 2.5, 1e-3);     // twist per floor
  EXPECT_EQ(e.values.alphabet, 2);
  ExpectReproduces(glb, e, dir / "out", 1e-3);
}

TEST(ExtractSynthetic, RowHousesWindowsAndDoors) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("row_houses", {}, dir);
  Extraction e = ExtractFile(glb, dir / "out");
  const extract::LabelRule* glass = RuleNamed(e, "Glass");
  const extract::LabelRule* door = RuleNamed(e, "Door");
  ASSERT_NE(glass, nullptr);
  ASSERT_NE(door, nullptr);
  EXPECT_EQ(glass->instances, 181);  // the source's terminal counts
  EXPECT_EQ(door->instances, 6);
  // Each house's windows are found as rows or grids, not one by one.
  size_t placed = 0;
  for (const extract::Pattern* p : PatternsOf(e, "Glass")) placed += p->members.size();
  EXPECT_GT(placed, 150u);
  ExpectReproduces(glb, e, dir / "out", 1e-3);
}

TEST(ExtractSynthetic, LargerStartShapeGivesMoreWindowsNotWiderOnes) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("office_tower", {"0,0 30,0 30,20 0,20"}, dir);
  Extraction e = ExtractFile(glb, dir / "out");
  std::string grammar = (dir / "out" / "office_tower.sg").string();
  DiagnosticEngine diags;
  Compilation c = CompileFile(grammar, diags);
  ASSERT_FALSE(diags.has_errors());
  // The tower is a massing: its lot is the start shape, the height an attr.
  ASSERT_FALSE(c.program->start_lot.empty());
  const std::string text = test::ReadText(grammar);
  const std::string key = "attr wall_height = ";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const double wall_height = std::stod(text.substr(at + key.size()));
  const std::optional<Vec3> sc = RecordedScope(*c.program);
  ASSERT_TRUE(sc.has_value());
  auto count = [&](Vec3 box, double height_scale) {
    StartShape s = ScopeStart(*c.program, box);
    s.attrs.push_back({"wall_height", ir::Value::Float(wall_height * height_scale)});
    DeriveResult r = Derive(*c.program, {s}, {});
    EXPECT_TRUE(r.ok());
    MeshSummary sum = Summarize(r.mesh);
    return test::Terminals(sum, "Glass") + test::Terminals(sum, "Glass2");
  };
  uint64_t base = count(*sc, 1);
  EXPECT_EQ(base, 476u);
  // Half as wide again and a third taller: more tiles and floors.
  uint64_t bigger = count({sc->x * 1.5, sc->y, sc->z}, 1.33);
  EXPECT_GT(bigger, base + 100);
}

TEST(ExtractSynthetic, GrammarIsFormattedAndRecordsItsOrigin) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("rotating_tower", {"0,0 18,0 18,18 0,18"}, dir);
  extract::ExtractOptions o;
  std::string error;
  ASSERT_TRUE(o.params.Set("geo=0.1", error));
  Extraction e = ExtractFile(glb, dir / "out", o);
  std::string grammar = (dir / "out" / "rotating_tower.sg").string();
  std::string cmd = std::string(SG_BINARY) + " fmt --check " + grammar + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "the extracted grammar is not in canonical form";
  DiagnosticEngine diags;
  Compilation c = CompileFile(grammar, diags);
  ASSERT_FALSE(diags.has_errors());
  EXPECT_EQ(c.program->extracted_source, "rotating_tower.glb");
  std::map<std::string, double> theta(c.program->extracted_params.begin(), c.program->extracted_params.end());
  EXPECT_EQ(theta.size(), static_cast<size_t>(extract::kParamCount));
  EXPECT_DOUBLE_EQ(theta["geo"], 0.1);
  for (const extract::AssetOut& a : e.emitted.assets) EXPECT_TRUE(fs::exists(dir / "out" / a.path)) << a.path;
}

// Extracts a model built by the test into `dir`, with region growing off
// when `one_part_per_box` (each box stays one part).
void ExtractScene(const extract::Model& m, const fs::path& dir, bool one_part_per_box, extract::Extraction& e) {
  std::string error;
  extract::ExtractOptions options;
  if (one_part_per_box) options.params[extract::ParamId::Num] = 1.5;
  ASSERT_TRUE(extract::ExtractModel(m, 0, dir.string(), options, e, error)) << error;
}

// Four cabinets of one label, each with four knobs at its corners; one has a
// fifth knob in its middle. Subtree similarity (θ_sub) keeps them one label,
// and the grammar gives every cabinet its representative's children: the
// fifth knob must still be derived (at the root, where it is), and no cabinet
// may gain one the input does not have.
TEST(ExtractSynthetic, AChildNotEveryInstanceHasIsKept) {
  extract::Model m;
  m.path = "cabinets.obj";
  for (int k = 0; k < 4; ++k) {
    Vec3 at{5.0 * k, 0, 0};
    AddBox(m, {2, 2, 1}, 0, at, false, false);
    for (int q = 0; q < 4; ++q) {
      AddBox(m, {0.3, 0.3, 0.3}, 0, at + Vec3{(q & 1) ? 1.5 : 0.2, (q & 2) ? 1.5 : 0.2, 0.35}, false, false);
    }
  }
  AddBox(m, {0.3, 0.3, 0.3}, 0, Vec3{15, 0, 0} + Vec3{0.85, 0.85, 0.35}, false, false);
  Finish(m);
  fs::path dir = TestDir();
  extract::Extraction e;
  ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, false, e));
  int cabinets = 0;
  for (const extract::LabelRule& r : e.discovery.rules) {
    if (r.instances == 4 && !r.terminal()) cabinets = r.instances;
  }
  EXPECT_EQ(cabinets, 4) << "the cabinets keep one label";
  EXPECT_EQ(e.discovery.lifted, 1);
  extract::GrammarValues g;
  DeriveResult derived;
  std::string error;
  ASSERT_TRUE(extract::EvaluateFile((dir / "cabinets.sg").string(), g, error, &derived)) << error;
  EXPECT_EQ(derived.mesh.triangle_count(), m.triangles.size());
  // The fifth knob's far corner is derived where the input has it.
  bool found = false;
  for (size_t v = 0; v < derived.mesh.vertex_count(); ++v) {
    Vec3 p{derived.mesh.positions[3 * v], derived.mesh.positions[3 * v + 1], derived.mesh.positions[3 * v + 2]};
    found |= geo::Length(p - Vec3{16.15, 1.15, 0.65}) < 1e-4;
  }
  EXPECT_TRUE(found);
}

// Derives an extracted grammar and expects the model back: as many
// triangles, and a derived vertex at every vertex of the model.
void ExpectDerivedIsTheModel(const extract::Model& m, const fs::path& grammar) {
  extract::GrammarValues g;
  DeriveResult derived;
  std::string error;
  ASSERT_TRUE(extract::EvaluateFile(grammar.string(), g, error, &derived)) << error;
  EXPECT_EQ(derived.mesh.triangle_count(), m.triangles.size());
  for (const Vec3& p : m.positions) {
    double nearest = 1e300;
    for (size_t v = 0; v < derived.mesh.vertex_count(); ++v) {
      Vec3 q{derived.mesh.positions[3 * v], derived.mesh.positions[3 * v + 1], derived.mesh.positions[3 * v + 2]};
      nearest = std::min(nearest, geo::Length(p - q));
    }
    EXPECT_LT(nearest, 1e-4) << "no derived vertex at " << p.x << " " << p.y << " " << p.z;
  }
}

// Members whose children differ from the representative's by more than
// float noise, in place or in size, would be derived with the
// representative's children: 4 cabinets with a knob each, the third's knob
// 5 cm to the side (within θ_sym, so the cabinets keep one label, but beyond
// θ_ins, so no row averages it back), the fourth's 6 mm wider (within θ_geo
// and θ_box, so the knobs keep one label, but beyond θ_fit). Every input vertex must be derived
// where it is.
TEST(ExtractSynthetic, AChildElsewhereOrOfAnotherSizeIsDerivedWhereItIs) {
  extract::Model m;
  m.path = "knobs.obj";
  for (int k = 0; k < 4; ++k) {
    Vec3 at{5.0 * k, 0, 0};
    AddBox(m, {2, 2, 1}, 0, at, false, false);
    AddBox(m, {k == 3 ? 0.306 : 0.3, 0.3, 0.3}, 0, at + Vec3{k == 2 ? 0.25 : 0.2, 0.2, 0.35}, false, false);
  }
  Finish(m);
  fs::path dir = TestDir();
  extract::Extraction e;
  ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, false, e));
  int cabinets = 0, knobs = 0;
  for (const extract::LabelRule& r : e.discovery.rules) {
    if (r.instances == 4) (r.mean_size.x > 1 ? cabinets : knobs) = r.instances;
  }
  EXPECT_EQ(cabinets, 4) << "the cabinets keep one label";
  EXPECT_EQ(knobs, 4) << "the knobs keep one label";
  // No member has the representative's knob alike, so every knob is placed
  // by the root.
  EXPECT_EQ(e.discovery.lifted, 4);
  ExpectDerivedIsTheModel(m, dir / "knobs.sg");
}

// Labels whose representatives are one surface scaled, however triangulated,
// share one asset: three boxes of different proportions (two triangulated
// the other way) are three labels and one asset. Two boxes with two
// opposite top corners raised, one twice as wide and triangulated the other
// way, have the same corners (scaled) and the same area, but one has a
// valley where the other has a ridge: two assets. The derived model is the
// input, vertex for vertex.
TEST(ExtractSynthetic, ScaledCopiesOfOneSurfaceShareAnAsset) {
  extract::Model m;
  m.path = "crates.obj";
  AddBox(m, {1, 1, 1}, 0, {0, 0, 0}, false, false);
  AddBox(m, {3, 0.5, 1}, 0, {4, 0, 0}, false, true);
  AddBox(m, {0.4, 2, 0.7}, 0, {9, 0, 0}, false, true);
  for (int k = 0; k < 2; ++k) {
    size_t base = m.positions.size();
    AddBox(m, {k == 0 ? 1.0 : 2.0, 1, 1}, 0, {12.0 + 4 * k, 0, 0}, false, k == 1);
    m.positions[base + 3].y += 0.3;  // top, x = 1, z = 0
    m.positions[base + 6].y += 0.3;  // top, x = 0, z = 1
  }
  Finish(m);
  fs::path dir = TestDir();
  extract::Extraction e;
  ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, false, e));
  EXPECT_EQ(e.discovery.rules.size(), 6u) << "five labels and the root";
  ASSERT_EQ(e.emitted.assets.size(), 3u);
  std::ifstream in(dir / "crates.sg");
  std::stringstream text;
  text << in.rdbuf();
  std::string grammar = text.str();
  for (const extract::AssetOut& a : e.emitted.assets) EXPECT_TRUE(fs::exists(dir / a.path)) << a.path;
  size_t uses = 0;
  for (size_t at = grammar.find(e.emitted.assets[0].path); at != std::string::npos;
       at = grammar.find(e.emitted.assets[0].path, at + 1)) {
    ++uses;
  }
  EXPECT_EQ(uses, 3u) << grammar;
  ExpectDerivedIsTheModel(m, dir / "crates.sg");
}

// A part inside two nodes of one size (the ridge beam under both roof
// slabs) goes under the first in the nodes' order, whichever one float noise
// makes a micrometre smaller: in the model and in the mesh derived from its
// grammar, noise falls either way.
TEST(ExtractSynthetic, APartInsideTwoNodesOfOneSizeKeepsItsParent) {
  for (int noisy = 0; noisy < 2; ++noisy) {
    extract::Model m;
    m.path = "roof.obj";
    AddBox(m, {noisy == 0 ? 4.000001 : 4.0, 1, 2}, 0, {0, 0, 0}, false, false);
    AddBox(m, {noisy == 1 ? 4.000001 : 4.0, 1, 2}, 0, {0, 0, 1}, false, false);
    AddBox(m, {4, 0.2, 0.2}, 0, {0, 0.4, 1.4}, false, false);
    Finish(m);
    fs::path dir = TestDir() / std::to_string(noisy);
    extract::Extraction e;
    ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, true, e));
    ASSERT_EQ(e.segmentation.components.size(), 3u);
    int parent = -1;
    for (const extract::Node& n : e.discovery.nodes) {
      if (n.component >= 0 && e.segmentation.components[static_cast<size_t>(n.component)].box.max.y < 0.7) parent = n.parent;
    }
    ASSERT_GT(parent, 0) << "the beam is inside a slab";
    const extract::Node& slab = e.discovery.nodes[static_cast<size_t>(parent)];
    EXPECT_NEAR(e.segmentation.components[static_cast<size_t>(slab.component)].box.min.z, 0, 1e-9)
        << "the beam goes under the first slab (by the centre of its box) whichever is larger by noise";
  }
}

// A part and its mirror image (a box with one top corner raised high, and
// its reflection across x, triangles and all) are two labels, told apart by
// their handedness, and share one asset, inserted mirrored; the derived
// model is the input, vertex for vertex.
TEST(ExtractSynthetic, AMirrorImageSharesTheAssetMirrored) {
  extract::Model m;
  m.path = "hands.obj";
  AddBox(m, {2, 1, 1}, 0, {0, 0, 0}, false, false);
  m.positions[3].y += 1.0;  // top, x = 2, z = 0
  const size_t corners = m.positions.size(), triangles = m.triangles.size();
  m.part_names.push_back("box1");
  for (size_t v = 0; v < corners; ++v) m.positions.push_back(Vec3{6 - m.positions[v].x, m.positions[v].y, m.positions[v].z});
  for (size_t t = 0; t < triangles; ++t) {
    auto tri = m.triangles[t];
    m.triangles.push_back({tri[0] + static_cast<uint32_t>(corners), tri[2] + static_cast<uint32_t>(corners),
                           tri[1] + static_cast<uint32_t>(corners)});
    m.triangle_part.push_back(1);
  }
  Finish(m);
  fs::path dir = TestDir();
  extract::Extraction e;
  ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, true, e));
  EXPECT_EQ(e.discovery.rules.size(), 3u) << "two labels and the root";
  EXPECT_EQ(e.emitted.assets.size(), 1u);
  EXPECT_NE(e.emitted.text.find("mirror("), std::string::npos) << e.emitted.text;
  ExpectDerivedIsTheModel(m, dir / "hands.sg");
}

// A flat sloped strip and its mirror image (sheared the other way) have the
// same descriptors: a flat part has no handedness. Derived as one label, one
// of them comes out sheared the wrong way (the flightgear offices' roof
// strips did); VerifyLabels checks each member against the copy it would
// get and labels the mirror image apart, so both are derived where they are.
TEST(ExtractSynthetic, AMemberWhoseCopyWouldNotFitIsLabelledApart) {
  extract::Model m;
  m.path = "strips.obj";
  auto strip = [&](double x0, double shear) {
    uint32_t part = static_cast<uint32_t>(m.part_names.size());
    m.part_names.push_back("strip" + std::to_string(part));
    uint32_t b = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back({x0, 0, 0});
    m.positions.push_back({x0 + 10, 0, 0});
    m.positions.push_back({x0 + 10 + shear, 1, 2});
    m.positions.push_back({x0 + shear, 1, 2});
    m.triangles.push_back({b, b + 2, b + 1});
    m.triangles.push_back({b, b + 3, b + 2});
    m.triangle_part.insert(m.triangle_part.end(), 2, part);
  };
  strip(0, 3);
  strip(20, -3);
  strip(40, 3);
  Finish(m);
  fs::path dir = TestDir();
  extract::Extraction e;
  ASSERT_NO_FATAL_FAILURE(ExtractScene(m, dir, true, e));
  EXPECT_GE(e.segmentation.relabelled + e.segmentation.refitted, 1);
  for (const extract::Component& c : e.segmentation.components) {
    EXPECT_LE(c.deviation, 1e-6) << "each strip's copy is the strip";
  }
  ExpectDerivedIsTheModel(m, dir / "strips.sg");
}

// Noise: a row of 8 panels, every vertex displaced by up to 0.5 % of the
// diagonal. The noise floor (measured without labels) is 0 on the clean row
// and positive on the noisy one, and with it as slack discovery keeps the
// row one pattern of 8 at the loosened labels a guided search would choose
// (without it, the centres stray beyond θ_ins and the row falls apart).
TEST(ExtractSynthetic, ANoisyRowStaysOnePattern) {
  extract::Model m;
  m.path = "noisy_row.obj";
  for (int k = 0; k < 8; ++k) AddBox(m, {1, 2, 0.2}, 0, {3.0 * k, 0, 0}, false, false);
  Finish(m);
  extract::Params params;
  params[extract::ParamId::Num] = 1.5;
  EXPECT_EQ(extract::Segment(m, params).noise, 0);
  extract::DisplaceVertices(m, 0.005, 3);
  params[extract::ParamId::Geo] = 0.5;
  params[extract::ParamId::Box] = 0.5;
  params[extract::ParamId::Fit] = 0.1;
  extract::Segmentation seg = extract::Segment(m, params);
  EXPECT_GT(seg.noise, 0);
  extract::Discovery d = extract::Discover(m, seg, params);
  int longest = 0;
  for (int l : extract::ReachableLabels(d)) {
    for (const extract::Pattern& p : d.rules[static_cast<size_t>(l)].patterns) longest = std::max(longest, p.count[0] * p.count[1]);
  }
  EXPECT_EQ(longest, 8);
}

// A pattern derives its members at one size, so members of one label whose
// sizes stand apart (1.5 %, beyond θ_fit) are searched apart, while sizes
// that drift, each close to the next (noise), stay one row however far they
// spread (1.8 %).
TEST(ExtractSynthetic, APatternSplitsByDistinctSizesNotByDrift) {
  auto rows = [](const std::vector<double>& widths, const fs::path& dir, extract::Model& m) {
    m = extract::Model();
    m.path = "row.obj";
    for (size_t k = 0; k < widths.size(); ++k) AddBox(m, {widths[k], 1, 1}, 0, {2.0 * k, 0, 0}, false, false);
    Finish(m);
    extract::Extraction e;
    ExtractScene(m, dir, true, e);
    std::vector<int> counts;
    for (const extract::LabelRule& r : e.discovery.rules) {
      for (const extract::Pattern& p : r.patterns) counts.push_back(p.count[0] * p.count[1]);
    }
    std::sort(counts.begin(), counts.end());
    return counts;
  };
  fs::path dir = TestDir();
  extract::Model m;
  std::vector<double> drift, two;
  for (int k = 0; k < 10; ++k) {
    drift.push_back(1.0 + 0.002 * k);        // 0.2 % apart, 1.8 % in all
    two.push_back(k % 2 == 0 ? 1.0 : 1.015);  // 1.5 % apart
  }
  EXPECT_EQ(rows(drift, dir / "drift", m), std::vector<int>({10}));
  EXPECT_EQ(rows(two, dir / "two", m), std::vector<int>({5, 5}));
  ExpectDerivedIsTheModel(m, dir / "two" / "row.sg");
}

// A model and the mesh derived from its grammar list their parts in another
// order; every step that breaks ties by order follows a geometric one, so
// the same parts in reverse order give the same grammar, to the letter. The
// row houses have what makes this matter: coincident walls of neighbours,
// labels whose members chain by similarity, patterns found among ties.
TEST(ExtractSynthetic, TheOrderOfPartsInTheFileDoesNotChangeTheGrammar) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("row_houses", {}, dir, true);
  extract::Model m;
  std::string error;
  ASSERT_TRUE(extract::LoadModel(glb, {}, m, error)) << error;
  extract::Model reversed = m;
  reversed.triangles.assign(m.triangles.rbegin(), m.triangles.rend());
  reversed.part_names.assign(m.part_names.rbegin(), m.part_names.rend());
  reversed.triangle_part.clear();
  const uint32_t parts = static_cast<uint32_t>(m.part_names.size());
  for (auto it = m.triangle_part.rbegin(); it != m.triangle_part.rend(); ++it) reversed.triangle_part.push_back(parts - 1 - *it);
  // What each triangle carries besides its part goes with it.
  reversed.triangle_material.assign(m.triangle_material.rbegin(), m.triangle_material.rend());
  reversed.triangle_color.assign(m.triangle_color.rbegin(), m.triangle_color.rend());
  reversed.triangle_uv.assign(m.triangle_uv.rbegin(), m.triangle_uv.rend());
  extract::ExtractOptions options;
  extract::Extraction a, b;
  ASSERT_TRUE(extract::ExtractModel(m, 0, (dir / "a").string(), options, a, error)) << error;
  ASSERT_TRUE(extract::ExtractModel(reversed, 0, (dir / "b").string(), options, b, error)) << error;
  EXPECT_GT(a.discovery.relabelled, 0) << "subtree similarity has ties to break";
  EXPECT_EQ(a.emitted.text, b.emitted.text);
}

TEST(ExtractSynthetic, ExtractingTheRederivedModelGivesTheSameValues) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("office_tower", {"0,0 30,0 30,20 0,20"}, dir);
  Extraction first = ExtractFile(glb, dir / "a");
  extract::GrammarValues g;
  DeriveResult derived;
  std::string error;
  ASSERT_TRUE(extract::EvaluateFile((dir / "a" / "office_tower.sg").string(), g, error, &derived)) << error;
  std::string again = (dir / "office_tower_again.glb").string();
  ASSERT_TRUE(WriteMesh(derived.mesh, again, MeshFormat::Glb, error)) << error;
  Extraction second = ExtractFile(again, dir / "b");
  EXPECT_EQ(second.values.alphabet, first.values.alphabet);
  EXPECT_EQ(second.values.nonterminals, first.values.nonterminals);
  EXPECT_EQ(second.values.components, first.values.components);
  EXPECT_NEAR(second.values.repetitions, first.values.repetitions, 1e-9);
}

std::string RunBinary(const std::string& args, const fs::path& dir, int& code) {
  std::string out = (dir / "stdout").string();
  int status = std::system((std::string(SG_BINARY) + " " + args + " > " + out + " 2> " + (dir / "stderr").string()).c_str());
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `extract --json` prints the Γ that `stats --json` finds in the written grammar.
TEST(ExtractCli, ExtractAndStatsAgreeOnGrammarValues) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("rotating_tower", {"0,0 18,0 18,18 0,18"}, dir);
  int code = -1;
  std::string extracted = RunBinary("extract " + glb + " -o " + (dir / "out").string() + " --json", dir, code);
  ASSERT_EQ(code, 0);
  std::string stats = RunBinary("stats --json " + (dir / "out" / "rotating_tower.sg").string(), dir, code);
  ASSERT_EQ(code, 0);
  nlohmann::json a = nlohmann::json::parse(extracted), b = nlohmann::json::parse(stats);
  for (const char* key : {"alphabet", "nonterminals", "repetitions", "components", "rules", "patterns", "terminal_instances"}) {
    ASSERT_TRUE(b.contains(key)) << key;
    EXPECT_EQ(a[key], b[key]) << key;
  }
  EXPECT_EQ(b["components"], 180);
  EXPECT_EQ(b["repetitions"], 36);  // the three turning rows of 36 floors
}

// `suggest` writes N grammars that differ, each with its pictures, and a
// contact sheet that shows them; each grammar's Γ (written, compiled and
// derived) is the one the sampling promised, and the suggestions are at
// least --min-difference apart.
TEST(ExtractCli, SuggestWritesDistinctGrammarsAndAContactSheet) {
  fs::path dir = TestDir();
  std::string obj = (dir / "facade.obj").string();
  std::ofstream(obj) << ObjText(MakePaneFacade({}));
  fs::path out = dir / "suggestions";
  int code = -1;
  RunBinary("suggest " + obj + " -n 4 --samples 60 --min-difference 0.3 --json -o " + out.string(), dir, code);
  ASSERT_EQ(code, 0);
  std::ifstream in(out / "suggestions.json");
  nlohmann::json listing = nlohmann::json::parse(in);
  ASSERT_EQ(listing.size(), 4u);
  std::stringstream html;
  html << std::ifstream(out / "index.html").rdbuf();
  std::vector<extract::GrammarValues> values;
  for (const auto& s : listing) {
    std::string grammar = s["grammar"];
    EXPECT_NE(html.str().find("href=\"" + grammar + "\""), std::string::npos) << grammar;
    for (const std::string image : s["images"]) {
      EXPECT_TRUE(fs::file_size(out / image) > 1000) << image;
      EXPECT_NE(html.str().find(image), std::string::npos) << image;
    }
    extract::GrammarValues g;
    std::string error;
    ASSERT_TRUE(extract::EvaluateFile((out / grammar).string(), g, error)) << error;
    EXPECT_EQ(g.alphabet, s["values"]["alphabet"]);
    EXPECT_EQ(g.components, s["values"]["components"]);
    EXPECT_NEAR(g.repetitions, s["values"]["repetitions"].get<double>(), 1e-9);
    values.push_back(g);
  }
  for (size_t i = 0; i < values.size(); ++i) {
    for (size_t j = i + 1; j < values.size(); ++j) EXPECT_GE(extract::GrammarDistance(values[i], values[j]), 0.3);
  }
  // The first suggestion is the default extraction.
  EXPECT_NE(listing[0]["params"].get<std::string>().find("weld=1e-06"), std::string::npos);
  // Running again replaces the suggestions; a bad request changes nothing.
  RunBinary("suggest " + obj + " -n 2 --samples 30 -o " + out.string(), dir, code);
  ASSERT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(out / "grammar-3"));
  RunBinary("suggest " + obj + " -n 0 -o " + out.string(), dir, code);
  EXPECT_EQ(code, 2);
  RunBinary("suggest " + (dir / "missing.obj").string() + " -o " + (dir / "none").string(), dir, code);
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(fs::exists(dir / "none"));
  EXPECT_TRUE(fs::exists(out / "grammar-2" / "facade.sg"));
}

// The CI gate: an extracted grammar passes `roundtrip --grammar`; widening the
// windows by hand makes it fail and name the metric; undoing the edit makes
// it pass again.
TEST(Roundtrip, HandEditFailsTheGateAndUndoPassesIt) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("office_tower", {"0,0 30,0 30,20 0,20"}, dir);
  int code = -1;
  RunBinary("extract " + glb + " -o " + (dir / "out").string(), dir, code);
  ASSERT_EQ(code, 0);
  fs::path grammar = dir / "out" / "office_tower.sg";
  std::string original;
  {
    std::ifstream in(grammar);
    std::stringstream ss;
    ss << in.rdbuf();
    original = ss.str();
  }
  std::string gate = "roundtrip " + glb + " --grammar " + grammar.string() +
                     " --max-chamfer 0.01% --max-hausdorff 0.01% --min-fscore 0.999 --samples 50000";
  std::string out = RunBinary(gate, dir, code);
  EXPECT_EQ(code, 0) << out;
  // Edit: the storeys 0.5 m taller.
  const std::string key = "attr floor_height = ";
  size_t at = original.find(key);
  ASSERT_NE(at, std::string::npos);
  size_t end = original.find('\n', at);
  double width = std::stod(original.substr(at + key.size(), end - at - key.size()));
  std::string edited = original.substr(0, at) + key + fmt::format("{}", width + 0.5) + original.substr(end);
  std::ofstream(grammar) << edited;
  out = RunBinary(gate, dir, code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("FAIL hausdorff"), std::string::npos) << out;
  std::ifstream err(dir / "stderr");
  std::stringstream es;
  es << err.rdbuf();
  EXPECT_NE(es.str().find("splitgram roundtrip: hausdorff"), std::string::npos) << es.str();
  // Undo.
  std::ofstream(grammar) << original;
  out = RunBinary(gate, dir, code);
  EXPECT_EQ(code, 0) << out;
}

// `compare` repeats to the last digit (fixed seed), and finds a known offset.
TEST(Compare, RepeatableAndMeasuresAKnownOffset) {
  fs::path dir = TestDir();
  std::ofstream(dir / "a.obj") << "v 0 0 0\nv 10 0 0\nv 10 0 10\nv 0 0 10\nf 1 2 3 4\n";
  std::ofstream(dir / "b.obj") << "v 0 0.1 0\nv 10 0.1 0\nv 10 0.1 10\nv 0 0.1 10\nf 1 2 3 4\n";
  int code = -1;
  std::string first = RunBinary("compare --json --samples 20000 " + (dir / "a.obj").string() + " " + (dir / "b.obj").string(), dir, code);
  ASSERT_EQ(code, 0);
  std::string second = RunBinary("compare --json --samples 20000 " + (dir / "a.obj").string() + " " + (dir / "b.obj").string(), dir, code);
  EXPECT_EQ(first, second);
  nlohmann::json j = nlohmann::json::parse(first);
  EXPECT_NEAR(j["chamfer"].get<double>(), 0.1, 1e-6);  // positions are floats
  EXPECT_NEAR(j["hausdorff"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(j["normal_consistency"].get<double>(), 1.0, 1e-12);
  // tau = 0.5% of the 14.14 diagonal = 0.0707 < 0.1: nothing within it.
  EXPECT_EQ(j["fscore"].get<double>(), 0.0);
  std::string loose = RunBinary("compare --json --tau 0.2 " + (dir / "a.obj").string() + " " + (dir / "b.obj").string(), dir, code);
  EXPECT_EQ(nlohmann::json::parse(loose)["fscore"].get<double>(), 1.0);
  RunBinary("compare --heatmap " + (dir / "heat.png").string() + " " + (dir / "a.obj").string() + " " + (dir / "b.obj").string(), dir, code);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(fs::exists(dir / "heat.png"));
}

// The parts farthest from the other mesh, both ways: A has three pillars
// (OBJ groups), B the same with the middle one moved 0.5 along x and a
// fourth pillar A does not have. A's middle pillar is the worst of A, B's
// extra pillar the worst of B (it lies farther than the moved one), each with
// its distance, and the heat map draws both directions side by side.
TEST(Compare, ListsTheWorstPartsOfBothMeshesAndMapsBothWays) {
  fs::path dir = TestDir();
  auto pillars = [&](const std::string& name, const std::vector<double>& xs) {
    IndexedMesh m;
    for (size_t i = 0; i < xs.size(); ++i) {
      m.part_names.push_back(fmt::format("pillar{}", i));
      size_t first = m.face_first.size();
      pane_facade_detail::Box(m, xs[i], xs[i] + 1, 0, 4, 0, 1);
      for (size_t f = first; f < m.face_part.size(); ++f) m.face_part[f] = static_cast<uint32_t>(i);
    }
    std::ofstream(dir / name) << ObjText(m);
    return (dir / name).string();
  };
  std::string a = pillars("a.obj", {0, 3, 6}), b = pillars("b.obj", {0, 3.5, 6, 9.5});
  int code = -1;
  nlohmann::json j = nlohmann::json::parse(RunBinary("compare --json --samples 20000 " + a + " " + b, dir, code));
  ASSERT_EQ(code, 0);
  ASSERT_FALSE(j["worst_parts_a"].empty());
  ASSERT_FALSE(j["worst_parts_b"].empty());
  EXPECT_EQ(j["worst_parts_a"][0]["name"], "pillar1#0");
  EXPECT_NEAR(j["worst_parts_a"][0]["distance"].get<double>(), 0.5, 0.02);
  EXPECT_NEAR(j["worst_parts_a"][0]["center"][0].get<double>(), 3.5, 1e-6);
  EXPECT_EQ(j["worst_parts_b"][0]["name"], "pillar3#0");
  EXPECT_NEAR(j["worst_parts_b"][0]["distance"].get<double>(), 3.5, 0.05);  // its far face, x = 10.5, to A at x = 7
  EXPECT_EQ(j["worst_parts_b"][1]["name"], "pillar1#0");
  EXPECT_NEAR(j["worst_parts_b"][1]["distance"].get<double>(), 0.5, 0.02);
  EXPECT_LT(j["worst_parts_a"][1]["distance"].get<double>(), 1e-6);
  std::string text = RunBinary("compare --heatmap " + (dir / "heat.png").string() + " " + a + " " + b, dir, code);
  ASSERT_EQ(code, 0);
  EXPECT_NE(text.find("parts of B farthest from A"), std::string::npos) << text;
  // Two 800-wide pictures and the divider.
  std::ifstream png(dir / "heat.png", std::ios::binary);
  unsigned char header[24];
  png.read(reinterpret_cast<char*>(header), 24);
  uint32_t width = (header[16] << 24) | (header[17] << 16) | (header[18] << 8) | header[19];
  EXPECT_EQ(width, 1606u);
  RunBinary("compare --heatmap " + (dir / "heat.obj").string() + " " + a + " " + b, dir, code);
  ASSERT_EQ(code, 0);
  std::ifstream obj(dir / "heat.obj");
  std::stringstream ss;
  ss << obj.rdbuf();
  EXPECT_NE(ss.str().find("a_distance_"), std::string::npos);
  EXPECT_NE(ss.str().find("b_distance_7"), std::string::npos) << "B's extra pillar is red";
}

// Volumetric IoU of closed meshes: a cube against itself moved by half its
// size (1/3), against two overlapping cubes in one file (their union counts
// once: 2/3); with `--iou closed` not for an open mesh, with `always` even
// then; off by default.
TEST(Compare, VolumetricIoUOfClosedMeshes) {
  fs::path dir = TestDir();
  auto cubes = [&](const std::string& name, const std::vector<double>& xs) {
    IndexedMesh m;
    m.part_names = {"cube"};
    for (double x : xs) pane_facade_detail::Box(m, x, x + 1, 0, 1, 0, 1);
    std::ofstream(dir / name) << ObjText(m);
    return (dir / name).string();
  };
  std::string a = cubes("a.obj", {0}), b = cubes("b.obj", {0.5}), ab = cubes("ab.obj", {0, 0.5});
  int code = -1;
  auto iou = [&](const std::string& x, const std::string& y, const std::string& flags = "") {
    nlohmann::json j =
        nlohmann::json::parse(RunBinary("compare --json --samples 2000 " + (flags.empty() ? "--iou closed" : flags) + " " + x + " " + y, dir, code));
    EXPECT_EQ(code, 0);
    return j;
  };
  nlohmann::json j = iou(a, b);
  ASSERT_TRUE(j.contains("iou"));
  EXPECT_TRUE(j["closed_a"].get<bool>());
  EXPECT_NEAR(j["iou"].get<double>(), 1.0 / 3, 4 * j["iou_error"].get<double>() + 1e-3);
  EXPECT_NEAR(j["volume_a"].get<double>(), 1.0, 0.05);
  j = iou(a, ab);
  EXPECT_NEAR(j["iou"].get<double>(), 2.0 / 3, 4 * j["iou_error"].get<double>() + 1e-3);
  EXPECT_NEAR(j["volume_b"].get<double>(), 1.5, 0.05);
  EXPECT_EQ(iou(a, a)["iou"].get<double>(), 1.0);
  // The same seed gives the same figure.
  EXPECT_EQ(iou(a, b)["iou"], iou(a, b)["iou"]);
  std::ofstream(dir / "open.obj") << "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4\n";
  j = iou(a, (dir / "open.obj").string());
  EXPECT_FALSE(j.contains("iou"));
  EXPECT_FALSE(j["closed_b"].get<bool>());
  EXPECT_TRUE(iou(a, (dir / "open.obj").string(), "--iou always").contains("iou"));
  EXPECT_FALSE(iou(a, b, "--iou off").contains("iou"));
  EXPECT_FALSE(nlohmann::json::parse(RunBinary("compare --json --samples 2000 " + a + " " + b, dir, code)).contains("iou"));
}

// f, the fast approximation of E∘P, gives exactly what E finds in the
// written and derived grammar, at the defaults and across the parameter box.
TEST(Guided, ApproximationEqualsTheWrittenGrammarsValues) {
  fs::path dir = TestDir();
  for (const auto& [name, lot] : {std::pair<std::string, std::string>{"office_tower", "0,0 30,0 30,20 0,20"},
                                  {"rotating_tower", "0,0 18,0 18,18 0,18"}}) {
    std::string glb = DeriveExample(name, {lot}, dir);
    for (int k = 0; k < 5; ++k) {
      extract::ExtractOptions o;
      // The approximation is of the placement form's values (the instance
      // tree's grammar), which a massing the tower has would replace.
      o.massing = false;
      for (int i = 0; k > 0 && i < extract::kParamCount; ++i) {
        // A Halton point of the box (base 2 and 3 alternating), as the coarse search samples it.
        const extract::ParamInfo& info = extract::InfoOf(static_cast<extract::ParamId>(i));
        double f = 1, r = 0;
        int n = k + i, base = i % 2 ? 3 : 2;
        while (n > 0) {
          f /= base;
          r += f * (n % base);
          n /= base;
        }
        o.params.values[static_cast<size_t>(i)] = info.integer ? std::round(info.lo + r * (info.hi - info.lo)) : info.lo + r * (info.hi - info.lo);
      }
      Extraction e = ExtractFile(glb, dir / ("out" + std::to_string(k)), o);
      extract::GrammarValues f = extract::Approximate(e.model, e.discovery, o.params);
      SCOPED_TRACE(name + " at " + o.params.ToString());
      EXPECT_DOUBLE_EQ(f.alphabet, e.values.alphabet);
      EXPECT_DOUBLE_EQ(f.nonterminals, e.values.nonterminals);
      EXPECT_NEAR(f.repetitions, e.values.repetitions, 1e-9);
      EXPECT_DOUBLE_EQ(f.components, e.values.components);
    }
  }
}

// The guided search finds Θ for grammar values that some Θ reaches.
TEST(Guided, FindsAReachableTarget) {
  fs::path dir = TestDir();
  std::string glb = DeriveExample("office_tower", {"0,0 30,0 30,20 0,20"}, dir);
  extract::ExtractOptions o;
  std::string error;
  ASSERT_TRUE(o.params.Set("geo=0.3", error));
  ASSERT_TRUE(o.params.Set("box=0.3", error));
  ASSERT_TRUE(o.params.Set("pat=4", error));
  // Values of the placement form, which the search approximates (the tower's
  // massing form would replace them).
  o.massing = false;
  Extraction wanted = ExtractFile(glb, dir / "wanted", o);
  extract::Target target;
  target.value = {wanted.values.alphabet, wanted.values.nonterminals, wanted.values.repetitions, wanted.values.components};
  extract::Model model;
  ASSERT_TRUE(extract::LoadModel(glb, {}, model, error)) << error;
  extract::Params defaults;
  extract::GuideOptions go;
  extract::GuideResult g = extract::Guide(model, target, defaults, go);
  EXPECT_LT(g.phi, 1e-9) << extract::FormatValues(g.reached) << " against " << extract::FormatTarget(target);
  EXPECT_LE(g.evaluations, go.max_evaluations);
  // The grammar written with Θ' has the values f promised.
  extract::ExtractOptions found;
  found.params = g.params;
  found.massing = false;
  Extraction e = ExtractFile(glb, dir / "found", found);
  EXPECT_DOUBLE_EQ(e.values.alphabet, wanted.values.alphabet);
  EXPECT_DOUBLE_EQ(e.values.components, wanted.values.components);
  EXPECT_NEAR(e.values.repetitions, wanted.values.repetitions, 1e-9);
}

// A row whose every step is within the instance tolerance of the first one,
// but whose mean step is not within it of every step (what noise makes):
// the longest-run search must not search that same run forever (it
// overflowed the stack), and every box stays placed.
TEST(ExtractSynthetic, DriftingRowIsPlacedWithoutEndlessSearch) {
  IndexedMesh mesh;
  mesh.part_names = {"row"};
  const double tol = 0.05 * 0.5;  // ins (default) times the boxes' width
  std::vector<double> gaps = {1.0, 1.0 - 0.96 * tol};
  for (int i = 0; i < 10; ++i) gaps.push_back(1.0 + 0.96 * tol);
  double x = 0;
  pane_facade_detail::Box(mesh, x, x + 0.5, 0, 0.5, 0, 0.5);
  for (double g : gaps) {
    x += g;
    pane_facade_detail::Box(mesh, x, x + 0.5, 0, 0.5, 0, 0.5);
  }
  extract::Model m;
  std::string error;
  ASSERT_TRUE(extract::BuildModel(mesh, extract::UpAxis::Y, m, error)) << error;
  extract::Params params;
  extract::Segmentation seg = extract::Segment(m, params);
  ASSERT_EQ(seg.components.size(), gaps.size() + 1);
  extract::Discovery d = extract::Discover(m, seg, params);
  size_t placed = 0;
  for (int l : extract::ReachableLabels(d)) {
    const extract::LabelRule& r = d.rules[static_cast<size_t>(l)];
    for (const extract::Pattern& p : r.patterns) placed += p.members.size();
    placed += r.singles.size();
  }
  EXPECT_EQ(placed, gaps.size() + 1);
}

// The paper's Figure 7: on a facade of double windows with 2 x 2 panes, the
// target decides the decomposition (ClassifyPaneFacade reads it from the
// discovery).
TEST(Guided, TargetsChooseTheTerminalsOfTheFigure7Facade) {
  extract::Model m;
  std::string error;
  ASSERT_TRUE(extract::BuildModel(MakePaneFacade({}), extract::UpAxis::Y, m, error)) << error;
  // What a user asks for: about 90 parts with windows as rules; about 20
  // parts, or about 10, in rows of 3.
  const std::pair<const char*, PaneDecomposition> cases[] = {
      {"components=90,nonterminals=2", PaneDecomposition::Panes},
      {"components=20,repetitions=3", PaneDecomposition::Windows},
      {"components=10,repetitions=3", PaneDecomposition::DoubleWindows}};
  for (const auto& [target_text, want] : cases) {
    SCOPED_TRACE(target_text);
    extract::Target target;
    ASSERT_TRUE(extract::ParseTarget(target_text, target, error)) << error;
    extract::GuideResult g = extract::Guide(m, target, extract::Params(), {});
    std::string why;
    EXPECT_EQ(ClassifyPaneFacade(m, g.params, why), want) << why << "; Γ' " << extract::FormatValues(g.reached) << " at "
                                                       << g.params.ToString();
  }
  // And the defaults alone give one of them (panes: nothing is welded across a gap).
  std::string why;
  EXPECT_EQ(ClassifyPaneFacade(m, extract::Params(), why), PaneDecomposition::Panes) << why;
}

// Γ of hand-written grammars: 4 floors of 5 windows on a 10 x 10 lot.
TEST(GrammarValues, HandWrittenGrammar) {
  fs::path dir = TestDir();
  std::ofstream(dir / "g.sg") << "Lot --> extrude(10) split(y) { ~2.5 : Floor }*\n"
                                 "Floor --> split(x) { ~2 : Window. }*\n";
  extract::GrammarValues g;
  std::string error;
  ASSERT_TRUE(extract::EvaluateFile((dir / "g.sg").string(), g, error)) << error;
  EXPECT_EQ(g.alphabet, 1);      // Window
  EXPECT_EQ(g.nonterminals, 2);  // Lot, Floor
  EXPECT_DOUBLE_EQ(g.repetitions, (4 + 5) / 2.0);
  EXPECT_EQ(g.components, 20);
  EXPECT_EQ(g.patterns, 2u);
  // repeat() counts as a pattern too; unreachable rules do not count.
  std::ofstream(dir / "h.sg") << "@StartRule\nLot --> extrude(12) repeat(y, 3, 4) { 4 : Storey }\n"
                                 "Storey --> Slab. Glass.\nUnused --> Other.\n";
  ASSERT_TRUE(extract::EvaluateFile((dir / "h.sg").string(), g, error)) << error;
  EXPECT_EQ(g.alphabet, 2);
  EXPECT_EQ(g.nonterminals, 2);
  EXPECT_DOUBLE_EQ(g.repetitions, 3);
  EXPECT_EQ(g.components, 6);
}

}  // namespace
}  // namespace sg
