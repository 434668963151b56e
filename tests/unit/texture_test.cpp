// Colour and texture through the pipeline: image decoding (SGI .rgb by hand,
// the rest through stb), texture coordinates carried by geometry operations,
// CGA's texturing operations, asset materials in derive and export, colour
// agreement in compare, and colour-aware labels and looks in the extractor.
#include "runtime/mesh/texture.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "bench/pane_facade.h"
#include "extractor/extract.h"
#include "runtime/compare/compare.h"
#include "runtime/export/export.h"
#include "runtime/geometry/geometry.h"
#include "runtime/interp/assets.h"
#include "test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

// An SGI image, 8 bits per channel, `rows[y][x]` listed bottom row first as
// the format stores them; RLE or verbatim.
std::string Sgi(const std::vector<std::vector<std::array<uint8_t, 3>>>& rows, bool rle) {
  const size_t h = rows.size(), w = rows[0].size();
  std::string out(512, '\0');
  auto be16 = [&](size_t at, uint32_t v) {
    out[at] = static_cast<char>(v >> 8);
    out[at + 1] = static_cast<char>(v & 0xff);
  };
  be16(0, 474);
  out[2] = rle ? 1 : 0;
  out[3] = 1;
  be16(4, 3);
  be16(6, static_cast<uint32_t>(w));
  be16(8, static_cast<uint32_t>(h));
  be16(10, 3);
  if (!rle) {
    for (int c = 0; c < 3; ++c) {
      for (size_t y = 0; y < h; ++y) {
        for (size_t x = 0; x < w; ++x) out += static_cast<char>(rows[y][x][static_cast<size_t>(c)]);
      }
    }
    return out;
  }
  // Each row a literal run of its w bytes, then the end marker.
  std::string data;
  std::vector<uint32_t> starts, lengths;
  const size_t table = 512 + 8 * h * 3;
  for (int c = 0; c < 3; ++c) {
    for (size_t y = 0; y < h; ++y) {
      starts.push_back(static_cast<uint32_t>(table + data.size()));
      data += static_cast<char>(0x80 | w);
      for (size_t x = 0; x < w; ++x) data += static_cast<char>(rows[y][x][static_cast<size_t>(c)]);
      data += '\0';
      lengths.push_back(static_cast<uint32_t>(w + 2));
    }
  }
  auto be32 = [&](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xff);
  };
  for (uint32_t s : starts) be32(s);
  for (uint32_t l : lengths) be32(l);
  return out + data;
}

TEST(Texture, SgiImagesDecodeTopRowFirstVerbatimAndRunLength) {
  // Bottom row red, green; top row blue, white.
  std::vector<std::vector<std::array<uint8_t, 3>>> rows = {{{255, 0, 0}, {0, 255, 0}}, {{0, 0, 255}, {255, 255, 255}}};
  for (bool rle : {false, true}) {
    TextureImage img;
    std::string error;
    ASSERT_TRUE(DecodeImage(Sgi(rows, rle), img, error)) << error;
    ASSERT_EQ(img.width, 2);
    ASSERT_EQ(img.height, 2);
    // Top row first: blue then white.
    EXPECT_EQ(img.rgba[0], 0);
    EXPECT_EQ(img.rgba[2], 255);
    EXPECT_EQ(img.rgba[4], 255);
    EXPECT_EQ(img.rgba[8], 255);  // bottom left: red
    EXPECT_EQ(img.rgba[9], 0);
    EXPECT_EQ(img.rgba[3], 255);  // opaque
  }
}

