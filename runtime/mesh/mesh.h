// The derived mesh: triangles in world coordinates (y up), each carrying the
// group it belongs to. A group is one terminal symbol (name, emitting rule and
// source line) with one material; exporters write a group as a glTF node, an
// OBJ group or a PLY face property, so every triangle leads back to the grammar.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "runtime/mesh/big_vector.h"

namespace sg {

// A material: base colour (sRGB, what CGA's color() sets), name, and a
// colour texture, either an image file's absolute path or the encoded bytes a
// file embedded (glTF buffers); a texture multiplies the base colour, as in
// glTF and OBJ's map_Kd.
struct MeshMaterial {
  std::array<float, 3> color{0.8f, 0.8f, 0.8f};
  std::string name;
  std::string texture;
  std::shared_ptr<const std::string> texture_data;
  bool textured() const { return !texture.empty() || (texture_data && !texture_data->empty()); }
  bool operator==(const MeshMaterial& o) const {
    return color == o.color && name == o.name && texture == o.texture &&
           (texture_data == o.texture_data ||
            (texture_data && o.texture_data && *texture_data == *o.texture_data));
  }
};

// A hash that agrees with MeshMaterial::operator== (embedded texture bytes
// count by their size only, so equal bytes behind different pointers hash
// alike).
inline size_t MaterialHash(const MeshMaterial& m) {
  size_t h = std::hash<std::string>()(m.name) ^ (std::hash<std::string>()(m.texture) * 31);
  for (float c : m.color) {
    const float same = c == 0 ? 0.0f : c;  // -0 == 0
    uint32_t bits;
    std::memcpy(&bits, &same, sizeof bits);
    h = h * 1000003u ^ bits;
  }
  return h * 1000003u ^ (m.texture_data ? m.texture_data->size() + 1 : 0);
}

// Finds each material's place in a list by MaterialHash, adding the ones not
// there yet: a grammar that colours every shape its own way makes as many
// materials as shapes, so a scan per lookup would be quadratic.
class MaterialIndex {
 public:
  uint32_t FindOrAdd(std::vector<MeshMaterial>& materials, MeshMaterial m) {
    const size_t hash = MaterialHash(m);
    for (auto [it, end] = index_.equal_range(hash); it != end; ++it) {
      if (materials[it->second] == m) return it->second;
    }
    const auto at = static_cast<uint32_t>(materials.size());
    index_.emplace(hash, at);
    materials.push_back(std::move(m));
    return at;
  }

 private:
  std::unordered_multimap<size_t, uint32_t> index_;
};

struct MeshSymbol {
  std::string name;
  std::string rule;
  std::string file;
  uint32_t line = 0;
};

struct MeshGroup {
  uint32_t symbol = 0;
  uint32_t material = 0;
};

struct Mesh {
  // xyz per vertex.
  BigVector<float> positions;
  // Unit normal per vertex (faces are flat: a face's vertices share its normal).
  BigVector<float> normals;
  // Texture coordinates, two per vertex, or empty when no material has a
  // texture (v up: 0 is the image's bottom row).
  BigVector<float> uvs;
  // Three vertex indices per triangle.
  BigVector<uint32_t> indices;
  // Group of each triangle.
  BigVector<uint32_t> triangle_group;
  std::vector<MeshGroup> groups;
  std::vector<MeshMaterial> materials;
  std::vector<MeshSymbol> symbols;
  // Terminal shapes emitted per symbol (the "count per rule" of a summary).
  std::vector<uint64_t> symbol_instances;
  // First vertex of each terminal instance with geometry, ascending: an
  // instance's vertices and triangles are contiguous, so this separates
  // touching copies of one terminal (export can write one node per instance).
  BigVector<uint32_t> instance_starts;
  // The start shape (lot, in the order given) each of those instances grew
  // from; empty for a mesh that was not derived.
  BigVector<uint32_t> instance_lots;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

struct MeshSummary {
  size_t vertices = 0;
  size_t triangles = 0;
  std::array<double, 3> min{0, 0, 0};
  std::array<double, 3> max{0, 0, 0};
  // Terminal instances per symbol name, sorted by name.
  std::vector<std::pair<std::string, uint64_t>> per_symbol;
};

// One terminal instance's share of a mesh: its vertices [vertex_begin,
// vertex_end) and triangles [triangle_begin, triangle_end); an instance's
// are contiguous (Mesh::instance_starts).
struct InstanceRange {
  size_t instance = 0;
  uint32_t vertex_begin = 0, vertex_end = 0;
  size_t triangle_begin = 0, triangle_end = 0;
};

// Calls fn(InstanceRange) for each terminal instance, in order.
template <typename Fn>
void ForEachInstance(const Mesh& m, Fn fn) {
  const size_t n = m.instance_starts.size(), tris = m.triangle_count();
  size_t t = 0;
  for (size_t i = 0; i < n; ++i) {
    InstanceRange r;
    r.instance = i;
    r.vertex_begin = m.instance_starts[i];
    r.vertex_end = i + 1 < n ? m.instance_starts[i + 1] : static_cast<uint32_t>(m.vertex_count());
    r.triangle_begin = t;
    while (t < tris && m.indices[3 * t] < r.vertex_end) ++t;
    r.triangle_end = t;
    fn(r);
  }
}

MeshSummary Summarize(const Mesh& mesh);
// Vertices, triangles, bounding box and per-symbol counts, one per line.
std::string FormatSummary(const MeshSummary& s);

}  // namespace sg
