// The extractor on real buildings from ../shared/data (ctest label
// `realdata`): the grammar compiles and derives back to the input's triangle
// count, and the labels follow the ground truth in the input's names. Each
// test prints its per-class table (labels per class, purity). Without the
// data folder the tests say "skipped: ../shared/data not found", and fail
// when CI=true, where the folder must exist.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "extractor/extract.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

fs::path DataDir() { return fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data"; }

bool HaveData() {
  if (fs::exists(DataDir() / "README.md")) return true;
  const char* ci = std::getenv("CI");
  if (ci != nullptr && std::string(ci) == "true") {
    ADD_FAILURE() << "../shared/data not found, and CI=true: the real-data tests must run in CI";
  } else {
    std::cout << "skipped: ../shared/data not found\n";
  }
  return false;
}

struct ModelRun {
  extract::Extraction e;
  std::vector<extract::ClassReport> classes;
};

ModelRun ExtractModel(const std::string& name, const std::vector<std::string>& classes) {
  ModelRun r;
  fs::path out = fs::path(testing::TempDir()) / "realdata" / name;
  fs::remove_all(out);
  std::string error;
  extract::ExtractOptions options;
  EXPECT_TRUE(extract::Extract((DataDir() / "meshes" / name).string(), out.string(), options, r.e, error)) << error;
  for (const extract::StageTime& s : r.e.stages) std::cout << s.stage << ": " << s.seconds << " s, " << s.summary << "\n";
  r.classes = extract::ReportClasses(r.e, classes);
  std::cout << name << "\n" << extract::FormatClassReport(r.classes);
  // The grammar derives back to about as many triangles as the input has
  // (each label repeats its representative, whose triangulation may differ
  // from the other members').
  extract::GrammarValues g;
  DeriveResult derived;
  std::string grammar = (out / (fs::path(name).stem().string() + ".sg")).string();
  EXPECT_TRUE(extract::EvaluateFile(grammar, g, error, &derived)) << error;
  double ratio = static_cast<double>(derived.mesh.triangle_count()) / static_cast<double>(r.e.model.triangles.size());
  EXPECT_NEAR(ratio, 1.0, 0.05);
  EXPECT_EQ(g.components, static_cast<double>(r.e.segmentation.components.size()));
  return r;
}

const extract::ClassReport& Class(const ModelRun& r, const std::string& cls) {
  for (const extract::ClassReport& c : r.classes) {
    if (c.cls == cls) return c;
  }
  static extract::ClassReport none;
  ADD_FAILURE() << "no class " << cls;
  return none;
}

TEST(RealData, FzkHausRaftersAndWindows) {
  if (!HaveData()) return;
  ModelRun r = ExtractModel("fzk_haus.glb", {"IfcWindow", "IfcDoor", "IfcBeam", "Sparren", "IfcWallStandardCase", "IfcSlab",
                                        "IfcRailing", "IfcColumn", "IfcStair"});
  // The rafters (IfcBeam "Sparren", 42 of the 51 beams; the others are
  // purlins, a ridge beam, a girder and joists): almost all one label, placed
  // by patterns.
  const extract::ClassReport& rafters = Class(r, "Sparren");
  EXPECT_EQ(rafters.members, 42);
  EXPECT_GE(rafters.largest, 38);
  EXPECT_DOUBLE_EQ(rafters.purity, 1.0);
  int label = -1;
  for (const extract::LabelRule& rule : r.e.discovery.rules) {
    if (rule.instances == rafters.largest && rule.name.rfind("Beam", 0) == 0) label = rule.label;
  }
  ASSERT_GE(label, 0);
  // Rafter instances the derivation places through patterns: each rule's
  // patterns count once per instance of the rule (the two roof slabs are
  // one label, whose rule places the rafters of a slope).
  size_t in_patterns = 0;
  for (int l : extract::ReachableLabels(r.e.discovery)) {
    const extract::LabelRule& rule = r.e.discovery.rules[static_cast<size_t>(l)];
    for (const extract::Pattern& p : rule.patterns) {
      if (p.label == label) in_patterns += static_cast<size_t>(p.count[0] * p.count[1] * rule.instances);
    }
  }
  EXPECT_GE(in_patterns, 24u) << "the rafters of the roof slopes come out as repetitions";
  // The 11 windows: few labels for the windows as elements, each pure.
  const extract::ClassReport& windows = Class(r, "IfcWindow");
  EXPECT_EQ(windows.elements, 11);
  EXPECT_LE(windows.element_labels, 4);
  EXPECT_DOUBLE_EQ(windows.purity, 1.0);
}

TEST(RealData, Easy3dHousePillarsAndWindowGroups) {
  if (!HaveData()) return;
  ModelRun r = ExtractModel("easy3d_house.obj", {"pillar_[0-9]+$", "window_frame_outer_[0-9]+$", "window_frame_[0-9]+$",
                                            "window_glass_[0-9]+$", "door_frame_outer", "door_glass", "roof", "chimney"});
  const extract::ClassReport& pillars = Class(r, "pillar_[0-9]+$");
  EXPECT_EQ(pillars.members, 8);
  EXPECT_EQ(pillars.labels, 1);  // the 8 pillars share one label
  EXPECT_DOUBLE_EQ(pillars.purity, 1.0);
  // 44 outer window frames in a few labels (windows of several sizes), mostly pure.
  const extract::ClassReport& frames = Class(r, "window_frame_outer_[0-9]+$");
  EXPECT_EQ(frames.members, 44);
  EXPECT_LE(frames.labels, 10);
  EXPECT_GE(frames.purity, 0.8);
  const extract::ClassReport& glass = Class(r, "window_glass_[0-9]+$");
  EXPECT_DOUBLE_EQ(glass.purity, 1.0);
}

TEST(RealData, Easy3dBuildingScanIsSegmented) {
  if (!HaveData()) return;
  ModelRun r = ExtractModel("easy3d_building.off", {});
  // One connected noisy surface: region growing must split it into parts.
  EXPECT_EQ(r.e.segmentation.connected_parts, 1u);
  EXPECT_GE(r.e.segmentation.components.size(), 20u);
  EXPECT_EQ(r.e.model.up, extract::UpAxis::Z);
}

// Footprints that are not rectangles, kept in the massing form (issue #14),
// each over its polygon of so many corners: a plan with a shallow recess
// and a hip roof, one with a wing whose junction wall runs on through the
// plan, a chamfered corner, a 32-sided round tower.
TEST(RealData, PolygonFootprintsAreKept) {
  if (!HaveData()) return;
  const struct {
    const char* model;
    size_t corners;
    extract::RoofKind roof;
  } cases[] = {{"flightgear/Office30x47.obj", 12, extract::RoofKind::Hip},
               {"flightgear/PizzaHut22x20.obj", 10, extract::RoofKind::None},
               {"flightgear/small-glass-office-building.obj", 5, extract::RoofKind::Flat},
               {"flightgear/generic_skyscraper_08.obj", 32, extract::RoofKind::Flat}};
  for (const auto& k : cases) {
    extract::Extraction e;
    std::string error;
    const fs::path out = fs::path(testing::TempDir()) / "realdata_polygons" / fs::path(k.model).stem();
    fs::remove_all(out);
    const extract::ExtractOptions options;
    const std::string path = (DataDir() / "meshes" / k.model).string();
    ASSERT_TRUE(extract::Extract(path, out.string(), options, e, error)) << error;
    ASSERT_TRUE(e.massing_kept) << k.model << ": " << e.stages.back().summary;
    EXPECT_EQ(e.massing.outline.size(), k.corners) << k.model;
    EXPECT_EQ(e.massing.roof, k.roof) << k.model;
  }
}

}  // namespace
}  // namespace sg
