#include "driver/commands.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "compiler/ast/ast_dump.h"
#include "compiler/ast/ast_print.h"
#include "compiler/check/check.h"
#include "compiler/parse/parse.h"
#include "driver/lots.h"
#include "driver/lsp/server.h"
#include "driver/points_cmd.h"
#include "runtime/points/splats.h"
#include "driver/edit.h"
#include "driver/roundtrip.h"
#include "driver/suggest.h"
#include "extractor/city.h"
#include "extractor/extract.h"
#include "extractor/guide.h"
#include "runtime/city/cityjson.h"
#include "runtime/export/export.h"
#include "runtime/interp/assets.h"
#include "runtime/interp/derive.h"
#include "runtime/jit/jit.h"
#include "runtime/render/render.h"

#ifndef SPLITGRAM_VERSION
#define SPLITGRAM_VERSION "dev"
#endif

namespace sg {

namespace {

constexpr int kExitOk = 0;
constexpr int kExitGrammar = 1;
constexpr int kExitUsage = 2;

struct Console {
  std::ostream& out;
  std::ostream& err;
  bool json = false;
  bool color = false;
};

// Prints diagnostics; returns true if any is an error.
bool Report(const DiagnosticEngine& diags, const SourceManager& sm, Console& con) {
  if (con.json) {
    con.out << RenderJson(diags.diagnostics(), sm) << "\n";
  } else {
    for (const Diagnostic& d : diags.diagnostics()) con.err << RenderText(d, sm, con.color);
  }
  return diags.has_errors();
}

// Options shared by every command that reads a grammar.
struct GrammarOptions {
  std::string start;
  std::string scope;
  std::string diagnostics = "text";
  uint64_t max_file_bytes = 64ull << 20;
  ProjectOptions project;
};

void AddGrammarOptions(CLI::App* cmd, GrammarOptions& o) {
  cmd->add_option("--start", o.start, "Start rule (default: the rule marked @StartRule, else the first rule)");
  cmd->add_option("--diagnostics", o.diagnostics, "Diagnostics format")->check(CLI::IsMember({"text", "json"}));
  cmd->add_option("--max-file-bytes", o.max_file_bytes, "Largest grammar file read")->capture_default_str();
  cmd->add_option("--project", o.project.dir,
                  "Project folder imports and assets resolve in (default: the nearest folder above the grammar with "
                  "a .project file or the grammar in its rules/, else the grammar's folder)");
  cmd->add_flag("--allow-outside-project", o.project.allow_outside,
                "Let imports and assets name files outside the project (absolute paths, `..` past its root)");
}

CheckOptions MakeCheckOptions(const GrammarOptions& o) {
  CheckOptions c;
  c.start_rule = o.start;
  c.max_file_bytes = o.max_file_bytes;
  c.start_scope = KnownScope(o.scope);
  c.project = o.project;
  return c;
}

// True when the compilation failed because the main file could not be read.
bool IsIoFailure(const Compilation& c) { return c.program == nullptr; }

int RunCheck(const std::vector<std::string>& files, const GrammarOptions& go, Console& con) {
  int worst = kExitOk;
  CheckOptions options = MakeCheckOptions(go);
  options.library_ok = true;
  for (const std::string& f : files) {
    DiagnosticEngine diags;
    Compilation c = CompileFile(f, diags, options);
    bool errors = Report(diags, c.sources, con);
    if (IsIoFailure(c)) {
      worst = kExitUsage;
    } else if (errors && worst == kExitOk) {
      worst = kExitGrammar;
    }
  }
  return worst;
}

int RunDump(const std::string& file, bool ast, const GrammarOptions& go, Console& con) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(file, diags, MakeCheckOptions(go));
  bool errors = Report(diags, c.sources, con);
  if (IsIoFailure(c)) return kExitUsage;
  if (ast) {
    con.out << ast::Dump(c.files[0], c.sources);
  } else if (!errors) {
    con.out << ir::Dump(*c.program);
  }
  return errors ? kExitGrammar : kExitOk;
}

// A line diff (longest common subsequence) for `fmt --check`.
std::string LineDiff(const std::string& path, const std::string& a, const std::string& b) {
  auto split = [](const std::string& s) {
    std::vector<std::string> lines;
    size_t start = 0;
    while (start < s.size()) {
      size_t nl = s.find('\n', start);
      lines.push_back(s.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
    return lines;
  };
  std::vector<std::string> x = split(a), y = split(b);
  if (x.size() * y.size() > 25'000'000) {
    return fmt::format("--- {}\n+++ {} (formatted)\n(the file is too large to show a diff)\n", path, path);
  }
  std::vector<std::vector<uint32_t>> lcs(x.size() + 1, std::vector<uint32_t>(y.size() + 1, 0));
  for (size_t i = x.size(); i-- > 0;) {
    for (size_t j = y.size(); j-- > 0;) {
      lcs[i][j] = x[i] == y[j] ? lcs[i + 1][j + 1] + 1 : std::max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  std::string out = fmt::format("--- {}\n+++ {} (formatted)\n", path, path);
  size_t i = 0, j = 0;
  while (i < x.size() || j < y.size()) {
    if (i < x.size() && j < y.size() && x[i] == y[j]) {
      ++i;
      ++j;
    } else if (j < y.size() && (i == x.size() || lcs[i][j + 1] >= lcs[i + 1][j])) {
      out += fmt::format("+{:>5}: {}\n", j + 1, y[j]);
      ++j;
    } else {
      out += fmt::format("-{:>5}: {}\n", i + 1, x[i]);
      ++i;
    }
  }
  return out;
}

// Formats files in place, or with --check reports the ones that are not
// formatted. A file with syntax errors is reported and left alone; output that
// would not parse back to itself is a formatter bug and is never written.
int RunFmt(const std::vector<std::string>& files, bool check, Console& con) {
  int worst = kExitOk;
  for (const std::string& path : files) {
    std::string text, error;
    if (!ReadFile(path, text, error, 64ull << 20)) {
      con.err << fmt::format("splitgram fmt: error: cannot read `{}`: {}\n", path, error);
      worst = kExitUsage;
      continue;
    }
    SourceManager sm;
    uint32_t id = sm.Add(path, text);
    DiagnosticEngine diags;
    ast::File file = Parse(sm, id, diags);
    if (diags.has_errors()) {
      Report(diags, sm, con);
      worst = std::max(worst, kExitGrammar);
      continue;
    }
    std::string formatted = ast::Print(file, sm.file(id));
    // The output must parse and be a fixed point of the printer.
    SourceManager sm2;
    uint32_t id2 = sm2.Add(path, formatted);
    DiagnosticEngine diags2;
    ast::File again = Parse(sm2, id2, diags2);
    if (diags2.has_errors() || ast::Print(again, sm2.file(id2)) != formatted) {
      con.err << fmt::format("splitgram fmt: internal error: formatting `{}` does not round-trip; the file was not "
                             "changed (please report this)\n", path);
      worst = kExitUsage;
      continue;
    }
    if (formatted == text) continue;
    if (check) {
      con.out << LineDiff(path, text, formatted);
      worst = std::max(worst, kExitGrammar);
      continue;
    }
    if (!WriteFileAtomic(path, formatted, error)) {
      con.err << "splitgram fmt: error: " << error << "\n";
      worst = kExitUsage;
      continue;
    }
    con.err << "formatted " << path << "\n";
  }
  return worst;
}

struct DeriveArgs {
  GrammarOptions grammar;
  std::string file;
  std::string output;
  std::vector<std::string> lots;
  std::string lots_file;
  std::vector<std::string> attrs;
  uint64_t seed = 0;
  int threads = 0;
  DeriveLimits limits;
  bool summary = false;
  bool instance_nodes = false;
  std::string missing_assets = "error";
  std::string engine = "auto";
  uint64_t max_output_bytes = 4ull << 30;
};

Engine EngineFromName(const std::string& name) {
  return name == "interp" ? Engine::Interp : name == "jit" ? Engine::Jit : Engine::Auto;
}

// Shows a progress line on a terminal while a long derivation runs.
class Progress {
 public:
  Progress(std::atomic<uint64_t>& counter, std::ostream& err, bool enabled) : counter_(counter), err_(err) {
    if (!enabled) return;
    thread_ = std::thread([this] {
      auto start = std::chrono::steady_clock::now();
      while (!done_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(500) || done_) continue;
        err_ << fmt::format("\rderiving: {} shapes", counter_.load()) << std::flush;
        shown_ = true;
      }
    });
  }
  ~Progress() { Stop(); }
  void Stop() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    if (shown_) {
      err_ << "\r\033[K" << std::flush;
      shown_ = false;
    }
  }

 private:
  std::atomic<uint64_t>& counter_;
  std::ostream& err_;
  std::atomic<bool> done_{false};
  bool shown_ = false;
  std::thread thread_;
};

bool BuildStarts(const DeriveArgs& a, const ir::Program& p, std::vector<StartShape>& starts,
                 std::vector<std::pair<std::string, ir::Value>>& overrides, std::string& error,
                 LotsFrame* frame = nullptr) {
  for (const std::string& kv : a.attrs) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      error = fmt::format("`--attr {}` must be NAME=VALUE", kv);
      return false;
    }
    std::string name = kv.substr(0, eq);
    int idx = p.FindAttr(name);
    if (idx < 0 || p.attrs[idx].is_const) {
      std::vector<std::string> names;
      for (const ir::Attr& at : p.attrs) {
        if (!at.is_const) names.push_back(at.name);
      }
      error = idx < 0 ? fmt::format("`--attr {}`: the grammar has no attr `{}` (attrs: {})", kv, name,
                                    names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")))
                      : fmt::format("`--attr {}`: `{}` is a const, not an attr", kv, name);
      return false;
    }
    ir::Value v;
    if (!ParseAttrValue(p.attrs[idx], kv.substr(eq + 1), v, error)) return false;
    overrides.emplace_back(name, v);
  }
  AttrLookup lookup = NumericAttrs(p, overrides);
  for (const std::string& lot : a.lots) {
    StartShape s;
    if (!ParseLot(lot, lookup, s.footprint, error)) {
      error = "--lot: " + error;
      return false;
    }
    starts.push_back(std::move(s));
  }
  if (frame != nullptr) {
    for (size_t k = 0; k < starts.size(); ++k) {
      frame->ids.push_back(fmt::format("lot{}", k));
      frame->properties.push_back("{}");
    }
  }
  if (!a.lots_file.empty() && !LoadGeoJsonLots(a.lots_file, p, starts, error, frame)) return false;
  if (starts.empty()) {
    StartShape s;
    if (!a.grammar.scope.empty()) {
      geo::Vec3 box;
      if (!ParseScope(a.grammar.scope, box, error)) return false;
      s = ScopeStart(p, box);
    } else {
      // The grammar's own start shape (`@StartLot`, `@StartScope`, written by
      // `extract`), else the default lot.
      s = RecordedStart(p);
    }
    starts.push_back(std::move(s));
  }
  for (StartShape& s : starts) {
    // Command-line attrs win over GeoJSON properties.
    for (const auto& o : overrides) {
      auto it = std::find_if(s.attrs.begin(), s.attrs.end(), [&](auto& kv) { return kv.first == o.first; });
      if (it != s.attrs.end()) {
        it->second = o.second;
      } else {
        s.attrs.push_back(o);
      }
    }
  }
  return true;
}

// Compiles a grammar, builds its start shapes and derives it; an exit code,
// with `r` filled on success.
int DeriveGrammar(const DeriveArgs& a, Console& con, DeriveResult& r, size_t& lots,
                  std::unique_ptr<ir::Program>* program = nullptr, LotsFrame* frame = nullptr) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(a.file, diags, MakeCheckOptions(a.grammar));
  bool errors = Report(diags, c.sources, con);
  if (IsIoFailure(c)) return kExitUsage;
  if (errors) return kExitGrammar;
  std::vector<StartShape> starts;
  std::vector<std::pair<std::string, ir::Value>> overrides;
  std::string error;
  if (!BuildStarts(a, *c.program, starts, overrides, error, frame)) {
    con.err << "splitgram: error: " << error << "\n";
    return kExitUsage;
  }
  lots = starts.size();
  DeriveOptions opts;
  opts.seed = a.seed;
  opts.threads = a.threads;
  opts.limits = a.limits;
  opts.missing_assets_warn = a.missing_assets == "warn";
  opts.engine = EngineFromName(a.engine);
  if (opts.engine == Engine::Jit && !jit::Available()) {
    con.err << "splitgram: error: --engine jit: this splitgram was built without LLVM (SPLITGRAM_WITH_LLVM=OFF)\n";
    return kExitUsage;
  }
  std::atomic<uint64_t> progress{0};
  opts.progress = &progress;
  {
    Progress shown(progress, con.err, ::isatty(2) && !con.json);
    r = Derive(*c.program, starts, opts);
  }
  for (const std::string& line : r.log) con.err << "print: " << line << "\n";
  if (!r.diagnostics.empty()) {
    DiagnosticEngine runtime;
    for (const Diagnostic& d : r.diagnostics) runtime.Add(d);
    Report(runtime, c.sources, con);
    if (!r.ok()) return kExitGrammar;
  }
  if (program) *program = std::move(c.program);
  return kExitOk;
}

// `derive ... -o X.city.json`: one CityJSON building per lot, in the lots'
// real-world frame, with LoD2 semantics from the terminals (cityjson.h).
int DeriveCityJson(const DeriveArgs& a, Console& con) {
  auto t0 = std::chrono::steady_clock::now();
  DeriveResult r;
  size_t lots = 0;
  LotsFrame frame;
  if (int code = DeriveGrammar(a, con, r, lots, nullptr, &frame); code != kExitOk) return code;
  auto t1 = std::chrono::steady_clock::now();
  // A lot's building: its `building` property (the pieces of one building a
  // city library wrote), else the lot; its attributes: the input's
  // (`cityjson`), else the lot's properties.
  std::vector<std::string> ids = frame.ids, attributes = frame.properties;
  for (size_t k = 0; k < ids.size() && k < attributes.size(); ++k) {
    nlohmann::json p = nlohmann::json::parse(attributes[k], nullptr, false);
    if (!p.is_object()) continue;
    if (p.contains("building") && p["building"].is_string()) ids[k] = p["building"].get<std::string>();
    if (p.contains("cityjson") && p["cityjson"].is_object()) attributes[k] = p["cityjson"].dump();
  }
  std::vector<city::OutBuilding> buildings = city::BuildingsFromMesh(r.mesh, lots, ids, attributes);
  size_t surfaces = 0;
  for (const city::OutBuilding& b : buildings) surfaces += b.surfaces.size();
  std::string error;
  if (!city::WriteCityJson(a.output, buildings, frame.origin, frame.reference_system, error)) {
    con.err << "splitgram: error: " << error << "\n";
    return kExitUsage;
  }
  auto t2 = std::chrono::steady_clock::now();
  con.err << fmt::format("wrote {}: {} buildings, {} surfaces from {} shapes; derive {:.2f} s, write {:.2f} s\n", a.output,
                         buildings.size(), surfaces, r.shapes, std::chrono::duration<double>(t1 - t0).count(),
                         std::chrono::duration<double>(t2 - t1).count());
  return kExitOk;
}

// What the JIT did, for derive's last line (empty when it did not run).
std::string EngineText(const EngineReport& e) {
  if (!e.native) return "";
  return fmt::format("; jit: {} expressions ({} nodes) {} {:.3f} s, {} handed back", e.native_roots, e.native_nodes,
                     e.cached ? "from the cache, compiled in" : "compiled in", e.compile_seconds, e.deopts);
}

int RunDerive(const DeriveArgs& a, Console& con) {
  auto t0 = std::chrono::steady_clock::now();
  if (city::LooksLikeCityJson(a.output)) return DeriveCityJson(a, con);
  std::optional<MeshFormat> format = FormatFromPath(a.output);
  if (!format) {
    con.err << fmt::format(
        "splitgram: error: cannot tell the format of `{}`; use .glb, .gltf, .obj, .ply or .city.json\n", a.output);
    return kExitUsage;
  }
  DeriveResult r;
  size_t lots = 0;
  if (int code = DeriveGrammar(a, con, r, lots); code != kExitOk) return code;
  auto t1 = std::chrono::steady_clock::now();
  uint64_t estimate = EstimatedBytes(r.mesh, *format);
  if (estimate > a.max_output_bytes) {
    con.err << fmt::format(
        "splitgram: error: `{}` would be about {} bytes, more than the limit of {} (raise it with "
        "`--max-output-bytes`) [E0601]\n",
        a.output, estimate, a.max_output_bytes);
    return kExitGrammar;
  }
  MeshSummary summary = Summarize(r.mesh);
  std::string error;
  ExportOptions eo;
  eo.instance_nodes = a.instance_nodes;
  eo.threads = a.threads;
  std::vector<std::string> texture_warnings;
  eo.warnings = &texture_warnings;
  if (!WriteMesh(r.mesh, a.output, *format, error, eo)) {
    con.err << "splitgram: error: " << error << "\n";
    return kExitUsage;
  }
  for (const std::string& w : texture_warnings) con.err << "splitgram: warning: " << a.output << ": " << w << "\n";
  auto t2 = std::chrono::steady_clock::now();
  if (a.summary) con.out << FormatSummary(summary);
  con.err << fmt::format("wrote {}: {} vertices, {} triangles from {} shapes ({} lot{}); derive {:.2f} s, write {:.2f} s{}\n",
                         a.output, summary.vertices, summary.triangles, r.shapes, lots, lots == 1 ? "" : "s",
                         std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
                         EngineText(r.engine));
  return kExitOk;
}

// A mesh file as a Mesh with one grey group, for previews.
struct RenderArgs {
  std::string view = "iso";
  std::string size = "800x600";
  std::string color_by = "material";
  std::string color_by_attribute;  // point clouds: a per-point attribute
  std::string points_up = "z";     // point clouds: their up axis
};

int RunRender(const DeriveArgs& a, const RenderArgs& ra, Console& con) {
  RenderOptions o;
  static const std::pair<const char*, View> kViews[] = {
      {"front", View::Front}, {"side", View::Side}, {"top", View::Top}, {"iso", View::Iso}};
  for (auto& [name, v] : kViews) {
    if (ra.view == name) o.view = v;
  }
  o.color_by = ra.color_by == "rule" ? ColorBy::Rule : ColorBy::Material;
  if (std::sscanf(ra.size.c_str(), "%dx%d", &o.width, &o.height) != 2) {
    con.err << fmt::format("splitgram render: error: `--size {}` must be WxH\n", ra.size);
    return kExitUsage;
  }
  if (FormatFromPath(a.output).has_value() || std::filesystem::path(a.output).extension() != ".png") {
    con.err << fmt::format("splitgram render: error: `{}` must be a .png file\n", a.output);
    return kExitUsage;
  }
  Mesh mesh;
  std::string error;
  std::string ext = std::filesystem::path(a.file).extension().string();
  if (ext == ".sg" || ext == ".cga") {
    DeriveResult r;
    size_t lots = 0;
    if (int code = DeriveGrammar(a, con, r, lots); code != kExitOk) return code;
    mesh = std::move(r.mesh);
  } else if (std::filesystem::exists(a.file) && points::IsPointCloudFile(a.file)) {
    points::PointCloud cloud;
    if (!points::ReadPointCloud(a.file, cloud, error)) {
      con.err << fmt::format("splitgram render: error: {}\n", error);
      return kExitUsage;
    }
    points::SplatOptions so;
    // Completed clouds show what was added; segmented ones their labels.
    for (const char* attr : {"completed", "label"})
      if (so.color_by.empty() && cloud.Find(attr)) so.color_by = attr;
    if (!ra.color_by_attribute.empty()) so.color_by = ra.color_by_attribute;
    so.y_up = ra.points_up == "y";
    if (!so.color_by.empty() && !cloud.Find(so.color_by)) {
      con.err << fmt::format("splitgram render: error: {} has no per-point attribute `{}`\n", a.file, so.color_by);
      return kExitUsage;
    }
    mesh = points::SplatMesh(cloud, so);
  } else if (!MeshFromFile(a.file, a.limits, mesh, error)) {
    con.err << fmt::format("splitgram render: error: cannot read `{}`: {}\n", a.file, error);
    return kExitUsage;
  }
  Image image;
  if (!Render(mesh, o, image, error) || !WritePng(image, a.output, error)) {
    con.err << "splitgram render: error: " << error << "\n";
    return kExitUsage;
  }
  con.err << fmt::format("wrote {}: {}x{}, {} triangles, {} view, coloured by {}\n", a.output, o.width, o.height,
                         mesh.triangle_count(), ra.view, ra.color_by);
  return kExitOk;
}

struct ExtractArgs {
  std::string model;
  std::string out_dir;
  std::vector<std::string> params;
  std::string up = "auto";
  bool explain = false;
  std::string report_dir;
  std::vector<std::string> classes;
  bool list_params = false;
  bool json = false;
  std::string target, weights, from;
  std::string form = "auto";
  int max_evaluations = 1000;
  double city_tolerance = 1;
  DeriveLimits limits;
};

// `extract CITY.city.json -o DIR`: the city's building library (city.h).
int RunExtractCity(const ExtractArgs& a, Console& con) {
  extract::CityOptions o;
  o.limits = {a.limits.max_mesh_bytes, a.limits.max_mesh_vertices};
  o.max_hausdorff = a.city_tolerance / 100;
  extract::CityExtraction e;
  std::string error;
  if (!extract::ExtractCity(a.model, a.out_dir, o, e, error)) {
    con.err << "splitgram extract: error: " << error << "\n";
    return kExitUsage;
  }
  for (const std::string& w : e.city.warnings) con.err << "splitgram extract: warning: " << a.model << ": " << w << "\n";
  const extract::CityReport& r = e.report;
  if (a.json) {
    con.out << extract::CityReportJson(e);
    return kExitOk;
  }
  std::string types;
  for (const auto& [n, k] : r.types) types += fmt::format("{}{} {}", types.empty() ? "" : ", ", k, n);
  con.out << fmt::format("{} buildings, {} parts, {} lots: {}\n", r.buildings, r.parts, r.lots, types);
  auto fewer = [](double reduction) {
    return reduction >= 0 ? fmt::format("{:.1f} % fewer", 100 * reduction) : fmt::format("{:.1f} % more", -100 * reduction);
  };
  con.out << fmt::format("polygons: {} -> {} ({}); bytes: {} + {} texture -> {} grammar + {} lots + {} assets ({})\n",
                         r.input_polygons, r.output_polygons, fewer(r.polygon_reduction()), r.input_bytes, r.texture_bytes,
                         r.grammar_bytes, r.lots_bytes, r.asset_bytes, fewer(r.byte_reduction()));
  con.out << fmt::format("derived again: {} of {} buildings within Hausdorff {:.0f} % of their diagonal (worst {:.2f} %, "
                         "median {:.3f} %); {:.2f} s\n",
                         r.buildings_within, r.buildings, 100 * o.max_hausdorff, 100 * r.worst_hausdorff_ratio,
                         100 * r.median_hausdorff_ratio, r.seconds);
  con.err << fmt::format("wrote {}/city.sg, {} type grammar{}, lots.geojson, footprints.geojson, report.json{}\n", a.out_dir,
                         r.types.size() - (r.asset_parts > 0), r.types.size() - (r.asset_parts > 0) == 1 ? "" : "s",
                         r.asset_parts > 0 ? ", assets/city/" : "");
  return kExitOk;
}

int RunExtract(const ExtractArgs& a, Console& con) {
  if (a.list_params) {
    con.out << extract::ParamTable();
    return kExitOk;
  }
  if (a.model.empty() || a.out_dir.empty()) {
    con.err << "splitgram extract: error: give a model and `-o DIR`\n";
    return kExitUsage;
  }
  if (city::LooksLikeCityJson(a.model)) return RunExtractCity(a, con);
  if (std::filesystem::exists(a.model) && points::IsPointCloudFile(a.model)) {
    // Segmentation, labels and completion of scans are built; a grammar from
    // their components (D on point sets, PLY terminals) is not yet.
    con.err << fmt::format(
        "splitgram extract: error: `{}` is a point cloud; grammars are extracted from meshes. For scans, "
        "`splitgram segment` gives the components and labels and `splitgram complete` fills occlusions from them\n",
        a.model);
    return kExitUsage;
  }
  extract::ExtractOptions o;
  o.load.up = a.up;
  o.massing = a.form != "placement";
  o.massing_force = a.form == "massing";
  o.load.limits = a.limits.mesh();
  std::string error;
  // Start from the parameters an earlier extraction recorded (`@Extracted`), then --param.
  if (!extract::StartParams(a.from, a.params, o.params, error)) {
    con.err << "splitgram extract: error: " << error << "\n";
    return kExitUsage;
  }
  // A guided search reads the model; the extraction then uses it as read.
  extract::Model model;
  bool loaded = false;
  double read_seconds = 0;
  if (!a.target.empty()) {
    extract::Target target;
    if (!extract::ParseTarget(a.target, target, error) || (!a.weights.empty() && !extract::ParseWeights(a.weights, target, error))) {
      con.err << "splitgram extract: error: --target/--weights: " << error << "\n";
      return kExitUsage;
    }
    auto t0 = std::chrono::steady_clock::now();
    if (!extract::LoadModel(a.model, o.load, model, error)) {
      con.err << fmt::format("splitgram extract: error: cannot read `{}`: {}\n", a.model, error);
      return kExitUsage;
    }
    read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loaded = true;
    extract::GuideOptions go;
    go.max_evaluations = a.max_evaluations;
    bool tty = ::isatty(2) != 0;
    go.progress = [&](int n, double phi) {
      if (tty && (n % 5 == 0)) con.err << fmt::format("\rguided search: {} evaluations, best Φ {:.4f}   ", n, phi) << std::flush;
    };
    extract::GuideResult g = extract::Guide(model, target, o.params, go);
    if (tty) con.err << "\r" << std::string(60, ' ') << "\r";
    con.err << fmt::format("Γ*: {}\n", extract::FormatTarget(target));
    con.err << fmt::format("Γ' (f): {}; Φ = {:.4f}\n", extract::FormatValues(g.reached), g.phi);
    con.err << fmt::format("Θ': {}\n", g.params.ToString());
    con.err << fmt::format("{} evaluations ({} segmentations) in {:.2f} s, {:.1f} ms each\n", g.evaluations, g.segmentations,
                           g.seconds, 1e3 * g.seconds / std::max(1, g.evaluations));
    o.params = g.params;
  }
  extract::Extraction e;
  if (!(loaded ? extract::ExtractModel(std::move(model), read_seconds, a.out_dir, o, e, error)
               : extract::Extract(a.model, a.out_dir, o, e, error))) {
    con.err << "splitgram extract: error: " << error << "\n";
    return kExitUsage;
  }
  for (const std::string& w : e.model.warnings) con.err << "splitgram extract: warning: " << a.model << ": " << w << "\n";
  double total = 0;
  for (const extract::StageTime& s : e.stages) {
    con.err << fmt::format("{:<9} {:>7.3f} s  {}\n", s.stage, s.seconds, s.summary);
    total += s.seconds;
  }
  con.err << fmt::format("{:<9} {:>7.3f} s\n", "total", total);
  if (a.json) {
    con.out << extract::ValuesJson(e.values) << "\n";
  } else {
    con.out << fmt::format("Γ: {}\n", extract::FormatValues(e.values));
  }
  if (a.explain || !a.report_dir.empty() || !a.classes.empty()) {
    std::string table = extract::ExplainLabels(e);
    std::string classes;
    if (!a.classes.empty()) classes = extract::FormatClassReport(extract::ReportClasses(e, a.classes));
    if (a.explain) con.err << table;
    con.out << classes;
    if (!a.report_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(a.report_dir, ec);
      std::string stem = std::filesystem::path(a.model).stem().string();
      std::string why;
      if (!WriteFileAtomic((std::filesystem::path(a.report_dir) / (stem + "_labels.txt")).string(),
                           table + (classes.empty() ? "" : "\n" + classes), why)) {
        con.err << "splitgram extract: error: " << why << "\n";
        return kExitUsage;
      }
      for (const char* view : {"iso", "front"}) {
        std::string png = (std::filesystem::path(a.report_dir) / fmt::format("{}_labels_{}.png", stem, view)).string();
        if (!WriteLabelPng(e, std::string(view) == "iso" ? View::Iso : View::Front, png, why)) {
          con.err << "splitgram extract: error: " << why << "\n";
          return kExitUsage;
        }
        con.err << "wrote " << png << "\n";
      }
    }
  }
  return kExitOk;
}

// Γ of a grammar, derived on the start shapes given (as for derive), else on
// its `@StartScope`, else the default lot.
int RunStats(const DeriveArgs& a, bool json, Console& con) {
  if (!std::filesystem::exists(a.file)) {
    con.err << fmt::format("splitgram stats: error: cannot read `{}`: no such file\n", a.file);
    return kExitUsage;
  }
  DeriveResult r;
  size_t lots = 0;
  std::unique_ptr<ir::Program> program;
  if (int code = DeriveGrammar(a, con, r, lots, &program); code != kExitOk) return code;
  extract::GrammarValues g = extract::Evaluate(*program, r);
  if (json) {
    con.out << extract::ValuesJson(g) << "\n";
  } else {
    con.out << fmt::format("alphabet      |Σ| {}\nnonterminals  |N| {}\nrepetitions       {:.4g}\ncomponents    |C| {}\n"
                           "rules reached     {}\npatterns applied  {}\nterminal instances {}\n",
                           g.alphabet, g.nonterminals, g.repetitions, g.components, g.rules, g.patterns, g.components);
  }
  return kExitOk;
}

// Start shapes, attrs, seed, threads and limits: shared by derive and render.
void AddDeriveOptions(CLI::App* cmd, DeriveArgs& d) {
  cmd->add_option("--lot", d.lots, "Footprint polygon \"x,z x,z ...\" (repeatable; coordinates may use attrs)");
  cmd->add_option("--lots", d.lots_file, "GeoJSON file of footprints; feature properties override attrs");
  cmd->add_option("--scope", d.grammar.scope, "Box start shape WxHxD (H=0: a lot, D=0: a facade)");
  cmd->add_option("--attr", d.attrs, "Override an attr: NAME=VALUE (repeatable)");
  cmd->add_option("--seed", d.seed, "Random seed")->capture_default_str();
  cmd->add_option("--threads", d.threads, "Worker threads (0: all cores)")->capture_default_str();
  cmd->add_option("--max-shapes", d.limits.max_shapes, "Stop after this many shapes")->capture_default_str();
  cmd->add_option("--max-depth", d.limits.max_depth, "Longest chain of shapes")->capture_default_str();
  cmd->add_option("--max-triangles", d.limits.max_triangles, "Stop after this many triangles")->capture_default_str();
  cmd->add_option("--max-seconds", d.limits.max_seconds, "Wall-clock limit (0: none)")->capture_default_str();
  cmd->add_option("--max-repeat", d.limits.max_repeat, "Copies one repeat() may make")->capture_default_str();
  cmd->add_option("--max-mesh-bytes", d.limits.max_mesh_bytes, "Largest mesh file read")->capture_default_str();
  cmd->add_option("--max-mesh-vertices", d.limits.max_mesh_vertices, "Most vertices in a mesh read")->capture_default_str();
  cmd->add_option("--max-mesh-seconds", d.limits.max_mesh_seconds, "Longest a mesh reader may take")->capture_default_str();
  cmd->add_option("--missing-assets", d.missing_assets,
                  "An asset that cannot be read: an error, or a warning and no geometry (as in CityEngine)")
      ->check(CLI::IsMember({"error", "warn"}))
      ->capture_default_str();
  cmd->add_option("--engine", d.engine,
                  "Expressions by the interpreter, by native code from the LLVM JIT, or auto: the JIT once they have "
                  "done enough work to pay for compiling (the output is the same)")
      ->check(CLI::IsMember({"interp", "jit", "auto"}))
      ->capture_default_str();
  AddGrammarOptions(cmd, d.grammar);
}

}  // namespace

