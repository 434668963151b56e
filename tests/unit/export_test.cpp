// Exported files read back with assimp: the same triangles, and provenance.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include <cstring>
#include <random>
#include <sstream>

#include "runtime/export/export.h"
#include "runtime/export/text_format.h"
#include "test_support.h"

namespace sg::test {
namespace {

namespace fs = std::filesystem;

const char* kHouse = R"(Lot --> extrude(6) comp(f) { top : color("#aa3322") Roof. | side : Facade }
Facade --> split(x) { ~2 : color("#eeeeee") Wall. | 1 : color("#3366aa") Window. }*
)";

size_t ReadTriangles(const std::string& path, std::vector<std::string>* names = nullptr) {
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate);
  if (s == nullptr) {
    ADD_FAILURE() << imp.GetErrorString();
    return 0;
  }
  size_t tris = 0;
  for (unsigned m = 0; m < s->mNumMeshes; ++m) tris += s->mMeshes[m]->mNumFaces;
  if (names != nullptr) {
    for (unsigned c = 0; c < s->mRootNode->mNumChildren; ++c) {
      const aiNode* n = s->mRootNode->mChildren[c];
      names->push_back(n->mName.C_Str());
      for (unsigned k = 0; k < n->mNumChildren; ++k) names->push_back(n->mChildren[k]->mName.C_Str());
    }
  }
  return tris;
}

TEST(Export, EveryFormatReadsBackWithTheSameTriangles) {
  Derived d = DeriveText(kHouse);
  size_t expected = d.summary.triangles;
  ASSERT_GT(expected, 10u);
  for (auto [ext, fmt] : {std::pair{"glb", MeshFormat::Glb}, {"gltf", MeshFormat::Gltf}, {"obj", MeshFormat::Obj},
                          {"ply", MeshFormat::Ply}}) {
    Mesh copy = d.result.mesh;
    std::string path = testing::TempDir() + "/house." + ext;
    std::string error;
    ASSERT_TRUE(WriteMesh(copy, path, fmt, error)) << error;
    EXPECT_EQ(ReadTriangles(path), expected) << ext;
  }
}

TEST(Export, GltfNodesAreNamedByTerminalWithRuleProvenance) {
  Derived d = DeriveText(kHouse);
  std::string path = testing::TempDir() + "/prov.glb";
  std::string error;
  ASSERT_TRUE(WriteMesh(d.result.mesh, path, MeshFormat::Glb, error)) << error;
  std::vector<std::string> names;
  ReadTriangles(path, &names);
  auto has = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  EXPECT_TRUE(has("Window")) << ::testing::PrintToString(names);
  EXPECT_TRUE(has("Wall"));
  EXPECT_TRUE(has("Roof"));
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(bytes.find("\"rule\":\"Facade\""), std::string::npos) << "extras name the emitting rule";
  EXPECT_NE(bytes.find("\"line\":2"), std::string::npos);
}

// With instance_nodes, every terminal instance is its own node (own mesh,
// own vertex range) and reads back with the same triangles where they were:
// touching windows of one facade stay separate parts for the extractor.
TEST(Export, InstanceNodesKeepEveryTerminalInstanceApart) {
  Derived d = DeriveText(kHouse);
  const Mesh& mesh = d.result.mesh;
  size_t instances = 0;
  for (uint64_t n : mesh.symbol_instances) instances += n;
  ASSERT_EQ(mesh.instance_starts.size(), instances);
  for (auto [ext, fmt] : {std::pair{"glb", MeshFormat::Glb}, {"gltf", MeshFormat::Gltf}, {"obj", MeshFormat::Obj}}) {
    std::string path = testing::TempDir() + "/instances." + ext, error;
    ExportOptions o;
    o.instance_nodes = true;
    ASSERT_TRUE(WriteMesh(mesh, path, fmt, error, o)) << error;
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate);
    ASSERT_NE(s, nullptr) << imp.GetErrorString();
    EXPECT_EQ(s->mNumMeshes, instances) << ext;
    // Each mesh's vertices are the positions of one instance's triangles.
    size_t tris = 0;
    double worst = 0;
    for (unsigned m = 0; m < s->mNumMeshes; ++m) {
      const aiMesh* am = s->mMeshes[m];
      tris += am->mNumFaces;
      aiVector3D lo = am->mVertices[0], hi = lo;
      for (unsigned v = 0; v < am->mNumVertices; ++v) {
        lo.x = std::min(lo.x, am->mVertices[v].x), hi.x = std::max(hi.x, am->mVertices[v].x);
        lo.y = std::min(lo.y, am->mVertices[v].y), hi.y = std::max(hi.y, am->mVertices[v].y);
      }
      // A window or a wall tile is under 3 wide (and the roof is flat): a mesh
      // holding more than its instance would span the 10 x 6 facade.
      worst = std::max(worst, static_cast<double>(std::min(hi.x - lo.x, hi.y - lo.y)));
    }
    EXPECT_EQ(tris, d.summary.triangles) << ext;
    EXPECT_LT(worst, 3.0) << ext;
  }
  // A mesh that records only some instances (not from the first vertex) is
  // written one node per group, as without the option.
  {
    Mesh partial = mesh;
    partial.instance_starts.erase(partial.instance_starts.begin());
    std::string path = testing::TempDir() + "/partial.glb", error;
    ExportOptions o;
    o.instance_nodes = true;
    ASSERT_TRUE(WriteMesh(partial, path, MeshFormat::Glb, error, o)) << error;
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->mNumMeshes, mesh.groups.size());
  }
  // Without it, one node per terminal and material.
  std::string path = testing::TempDir() + "/grouped.glb", error;
  ASSERT_TRUE(WriteMesh(mesh, path, MeshFormat::Glb, error)) << error;
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->mNumMeshes, mesh.groups.size());
}

