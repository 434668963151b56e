// The text of a city library (city.h): one grammar per building type, and
// city.sg, which derives each lot with the type it names or, for a lot that
// names none, the type whose footprints are most like its own.
#pragma once

#include <string>

#include "extractor/city.h"

namespace sg::extract {

// A type's typical measurements: the medians over its parts.
struct TypeDefaults {
  double eave_height = 6, roof_pitch = 30;
  // The most common colours among its lots that have one, else grey.
  std::string wall_color = "#cccccc", roof_color = "#cccccc";
  size_t parts = 0;
};

// The grammar of one procedural type; `source` is the city it came from.
std::string TypeGrammarText(CityType type, const TypeDefaults& d, const std::string& source, size_t buildings);

// Writes `<type>.sg` for every procedural type the lots use, and city.sg.
bool WriteCityLibrary(const std::string& dir, const std::string& source, const CityExtraction& e, std::string& error);

// The footprint measures city.sg compares lots by: ln of the area and ln of
// the scope's aspect (the longer side over the shorter, x along the first
// edge), as CGA computes them on the lot.
void FootprintMeasures(const std::vector<geo::Vec3>& footprint, double& ln_area, double& ln_aspect);

}  // namespace sg::extract