TEST(Texture, BrokenImagesAreErrorsNotCrashes) {
  std::vector<std::vector<std::array<uint8_t, 3>>> rows = {{{1, 2, 3}, {4, 5, 6}}};
  std::string good = Sgi(rows, true);
  TextureImage img;
  std::string error;
  // Cut short at every length: an error each time, never a read past the end.
  for (size_t n = 0; n < good.size(); ++n) {
    std::string cut = good.substr(0, n);
    if (DecodeImage(cut, img, error)) ADD_FAILURE() << "accepted " << n << " bytes";
  }
  // An absurd size is refused before anything is allocated.
  std::string huge = good;
  huge[6] = static_cast<char>(0xff);
  huge[8] = static_cast<char>(0xff);
  EXPECT_FALSE(DecodeImage(huge, img, error));
  EXPECT_NE(error.find("limit"), std::string::npos) << error;
  EXPECT_FALSE(DecodeImage("not an image at all", img, error));
  EXPECT_FALSE(ReadImageFile("/nonexistent/texture.png", img, error));
  EXPECT_NE(error.find("/nonexistent/texture.png"), std::string::npos);
}

TEST(Texture, SamplingPutsVZeroAtTheBottomAndWraps) {
  TextureImage img;
  img.width = 1;
  img.height = 2;
  img.rgba = {255, 0, 0, 255, 0, 0, 255, 255};  // top red, bottom blue
  auto bottom = SampleTexture(img, 0.5, 0.25), top = SampleTexture(img, 0.5, 0.75);
  EXPECT_NEAR(bottom[2], 1, 1e-6);
  EXPECT_NEAR(top[0], 1, 1e-6);
  auto wrapped = SampleTexture(img, 3.5, 1.75);
  EXPECT_NEAR(wrapped[0], 1, 1e-6);
  // PNG encoding decodes to the same texels.
  TextureImage back;
  std::string error;
  ASSERT_TRUE(DecodeImage(EncodePng(img), back, error)) << error;
  EXPECT_EQ(back.rgba, img.rgba);
}

TEST(Texture, DeltaEIsZeroForEqualColoursAndHundredFromBlackToWhite) {
  EXPECT_NEAR(DeltaE({0.3f, 0.5f, 0.7f}, {0.3f, 0.5f, 0.7f}), 0, 1e-9);
  EXPECT_NEAR(DeltaE({0, 0, 0}, {1, 1, 1}), 100, 0.05);
}

// A unit quad whose texture coordinates are (x / 10, y / 10).
geo::Geometry TexturedQuad() {
  geo::Geometry g;
  const geo::Vec3 q[4] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  g.AddFace(q, uv, 4, geo::FaceTag::None, 3);
  return g;
}