TEST(Export, AnUnwritablePathFailsWithoutLeavingFiles) {
  Derived d = DeriveText(kHouse);
  std::string error;
  EXPECT_FALSE(WriteMesh(d.result.mesh, "/nonexistent-dir/out.glb", MeshFormat::Glb, error));
  EXPECT_NE(error.find("/nonexistent-dir/out.glb"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists("/nonexistent-dir"));
}

// The OBJ writer's numbers against fmt's "{}" (the shortest form that reads
// back): every thousandth below 8192 with both signs (the fast path's domain
// and past it), random bit patterns, and the edges.
TEST(TextFormat, FloatsAreTheShortestFormFmtWrites) {
  char buf[64];
  size_t mismatches = 0;
  auto check = [&](float x) {
    std::string ours(buf, text::AppendFloat(buf, x));
    std::string want = fmt::format("{}", x);
    if (ours != want && ++mismatches <= 5) ADD_FAILURE() << fmt::format("{:.9g}: {} instead of {}", x, ours, want);
  };
  for (int k = 0; k <= 8192000; k += 3) {
    check(static_cast<float>(k / 1000.0));
    check(-static_cast<float>(k / 1000.0));
  }
  std::mt19937 rng(7);
  for (int i = 0; i < 1000000; ++i) {
    uint32_t bits = rng();
    float f;
    std::memcpy(&f, &bits, sizeof f);
    check(f);
  }
  for (float f : {0.0f, -0.0f, 0.001f, 0.0009999f, 4095.999f, 4096.0f, 4096.5f, 16777215.0f, 16777216.0f, 1e-5f,
                  1e7f, 1e16f, 3.4028235e38f, 1.17549435e-38f, 1e-45f, INFINITY, -INFINITY, NAN}) {
    check(f);
  }
  EXPECT_EQ(mismatches, 0u);
  for (uint32_t v : {0u, 9u, 10u, 99u, 100u, 65535u, 99999u, 100000u, 4294967295u}) {
    EXPECT_EQ(std::string(buf, text::AppendU32(buf, v)), std::to_string(v));
  }
}

// More vertices than one formatting job takes (65,536 lines), several groups
// and instance nodes: the same bytes on 1, 2 and 3 threads, and every `v` line
// reads back as the mesh's own position.
TEST(Export, ObjBytesDoNotDependOnThreadsAndReadBackExactly) {
  Derived d = DeriveText(R"(Lot --> extrude(31.7) comp(f) { top : Roof. | side : Facade }
Facade --> split(y) { ~0.53 : split(x) { ~0.41 : color(split.index % 3 * 0.3, 0.5, 0.5) Tile. | 0.07 : Gap. }* }*
)", {Box(43.3, 0, 37.9)});
  ASSERT_TRUE(d.result.ok());
  const Mesh& mesh = d.result.mesh;
  ASSERT_GT(mesh.vertex_count(), 2u * 65536u);
  fs::path dir = fs::temp_directory_path() / "sg_export_threads";
  fs::create_directories(dir);
  for (bool instances : {false, true}) {
    std::string first;
    for (int threads : {1, 2, 3}) {
      ExportOptions o;
      o.threads = threads;
      o.instance_nodes = instances;
      // The same name in each folder: the header names the MTL file.
      fs::create_directories(dir / fmt::format("t{}", threads));
      std::string path = (dir / fmt::format("t{}", threads) / "m.obj").string(), error;
      ASSERT_TRUE(WriteMesh(mesh, path, MeshFormat::Obj, error, o)) << error;
      std::ifstream in(path, std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (threads == 1) {
        first = bytes;
      } else {
        EXPECT_TRUE(bytes == first) << "threads " << threads << ", instance nodes " << instances;
      }
    }
    std::istringstream lines(first);
    std::string line;
    size_t v = 0, f = 0;
    bool exact = true;
    while (std::getline(lines, line)) {
      if (line.rfind("v ", 0) == 0) {
        float xyz[3];
        ASSERT_EQ(std::sscanf(line.c_str() + 2, "%f %f %f", &xyz[0], &xyz[1], &xyz[2]), 3) << line;
        for (int k = 0; k < 3; ++k) exact = exact && xyz[k] == mesh.positions[3 * v + k];
        ++v;
      } else if (line.rfind("f ", 0) == 0) {
        ++f;
      }
    }
    EXPECT_TRUE(exact);
    EXPECT_EQ(v, mesh.vertex_count());
    EXPECT_EQ(f, mesh.triangle_count());
    if (!instances) {
      EXPECT_EQ(ReadTriangles((dir / "t2" / "m.obj").string()), mesh.triangle_count());
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sg::test
