// CityJSON reading (1.0, 1.1, 2.0), triangulation into a mesh, writing back,
// a derived mesh as buildings, and GeoJSON lots in a real-world frame. Every
// expected value here is computed by hand from the small files written in
// the tests, not by the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "driver/roundtrip.h"
#include "extractor/city.h"
#include "runtime/city/cityjson.h"
#include "runtime/compare/compare.h"
#include "runtime/geometry/footprint_ops.h"
#include "runtime/interp/lots_geojson.h"
#include "test_support.h"
#include "tests/cityjson_structure.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

// A 2.0 file: one building, a 10 x 6 box 4 high as a MultiSurface with
// semantics and one material, integer vertices through a transform.
const char* kBox20 = R"({
  "type": "CityJSON", "version": "2.0",
  "transform": {"scale": [0.01, 0.01, 0.01], "translate": [1000, 2000, 5]},
  "metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/7415"},
  "appearance": {"materials": [{"name": "brick", "diffuseColor": [0.5, 0.25, 0.125]}]},
  "CityObjects": {
    "b1": {"type": "Building", "attributes": {"height": 4},
      "geometry": [{"type": "MultiSurface", "lod": "2",
        "boundaries": [[[0, 3, 2, 1]], [[4, 5, 6, 7]], [[0, 1, 5, 4]], [[1, 2, 6, 5]], [[2, 3, 7, 6]], [[3, 0, 4, 7]]],
        "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}, {"type": "WallSurface"}],
                      "values": [0, 1, 2, 2, 2, 2]},
        "material": {"default": {"values": [null, null, 0, 0, 0, 0]}}}]}},
  "vertices": [[0, 0, 0], [1000, 0, 0], [1000, 600, 0], [0, 600, 0],
               [0, 0, 400], [1000, 0, 400], [1000, 600, 400], [0, 600, 400]]
})";

TEST(CityJson, Reads20WithTransformSemanticsAndMaterials) {
  city::City c;
  std::string error;
  ASSERT_TRUE(city::ParseCityJson(kBox20, "box.city.json", "", c, error)) << error;
  EXPECT_EQ(c.version, "2.0");
  EXPECT_EQ(c.reference_system, "https://www.opengis.net/def/crs/EPSG/0/7415");
  EXPECT_EQ(c.origin[0], 1000);
  EXPECT_EQ(c.origin[1], 2000);
  EXPECT_EQ(c.origin[2], 5);
  ASSERT_EQ(c.objects.size(), 1u);
  const city::CityObject& o = c.objects[0];
  EXPECT_EQ(o.id, "b1");
  EXPECT_EQ(o.type, "Building");
  EXPECT_EQ(o.lod, "2");
  EXPECT_NE(o.attributes.find("\"height\""), std::string::npos);
  ASSERT_EQ(o.surfaces.size(), 6u);
  EXPECT_EQ(o.surfaces[0].role, city::SurfaceRole::Ground);
  EXPECT_EQ(o.surfaces[1].role, city::SurfaceRole::Roof);
  EXPECT_EQ(o.surfaces[2].role, city::SurfaceRole::Wall);
  EXPECT_EQ(o.surfaces[0].material, -1);
  EXPECT_EQ(o.surfaces[2].material, 0);
  ASSERT_EQ(c.materials.size(), 1u);
  EXPECT_FLOAT_EQ(c.materials[0].diffuse[1], 0.25f);
  // Vertex 6 is (10, 6, 4) from the origin: splitgram's x east, y up, z south.
  const geo::Vec3& p = o.surfaces[1].rings[0][2];
  EXPECT_NEAR(p.x, 10, 1e-9);
  EXPECT_NEAR(p.y, 4, 1e-9);
  EXPECT_NEAR(p.z, -6, 1e-9);
  EXPECT_EQ(c.polygon_count(), 6u);
}

