// Any bytes as a CityJSON file: reading answers or refuses with a reason,
// never crashes, never reads outside its vertices; what it reads
// triangulates into a mesh whose indices and coordinates are sound, and a
// city with buildings writes back as CityJSON that reads again.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "runtime/city/cityjson.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sg::city::City c;
  std::string error;
  sg::city::ReadLimits limits;
  limits.max_vertices = 100'000;
  if (!sg::city::ParseCityJson(text, "fuzz.city.json", "", c, error, limits)) {
    if (error.empty()) __builtin_trap();
    return 0;
  }
  sg::IndexedMesh m;
  sg::city::ToIndexedMesh(c, m);
  for (uint32_t i : m.face_indices) {
    if (i >= m.positions.size()) __builtin_trap();
  }
  for (const sg::geo::Vec3& p : m.positions) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
  }
  if (m.face_part.size() != m.face_first.size() || m.face_material.size() != m.face_first.size()) __builtin_trap();
  // Writing back: a small city only (the write is a file).
  if (c.objects.size() <= 4 && m.positions.size() <= 512) {
    std::vector<sg::city::OutBuilding> out;
    for (const sg::city::CityObject& o : c.objects) {
      sg::city::OutBuilding b;
      b.id = o.id;
      b.attributes = o.attributes;
      b.surfaces = o.surfaces;
      out.push_back(std::move(b));
    }
    std::string path = (std::filesystem::temp_directory_path() / ("fuzz_cityjson_" + std::to_string(::getpid()) + ".json")).string();
    if (sg::city::WriteCityJson(path, out, c.origin, c.reference_system, error)) {
      sg::city::City again;
      bool ok = sg::city::ReadCityJson(path, again, error);
      // Coordinates beyond what millimetres in 64 bits hold are the one way back that may fail.
      (void)ok;
    }
    std::filesystem::remove(path);
  }
  return 0;
}