int RunCli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"splitgram: split grammars in the style of CityEngine CGA, checked and derived to meshes"};
  app.set_version_flag("--version", std::string("splitgram ") + SPLITGRAM_VERSION);
  app.require_subcommand(1);
  Console con{out, err};
  con.color = ::isatty(2) != 0 && &err == &std::cerr;

  GrammarOptions check_opts;
  std::vector<std::string> check_files;
  CLI::App* check = app.add_subcommand("check", "Parse and check grammar files; report every problem found");
  check->add_option("files", check_files, "Grammar files")->required();
  check->add_option("--scope", check_opts.scope, "Start scope WxHxD, to check that splits fit it");
  AddGrammarOptions(check, check_opts);

  DeriveArgs d;
  CLI::App* derive = app.add_subcommand("derive", "Derive a mesh from a grammar");
  derive->add_option("file", d.file, "Grammar file")->required();
  derive->add_option("-o,--output", d.output, "Output mesh: .glb, .gltf, .obj (+.mtl) or .ply")->required();
  AddDeriveOptions(derive, d);
  derive->add_option("--max-output-bytes", d.max_output_bytes, "Largest output file written")->capture_default_str();
  derive->add_flag("--summary", d.summary, "Print vertex and triangle counts, bounds and terminals per name");
  derive->add_flag("--instance-nodes", d.instance_nodes,
                   "One glTF node (OBJ object) per terminal instance, not per terminal: parts stay apart when read again");

  DeriveArgs rd;
  RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "Draw a shaded PNG of a grammar (derived first) or a mesh file");
  render->add_option("file", rd.file, "Grammar (.sg) or mesh file (OBJ, PLY, glTF/GLB, STL, OFF)")->required();
  render->add_option("-o,--output", rd.output, "Output image (.png)")->required();
  render->add_option("--view", ra.view, "Camera")->check(CLI::IsMember({"front", "side", "top", "iso"}))->capture_default_str();
  render->add_option("--size", ra.size, "Image size WxH")->capture_default_str();
  render->add_option("--color-by", ra.color_by, "Colour faces by material or by the terminal that made them")
      ->check(CLI::IsMember({"material", "rule"}))
      ->capture_default_str();
  render->add_option("--points-by", ra.color_by_attribute,
                     "Point clouds (drawn as splats): colour by this per-point attribute (default: completed, else label)");
  render->add_option("--points-up", ra.points_up, "Point clouds: the up axis (scans are z-up; `splitgram sample` keeps the mesh's)")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  AddDeriveOptions(render, rd);


  ExtractArgs ea;
  CLI::App* extract_cmd =
      app.add_subcommand("extract", "Turn a mesh (OBJ, PLY, OFF, STL, glTF/GLB) into a grammar and its assets");
  extract_cmd->add_option("model", ea.model, "Mesh file, or a CityJSON city (.json): a building library");
  extract_cmd->add_option("-o,--output", ea.out_dir, "Output folder: DIR/<model>.sg and DIR/assets/<model>/");
  extract_cmd->add_option("--param", ea.params, "Set a parameter of Θ: NAME=VALUE (repeatable; see --list-params)");
  extract_cmd->add_option("--up", ea.up, "The file's up axis (auto: z for OFF, PLY and STL, else y)")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->capture_default_str();
  extract_cmd->add_flag("--explain", ea.explain, "Print which components went to which rule");
  extract_cmd
      ->add_option("--city-tolerance", ea.city_tolerance,
                   "CityJSON input: how far (percent of its building's diagonal) a part's massing may lie from it "
                   "before the part is kept as an asset")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  extract_cmd->add_option("--form", ea.form,
                          "auto: the massing form (extrude, comp(f), splits, roof) when it derives the model, else the "
                          "placement form; placement; massing: the massing form whenever one is found")
      ->check(CLI::IsMember({"auto", "placement", "massing"}))
      ->capture_default_str();
  extract_cmd->add_option("--report", ea.report_dir, "Write the label table and PNGs coloured by label into DIR");
  extract_cmd->add_option("--class", ea.classes,
                          "A ground-truth class word in the input's part names (repeatable): labels and purity per class");
  extract_cmd->add_flag("--list-params", ea.list_params, "Print the parameters with their defaults and ranges");
  extract_cmd->add_option("--target", ea.target,
                          "Guided: search Θ for these grammar values, e.g. alphabet=6,nonterminals=3,repetitions=8,components=120");
  extract_cmd->add_option("--weights", ea.weights, "Weights of the target values, e.g. components=0.5");
  extract_cmd->add_option("--from", ea.from, "Start from the parameters an extracted grammar records");
  extract_cmd->add_option("--max-evaluations", ea.max_evaluations, "Guided search budget")->capture_default_str();
  extract_cmd->add_flag("--json", ea.json, "Print Γ as JSON");
  extract_cmd->add_option("--max-mesh-bytes", ea.limits.max_mesh_bytes, "Largest mesh file read")->capture_default_str();
  extract_cmd->add_option("--max-mesh-vertices", ea.limits.max_mesh_vertices, "Most vertices in a mesh read")
      ->capture_default_str();
  extract_cmd->add_option("--max-mesh-seconds", ea.limits.max_mesh_seconds, "Longest the mesh reader may take")
      ->capture_default_str();

  SuggestArgs sa;
  CLI::App* suggest_cmd = app.add_subcommand(
      "suggest", "Write the N most different grammars of a model, each with a picture, and DIR/index.html to pick one");
  suggest_cmd->add_option("model", sa.model, "Mesh file")->required();
  suggest_cmd->add_option("-o,--output", sa.out_dir, "Output folder: DIR/index.html and DIR/grammar-K/")->required();
  suggest_cmd->add_option("-n", sa.count, "How many grammars")->capture_default_str();
  suggest_cmd->add_option("--samples", sa.samples, "Points of the parameter space sampled")->capture_default_str();
  suggest_cmd->add_option("--min-difference", sa.min_difference,
                          "Smallest distance between two suggestions (0.2: about 20% in each grammar value)")
      ->capture_default_str();
  suggest_cmd->add_option("--param", sa.params, "Start from this parameter value: NAME=VALUE (repeatable)");
  suggest_cmd->add_option("--from", sa.from, "Start from the parameters an extracted grammar records");
  suggest_cmd->add_option("--up", sa.up, "The model's up axis")->check(CLI::IsMember({"auto", "y", "z"}))->capture_default_str();
  suggest_cmd->add_flag("--json", sa.json, "Print the suggestions as JSON");

  CompareArgs ca;
  CLI::App* compare_cmd = app.add_subcommand("compare", "Distances between two meshes (or grammars, derived first)");
  compare_cmd->add_option("a", ca.a, "Reference mesh or grammar")->required();
  compare_cmd->add_option("b", ca.b, "Mesh or grammar to compare with it")->required();
  compare_cmd->add_option("--samples", ca.options.samples, "Surface samples per mesh")->capture_default_str();
  compare_cmd->add_option("--seed", ca.options.seed, "Sampling seed")->capture_default_str();
  compare_cmd->add_option("--tau", ca.tau, "F-score tolerance: a length, or a percentage of A's diagonal (default 0.5%)");
  compare_cmd->add_option("--threads", ca.options.threads, "Worker threads (0: all cores)")->capture_default_str();
  const std::map<std::string, CompareOptions::Volume> volume_modes = {{"off", CompareOptions::Volume::Off},
                                                                      {"closed", CompareOptions::Volume::WhenClosed},
                                                                      {"always", CompareOptions::Volume::Always}};
  compare_cmd->add_option("--iou", ca.options.volume,
                          "Volumetric IoU: closed (when both meshes are closed), always (approximate if not), off")
      ->transform(CLI::CheckedTransformer(volume_modes))
      ->default_str("off");
  compare_cmd->add_option("--volume-samples", ca.options.volume_samples, "Points tested for the IoU")->capture_default_str();
  compare_cmd->add_flag("--json", ca.json, "Print JSON");
  compare_cmd->add_flag("--color", ca.options.color,
                        "Colour agreement: B's colour at each sample against A's at the nearest point (textures sampled)");
  compare_cmd->add_option("--max-delta-e", ca.options.max_delta_e, "Colour difference (CIE76 ΔE) a sample may have and agree")
      ->capture_default_str();
  compare_cmd->add_option("--heatmap", ca.heatmap,
                          "Write both directions: A coloured by its distance to B, and B by its distance to A "
                          "(.png: side by side; .glb, .gltf, .obj, .ply: the two beside each other)");
  compare_cmd->add_option("--worst-parts", ca.options.worst_parts, "List this many parts of each mesh farthest from the other")
      ->capture_default_str();

  RoundtripArgs rt;
  CLI::App* roundtrip_cmd = app.add_subcommand(
      "roundtrip", "Extract a model, check and derive the grammar, compare with the model; exit 1 when a threshold fails");
  roundtrip_cmd->add_option("models", rt.models,
                            "Mesh files or folders (searched recursively for the formats it reads); more than one, a "
                            "folder or --manifest runs the library gate: one report for all");
  roundtrip_cmd->add_option("--grammar", rt.grammar, "Check this (edited) grammar against the model instead of extracting");
  roundtrip_cmd->add_option("-o,--output", rt.out_dir, "Keep the extracted grammar in DIR (default: a temporary folder)");
  roundtrip_cmd->add_option("--param", rt.params, "Extractor parameter NAME=VALUE (repeatable)");
  roundtrip_cmd->add_option("--up", rt.up, "The model's up axis")->check(CLI::IsMember({"auto", "y", "z"}))->capture_default_str();
  roundtrip_cmd->add_option("--samples", rt.options.samples, "Surface samples per mesh")->capture_default_str();
  roundtrip_cmd->add_option("--seed", rt.options.seed, "Sampling seed")->capture_default_str();
  roundtrip_cmd->add_option("--tau", rt.tau, "F-score tolerance: a length or a percentage of the diagonal (default 0.5%)");
  roundtrip_cmd->add_option("--max-chamfer", rt.max_chamfer, "Fail above this Chamfer distance (a length, or N% of the diagonal)");
  roundtrip_cmd->add_option("--max-hausdorff", rt.max_hausdorff, "Fail above this Hausdorff distance (a length, or N%)");
  roundtrip_cmd->add_option("--min-fscore", rt.min_fscore, "Fail below this F-score (0..1, or N%)");
  roundtrip_cmd->add_option("--min-color", rt.min_color,
                            "Fail when fewer of the derived mesh's samples than this (0..1, or N%) have the model's colour "
                            "at the nearest point (ΔE within --max-delta-e)");
  roundtrip_cmd->add_option("--max-delta-e", rt.options.max_delta_e, "Colour difference (CIE76 ΔE) a sample may have and agree")
      ->capture_default_str();
  roundtrip_cmd->add_option("--min-iou", rt.min_iou, "Fail below this volumetric IoU (0..1, or N%; measured even if not closed)");
  roundtrip_cmd->add_option("--iou", rt.options.volume,
                            "Volumetric IoU: closed (when both meshes are closed), always (approximate if not), off")
      ->transform(CLI::CheckedTransformer(volume_modes))
      ->default_str("off");
  roundtrip_cmd->add_option("--volume-samples", rt.options.volume_samples, "Points tested for the IoU")->capture_default_str();
  roundtrip_cmd->add_option("--threads", rt.options.threads, "Threads for the distances (0: all cores; a library run "
                            "gives each of its jobs its share)")->capture_default_str();
  roundtrip_cmd->add_option("--junit", rt.junit, "Write a JUnit XML report");
  roundtrip_cmd->add_option("--worst-parts", rt.options.worst_parts,
                            "List this many parts of the model and of the derived mesh farthest from the other")
      ->capture_default_str();
  roundtrip_cmd->add_option("--heatmap", rt.heatmap, "Write the heat map of both directions (.png, .glb, .gltf, .obj, .ply)");
  roundtrip_cmd->add_flag("--json", rt.json, "Print JSON");
  roundtrip_cmd->add_option("--manifest", rt.manifest,
                            "Library gate: the models, grammars, thresholds and parameters in this JSON or TOML file");
  roundtrip_cmd->add_option("--jobs,-j", rt.jobs, "Library gate: models checked at once")->capture_default_str()->check(
      CLI::Range(1, 256));
  roundtrip_cmd->add_option("--model-seconds", rt.model_seconds,
                            "Library gate: stop a model's check after this many seconds; it fails (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  roundtrip_cmd->add_option("--summary-md", rt.summary_md, "Library gate: write a Markdown summary table");
  roundtrip_cmd->add_option("--artifacts", rt.artifacts, "Library gate: write the heat map of every failing model into DIR");
  roundtrip_cmd->add_option("--baseline", rt.baseline,
                            "Library gate: fail a model whose metrics got worse than in this stored run by more than "
                            "--max-regression");
  roundtrip_cmd->add_option("--max-regression", rt.max_regression, "Relative tolerance against the baseline (N% or a fraction)")
      ->capture_default_str();
  roundtrip_cmd->add_flag("--update-baseline", rt.update_baseline, "Rewrite the --baseline file with this run's metrics");
  roundtrip_cmd->add_flag("--heatmap-if-failing", rt.heatmap_if_failing, "Write --heatmap only when a threshold fails");
  roundtrip_cmd->add_flag("--check-idempotent", rt.check_idempotent,
                          "Extract the derived mesh again: the grammar values and patterns must not change");

  EditArgs ed;
  CLI::App* edit_cmd = app.add_subcommand("edit", "Edit a grammar: push-pull an attr, a new start scope, replicate/join a "
                                                  "repeat, copy one rule's content into another; the result must check");
  edit_cmd->add_option("grammar", ed.grammar, "Grammar file")->required();
  edit_cmd->add_option("-o,--output", ed.output, "Write the edited grammar here")->required();
  edit_cmd->add_option("--set", ed.set, "NAME=VALUE: an attr's value (push-pull through a size attr; repeatable)");
  edit_cmd->add_option("--scope", ed.scope, "WxHxD: record this start scope (@StartScope), or stretch the recorded lot to W x D");
  edit_cmd->add_option("--lot", ed.lot, "\"x,z x,z ...\": record this lot (@StartLot) for a grammar that starts from one");
  edit_cmd->add_option("--count", ed.count, "NAME=N: an integer attr, or the copies of every repeat() that places rule NAME");
  edit_cmd->add_option("--replace", ed.replace, "RULE=OTHER: RULE derives OTHER's content (copy-paste; repeatable)");

  DeriveArgs sd;
  bool stats_json = false;
  CLI::App* stats_cmd = app.add_subcommand("stats", "Print a grammar's values Γ (alphabet, non-terminals, repetitions, components)");
  stats_cmd->add_option("file", sd.file, "Grammar file")->required();
  stats_cmd->add_flag("--json", stats_json, "Print JSON");
  AddDeriveOptions(stats_cmd, sd);

  std::vector<std::string> fmt_files;
  bool fmt_check = false;
  CLI::App* fmt_cmd = app.add_subcommand("fmt", "Rewrite grammar files in the canonical style (comments kept)");
  fmt_cmd->add_option("files", fmt_files, "Grammar files")->required();
  fmt_cmd->add_flag("--check", fmt_check, "Change nothing; show a diff and exit 1 if a file is not formatted");

  PointsCommands points_cmds;
  points_cmds.Add(app);

  CLI::App* lsp_cmd = app.add_subcommand("lsp", "Serve the Language Server Protocol on stdin/stdout (for editors)");

  GrammarOptions dump_opts;
  std::string dump_file;
  bool dump_ast = false, dump_ir = false;
  CLI::App* dump = app.add_subcommand("dump", "Print the syntax tree or the checked IR");
  dump->add_option("file", dump_file, "Grammar file")->required();
  auto* ast_flag = dump->add_flag("--ast", dump_ast, "Print the syntax tree");
  auto* ir_flag = dump->add_flag("--ir", dump_ir, "Print the resolved, typed IR");
  ast_flag->excludes(ir_flag);
  AddGrammarOptions(dump, dump_opts);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints help and version to out, errors to err.
    int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }

  if (check->parsed()) {
    con.json = check_opts.diagnostics == "json";
    return RunCheck(check_files, check_opts, con);
  }
  if (derive->parsed()) {
    con.json = d.grammar.diagnostics == "json";
    return RunDerive(d, con);
  }
  if (fmt_cmd->parsed()) {
    return RunFmt(fmt_files, fmt_check, con);
  }
  if (points_cmds.segment->parsed() || points_cmds.complete->parsed() || points_cmds.sample->parsed()) {
    return points_cmds.Run(out, err);
  }
  if (lsp_cmd->parsed()) {
    return lsp::RunServer(std::cin, std::cout);
  }
  if (render->parsed()) {
    con.json = rd.grammar.diagnostics == "json";
    return RunRender(rd, ra, con);
  }
  if (suggest_cmd->parsed()) {
    return RunSuggest(sa, out, err);
  }
  if (extract_cmd->parsed()) {
    return RunExtract(ea, con);
  }
  if (compare_cmd->parsed()) {
    return RunCompare(ca, out, err);
  }
  if (roundtrip_cmd->parsed()) {
    return RunRoundtrip(rt, out, err);
  }
  if (edit_cmd->parsed()) {
    return RunEdit(ed, out, err);
  }
  if (stats_cmd->parsed()) {
    con.json = sd.grammar.diagnostics == "json";
    return RunStats(sd, stats_json, con);
  }
  if (dump->parsed()) {
    if (!dump_ast && !dump_ir) {
      err << "splitgram dump: give --ast or --ir\n";
      return kExitUsage;
    }
    con.json = dump_opts.diagnostics == "json";
    return RunDump(dump_file, dump_ast, dump_opts, con);
  }
  return kExitUsage;
}

}  // namespace sg
