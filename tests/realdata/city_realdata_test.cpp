// City-scale proceduralization on the shared CityJSON subsets (ctest label
// `realdata`; the issue "Colour and texture ... cities"): the library a city
// gives derives every building within 1 % of its diagonal (Hausdorff, sampled
// by compare), another city's footprints derived with the library stay within
// their lots, and the CityJSON written passes the structural checks. The
// polygon reduction is printed and held to what the extractor reaches today
// (a regression floor, below the 90 % target, which is not met); the
// time is printed, and measured by bench/city_bench (never asserted here).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "compiler/check/check.h"
#include "extractor/city.h"
#include "runtime/city/cityjson.h"
#include "tests/cityjson_structure.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

fs::path DataDir() { return fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data"; }

bool HaveData() {
  if (fs::exists(DataDir() / "cities")) return true;
  const char* ci = std::getenv("CI");
  if (ci != nullptr && std::string(ci) == "true") {
    ADD_FAILURE() << "../shared/data/cities not found, and CI=true: the real-data tests must run in CI";
  } else {
    std::cout << "skipped: ../shared/data/cities not found\n";
  }
  return false;
}

struct Case {
  const char* file;
  double min_polygon_reduction;
};

// Each test writes its own folders: ctest runs the tests of this file in
// parallel processes.
fs::path LibraryOf(const std::string& file, const std::string& test) {
  return fs::path(testing::TempDir()) / "city" / test / fs::path(file).stem();
}

// Extracts a city into `out` and checks the library it gives.
void ExtractAndCheck(const Case& c, const fs::path& out) {
  extract::CityExtraction e;
  extract::CityOptions o;
  std::string error;
  fs::remove_all(out);
  fs::create_directories(out);
  ASSERT_TRUE(extract::ExtractCity((DataDir() / "cities" / c.file).string(), out.string(), o, e, error)) << error;
  const extract::CityReport& r = e.report;
  std::cout << fmt::format("{}: {} buildings, {} parts, {} lots ({} assets); polygons {} -> {} ({:.1f} % fewer); "
                           "bytes {} -> {}; Hausdorff worst {:.3f} %, median {:.3f} % of the diagonal; {:.2f} s\n",
                           c.file, r.buildings, r.parts, r.lots, r.asset_parts, r.input_polygons, r.output_polygons,
                           100 * r.polygon_reduction(), r.input_bytes + r.texture_bytes,
                           r.grammar_bytes + r.lots_bytes + r.asset_bytes, 100 * r.worst_hausdorff_ratio,
                           100 * r.median_hausdorff_ratio, r.seconds);
  EXPECT_EQ(r.buildings_within, r.buildings);
  for (const extract::CityBuilding& b : e.buildings) {
    EXPECT_LE(b.hausdorff, 0.01 * b.diagonal) << b.id;
  }
  EXPECT_GE(r.polygon_reduction(), c.min_polygon_reduction);
  EXPECT_EQ(r.input_polygons, e.city.polygon_count());
  for (const char* f : {"city.sg", "lots.geojson", "footprints.geojson", "report.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // The library checks without errors, as a user would run it.
  DiagnosticEngine diags;
  Compilation lib = CompileFile((out / "city.sg").string(), diags);
  EXPECT_FALSE(diags.has_errors());
}

// Each library built on the other city's footprints: a new district.
// A library built on another city's footprints: a new district.
void NewCity(const fs::path& library, const fs::path& footprints, const std::string& name) {
  extract::CityDerivation d;
  std::string error;
  ASSERT_TRUE(extract::DeriveCity((library / "city.sg").string(), (footprints / "footprints.geojson").string(), 0, d,
                                  error))
      << error;
  std::cout << fmt::format("{}: {} lots, {} triangles, {:.3f} s\n", name, d.lots, d.triangles, d.seconds);
  ASSERT_GT(d.lots, 10u);
  EXPECT_GT(d.triangles, 10 * d.lots);
  for (size_t l = 0; l < d.lots; ++l) EXPECT_LE(d.outside[l], 0.01) << "lot " << l;
  // As CityJSON with LoD2 semantics, for GIS.
  std::vector<city::OutBuilding> b = city::BuildingsFromMesh(d.mesh, d.lots, {}, {});
  fs::path out = library / (name + ".city.json");
  ASSERT_TRUE(city::WriteCityJson(out.string(), b, {0, 0, 0}, "", error)) << error;
  std::string text;
  ASSERT_TRUE(ReadFile(out.string(), text, error, 1ull << 30)) << error;
  EXPECT_EQ(test::CityJsonProblems(text), std::vector<std::string>{});
  city::City again;
  ASSERT_TRUE(city::ReadCityJson(out.string(), again, error)) << error;
  EXPECT_EQ(again.objects.size(), d.lots);
  size_t roofs = 0, walls = 0;
  for (const city::CityObject& o : again.objects) {
    for (const city::Surface& s : o.surfaces) {
      roofs += s.role == city::SurfaceRole::Roof;
      walls += s.role == city::SurfaceRole::Wall;
    }
  }
  EXPECT_GE(roofs, d.lots);
  EXPECT_GE(walls, 3 * d.lots);
}

TEST(City, RotterdamBecomesALibrary) {
  if (!HaveData()) return;
  ExtractAndCheck({"rotterdam_subset.city.json", 0.55}, LibraryOf("rotterdam_subset.city.json", "rotterdam"));
}

// Zürich's library, and each city's library built on the other's footprints
// (Rotterdam extracted again here: ctest runs tests in parallel processes).
TEST(City, ZurichBecomesALibraryAndTheCitiesBuildEachOther) {
  if (!HaveData()) return;
  fs::path zurich = LibraryOf("zurich_subset_lod2.city.json", "zurich");
  fs::path rotterdam = LibraryOf("rotterdam_subset.city.json", "zurich");
  ExtractAndCheck({"zurich_subset_lod2.city.json", 0.25}, zurich);
  ExtractAndCheck({"rotterdam_subset.city.json", 0.55}, rotterdam);
  NewCity(rotterdam, zurich, "rotterdam_on_zurich");
  NewCity(zurich, rotterdam, "zurich_on_rotterdam");
}

}  // namespace
}  // namespace sg