TEST(TextureCoordinates, SplitsInterpolateThemAndMirrorsKeepThemOnTheirPoints) {
  geo::Geometry part;
  geo::ClipSlab(TexturedQuad(), 0, 2, 5, part);
  ASSERT_EQ(part.faces.size(), 1u);
  EXPECT_EQ(part.faces[0].material, 3);
  ASSERT_EQ(part.uvs.size(), 2u * part.verts.size());
  for (uint32_t i = 0; i < part.verts.size(); ++i) {
    // The part is shifted by -2 along x; its coordinates stay the quad's.
    EXPECT_NEAR(part.uvs[2 * i], (part.verts[i].x + 2) / 10, 1e-6);
    EXPECT_NEAR(part.uvs[2 * i + 1], part.verts[i].y / 10, 1e-6);
  }
  // A face a split does not cut keeps its own coordinates, even where they
  // are not affine over it (a quad mapped to a trapezoid of the texture).
  geo::Geometry skewed;
  const geo::Vec3 q[4] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  const float trapezoid[8] = {0, 0, 1, 0, 1, 1, 0.2f, 0.9f};
  skewed.AddFace(q, trapezoid, 4, geo::FaceTag::None, 1);
  geo::Geometry whole;
  geo::ClipSlab(skewed, 0, -1, 20, whole);
  ASSERT_EQ(whole.uvs.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(whole.uvs[static_cast<size_t>(i)], trapezoid[i]) << i;
  geo::Geometry g = TexturedQuad();
  const bool flip[3] = {true, false, false};
  geo::MirrorAxes(g, {10, 10, 0}, flip);
  for (uint32_t i = 0; i < g.verts.size(); ++i) EXPECT_NEAR(g.uvs[2 * i], (10 - g.verts[i].x) / 10, 1e-6);
  // A face added without coordinates beside textured ones gets zeros, not
  // another face's.
  geo::Geometry mixed;
  const geo::Vec3 tri[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mixed.AddFace(tri, 3);
  const float uv[6] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
  mixed.AddFace(tri, uv, 3, geo::FaceTag::None, 1);
  ASSERT_EQ(mixed.uvs.size(), 12u);
  EXPECT_EQ(mixed.uvs[0], 0.0f);
  EXPECT_EQ(mixed.uvs[6], 0.5f);
}

// A 2 x 2 texture file in `dir`.
fs::path WriteTexture(const fs::path& dir) {
  TextureImage img;
  img.width = 2;
  img.height = 2;
  img.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  fs::path p = dir / "tex.png";
  std::string error;
  EXPECT_TRUE(WriteFileAtomic(p.string(), EncodePng(img), error)) << error;
  return p;
}

TEST(Texturing, ProjectUVGivesEachWallTheProjectionOfItsScope) {
  fs::path dir = test::FreshTestDir("texturing");
  WriteTexture(dir);
  const std::string grammar = (dir / "g.sg").string();
  std::string error;
  ASSERT_TRUE(WriteFileAtomic(grammar,
                              "Lot --> extrude(10) comp(f) { front : Wall | top : Roof. }\n"
                              "Wall --> setupProjection(0, scope.xy, 2, 5, 0.5, 0) texture(\"tex.png\") projectUV(0)\n"
                              "  split(x) { ~3 : Tile. }*\n",
                              error));
  test::Ran r = test::RunSplitgram("derive " + grammar + " -o " + (dir / "out.obj").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  IndexedMesh m;
  ASSERT_TRUE(LoadIndexedMesh((dir / "out.obj").string(), m, error)) << error;
  ASSERT_FALSE(m.corner_uv.empty());
  size_t checked = 0;
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    const MeshMaterial& mat = m.materials[m.face_material[f]];
    if (mat.texture.empty()) continue;
    EXPECT_EQ(fs::path(mat.texture).filename(), "tex.png");
    for (uint32_t i = 0; i < m.FaceSize(f); ++i) {
      const geo::Vec3& p = m.positions[m.face_indices[m.face_first[f] + i]];
      // The front face of the 10 x 10 lot lies at z = 0 and faces -z, so
      // its scope's x runs along -x from x = 10, y up: u = (10 - x + 0.5) / 2,
      // v = y / 5.
      EXPECT_NEAR(p.z, 0, 1e-6);
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i)], (10 - p.x + 0.5) / 2, 1e-4);
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i) + 1], p.y / 5, 1e-4);
      ++checked;
    }
  }
  EXPECT_GE(checked, 12u);  // three tiles, two triangles each
}

// The front wall of a 10 x 10 lot, `height` high, its coordinates set by
// `ops` after texture(): each vertex's (u, v) against want(x, y) (the wall
// lies at z = 0, its scope's x runs along -x from x = 10, y up).
void ExpectWallUVs(const std::string& ops, double height,
                   const std::function<std::array<double, 2>(double, double)>& want) {
  fs::path dir = test::FreshTestDir("texturing");
  WriteTexture(dir);
  const std::string grammar = (dir / "g.sg").string();
  std::string error;
  ASSERT_TRUE(WriteFileAtomic(grammar,
                              fmt::format("Lot --> extrude({}) comp(f) {{ front : Wall | top : Roof. }}\n"
                                          "Wall --> texture(\"tex.png\") {} Plaster.\n",
                                          height, ops),
                              error));
  test::Ran r = test::RunSplitgram("derive " + grammar + " -o " + (dir / "out.obj").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("W0307"), std::string::npos) << r.err;  // nothing ignored
  IndexedMesh m;
  ASSERT_TRUE(LoadIndexedMesh((dir / "out.obj").string(), m, error)) << error;
  ASSERT_FALSE(m.corner_uv.empty());
  size_t checked = 0;
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    if (m.materials[m.face_material[f]].texture.empty()) continue;
    for (uint32_t i = 0; i < m.FaceSize(f); ++i) {
      const geo::Vec3& p = m.positions[m.face_indices[m.face_first[f] + i]];
      const std::array<double, 2> uv = want(p.x, p.y);
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i)], uv[0], 1e-4) << ops << " at " << p.x << ", " << p.y;
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i) + 1], uv[1], 1e-4) << ops << " at " << p.x << ", " << p.y;
      ++checked;
    }
  }
  EXPECT_GE(checked, 4u) << ops;
}