// 1.0: no transform (real coordinates), numeric lod, a Solid, two levels of
// detail of which the higher is kept, and a part with its parent.
const char* kSolid10 = R"({
  "type": "CityJSON", "version": "1.0",
  "CityObjects": {
    "house": {"type": "Building", "children": ["wing"]},
    "wing": {"type": "BuildingPart", "parents": ["house"],
      "geometry": [
        {"type": "MultiSurface", "lod": 1, "boundaries": [[[0, 1, 2]]]},
        {"type": "Solid", "lod": 2,
         "boundaries": [[[[0, 2, 1]], [[0, 1, 3]], [[1, 2, 3]], [[2, 0, 3]]]],
         "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "WallSurface"}],
                       "values": [[0, 1, 1, 1]]}}]}},
  "vertices": [[500000.5, 120000.5, 400.5], [500004.5, 120000.5, 400.5], [500000.5, 120003.5, 400.5],
               [500000.5, 120000.5, 402.5]]
})";

TEST(CityJson, Reads10SolidsKeepingTheHighestLodAndParents) {
  city::City c;
  std::string error;
  ASSERT_TRUE(city::ParseCityJson(kSolid10, "solid.json", "", c, error)) << error;
  // Without a transform the origin is the lowest corner in whole metres.
  EXPECT_EQ(c.origin[0], 500000);
  EXPECT_EQ(c.origin[1], 120000);
  EXPECT_EQ(c.origin[2], 400);
  const city::CityObject* wing = c.Find("wing");
  ASSERT_NE(wing, nullptr);
  EXPECT_EQ(wing->lod, "2");
  ASSERT_EQ(wing->surfaces.size(), 4u);
  ASSERT_EQ(wing->parents.size(), 1u);
  EXPECT_EQ(wing->parents[0], "house");
  EXPECT_EQ(wing->surfaces[0].role, city::SurfaceRole::Ground);
  EXPECT_EQ(wing->surfaces[3].role, city::SurfaceRole::Wall);
  EXPECT_NEAR(wing->surfaces[1].rings[0][2].y, 2.5, 1e-9);  // vertex 3 is 2.5 above the origin
  const city::CityObject* house = c.Find("house");
  ASSERT_NE(house, nullptr);
  EXPECT_TRUE(house->surfaces.empty());
  ASSERT_EQ(house->children.size(), 1u);
}

TEST(CityJson, Reads11MultiSolidsAndSkipsTemplates) {
  const char* text = R"({"type": "CityJSON", "version": "1.1",
    "transform": {"scale": [1, 1, 1], "translate": [0, 0, 0]},
    "CityObjects": {"a": {"type": "Building", "geometry": [
      {"type": "MultiSolid", "lod": "2.2", "boundaries": [[[[[0, 1, 2]]]], [[[[0, 2, 3]]]]],
       "semantics": {"surfaces": [{"type": "RoofSurface"}], "values": [[[0]], [[null]]]}},
      {"type": "GeometryInstance", "template": 0, "boundaries": [0], "transformationMatrix": []}]}},
    "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]})";
  city::City c;
  std::string error;
  ASSERT_TRUE(city::ParseCityJson(text, "ms.json", "", c, error)) << error;
  ASSERT_EQ(c.objects.size(), 1u);
  ASSERT_EQ(c.objects[0].surfaces.size(), 2u);
  EXPECT_EQ(c.objects[0].surfaces[0].role, city::SurfaceRole::Roof);
  EXPECT_EQ(c.objects[0].surfaces[1].role, city::SurfaceRole::Unknown);
  EXPECT_EQ(c.objects[0].lod, "2.2");
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find("GeometryInstance"), std::string::npos);
}

void ExpectError(const std::string& text, const std::string& part) {
  city::City c;
  std::string error;
  EXPECT_FALSE(city::ParseCityJson(text, "bad.city.json", "", c, error)) << text;
  EXPECT_NE(error.find(part), std::string::npos) << error;
  EXPECT_NE(error.find("bad.city.json"), std::string::npos) << error;
}

