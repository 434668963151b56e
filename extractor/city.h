// City-scale proceduralization (paper §5.6) of a CityJSON city: every
// building part becomes a lot (its footprint) with the massing that derives
// it (eave height, roof operation and pitch as attrs), the buildings are
// labelled into types by the roof operation that fits them, and the city
// becomes a grammar library (one grammar per type and `city.sg`, which picks
// a lot's type), a lots GeoJSON and a report. A part no type derives within
// the tolerance stays an asset. The library is derived again on the lots and
// compared with the input, building by building, before it is reported.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "runtime/city/cityjson.h"
#include "runtime/geometry/vec.h"

namespace sg::extract {

// The building types: the roof operations a part can be derived with, a
// dormer (a part sitting on a sloped roof: a flat top, a front wall and two
// triangular sides, `roofShed` turned upside down), and the asset a part
// keeps when none fits.
enum class CityType { Flat, Shed, Gable, Hip, Pyramid, Dormer, Asset };
const char* CityTypeName(CityType t);

// One part of the city with geometry (a Building without parts, or a
// BuildingPart), as a lot.
struct CityLot {
  std::string id, building;
  // The footprint, counter-clockwise seen from above, at the ground's height
  // (splitgram's frame: y up, north -z).
  std::vector<geo::Vec3> footprint;
  CityType type = CityType::Asset;
  double eave_height = 0, roof_pitch = 0;
  int ridge_edge = -1, shed_edge = 0;
  // Where each side's wall starts (city.sg's `wall_base`), empty for all
  // from the ground.
  std::string wall_base;
  // Which upright faces of the roof are walls (city.sg's `roof_sides`).
  std::string roof_sides;
  // How far a gable or hip roof reaches past the walls, on its plane.
  double overhang = 0;
  // The input's wall and roof colours (`#rrggbb`, from its appearance's
  // materials), empty where it gives none.
  std::string wall_color, roof_color;
  bool ground = false;
  // For assets: the file (relative to the library) and its box height.
  std::string asset;
  double asset_height = 0;
  // The input's surfaces of this part.
  size_t input_polygons = 0;
  // Whether the lot stands on its building's ground (not on a roof, as a
  // dormer or a chimney does): only those give a type its typical
  // measurements and footprint.
  bool on_ground = true;
  // How far the lot's massing lay from the part when it was chosen, in
  // metres (largest corner/midpoint distance, both ways); how far the best
  // single lot and the lots of its roof planes came, and the limit (1 % of
  // its building's diagonal): the report says why a part is an asset.
  double fit_distance = 0, massing_distance = INFINITY, planes_distance = INFINITY, limit = 0;
  std::string attributes = "{}";
};

// One building of the input and how its derivation from the library
// compares with it (CompareMeshes, both ways).
struct CityBuilding {
  std::string id;
  // Its parts (objects with geometry, in the input's order) and its lots.
  std::vector<size_t> parts, lots;
  double diagonal = 0, chamfer = 0, hausdorff = 0;
  bool procedural = false;
};

struct CityOptions {
  // A part's massing is kept when it lies within this fraction of its
  // building's diagonal (the per-building gate is 1 %).
  double max_hausdorff = 0.01;
  // Samples per building for the final comparison.
  uint64_t compare_samples = 20'000;
  int threads = 0;
  city::ReadLimits limits;
};

struct CityReport {
  size_t buildings = 0, parts = 0, lots = 0, procedural_parts = 0, asset_parts = 0;
  std::vector<std::pair<std::string, size_t>> types;  // type name, lots
  // The paper's compression figures: the input's polygons and bytes (its
  // file and the textures it names) against what the library stores (lot
  // footprints, asset polygons; grammar, lots and asset bytes).
  size_t input_polygons = 0, output_polygons = 0;
  uint64_t input_bytes = 0, texture_bytes = 0, grammar_bytes = 0, lots_bytes = 0, asset_bytes = 0;
  double worst_hausdorff_ratio = 0, median_hausdorff_ratio = 0, max_chamfer_ratio = 0;
  size_t buildings_within = 0;
  double seconds = 0;
  double polygon_reduction() const { return input_polygons ? 1.0 - double(output_polygons) / double(input_polygons) : 0; }
  double byte_reduction() const {
    uint64_t in = input_bytes + texture_bytes, out = grammar_bytes + lots_bytes + asset_bytes;
    return in ? 1.0 - double(out) / double(in) : 0;
  }
};

// A building's outline on the ground (the union of its parts that stand on
// it), as footprints.geojson gives it.
struct CityFootprint {
  std::string id;
  std::vector<geo::Vec3> footprint;
};

struct CityExtraction {
  city::City city;
  std::vector<CityFootprint> footprints;
  std::vector<CityLot> lots;
  std::vector<CityBuilding> buildings;
  CityReport report;
};

// Reads `path` (CityJSON) and writes the library into `out_dir`: city.sg, one
// `<type>.sg` per type found, lots.geojson, footprints.geojson, assets/city/
// and report.json. False with a reason naming the file.
bool ExtractCity(const std::string& path, const std::string& out_dir, const CityOptions& options, CityExtraction& out,
                 std::string& error);

// A library derived on lots (`derive city.sg --lots FILE`, as a new city is
// built), and how far each lot's building strays outside its lot.
struct CityDerivation {
  size_t lots = 0, triangles = 0;
  double seconds = 0;
  // Per lot, the largest horizontal distance of a derived vertex outside the
  // lot's footprint (0 when the building stays within it).
  std::vector<double> outside;
  Mesh mesh;
};
bool DeriveCity(const std::string& library, const std::string& lots_geojson, int threads, CityDerivation& out,
                std::string& error);

// The report as JSON text (report.json; `--json`).
std::string CityReportJson(const CityExtraction& e);

}  // namespace sg::extract