// tileUV measures the world size of a unit of u and v from the coordinates
// the wall has (here one unit spans the 10 m wall) and scales them so that a
// tile spans the size asked; ~ rounds to whole tiles, ' is relative to the
// extent, 0 leaves an axis. normalizeUV maps them onto [0, 1].
TEST(Texturing, TileUVTilesByWorldSizeAndNormalizeUVMapsOntoTheUnitSquare) {
  const std::string unit = "setupProjection(0, scope.xy, '1, '1) projectUV(0) ";
  ExpectWallUVs(unit + "tileUV(0, 2, 5)", 10, [](double x, double y) {
    return std::array<double, 2>{(10 - x) / 2, y / 5};
  });
  // ~3 across 10 m: three tiles of 10/3; '0.5: two tiles up the wall.
  ExpectWallUVs(unit + "tileUV(0, ~3, '0.5)", 10, [](double x, double y) {
    return std::array<double, 2>{(10 - x) * 0.3, y / 5};
  });
  // A negative width mirrors u; 0 keeps v.
  ExpectWallUVs(unit + "tileUV(0, -5, 0)", 10, [](double x, double y) {
    return std::array<double, 2>{-(10 - x) / 5, y / 10};
  });
  // Coordinates (10 - x + 1) / 2 in [0.5, 5.5] and y / 2 in [0, 2.5] on a
  // wall 5 high.
  const std::string tiled = "setupProjection(0, scope.xy, 2, 2, 1, 0) projectUV(0) ";
  ExpectWallUVs(tiled + "normalizeUV(0, uv, collectiveAllFaces)", 5, [](double x, double y) {
    return std::array<double, 2>{(10 - x) / 10, y / 5};
  });
  // One scale for both (the larger range, 5): the aspect is kept.
  ExpectWallUVs(tiled + "normalizeUV(0, uvUniform, separatePerFace)", 5, [](double x, double y) {
    return std::array<double, 2>{(10 - x) / 10, y / 10};
  });
  ExpectWallUVs(tiled + "normalizeUV(0, v, collectiveAllFaces)", 5, [](double x, double y) {
    return std::array<double, 2>{(10 - x + 1) / 2, y / 5};
  });
}