TEST(CityJson, BadInputGivesAnErrorNamingWhere) {
  ExpectError("{\"type\": \"CityJSON\",\n  \"version\": 2.0,,}", "bad.city.json:2:");
  ExpectError(R"({"type": "FeatureCollection"})", "not a CityJSON file");
  ExpectError(R"({"type": "CityJSON", "version": "3.0", "CityObjects": {}, "vertices": []})", "version `3.0`");
  ExpectError(R"({"type": "CityJSON", "version": "2.0", "CityObjects": {}, "vertices": [[0, 0]]})",
              "vertex 0 is not three numbers");
  ExpectError(R"({"type": "CityJSON", "version": "2.0", "CityObjects": {"x": {"type": "Building",
      "geometry": [{"type": "MultiSurface", "lod": "2", "boundaries": [[[0, 1, 7]]]}]}},
      "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]})",
              "CityObject `x`: vertex index 7 is out of range (3 vertices)");
  ExpectError(R"({"type": "CityJSON", "version": "2.0", "CityObjects": {"x": {"type": "Building",
      "geometry": [{"type": "MultiSurface", "lod": "2", "boundaries": 5}]}}, "vertices": []})",
              "has no `boundaries` array");
  ExpectError(std::string(200, '[') + std::string(200, ']'), "nesting deeper than 64 levels");
  city::ReadLimits few;
  few.max_vertices = 2;
  city::City c;
  std::string error;
  EXPECT_FALSE(city::ParseCityJson(kBox20, "box.city.json", "", c, error, few));
  EXPECT_NE(error.find("8 vertices, more than the limit of 2"), std::string::npos) << error;
}

TEST(CityJson, SurfacesWithHolesTriangulateToTheirArea) {
  // A 10 x 10 wall with a 2 x 3 window hole: 94 square metres.
  const char* text = R"({"type": "CityJSON", "version": "2.0",
    "transform": {"scale": [1, 1, 1], "translate": [0, 0, 0]},
    "CityObjects": {"w": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "2",
      "boundaries": [[[0, 1, 2, 3], [4, 7, 6, 5]]]}]}},
    "vertices": [[0, 0, 0], [10, 0, 0], [10, 0, 10], [0, 0, 10], [4, 0, 2], [6, 0, 2], [6, 0, 5], [4, 0, 5]]})";
  city::City c;
  std::string error;
  ASSERT_TRUE(city::ParseCityJson(text, "hole.json", "", c, error)) << error;
  IndexedMesh m;
  city::ToIndexedMesh(c, m);
  ASSERT_GT(m.face_first.size(), 0u);
  double area = 0;
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    ASSERT_EQ(m.FaceSize(f), 3u);
    const geo::Vec3& a = m.positions[m.face_indices[m.face_first[f]]];
    const geo::Vec3& b = m.positions[m.face_indices[m.face_first[f] + 1]];
    const geo::Vec3& d = m.positions[m.face_indices[m.face_first[f] + 2]];
    area += 0.5 * geo::Length(geo::Cross(b - a, d - a));
  }
  EXPECT_NEAR(area, 94, 1e-9);
  ASSERT_EQ(m.part_names.size(), 1u);
  EXPECT_EQ(m.part_names[0], "Building/w");
}

