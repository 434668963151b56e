// Exported files read back with assimp: the same triangles, and provenance.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <filesystem>
#include <fstream>

#include "runtime/export/export.h"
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

}  // namespace
}  // namespace sg::test
