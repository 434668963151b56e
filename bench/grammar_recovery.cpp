// Grammar recovery and generalization (issue #14): CGA-style building
// grammars (examples/ and bench/grammars/) are derived on their lots, with
// one glTF node per terminal and with one per terminal instance, and the
// meshes extracted. Per grammar: the extracted grammar's lines against the
// source's (non-blank lines of the canonical text of each), nonterminals,
// the form kept, whether extrude, comp(f) and the roof operation were
// recovered, and the storey height and bay width against the source's. Then
// both grammars are derived on new start shapes (1.5x wider, 1.5x deeper,
// two storeys taller through the height attrs, another footprint) and the
// meshes compared: Chamfer and Hausdorff in % of the diagonal (targets 0.5
// and 2).
//
//   grammar_recovery [--nodes terminal|instance|both]
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "compiler/ast/ast_print.h"
#include "compiler/check/check.h"
#include "compiler/parse/parse.h"
#include "driver/lots.h"
#include "extractor/extract.h"
#include "runtime/compare/compare.h"
#include "runtime/export/export.h"

namespace fs = std::filesystem;
using namespace sg;

namespace {

struct Source {
  const char* path;  // relative to the source tree
  const char* lot;
  double width, depth;  // of the lot's box (rectangles: the lot)
  // Two storeys taller: the source's attr and value, and the eave height it gives.
  const char* taller_attr;
  double taller_value, taller_eave;
  const char* floor_attr;  // the source's storey height and bay width attrs
  const char* bay_attr;
};

const Source kSources[] = {
    {"examples/house_gable.sg", "0,0 12,0 12,8 0,8", 12, 8, "wall_height", 12, 12, "floor_height", "tile_width"},
    {"examples/cga_style.sg", "0,0 10,0 10,10 0,10", 10, 10, "Nbr_of_floors", 6, 19.2, "Floor_height", "window_width"},
    {"examples/office_tower.sg", "0,0 30,0 30,20 0,20", 30, 20, "floors", 16, 62.6, "floor_height", "tile_width"},
    {"examples/stdlib_townhouse.sg", "0,0 14,0 14,10 0,10", 14, 10, "floors", 5, 0, "floor_height", ""},
    {"examples/rotating_tower.sg", "0,0 18,0 18,18 0,18", 18, 18, "floors", 38, 0, "floor_height", ""},
    {"bench/grammars/hip_house.sg", "0,0 14,0 14,10 0,10", 14, 10, "wall_height", 9.6, 9.6, "", "bay_width"},
    {"bench/grammars/office_grid.sg", "0,0 24,0 24,15 0,15", 24, 15, "floors", 7, 26.8, "floor_height", "bay_width"},
    {"bench/grammars/shed_house.sg", "0,0 10,0 10,7 0,7", 10, 7, "wall_height", 10.5, 10.5, "", "bay_width"},
    {"bench/grammars/row_block.sg", "0,0 30,0 30,9 0,9", 30, 9, "floors", 5, 14.5, "floor_height", "house_width"},
    {"bench/grammars/l_block.sg", "0,0 20,0 20,8 8,8 8,18 0,18", 20, 18, "floors", 5, 15, "floor_height", "bay_width"},
};

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Non-blank, non-comment lines of the canonical text (what `fmt` writes).
size_t CanonicalLines(const std::string& path) {
  DiagnosticEngine diags;
  SourceManager sm;
  const uint32_t id = sm.Add(path, Read(path));
  ast::File f = Parse(sm, id, diags);
  std::istringstream lines(ast::Print(f, sm.file(id)));
  size_t n = 0;
  for (std::string line; std::getline(lines, line);) {
    size_t i = line.find_first_not_of(' ');
    if (i == std::string::npos || line.compare(i, 2, "//") == 0) continue;
    ++n;
  }
  return n;
}

std::unique_ptr<ir::Program> Compile(const std::string& path) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(path, diags);
  if (diags.has_errors()) return nullptr;
  return std::move(c.program);
}

std::optional<double> AttrValue(const ir::Program& p, const std::string& name) {
  int i = name.empty() ? -1 : p.FindAttr(name);
  if (i < 0) return std::nullopt;
  const ir::Attr& a = p.attrs[static_cast<size_t>(i)];
  if (!a.init || a.init->op != ir::ExprOp::Const || a.init->constant.type != ir::Type::Float) return std::nullopt;
  return a.init->constant.num;
}

bool DeriveOn(const ir::Program& p, StartShape s, const std::vector<std::pair<std::string, double>>& attrs, Mesh& out) {
  for (const auto& [n, v] : attrs) s.attrs.push_back({n, ir::Value::Float(v)});
  DeriveResult r = Derive(p, {s}, {});
  if (!r.ok()) return false;
  out = std::move(r.mesh);
  return true;
}

StartShape LotShape(const std::string& lot) {
  StartShape s;
  std::string error;
  ParseLot(lot, {}, s.footprint, error);
  return s;
}

// The lot scaled by (sx, sz) about its origin (x and z of each point).
std::string Scaled(const std::string& lot, double sx, double sz) {
  std::string out;
  std::istringstream in(lot);
  for (std::string pt; in >> pt;) {
    size_t c = pt.find(',');
    out += fmt::format("{}{},{}", out.empty() ? "" : " ", std::stod(pt.substr(0, c)) * sx, std::stod(pt.substr(c + 1)) * sz);
  }
  return out;
}

std::string Cell(const std::optional<std::pair<double, double>>& d) {
  if (!d) return "—";
  return fmt::format("{:.3f}/{:.2f}{}", d->first, d->second, d->first <= 0.5 && d->second <= 2 ? "" : "✗");
}

}  // namespace