TEST(CityJson, WritesWhatItReadsBack) {
  city::City c;
  std::string error;
  ASSERT_TRUE(city::ParseCityJson(kBox20, "box.city.json", "", c, error)) << error;
  city::OutBuilding b;
  b.id = "copy";
  b.attributes = R"({"storeys": 2})";
  b.surfaces = c.objects[0].surfaces;
  fs::path path = fs::path(testing::TempDir()) / "copy.city.json";
  ASSERT_TRUE(city::WriteCityJson(path.string(), {b}, c.origin, c.reference_system, error)) << error;
  std::string text;
  ASSERT_TRUE(ReadFile(path.string(), text, error, 1 << 20)) << error;
  EXPECT_EQ(test::CityJsonProblems(text), std::vector<std::string>{});
  city::City again;
  ASSERT_TRUE(city::ReadCityJson(path.string(), again, error)) << error;
  EXPECT_EQ(again.version, "2.0");
  EXPECT_EQ(again.origin, c.origin);
  EXPECT_EQ(again.reference_system, c.reference_system);
  ASSERT_EQ(again.objects.size(), 1u);
  const city::CityObject& o = again.objects[0];
  EXPECT_EQ(o.id, "copy");
  EXPECT_NE(o.attributes.find("storeys"), std::string::npos);
  ASSERT_EQ(o.surfaces.size(), 6u);
  for (size_t s = 0; s < 6; ++s) {
    EXPECT_EQ(o.surfaces[s].role, c.objects[0].surfaces[s].role);
    ASSERT_EQ(o.surfaces[s].rings[0].size(), 4u);
    for (size_t k = 0; k < 4; ++k) {
      EXPECT_LT(geo::Length(o.surfaces[s].rings[0][k] - c.objects[0].surfaces[s].rings[0][k]), 1e-3);
    }
  }
}

TEST(CityJson, TheStructureCheckFindsWhatIsWrong) {
  // The check the written files pass, on files that break it.
  EXPECT_FALSE(test::CityJsonProblems(R"({"type": "CityJSON", "version": "2.0"})").empty());
  std::vector<std::string> p = test::CityJsonProblems(R"({"type": "CityJSON", "version": "2.0",
    "transform": {"scale": [1, 1, 1], "translate": [0, 0, 0]}, "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
    "CityObjects": {"a": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "2",
      "boundaries": [[[0, 1, 5]]], "semantics": {"surfaces": [{"type": "RoofSurface"}], "values": [3]}}]}}})");
  EXPECT_NE(std::find(p.begin(), p.end(), "`a`: a vertex index out of range"), p.end());
  EXPECT_NE(std::find(p.begin(), p.end(), "`a`: a semantic value out of range"), p.end());
}

TEST(CityJson, DerivedLotsBecomeBuildingsWithSemantics) {
  // Two lots, each a box: Roof, Ground and four walls, each quad one polygon.
  test::Derived d = test::DeriveText(
      "Lot --> extrude(3) comp(f) { top : Roof. | bottom : Ground. | side : Facade. }",
      {StartShape{{{0, 0, 0}, {4, 0, 0}, {4, 0, -2}, {0, 0, -2}}, {}, {}},
       StartShape{{{10, 0, 0}, {12, 0, 0}, {12, 0, -2}, {10, 0, -2}}, {}, {}}});
  ASSERT_TRUE(d.result.ok());
  ASSERT_EQ(d.result.mesh.instance_lots.size(), d.result.mesh.instance_starts.size());
  std::vector<city::OutBuilding> b = city::BuildingsFromMesh(d.result.mesh, 2, {"a", "b"}, {"{}", "{}"});
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].id, "a");
  for (const city::OutBuilding& x : b) {
    ASSERT_EQ(x.surfaces.size(), 6u);
    int roofs = 0, walls = 0, grounds = 0;
    for (const city::Surface& s : x.surfaces) {
      EXPECT_EQ(s.rings[0].size(), 4u);
      roofs += s.role == city::SurfaceRole::Roof;
      walls += s.role == city::SurfaceRole::Wall;
      grounds += s.role == city::SurfaceRole::Ground;
    }
    EXPECT_EQ(roofs, 1);
    EXPECT_EQ(walls, 4);
    EXPECT_EQ(grounds, 1);
  }
  // The second building lies on the second lot.
  for (const city::Surface& s : b[1].surfaces) {
    for (const geo::Vec3& p : s.rings[0]) EXPECT_GE(p.x, 10 - 1e-6);
  }
}

