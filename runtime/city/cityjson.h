// CityJSON (https://www.cityjson.org), versions 1.0, 1.1 and 2.0: reading a
// city into its objects and surfaces, and writing buildings back with LoD2
// semantics. Coordinates are turned into splitgram's frame on reading: y up,
// x east, z south (north is -z, as in glTF and GeoJSON lots), in metres
// relative to the city's origin, which is kept so that writing restores the
// real-world coordinates.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/geometry/vec.h"
#include "runtime/interp/assets.h"

namespace sg::city {

// A semantic surface's role, from its CityJSON `type`.
enum class SurfaceRole : uint8_t { Unknown, Wall, Roof, Ground, Other };
SurfaceRole RoleOf(const std::string& semantic_type);
const char* SemanticName(SurfaceRole role);

struct Surface {
  // Outer ring first, then holes; points in splitgram's frame.
  std::vector<std::vector<geo::Vec3>> rings;
  // The CityJSON semantic type (`RoofSurface`, ...), or empty.
  std::string semantic;
  SurfaceRole role = SurfaceRole::Unknown;
  // Index into City::materials, or -1.
  int material = -1;
  // Whether the surface has texture coordinates in the appearance.
  bool textured = false;
};

struct CityObject {
  std::string id;
  std::string type;
  std::vector<std::string> parents, children;
  // The object's `attributes` as JSON text ("{}" when it has none).
  std::string attributes = "{}";
  // The level of detail kept (the highest the object has), as written.
  std::string lod;
  // Surfaces of the geometries at that level of detail.
  std::vector<Surface> surfaces;
};

struct CityMaterial {
  std::string name;
  std::array<float, 3> diffuse{0.8f, 0.8f, 0.8f};
};

struct City {
  std::string version;
  // Real-world coordinates of splitgram's (0, 0, 0): CityJSON x, y, z.
  std::array<double, 3> origin{0, 0, 0};
  std::string reference_system;
  std::vector<CityObject> objects;
  std::vector<CityMaterial> materials;
  // Texture images the appearance names, those found beside the file, and
  // their bytes.
  size_t textures = 0, textures_found = 0;
  uint64_t texture_bytes = 0;
  uint64_t file_bytes = 0;
  // Things skipped (geometry templates, point and line geometry, degenerate
  // rings), one line each.
  std::vector<std::string> warnings;

  // Number of surfaces (polygons) over all objects.
  size_t polygon_count() const;
  const CityObject* Find(const std::string& id) const;
};

struct ReadLimits {
  uint64_t max_bytes = 1ull << 30;
  uint64_t max_vertices = 20'000'000;
};

// True when `path` names a CityJSON file by its extension (`.json`, with
// `.city.json` the usual form).
bool LooksLikeCityJson(const std::string& path);

// Reads a CityJSON file; false with a reason naming the file (and the line
// and column of a syntax error, or the object whose geometry is wrong).
bool ReadCityJson(const std::string& path, City& out, std::string& error, const ReadLimits& limits = {});
// The same from text in memory; `name` is what errors call it, `dir` where
// texture images are looked for (may be empty).
bool ParseCityJson(const std::string& text, const std::string& name, const std::string& dir, City& out,
                   std::string& error, const ReadLimits& limits = {});

// Triangulates a surface in its own plane (holes kept; a ring that is not
// simple falls back to a fan), appending three corners per triangle.
void TriangulateSurface(const Surface& s, std::vector<geo::Vec3>& triangles);

// The city as a mesh file reads: each surface triangulated (holes kept) as
// faces of the object it belongs to, named `Building/<id>` or
// `<parent id>/<id>` for parts, with the materials the appearance gives.
void ToIndexedMesh(const City& city, IndexedMesh& out);

// One building to write.
struct OutBuilding {
  std::string id;
  std::string type = "Building";
  // JSON text of its attributes ("{}" for none).
  std::string attributes = "{}";
  std::vector<Surface> surfaces;
};

// A derived mesh as one building per lot (Mesh::instance_lots): each terminal
// instance's triangles merged into polygons per plane, its role from the
// terminal's name (`Roof...`, `Wall...`/`Facade...`, `Ground...`/`Floor...`),
// else from which way the polygon faces. `ids` and `attributes` name the lots
// (missing ones become `lot<k>` and no attributes); lots with one id are one
// building, with the first one's attributes.
std::vector<OutBuilding> BuildingsFromMesh(const Mesh& mesh, size_t lots, const std::vector<std::string>& ids,
                                           const std::vector<std::string>& attributes);

// Writes CityJSON 2.0 (MultiSurface, LoD 2, semantic surfaces where a
// surface has a role), coordinates quantised to millimetres through
// `transform`, atomically. False with a reason.
bool WriteCityJson(const std::string& path, const std::vector<OutBuilding>& buildings,
                   const std::array<double, 3>& origin, const std::string& reference_system, std::string& error);

}  // namespace sg::city