TEST(Texturing, AMissingTextureWarnsAndKeepsTheColour) {
  fs::path dir = test::FreshTestDir("texturing");
  const std::string grammar = (dir / "g.sg").string();
  std::string error;
  ASSERT_TRUE(WriteFileAtomic(grammar, "Lot --> texture(\"none.png\") projectUV(0) color(1, 0, 0) X.\n", error));
  test::Ran r = test::RunSplitgram("derive " + grammar + " -o " + (dir / "out.glb").string(), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("none.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("W0605"), std::string::npos) << r.err;
}

// A textured asset GLB: a unit quad, texture coordinates (x, y).
fs::path WriteTexturedAsset(const fs::path& dir) {
  Mesh mesh;
  MeshMaterial mat;
  mat.color = {1, 1, 1};
  mat.name = "painted";
  mat.texture = WriteTexture(dir).string();
  mesh.materials.push_back(mat);
  mesh.symbols.push_back({"Quad", "Quad", "", 0});
  mesh.symbol_instances.push_back(1);
  mesh.groups.push_back({0, 0});
  const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  for (float p : pos) mesh.positions.push_back(p);
  for (int i = 0; i < 4; ++i) mesh.normals.insert(mesh.normals.end(), {0, 0, 1});
  for (float u : uv) mesh.uvs.push_back(u);
  mesh.indices.insert(mesh.indices.end(), {0, 1, 2, 0, 2, 3});
  mesh.triangle_group.insert(mesh.triangle_group.end(), {0, 0});
  fs::path p = dir / "quad.glb";
  std::string error;
  EXPECT_TRUE(WriteMesh(mesh, p.string(), MeshFormat::Glb, error)) << error;
  return p;
}

TEST(AssetMaterials, AGlbKeepsItsTextureAndDeriveShowsItUnlessColorSetsOne) {
  fs::path dir = test::FreshTestDir("asset_materials");
  fs::path asset = WriteTexturedAsset(dir);
  IndexedMesh m;
  std::string error;
  ASSERT_TRUE(LoadIndexedMesh(asset.string(), m, error)) << error;
  ASSERT_EQ(m.face_material.size(), m.face_first.size());
  const MeshMaterial& mat = m.materials[m.face_material[0]];
  ASSERT_TRUE(mat.texture_data && !mat.texture_data->empty()) << "the texture is embedded in the GLB";
  TextureImage img;
  ASSERT_TRUE(DecodeImage(*mat.texture_data, img, error)) << error;
  EXPECT_EQ(img.width, 2);
  // Read back with v up again (glTF stores 1 - v).
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    for (uint32_t i = 0; i < m.FaceSize(f); ++i) {
      const geo::Vec3& p = m.positions[m.face_indices[m.face_first[f] + i]];
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i)], p.x, 1e-6);
      EXPECT_NEAR(m.corner_uv[2 * (m.face_first[f] + i) + 1], p.y, 1e-6);
    }
  }
  // Derived into a scope twice as large: the asset's material and coordinates.
  auto derive = [&](const std::string& text, DeriveResult& out) {
    const std::string grammar = (dir / "g.sg").string();
    ASSERT_TRUE(WriteFileAtomic(grammar, text, error)) << error;
    extract::GrammarValues values;
    ASSERT_TRUE(extract::EvaluateFile(grammar, values, error, &out)) << error;
  };
  DeriveResult d;
  derive("Lot --> s(2, 2, 0) i(\"quad.glb\") X.\n", d);
  ASSERT_EQ(d.mesh.materials.size(), 1u);
  EXPECT_TRUE(d.mesh.materials[0].textured());
  ASSERT_EQ(d.mesh.uvs.size(), 2 * d.mesh.vertex_count());
  // The asset's u runs along its x, which the lot's scope x turns along
  // world x one way or the other: u is (x - x0) / 2 at every vertex, or
  // (x1 - x) / 2 at every vertex.
  float x0 = 1e30f, x1 = -1e30f;
  for (size_t v = 0; v < d.mesh.vertex_count(); ++v) {
    x0 = std::min(x0, d.mesh.positions[3 * v]);
    x1 = std::max(x1, d.mesh.positions[3 * v]);
  }
  EXPECT_NEAR(x1 - x0, 2, 1e-6);
  size_t forward = 0, backward = 0;
  for (size_t v = 0; v < d.mesh.vertex_count(); ++v) {
    forward += std::fabs(d.mesh.uvs[2 * v] - (d.mesh.positions[3 * v] - x0) / 2) < 1e-6 ? 1 : 0;
    backward += std::fabs(d.mesh.uvs[2 * v] - (x1 - d.mesh.positions[3 * v]) / 2) < 1e-6 ? 1 : 0;
  }
  EXPECT_TRUE(forward == d.mesh.vertex_count() || backward == d.mesh.vertex_count()) << forward << " " << backward;
  // color() is the shape's material, set: it overrides the asset's (CGA).
  DeriveResult red;
  derive("Lot --> color(1, 0, 0) i(\"quad.glb\") X.\n", red);
  ASSERT_EQ(red.mesh.materials.size(), 1u);
  EXPECT_FALSE(red.mesh.materials[0].textured());
  EXPECT_EQ(red.mesh.materials[0].color[0], 1.0f);
}