TEST(LotsGeoJson, RealWorldCoordinatesGoToTheOriginWithTheGroundHeight) {
  test::Derived d = test::DeriveText("attr h = 1\nLot --> extrude(h) X.");
  const char* text = R"({"type": "FeatureCollection", "splitgram:origin": [2600000, 1200000, 400],
    "splitgram:referenceSystem": "EPSG:2056", "features": [
    {"type": "Feature", "id": "one", "properties": {"h": 7},
     "geometry": {"type": "Polygon", "coordinates": [[[2600010, 1200020, 412.5], [2600014, 1200020, 412.5],
       [2600014, 1200023, 412.5], [2600010, 1200020, 412.5]]]}}]})";
  fs::path path = fs::path(testing::TempDir()) / "lots_origin.geojson";
  std::ofstream(path) << text;
  std::vector<StartShape> lots;
  LotsFrame frame;
  std::string error;
  ASSERT_TRUE(LoadGeoJsonLots(path.string(), *d.compilation.program, lots, error, &frame)) << error;
  EXPECT_EQ(frame.origin[0], 2600000);
  EXPECT_EQ(frame.reference_system, "EPSG:2056");
  ASSERT_EQ(frame.ids.size(), 1u);
  EXPECT_EQ(frame.ids[0], "one");
  ASSERT_EQ(lots.size(), 1u);
  // x east stays x, y north becomes -z, the third coordinate the ground's height.
  EXPECT_NEAR(lots[0].footprint[0].x, 10, 1e-9);
  EXPECT_NEAR(lots[0].footprint[0].z, -20, 1e-9);
  EXPECT_NEAR(lots[0].footprint[0].y, 12.5, 1e-9);
  ASSERT_EQ(lots[0].attrs.size(), 1u);
  EXPECT_EQ(lots[0].attrs[0].second.num, 7);
}

TEST(LotsGeoJson, LargeCoordinatesWithoutAnOriginAreMovedNearZero) {
  test::Derived d = test::DeriveText("Lot --> X.");
  const char* text = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "properties": {},
     "geometry": {"type": "Polygon", "coordinates": [[[90410.5, 435441.25], [90420.5, 435441.25],
       [90420.5, 435451.25]]]}}, {"type": "Feature", "properties": {},
     "geometry": {"type": "Polygon", "coordinates": [[[90400.5, 435440.75], [90401.5, 435440.75],
       [90401.5, 435441.75]]]}}]})";
  fs::path path = fs::path(testing::TempDir()) / "lots_large.geojson";
  std::ofstream(path) << text;
  std::vector<StartShape> lots;
  LotsFrame frame;
  std::string error;
  ASSERT_TRUE(LoadGeoJsonLots(path.string(), *d.compilation.program, lots, error, &frame)) << error;
  EXPECT_EQ(frame.origin[0], 90400);
  EXPECT_EQ(frame.origin[1], 435440);
  EXPECT_NEAR(lots[0].footprint[0].x, 10.5, 1e-9);
  EXPECT_NEAR(lots[0].footprint[0].z, -1.25, 1e-9);
  EXPECT_EQ(frame.ids[1], "lot1");
}

TEST(RoofGable, RidgeRunsAlongTheEdgeAsked) {
  // A 10 x 4 rectangle: by default the ridge runs along the long sides (rise
  // 2 * tan 45 = 2); along edge 1 (a short side) it spans 10 (rise 5).
  geo::Geometry g;
  std::vector<geo::Vec3> rect = {{0, 0, 0}, {10, 0, 0}, {10, 0, -4}, {0, 0, -4}};
  g.AddFace(rect.data(), 4);
  for (auto [edge, rise] : {std::pair{-1, 2.0}, {0, 2.0}, {1, 5.0}, {3, 5.0}}) {
    geo::Geometry out;
    std::string error;
    ASSERT_TRUE(geo::RoofGable(g, 45, out, error, edge)) << error;
    double top = -1;
    for (const geo::Face& f : out.faces) {
      for (uint32_t k = 0; k < f.count; ++k) top = std::max(top, out.FaceVerts(f)[k].y);
    }
    EXPECT_NEAR(top, rise, 1e-9) << "ridge edge " << edge;
  }
}

}  // namespace
}  // namespace sg

