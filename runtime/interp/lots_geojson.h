// Lots from GeoJSON (`derive --lots FILE.geojson`, and the lots a city
// library is derived on): one start shape per polygon, feature properties
// overriding the attrs of the same name, in a local frame whose real-world
// origin is kept for output that returns to it (CityJSON).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "compiler/ir/ir.h"
#include "runtime/interp/derive.h"

namespace sg {

// Where GeoJSON lots lie in the world and what they are called, for output
// that goes back to real-world coordinates (CityJSON).
struct LotsFrame {
  // Real-world x, y, z of the derivation's origin: the collection's
  // `"splitgram:origin"` member, else the lowest corner (to whole metres) when
  // coordinates are large (above 1e5, where floats lose centimetres), else 0.
  std::array<double, 3> origin{0, 0, 0};
  // The collection's `"splitgram:referenceSystem"` member, if any.
  std::string reference_system;
  // Per lot read, in order: the feature's `id` (else its `id` property, else
  // `lot<k>`) and its properties as JSON text.
  std::vector<std::string> ids, properties;
};

// GeoJSON x (east), y (north) become world x and -z, so north is -z as in
// glTF; a third coordinate is the ground's height (world y; the lowest of a
// ring's, so the lot stays level).
bool LoadGeoJsonLots(const std::string& path, const ir::Program& program, std::vector<StartShape>& out,
                     std::string& error, LotsFrame* frame = nullptr);

}  // namespace sg
