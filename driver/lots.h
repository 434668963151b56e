// Start shapes from the command line: `--lot "x,z x,z ..."` (coordinates may be
// arithmetic over numbers and numeric attrs, e.g. `3*tiles`), `--lots
// FILE.geojson` (runtime/interp/lots_geojson.h) and `--scope WxHxD`.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "compiler/ir/ir.h"
#include "runtime/interp/derive.h"
#include "runtime/interp/lots_geojson.h"

namespace sg {

// Values of attrs usable in lot coordinates: overrides, else constant defaults.
using AttrLookup = std::vector<std::pair<std::string, double>>;

// Numeric attr values for lot coordinates: the overrides given, then every
// attr whose default is a constant number.
AttrLookup NumericAttrs(const ir::Program& program, const std::vector<std::pair<std::string, ir::Value>>& overrides);
// The start shape used when none is given: a 10 x 10 lot, CityEngine's default.
StartShape DefaultLot();

bool ParseLot(const std::string& text, const AttrLookup& attrs, std::vector<geo::Vec3>& out, std::string& error);
bool ParseScope(const std::string& text, geo::Vec3& out, std::string& error);
// The start scope's size for the checker's split-fit analysis, when `--scope` gave one.
std::optional<std::array<double, 3>> KnownScope(const std::string& scope);


}  // namespace sg