namespace sg {
namespace {

// Two boxes whose walls and roofs have materials: the library keeps each
// lot's colours (independently: the hex of 0.8, 0.2, 0.1 is cc331a), and
// the city derived from it has the input's colour at ≥ 99 % of its samples
// (compare --color, against the input read as a mesh with its materials).
TEST(CityJsonLibrary, KeepsTheAppearancesColours) {
  const char* text = R"({"type": "CityJSON", "version": "2.0",
    "transform": {"scale": [0.01, 0.01, 0.01], "translate": [100000, 400000, 0]},
    "appearance": {"materials": [{"name": "brick", "diffuseColor": [0.8, 0.2, 0.1]},
                                 {"name": "slate", "diffuseColor": [0.2, 0.2, 0.2]}]},
    "CityObjects": {
      "a": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "2",
        "boundaries": [[[0, 3, 2, 1]], [[4, 5, 6, 7]], [[0, 1, 5, 4]], [[1, 2, 6, 5]], [[2, 3, 7, 6]], [[3, 0, 4, 7]]],
        "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}, {"type": "WallSurface"}],
                      "values": [0, 1, 2, 2, 2, 2]},
        "material": {"default": {"values": [0, 1, 0, 0, 0, 0]}}}]},
      "b": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "2",
        "boundaries": [[[8, 11, 10, 9]], [[12, 13, 14, 15]], [[8, 9, 13, 12]], [[9, 10, 14, 13]], [[10, 11, 15, 14]], [[11, 8, 12, 15]]],
        "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}, {"type": "WallSurface"}],
                      "values": [0, 1, 2, 2, 2, 2]},
        "material": {"default": {"values": [0, 1, 0, 0, 0, 0]}}}]}},
    "vertices": [[0, 0, 0], [1000, 0, 0], [1000, 800, 0], [0, 800, 0],
                 [0, 0, 600], [1000, 0, 600], [1000, 800, 600], [0, 800, 600],
                 [2000, 0, 0], [2600, 0, 0], [2600, 900, 0], [2000, 900, 0],
                 [2000, 0, 900], [2600, 0, 900], [2600, 900, 900], [2000, 900, 900]]})";
  fs::path dir = fs::path(testing::TempDir()) / "city_colours";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::path file = dir / "two.city.json";
  std::ofstream(file) << text;
  extract::CityExtraction e;
  std::string error;
  ASSERT_TRUE(extract::ExtractCity(file.string(), (dir / "lib").string(), {}, e, error)) << error;
  ASSERT_EQ(e.lots.size(), 2u);
  for (const extract::CityLot& l : e.lots) {
    EXPECT_EQ(l.type, extract::CityType::Flat) << l.id;
    EXPECT_EQ(l.wall_color, "#cc331a");
    EXPECT_EQ(l.roof_color, "#333333");
  }
  extract::CityDerivation d;
  ASSERT_TRUE(extract::DeriveCity((dir / "lib" / "city.sg").string(), (dir / "lib" / "lots.geojson").string(), 0, d,
                                  error))
      << error;
  Mesh input;
  ASSERT_TRUE(LoadComparable(file.string(), DeriveLimits(), input, error)) << error;
  CompareOptions co;
  co.samples = 20000;
  co.color = true;
  Comparison c;
  ASSERT_TRUE(CompareMeshes(input, d.mesh, co, c, error)) << error;
  EXPECT_GE(c.color_within, 0.99);
  EXPECT_LE(c.hausdorff, 1e-3 * c.diagonal);
}

}  // namespace
}  // namespace sg