// Two boxes of one shape side by side, in colours `a` and `b`.
IndexedMesh TwoBoxes(std::array<float, 3> a, std::array<float, 3> b) {
  IndexedMesh mesh;
  mesh.part_names = {"box"};
  pane_facade_detail::Box(mesh, 0, 1, 0, 1, 0, 1);
  mesh.face_material.assign(mesh.face_first.size(), 0);
  pane_facade_detail::Box(mesh, 3, 4, 0, 1, 0, 1);
  mesh.face_material.resize(mesh.face_first.size(), 1);
  mesh.materials = {MeshMaterial{a, "a", "", nullptr}, MeshMaterial{b, "b", "", nullptr}};
  return mesh;
}

TEST(ColourLabels, PartsOfOneShapeAndAnotherColourGetALabelOfTheirOwnUnlessColAllowsIt) {
  for (auto [colours_differ, col, labels] :
       std::vector<std::tuple<bool, double, int>>{{false, 4, 1}, {true, 4, 2}, {true, 100, 1}}) {
    extract::Model m;
    std::string error;
    ASSERT_TRUE(extract::BuildModel(TwoBoxes({0.8f, 0.2f, 0.2f}, colours_differ ? std::array<float, 3>{0.2f, 0.2f, 0.8f}
                                                                                 : std::array<float, 3>{0.8f, 0.2f, 0.2f}),
                                    extract::UpAxis::Y, m, error))
        << error;
    extract::Params params;
    ASSERT_TRUE(params.Set(fmt::format("col={}", col), error)) << error;
    extract::Segmentation seg = extract::Segment(m, params);
    ASSERT_EQ(seg.components.size(), 2u);
    EXPECT_EQ(seg.labels, labels) << "colours differ: " << colours_differ << ", col " << col;
  }
}

TEST(ColourLabels, AnExtractedGrammarDerivesTheInputsColours) {
  fs::path dir = test::FreshTestDir("colour_labels");
  extract::Model m;
  std::string error;
  ASSERT_TRUE(extract::BuildModel(TwoBoxes({0.8f, 0.2f, 0.2f}, {0.2f, 0.2f, 0.8f}), extract::UpAxis::Y, m, error))
      << error;
  m.path = (dir / "boxes.obj").string();
  extract::Extraction e;
  extract::ExtractOptions options;
  ASSERT_TRUE(extract::ExtractModel(m, 0, dir.string(), options, e, error)) << error;
  extract::GrammarValues values;
  DeriveResult derived;
  ASSERT_TRUE(extract::EvaluateFile((dir / "boxes.sg").string(), values, error, &derived)) << error;
  // The input as a mesh, coloured per triangle.
  Mesh input;
  input.materials = m.materials;
  input.symbols.push_back({"input", "", "", 0});
  input.symbol_instances.push_back(1);
  for (size_t k = 0; k < m.materials.size(); ++k) input.groups.push_back({0, static_cast<uint32_t>(k)});
  for (const geo::Vec3& p : m.positions) {
    input.positions.insert(input.positions.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
    input.normals.insert(input.normals.end(), {0, 1, 0});
  }
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    for (uint32_t v : m.triangles[t]) input.indices.push_back(v);
    input.triangle_group.push_back(m.triangle_material[t]);
  }
  CompareOptions co;
  co.color = true;
  co.samples = 20000;
  Comparison c;
  ASSERT_TRUE(CompareMeshes(input, derived.mesh, co, c, error)) << error;
  EXPECT_GE(c.color_within, 0.999) << "mean ΔE " << c.color_mean_delta_e;
  // The same comparison against a grey derivation fails: the check can fail.
  Mesh grey = derived.mesh;
  for (MeshMaterial& mm : grey.materials) mm = MeshMaterial{};
  ASSERT_TRUE(CompareMeshes(input, grey, co, c, error)) << error;
  EXPECT_LT(c.color_within, 0.01);
}

}  // namespace
}  // namespace sg