int main(int argc, char** argv) {
  std::string nodes = "both";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--nodes") nodes = argv[i + 1];
  }
  const fs::path root = SG_SOURCE_DIR;
  const fs::path tmp = fs::temp_directory_path() / fmt::format("grammar_recovery_{}", ::getpid());
  fmt::print("| grammar | nodes | lines src → ex (ratio) | N | form | extrude | comp | roof src → ex | storey src → ex | bay src → ex "
             "| wider | deeper | taller | footprint |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  size_t rows = 0, lines_ok = 0, general_ok = 0, massing = 0;
  for (const Source& src : kSources) {
    const std::string path = (root / src.path).string();
    std::unique_ptr<ir::Program> sp = Compile(path);
    if (!sp) {
      fmt::print("| {} | does not compile |\n", src.path);
      continue;
    }
    const std::string text = Read(path);
    std::string src_roof = "—";
    for (const char* r : {"roofGable", "roofHip", "roofPyramid", "roofShed"}) {
      if (text.find(r) != std::string::npos) src_roof = r;
    }
    for (int instance = 0; instance < 2; ++instance) {
      if ((nodes == "terminal" && instance) || (nodes == "instance" && !instance)) continue;
      Mesh input;
      if (!DeriveOn(*sp, LotShape(src.lot), {}, input)) continue;
      const std::string stem = fs::path(src.path).stem().string();
      const fs::path dir = tmp / fmt::format("{}_{}", stem, instance);
      fs::create_directories(dir);
      const std::string glb = (dir / (stem + ".glb")).string();
      std::string error;
      ExportOptions eo;
      eo.instance_nodes = instance != 0;
      extract::Extraction e;
      if (!WriteMesh(input, glb, MeshFormat::Glb, error, eo) || !extract::Extract(glb, (dir / "out").string(), {}, e, error)) {
        fmt::print("| {} | {} | extract failed: {} |\n", stem, instance ? "instance" : "terminal", error);
        continue;
      }
      const std::string grammar = (dir / "out" / (stem + ".sg")).string();
      std::unique_ptr<ir::Program> ep = Compile(grammar);
      if (!ep) continue;
      const std::string out = Read(grammar);
      const size_t ls = CanonicalLines(path), le = CanonicalLines(grammar);
      const double ratio = static_cast<double>(le) / static_cast<double>(ls);
      std::string ex_roof = "—";
      for (const char* r : {"roofGable", "roofHip", "roofPyramid", "roofShed"}) {
        if (out.find(r) != std::string::npos) ex_roof = r;
      }
      auto show = [](std::optional<double> v) { return v ? fmt::format("{:.4g}", *v) : std::string("—"); };
      // Generalization: source on the new lot, extracted on the scope.
      auto general = [&](double sx, double sz, bool taller) -> std::optional<std::pair<double, double>> {
        std::vector<std::pair<std::string, double>> sa, ea;
        if (taller) {
          if (!src.taller_eave || !AttrValue(*ep, "wall_height")) return std::nullopt;
          sa.push_back({src.taller_attr, src.taller_value});
          ea.push_back({"wall_height", src.taller_eave});
        }
        Mesh a, b;
        StartShape es = ep->start_lot.size() >= 3 || !ep->start_scope
                            ? ScopeStart(*ep, {src.width * sx, 1, src.depth * sz})
                            : ScopeStart(*ep, {(*ep->start_scope)[0] + src.width * (sx - 1), (*ep->start_scope)[1],
                                               (*ep->start_scope)[2] + src.depth * (sz - 1)});
        if (!DeriveOn(*sp, LotShape(Scaled(src.lot, sx, sz)), sa, a) || !DeriveOn(*ep, es, ea, b)) return std::nullopt;
        CompareOptions co;
        co.samples = 50'000;
        Comparison c;
        std::string why;
        if (!CompareMeshes(a, b, co, c, why)) return std::nullopt;
        return std::make_pair(100 * c.chamfer / c.diagonal, 100 * c.hausdorff / c.diagonal);
      };
      auto wider = general(1.5, 1, false), deeper = general(1, 1.5, false), taller = general(1, 1, true),
           other = general(0.8, 1.3, false);
      bool ok = true;
      for (const auto& g : {wider, deeper, taller, other}) ok = ok && g && g->first <= 0.5 && g->second <= 2;
      ++rows;
      lines_ok += ratio <= 2;
      general_ok += ok;
      massing += e.massing_kept;
      fmt::print("| {} | {} | {} → {} ({:.2f}) | {} | {} | {} | {} | {} → {} | {} → {} | {} → {} | {} | {} | {} | {} |\n", stem,
                 instance ? "instance" : "terminal", ls, le, ratio, e.values.nonterminals, e.massing_kept ? "massing" : "placement",
                 out.find("extrude(") != std::string::npos ? "yes" : "no", out.find("comp(f)") != std::string::npos ? "yes" : "no",
                 src_roof, ex_roof, show(AttrValue(*sp, src.floor_attr)), show(AttrValue(*ep, "floor_height")),
                 show(AttrValue(*sp, src.bay_attr)), show(AttrValue(*ep, "bay_width")), Cell(wider), Cell(deeper), Cell(taller),
                 Cell(other));
      std::fflush(stdout);
    }
  }
  fmt::print("\n{} extractions: {} in the massing form, {} within 2x the source's lines, {} generalize on all four shapes "
             "(Chamfer <= 0.5%, Hausdorff <= 2%)\n",
             rows, massing, lines_ok, general_ok);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return 0;
}
