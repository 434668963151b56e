// The fitting of a CityJSON city's parts (city.h): each part's triangles,
// outline and roof measurements, and the lots that derive it with the type
// grammars (city_grammar.h): one lot with the best massing, or one lot per
// roof plane, each candidate derived by the interpreter and measured against
// the part.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "compiler/ir/ir.h"
#include "extractor/city.h"
#include "runtime/geometry/polygons.h"
#include "runtime/mesh/mesh.h"

namespace sg::extract {

// One part with geometry, as the extraction works on it.
struct Unit {
  const city::CityObject* object = nullptr;
  std::string building;
  std::vector<double> triangles;  // nine coordinates each
  geo::Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  // Roof measurements: the lowest and highest roof point, the area-weighted
  // mean roof height and slope (degrees, of the pitched triangles).
  double roof_low = INFINITY, roof_high = -INFINITY, roof_mean = 0, pitch = 0;
  std::vector<geo::Vec2> outline;  // east, north; counter-clockwise
  // The outline of its floor surfaces where it has them (walls stand on it;
  // the roof may reach past it), else empty.
  std::vector<geo::Vec2> ground_outline;
  // Each roof surface: its outer ring, whether it is level, and its outline
  // seen from above (east, north; counter-clockwise).
  struct Roof {
    std::vector<geo::Vec3> ring;
    bool level = false;
    std::vector<geo::Vec2> outline;
  };
  std::vector<Roof> roofs;
  // Each triangle's material (City::materials), or -1; the area-weighted
  // mean colour of the walls and of the roofs (`#rrggbb`), empty where no
  // surface of theirs has a material.
  std::vector<int> triangle_material;
  std::string wall_color, roof_color;
};


// Triangles, box, outlines, roof measurements and colours of one object.
Unit MakeUnit(const city::CityObject& o, const std::vector<city::CityMaterial>& materials);

double SignedArea(const std::vector<geo::Vec2>& p);
geo::Vec3 VMin(const geo::Vec3& a, const geo::Vec3& b);
geo::Vec3 VMax(const geo::Vec3& a, const geo::Vec3& b);
double PointSegment(const geo::Vec2& p, const geo::Vec2& a, const geo::Vec2& b);
// Drops outline points that lie within `tol` of the line through their
// neighbours (surveyed footprints carry many), nearest first.
void Simplify(std::vector<geo::Vec2>& p, double tol);
// The footprint as a lot, starting at its longest edge (CGA's street side).
std::vector<geo::Vec3> FootprintOf(const std::vector<geo::Vec2>& outline, double ground);
// Nine coordinates per triangle of a mesh.
std::vector<double> TrianglesOf(const Mesh& m);
// A triangle list as a Mesh with one terminal, for comparing and writing;
// with `material` (one per triangle, -1 for none), each triangle shows that
// one of `materials`.
Mesh MeshOf(const std::vector<double>& tris, const std::string& name, const std::vector<int>* material = nullptr,
            const std::vector<city::CityMaterial>* materials = nullptr);

// The procedural types' grammars, compiled once (indexed by CityType), and
// the lots a part gets from them: the better of its best single massing and
// its roof planes when it lies within `limit` metres of the part, else one
// asset lot (placed when the assets are written).
class PartFitter {
 public:
  explicit PartFitter(std::vector<std::unique_ptr<ir::Program>> programs);
  ~PartFitter();
  std::vector<CityLot> LotsOf(const Unit& u, double limit) const;

 private:
  std::vector<std::unique_ptr<ir::Program>> programs_;
};

}  // namespace sg::extract
