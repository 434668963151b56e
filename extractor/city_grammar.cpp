#include "extractor/city_grammar.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "compiler/ast/ast_print.h"
#include "compiler/base/source.h"
#include "compiler/parse/parse.h"
#include "runtime/export/export.h"

namespace sg::extract {

namespace fs = std::filesystem;

namespace {

double Median(std::vector<double> v, double fallback) {
  if (v.empty()) return fallback;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string Num(double v) {
  std::string s = fmt::format("{:.3f}", v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

const char* RoofLine(CityType t) {
  switch (t) {
    case CityType::Shed: return "roofShed(roof_pitch, shed_edge)";
    case CityType::Gable: return "roofGable(roof_pitch, overhang, overhang, false, ridge_edge)";
    case CityType::Hip: return "roofHip(roof_pitch, overhang)";
    case CityType::Pyramid: return "roofPyramid(roof_pitch)";
    default: return "";
  }
}

}  // namespace

void FootprintMeasures(const std::vector<geo::Vec3>& f, double& ln_area, double& ln_aspect) {
  double area = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    const geo::Vec3 &a = f[i], &b = f[(i + 1) % f.size()];
    area += a.x * b.z - b.x * a.z;
  }
  area = std::fabs(area) / 2;
  geo::Vec3 x = f.size() > 1 ? geo::Normalized(f[1] - f[0]) : geo::Vec3{1, 0, 0};
  geo::Vec3 z{-x.z, 0, x.x};
  double x0 = INFINITY, x1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
  for (const geo::Vec3& p : f) {
    double u = geo::Dot(p - f[0], x), w = geo::Dot(p - f[0], z);
    x0 = std::min(x0, u);
    x1 = std::max(x1, u);
    z0 = std::min(z0, w);
    z1 = std::max(z1, w);
  }
  double sx = x1 - x0, sz = z1 - z0;
  ln_area = std::log(std::max(area, 0.01));
  ln_aspect = std::log(std::max(sx, sz) / std::max(std::min(sx, sz), 0.01));
}

namespace {

// The colours each type reads (lots.geojson gives the input's).
std::string ColorAttrs(const TypeDefaults& d) {
  return fmt::format(
      "// The walls' and the roof's colours: the input's, where its appearance gives them.\n"
      "@Color\nattr wall_color = \"{}\"\n\n@Color\nattr roof_color = \"{}\"\n\n",
      d.wall_color, d.roof_color);
}

// A dormer: its top, and under it a shed roof hanging down whose upright
// faces are the dormer's front and sides.
std::string DormerBody(const TypeDefaults& d) {
  std::string s;
  s += "// Height of the top above the foot of the front wall (m).\n@Range(0.2, 50)\n";
  s += fmt::format("attr eave_height = {}\n\n", Num(d.eave_height));
  s += "// Pitch of the roof the dormer sits on (degrees): its sides are triangles\n// at this slope.\n@Range(1, 85)\n";
  s += fmt::format("attr roof_pitch = {}\n\n", Num(d.roof_pitch));
  s += "// The edge of the top at the back, where the dormer meets the roof.\n@Range(0, 64)\nattr shed_edge = 0\n\n";
  s += ColorAttrs(d);
  s += "@StartRule\nLot --> color(wall_color) extrude(eave_height) comp(f) { top : Top }\n\n";
  s += "Top --> [ color(roof_color) Roof. ] reverseNormals roofShed(roof_pitch, shed_edge) comp(f) { vertical : Wall. | all : NIL }\n";
  return s;
}

// A mass extruded to the eaves, its walls where the input has them, and a
// roof operation on top (none for flat).
std::string MassBody(CityType t, const TypeDefaults& d) {
  std::string s;
  s += "// Height of the walls, from the ground to the eaves (m).\n@Range(0.2, 300)\n";
  s += fmt::format("attr eave_height = {}\n\n", Num(d.eave_height));
  if (t != CityType::Flat) {
    s += "// Pitch of the roof planes (degrees).\n@Range(1, 85)\n";
    s += fmt::format("attr roof_pitch = {}\n\n", Num(d.roof_pitch));
  }
  if (t == CityType::Gable) {
    s += "// The footprint edge the ridge runs along on a four-sided footprint (-1: the longer sides).\n";
    s += "@Range(-1, 3)\nattr ridge_edge = -1\n\n";
  }
  if (t == CityType::Shed) s += "// The footprint edge the roof rises from.\n@Range(0, 64)\nattr shed_edge = 0\n\n";
  if (t == CityType::Gable || t == CityType::Hip) {
    s += "// How far the roof reaches past the walls, measured on the roof (m).\n@Range(0, 5)\nattr overhang = 0\n\n";
  }
  s += "// Whether the building has a floor surface (GroundSurface).\nattr ground = true\n\n";
  s += "// Where each side's wall starts, one item per footprint edge: metres above\n"
       "// the ground, or `-` for none (a side against another part); empty: every\n"
       "// wall from the ground.\n";
  s += "attr wall_base = \"\"\n\n";
  if (t != CityType::Flat) {
    s += "// Which upright faces of the roof (gable ends, the high side of a shed) are\n"
         "// walls, one item per face: `-` for none (against another part); empty: all.\n";
    s += "attr roof_sides = \"\"\n\n";
  }
  s += ColorAttrs(d);
  s += "@StartRule\nLot --> color(wall_color) extrude(eave_height) Mass\n\n";
  std::string top = t == CityType::Flat ? "color(roof_color) Roof." : "Top";
  s += fmt::format("Mass --> comp(f) {{ top : {} | bottom : Bottom | side : Side(listItem(wall_base, comp.index)) }}\n\n", top);
  if (t != CityType::Flat) {
    s += fmt::format("Top --> {} RoofShape\n\n", RoofLine(t));
    s += "RoofShape --> comp(f) { vertical : RoofSide(listItem(roof_sides, comp.index)) | all : color(roof_color) Roof. }\n\n";
    s += "RoofSide(keep) --> case keep == \"-\" : NIL else : GableWall.\n\n";
  }
  s += "Side(base) -->\n  case base == \"-\" : NIL\n  case base == \"\" || float(base) <= 0 : Wall.\n"
       "  else : split(y) { float(base) : NIL | ~1 : Wall. }\n\n";
  s += "Bottom --> case ground : Ground. else : NIL\n";
  return s;
}

}  // namespace

std::string TypeGrammarText(CityType t, const TypeDefaults& d, const std::string& source, size_t buildings) {
  std::string name = CityTypeName(t);
  std::string s = fmt::format("// Building type `{}`", name);
  if (d.parts > 0) {
    s += fmt::format(" of {}: {} lot{} of {} building{}", fs::path(source).filename().string(), d.parts,
                     d.parts == 1 ? "" : "s", buildings, buildings == 1 ? "" : "s");
  }
  s += ".\n// Defaults are the type's medians; each lot of lots.geojson carries its own.\n";
  s += fmt::format("//   splitgram derive {}.sg --lot \"0,0 12,0 12,9 0,9\" -o {}.glb\n", name, name);
  s += "version \"2023.0\"\n\n";
  return s + (t == CityType::Dormer ? DormerBody(d) : MassBody(t, d));
}

namespace {

// What a type's lots measure: over the lots that stand on the ground where
// it has any (a type of dormers and chimneys has none).
struct TypeStats {
  std::vector<double> eave, pitch, area, aspect;
  std::map<std::string, bool> buildings;
  std::map<std::string, size_t> wall_colors, roof_colors;
  size_t lots = 0, on_ground = 0;
};

// The most common key, else `fallback`.
std::string Mode(const std::map<std::string, size_t>& counts, const std::string& fallback) {
  std::string best = fallback;
  size_t n = 0;
  for (const auto& [k, c] : counts) {
    if (c > n) {
      best = k;
      n = c;
    }
  }
  return best;
}

std::map<CityType, TypeStats> CollectTypes(const CityExtraction& e) {
  std::map<CityType, TypeStats> types;
  for (bool ground_only : {true, false}) {
    for (const CityLot& l : e.lots) {
      if (l.type == CityType::Asset) continue;
      TypeStats& st = types[l.type];
      if (ground_only) {
        ++st.lots;
        st.buildings[l.building] = true;
        if (!l.on_ground) continue;
        ++st.on_ground;
      } else if (st.on_ground > 0) {
        continue;
      }
      st.eave.push_back(l.eave_height);
      st.pitch.push_back(l.roof_pitch);
      if (!l.wall_color.empty()) ++st.wall_colors[l.wall_color];
      if (!l.roof_color.empty()) ++st.roof_colors[l.roof_color];
      double a, r;
      FootprintMeasures(l.footprint, a, r);
      st.area.push_back(a);
      st.aspect.push_back(r);
    }
  }
  return types;
}

// `Fitted`: the type whose mean footprint (ln area, ln aspect) is nearest the
// lot's, among the types that stand on the ground.
std::string FittedRule(const std::map<CityType, TypeStats>& types) {
  std::vector<std::pair<CityType, std::string>> costs;
  for (const auto& [t, st] : types) {
    if (st.on_ground == 0) continue;
    double a = 0, r = 0;
    for (double v : st.area) a += v / static_cast<double>(st.area.size());
    for (double v : st.aspect) r += v / static_cast<double>(st.aspect.size());
    costs.push_back({t, fmt::format("unlike({}, {})", Num(a), Num(r))});
  }
  if (costs.empty()) return "Fitted --> NIL\n";
  if (costs.size() == 1) return fmt::format("Fitted --> {}.Lot\n", CityTypeName(costs[0].first));
  std::string s = "Fitted -->\n";
  for (size_t i = 0; i + 1 < costs.size(); ++i) {
    std::string cond;
    for (size_t j = 0; j < costs.size(); ++j) {
      if (j == i) continue;
      if (!cond.empty()) cond += " && ";
      cond += costs[i].second + " <= " + costs[j].second;
    }
    s += fmt::format("  case {} : {}.Lot\n", cond, CityTypeName(costs[i].first));
  }
  return s + fmt::format("  else : {}.Lot\n", CityTypeName(costs.back().first));
}

std::string CityGrammarText(const std::string& source, const CityExtraction& e, const std::map<CityType, TypeStats>& types) {
  bool assets = std::any_of(e.lots.begin(), e.lots.end(), [](const CityLot& l) { return l.type == CityType::Asset; });
  size_t fitted = 0;
  for (const auto& [t, st] : types) fitted += st.on_ground > 0;
  std::string s;
  s += fmt::format("// The building library of {}: {} lots of {} buildings, in {} type{}{}.\n",
                   fs::path(source).filename().string(), e.lots.size(), e.buildings.size(), types.size(),
                   types.size() == 1 ? "" : "s", assets ? " and the assets no type derives" : "");
  s += "// A lot of lots.geojson names its type and carries its measurements; a lot\n";
  s += "// that names no type gets the type whose footprints are most like its own\n";
  s += "// (area and aspect), with that type's typical measurements.\n";
  s += "//   splitgram derive city.sg --lots lots.geojson -o city.glb\n";
  s += "version \"2023.0\"\n\n";
  for (const auto& [t, st] : types) {
    std::string n = CityTypeName(t);
    std::vector<std::string> args;
    args.push_back(fmt::format("eave_height = measured(eave_height, {})", Num(Median(st.eave, 6))));
    if (t != CityType::Flat) args.push_back(fmt::format("roof_pitch = measured(roof_pitch, {})", Num(Median(st.pitch, 30))));
    args.push_back(fmt::format("wall_color = given(wall_color, \"{}\")", Mode(st.wall_colors, "#cccccc")));
    args.push_back(fmt::format("roof_color = given(roof_color, \"{}\")", Mode(st.roof_colors, "#cccccc")));
    s += fmt::format("import {} : \"{}.sg\" ({})\n", n, n, fmt::join(args, ", "));
  }
  s += "\n@Enum(\"\"";
  for (const auto& [t, st] : types) s += fmt::format(", \"{}\"", CityTypeName(t));
  if (assets) s += ", \"asset\"";
  s += ")\nattr type = \"\"\n\n";
  s += "// 0: the type's typical value.\nattr eave_height = 0\nattr roof_pitch = 0\n\n";
  s += "attr ridge_edge = -1\nattr shed_edge = 0\nattr ground = true\nattr wall_base = \"\"\nattr roof_sides = \"\"\n"
       "attr overhang = 0\n\n";
  s += "// Empty: the type's own.\nattr wall_color = \"\"\nattr roof_color = \"\"\n\n";
  if (assets) s += "// A part kept as it was: its mesh, in its box.\nattr asset = \"\"\nattr asset_height = 0\n\n";
  s += "measured(value, typical) = case value > 0 : value else : typical\n\n";
  s += "given(value, typical) = case value == \"\" : typical else : value\n\n";
  if (fitted > 1) {
    s += "sq(x) = x * x\n\n";
    s += "// How unlike a type's typical footprint (ln area, ln aspect) the lot's is.\n";
    s += "unlike(ln_area, ln_aspect) =\n  sq(ln(max(geometry.area, 0.01)) - ln_area) +\n";
    s += "  sq(ln(max(scope.sx, scope.sz) / max(min(scope.sx, scope.sz), 0.01)) - ln_aspect)\n\n";
  }
  s += "@StartRule\nLot -->\n";
  for (const auto& [t, st] : types) s += fmt::format("  case type == \"{}\" : {}.Lot\n", CityTypeName(t), CityTypeName(t));
  if (assets) s += "  case type == \"asset\" : Asset\n";
  s += "  else : Fitted\n\n";
  if (assets) s += "Asset --> s('1, asset_height, '1) i(asset)\n\n";
  return s + FittedRule(types);
}

// Grammar text in the canonical style (`splitgram fmt`'s), as a user's
// `fmt --check` expects it; text that does not parse is an internal error.
bool Canonical(const std::string& name, const std::string& text, std::string& out, std::string& error) {
  SourceManager sm;
  uint32_t id = sm.Add(name, text);
  DiagnosticEngine diags;
  ast::File file = Parse(sm, id, diags);
  if (diags.has_errors()) {
    error = fmt::format("internal error: the library's `{}` does not parse: {}", name,
                        diags.diagnostics().empty() ? "" : diags.diagnostics()[0].message);
    return false;
  }
  out = ast::Print(file, sm.file(id));
  return true;
}

bool WriteGrammar(const fs::path& path, const std::string& text, std::string& error) {
  std::string canonical;
  return Canonical(path.filename().string(), text, canonical, error) && WriteFileAtomic(path.string(), canonical, error);
}

}  // namespace

bool WriteCityLibrary(const std::string& dir, const std::string& source, const CityExtraction& e, std::string& error) {
  std::map<CityType, TypeStats> types = CollectTypes(e);
  for (const auto& [t, st] : types) {
    TypeDefaults d;
    d.eave_height = Median(st.eave, 6);
    d.roof_pitch = Median(st.pitch, 30);
    d.wall_color = Mode(st.wall_colors, d.wall_color);
    d.roof_color = Mode(st.roof_colors, d.roof_color);
    d.parts = st.lots;
    std::string text = TypeGrammarText(t, d, source, st.buildings.size());
    if (!WriteGrammar(fs::path(dir) / (std::string(CityTypeName(t)) + ".sg"), text, error)) return false;
  }
  return WriteGrammar(fs::path(dir) / "city.sg", CityGrammarText(source, e, types), error);
}

}  // namespace sg::extract
